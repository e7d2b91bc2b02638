"""
Time-domain simulation against the spectral result
==================================================

A time-domain run over a random track next to the spectral N_MV of eq. (29).

Writes into the output directory (argv[1], default ./railss-output):

* ``simulation_run.png``: track under the leading axle, weighted accelerations
  and the running 5-s r.m.s. of a 600 s run at 200 km/h (flexible carbody);
* ``simulation_vs_spectral.png``: N_MV against speed from eq. (29), with the
  time-domain estimates (mean ± 1 sd of 4 seeds × 100 s) at five speeds.

The documentation's gallery (``RAILSS_GALLERY=1``) runs 2 seeds a speed.
"""

import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

from railss.io.figure import save_figure
from railss.plots.style import POINT_STYLE
from railss.ride.comfort_index import comfort
from railss.timedomain.run import simulate
from railss.vehicle.params import Vehicle

SPEEDS = (100, 150, 200, 250, 300)
SEEDS = range(4)
if os.environ.get("RAILSS_GALLERY"):  # the documentation's gallery: two runs a speed
    SEEDS = range(2)


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    vehicle = Vehicle()

    run = simulate(vehicle, 200, model="flexible", duration=600.0, seed=0)
    print(run.table())
    axes = run.plot()
    save_figure(axes[0].figure, out / "simulation_run.png", dpi=100)
    plt.close(axes[0].figure)

    spectral = comfort(vehicle, list(range(20, 301, 10)), models="flexible")
    # est[speed, seed, point]: one run gives all three points
    est = np.array(
        [[simulate(vehicle, s, duration=100.0, seed=k).N_MV_time for k in SEEDS] for s in SPEEDS]
    )
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    for i, point in enumerate(("front", "centre", "rear")):
        v, n = spectral.values("flexible", point)
        (line,) = ax.plot(v, n, POINT_STYLE[point], label=f"{point}: eq. (29)")
        mean, sd = est[:, :, i].mean(axis=1), est[:, :, i].std(axis=1, ddof=1)
        ax.errorbar(
            np.array(SPEEDS) + 3 * (i - 1), mean, yerr=sd, fmt="o", color=line.get_color(),
            ms=4, capsize=3, label=f"{point}: time domain, {len(SEEDS)} × 100 s",
        )  # fmt: skip
        for s, e in zip(SPEEDS, mean, strict=True):
            ref = n[list(v).index(s)]
            diff = 100 * (e / ref - 1)
            print(f"{point:<7} {s:4d} km/h  time {e:.4f}  spectral {ref:.4f}  {diff:+.1f}%")
    ax.set_xlabel("speed V [km/h]")
    ax.set_ylabel(r"comfort index $N_{MV}$ [-]")
    ax.set_title("flexible carbody, poor track (A = 1.080e-6 rad·m)", fontsize="medium")
    ax.grid(True, alpha=0.4)
    ax.legend(fontsize="small", ncol=2)
    fig.savefig(out / "simulation_vs_spectral.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "railss-output"))
