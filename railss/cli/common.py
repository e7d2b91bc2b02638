"""Options and helpers shared by every ``railss`` command."""

from __future__ import annotations

import argparse
import contextlib
import math
import sys
from collections.abc import Iterator, Mapping

from ..engine import Engine
from ..errors import InputError
from ..progress import progress_enabled
from ..track.spectra import MAX_SPEED_KMH, MIN_SPEED_KMH, check_speed, track_constant
from ..track.standard import TRACK_ALIASES, TRACK_SPECTRA, track_spectrum
from ..vehicle.modaldata import MAX_BENDING, BeamCarbody, read_modal_file
from ..vehicle.paramfile import read_values, read_vehicle
from ..vehicle.params import Vehicle
from .equipment import equipped_vehicle
from .provenance import hold_notes, scale_inertia, vehicle_notes
from .ranges import parse_range

__all__ = [
    "ENGINE_OPTIONS",
    "POINT_OPTIONS",
    "add_engine_options",
    "add_model_option",
    "add_point_options",
    "add_speed_option",
    "add_track_options",
    "add_vehicle_options",
    "emit_json",
    "engine_from",
    "option_names",
    "parse_range",
    "parse_speed",
    "parse_values",
    "point_arguments",
    "speed_arguments",
    "track_argument",
    "vehicle_from",
]


ENGINE_OPTIONS = {"workers": "--workers", "scheduler": "--scheduler"}
"""Names of :class:`railss.engine.Engine` fields -> the options that set them."""


POINT_OPTIONS = {"point": "--at", "x": "--x"}
"""The library's names of the carbody points and the options that give them."""


@contextlib.contextmanager
def option_names(options: Mapping[str, str]) -> Iterator[None]:
    """Re-raise the library's :class:`InputError` under the option's name.

    Parameters
    ----------
    options : mapping of str to str
        Library parameter name -> command-line option (``"n_profile"`` ->
        ``"--profile-points"``).  Errors naming anything else pass unchanged.

    Yields
    ------
    None
        Run the library call inside the ``with`` block.
    """
    try:
        yield
    except InputError as exc:
        if exc.name not in options:
            raise
        raise InputError(options[exc.name], exc.value, exc.rule) from None


def add_engine_options(parser: argparse.ArgumentParser) -> None:
    """``--workers N`` (forked local processes) | ``--scheduler ADDRESS`` (a Dask cluster).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    """
    engine = parser.add_mutually_exclusive_group()
    engine.add_argument(
        "--workers",
        metavar="N",
        type=int,
        help="run on N local worker processes, forked from this one",
    )
    engine.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run on the Dask cluster at ADDRESS (e.g. tcp://host:8786)",
    )


def engine_from(args: argparse.Namespace, *, progress: bool | None = False) -> Engine:
    """The :class:`railss.engine.Engine` of ``--workers`` / ``--scheduler``.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed options of :func:`add_engine_options`.
    progress : bool or None
        Show a progress bar on stderr; ``None``: when stderr is a terminal
        (:func:`railss.progress.progress_enabled`).

    Returns
    -------
    Engine
        Serial without either option; its errors name the options.
    """
    with option_names(ENGINE_OPTIONS):
        return Engine(
            workers=getattr(args, "workers", None),
            scheduler=getattr(args, "scheduler", None),
            progress=progress_enabled(progress),
        )


def _finite(name: str, text: str, item: str) -> float:
    try:
        value = float(item)
    except ValueError:
        raise InputError(name, text, f"{item!r} is not a number") from None
    if not math.isfinite(value):
        raise InputError(name, value, "must be finite")
    return value


def parse_values(text: str, *, name: str = "--values") -> tuple[float, ...]:
    """Values from a comma-separated list such as ``"0.1,0.2,0.3"``.

    Parameters
    ----------
    text : str
        The option's text.
    name : str
        The option, for errors.

    Returns
    -------
    tuple of float
        The values, in the order given.

    Raises
    ------
    InputError
        For an empty item, or an item that is not a finite number.
    """
    items = [t.strip() for t in str(text).split(",")]
    if not items or any(t == "" for t in items):
        raise InputError(name, text, "must be a comma-separated list of numbers")
    return tuple(_finite(name, text, t) for t in items)


