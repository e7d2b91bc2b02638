"""Parameter files (TOML) and ``NAME=VALUE`` overrides.

A parameter file is a flat TOML table whose keys are the public parameter
names of :class:`railss.vehicle.params.Vehicle` (plus the knobs ``zeta_c`` and
``zeta_b``), and an array of ``[[equipment]]`` tables, one per suspended
equipment item (:mod:`railss.vehicle.equipment`), each with its ``mass`` (kg),
``frequency_hz``, ``zeta`` and ``x`` (m from the front end).  A missing key
keeps its Table 1 value; without ``[[equipment]]`` there is none::

    # my_vehicle.toml
    EI = 2.5e9
    c_zc = 20000.0
    zeta_b = 0.15

    [[equipment]]       # a transformer under the centre, on 8 Hz mounts
    mass = 3000.0
    frequency_hz = 8.0
    zeta = 0.1
    x = 13.2
"""

from __future__ import annotations

import math
import os
import tomllib

from ..errors import ParameterError, ParameterFileError
from ..io.inputfile import read_input
from ..io.output import write_atomic
from .equipment import Equipment, as_equipment, parse_equipment_name
from .params import KNOB_PAIRS, KNOBS, PARAMETER_NAMES, Vehicle

__all__ = [
    "apply_settings",
    "merge_settings",
    "parse_setting",
    "read_values",
    "read_vehicle",
    "write_vehicle",
]


def read_values(path: str | os.PathLike, *, option: str | None = None) -> dict[str, float]:
    """The checked ``name: value`` table of a parameter file (not yet a Vehicle).

    Parameters
    ----------
    path : str or os.PathLike
        The TOML file; read with :func:`railss.io.inputfile.read_input` (a regular
        file, at most 64 MiB, UTF-8 with or without a byte-order mark).
    option : str, optional
        The command-line option that named the file (``--params``); every
        error names it.  Without it, errors name ``path``.

    Returns
    -------
    dict of str to float
        The file's entries, in the file's order; ``[[equipment]]`` as the
        entry ``equipment``, a tuple of :class:`~railss.vehicle.equipment.Equipment`.

    Raises
    ------
    InputError
        The file cannot be read, or is not a regular UTF-8 text file of
        reasonable size (see :func:`~railss.io.inputfile.read_input`).
    ParameterFileError
        The file is not valid TOML, holds a nested table, an unknown key, a
        non-number, or both a damper and its knob (``c_zc`` and ``zeta_c``,
        ``c_zb`` and ``zeta_b``), or an ``[[equipment]]`` table with a
        missing, unknown or bad entry (named ``equipment[<i>].<key>``, from
        1); the message names the file and the key.
    """
    text = read_input(path, option=option or "path", what="parameter file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterFileError(
            path, None, os.fspath(path), f"not a valid TOML file ({exc})", option=option
        ) from None
    for key, value in data.items():
        if key == "equipment":
            data[key] = _equipment_tables(path, value, option)
            continue
        if isinstance(value, dict):
            raise ParameterFileError(
                path, key, "[table]", "tables are not allowed; use a flat table", option=option
            )
        if key not in PARAMETER_NAMES and key not in KNOBS:
            known = ", ".join((*PARAMETER_NAMES, *KNOBS))
            raise ParameterFileError(
                path, key, value, f"unknown parameter; known: {known}", option=option
            )
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ParameterFileError(path, key, value, "must be a number", option=option)
        if key in KNOBS and KNOB_PAIRS[key] in data:
            raise ParameterFileError(
                path, key, value,
                f"{key} and {KNOB_PAIRS[key]} both given; {key} sets {KNOB_PAIRS[key]}, give one",
                option=option,
            )  # fmt: skip
    return dict(data)


def _equipment_tables(path, tables, option) -> tuple[Equipment, ...]:
    """The items of the ``[[equipment]]`` tables of a parameter file."""
    if not isinstance(tables, list) or not all(isinstance(t, dict) for t in tables):
        raise ParameterFileError(
            path, "equipment", tables, "must be an array of [[equipment]] tables", option=option
        )
    items = []
    for i, table in enumerate(tables, start=1):
        for key in ("mass", "frequency_hz", "zeta", "x"):
            value = table.get(key)
            if isinstance(value, bool) or not isinstance(value, int | float):
                rule = "missing" if key not in table else "must be a number"
                raise ParameterFileError(path, f"equipment[{i}].{key}", value, rule, option=option)
        for key in table:
            if key not in ("mass", "frequency_hz", "zeta", "x"):
                raise ParameterFileError(
                    path, f"equipment[{i}].{key}", table[key],
                    "unknown key; an item has mass, frequency_hz, zeta, x", option=option,
                )  # fmt: skip
        try:
            items.append(as_equipment([table])[0])
        except ParameterError as exc:
            field = exc.name.removeprefix("equipment.")
            raise ParameterFileError(
                path, f"equipment[{i}].{field}", exc.value, exc.rule, option=option
            ) from None
    return tuple(items)


