"""The vehicle argument of railss's public functions: ``None`` means Table 1."""

from __future__ import annotations

from ..errors import InputError
from .params import Vehicle

__all__ = ["as_vehicle", "table1"]


def as_vehicle(vehicle: Vehicle | None) -> Vehicle:
    """The vehicle argument of the public functions: ``None`` means Table 1.

    Parameters
    ----------
    vehicle : Vehicle or None
        The argument as given.

    Returns
    -------
    Vehicle
        ``vehicle`` itself, or the Table 1 vehicle for ``None``.

    Raises
    ------
    InputError
        ``vehicle`` is neither ``None`` nor a :class:`~railss.vehicle.params.Vehicle`.
    """
    if vehicle is None:
        return Vehicle()
    if not isinstance(vehicle, Vehicle):
        raise InputError("vehicle", vehicle, "must be a railss.Vehicle")
    return vehicle


def table1() -> Vehicle:
    """The paper's reference vehicle (Table 1).

    Returns
    -------
    Vehicle
        ``Vehicle()``, every parameter at its Table 1 value.
    """
    return Vehicle()
