"""The grid of a study: which names can be swept, the cases of their product, their vehicles.

A *case* is one combination of swept values: the vehicle parameters (and the
damping-ratio knobs ``zeta_c``, ``zeta_b`` of eq. 32) that differ from the base
vehicle, the speed and the track constant A of eq. (23).

A grid of a million cases is held as a :class:`CaseTable`, one array per
column, not as a million :class:`Case` objects; slices of it are the compact
chunks that workers receive.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..realvalue import finite_real
from ..track.excitation import track_A
from ..track.spectra import as_speeds, check_speed, track_constant
from ..vehicle.equipment import parameter_value, parse_equipment_name
from ..vehicle.modaldata import ModalCarbody
from ..vehicle.params import KNOB_PAIRS, KNOBS, PARAMETER_NAMES, Vehicle, parameter_range

__all__ = [
    "ALIASES",
    "SWEEPABLE",
    "Case",
    "CaseFailure",
    "CaseTable",
    "axis_items",
    "check_equipment_axes",
    "grid_axes",
    "make_cases",
    "normalise_axes",
    "real_number",
]

SWEEPABLE: tuple[str, ...] = (*PARAMETER_NAMES, *KNOBS, "speed_kmh", "track_A", "skyhook")
"""Names that can be swept: the vehicle parameters, zeta_c, zeta_b, speed, track A and
``skyhook``, the gain C >= 0 (N·s/m) of :func:`railss.active.controllers.skyhook` at the pivots;
besides these, an equipment item's ``eq<i>_mass``, ``eq<i>_freq``, ``eq<i>_zeta`` and
``eq<i>_x`` (:mod:`railss.vehicle.equipment`), checked on the base vehicle."""

ALIASES = {"speed": "speed_kmh", "A": "track_A"}
"""Short names accepted for the speed and track axes."""


def real_number(name: str, value: object) -> float:
    """A finite float from a real number (any real scalar :func:`~railss.realvalue.as_real` takes).

    Parameters
    ----------
    name : str
        The name the error gives the value.
    value : object
        The value to check: an ``int``, ``float``, :class:`~fractions.Fraction`,
        :class:`~decimal.Decimal` or numpy real scalar (not a bool).

    Returns
    -------
    float
        ``value`` as a float.

    Raises
    ------
    InputError
        For anything but a finite real number (an ``int`` too large for a
        float is not finite).
    """
    return finite_real(name, value, error=InputError)


_AXES_RULE = "must be a mapping of names to values or a sequence of (name, values) pairs"


def _is_0d(value: object) -> bool:
    """A 0-d array: iterable by its type, yet no sequence."""
    return isinstance(value, np.ndarray) and value.ndim == 0


def axis_items(axes: object) -> list:
    """The items of an ``axes`` argument, unchecked: ``[(name, values), ...]``.

    Parameters
    ----------
    axes : mapping, iterable of (name, values) or None
        As for :func:`make_cases`.

    Returns
    -------
    list
        The mapping's items, or the iterable's elements (``[]`` for ``None``).

    Raises
    ------
    InputError
        Named ``axes`` for a string or anything that is neither a mapping
        nor an iterable.
    """
    if axes is None:
        return []
    if isinstance(axes, Mapping):
        return list(axes.items())
    if isinstance(axes, str | bytes) or not isinstance(axes, Iterable) or _is_0d(axes):
        raise InputError("axes", axes, _AXES_RULE)
    return list(axes)


def check_equipment_axes(vehicle: Vehicle, names: Iterable[str]) -> None:
    """Refuse a swept equipment item (``eq<i>_...``) that the base vehicle lacks.

    Parameters
    ----------
    vehicle : Vehicle
        The base vehicle.
    names : iterable of str
        The swept names.

    Raises
    ------
    InputError
        Named ``param``, with the rule of
        :func:`railss.vehicle.equipment.parameter_value`.
    """
    for name in names:
        if name.startswith("eq"):
            try:
                parameter_value(vehicle, name)
            except InputError as exc:
                raise InputError("param", name, exc.rule) from None


@dataclass(frozen=True)
class Case:
    """One case of a study.

    Parameters
    ----------
    index : int
        Position in the grid (0-based, first axis outermost).
    settings : tuple of (name, value)
        The swept vehicle parameters (and zeta_c, zeta_b) of this case.
    speed_kmh : float
        Running speed, km/h.
    track_A : float
        Track constant A of eq. (23), rad·m.
    """

    index: int
    settings: tuple[tuple[str, float], ...]
    speed_kmh: float
    track_A: float

    def describe(self) -> str:
        """The case as text.

        Returns
        -------
        str
            ``name=value`` pairs, comma-separated, speed and track last.
        """
        items = [f"{k}={v:g}" for k, v in self.settings]
        items += [f"speed_kmh={self.speed_kmh:g}", f"track_A={self.track_A:g}"]
        return ", ".join(items)


@dataclass(frozen=True)
class CaseFailure:
    """A case that failed: its index, description and error message.

    Parameters
    ----------
    case : int
        Index of the case in the grid.
    description : str
        The case's settings, as :meth:`railss.studies.cases.Case.describe` gives them.
    error : str
        Why it failed.
    """

    case: int
    description: str
    error: str


def normalise_axes(axes, extra: tuple[str, ...] = ()) -> list[tuple[str, tuple[float, ...]]]:
    """The axes of a grid, checked: ``[(name, values), ...]`` with float values.

    Parameters
    ----------
    axes : mapping, iterable of (name, values) or None
        As for :func:`make_cases`.
    extra : tuple of str
        Names accepted besides :data:`SWEEPABLE` and the equipment items
        (``load`` in :func:`railss.studies.robust.robust_sweep`).

    Returns
    -------
    list of (str, tuple of float)
        Each axis under its full name (:data:`ALIASES` resolved), its values
        finite floats.

    Raises
    ------
    InputError
        For an ``axes`` of the wrong kind, an axis that is not a (name,
        values) pair, an unknown or repeated name, an empty axis or a value
        that is not a finite real number, a speed out of range or a
        non-positive A.
    """
    out: list[tuple[str, tuple[float, ...]]] = []
    seen = set()
    for item in axis_items(axes):
        try:
            raw_name, raw_values = item
        except (TypeError, ValueError):
            raise InputError("axes", item, "each axis must be a (name, values) pair") from None
        if not isinstance(raw_name, str):
            raise InputError("param", raw_name, "must be the name of a parameter (a str)")
        name = ALIASES.get(raw_name, raw_name)
        if name not in (*SWEEPABLE, *extra) and parse_equipment_name(name) is None:
            known = ", ".join((*SWEEPABLE, *extra, "eq<i>_mass|freq|zeta|x"))
            raise InputError("param", raw_name, f"cannot be swept; known: {known}")
        if name in seen:
            raise InputError("param", raw_name, "is swept twice")
        twin = KNOB_PAIRS.get(name)
        if twin in seen:  # the knob sets the damper: the later one would win silently
            rule = f"cannot be swept with {twin}: both set the same damper (eq. 32); sweep one"
            raise InputError("param", raw_name, rule)
        seen.add(name)
        single = isinstance(raw_values, np.ndarray) and raw_values.ndim == 0
        if single or isinstance(raw_values, str | bytes) or not isinstance(raw_values, Iterable):
            values = (raw_values,)
        else:
            values = tuple(np.asarray(list(raw_values), dtype=object).ravel().tolist())
        if not values:
            raise InputError(name, raw_values, "needs at least one value")
        values = tuple(real_number(name, v) for v in values)
        if name == "speed_kmh":
            values = tuple(check_speed(v) for v in values)
        elif name == "track_A":
            values = tuple(track_constant(v) for v in values)
        elif name == "skyhook" and min(values) < 0:
            raise InputError(name, min(values), "must be a gain C >= 0, N·s/m")
        out.append((name, values))
    return out


def grid_axes(
    axes: Mapping[str, Iterable[float]] | Iterable[tuple[str, Iterable[float]]] | None = None,
    *,
    speeds_kmh: float | Iterable[float] | None = None,
    track="poor",
) -> tuple[tuple[str, tuple[float, ...]], ...]:
    """Every axis of a grid, checked, with the speed and track axes added.

    Parameters
    ----------
    axes, speeds_kmh, track
        As for :func:`make_cases`.

    Returns
    -------
    tuple of (name, values)
        Every axis, speed and track included, in grid order (the last axis
        innermost; the speed and the track are appended when not swept).

    Raises
    ------
    InputError
        As for :func:`make_cases`.
    """
    full = normalise_axes(axes)
    names = [n for n, _ in full]
    if "speed_kmh" in names and speeds_kmh is not None:
        raise InputError(
            "speeds_kmh", speeds_kmh, "the speed is given twice: speed_kmh is also a swept axis"
        )
    if "speed_kmh" not in names:
        if speeds_kmh is None:
            speeds_kmh = 250.0
        full.append(("speed_kmh", tuple(as_speeds(speeds_kmh))))
    if "track_A" not in names:
        full.append(("track_A", (track_A(track),)))  # NaN for a spectrum of another form
    return tuple(full)


def make_cases(
    axes: Mapping[str, Iterable[float]] | Iterable[tuple[str, Iterable[float]]] | None = None,
    *,
    speeds_kmh: float | Iterable[float] | None = None,
    track="poor",
) -> tuple[tuple[tuple[str, tuple[float, ...]], ...], tuple[Case, ...]]:
    """The grid of cases: the Cartesian product of the axes.

    Parameters
    ----------
    axes : mapping or sequence of (name, values)
        Swept names (see :data:`SWEEPABLE`; ``speed`` and ``A`` are aliases of
        ``speed_kmh`` and ``track_A``) and their values.  The first axis is the
        outermost.
    speeds_kmh : real scalar or iterable of real scalars, optional
        The speeds when ``speed_kmh`` is not an axis: then the innermost axis
        (default 250 km/h); checked by :func:`railss.track.spectra.as_speeds`,
        as :func:`railss.comfort` checks them (a scalar of any real type is
        one speed).  Giving them as well as a ``speed_kmh`` axis is an
        error (the speed would be given twice).
    track : str, float or TrackSpectrum
        The track when ``track_A`` is not an axis (its A of eq. (23) in the
        cases; NaN for a spectrum of another form).

    Returns
    -------
    axes : tuple of (name, values)
        Every axis, speed and track included, in grid order.
    cases : tuple of Case
        One per point of the grid, in grid order (the last axis innermost).

    Raises
    ------
    InputError
        For an ``axes`` that is neither a mapping nor a sequence of (name,
        values) pairs, an unknown or repeated name, an empty axis, a value
        that is not a finite real number, a speed out of range or given
        twice, or a non-positive A.  Vehicle parameters are checked per
        case, when the case's vehicle is built.
    """
    full = grid_axes(axes, speeds_kmh=speeds_kmh, track=track)
    return full, CaseTable.from_axes(full).cases()


@dataclass(frozen=True, eq=False)
class CaseTable(Sequence):
    """Consecutive cases of a grid as columns: a compact, sliceable sequence.

    ``table[i:j]`` is again a table (the chunk a worker receives: a few
    arrays, whatever the number of cases); ``table[i]`` is a :class:`Case`.

    Parameters
    ----------
    start : int
        Grid index of the first case.
    names : tuple of str
        The swept vehicle parameters (and zeta_c, zeta_b), in grid order.
    settings : ndarray, shape (n, len(names))
        Their values, one row per case.
    speed_kmh : ndarray, shape (n,)
        Running speeds, km/h.
    track_A : ndarray, shape (n,)
        Track constants A of eq. (23), rad·m.
    """

    start: int
    names: tuple[str, ...]
    settings: np.ndarray
    speed_kmh: np.ndarray
    track_A: np.ndarray

    @classmethod
    def from_axes(
        cls, axes: Sequence[tuple[str, Sequence[float]]], start: int = 0, stop: int | None = None
    ) -> CaseTable:
        """The cases ``start`` to ``stop`` of the grid of ``axes``.

        Parameters
        ----------
        axes : sequence of (name, values)
            Every axis, ``speed_kmh`` and ``track_A`` included (as
            :func:`grid_axes` gives them); the last is the innermost.
        start, stop : int, optional
            Grid indices of the first case and one past the last (default:
            the whole grid).  Only these cases are built, so a worker given
            the axes and two numbers builds its own chunk.

        Returns
        -------
        CaseTable
            Those cases of the Cartesian product, first axis outermost.
        """
        values = [np.asarray(v, dtype=float) for _, v in axes]
        shape = tuple(len(v) for v in values)
        n = math.prod(shape)
        stop = n if stop is None else min(stop, n)
        start = min(start, stop)
        index = np.unravel_index(np.arange(start, stop), shape)
        column = {n: v[i] for (n, _), v, i in zip(axes, values, index, strict=True)}
        names = tuple(n for n, _ in axes if n not in ("speed_kmh", "track_A"))
        settings = np.column_stack([column[k] for k in names]) if names else None
        if settings is None:
            settings = np.empty((stop - start, 0))
        return cls(start, names, settings, column["speed_kmh"], column["track_A"])

    @property
    def index(self) -> np.ndarray:
        """Grid indices of the cases."""
        return np.arange(self.start, self.start + len(self))

    def __len__(self) -> int:
        return len(self.speed_kmh)

    def __getitem__(self, item):
        if isinstance(item, slice):
            lo, hi, step = item.indices(len(self))
            if step != 1:
                raise InputError("item", item, "a table slice must have step 1")
            hi = max(hi, lo)
            return CaseTable(
                self.start + lo,
                self.names,
                self.settings[lo:hi],
                self.speed_kmh[lo:hi],
                self.track_A[lo:hi],
            )
        i = range(len(self))[item]
        return Case(
            self.start + i,
            tuple(zip(self.names, self.settings[i].tolist(), strict=True)),
            float(self.speed_kmh[i]),
            float(self.track_A[i]),
        )

    def cases(self) -> tuple[Case, ...]:
        """The cases as :class:`Case` objects.

        Returns
        -------
        tuple of Case
            One per row, in order.
        """
        rows = self.settings.tolist()
        return tuple(
            Case(i, tuple(zip(self.names, row, strict=True)), v, a)
            for i, row, v, a in zip(
                range(self.start, self.start + len(self)),
                rows,
                self.speed_kmh.tolist(),
                self.track_A.tolist(),
                strict=True,
            )
        )


# ------------------------------------------------------- the cases' vehicles
def _surely_valid(base: Vehicle, changes: dict, ranges: dict) -> bool:
    """Whether ``base`` with these changed parameters passes :class:`Vehicle`'s checks.

    The rules of ``Vehicle.__post_init__`` on finite floats: each value within
    :func:`railss.vehicle.params.parameter_range`, a_b < a_c < L/2, and the carbody's
    modal data reaching both bogies (left to the ordinary construction when L
    or a_c changes on modal data).  A vehicle that fails them is built the
    ordinary way, which raises the error the case reports.
    """
    for name, value in changes.items():
        low, high = ranges[name]
        if not low <= value <= high:
            return False
    if isinstance(base.carbody, ModalCarbody) and ("L" in changes or "a_c" in changes):
        return False
    if base.equipment and ("L" in changes or "m_c" in changes):  # the items' own rules
        return False
    get = changes.get
    return get("a_b", base.a_b) < get("a_c", base.a_c) < get("L", base.L) / 2


def _vehicles(base: Vehicle, names: tuple[str, ...], rows: list) -> list:
    """The vehicle of each settings row, or the exception its construction raises.

    Without a damping-ratio knob among ``names`` a valid vehicle is filled in
    directly from the base's checked fields and the grid's finite floats; it
    equals ``base.replace(**settings)``.
    """
    fast = not any(n in KNOBS or n.startswith("eq") for n in names)
    ranges = {n: parameter_range(n) for n in names} if fast else {}
    fields = base.__dict__
    out = []
    for row in rows:
        changes = dict(zip(names, row, strict=True))
        if fast and _surely_valid(base, changes, ranges):
            vehicle = object.__new__(Vehicle)
            vehicle.__dict__.update(fields)
            vehicle.__dict__.update(changes)
            out.append(vehicle)
            continue
        try:
            out.append(base.replace(**changes))
        except ValueError as exc:
            out.append(exc)
    return out