def add_vehicle_options(parser: argparse.ArgumentParser) -> None:
    """``--params FILE``, ``--set NAME=VALUE``, ``--equipment``, ``--modes FILE``, ``--bending N``.

    ``--set`` and ``--equipment MASS:FREQ_HZ:ZETA:X`` are repeatable.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    """
    group = parser.add_argument_group("vehicle")
    group.add_argument("--params", metavar="FILE", help="TOML parameter file (flat table)")
    group.add_argument(
        "--set",
        metavar="NAME=VALUE",
        action="append",
        default=[],
        help="override one parameter (or zeta_c, zeta_b, or an equipment item's eq1_mass, "
        "eq1_freq, eq1_zeta, eq1_x); repeatable, the later value wins",
    )
    group.add_argument(
        "--equipment",
        metavar="MASS:FREQ_HZ:ZETA:X",
        action="append",
        default=[],
        help="suspended equipment item: mass [kg], mount frequency [Hz], damping ratio, "
        "position from the front end [m]; repeatable, after the items of --params",
    )
    group.add_argument(
        "--scale-inertia",
        action="store_true",
        help="scale J_c (J_b) with a changed m_c (m_b): J = J_Table1 m / m_Table1, the same "
        "radius of gyration (without it a changed mass keeps Table 1's inertia)",
    )
    group.add_argument(
        "--modes",
        metavar="FILE",
        help="carbody modal data (TOML: frequency, damping, mass and shape of each mode) "
        "in place of the uniform beam",
    )
    group.add_argument(
        "--bending",
        metavar="N",
        help=f"the first N flexible carbody modes, a whole number from 0 to the modes the "
        f"carbody has: the beam's {MAX_BENDING} (default 2, the paper's) or the modes of "
        "--modes (default all of them); 0 is the rigid carbody",
    )


def add_model_option(
    parser: argparse.ArgumentParser, *, default: str = "flexible", both: bool = True
) -> None:
    """``--model``: the carbody model, with its choices and default in the help.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    default : str
        The model when the option is not given.
    both : bool
        Whether ``both`` (the flexible and the rigid carbody) is a choice.
    """
    choices = ("rigid", "flexible", "both") if both else ("rigid", "flexible")
    extra = "; 'both' gives the flexible and the rigid carbody" if both else ""
    parser.add_argument(
        "--model",
        choices=choices,
        default=default,
        help=f"carbody model: rigid, or flexible (free-free beam or --modes FILE){extra} "
        f"(default: {default})",
    )


def add_point_options(parser: argparse.ArgumentParser) -> None:
    """``--at front,centre,rear`` and repeatable ``--x METRES``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    """
    parser.add_argument(
        "--at",
        metavar="POINTS",
        action="append",
        help="named points, comma-separated: front, centre, rear (default: all three)",
    )
    parser.add_argument(
        "--x",
        metavar="METRES",
        action="append",
        help="position from the front end of the carbody, 0 <= x <= L; repeatable",
    )


def point_arguments(args: argparse.Namespace) -> tuple[list[str] | None, list[float] | None]:
    """The ``at`` and ``x`` lists from the point options (validated later against L).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    at : list of str or None
        The named points of ``--at``.
    x : list of float or None
        The positions of ``--x``, m.
    """
    at = None
    if args.at is not None:
        at = [p.strip() for item in args.at for p in item.split(",") if p.strip()]
        if not at:
            raise InputError("--at", ",".join(args.at), "must name front, centre or rear")
    xs = None
    if args.x is not None:
        xs = []
        for raw in args.x:
            try:
                value = float(raw)
            except ValueError:
                raise InputError("--x", raw, "must be a number of metres") from None
            xs.append(value)
    return at, xs


def add_track_options(parser: argparse.ArgumentParser, *, track_file: bool = False) -> None:
    """``--track NAME|A``, ``--track-A A`` or ``--track-file FILE`` (one of them; default poor).

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    track_file : bool
        Offer ``--track-file FILE`` (a measured track, :mod:`railss.track.measured`).
    """
    group = parser.add_mutually_exclusive_group()
    names = ", ".join([*TRACK_ALIASES, *TRACK_SPECTRA])
    group.add_argument(
        "--track",
        metavar="NAME",
        help=f"standard track spectrum: {names} (default poor), or the constant A of eq. (23)",
    )
    group.add_argument("--track-A", metavar="A", help="track constant A of eq. (23), rad·m")
    if track_file:
        group.add_argument(
            "--track-file",
            metavar="FILE",
            help="measured track: CSV of distance [m], vertical irregularity [m]",
        )


