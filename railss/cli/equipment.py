"""``--equipment MASS:FREQ_HZ:ZETA:X``: suspended equipment items from the command line."""

from __future__ import annotations

from collections.abc import Callable

from ..errors import InputError
from ..vehicle.equipment import Equipment, parse_equipment_name
from ..vehicle.paramfile import merge_settings
from ..vehicle.params import Vehicle

__all__ = ["equipped_vehicle", "parse_equipment"]


def _number(text: str, item: str) -> float:
    try:
        value = float(item)
    except ValueError:
        raise InputError("--equipment", text, f"{item!r} is not a number") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise InputError("--equipment", text, f"{item!r} is not a finite number")
    return value


def parse_equipment(text: str) -> Equipment:
    """One ``--equipment MASS:FREQ_HZ:ZETA:X`` item.

    Parameters
    ----------
    text : str
        Mass (kg), mount frequency (Hz), damping ratio and position from the
        front end (m), colon-separated.

    Returns
    -------
    Equipment
        Checked on its own; the vehicle checks it against ``m_c`` and ``L``.

    Raises
    ------
    InputError
        Named ``--equipment``, with the rule broken.
    """
    parts = str(text).split(":")
    if len(parts) != 4:
        raise InputError("--equipment", text, "must be MASS:FREQ_HZ:ZETA:X (4 numbers)")
    values = [_number(text, p.strip()) for p in parts]
    try:
        return Equipment(*values)
    except InputError as exc:
        raise InputError("--equipment", text, f"{exc.name.split('.')[-1]} {exc.rule}") from None


def equipped_vehicle(
    values: dict, settings: list[str], texts, scale: Callable[[dict], dict] | None = None
) -> tuple[Vehicle, dict]:
    """Table 1 with a file's values, the ``--equipment`` items after the file's, and ``--set``.

    Parameters
    ----------
    values : dict
        The parameter file's table (:func:`railss.vehicle.paramfile.read_values`),
        its ``[[equipment]]`` as ``values["equipment"]``.
    settings : list of str
        The ``--set NAME=VALUE`` texts.
    texts : sequence of str
        The ``--equipment`` texts, in order.
    scale : callable, optional
        Applied to the merged values before the vehicle is built
        (``--scale-inertia``).

    Returns
    -------
    vehicle : Vehicle
    values : dict
        The values it was built from (for the notes on them).

    Raises
    ------
    InputError
        An item of ``--equipment`` that the vehicle refuses (heavier than the
        carbody, beyond ``L``) is named ``--equipment`` with its text; other
        errors keep their names.
    """
    items = [parse_equipment(text) for text in texts]
    first = len(values.get("equipment", ()))  # the file's items come first
    if items:
        values = {**values, "equipment": (*values.get("equipment", ()), *items)}
    values = merge_settings(values, settings)
    if scale is not None:
        values = scale(values)
    try:
        return Vehicle().replace(**values), values
    except InputError as exc:
        found = parse_equipment_name(exc.name)
        set_names = {t.partition("=")[0].strip() for t in settings or ()}
        if found is None or not first <= found[0] < first + len(items) or exc.name in set_names:
            raise
        raise InputError("--equipment", texts[found[0] - first], exc.rule) from None
