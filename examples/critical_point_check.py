"""
Where is the critical point? A fine speed grid
==============================================

Check the paper's claim on a fine speed grid, among the 3 points and along the carbody.

The paper (section 4) says the flexible carbody's critical point stays "above
one of the bogies, irrespective of the running behaviour".  This script sweeps
1-500 km/h in 1 km/h steps (Table 1, A = 1.080e-6 rad·m), finds the critical
reference point and the maximum of N_MV(x) along the whole carbody at each
speed, prints where the claim fails, and writes the table as CSV.

Usage: python examples/critical_point_check.py [OUTPUT_DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from railss.studies.sweep import sweep
from railss.vehicle.params import Vehicle


def ranges(speeds) -> str:
    """Speeds (whole km/h) as compact ranges: '33-34, 89-93'."""
    out: list[list[float]] = []
    for v in speeds:
        if out and v - out[-1][1] <= 1.0 + 1e-9:
            out[-1][1] = v
        else:
            out.append([v, v])
    return ", ".join(f"{a:g}" if a == b else f"{a:g}-{b:g}" for a, b in out) or "none"


def where(x: float, vehicle: Vehicle) -> str:
    """Name the location of a maximum along the carbody."""
    tol = 1e-6 * vehicle.L
    if x <= tol:
        return "front end (x = 0)"
    if x >= vehicle.L - tol:
        return f"rear end (x = L = {vehicle.L:g} m)"
    named = {
        "above the front bogie": vehicle.L / 2 - vehicle.a_c,
        "centre": vehicle.L / 2,
        "above the rear bogie": vehicle.L / 2 + vehicle.a_c,
    }
    for name, xn in named.items():
        if abs(x - xn) < 0.05:
            return name
    return f"x = {x:.2f} m"


def main(out_dir: Path) -> None:
    vehicle = Vehicle()
    speeds = np.arange(1.0, 501.0, 1.0)
    result = sweep(vehicle=vehicle, speeds_kmh=speeds)
    out_dir.mkdir(parents=True, exist_ok=True)
    result.to_csv(out_dir / "critical_point_check.csv")
    for model in ("flexible", "rigid"):
        crit = [c for c in result.critical() if c["model"] == model]
        print(f"== {model} carbody, 1-500 km/h in 1 km/h steps")
        for limit in (300.0, 500.0):
            centre = [
                c["speed_kmh"] for c in crit if c["point"] == "centre" and c["speed_kmh"] <= limit
            ]
            print(
                f"  centre is the critical reference point (up to {limit:g} km/h): {ranges(centre)}"
            )
        groups: dict[str, list[float]] = {}
        for c in crit:
            groups.setdefault(where(c["x_max"], vehicle), []).append(c["speed_kmh"])
        print("  maximum of N_MV(x) along the whole carbody:")
        for name, vs in groups.items():
            print(f"    {name}: {ranges(vs)}")
        ratio = [c["N_max"] / c["N_MV"] for c in crit]
        print(f"  N_max / N_MV(critical point): {min(ratio):.3f} to {max(ratio):.3f}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("railss-output"))
