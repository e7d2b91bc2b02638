"""
Tuning an equipment item as a bending absorber
==============================================

A 1000 kg under-frame item hangs under the carbody centre.  :func:`railss.optimize`
tunes its mount frequency and damping for the lowest worst N_MV at the centre over
150-300 km/h, and the optimum is checked against a brute-force grid of the same two
parameters (15 x 15 designs, each judged by :func:`railss.comfort`).

Usage: python examples/optimise_absorber.py [OUTPUT_DIR]   (default: ./railss-output)
"""

from __future__ import annotations

import itertools
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np

import railss
from railss.vehicle.equipment import Equipment

SPEEDS = np.linspace(150.0, 300.0, 7)
BOUNDS = {"eq1_freq": (5.0, 12.0), "eq1_zeta": (0.02, 0.4)}


def worst_centre(vehicle) -> float:
    return max(r.N_MV for r in railss.comfort(vehicle, SPEEDS, at=["centre"]))


def main(out_dir: Path) -> None:
    bare = railss.Vehicle()
    start = bare.replace(equipment=(Equipment(1000.0, 8.0, 0.1, bare.L / 2),))
    t0 = time.perf_counter()
    res = railss.optimize(start, params=BOUNDS, speeds_kmh=SPEEDS, region="points", at=["centre"])
    took = time.perf_counter() - t0
    print(res.table())
    print(f"optimised in {took:.1f} s ({res.evaluations} exact evaluations)")
    print(
        f"worst N_MV at the centre: no item {worst_centre(bare):.4f}, "
        f"start item {res.start_objective:.4f}, tuned item {res.objective:.4f}"
    )
    grid = itertools.product(
        np.linspace(*BOUNDS["eq1_freq"], 15), np.linspace(*BOUNDS["eq1_zeta"], 15)
    )
    best = min(
        (worst_centre(bare.replace(equipment=(Equipment(1000.0, f, z, bare.L / 2),))), f, z)
        for f, z in grid
    )
    print(
        f"brute-force grid best {best[0]:.4f} at f = {best[1]:.2f} Hz, zeta = {best[2]:.3f}: "
        f"the optimiser is {'better' if res.objective <= best[0] else 'WORSE'}"
    )
    fig = res.plot()
    fig.savefig(out_dir / "optimise_absorber.png", dpi=110)
    print(f"figure -> {out_dir / 'optimise_absorber.png'}")


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("railss-output")
    out.mkdir(parents=True, exist_ok=True)
    main(out)
