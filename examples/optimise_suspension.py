"""
Re-tuning the Table 1 suspension over 60-300 km/h
=================================================

The four vertical suspension elements re-tuned for the lowest worst N_MV along the carbody,
with the stroke held at Table 1's.

The Table 1 vehicle's worst N_MV along the whole carbody between 60 and
300 km/h (poor track, flexible carbody) is 4.47, at the rear end at 300 km/h.
:func:`railss.optimize` tunes the secondary and primary springs and dampers,
each within a factor of two of Table 1, for the lowest worst N_MV over the
envelope, with the r.m.s. secondary deflection (the stroke) at each pivot and
every speed kept within Table 1's own worst stroke.

The optimum is then checked against the best point of a brute-force grid of
the same problem (every design judged by railss.sweep's profile maximum and
railss.comfort's suspension rows).  The grid here has 3 levels per parameter
(81 designs) to keep the run short; ``RAILSS_FULL=1`` runs 5 levels (625
designs, a few minutes).

Usage: python examples/optimise_suspension.py [OUTPUT_DIR]   (default: ./railss-output)
"""

from __future__ import annotations

import itertools
import os
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np

import railss

SPEEDS = np.linspace(60.0, 300.0, 13)
NAMES = ("k_zc", "c_zc", "k_zb", "c_zb")


def worst_stroke(vehicle) -> float:
    rows = railss.comfort(vehicle, SPEEDS, suspension=True).suspension
    return max(r.rms for r in rows if r.name.startswith("d_sec"))


def grid_best(vehicle, bounds, limit, levels):
    """The best feasible design of a grid: sweep's N_max and comfort's strokes."""
    axes = {n: np.linspace(*bounds[n], levels) for n in NAMES}
    df = railss.sweep(axes, speeds_kmh=SPEEDS, at="centre").to_pandas()
    worst = df.groupby(list(NAMES))["N_max"].max()
    best = (np.inf, None)
    for values in itertools.product(*axes.values()):
        n_max = worst[tuple(values)]
        if n_max >= best[0]:
            continue
        design = vehicle.replace(**dict(zip(NAMES, values, strict=True)))
        if worst_stroke(design) <= limit:
            best = (n_max, values)
    return best


def main(out_dir: Path) -> None:
    v = railss.Vehicle()
    limit = worst_stroke(v)
    bounds = {n: (getattr(v, n) / 2, getattr(v, n) * 2) for n in NAMES}
    t0 = time.perf_counter()
    res = railss.optimize(v, params=bounds, speeds_kmh=SPEEDS, constraints={"stroke_rms_m": limit})
    took = time.perf_counter() - t0
    print(res.table())
    print(f"optimised in {took:.1f} s ({res.evaluations} exact evaluations with gradients)")
    levels = 5 if os.environ.get("RAILSS_FULL") else 3
    n_grid, values = grid_best(v, bounds, limit, levels)
    print(f"brute-force grid, {levels} levels per parameter ({levels ** len(NAMES)} designs):")
    print(
        f"  best feasible worst N_MV {n_grid:.4f} at "
        + ", ".join(f"{n} = {x:.4g}" for n, x in zip(NAMES, values, strict=True))
    )
    print(f"  optimiser {res.objective:.4f}: {'better' if res.objective <= n_grid else 'WORSE'}")
    fig = res.plot()
    fig.savefig(out_dir / "optimise_suspension.png", dpi=110)
    print(f"figure -> {out_dir / 'optimise_suspension.png'}")


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("railss-output")
    out.mkdir(parents=True, exist_ok=True)
    main(out)
