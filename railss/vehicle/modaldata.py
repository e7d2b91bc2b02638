"""The carbody's flexible description: the paper's uniform beam, or modal data from a file.

A :class:`~railss.vehicle.params.Vehicle` carries one of these as its ``carbody``, so
that every model, command and study built from the vehicle uses it:

* :class:`BeamCarbody` -- the free-free uniform Euler-Bernoulli beam of eqs.
  (2)-(5), with ``n_bending`` modes (the paper keeps two);
* :class:`ModalCarbody` -- modes from a finite-element model or a test: for
  each mode its natural frequency, damping ratio, modal mass and vertical
  shape sampled along the carbody (:class:`CarbodyMode`), read from a TOML
  file by :func:`read_modal_file`.

The rigid bounce and pitch always come from ``m_c`` and ``J_c`` (Table 1).
The file format is documented in ``docs/own_vehicle.rst``::

    x = [0.0, 0.5, ...]          # m from the front end (shared by the modes)

    [[mode]]
    label = "first bending"      # optional
    f_hz = 8.05                  # natural frequency, Hz (> 0)
    zeta = 0.015                 # modal damping ratio (>= 0)
    modal_mass = 35221.8         # kg; leave out for mass-normalised shapes
    shape = [-0.72, ...]         # vertical shape at x
    slope = [0.34, ...]          # optional: d(shape)/dx, 1/m
"""

from __future__ import annotations

import math
import numbers
import os
import tomllib
from dataclasses import dataclass, field

from ..errors import InputError
from ..io.inputfile import read_input
from ..realvalue import as_real, finite_real
from .modalcheck import check_modal_vehicle, check_mode_ranges

__all__ = [
    "MAX_BENDING",
    "SYMMETRIES",
    "BeamCarbody",
    "CarbodyMode",
    "ModalCarbody",
    "read_modal_file",
]

MAX_BENDING = 12
"""Most bending modes of the uniform beam (its roots stay accurate far beyond)."""

MAX_MODES = 50
"""Most modes a modal file may hold."""

SYMMETRIES = ("symmetric", "antisymmetric", "asymmetric")
"""Symmetries of a carbody mode about the carbody centre."""

_MODE_KEYS = ("label", "symmetry", "f_hz", "zeta", "modal_mass", "x", "shape", "slope")


def check_bending(
    n_bending: object, name: str = "n_bending", *, limit: int = MAX_BENDING, owner: str = "the beam"
) -> int:
    """A number of flexible carbody modes: the rule of ``--bending`` and ``n_bending``.

    The one rule: a whole number from 0 to the modes the carbody has, the
    beam's :data:`MAX_BENDING` or the modes of the modal data (at most
    :data:`MAX_MODES`); 0 is the rigid carbody.

    Parameters
    ----------
    n_bending : int
        The number as given.
    name : str
        The parameter or option, for the error.
    limit : int
        The modes the carbody has.
    owner : str
        Whose modes they are, for the error (``the beam``, ``--modes``).

    Returns
    -------
    int
        The number.

    Raises
    ------
    InputError
        ``must be a whole number from 0 to <limit>, the modes of <owner>``.
    """
    ok = not isinstance(n_bending, bool) and isinstance(n_bending, numbers.Real)
    if not ok or not math.isfinite(as_real(n_bending)) or n_bending != int(n_bending):
        ok = False
    if not ok or not 0 <= n_bending <= limit:
        rule = f"must be a whole number from 0 to {limit}, the modes of {owner}"
        raise InputError(name, n_bending, rule)
    return int(n_bending)


