"""``railss sweep``: N_MV, the critical point and the model error over a grid of cases.

``--index nmv,sperling,iso2631-1,iso2631-4`` adds the other comfort indices
(columns ``Wz``, ``a_w_iso2631_1``, ``a_w_iso2631_4``) and the critical point
by each (``critical_Wz``, ...); ``--duration T`` adds ``VDV``.

``--param NAME`` followed by ``--values a,b,c``, ``--range START:STOP:COUNT``
or ``--range START:STOP --step STEP`` adds an axis (a three-part range that
also reads as MATLAB's START:STEP:STOP is refused, :mod:`railss.cli.ranges`);
repeat for a grid (the first axis outermost, speed innermost).
Values may be negative (``--values -0.1,0``, ``--range -1:1:3``).
Cases whose vehicle is not physical are reported per row and summarised on
stderr; the exit status is then 3 (the results are still complete for the
other cases).
"""

from __future__ import annotations

import argparse
import re
import sys

from ..errors import InputError
from ..io.output import check_output_file, output_errors, write_atomic
from ..standards.indices import INDICES
from ..studies.sweep import sweep
from .common import (
    ENGINE_OPTIONS,
    add_engine_options,
    add_model_option,
    add_point_options,
    add_track_options,
    add_vehicle_options,
    engine_from,
    option_names,
    parse_range,
    parse_speed,
    parse_values,
    point_arguments,
    track_argument,
    vehicle_from,
)
from .controller import ACTUATOR_OPTIONS, actuator_argument, add_actuator_option
from .provenance import provenance

HELP = (
    "sweep parameters, speed or track A over a grid: N_MV (and Wz, ISO 2631 a_w, VDV), "
    "critical point, model error"
)

EXIT_FAILED_CASES = 3

_OPTION = {
    "param": "--param",
    "speeds_kmh": "--speed",
    "n_profile": "--profile-points",
    "x": "--x",
    "index": "--index",
    "duration": "--duration",
    **ENGINE_OPTIONS,
}
"""Names in the library's errors -> the options of this command."""


class _ParamAction(argparse.Action):
    def __call__(self, parser, namespace, values, option_string=None):
        axes = list(getattr(namespace, "axes", None) or [])
        axes.append([values, None, None])
        namespace.axes = axes


class _ValuesAction(argparse.Action):
    def __call__(self, parser, namespace, values, option_string=None):
        axes = list(getattr(namespace, "axes", None) or [])
        if not axes or axes[-1][1] is not None:
            parser.error(f"{option_string} must follow its --param NAME")
        axes[-1][1:] = [option_string, values]
        namespace.axes = axes


class _StepAction(argparse.Action):
    """``--step STEP`` after ``--range START:STOP``: the step of that range (once)."""

    def __call__(self, parser, namespace, values, option_string=None):
        axes = list(getattr(namespace, "axes", None) or [])
        if not axes or axes[-1][1] != "--range" or len(axes[-1]) > 3:
            parser.error(f"{option_string} must follow its --range START:STOP (once)")
        axes[-1] = [*axes[-1], values]
        namespace.axes = axes


