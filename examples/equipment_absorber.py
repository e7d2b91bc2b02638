"""
A tuned equipment item as a bending absorber
============================================

A tuned equipment item as an absorber of the carbody's first bending at the centre.

An item of 5 % of the first bending mode's effective mass at the centre hangs
under the carbody centre on mounts tuned by Den Hartog's rule,
``f = f_b / (1 + mu)`` and ``zeta = sqrt(3 mu / (8 (1 + mu)^3))``, with ``f_b``
the first bending frequency of the Table 1 vehicle on its suspension.  The
figure shows N_MV at the centre against speed without the item, with it, and
with the same mass fixed rigidly (100 Hz mounts).

Usage: python examples/equipment_absorber.py [OUTPUT_DIR]   (default: ./railss-output)
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

import railss
from railss.io.figure import save_figure
from railss.vehicle.carbody import carbody_shape


def main(out_dir: Path) -> None:
    out_dir.mkdir(parents=True, exist_ok=True)
    bare = railss.Vehicle()
    f_b = railss.modal_analysis(bare).find("first bending")[0].frequency_hz
    centre = bare.L / 2
    x2 = carbody_shape(bare, [centre])[0, 2]  # first bending's deflection at the centre
    mu = 0.05
    mass = mu * bare.modal_mass()[0] / x2**2
    tuned = railss.Equipment(mass, f_b / (1 + mu), math.sqrt(3 * mu / (8 * (1 + mu) ** 3)), centre)
    fixed = railss.Equipment(mass, 100.0, 0.1, centre)
    print(
        f"first bending {f_b:.3f} Hz; item {mass:.0f} kg at x = {centre:g} m on "
        f"{tuned.frequency_hz:.3f} Hz mounts, zeta = {tuned.zeta:.3f}"
    )
    speeds = np.arange(60.0, 301.0, 10.0)
    cases = {
        "no equipment": bare,
        "tuned item": bare.replace(equipment=(tuned,)),
        "same mass, fixed": bare.replace(equipment=(fixed,)),
    }
    nmv = {
        name: np.array([r.N_MV for r in railss.comfort(v, speeds, at="centre").rows])
        for name, v in cases.items()
    }
    print("speed [km/h]  " + "  ".join(f"{name:>16}" for name in nmv))
    for i in range(0, len(speeds), 4):
        print(f"{speeds[i]:12.0f}  " + "  ".join(f"{n[i]:16.3f}" for n in nmv.values()))
    worst = {name: float(n.max()) for name, n in nmv.items()}
    print(
        f"worst N_MV at the centre, 60-300 km/h: {worst['no equipment']:.3f} without, "
        f"{worst['tuned item']:.3f} with the tuned item, {worst['same mass, fixed']:.3f} fixed"
    )
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for (name, n), style in zip(nmv.items(), ("-", "-", "--"), strict=True):
        ax.plot(speeds, n, style, label=name)
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("N_MV at the centre")
    ax.set_title("Tuned equipment item under the carbody centre")
    ax.grid(True, alpha=0.3)
    ax.legend()
    path = save_figure(fig, out_dir / "equipment_absorber.png", dpi=110)
    plt.close(fig)
    print(f"figure -> {path}")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "railss-output"))