def read_vehicle(
    path: str | os.PathLike, base: Vehicle | None = None, *, option: str | None = None
) -> Vehicle:
    """Read a vehicle from a TOML parameter file.

    Parameters
    ----------
    path : str or os.PathLike
        The TOML file (see :func:`read_values`).
    base : Vehicle, optional
        Values for the keys the file leaves out (default: Table 1).
    option : str, optional
        The command-line option that named the file, for the messages.

    Returns
    -------
    Vehicle
        ``base`` with the file's values.

    Raises
    ------
    InputError
        See :func:`read_values`.
    ParameterFileError
        See :func:`read_values`; also a value that breaks a rule of
        :class:`~railss.vehicle.params.Vehicle` (naming file and key).
    """
    base = Vehicle() if base is None else base
    values = read_values(path, option=option)
    try:
        return base.replace(**values)
    except ParameterError as exc:
        name = exc.name
        found = parse_equipment_name(name)
        if found is not None:  # an item checked on the vehicle: named as in the file
            name = f"equipment[{found[0] + 1}].{found[1]}"
        raise ParameterFileError(path, name, exc.value, exc.rule, option=option) from None


def write_vehicle(vehicle: Vehicle, path: str | os.PathLike) -> None:
    """Write all primary parameters to a TOML file (atomically: temp file, then rename).

    The target follows the rules of :func:`railss.io.output.check_output_file`; a
    target that breaks one, or a failed write, raises an
    :class:`~railss.errors.InputError` naming ``path``.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle; its :meth:`~railss.vehicle.params.Vehicle.to_dict` is
        written, then an ``[[equipment]]`` table per equipment item.
    path : str or os.PathLike
        The file; :func:`read_vehicle` reads it back to an equal vehicle.
    """
    lines = ["# railss vehicle parameters (SI units, per spring element as in eqs. 8-14)"]
    lines += [f"{name} = {value!r}" for name, value in vehicle.to_dict().items()]
    for item in vehicle.equipment:
        lines += ["", "[[equipment]]"]
        lines += [f"{key} = {value!r}" for key, value in item.to_dict().items()]
    write_atomic(path, "\n".join(lines) + "\n", option="path")


def parse_setting(text: str) -> tuple[str, float]:
    """Parse one ``NAME=VALUE`` override (``--set``).

    Parameters
    ----------
    text : str
        ``NAME=VALUE``: a public parameter name, a knob or an equipment
        parameter (``eq1_freq``, :mod:`railss.vehicle.equipment`), and a
        finite number.

    Returns
    -------
    tuple of (str, float)
        The name and the value.

    Raises
    ------
    ParameterError
        Naming ``--set`` for a malformed text or an unknown name, else the parameter.
    """
    name, sep, raw = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise ParameterError("--set", text, "must have the form NAME=VALUE")
    if name not in PARAMETER_NAMES and name not in KNOBS and parse_equipment_name(name) is None:
        known = ", ".join((*PARAMETER_NAMES, *KNOBS, "eq<i>_mass|freq|zeta|x"))
        raise ParameterError("--set", text, f"{name!r} is not a parameter; known: {known}")
    try:
        value = float(raw)
    except ValueError:
        raise ParameterError(name, raw, "must be a number") from None
    if not math.isfinite(value):
        raise ParameterError(name, raw, "must be finite")
    return name, value


def merge_settings(values: dict[str, float], settings: list[str] | None) -> dict[str, float]:
    """Add ``NAME=VALUE`` overrides to a table of values, in order.

    A later value wins, and a knob and its damper (``zeta_c``/``c_zc``,
    ``zeta_b``/``c_zb``) count as one slot, so ``--set zeta_c=0.3 --set
    c_zc=1000`` gives ``c_zc = 1000``.

    Parameters
    ----------
    values : dict of str to float
        The table so far (for example from :func:`read_values`); not changed.
    settings : list of str or None
        ``NAME=VALUE`` texts, in the order given (see :func:`parse_setting`).

    Returns
    -------
    dict of str to float
        A new table with the overrides applied.
    """
    out = dict(values)
    for text in settings or ():
        name, value = parse_setting(text)
        out.pop(name, None)
        out.pop(KNOB_PAIRS.get(name, ""), None)
        out[name] = value
    return out


def apply_settings(vehicle: Vehicle, settings: list[str] | None) -> Vehicle:
    """Apply ``NAME=VALUE`` overrides to a vehicle (see :func:`merge_settings`).

    Parameters
    ----------
    vehicle : Vehicle
        The starting vehicle.
    settings : list of str or None
        ``NAME=VALUE`` texts, in the order given.

    Returns
    -------
    Vehicle
        The changed copy (``vehicle`` itself when there is nothing to apply).
    """
    changes = merge_settings({}, settings)
    return vehicle.replace(**changes) if changes else vehicle
