"""
N_MV and Sperling's Wz against speed
====================================

N_MV and Sperling's Wz against speed at the three points, both carbody models.

Table 1 vehicle, poor track (A = 1.080e-6 rad·m), 10-300 km/h every 2 km/h.
Black dots mark the critical point (the largest value among the three points)
by each index.  Prints the speeds at which the critical point by Wz differs
from the one by N_MV and writes ``indices_vs_speed.png`` into the directory
given as the first argument (default: the current directory).

    python examples/indices_vs_speed.py out/
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np

import railss
from railss.io.figure import save_figure
from railss.plots.comfort import plot_indices

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
speeds = np.arange(10.0, 301.0, 2.0)
result = railss.comfort(speeds_kmh=speeds, models="both", index="nmv,sperling")

for model in ("flexible", "rigid"):
    by_nmv = {r.speed_kmh: r.point for r in result.critical("nmv") if r.model == model}
    by_wz = {r.speed_kmh: r.point for r in result.critical("sperling") if r.model == model}
    differ = [v for v in speeds if by_nmv[v] != by_wz[v]]
    print(
        f"{model}: the critical point by Wz differs from N_MV's at {len(differ)} of "
        f"{len(speeds)} speeds"
    )
    for v in differ:
        print(f"  {v:5.0f} km/h: N_MV {by_nmv[v]:<6}  Wz {by_wz[v]}")

axes = plot_indices(result, indices=("nmv", "sperling"))
axes[0, 0].figure.suptitle("Table 1, poor track: N_MV and Wz against speed")
path = save_figure(axes[0, 0].figure, out / "indices_vs_speed.png", dpi=100)
print(f"wrote {path}")
