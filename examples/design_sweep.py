"""
A design study over bending stiffness and damping
=================================================

A design study: N_MV over a grid of EI x zeta_c x speed, with the critical point.

Writes the long table as CSV and prints, per EI and zeta_c, the worst speed
and where the comfort is worst.  Pass ``engine=Engine(workers=2)`` to run it on
a local Dask cluster (the ``railss[dask]`` extra); the results are identical.

Usage: python examples/design_sweep.py [OUTPUT_DIR]   (default: ./railss-output)
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np

from railss.studies.sweep import sweep


def main(out_dir: Path) -> None:
    result = sweep(
        {"EI": [2e9, 3.2e9, 6e9], "zeta_c": [0.1, 0.2, 0.3]},
        speeds_kmh=np.arange(100.0, 301.0, 20.0),
        models="both",
    )
    result.to_csv(out_dir / "design_sweep.csv")
    print(f"{len(result.cases)} cases, {len(result.rows)} rows -> {out_dir / 'design_sweep.csv'}")
    print(
        f"{'EI [N m2]':>10} {'zeta_c':>7} {'worst V':>8} {'point':>7} {'N_MV':>6} "
        f"{'x_max [m]':>9} {'N_max':>6}"
    )
    worst: dict[tuple, dict] = {}
    for c in result.critical():
        if c["model"] != "flexible":
            continue
        key = (c["EI"], c["zeta_c"])
        if key not in worst or c["N_MV"] > worst[key]["N_MV"]:
            worst[key] = c
    for (ei, zc), c in worst.items():
        print(
            f"{ei:10.3g} {zc:7.2f} {c['speed_kmh']:8.0f} {c['point']:>7} {c['N_MV']:6.3f} "
            f"{c['x_max']:9.2f} {c['N_max']:6.3f}"
        )
    sub = sweep({"zeta_c": [0.05 + 0.025 * k for k in range(15)]}, speeds_kmh=250.0)
    ax = sub.plot(models=["flexible"])
    ax.set_title("flexible carbody, 250 km/h")
    ax.figure.savefig(out_dir / "design_sweep_zeta_c.png", dpi=100)
    print(out_dir / "design_sweep_zeta_c.png")


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("railss-output")
    out.mkdir(parents=True, exist_ok=True)
    main(out)