@dataclass(frozen=True)
class BeamCarbody:
    """The paper's carbody: a free-free uniform beam (eqs. 2-5).

    Its modal masses, stiffnesses and shapes follow from the vehicle's ``L``,
    ``m_c``, ``EI`` and ``zeta_s`` (:meth:`railss.vehicle.params.Vehicle.modal_mass`).

    Parameters
    ----------
    n_bending : int
        Bending modes kept, 0 to :data:`MAX_BENDING`; the paper keeps 2
        (its modes n = 2, 3).
    """

    n_bending: int = 2

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_bending", check_bending(self.n_bending))

    @property
    def n_modes(self) -> int:
        """Number of flexible modes (``n_bending``)."""
        return self.n_bending

    def count(self, n_bending: int | None = None) -> int:
        """The flexible modes a model keeps: ``n_bending``, or all of this carbody's.

        Parameters
        ----------
        n_bending : int, optional
            0 to :data:`MAX_BENDING`; ``None`` means :attr:`n_modes`.

        Returns
        -------
        int
        """
        return self.n_bending if n_bending is None else check_bending(n_bending)

    def to_dict(self) -> dict[str, object]:
        """The description, for ``railss params`` and the reports.

        Returns
        -------
        dict
            ``{"kind": "beam", "n_bending": n}``.
        """
        return {"kind": "beam", "n_bending": self.n_bending}


def _grid(name: str, where: str, values: object, n: int | None = None) -> tuple[float, ...]:
    if isinstance(values, str | bytes) or not hasattr(values, "__len__"):
        raise InputError(name, where, "must be a list of numbers")
    out = tuple(finite_real(name, v, error=InputError, shown=where) for v in values)
    if n is not None and len(out) != n:
        raise InputError(name, where, f"has {len(out)} values: must have one per x ({n})")
    return out


@dataclass(frozen=True)
class CarbodyMode:
    """One flexible mode of the carbody, free-free (without the suspension).

    Parameters
    ----------
    label : str
        Its name in the modal tables (``"first bending"``, ``"torsion"`` ...).
    f_hz : float
        Natural frequency of the free carbody, Hz, > 0.
    zeta : float
        Modal damping ratio, >= 0.  The modal damping is ``2 zeta m omega``.
    x : tuple of float
        Positions from the front end of the carbody, m, strictly increasing,
        at least 4.
    shape : tuple of float
        Vertical mode shape at ``x`` (deflection per unit modal coordinate).
    slope : tuple of float, optional
        ``d shape / dx`` at ``x``, 1/m.  Without it the slope is that of the
        cubic spline through the shape.
    modal_mass : float, optional
        ``m = ∫ rho phi² dx``, kg; ``None`` means mass-normalised shapes
        (``m = 1``).  The modal stiffness is ``m omega²``.
    symmetry : {'symmetric', 'antisymmetric', 'asymmetric'}, optional
        About the carbody centre; ``None`` means inferred from the shape
        (:func:`railss.vehicle.carbody.carbody_symmetries`).
    """

    label: str
    f_hz: float
    zeta: float
    x: tuple[float, ...] = field(repr=False)
    shape: tuple[float, ...] = field(repr=False)
    slope: tuple[float, ...] | None = field(default=None, repr=False)
    modal_mass: float | None = None
    symmetry: str | None = None

    @property
    def mass(self) -> float:
        """The modal mass, kg (1 for mass-normalised shapes)."""
        return 1.0 if self.modal_mass is None else self.modal_mass

    def checked(self, name: str, k: int) -> CarbodyMode:
        """This mode with its values validated and stored as floats and tuples.

        Parameters
        ----------
        name : str
            The parameter or option that gave the modes (``--modes``).
        k : int
            Its number, from 1, for the messages (``mode 2: shape``).

        Returns
        -------
        CarbodyMode

        Raises
        ------
        InputError
            Named ``name``, with the value ``mode k: key`` and the rule broken.
        """

        def where(key: str) -> str:
            return f"mode {k}: {key}"

        label = self.label
        if not isinstance(label, str) or not label.strip():
            raise InputError(name, where("label"), "must be a non-empty string")
        f_hz = finite_real(name, self.f_hz, error=InputError, shown=where("f_hz"))
        if not f_hz > 0:
            raise InputError(name, where("f_hz"), f"= {f_hz!r} Hz: must be > 0")
        zeta = finite_real(name, self.zeta, error=InputError, shown=where("zeta"))
        if not zeta >= 0:
            raise InputError(name, where("zeta"), f"= {zeta!r}: must be >= 0")
        x = _grid(name, where("x"), self.x)
        if len(x) < 4:
            raise InputError(name, where("x"), f"has {len(x)} values: must have at least 4")
        for i in range(1, len(x)):
            if x[i] == x[i - 1]:
                raise InputError(
                    name, where("x"), f"has x = {x[i]!r} m twice: each position must appear once"
                )
            if x[i] < x[i - 1]:
                raise InputError(
                    name, where("x"), f"x = {x[i]!r} after {x[i - 1]!r} m: must increase"
                )
        shape = _grid(name, where("shape"), self.shape, len(x))
        if not any(shape):
            raise InputError(name, where("shape"), "is zero everywhere: must not be")
        slope = None if self.slope is None else _grid(name, where("slope"), self.slope, len(x))
        mass = self.modal_mass
        if mass is not None:
            mass = finite_real(name, mass, error=InputError, shown=where("modal_mass"))
            if not mass > 0:
                raise InputError(name, where("modal_mass"), f"= {mass!r} kg: must be > 0")
        check_mode_ranges(name, k, f_hz, x, shape, slope, zeta, 1.0 if mass is None else mass)
        if self.symmetry is not None and self.symmetry not in SYMMETRIES:
            raise InputError(
                name, where("symmetry"), f"= {self.symmetry!r}: must be one of {SYMMETRIES}"
            )
        return CarbodyMode(label.strip(), f_hz, zeta, x, shape, slope, mass, self.symmetry)


