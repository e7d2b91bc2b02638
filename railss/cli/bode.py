"""``railss bode``: Bode figure of the carbody acceleration at points."""

from __future__ import annotations

import argparse

import numpy as np

from ..errors import InputError
from ..io.figure import check_figure_path, save_figure
from ..io.output import check_output_file, write_atomic
from .common import (
    POINT_OPTIONS,
    add_model_option,
    add_point_options,
    add_vehicle_options,
    option_names,
    parse_speed,
    point_arguments,
    vehicle_from,
)
from .provenance import provenance

MAX_POINTS = 24
"""Most carbody points in one figure (each adds a column of panels and a response)."""

HELP = "save a Bode figure of the carbody acceleration per unit track irregularity"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_point_options(parser)
    parser.add_argument(
        "--speed", metavar="KMH", default="250", help="speed for the axle delays, km/h (250)"
    )
    add_model_option(parser)
    parser.add_argument(
        "--out", metavar="FILE", default="bode.png",
        help="figure file, .png, .pdf or .svg (bode.png)",
    )  # fmt: skip
    parser.add_argument(
        "--csv",
        metavar="FILE",
        help="also write the frequency responses as CSV: model, point, f [Hz], magnitude "
        "[(m/s^2)/m], unwrapped phase [deg], one line per frequency point",
    )
    add_vehicle_options(parser)


def response_csv(responses) -> str:
    """The frequency responses as CSV text, one line per (model, point, frequency).

    Parameters
    ----------
    responses : mapping of str to FrequencyResponseData
        Carbody model to its response at the points
        (:func:`railss.ride.frequency.acceleration_response`).

    Returns
    -------
    str
        Columns ``model``, ``point``, ``f [Hz]``, ``magnitude [(m/s^2)/m]``
        and ``phase [deg]`` (unwrapped along the frequencies,
        :func:`railss.plots.frequency.unwrapped_phase_deg`), 12 significant digits.
    """
    from ..plots.frequency import unwrapped_phase_deg

    lines = ["model,point,f [Hz],magnitude [(m/s^2)/m],phase [deg]"]
    for model, r in responses.items():
        f = r.omega / (2 * np.pi)
        for j, out in enumerate(r.output_labels):
            h = r.frdata[j, 0]
            point = out.removeprefix("acc_")
            lines += [
                f"{model},{point},{fk:.12g},{m:.12g},{p:.12g}"
                for fk, m, p in zip(f, np.abs(h), unwrapped_phase_deg(h), strict=True)
            ]
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..model.eom import carbody_points, resolve_models
    from ..model.modal import modal_analysis
    from ..plots.frequency import bode_figure
    from ..ride.frequency import acceleration_response, axle_response

    out = args.out  # as given: Path() would drop a trailing separator
    check_figure_path(out, "--out")
    if args.csv is not None:
        check_output_file(args.csv, "--csv")
    speed = parse_speed(args.speed)
    vehicle = vehicle_from(args)
    at, xs = point_arguments(args)
    if len(xs or ()) + len(at or ()) > MAX_POINTS:
        raise InputError("--x", len(xs or ()), f"at most {MAX_POINTS} points in one figure")
    with option_names(POINT_OPTIONS):
        points = carbody_points(vehicle, at, xs)  # validate before any work
    if not points:
        raise InputError("--at", at, "needs at least one point")
    models = resolve_models(args.model)
    responses = {m: acceleration_response(vehicle, speed, model=m, at=at, x=xs) for m in models}
    lines = [f"{'model':<9} {'point':<10} {'peak |acc/eta| [(m/s2)/m]':>26} {'at f [Hz]':>10}"]
    for m, r in responses.items():
        f = r.omega / (2 * np.pi)
        for (label, _), h in zip(points, r.frdata[:, 0, :], strict=True):
            k = int(np.argmax(np.abs(h)))
            lines.append(f"{m:<9} {label:<10} {abs(h[k]):26.4g} {f[k]:10.3f}")
    first = models[0]
    ax = bode_figure(
        responses, speed,
        axle_alone=axle_response(vehicle, model=first, at=at, x=xs, axle=1),
        modes=modal_analysis(vehicle, first),
    )  # fmt: skip
    fig = ax[0, 0].figure
    try:
        save_figure(fig, out, option="--out", dpi=110)
    finally:
        plt.close(fig)
    if args.csv is not None:
        write_atomic(args.csv, response_csv(responses), option="--csv")
        lines.append(f"wrote {args.csv}")
    prov = provenance(args, vehicle, "bode", models=models, method="frequency response",
                      track=False)  # fmt: skip
    prov.print("\n".join([*lines, f"wrote {out}"]))
    return 0
