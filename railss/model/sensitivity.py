r"""Derivatives of the model matrices with respect to the vehicle's continuous parameters.

The matrices of eqs. (7)-(22) are sums of a geometry's unit matrices
(:mod:`railss.model.assembly`) weighted by the coefficients ``k``, ``c`` and
the mass diagonal ``m`` of :func:`~railss.model.assembly.suspension_values`.
For a parameter ``p`` that leaves the geometry alone, therefore,

.. math::  \partial_p \mathbf K = \sum_i \partial_p k_i\,\mathbf U_i, \quad
           \partial_p \mathbf C = \sum_i \partial_p c_i\,\mathbf U_i, \quad
           \partial_p \mathbf M = \operatorname{diag}(\partial_p m), \quad
           \partial_p \mathbf R = \partial_p k_{zb}\,\mathbf U_R, \quad
           \partial_p \mathbf P = \partial_p c_{zb}\,\mathbf U_R,

exactly.  :data:`PARAMETERS` maps each differentiable name to the function
that gives ``(∂k, ∂c, ∂m)``: the registry is data, and a new vehicle element
(suspended equipment, say) adds its own entries with :func:`register`; an
equipment item's ``eq<i>_mass``, ``eq<i>_freq`` and ``eq<i>_zeta``
(:mod:`railss.vehicle.equipment`) are resolved by name.

Three parameters move the unit matrices themselves: the link heights
``h_c``, ``h_b`` (eq. 10) and an item's position ``eq<i>_x``.  They are
accepted here, and their matrix tangents are those of
:mod:`railss.model.tangents`.  The rest of the geometry is refused by
:func:`check_parameters`: ``a_c`` and ``a_b`` move the axles and so change
the delays of eq. (6); ``L`` changes the beam modes of eq. (5), the unit
matrices and the positions of the named points.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping

import numpy as np

from ..errors import InputError
from ..vehicle.beam import beam_modes
from ..vehicle.equipment import parse_equipment_name
from ..vehicle.modaldata import BeamCarbody
from ..vehicle.params import Vehicle
from .assembly import suspension_values

__all__ = [
    "GEOMETRY",
    "HEIGHTS",
    "PARAMETERS",
    "REFUSED",
    "check_parameters",
    "coefficient_tangents",
    "register",
]

Tangent = Callable[[Vehicle, int], tuple[np.ndarray, np.ndarray, np.ndarray]]

GEOMETRY = ("L", "a_c", "a_b", "h_c", "h_b")
"""Parameters that change the unit matrices (and, for a_c and a_b, the axle delays)."""

HEIGHTS = ("h_c", "h_b")
"""The link heights of eq. (10): geometric, with exact tangents (:mod:`railss.model.tangents`)."""

REFUSED = {
    "a_c": "moves the axles and so the delays of eq. (6): its gradient is not offered",
    "a_b": "moves the axles and so the delays of eq. (6): its gradient is not offered",
    "L": (
        "changes the beam modes of eq. (5), the unit matrices and the positions of the "
        "named points: its gradient is not offered"
    ),
}
"""The geometry without a gradient, with the reason."""

PARAMETERS: dict[str, Tangent] = {}
"""Differentiable parameter name -> ``f(vehicle, n_bending) -> (∂k, ∂c, ∂m)``."""

# the mass-diagonal positions of m_c, J_c and, after the nb modal masses, m_b and J_b
_BOGIE_MASS = {"m_b": (0, 2, 3, 5), "J_b": (1, 4)}


def register(name: str, tangent: Tangent) -> None:
    """Add a differentiable parameter.

    Parameters
    ----------
    name : str
        The parameter's public name.
    tangent : callable
        ``tangent(vehicle, n_bending)`` returns ``(∂k, ∂c, ∂m)``, arrays of the
        shapes of :func:`~railss.model.assembly.suspension_values`' rows.
    """
    PARAMETERS[name] = tangent


def _zeros(nb: int, ne: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Zero tangents of a model with nb flexible modes and ne equipment items."""
    return np.zeros(4 + nb + ne), np.zeros(4 + nb + ne), np.zeros(8 + nb + ne)


def _suspension(index: int, damper: bool) -> Tangent:
    def tangent(vehicle: Vehicle, nb: int):
        dk, dc, dm = _zeros(nb, len(vehicle.equipment))
        (dc if damper else dk)[index] = 1.0
        return dk, dc, dm

    return tangent


def _beam_modal(vehicle: Vehicle, nb: int) -> tuple[np.ndarray, np.ndarray]:
    """Modal masses and stiffnesses of the beam (eq. 5)."""
    k, _, m = suspension_values([vehicle], nb)
    return m[0, 2 : 2 + nb], k[0, 4 : 4 + nb]


def _mass(name: str) -> Tangent:
    def tangent(vehicle: Vehicle, nb: int):
        dk, dc, dm = _zeros(nb, len(vehicle.equipment))
        if name in ("m_c", "J_c"):
            dm[0 if name == "m_c" else 1] = 1.0
        else:
            dm[2 + nb + np.array(_BOGIE_MASS[name])] = 1.0
        if name == "m_c" and nb and isinstance(vehicle.carbody, BeamCarbody):
            # m_mn = (m_c / L) ∫X², and c_mn = 2 zeta_s sqrt(k_mn m_mn) follows it
            mm, km = _beam_modal(vehicle, nb)
            dmm = np.asarray(beam_modes(vehicle.L, nb).modal_mass, float) / vehicle.L
            dm[2 : 2 + nb] = dmm
            dc[4 : 4 + nb] = vehicle.zeta_s * np.sqrt(km / mm) * dmm
        return dk, dc, dm

    return tangent


