"""``railss comfort``: N_MV (eq. 29) and the other comfort indices at points of the carbody."""

from __future__ import annotations

import argparse

from ..errors import InputError
from ..ride.comfort_index import comfort
from ..standards.indices import INDICES
from .common import (
    ENGINE_OPTIONS,
    add_engine_options,
    add_model_option,
    add_point_options,
    add_speed_option,
    add_track_options,
    add_vehicle_options,
    engine_from,
    option_names,
    point_arguments,
    speed_arguments,
    track_argument,
    vehicle_from,
)
from .controller import (
    ACTUATOR_OPTIONS,
    actuator_argument,
    add_controller_options,
    controller_argument,
)
from .provenance import provenance

HELP = (
    "comfort index N_MV (and Wz, ISO 2631 a_w, VDV) at points of the carbody, per speed and model"
)

_OPTIONS = {
    **ENGINE_OPTIONS,
    "index": "--index",
    "duration": "--duration",
    "gradient": "--gradient",
    "track": "--track",
}

ACTUATOR_KEYS = ("speed_kmh", "model", "name", "force_rms_N", "stroke_rms_m")
"""Keys of each entry of the JSON ``actuators`` list (with --skyhook or --controller)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_speed_option(parser)
    add_model_option(parser)
    add_point_options(parser)
    add_track_options(parser, track_file=True)
    parser.add_argument(
        "--method",
        choices=("covariance", "integral"),
        default="covariance",
        help="covariance (exact, fast; default) or the direct frequency integral",
    )
    parser.add_argument(
        "--index",
        metavar="NAMES",
        default="nmv",
        help=f"comfort indices, comma-separated: {', '.join(INDICES)} (default nmv); "
        "N_MV is always shown",
    )
    parser.add_argument(
        "--duration",
        metavar="SECONDS",
        help="run length T, s: adds the vibration dose value VDV = (3T)^(1/4) a_w (Wk)",
    )
    parser.add_argument(
        "--suspension",
        action="store_true",
        help="add the r.m.s. suspension outputs: d_sec, d_prim, Q_dyn, Q_ratio (exact)",
    )
    parser.add_argument(
        "--profile",
        action="store_true",
        help="add the maximum of N_MV along the whole carbody per speed and model",
    )
    parser.add_argument(
        "--gradient",
        metavar="NAMES",
        help="exact dN_MV/dp of every row for these vehicle parameters, comma-separated "
        "(k_zc,c_zc,..., h_c, h_b, eq<i>_mass|freq|zeta|x; not L, a_c, a_b; "
        "SI per unit of the parameter)",
    )
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    add_controller_options(parser)
    add_engine_options(parser)
    add_vehicle_options(parser)


def _run_track_file(args: argparse.Namespace, speeds, at, xs) -> int:
    """``--track-file``: N_MV from the Welch estimate (integral) and the fit (covariance).

    With ``--skyhook`` or ``--controller`` both in closed loop, each with its actuator table.
    """
    from ..ride.measured_comfort import measured_comfort
    from ..track.measured import read_track

    vehicle = vehicle_from(args)
    track = read_track(args.track_file, vehicle=vehicle)
    K, option = controller_argument(args, vehicle)
    with option_names({"controller": option} if K is not None else {}):
        result = measured_comfort(
            track, vehicle, speeds, models=args.model, at=at, x=xs, controller=K
        )
    prov = provenance(args, vehicle, "comfort", models=args.model, method="covariance+integral")
    if args.json:
        prov.emit_json(result.to_dict())
    else:
        prov.print(result.table())
    if result.warning is not None:  # one line: the fitted column is not given, and why
        import sys

        print(f"railss: warning: {result.warning}", file=sys.stderr)
    return 0


def _method(track, method: str) -> str:
    """The method used: a spectrum not of the eq. (23) form takes the integral."""
    from ..track.standard import track_spectrum

    return "integral" if track_spectrum(track).method == "integral" else method


def run(args: argparse.Namespace) -> int:
    speeds = speed_arguments(args)
    at, xs = point_arguments(args)
    if args.track_file is not None:
        return _run_track_file(args, speeds, at, xs)
    A = track_argument(args)
    engine = engine_from(args)
    vehicle = vehicle_from(args)
    duration = None
    if args.duration is not None:
        try:
            duration = float(args.duration)
        except ValueError:
            raise InputError("--duration", args.duration, "must be a number of seconds") from None
    K, option = controller_argument(args, vehicle)
    options = dict(_OPTIONS)
    extra = {}
    if K is not None:
        options.update(controller=option, **ACTUATOR_OPTIONS)
        extra.update(controller=K, actuator=actuator_argument(args))
    with option_names(options):
        result = comfort(
            vehicle,
            speeds,
            models=args.model,
            at=at,
            x=xs,
            track=A,
            method=args.method,
            index=args.index,
            duration=duration,
            engine=engine,
            suspension=args.suspension,
            profile=args.profile,
            gradient=args.gradient,
            **extra,
        )
    prov = provenance(args, vehicle, "comfort", models=args.model, method=_method(A, args.method))
    if args.json:
        keys = ("speed_kmh", "model", "point", "x_m", "N_MV", *result.columns[6:])
        data = result.to_dict()
        critical = {id(r) for r in result.critical()}
        payload = {
            "results": [
                {
                    **{k: row[k] for k in keys},
                    "a_w_rms": row["a_w_rms"],
                    "critical": id(r) in critical,
                }
                for r, row in zip(result.rows, data["results"], strict=True)
            ]
        }
        if args.gradient is not None:
            for out, row in zip(payload["results"], data["results"], strict=True):
                out["gradient"] = row["gradient"]
        if K is not None:
            payload["actuators"] = [{k: a[k] for k in ACTUATOR_KEYS} for a in data["actuators"]]
        for key in ("suspension", "profile"):
            if getattr(args, key):
                payload[key] = data.get(key, [])
        prov.emit_json(payload)
    else:
        prov.print(result.table())
    return 0
