"""Vehicle parameters: the paper's Table 1, validated and immutable.

The symbols follow Dumitriu's paper.  Every suspension constant is given *per
spring element* as it appears in eqs. (8)-(14): Table 1 lists totals such as
``4k_zc = 2.4 MN/m``, so the symbol ``k_zc`` is 0.6 MN/m.  All values are SI.

Derived quantities (carbody mass per unit length, carbody modal masses,
stiffnesses and dampings, the damping ratios of eq. (32)) are properties: they
are computed from the primary values and never stored twice.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

from ..errors import InputError, ParameterError
from ..realvalue import as_real, finite_real
from .equipment import as_equipment, check_equipment, equipment_replace
from .modaldata import BeamCarbody, ModalCarbody

__all__ = [
    "KNOBS",
    "KNOB_PAIRS",
    "PARAMETER_NAMES",
    "RANGE_FACTOR",
    "Vehicle",
    "as_real",
    "parameter_range",
]

RANGE_FACTOR = 100.0
"""How far a parameter may lie from its Table 1 value: a factor either way.

A vehicle a hundred times lighter, softer or longer than the paper's is no
railway vehicle; such a value is almost always a wrong unit or exponent.
Inside this box every derived quantity stays finite in double precision and
so does the eigenproblem of eqs. (17)-(22); at a few of its corners the
fastest and slowest motions are too far apart to resolve together, which
:func:`railss.model.modal.modal_analysis` reports as an input error
(``tests/test_params.py`` checks the corners).
"""


_PAPER_CARBODY = BeamCarbody(n_bending=2)  # the paper's uniform beam, two bending modes


def _p(default: float, doc: str) -> Any:
    unit = doc[doc.index("[") + 1 : doc.index("]")]
    return field(default=default, metadata={"doc": doc, "unit": unit})


@dataclass(frozen=True)
class Vehicle:
    """The vehicle of the paper's model (Fig. 1), defaulting to Table 1.

    Construct with keyword arguments; any parameter left out takes its Table 1
    value.  The object is immutable: use :meth:`replace` or
    :meth:`with_damping_ratios` for a changed copy.

    Parameters
    ----------
    m_c : float
        Carbody mass, kg.  Table 1: 34000 kg.
    m_b : float
        Bogie mass, kg.  Table 1: 3200 kg.
    J_c : float
        Carbody pitch moment of inertia, kg·m².  Table 1: 1963840 kg·m².
    J_b : float
        Bogie pitch moment of inertia, kg·m².  Table 1: 2048 kg·m².
    L : float
        Carbody length, m.  Table 1: 26.4 m.
    EI : float
        Carbody bending stiffness, N·m².  Table 1: 3.2e9 N·m².
    a_c : float
        Half the carbody wheelbase (bogie pivot to carbody centre), m.
        Table 1: 2a_c = 19 m.
    a_b : float
        Half the bogie wheelbase, m.  Table 1: 2a_b = 2.56 m.
    h_c : float
        Height of the longitudinal link above the carbody neutral axis, m.
        Table 1: 1.3 m.
    h_b : float
        Height of the longitudinal link above the bogie centre of gravity, m.
        Table 1: 0.2 m.
    k_zc : float
        Secondary vertical stiffness per spring element, N/m (eq. 8).
        Table 1: 4k_zc = 2.4 MN/m.
    c_zc : float
        Secondary vertical damping per element, N·s/m (eq. 8).
        Table 1: 4c_zc = 68.88 kN·s/m.
    k_xc : float
        Secondary longitudinal stiffness per element, N/m (eq. 10).
        Table 1: 2k_xc = 340 kN/m.
    c_xc : float
        Secondary longitudinal damping per element, N·s/m (eq. 10).
        Table 1: 2c_xc = 50 kN·s/m.
    k_thc : float
        Secondary pitch (angular) stiffness per element, N·m/rad (eq. 9).
        Table 1: 2k_θc = 256 kN·m/rad.
    c_thc : float
        Secondary pitch damping per element, N·m·s/rad (eq. 9).
        Table 1: 2c_θc = 2 kN·m·s/rad.
    k_zb : float
        Primary vertical stiffness per element (one per axle side), N/m
        (eq. 14).  Table 1: 4k_zb = 4.4 MN/m.
    c_zb : float
        Primary vertical damping per element, N·s/m (eq. 14).
        Table 1: 4c_zb = 52.21 kN·s/m.
    zeta_s : float
        Carbody modal (structural) damping ratio, dimensionless.  Not printed
        in the paper; Table 1's c_m2 and c_m3 both equal
        2·zeta_s·sqrt(k_mn·m_mn) with zeta_s = 0.015.
    carbody : BeamCarbody or ModalCarbody
        The carbody's flexible modes: the paper's uniform beam with two
        bending modes (``BeamCarbody(n_bending=2)``, the default), more of
        them, or modal data (:func:`railss.vehicle.modaldata.read_modal_file`).  With
        modal data ``EI`` and ``zeta_s`` are not used; ``m_c`` and ``J_c``
        still give the rigid bounce and pitch.
    equipment : tuple of Equipment
        Suspended equipment items (:mod:`railss.vehicle.equipment`), one
        degree of freedom each; none by default.

    Raises
    ------
    ParameterError
        A parameter that is not a finite real number, is not > 0 (>= 0 for the
        dampings and zeta_s), lies outside :func:`parameter_range` (a factor
        :data:`RANGE_FACTOR` either side of Table 1), or breaks
        ``0 < a_b < a_c < L/2``.  The message names the parameter, its value
        and the rule.
    InputError
        ``carbody`` is not a carbody description, or its modal data do not
        reach both pivots (named after the modes' source, e.g. ``--modes``);
        ``equipment`` is not a tuple of items, or breaks
        :func:`railss.vehicle.equipment.check_equipment`.
    """

    m_c: float = _p(34000.0, "carbody mass [kg]; Table 1: 34000 kg")
    m_b: float = _p(3200.0, "bogie mass [kg]; Table 1: 3200 kg")
    J_c: float = _p(1963840.0, "carbody pitch inertia [kg m^2]; Table 1: 1963840 kg m^2")
    J_b: float = _p(2048.0, "bogie pitch inertia [kg m^2]; Table 1: 2048 kg m^2")
    L: float = _p(26.4, "carbody length [m]; Table 1: 26.4 m")
    EI: float = _p(3.2e9, "carbody bending stiffness [N m^2]; Table 1: 3.2e9 N m^2")
    a_c: float = _p(9.5, "half carbody wheelbase [m]; Table 1: 2a_c = 19 m")
    a_b: float = _p(1.28, "half bogie wheelbase [m]; Table 1: 2a_b = 2.56 m")
    h_c: float = _p(1.3, "longitudinal link above carbody neutral axis [m]; Table 1: 1.3 m")
    h_b: float = _p(0.2, "longitudinal link above bogie centre of gravity [m]; Table 1: 0.2 m")
    k_zc: float = _p(
        0.6e6, "secondary vertical stiffness per element [N/m]; Table 1: 4k_zc = 2.4 MN/m"
    )
    c_zc: float = _p(
        17220.0, "secondary vertical damping per element [N s/m]; Table 1: 4c_zc = 68.88 kN s/m"
    )
    k_xc: float = _p(
        170e3, "secondary longitudinal stiffness per element [N/m]; Table 1: 2k_xc = 340 kN/m"
    )
    c_xc: float = _p(
        25e3, "secondary longitudinal damping per element [N s/m]; Table 1: 2c_xc = 50 kN s/m"
    )
    k_thc: float = _p(
        128e3, "secondary pitch stiffness per element [N m/rad]; Table 1: 2k_thc = 256 kN m/rad"
    )
    c_thc: float = _p(
        1e3, "secondary pitch damping per element [N m s/rad]; Table 1: 2c_thc = 2 kN m s/rad"
    )
    k_zb: float = _p(
        1.1e6, "primary vertical stiffness per element [N/m]; Table 1: 4k_zb = 4.4 MN/m"
    )
    c_zb: float = _p(
        13052.5, "primary vertical damping per element [N s/m]; Table 1: 4c_zb = 52.21 kN s/m"
    )
    zeta_s: float = _p(0.015, "carbody modal damping ratio [-]; implied by Table 1's c_m2, c_m3")
    carbody: BeamCarbody | ModalCarbody = _PAPER_CARBODY
    equipment: tuple = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "equipment", as_equipment(self.equipment))
        for f in _parameter_fields():
            value = finite_real(f.name, getattr(self, f.name))
            object.__setattr__(self, f.name, value)
            if f.name in _NONNEGATIVE:
                if value < 0:
                    raise ParameterError(f.name, value, "must be >= 0")
            elif value <= 0:
                raise ParameterError(f.name, value, "must be > 0")
            low, high = parameter_range(f.name)
            if not low <= value <= high:
                unit = f.metadata["unit"]
                unit = f" {unit}" if unit != "-" else ""
                raise ParameterError(
                    f.name,
                    value,
                    f"must lie between {low:g} and {high:g}{unit} "
                    f"(within a factor {RANGE_FACTOR:g} of Table 1's {f.default:g})",
                )
        if not self.a_b < self.a_c:
            raise ParameterError(
                "a_b", self.a_b, f"must satisfy 0 < a_b < a_c (a_c = {self.a_c!r})"
            )
        if not self.a_c < self.L / 2:
            raise ParameterError(
                "a_c", self.a_c, f"must satisfy a_b < a_c < L/2 (L/2 = {self.L / 2!r})"
            )
        if isinstance(self.carbody, ModalCarbody):
            self.carbody.check_vehicle(self)
        elif not isinstance(self.carbody, BeamCarbody):
            raise InputError(
                "carbody", self.carbody, "must be a railss.BeamCarbody or railss.ModalCarbody"
            )
        if self.equipment:
            check_equipment(self.equipment, self.m_c, self.L)

    # ------------------------------------------------------------------ derived
    @property
    def rho_c(self) -> float:
        """Carbody mass per unit length rho_c = m_c / L, kg/m (Sect. 2, eq. 5)."""
        return self.m_c / self.L

    @property
    def zeta_c(self) -> float:
        """Secondary-suspension damping ratio, eq. (32): 4c_zc / (2 sqrt(4k_zc m_c))."""
        return 4 * self.c_zc / (2 * math.sqrt(4 * self.k_zc * self.m_c))

    @property
    def zeta_b(self) -> float:
        """Primary-suspension damping ratio, eq. (32): 4c_zb / (2 sqrt(4k_zb m_b))."""
        return 4 * self.c_zb / (2 * math.sqrt(4 * self.k_zb * self.m_b))

    @property
    def n_bending(self) -> int:
        """Flexible modes of the carbody (``carbody.n_modes``): 2 in the paper."""
        return self.carbody.n_modes

    def _flexible(self, n_bending: int | None) -> tuple[tuple[float, ...], ...]:
        """(m_mn, k_mn, c_mn, f_mn) of the first flexible modes (eq. 5 for the beam)."""
        n = self.carbody.count(n_bending)
        if isinstance(self.carbody, ModalCarbody):
            modes = self.carbody.modes[:n]
            m = tuple(mode.mass for mode in modes)
            w = tuple(2 * math.pi * mode.f_hz for mode in modes)
            k = tuple(mi * wi**2 for mi, wi in zip(m, w, strict=True))
            zeta = tuple(mode.zeta for mode in modes)
        else:
            from .beam import beam_modes

            beam = beam_modes(self.L, n)
            m = tuple(float(mi) * self.rho_c for mi in beam.modal_mass)
            k = tuple(float(ki) * self.EI for ki in beam.modal_curvature)
            w = tuple(math.sqrt(ki / mi) for ki, mi in zip(k, m, strict=True))
            zeta = (self.zeta_s,) * n
        c = tuple(2 * z * math.sqrt(ki * mi) for z, ki, mi in zip(zeta, k, m, strict=True))
        return m, k, c, tuple(wi / (2 * math.pi) for wi in w)

    def modal_mass(self, n_bending: int | None = None) -> tuple[float, ...]:
        """Carbody modal masses m_mn, kg: rho_c ∫ X_n² dx for the beam (eq. 5).

        Parameters
        ----------
        n_bending : int, optional
            Number of flexible modes (n = 2, 3, ...); all of the carbody's
            (:attr:`n_bending`) by default.

        Returns
        -------
        tuple of float
            ``(m_m2, m_m3, ...)``, kg; Table 1: 35224 and 33950 kg.  For modal
            data, the file's modal masses (1 for mass-normalised shapes).
        """
        return self._flexible(n_bending)[0]

    def modal_stiffness(self, n_bending: int | None = None) -> tuple[float, ...]:
        """Carbody modal stiffnesses k_mn, N/m: EI ∫ (X_n'')² dx for the beam (eq. 5).

        Parameters
        ----------
        n_bending : int, optional
            Number of flexible modes (n = 2, 3, ...); all by default.

        Returns
        -------
        tuple of float
            ``(k_m2, k_m3, ...)``, N/m; Table 1: 90.182 and 660.415 MN/m.  For
            modal data ``m_mn (2 π f_n)²``.
        """
        return self._flexible(n_bending)[1]

    def modal_damping(self, n_bending: int | None = None) -> tuple[float, ...]:
        """Carbody modal dampings c_mn = 2 zeta sqrt(k_mn m_mn), N·s/m (eq. 5).

        A single structural damping coefficient mu in eq. (5) cannot give both
        of Table 1's values; a common modal damping ratio zeta_s does.  Modal
        data give each mode its own ratio.

        Parameters
        ----------
        n_bending : int, optional
            Number of flexible modes (n = 2, 3, ...); all by default.

        Returns
        -------
        tuple of float
            ``(c_m2, c_m3, ...)``, N·s/m; Table 1: 53.469 and 142.052 kN·s/m.
        """
        return self._flexible(n_bending)[2]

    def bending_frequencies(self, n_bending: int | None = None) -> tuple[float, ...]:
        """Free carbody bending frequencies sqrt(k_mn/m_mn)/(2π), Hz (eqs. 3-5).

        Parameters
        ----------
        n_bending : int, optional
            Number of flexible modes (n = 2, 3, ...); all by default.

        Returns
        -------
        tuple of float
            ``(f_m2, f_m3, ...)``, Hz; 8.05 and 22.2 Hz at Table 1.  These are
            the carbody's own frequencies, without the suspension.
        """
        return self._flexible(n_bending)[3]

    def derived(self) -> dict[str, float]:
        """All derived quantities, by name, for reports and ``railss params``.

        Returns
        -------
        dict of str to float
            ``rho_c`` (kg/m), ``zeta_c`` and ``zeta_b`` (eq. 32), then per
            bending mode n = 2, 3 the modal mass ``m_mn``, stiffness ``k_mn``,
            damping ``c_mn`` (eq. 5) and frequency ``f_mn`` (Hz), for every
            flexible mode of the carbody.
        """
        out = {"rho_c": self.rho_c, "zeta_c": self.zeta_c, "zeta_b": self.zeta_b}
        for n, values in enumerate(zip(*self._flexible(None), strict=True), start=2):
            out.update(zip((f"m_m{n}", f"k_m{n}", f"c_m{n}", f"f_m{n}"), values, strict=True))
        return out

    # ----------------------------------------------------------------- copies
    def to_dict(self) -> dict[str, float]:
        """The primary parameters, by their public names.

        Returns
        -------
        dict of str to float
            One entry per name of :data:`PARAMETER_NAMES`, in that order, SI.
        """
        return {name: getattr(self, name) for name in PARAMETER_NAMES}

    def replace(self, **changes: float) -> Vehicle:
        """A copy with some parameters changed.

        Parameters
        ----------
        **changes : float
            New values by public name (and ``carbody``, a carbody
            description, and ``equipment``, a tuple of items).  ``zeta_c`` and
            ``zeta_b`` are accepted too: they set ``c_zc`` and ``c_zb`` through
            eq. (32), applied after the other changes (so with the new
            stiffness and mass).  So are an equipment item's parameters,
            ``eq<i>_mass``, ``eq<i>_freq``, ``eq<i>_zeta`` and ``eq<i>_x``
            (:mod:`railss.vehicle.equipment`), applied after ``equipment``.

        Returns
        -------
        Vehicle
            The changed copy, validated as a new vehicle.

        Raises
        ------
        ParameterError
            For an unknown name or a value that breaks a rule of
            :class:`Vehicle`; the message names the parameter.
        """
        other = set(changes) - set(PARAMETER_NAMES) - set(KNOBS) - {"carbody", "equipment"}
        items = {n: changes.pop(n) for n in sorted(other) if n.startswith("eq")}
        unknown = sorted(set(changes) & other)
        if unknown:
            raise ParameterError(
                unknown[0], changes[unknown[0]], f"is not a parameter; known: {_known()}"
            )
        knobs = {k: changes.pop(k) for k in KNOBS if k in changes}
        if items:
            changes["equipment"] = equipment_replace(
                as_equipment(changes.get("equipment", self.equipment)), items
            )
        vehicle = dataclasses.replace(self, **changes) if changes else self
        return vehicle.with_damping_ratios(**knobs) if knobs else vehicle

    def with_damping_ratios(
        self, *, zeta_c: float | None = None, zeta_b: float | None = None
    ) -> Vehicle:
        """A copy whose c_zc and/or c_zb give the damping ratios of eq. (32).

        Parameters
        ----------
        zeta_c, zeta_b : float, optional
            Secondary and primary damping ratios; each must be finite and >= 0,
            and give a damper within :func:`parameter_range`.

        Returns
        -------
        Vehicle
            The copy; ``c_zc = zeta_c sqrt(4 k_zc m_c) / 2`` and
            ``c_zb = zeta_b sqrt(4 k_zb m_b) / 2``.

        Raises
        ------
        ParameterError
            Naming the knob (``zeta_c`` or ``zeta_b``).
        """
        changes = {}
        for name, value, k_name, m_name in (
            ("zeta_c", zeta_c, "k_zc", "m_c"),
            ("zeta_b", zeta_b, "k_zb", "m_b"),
        ):
            k, m = getattr(self, k_name), getattr(self, m_name)
            if value is None:
                continue
            value = finite_real(name, value)
            if value < 0:
                raise ParameterError(name, value, "must be a finite damping ratio >= 0")
            # eq. (32): zeta = 4c / (2 sqrt(4 k m))  =>  c = zeta sqrt(4 k m) / 2
            damper = "c_zc" if name == "zeta_c" else "c_zb"
            changes[damper] = c = value * math.sqrt(4 * k * m) / 2
            low, high = parameter_range(damper)
            if not low <= c <= high:
                zmax = 2 * high / math.sqrt(4 * k * m)
                raise ParameterError(
                    name,
                    value,
                    f"must be <= {zmax:.6g} with this {k_name} and {m_name} (it would set "
                    f"{damper} = {c:.6g} N s/m, above {high:g})",
                )
        return dataclasses.replace(self, **changes)


def _parameter_fields() -> tuple[dataclasses.Field, ...]:
    return tuple(f for f in dataclasses.fields(Vehicle) if f.name not in ("carbody", "equipment"))


PARAMETER_NAMES: tuple[str, ...] = tuple(f.name for f in _parameter_fields())
"""The public parameter names, in Table 1 order (a contract for the CLI and files)."""

KNOBS: tuple[str, ...] = ("zeta_c", "zeta_b")
"""Damping-ratio knobs of eq. (32) that set c_zc and c_zb."""
KNOB_PAIRS = {"c_zc": "zeta_c", "zeta_c": "c_zc", "c_zb": "zeta_b", "zeta_b": "c_zb"}
"""A knob and the damper it sets, both ways: give one of each pair, never both."""

_NONNEGATIVE = frozenset({"c_zc", "c_xc", "c_thc", "c_zb", "zeta_s"})
_DEFAULTS = {f.name: f.default for f in _parameter_fields()}


def parameter_range(name: str) -> tuple[float, float]:
    """The values a parameter may take: a factor :data:`RANGE_FACTOR` of Table 1.

    Parameters
    ----------
    name : str
        One of :data:`PARAMETER_NAMES`.

    Returns
    -------
    tuple of float
        ``(low, high)``, both included.  ``low`` is 0 for the dampings and
        ``zeta_s`` (an undamped suspension is allowed), Table 1's value divided
        by :data:`RANGE_FACTOR` otherwise; ``high`` is Table 1's value times
        :data:`RANGE_FACTOR`.  The geometric rule ``0 < a_b < a_c < L/2`` comes
        on top.
    """
    default = _DEFAULTS.get(name)
    if default is None:
        raise ParameterError(name, name, f"is not a parameter; known: {_known()}")
    low = 0.0 if name in _NONNEGATIVE else default / RANGE_FACTOR
    return low, default * RANGE_FACTOR


def _known() -> str:
    return ", ".join((*PARAMETER_NAMES, *KNOBS, "eq<i>_mass|freq|zeta|x"))


def parameter_doc(name: str) -> str:
    """The one-line description (meaning, unit, Table 1 entry) of a parameter.

    Parameters
    ----------
    name : str
        One of :data:`PARAMETER_NAMES`.

    Returns
    -------
    str
        For example ``"carbody mass [kg]; Table 1: 34000 kg"``.
    """
    for f in _parameter_fields():
        if f.name == name:
            return f.metadata["doc"]
    raise ParameterError(name, name, f"is not a parameter; known: {_known()}")
