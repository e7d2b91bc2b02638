"""
N_MV against speed and along the carbody
========================================

N_MV at 250 km/h at the three reference points and along the carbody (Table 1 vehicle).
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import railss


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    vehicle = railss.Vehicle()
    res = railss.comfort(vehicle, range(20, 301, 20), models="both")
    print(res.table())
    ax = res.plot()
    ax.figure.savefig(out / "comfort_vs_speed.png", dpi=120)
    for model in ("flexible", "rigid"):
        prof = railss.comfort_profile(vehicle, 250, model=model)
        print(f"{model}: max N_MV = {prof.N_max:.3f} at x = {prof.x_max:.2f} m")
        prof.plot().figure.savefig(out / f"profile_{model}.png", dpi=120)


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "railss-output"))