def _beam_only(name: str, vehicle: Vehicle) -> None:
    if not isinstance(vehicle.carbody, BeamCarbody):
        rule = "is not used with modal data (the modes' own frequencies and damping are)"
        raise InputError("gradient", name, rule)


def _EI(vehicle: Vehicle, nb: int):
    _beam_only("EI", vehicle)
    dk, dc, dm = _zeros(nb, len(vehicle.equipment))
    if nb:
        mm, km = _beam_modal(vehicle, nb)
        dk[4 : 4 + nb] = np.asarray(beam_modes(vehicle.L, nb).modal_curvature, float)
        dc[4 : 4 + nb] = vehicle.zeta_s * np.sqrt(mm / km) * dk[4 : 4 + nb]
    return dk, dc, dm


def _zeta_s(vehicle: Vehicle, nb: int):
    _beam_only("zeta_s", vehicle)
    dk, dc, dm = _zeros(nb, len(vehicle.equipment))
    if nb:
        mm, km = _beam_modal(vehicle, nb)
        dc[4 : 4 + nb] = 2 * np.sqrt(km * mm)
    return dk, dc, dm


for _i, _e in enumerate(("zc", "thc", "xc", "zb")):
    register(f"k_{_e}", _suspension(_i, damper=False))
    register(f"c_{_e}", _suspension(_i, damper=True))
for _name in ("m_c", "J_c", "m_b", "J_b"):
    register(_name, _mass(_name))
register("EI", _EI)
register("zeta_s", _zeta_s)


def _equipment(name: str) -> Tangent:
    """``eq<i>_mass``, ``eq<i>_freq``, ``eq<i>_zeta``: the mount ``k_e = m ω²``, ``c_e = 2ζmω``."""
    index, field = parse_equipment_name(name)

    def tangent(vehicle: Vehicle, nb: int):
        if index >= len(vehicle.equipment):
            rule = f"names equipment item {index + 1}: the vehicle has {len(vehicle.equipment)}"
            raise InputError("gradient", name, rule)
        item = vehicle.equipment[index]
        dk, dc, dm = _zeros(nb, len(vehicle.equipment))
        w, m, z, j = item.omega, item.mass, item.zeta, 4 + nb + index
        if field == "mass":
            dk[j], dc[j], dm[8 + nb + index] = w**2, 2 * z * w, 1.0
        elif field == "frequency_hz":  # dω/df = 2π
            dk[j], dc[j] = 4 * np.pi * m * w, 4 * np.pi * z * m
        elif field == "zeta":
            dc[j] = 2 * m * w
        # x leaves the coefficients alone: it moves the unit (railss.model.tangents)
        return dk, dc, dm

    return tangent


def check_parameters(names: str | Iterable[str] | None) -> tuple[str, ...]:
    """The parameter names of a gradient request, checked.

    Parameters
    ----------
    names : str, iterable of str or None
        Names of :data:`PARAMETERS`, :data:`HEIGHTS` or ``eq<i>_mass|freq|zeta|x``;
        a comma-separated string is split.

    Returns
    -------
    tuple of str
        In the order given, each once; empty for ``None``.

    Raises
    ------
    InputError
        Named ``gradient``, for a parameter of :data:`REFUSED` (with the
        reason) or an unknown name.
    """
    if names is None:
        return ()
    if isinstance(names, str):
        names = [n.strip() for n in names.split(",") if n.strip()]
    elif isinstance(names, np.ndarray) and names.ndim == 1:
        names = names.tolist()
    elif not isinstance(names, Iterable) or isinstance(names, Mapping | bytes | np.ndarray):
        raise InputError("gradient", names, "must be a parameter name or a list of them")
    out = []
    for name in names:
        if not isinstance(name, str):
            raise InputError("gradient", name, "must be the name of a parameter")
        if name in REFUSED:
            raise InputError("gradient", name, REFUSED[name])
        if name not in PARAMETERS and name not in HEIGHTS and parse_equipment_name(name) is None:
            known = ", ".join((*PARAMETERS, *HEIGHTS, "eq<i>_mass|freq|zeta|x"))
            rule = f"must be a continuous parameter: {known}"
            raise InputError("gradient", name, rule)
        if name not in out:
            out.append(name)
    if not out:
        raise InputError("gradient", list(names), "must name at least one parameter")
    return tuple(out)


def coefficient_tangents(
    vehicle: Vehicle, nb: int, names: Iterable[str]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(∂k, ∂c, ∂m)`` of each named parameter, stacked: shapes (q, 4 + nb), (q, 8 + nb).

    Parameters
    ----------
    vehicle : Vehicle
    nb : int
        Bending modes of the model.
    names : iterable of str
        Names of :data:`PARAMETERS` (:func:`check_parameters`).

    Returns
    -------
    dk, dc, dm : ndarray
    """
    parts = [PARAMETERS.get(name) or _equipment(name) for name in names]
    parts = [tangent(vehicle, nb) for tangent in parts]
    return tuple(np.array([p[i] for p in parts]).reshape(len(parts), -1) for i in range(3))
