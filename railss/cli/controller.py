"""The ``--skyhook C`` and ``--controller FILE`` options: one controller in the loop."""

from __future__ import annotations

import argparse
import math

from ..errors import InputError
from ..vehicle.params import Vehicle

__all__ = ["add_controller_options", "controller_argument", "skyhook_argument"]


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
        help='controller JSON file {"A", "B", "C", "D", "inputs", "outputs"} (see docs/active)',
    )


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
    controller : control.StateSpace or None
        None without either option.
    option : str or None
        ``--skyhook`` or ``--controller``: the name a library error takes.
    """
    from ..active.controllers import controller_from_file, skyhook

    if args.skyhook is not None:
        return skyhook(skyhook_argument(args.skyhook)), "--skyhook"
    if args.controller is not None:
        option = "--controller"
        return controller_from_file(args.controller, vehicle=vehicle, option=option), option
    return None, None