def track_argument(args: argparse.Namespace) -> float | str:
    """The track from ``--track`` / ``--track-A``: a registry name or the A of eq. (23).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    float or str
        A of eq. (23), rad·m (the poor track's by default, as a number), or a
        name of :data:`railss.track.spectra.TRACK_SPECTRA` (``poor`` and ``good`` as
        their A, as before); an InputError named ``--track`` for anything else.
    """
    if args.track_A is not None:
        try:
            value = float(args.track_A)
        except ValueError:
            raise InputError("--track-A", args.track_A, "must be a number A > 0 (rad·m)") from None
        try:
            return track_constant(value)
        except InputError as err:
            raise InputError("--track-A", args.track_A, err.rule) from None
    if args.track is None:
        return track_constant("poor")
    try:
        value = float(args.track)
    except ValueError:
        value = None
    if value is not None:
        try:
            return track_constant(value)
        except InputError as err:
            raise InputError("--track", args.track, err.rule) from None
    if args.track in TRACK_ALIASES:
        return track_constant(args.track)
    try:
        track_spectrum(args.track)
    except InputError as err:
        raise InputError("--track", args.track, err.rule) from None
    return args.track


def vehicle_from(args: argparse.Namespace) -> Vehicle:
    """The vehicle from ``--params``, ``--set`` (a later value wins), ``--modes`` and ``--bending``.

    Notes go to stderr when the command succeeds (:func:`railss.cli.provenance.vehicle_notes`,
    held until then): a value
    equal to a Table 1 total for its element count, a mass changed without
    its inertia; ``--scale-inertia`` scales the inertia with the mass.

    The file's values and the overrides are merged into one table and applied
    together, so a knob such as ``zeta_c`` always means the ratio with the
    final stiffness and mass, wherever it was given.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    Vehicle
        Table 1 with the file's values and the overrides applied, and its
        carbody: the modes of ``--modes`` (the first ``--bending``), or the
        uniform beam with ``--bending`` modes (2 by default); its equipment:
        the file's ``[[equipment]]`` items, then those of ``--equipment``
        (``--set eq<i>_...`` changes them, counted in that order).
    """
    values = {}
    if args.params is not None:
        read_vehicle(args.params, option="--params")  # errors in the file name the file
        values = read_values(args.params, option="--params")
    scaled = bool(getattr(args, "scale_inertia", False))
    texts = getattr(args, "equipment", None) or ()
    vehicle, values = equipped_vehicle(values, args.set, texts, scale_inertia if scaled else None)
    hold_notes(vehicle_notes(values, scaled=scaled))  # on stderr if the command succeeds
    carbody = _carbody(getattr(args, "modes", None), getattr(args, "bending", None))
    return vehicle if carbody is None else vehicle.replace(carbody=carbody)


def _carbody(modes: str | None, bending: str | None):
    """The carbody of ``--modes`` and ``--bending`` (``None``: the default beam)."""
    n = None
    if bending is not None:
        try:
            n = int(bending.strip())
        except ValueError:
            raise InputError("--bending", bending, "must be a whole number") from None
    with option_names({"n_bending": "--bending"}):
        if modes is not None:
            carbody = read_modal_file(modes, option="--modes")
            return BeamCarbody(0) if n == 0 else carbody.truncated(n)  # 0: a rigid carbody
        return None if n is None else BeamCarbody(n)


def add_speed_option(parser: argparse.ArgumentParser, *, required: bool = True) -> None:
    """``--speed KMH [KMH ...]``, repeatable: ``--speed 100 --speed 200`` or ``--speed 100 200``.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        The command's parser.
    required : bool
        Whether the command needs a speed.
    """
    parser.add_argument(
        "--speed",
        metavar="KMH",
        nargs="+",
        action="append",
        required=required,
        help=f"speed in km/h, {MIN_SPEED_KMH:g} <= v <= {MAX_SPEED_KMH:g}; repeatable",
    )


def speed_arguments(args: argparse.Namespace) -> list[float]:
    """The validated speeds (km/h) from :func:`add_speed_option`, in the order given.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options.

    Returns
    -------
    list of float
        The speeds, km/h.
    """
    return [parse_speed(raw) for group in args.speed or () for raw in group]


def parse_speed(raw: str) -> float:
    """A speed in km/h from the command line, checked by :func:`railss.track.spectra.check_speed`.

    Parameters
    ----------
    raw : str
        The option's text.

    Returns
    -------
    float
        The speed, km/h.
    """
    try:
        value = float(raw)
    except ValueError:
        raise InputError("--speed", raw, "must be a number of km/h") from None
    try:
        return check_speed(value, name="--speed")
    except InputError as err:
        raise InputError("--speed", raw, err.rule) from None


def emit_json(payload: object) -> None:
    """Print a JSON document on stdout.

    Parameters
    ----------
    payload : object
        A JSON-serialisable value, printed indented.
    """
    from ..io.output import json_text

    sys.stdout.write(json_text(payload))  # whole: nothing on stdout if a number is not finite
