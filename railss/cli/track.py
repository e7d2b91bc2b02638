"""``railss track``: the spectrum of a measured track, its eq. (23) fit, the nearest standards."""

from __future__ import annotations

import argparse
import dataclasses

from ..errors import InputError
from .common import add_vehicle_options, vehicle_from
from .provenance import provenance

HELP = "spectrum of a measured track file, its fit of eq. (23) and the nearest standard spectra"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The command's arguments.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The sub-command parser.
    """
    parser.add_argument(
        "file", metavar="FILE", help="CSV of distance [m], vertical irregularity [m]"
    )
    parser.add_argument(
        "--segment",
        metavar="M",
        default=None,
        help="Welch segment length, m (default 2000, at most a quarter of the record)",
    )
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument(
        "--plot", metavar="FILE", help="save the estimate against the fit and standard spectra"
    )
    add_vehicle_options(parser)


def _segment(raw: str | None) -> float | None:
    if raw is None:
        return None
    try:
        value = float(raw)
    except ValueError:
        raise InputError("--segment", raw, "must be a length in m > 0") from None
    if not (value > 0 and value < float("inf")):
        raise InputError("--segment", raw, "must be a length in m > 0")
    return value


def run(args: argparse.Namespace) -> int:
    """Run ``railss track``.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed arguments.

    Returns
    -------
    int
        The exit status, 0.
    """
    from ..track.estimate import estimate_track
    from ..track.measured import read_track

    segment = _segment(args.segment)
    if args.plot is not None:
        from ..io.figure import check_figure_path

        check_figure_path(args.plot, "--plot")
    vehicle = vehicle_from(args)
    track = read_track(args.file, option="FILE", vehicle=vehicle)
    prov = provenance(args, vehicle, "track", method="Welch estimate, eq. (23) fit", track=False)
    prov = dataclasses.replace(prov, track={"file": args.file})
    estimate = estimate_track(track, segment_m=segment, option="FILE")
    if args.plot is not None:
        _save_plot(estimate, args.plot)
    if args.json:
        prov.emit_json(estimate.to_dict())
    else:
        prov.print(estimate.table())
    return 0


def _save_plot(estimate, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io.figure import save_figure

    fig = estimate.plot().figure
    try:
        save_figure(fig, path, option="--plot", dpi=110)
    finally:
        plt.close(fig)
