"""
A measured track: spectrum and fit
==================================

A measured track: its Welch spectrum, the fit of eq. (23) and the nearest standard spectra.

Reads ``measured_track.csv`` next to this script (1.2 km of vertical profile at a
1 m step, distance and irregularity in metres) and writes into the output
directory (argv[1], default ./railss-output):

* ``measured_track.png``: the estimate against its fit and the three nearest
  standard spectra;
* ``measured_track.json``: the fit, its relative standard errors and the
  distance in dB to every standard spectrum.
"""

import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt

from railss.io.figure import save_figure
from railss.io.output import write_atomic
from railss.track.estimate import estimate_track
from railss.track.measured import read_track
from railss.track.standard import TRACK_SPECTRA

try:
    HERE = Path(__file__).parent
except NameError:  # the gallery and its notebooks run from the examples directory
    HERE = Path.cwd()
CSV = HERE / "measured_track.csv"


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    track = read_track(CSV)
    estimate = estimate_track(track)
    print(estimate.table())

    nearest, db = estimate.nearest[0]
    spec = TRACK_SPECTRA[nearest]
    print(f"\nnearest: {nearest} ({db:.2f} dB), {spec.method} method; source: {spec.source}")

    ax = estimate.plot()
    ax.set_title(f"{CSV.name}: {track.length_m:g} m at {track.dx_m:g} m")
    save_figure(ax.figure, out / "measured_track.png", dpi=110)
    plt.close(ax.figure)
    write_atomic(out / "measured_track.json", json.dumps(estimate.to_dict(), indent=2) + "\n")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "railss-output"))
