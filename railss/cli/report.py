"""``railss report``: a self-contained HTML report (index.html and PNG figures)."""

from __future__ import annotations

import argparse

from ..track.standard import TRACK_ALIASES
from .common import (
    add_speed_option,
    add_track_options,
    add_vehicle_options,
    option_names,
    speed_arguments,
    track_argument,
    vehicle_from,
)
from .controller import add_controller_options, controller_argument
from .provenance import provenance

HELP = "write an HTML report: parameters, modes, Bode plots, N_MV, critical points, bands"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", metavar="DIR", required=True, help="report directory")
    add_speed_option(parser, required=False)
    add_track_options(parser)
    add_controller_options(parser)
    add_vehicle_options(parser)


def run(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from ..report.build import write_report

    speeds = speed_arguments(args) or [250.0]
    option = "--track-A" if args.track_A is not None else "--track"
    with option_names({"track": option, "track_A": option}):
        track = track_argument(args)
    if args.track_A is None and (args.track or "poor") in TRACK_ALIASES:
        track = args.track or "poor"  # the page names the track as given
    vehicle = vehicle_from(args)
    K, option = controller_argument(args, vehicle)
    prov = provenance(args, vehicle, "report", models="both", method="covariance")
    name = None
    if K is not None:  # the page names it as the header does
        name = prov.header().rpartition("controller ")[2]
    with option_names(
        {"speeds_kmh": "--speed", "speed": "--speed", "controller": option or "--controller"}
    ):
        out = write_report(args.out, vehicle, speeds, track=track, controller=K,
                           controller_name=name)  # fmt: skip
    prov.print(f"wrote {out / 'index.html'}")
    return 0