@dataclass(frozen=True)
class ModalCarbody:
    """A carbody described by its own flexible modes (finite-element or test data).

    Parameters
    ----------
    modes : tuple of CarbodyMode
        The flexible modes, 1 to :data:`MAX_MODES` of them, in the order of
        the model's coordinates ``T_2, T_3, ...``.
    name : str
        What gave the modes (the option ``--modes`` or ``"carbody"``): every
        error about them names it.  Not part of the comparison.
    source : str, optional
        The file they were read from, for the tables.  Not part of the
        comparison.

    Raises
    ------
    InputError
        A bad mode (see :meth:`CarbodyMode.checked`).
    """

    modes: tuple[CarbodyMode, ...]
    name: str = field(default="carbody", compare=False)
    source: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        modes = self.modes
        if isinstance(modes, CarbodyMode) or not isinstance(modes, list | tuple):
            raise InputError(self.name, "modes", "must be a list of railss.CarbodyMode")
        if not 1 <= len(modes) <= MAX_MODES:
            raise InputError(
                self.name, "modes", f"has {len(modes)} modes: must have 1 to {MAX_MODES}"
            )
        out = []
        for k, mode in enumerate(modes, start=1):
            if not isinstance(mode, CarbodyMode):
                raise InputError(self.name, f"mode {k}", "must be a railss.CarbodyMode")
            out.append(mode.checked(self.name, k))
        object.__setattr__(self, "modes", tuple(out))

    def __hash__(self) -> int:
        # computed once: a vehicle is a cache key, and its modes hold thousands of samples
        h = self.__dict__.get("_hash")
        if h is None:
            h = self.__dict__["_hash"] = hash(self.modes)
        return h

    @property
    def n_modes(self) -> int:
        """Number of flexible modes."""
        return len(self.modes)

    def count(self, n_bending: int | None = None) -> int:
        """The flexible modes a model keeps: the first ``n_bending``, or all.

        Parameters
        ----------
        n_bending : int, optional
            0 to :attr:`n_modes` (0: the rigid carbody); ``None`` means all of them.

        Returns
        -------
        int

        Raises
        ------
        InputError
            Not a whole number from 0 to the modes given (:func:`check_bending`).
        """
        if n_bending is None:
            return self.n_modes
        return check_bending(n_bending, limit=self.n_modes, owner=self.name)

    def check_vehicle(self, vehicle) -> None:
        """Refuse modes that do not fit the vehicle's carbody (:mod:`railss.vehicle.modalcheck`).

        The grid within 0..L and reaching both pivots, each shape orthogonal to
        the rigid bounce and pitch, its modal mass plausible, and every
        equipment item on the samples.

        Parameters
        ----------
        vehicle : Vehicle
            The vehicle being built (its ``L``, ``m_c``, ``a_c``, ``equipment``).

        Raises
        ------
        InputError
            Naming :attr:`name` (``--modes``), the mode and the key.
        """
        pivots = (vehicle.L / 2 - vehicle.a_c, vehicle.L / 2 + vehicle.a_c)
        check_modal_vehicle(self, vehicle.L, vehicle.m_c, pivots)
        lo, hi = self.span()
        for i, item in enumerate(vehicle.equipment, start=1):
            if not lo - 1e-9 * max(1.0, hi) <= item.x <= hi + 1e-9 * max(1.0, hi):
                rule = f"at x = {item.x:g} m lies outside the samples ({lo:g} to {hi:g} m)"
                raise InputError(self.name, f"equipment item {i}", rule)

    def span(self) -> tuple[float, float]:
        """The positions every mode has samples for, m from the front end.

        Returns
        -------
        tuple of float
            ``(max of the first x, min of the last x)`` over the modes.
        """
        return max(m.x[0] for m in self.modes), min(m.x[-1] for m in self.modes)

    def truncated(self, n_bending: int | None) -> ModalCarbody:
        """The first ``n_bending`` modes (all for ``None``).

        Parameters
        ----------
        n_bending : int or None
            How many to keep, at least 1.

        Returns
        -------
        ModalCarbody
        """
        n = self.count(n_bending)
        if n == self.n_modes:
            return self
        if n == 0:
            raise InputError("n_bending", n_bending, f"must be at least 1 with {self.name}")
        return ModalCarbody(self.modes[:n], self.name, self.source)

    def to_dict(self) -> dict[str, object]:
        """The description, for ``railss params`` and the reports.

        Returns
        -------
        dict
            ``kind``, ``source`` and per mode its label, frequency, damping
            ratio, modal mass and symmetry as given (``None``: inferred).
        """
        return {
            "kind": "modal",
            "source": self.source or self.name,
            "modes": [
                {
                    "label": m.label,
                    "f_hz": m.f_hz,
                    "zeta": m.zeta,
                    "modal_mass": m.mass,
                    "symmetry": m.symmetry,
                    "slope": "given" if m.slope is not None else "spline",
                }
                for m in self.modes
            ],
        }


