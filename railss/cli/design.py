"""``railss design lqg|skyhook``: controllers at a force budget, written to a controller file."""

from __future__ import annotations

import argparse
import math
import sys

from ..errors import InputError
from .common import (
    add_vehicle_options,
    emit_json,
    option_names,
    parse_range,
    parse_speed,
    vehicle_from,
)
from .controller import ACTUATOR_OPTIONS, actuator_argument, add_actuator_option

HELP = "design a controller at a force budget: a speed-scheduled LQG or a skyhook"

_OPTIONS = {
    **ACTUATOR_OPTIONS,
    "force_rms_target": "--force-rms",
    "measured": "--measured",
    "speeds_kmh": "--speed",
    "speed_kmh": "--speed",
    "rule": "--rule",
    "outside": "--outside",
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="design", metavar="KIND", parser_class=type(parser))
    sub.required = True
    lqg = sub.add_parser("lqg", help="LQG controllers scheduled on speed")
    lqg.add_argument(
        "--speed",
        required=True,
        metavar="LO:HI:N",
        help="design speeds, km/h: LO:HI:N (N evenly spaced, ends included), A,B,C or one speed",
    )
    lqg.add_argument(
        "--measured",
        metavar="SIGNALS",
        help="measured signals, comma-separated (default v_pivot1,v_pivot2,acc_front,"
        "acc_centre,acc_rear)",
    )
    lqg.add_argument(
        "--rule", choices=("nearest", "lower"), default="nearest",
        help="the controller between design speeds (default nearest)",
    )  # fmt: skip
    lqg.add_argument(
        "--outside", choices=("hold", "refuse"), default="hold",
        help="outside the scheduled speeds: hold the end design or refuse",
    )  # fmt: skip
    lqg.add_argument(
        "--structure", choices=("lqg", "best"), default="lqg",
        help="best: at each design speed the better of the LQG and the skyhook at the budget",
    )  # fmt: skip
    sky = sub.add_parser("skyhook", help="the skyhook gain whose busier actuator uses the budget")
    sky.add_argument("--speed", required=True, metavar="KMH", help="the speed, km/h")
    for p in (lqg, sky):
        p.add_argument("--force-rms", required=True, metavar="N",
                       help="r.m.s. force budget of the busier actuator, N")  # fmt: skip
        add_actuator_option(p)
        p.add_argument("--out", required=True, metavar="FILE.json",
                       help="the controller file, written whole or not at all")  # fmt: skip
        p.add_argument("--json", action="store_true", help="print JSON instead of a table")
        add_vehicle_options(p)
        p.set_defaults(_prog=p.prog)


def _force(raw: str) -> float:
    try:
        value = float(raw)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise InputError("--force-rms", raw, "must be a finite number > 0, N")
    return value


def _speeds(raw: str) -> list[float]:
    if ":" in raw:
        values = parse_range(raw, name="--speed")
    else:
        values = [v for v in raw.split(",") if v.strip()]
    return [parse_speed(str(v)) for v in values]


def _progress(total: int):
    """A tqdm bar on stderr when it is a terminal; else nothing."""
    if not sys.stderr.isatty():
        return None, None
    from tqdm import tqdm

    bar = tqdm(total=total, desc="design", unit="speed", file=sys.stderr, leave=False)
    return bar, lambda i, v: (bar.set_postfix_str(f"{v:g} km/h"), bar.update(1))


def _judge(vehicle, speeds, K, actuator) -> list[dict]:
    """Exact N_MV at the three points, the maximum along the carbody, forces, passive maximum."""
    from ..ride.comfort_index import comfort
    from ..ride.comfort_profile import comfort_profile

    res = comfort(vehicle, speeds, controller=K, actuator=actuator)
    out = []
    for i, v in enumerate(speeds):
        rows = res.rows[3 * i : 3 * i + 3]
        forces = [a for a in res.actuators if a.speed_kmh == v]
        prof = comfort_profile(vehicle, v, controller=K, actuator=actuator)
        passive = comfort_profile(vehicle, v).N_max
        out.append(
            {
                "speed_kmh": v,
                **{f"N_MV_{r.point}": r.N_MV for r in rows},
                "N_max": prof.N_max, "x_max": prof.x_max, "N_max_passive": passive,
                "forces_rms_N": {a.name: a.force_rms_N for a in forces},
            }
        )  # fmt: skip
    return out


def _table(title: str, designs: list[dict]) -> str:
    names = list(designs[0]["forces_rms_N"])
    head = f"{'speed [km/h]':>12} {'front':>7} {'centre':>7} {'rear':>7} {'N_max':>7} "
    head += f"{'x_max':>6} {'passive':>7} {'ratio':>6} " + " ".join(f"{n:>9}" for n in names)
    lines = [title, head]
    for d in designs:
        lines.append(
            f"{d['speed_kmh']:12.6g} {d['N_MV_front']:7.3f} {d['N_MV_centre']:7.3f} "
            f"{d['N_MV_rear']:7.3f} {d['N_max']:7.3f} {d['x_max']:6.2f} "
            f"{d['N_max_passive']:7.3f} {d['N_max'] / d['N_max_passive']:6.3f} "
            + " ".join(f"{d['forces_rms_N'][n]:9.1f}" for n in names)
        )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from ..active.controllers import skyhook
    from ..active.schedule import write_controller
    from ..io.output import check_output_file

    vehicle = vehicle_from(args)
    force = _force(args.force_rms)
    actuator = actuator_argument(args)
    check_output_file(args.out, "--out")  # before the designs
    if args.design == "skyhook":
        from ..design.schedule import skyhook_for_force

        speed = parse_speed(args.speed)
        with option_names(_OPTIONS):
            C = skyhook_for_force(vehicle, speed, force, actuator=actuator)
        K, speeds, info = skyhook(C), [speed], {"C": C}
        title = f"skyhook C = {C:.6g} N·s/m (force budget {force:g} N r.m.s.)"
    else:
        from ..design.lqg import DEFAULT_MEASURED
        from ..design.schedule import scheduled_lqg

        speeds = _speeds(args.speed)
        measured = DEFAULT_MEASURED
        if args.measured is not None:
            measured = tuple(s.strip() for s in args.measured.split(",") if s.strip())
        bar, progress = _progress(len(speeds))
        try:
            with option_names(_OPTIONS):
                K = scheduled_lqg(
                    vehicle, speeds, force_rms_target=force, measured=measured,
                    actuator=actuator, rule=args.rule, outside=args.outside, progress=progress,
                    structure=args.structure,
                )  # fmt: skip
        finally:
            if bar is not None:
                bar.close()
        speeds, info = list(K.speeds_kmh), {"rule": K.rule, "outside": K.outside}
        title = f"scheduled LQG, {len(speeds)} designs (force budget {force:g} N r.m.s.)"
    designs = _judge(vehicle, speeds, K, actuator)
    write_controller(K, args.out, option="--out")
    if args.json:
        emit_json({"controller": args.out, **info, "designs": designs})
    else:
        print(_table(title, designs))
        print(f"controller written to {args.out}")
    return 0
