"""
Your own carbody from modal data
================================

Your own carbody: modal data from a file (own_carbody.toml) against the paper's beam.

Reads the two vertical bending modes of a finite-element carbody, compares the
vehicle's modes and N_MV with those of the Table 1 beam, then writes the beam's
own modes as a modal file and checks that they give the beam's N_MV back.
"""

import sys
from pathlib import Path

import numpy as np

import railss

try:
    HERE = Path(__file__).parent
except NameError:  # the gallery and its notebooks run from the examples directory
    HERE = Path.cwd()


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    beam = railss.Vehicle()  # Table 1: the uniform beam, two bending modes
    own = beam.replace(carbody=railss.read_modal_file(HERE / "own_carbody.toml"))
    for name, vehicle in (("Table 1 beam", beam), ("own carbody", own)):
        bending = [m for m in railss.modal_analysis(vehicle) if "bending" in m.label]
        print(name + ": " + ", ".join(f"{m.label} {m.frequency_hz:.2f} Hz" for m in bending))
    speeds = [100, 250, 400]
    a = railss.comfort(beam, speeds).rows
    b = railss.comfort(own, speeds).rows
    print("speed  point    N_MV beam  N_MV own")
    for ra, rb in zip(a, b, strict=True):
        print(f"{ra.speed_kmh:5.0f}  {ra.point:<7} {ra.N_MV:9.4f} {rb.N_MV:9.4f}")
    for kmh in speeds:
        p = railss.comfort_profile(own, kmh)
        print(f"own carbody at {kmh} km/h: max N_MV = {p.N_max:.3f} at x = {p.x_max:.2f} m")

    # the check that proves the route: the beam's own four modes as a file
    beam4 = railss.Vehicle(carbody=railss.BeamCarbody(n_bending=4))
    railss.write_modal_file(beam4, out / "beam4.toml", points=201)
    again = beam4.replace(carbody=railss.read_modal_file(out / "beam4.toml"))
    n1 = np.array([r.N_MV for r in railss.comfort(beam4, speeds).rows])
    n2 = np.array([r.N_MV for r in railss.comfort(again, speeds).rows])
    print(
        f"beam, 4 modes, through a modal file: largest N_MV change {np.abs(n2 / n1 - 1).max():.1e}"
    )


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "railss-output"))