def read_modal_file(path: str | os.PathLike, *, option: str = "--modes") -> ModalCarbody:
    """The carbody modes of a modal file (TOML; format in the module docstring).

    Parameters
    ----------
    path : str or os.PathLike
        The file, read with :func:`railss.io.inputfile.read_input`.
    option : str
        The option that named the file; every error names it.

    Returns
    -------
    ModalCarbody
        Its modes, in the file's order, with ``name = option`` and
        ``source`` the path.

    Raises
    ------
    InputError
        An unreadable file, bad TOML, an unknown key, or a bad mode: the
        message names ``option``, the mode and the key (``mode 2: shape``).
    """
    if not isinstance(option, str):
        raise InputError("option", option, "must be the name errors about the file give (a str)")
    text = read_input(path, option=option, what="modal file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(option, os.fsdecode(path), f"is not valid TOML ({exc})") from None
    unknown = sorted(set(data) - {"x", "mode"})
    if unknown:
        raise InputError(option, unknown[0], "is not a key of a modal file; known: x, mode")
    entries = data.get("mode")
    if not isinstance(entries, list) or not entries:
        raise InputError(option, "mode", "must be one or more [[mode]] tables")
    shared = data.get("x")
    modes = []
    for k, entry in enumerate(entries, start=1):
        if not isinstance(entry, dict):
            raise InputError(option, f"mode {k}", "must be a [[mode]] table")
        bad = sorted(set(entry) - set(_MODE_KEYS))
        if bad:
            raise InputError(
                option, f"mode {k}: {bad[0]}", f"is not a key; known: {', '.join(_MODE_KEYS)}"
            )
        for key in ("f_hz", "zeta", "shape"):
            if key not in entry:
                raise InputError(option, f"mode {k}: {key}", "is missing")
        x = entry.get("x", shared)
        if x is None:
            raise InputError(option, f"mode {k}: x", "is missing (give x for the file or the mode)")
        modes.append(
            CarbodyMode(
                label=entry.get("label", f"mode {k}"),
                f_hz=entry["f_hz"],
                zeta=entry["zeta"],
                x=x,
                shape=entry["shape"],
                slope=entry.get("slope"),
                modal_mass=entry.get("modal_mass"),
                symmetry=entry.get("symmetry"),
            )
        )
    return ModalCarbody(tuple(modes), name=option, source=os.fsdecode(path))
