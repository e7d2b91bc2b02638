r"""Suspended equipment: masses on tuned mounts under the carbody, and their parameter names.

An equipment item (a transformer, a converter, a tank) of mass ``m`` hangs on
mounts tuned to the natural frequency ``f`` (Hz, as on a rigid base) with the
damping ratio ``ζ``, at the position ``x`` from the front end.  Its mount is a
spring and a damper in parallel,

.. math::  k_e = m\,(2\pi f)^2, \qquad c_e = 2\,\zeta\,m\,(2\pi f),

between the item's absolute vertical displacement ``z_e`` and the carbody
deflection ``w(x)`` of eq. (1).  The items of a vehicle are the tuple
``Vehicle(equipment=(...))`` (:class:`railss.vehicle.params.Vehicle`); the mass
``m`` comes on top of the carbody's own ``m_c``.

Each continuous parameter of item ``i`` (counted from 1, in the order given)
has a name, for sweeps, gradients and optimisers: ``eq<i>_mass`` (kg),
``eq<i>_freq`` (Hz), ``eq<i>_zeta`` (-) and ``eq<i>_x`` (m), for example
``vehicle.replace(eq1_freq=8.0)``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, replace

from ..errors import InputError, ParameterError
from ..realvalue import finite_real

__all__ = [
    "EQUIPMENT_FIELDS",
    "FREQUENCY_RANGE_HZ",
    "ZETA_MAX",
    "Equipment",
    "as_equipment",
    "check_equipment",
    "equipment_name",
    "equipment_parameters",
    "equipment_replace",
    "parameter_value",
    "parse_equipment_name",
    "static_axle_loads",
]

G = 9.81
"""The acceleration of gravity of the static axle loads, m/s²."""

FREQUENCY_RANGE_HZ = (0.1, 100.0)
"""The mount frequencies an item may have, Hz (both included).

