"""
Comfort on your own measured track
==================================

Your own track: N_MV on a measured profile, two ways, a run over it, and the standard spectra.

Reads ``measured_track.csv`` next to this script (1.2 km of vertical profile at
a 1 m step) and writes ``own_track.json`` into the output directory (argv[1],
default ./railss-output):

* N_MV at 100 and 160 km/h from the record's Welch estimate (integral method)
  and from its fitted eq. (23) spectrum (covariance method), side by side;
* a 40-s time-domain run at 100 km/h over the record itself (no random track);
* N_MV on the nearest standard spectra at the same speeds, for comparison.
"""

import json
import sys
from pathlib import Path

from railss.io.output import write_atomic
from railss.ride.comfort_index import comfort
from railss.ride.measured_comfort import measured_comfort
from railss.timedomain.run import simulate
from railss.track.measured import read_track

try:
    HERE = Path(__file__).parent
except NameError:  # the gallery and its notebooks run from the examples directory
    HERE = Path.cwd()
CSV = HERE / "measured_track.csv"
SPEEDS = [100.0, 160.0]


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    track = read_track(CSV)

    both = measured_comfort(track, speeds_kmh=SPEEDS)
    print(both.table())

    # 1199 m of track: at 100 km/h the run may last (1199 - 21.56) / 27.8 = 42 s
    run = simulate(speed_kmh=100.0, duration=40.0, track=track)
    print()
    print(run.table())

    nearest = [name for name, _ in both.estimate.nearest[:2]]
    standard = {name: comfort(speeds_kmh=SPEEDS, track=name).to_dict() for name in nearest}
    for name, result in standard.items():
        values = ", ".join(f"{r['N_MV']:.3f}" for r in result["results"])
        print(f"{name}: N_MV {values}")

    summary = {
        "measured": both.to_dict(),
        "time_domain_100kmh": run.to_dict(),
        "standard": standard,
    }
    path = out / "own_track.json"
    write_atomic(path, json.dumps(summary, indent=2) + "\n")
    print(f"\nwrote {path}")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else "railss-output"))
