"""The ``--skyhook C`` and ``--controller FILE`` options: one controller in the loop."""

from __future__ import annotations

import argparse
import math

from ..errors import InputError
from ..vehicle.params import Vehicle

__all__ = [
    "ACTUATOR_OPTIONS",
    "actuator_argument",
    "add_actuator_option",
    "add_controller_options",
    "controller_argument",
    "skyhook_argument",
]

ACTUATOR_OPTIONS = {
    "actuator_bandwidth": "--actuator-bandwidth",
    "actuator": "--actuator-bandwidth",
}
"""The library's names of the actuator model and the option that gives it."""


def add_controller_options(parser: argparse.ArgumentParser) -> None:
    """Add ``--skyhook C`` or ``--controller FILE``: a controller in the loop, one of the two.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    """
    active = parser.add_mutually_exclusive_group()
    active.add_argument(
        "--skyhook",
        metavar="C",
        help="skyhook on both secondary actuators, F_sec_i = -C v_pivot_i, C >= 0 in N·s/m",
    )
    active.add_argument(
        "--controller",
        metavar="FILE",
        help='controller JSON file {"A", "B", "C", "D", "inputs", "outputs"}, or a schedule '
        '{"schedule": [{"speed_kmh", "A", ...}, ...], "rule"} (see docs/active)',
    )
    add_actuator_option(parser)


def add_actuator_option(parser: argparse.ArgumentParser) -> None:
    """Add ``--actuator-bandwidth HZ``: each actuator's force lags its command, 1/(1 + s/ω_a).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    """
    parser.add_argument(
        "--actuator-bandwidth",
        metavar="HZ",
        help="actuator dynamics: each force follows its command through 1/(1 + s/(2π HZ))",
    )


def actuator_argument(args: argparse.Namespace) -> float | None:
    """The bandwidth of ``--actuator-bandwidth`` (Hz), or None for ideal actuators.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options of a command with :func:`add_actuator_option`.

    Returns
    -------
    float or None
    """
    raw = getattr(args, "actuator_bandwidth", None)
    if raw is None:
        return None
    try:
        value = float(raw)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise InputError("--actuator-bandwidth", raw, "must be a finite number > 0, Hz")
    return value


def skyhook_argument(raw: str) -> float:
    """The skyhook damping C of ``--skyhook`` (N·s/m).

    Parameters
    ----------
    raw : str
        The option's text.

    Returns
    -------
    float
        C, finite and >= 0.
    """
    try:
        value = float(raw)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value >= 0):
        raise InputError("--skyhook", raw, "must be a finite number C >= 0, N·s/m")
    return value


def controller_argument(args: argparse.Namespace, vehicle: Vehicle):
    """The controller of ``--skyhook`` / ``--controller`` and the option that gave it.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options of a command with :func:`add_controller_options`.
    vehicle : Vehicle
        The vehicle (checks a controller file's signal names).

    Returns
    -------
    controller : control.StateSpace, ScheduledController or None
        None without either option.
    option : str or None
        ``--skyhook`` or ``--controller``: the name a library error takes.
    """
    from ..active.controllers import skyhook
    from ..active.schedule import read_controller

    if args.skyhook is not None:
        return skyhook(skyhook_argument(args.skyhook)), "--skyhook"
    if args.controller is not None:
        option = "--controller"
        return read_controller(args.controller, vehicle=vehicle, option=option), option
    if actuator_argument(args) is not None:
        raise InputError(
            "--actuator-bandwidth", args.actuator_bandwidth, "needs --skyhook or --controller"
        )
    return None, None
