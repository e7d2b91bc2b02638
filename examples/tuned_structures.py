"""
Tuned controller structures
===========================

Tuned controller structures against the best plain skyhook, 60-350 km/h, 2 kN per actuator.

Poor track, flexible carbody, N_MV judged as its maximum along the whole
carbody (ends included).  The plain skyhook's single gain is the largest
whose worst actuator force over the speeds is 2 kN r.m.s. (bisection on the
exact closed-loop forces); the structures are tuned by railss.tune with the
same budget at every speed.  Every number in the table is recomputed by
railss.comfort_profile with the controller in the loop.

Run: python examples/tuned_structures.py [OUTDIR]   (writes tuned_structures.png)
"""

import sys
import time
from pathlib import Path

import railss
from railss.active.controllers import skyhook
from railss.active.structures import (
    BandPassSkyhook,
    centre_skyhook_structure,
    modal_skyhook_structure,
)

SPEEDS = (60.0, 90.0, 120.0, 160.0, 200.0, 250.0, 300.0, 350.0)
BUDGET = 2000.0  # N r.m.s. per actuator


def worst_force(K):
    return max(a.force_rms_N for a in railss.comfort(None, SPEEDS, controller=K).actuators)


def profile_max(K):
    return [railss.comfort_profile(None, v, controller=K).N_max for v in SPEEDS]


def best_skyhook():
    lo, hi = 0.0, 4e5  # bisection: the worst force grows with the gain
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if worst_force(skyhook(mid)) <= BUDGET else (lo, mid)
    return lo


def main(outdir: Path) -> None:
    columns, times = {"passive": [railss.comfort_profile(None, v).N_max for v in SPEEDS]}, {}
    t = time.perf_counter()
    C = best_skyhook()
    times["skyhook"] = time.perf_counter() - t
    columns["skyhook"] = profile_max(skyhook(C))
    print(f"plain skyhook: C = {C:.5g} N s/m, worst force {worst_force(skyhook(C)):.1f} N")
    structures = {
        "band-pass skyhook": BandPassSkyhook(),
        "modal skyhook": modal_skyhook_structure(bending=False),
        "skyhook + centre": centre_skyhook_structure(),
    }
    for name, structure in structures.items():
        t = time.perf_counter()
        r = railss.tune(structure, speeds_kmh=SPEEDS, force_rms_target=BUDGET)
        times[name] = time.perf_counter() - t
        columns[name] = profile_max(r.controller)
        params = ", ".join(f"{k} = {v:.4g}" for k, v in r.parameters.items())
        force = worst_force(r.controller)
        print(
            f"{name}: {r.status}, {r.evaluations} evaluations; {params}; worst force {force:.1f} N"
        )
    print()
    print(f"{'speed [km/h]':>12}" + "".join(f"{n:>20}" for n in columns))
    for i, v in enumerate(SPEEDS):
        print(f"{v:12g}" + "".join(f"{c[i]:20.3f}" for c in columns.values()))
    print(f"{'worst':>12}" + "".join(f"{max(c):20.3f}" for c in columns.values()))
    print()
    for name, s in times.items():
        print(f"time to design {name}: {s:.1f} s")

    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.0), layout="constrained")
    for name, c in columns.items():
        ax.plot(SPEEDS, c, marker="o", label=name)
    ax.set(xlabel="speed [km/h]", ylabel="max N_MV along the carbody")
    ax.legend()
    fig.savefig(outdir / "tuned_structures.png", dpi=120)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("."))
