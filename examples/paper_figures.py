"""
The paper's figures
===================

The paper's Figures 2-6 through the Python API, saved as PNG.

Usage: python examples/paper_figures.py [OUTPUT_DIR]   (default: ./railss-output)
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from railss.studies.figures import figure2, figure5, write_figures
from railss.vehicle.params import Vehicle


def main(out_dir: Path) -> None:
    # all five figures of the paper (Table 1, A = 1.080e-6 rad·m)
    for path in write_figures(out_dir / "paper"):
        print(path)
    # the same figures for a variant: a stiffer carbody, and finer zeta_c values
    stiff = Vehicle().replace(EI=6e9)
    fig = figure2(stiff)
    fig.savefig(out_dir / "fig2_EI6e9.png", dpi=100)
    print(out_dir / "fig2_EI6e9.png")
    fig = figure5(zeta_c=[0.05 + 0.01 * k for k in range(36)])
    fig.savefig(out_dir / "fig5_fine.png", dpi=100)
    print(out_dir / "fig5_fine.png")


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("railss-output")
    out.mkdir(parents=True, exist_ok=True)
    main(out)