# An argument that starts with a minus sign followed by a digit (or ".digit") is a
# value, not an option: argparse alone only accepts plain numbers such as "-0.1",
# not lists and ranges such as "-0.1,0" or "-1:1:3".
_NEGATIVE_VALUE = re.compile(r"^-\.?\d")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser._negative_number_matcher = _NEGATIVE_VALUE
    parser.set_defaults(axes=[])
    grid = parser.add_argument_group("grid (repeat --param for a grid)")
    grid.add_argument(
        "--param",
        metavar="NAME",
        action=_ParamAction,
        help="swept name: a vehicle parameter, zeta_c, zeta_b, speed_kmh, track_A or skyhook "
        "(the gain C of F_sec_i = -C v_pivot_i, N·s/m)",
    )
    grid.add_argument(
        "--values",
        metavar="A,B,C",
        action=_ValuesAction,
        help="comma-separated values of the last --param",
    )
    grid.add_argument(
        "--range",
        metavar="START:STOP:COUNT",
        action=_ValuesAction,
        help="COUNT evenly spaced values of the last --param, ends included "
        "(not MATLAB's START:STEP:STOP: a range that reads both ways is refused), "
        "or START:STOP with --step",
    )
    grid.add_argument(
        "--step",
        metavar="STEP",
        action=_StepAction,
        help="after --range START:STOP: the values START, START+STEP, ... up to STOP",
    )
    parser.add_argument(
        "--speed",
        metavar="KMH",
        nargs="+",
        action="append",
        help="speeds in km/h, 0.001 <= v <= 600: several after one --speed, or repeated "
        "(default 250; not with --param speed)",
    )
    add_model_option(parser, default="both")
    add_point_options(parser)
    add_track_options(parser)
    parser.add_argument(
        "--profile-points",
        metavar="N",
        type=int,
        default=265,
        help="grid points for the maximum of N_MV(x) along the carbody (0: skip it; default 265)",
    )
    parser.add_argument(
        "--index",
        metavar="NAMES",
        default="nmv",
        help=f"comfort indices, comma-separated: {', '.join(INDICES)} (default nmv); "
        "N_MV is always in the rows, each other index adds a column and its critical point",
    )
    parser.add_argument(
        "--duration",
        metavar="SECONDS",
        help="run length T, s: adds the vibration dose value VDV = (3T)^(1/4) a_w (Wk)",
    )
    out = parser.add_argument_group("output")
    out.add_argument("--csv", metavar="FILE", help="write the long table as CSV (atomically)")
    out.add_argument("--json", action="store_true", help="print JSON instead of a table")
    out.add_argument(
        "--plot",
        metavar="FILE",
        help="save a figure (.png, .pdf, .svg): N_MV against the first swept axis, or against "
        "the actuator force when skyhook is swept",
    )
    robust = parser.add_argument_group("robustness (a fixed controller over the vehicle axes)")
    robust.add_argument(
        "--controller",
        metavar="FILE",
        help="judge this controller or schedule file over the axes: N_MV, force, least "
        "damping ratio and status per case (axis load: a factor on m_c and J_c)",
    )
    add_actuator_option(robust)
    add_engine_options(parser)
    add_vehicle_options(parser)


def _run_robust(args, axes, speeds, at, xs, A, vehicle) -> int:
    """``--controller FILE``: the rows of :func:`railss.studies.robust.robust_sweep`."""
    from ..active.schedule import read_controller

    K = read_controller(args.controller, vehicle=vehicle, option="--controller")
    with option_names({**_OPTION, **ACTUATOR_OPTIONS}):
        result = sweep(
            axes, vehicle, speeds_kmh=speeds, models=args.model, at=at, x=xs, track=A,
            n_profile=args.profile_points or 265, controller=K,
            actuator=actuator_argument(args),
        )  # fmt: skip
    if args.csv is not None:
        with output_errors("--csv", args.csv):
            write_atomic(args.csv, result.to_pandas().to_csv(index=False))
    prov = provenance(args, vehicle, "sweep", models=args.model, method="covariance, closed loop")
    if args.json:
        prov.emit_json(result.to_dict())
    else:
        prov.print(result.table())
    return 0


def _axes(args: argparse.Namespace) -> list[tuple[str, tuple[float, ...]]]:
    axes = []
    for name, option, raw, *step in args.axes:
        if option is None:
            raise InputError("--param", name, "needs --values A,B,C or --range START:STOP:COUNT")
        if option == "--values":
            values = parse_values(raw)
        else:
            values = parse_range(raw, step=step[0] if step else None)
        axes.append((name, values))
    return axes


def _speeds(args: argparse.Namespace) -> list[float] | None:
    raw = [s for group in args.speed or () for s in group]
    return [parse_speed(s) for s in raw] if raw else None


_KEYS = ("name", "force_rms_N", "stroke_rms_m")

ACTUATOR_COLUMNS = ("F_sec1_rms_N", "F_sec2_rms_N", "d_sec1_rms_m", "d_sec2_rms_m")
"""CSV columns added by a skyhook sweep: r.m.s. force and stroke of each secondary actuator."""


