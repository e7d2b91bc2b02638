"""``railss optimize``: tune suspension parameters for the lowest worst N_MV over the envelope."""

from __future__ import annotations

import argparse

from ..design.optimize import REGIONS, optimize
from ..errors import InputError
from ..standards.indices import INDICES
from .common import (
    add_model_option,
    add_vehicle_options,
    emit_json,
    option_names,
    parse_range,
    parse_speed,
    vehicle_from,
)
from .controller import add_controller_options, controller_argument

HELP = "tune suspension parameters for the lowest worst comfort index over a range of speeds"

_OPTIONS = {
    "params": "--param",
    "max_iter": "--max-iter",
    "speeds_kmh": "--speed",
    "region": "--region",
    "at": "--at",
    "index": "--index",
    "track": "--track",
    "stroke_rms_m": "--max-stroke",
    "q_ratio": "--max-wheel-load-ratio",
    "constraints": "--max-stroke",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--param",
        metavar="NAME:LO:HI",
        action="append",
        required=True,
        help="a parameter to tune and its bounds (SI, per element as in railss params); repeatable",
    )
    parser.add_argument(
        "--speed",
        metavar="KMH|LO:HI:N",
        nargs="+",
        action="append",
        required=True,
        help="speeds of the envelope, km/h: values, or LO:HI:N for N speeds from LO to HI",
    )
    parser.add_argument(
        "--region",
        choices=REGIONS,
        default="carbody",
        help="where N_MV is judged: the whole carbody (default), between the pivots, or --at",
    )
    parser.add_argument(
        "--at",
        metavar="POINTS",
        help="comma-separated points for --region points: front, centre, rear or x in m",
    )
    parser.add_argument(
        "--max-stroke",
        metavar="M",
        help="limit on the r.m.s. secondary deflection at each pivot, at every speed, m",
    )
    parser.add_argument(
        "--max-wheel-load-ratio",
        metavar="R",
        help="limit on the r.m.s. dynamic axle load over the static axle load, at every speed",
    )
    parser.add_argument(
        "--track",
        metavar="NAME",
        action="append",
        help="track spectrum or the A of eq. (23); repeatable: the worst track counts "
        "(default poor)",
    )
    parser.add_argument(
        "--index",
        default="nmv",
        choices=tuple(INDICES),
        help="comfort index to minimise (default nmv)",
    )
    parser.add_argument("--max-iter", metavar="N", default="100", help="solver iterations (100)")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument("--plot", metavar="FILE", help="write the before/after figure to FILE")
    add_model_option(parser, both=False)
    add_controller_options(parser)
    add_vehicle_options(parser)


def _params(raw: list[str]) -> dict[str, tuple[float, float]]:
    out = {}
    for item in raw:
        parts = item.split(":")
        if len(parts) != 3:
            raise InputError("--param", item, "must be NAME:LO:HI")
        name = parts[0].strip()
        try:
            lo, hi = float(parts[1]), float(parts[2])
        except ValueError:
            raise InputError("--param", item, "LO and HI must be numbers") from None
        if name in out:
            raise InputError("--param", item, f"gives {name} twice")
        out[name] = (lo, hi)
    return out


def _speeds(groups: list[list[str]]) -> list[float]:
    speeds = []
    for raw in (r for group in groups for r in group):
        if ":" in raw:
            values = parse_range(raw, name="--speed")
            speeds += [parse_speed(repr(v)) for v in values]
        else:
            speeds.append(parse_speed(raw))
    if not speeds:
        raise InputError("--speed", "", "must give at least one speed")
    return speeds


def _limit(option: str, raw: str | None) -> float | None:
    if raw is None:
        return None
    try:
        value = float(raw)
    except ValueError:
        raise InputError(option, raw, "must be a positive number") from None
    if not value > 0 or value == float("inf"):
        raise InputError(option, raw, "must be a positive, finite number")
    return value


def _tracks(raw: list[str] | None) -> list:
    from .common import track_argument

    if not raw:
        return ["poor"]
    out = []
    for item in raw:
        ns = argparse.Namespace(track=item, track_A=None)
        out.append(track_argument(ns))
    return out


def run(args: argparse.Namespace) -> int:
    vehicle = vehicle_from(args)
    params = _params(args.param)
    speeds = _speeds(args.speed)
    constraints = {}
    for key, option, raw in (
        ("stroke_rms_m", "--max-stroke", args.max_stroke),
        ("q_ratio", "--max-wheel-load-ratio", args.max_wheel_load_ratio),
    ):
        value = _limit(option, raw)
        if value is not None:
            constraints[key] = value
    at = None
    if args.at is not None:
        if args.region != "points":
            raise InputError("--at", args.at, "goes with --region points")
        at = [_point(p) for p in args.at.split(",") if p.strip()]
    try:
        max_iter = int(args.max_iter)
    except ValueError:
        raise InputError("--max-iter", args.max_iter, "must be a whole number") from None
    if max_iter < 1:
        raise InputError("--max-iter", args.max_iter, "must be at least 1")
    K, option = controller_argument(args, vehicle)
    if args.plot is not None:
        from ..io.figure import check_figure_path

        check_figure_path(args.plot, option="--plot")
    with option_names({**_OPTIONS, **({"controller": option} if K is not None else {})}):
        result = optimize(
            vehicle,
            params=params,
            speeds_kmh=speeds,
            region=args.region,
            at=at,
            index=args.index,
            track=_tracks(args.track),
            model=args.model,
            controller=K,
            constraints=constraints or None,
            max_iter=max_iter,
        )
    if args.plot is not None:
        from ..io.figure import save_figure

        save_figure(result.plot(), args.plot, option="--plot")
    if args.json:
        emit_json(result.to_dict())
    else:
        print(result.table())
    return 0


def _point(raw: str):
    raw = raw.strip()
    try:
        return float(raw)
    except ValueError:
        return raw