Below 0.1 Hz an item hangs on no mount a railway vehicle has; above 100 Hz it
is rigidly fixed, and its mode lies far above the band of the comfort
weightings (0.5-80 Hz), where it is only a wrong unit.
"""

ZETA_MAX = 10.0
"""The largest damping ratio of a mount: far beyond critical, nearly a rigid link."""

EQUIPMENT_FIELDS = {"mass": "mass", "freq": "frequency_hz", "zeta": "zeta", "x": "x"}
"""The short name of each continuous parameter of an item (``eq1_freq``) -> its field."""

_UNITS = {"mass": "kg", "frequency_hz": "Hz", "zeta": "", "x": "m"}
_NAME = re.compile(r"eq([1-9][0-9]*)_(mass|freq|zeta|x)\Z")


@dataclass(frozen=True)
class Equipment:
    """One item of under-frame equipment on its mounts.

    Parameters
    ----------
    mass : float
        Mass of the item, kg, > 0 (on top of the carbody's ``m_c``; at most
        ``m_c``, checked by the vehicle).
    frequency_hz : float
        Natural frequency of the item on its mounts as on a rigid base, Hz,
        within :data:`FREQUENCY_RANGE_HZ`.
    zeta : float
        Damping ratio of the mounts, 0 <= zeta <= :data:`ZETA_MAX`.
    x : float
        Position of the mounts from the front end of the carbody, m, 0 <= x
        (<= L, checked by the vehicle).

    Raises
    ------
    ParameterError
        A value that is not a finite real number or breaks its rule, named
        ``equipment.<field>``.
    """

    mass: float
    frequency_hz: float
    zeta: float
    x: float

    def __post_init__(self) -> None:
        low, high = FREQUENCY_RANGE_HZ
        rules = {
            "mass": (lambda v: v > 0, "must be > 0 (kg)"),
            "frequency_hz": (
                lambda v: low <= v <= high,
                f"must lie between {low:g} and {high:g} Hz",
            ),
            "zeta": (lambda v: 0 <= v <= ZETA_MAX, f"must satisfy 0 <= zeta <= {ZETA_MAX:g}"),
            "x": (lambda v: v >= 0, "must be >= 0 (m from the front end)"),
        }
        for name, (ok, rule) in rules.items():
            value = finite_real(f"equipment.{name}", getattr(self, name)) + 0.0
            if not ok(value):
                raise ParameterError(f"equipment.{name}", value, rule)
            object.__setattr__(self, name, value)

    @property
    def omega(self) -> float:
        """Natural angular frequency on a rigid base ``2 π f``, rad/s."""
        return 2 * math.pi * self.frequency_hz

    @property
    def stiffness(self) -> float:
        """Mount stiffness ``k_e = m (2 π f)²``, N/m."""
        return self.mass * self.omega**2

    @property
    def damping(self) -> float:
        """Mount damping ``c_e = 2 ζ m (2 π f)``, N·s/m."""
        return 2 * self.zeta * self.mass * self.omega

    def to_dict(self) -> dict[str, float]:
        """The item as plain data (the ``[[equipment]]`` table of a parameter file).

        Returns
        -------
        dict of str to float
            ``{"mass", "frequency_hz", "zeta", "x"}``, SI.
        """
        return {
            "mass": self.mass,
            "frequency_hz": self.frequency_hz,
            "zeta": self.zeta,
            "x": self.x,
        }


def as_equipment(items: object) -> tuple[Equipment, ...]:
    """The equipment argument of a vehicle as a tuple of :class:`Equipment`.

    Parameters
    ----------
    items : iterable
        Each an :class:`Equipment`, a mapping with the keys ``mass``,
        ``frequency_hz``, ``zeta`` and ``x``, or a sequence of those four
        numbers in that order; ``None`` or empty for none.

    Returns
    -------
    tuple of Equipment

    Raises
    ------
    ParameterError
        Named ``equipment`` for an argument of another shape, or
        ``equipment.<field>`` for a bad value.
    """
    if items is None:
        return ()
    if isinstance(items, Equipment | Mapping | str | bytes):
        raise ParameterError(
            "equipment", items, "must be a tuple of railss.Equipment items (one item: (item,))"
        )
    try:
        listed = list(items)  # type: ignore[call-overload]
    except TypeError:
        raise ParameterError(
            "equipment", items, "must be a tuple of railss.Equipment items"
        ) from None
    out = []
    for item in listed:
        if isinstance(item, Equipment):
            out.append(item)
        elif isinstance(item, Mapping):
            unknown = sorted(set(item) - set(_UNITS))
            missing = [k for k in _UNITS if k not in item]
            if unknown or missing:
                rule = f"has the unknown key {unknown[0]!r}" if unknown else f"lacks {missing[0]!r}"
                raise ParameterError(
                    "equipment", dict(item), f"{rule}; an item has mass, frequency_hz, zeta, x"
                )
            out.append(Equipment(**item))
        elif isinstance(item, tuple | list) and len(item) == 4:
            out.append(Equipment(*item))
        else:
            raise ParameterError(
                "equipment",
                item,
                "each item must be a railss.Equipment(mass, frequency_hz, zeta, x)",
            )
    return tuple(out)


def check_equipment(items: tuple[Equipment, ...], m_c: float, L: float) -> None:
    """The rules an item obeys on its vehicle: ``mass <= m_c`` in all, ``x <= L``.

    Parameters
    ----------
    items : tuple of Equipment
    m_c : float
        Carbody mass, kg.
    L : float
        Carbody length, m.

    Raises
    ------
    ParameterError
        Named ``eq<i>_mass`` or ``eq<i>_x``: an item heavier than the
        carbody, items heavier than the carbody together, or an item beyond
        the rear end.
    """
    total = 0.0
    for i, item in enumerate(items, start=1):
        if item.mass > m_c:
            raise ParameterError(
                f"eq{i}_mass", item.mass, f"must be <= the carbody mass m_c = {m_c:g} kg"
            )
        total += item.mass
        if total > m_c:
            raise ParameterError(
                f"eq{i}_mass",
                item.mass,
                f"makes the equipment {total:g} kg in all: it must be <= m_c = {m_c:g} kg",
            )
        if item.x > L:
            raise ParameterError(f"eq{i}_x", item.x, f"must satisfy 0 <= x <= L = {L:g} m")


def parse_equipment_name(name: str) -> tuple[int, str] | None:
    """The item (0-based) and field of a parameter name such as ``eq2_freq``.

    Parameters
    ----------
    name : str

    Returns
    -------
    (int, str) or None
        ``(1, "frequency_hz")`` for ``eq2_freq``; ``None`` for a name of
        another form.
    """
    found = _NAME.match(name) if isinstance(name, str) else None
    if found is None:
        return None
    return int(found.group(1)) - 1, EQUIPMENT_FIELDS[found.group(2)]


def equipment_name(index: int, field: str) -> str:
    """The parameter name of an item's field: ``equipment_name(0, "frequency_hz")`` is ``eq1_freq``.

    Parameters
    ----------
    index : int
        The item, 0-based.
    field : str
        ``mass``, ``frequency_hz``, ``zeta`` or ``x``.

    Returns
    -------
    str
    """
    short = {v: k for k, v in EQUIPMENT_FIELDS.items()}[field]
    return f"eq{index + 1}_{short}"


def _item(items: tuple[Equipment, ...], name: str, value: object) -> tuple[int, str]:
    """The item and field of an equipment parameter name, refused unless the vehicle has it."""
    found = parse_equipment_name(name)
    if found is None:
        raise ParameterError(
            name, value, "is not a parameter; an equipment parameter is eq<i>_mass|freq|zeta|x"
        )
    if found[0] >= len(items):
        raise ParameterError(
            name, value, f"names equipment item {found[0] + 1}: the vehicle has {len(items)}"
        )
    return found


def equipment_replace(items: tuple[Equipment, ...], changes: Mapping[str, object]) -> tuple:
    """The items with some parameters changed by name (``{"eq1_freq": 8.0}``).

    Parameters
    ----------
    items : tuple of Equipment
    changes : mapping of str to float
        New values by :func:`equipment_name`.

    Returns
    -------
    tuple of Equipment
        New items, validated (:class:`Equipment`).

    Raises
    ------
    ParameterError
        Naming the parameter: a name of another form, an item the vehicle
        does not have, or a bad value.
    """
    out = list(items)
    for name, value in changes.items():
        index, field = _item(items, name, value)
        try:
            out[index] = replace(out[index], **{field: value})
        except ParameterError as exc:
            raise ParameterError(name, exc.value, exc.rule) from None
    return tuple(out)


def equipment_parameters(vehicle) -> dict[str, float]:
    """Every equipment parameter of a vehicle by name: ``{"eq1_mass": ..., "eq1_freq": ...}``.

    Parameters
    ----------
    vehicle : Vehicle

    Returns
    -------
    dict of str to float
        Four entries per item (mass kg, frequency Hz, damping ratio, x m), in
        the items' order.
    """
    return {
        equipment_name(i, field): getattr(item, field)
        for i, item in enumerate(vehicle.equipment)
        for field in EQUIPMENT_FIELDS.values()
    }


def _check_vehicle(vehicle: object) -> None:
    """A vehicle by what this module reads of it (:mod:`railss.vehicle.params` imports this one)."""
    if not all(hasattr(vehicle, a) for a in ("m_c", "m_b", "L", "a_c", "equipment", "to_dict")):
        raise InputError("vehicle", vehicle, "must be a railss.Vehicle")


def parameter_value(vehicle, name: str) -> float:
    """The value of any continuous parameter of a vehicle, by name.

    The counterpart of ``vehicle.replace(**{name: value})``.

    Parameters
    ----------
    vehicle : Vehicle
    name : str
        A public parameter (:data:`railss.vehicle.params.PARAMETER_NAMES`), a
        knob (``zeta_c``, ``zeta_b``) or an equipment parameter
        (``eq<i>_mass``, ``eq<i>_freq``, ``eq<i>_zeta``, ``eq<i>_x``).

    Returns
    -------
    float
        SI (Hz for ``eq<i>_freq``).

    Raises
    ------
    ParameterError
        For an unknown name or an item the vehicle does not have.
    """
    _check_vehicle(vehicle)
    if not isinstance(name, str):
        raise ParameterError("name", name, "must be the name of a parameter (a str)")
    if name in vehicle.to_dict() or name in ("zeta_c", "zeta_b"):
        return float(getattr(vehicle, name))
    index, field = _item(vehicle.equipment, name, name)
    return getattr(vehicle.equipment[index], field)


def static_axle_loads(vehicle, g: float = G) -> tuple[float, float, float, float]:
    r"""The static load on each axle, N, with the share of the equipment.

    By statics: the carbody (its weight ``m_c g`` at the centre, each item's
    ``m g`` at its ``x``) rests on the two pivots at ``x = L/2 ∓ a_c``; each
    bogie (its weight ``m_b g`` at the pivot) on its two axles, ``a_b`` either
    side.  An item at ``s = L/2 - x`` ahead of the centre puts
    ``m g (1/2 + s / (2 a_c))`` on the front pivot and the rest on the rear
    one (an item outside the pivots lifts the far one).  Without equipment
    each axle carries ``(m_c/2 + m_b) g / 2``.

    Parameters
    ----------
    vehicle : Vehicle
    g : float
        Acceleration of gravity, m/s² (:data:`G`).

    Returns
    -------
    tuple of float
        Axles 1 to 4 (1 leads: the front axle of bogie 1).
    """
    _check_vehicle(vehicle)
    g = finite_real("g", g, error=InputError)
    if not 0 < g <= 1e3:
        raise InputError("g", g, "must be an acceleration from 0 (excluded) to 1000 m/s²")
    front = rear = vehicle.m_c * g / 2
    for item in vehicle.equipment:
        share = 0.5 + (vehicle.L / 2 - item.x) / (2 * vehicle.a_c)
        front += item.mass * g * share
        rear += item.mass * g * (1 - share)
    bogie = vehicle.m_b * g
    return ((front + bogie) / 2,) * 2 + ((rear + bogie) / 2,) * 2