def _skyhook_actuators(result, vehicle, track) -> dict:
    """ActuatorRows (F_sec1, F_sec2) per (case, model) of a sweep with a ``skyhook`` axis.

    On the sweep's track (any spectrum), or on each case's A when ``track_A`` is an axis.
    """
    from ..active.controllers import skyhook
    from ..ride.comfort_index import comfort

    failed = {f.case for f in result.failures}
    groups: dict = {}
    for case in result.cases:
        if case.index in failed:
            continue
        settings = dict(case.settings)
        C = settings.pop("skyhook")
        groups.setdefault((tuple(settings.items()), C, case.track_A), []).append(case)
    out = {}
    for (settings, C, A), cases in groups.items():
        v = vehicle.replace(**dict(settings)) if settings else vehicle
        speeds = [c.speed_kmh for c in cases]
        on = A if "track_A" in result.names else track
        res = comfort(v, speeds, models=result.models, track=on, controller=skyhook(C))
        by = {(a.model, a.speed_kmh, a.name): a for a in res.actuators}
        for c in cases:
            for m in result.models:
                out[c.index, m] = [by[m, c.speed_kmh, n] for n in ("F_sec1", "F_sec2")]
    return out


def _actuator_csv(result, actuators) -> str:
    """The sweep's CSV with the columns of :data:`ACTUATOR_COLUMNS` appended."""
    lines = result.to_csv().splitlines()
    out = [lines[0] + "," + ",".join(ACTUATOR_COLUMNS)]
    for line, rec in zip(lines[1:], result.records(), strict=True):
        rows = actuators.get((rec["case"], rec["model"]))
        cells = [""] * 4
        if rows:
            cells = [repr(r.force_rms_N) for r in rows] + [repr(r.stroke_rms_m) for r in rows]
        out.append(line + "," + ",".join(cells))
    return "\n".join(out) + "\n"


def _plot(result, actuators, path: str) -> None:
    from ..io.figure import save_figure

    if actuators is None:
        ax = result.plot()
    else:
        from ..plots.active import plot_skyhook_sweep

        busier = {k: max(r.force_rms_N for r in rows) for k, rows in actuators.items()}
        ax = plot_skyhook_sweep(result, busier)
    save_figure(ax.figure, path, option="--plot", dpi=110)


def _duration(args: argparse.Namespace) -> float | None:
    if args.duration is None:
        return None
    try:
        return float(args.duration)
    except ValueError:
        raise InputError("--duration", args.duration, "must be a number of seconds") from None


def run(args: argparse.Namespace) -> int:
    axes = _axes(args)
    speeds = _speeds(args)
    at, xs = point_arguments(args)
    A = track_argument(args)
    duration = _duration(args)
    if args.csv is not None:  # before the sweep: a bad name must not cost the whole run
        check_output_file(args.csv, "--csv")
    if args.plot is not None:
        from ..io.figure import check_figure_path

        check_figure_path(args.plot, "--plot")
    if args.controller is not None:
        return _run_robust(args, axes, speeds, at, xs, A, vehicle_from(args))
    if args.actuator_bandwidth is not None:
        raise InputError("--actuator-bandwidth", args.actuator_bandwidth, "needs --controller")
    engine = engine_from(args, progress=None)  # a bar when stderr is a terminal
    vehicle = vehicle_from(args)
    with option_names(_OPTION):
        result = sweep(
            axes,
            vehicle,
            speeds_kmh=speeds,
            models=args.model,
            at=at,
            x=xs,
            track=A,
            n_profile=args.profile_points,
            index=args.index,
            duration=duration,
            engine=engine,
        )
    actuators = _skyhook_actuators(result, vehicle, A) if "skyhook" in result.names else None
    if args.csv is not None:
        with output_errors("--csv", args.csv):
            if actuators is None:
                result.to_csv(args.csv)
            else:
                write_atomic(args.csv, _actuator_csv(result, actuators))
    if args.plot is not None:
        _plot(result, actuators, args.plot)
    prov = provenance(args, vehicle, "sweep", models=result.models, method=result.method)
    if args.json:
        data = result.to_dict()
        if actuators is not None:
            data["actuators"] = [
                {"case": case, "model": model, **{k: r.to_dict()[k] for k in _KEYS}}
                for (case, model), rows in actuators.items()
                for r in rows
            ]
        prov.emit_json(data)
    elif args.csv is not None:
        n_cases = len(result.grid)  # counted from the arrays: no row object is built
        prov.print(f"{len(result)} rows ({n_cases} cases) written to {args.csv}")
    else:
        prov.print(result.table(failures=False))
    summary = result.failure_summary()
    if summary:
        print(summary, file=sys.stderr)
        return EXIT_FAILED_CASES
    return 0
