r"""Tangents of the first-order form for every differentiable parameter, geometric ones included.

Two kinds of parameter move the matrices of eqs. (7)-(22):

* a *coefficient* (a suspension constant, a mass, EI, ζ_s, an equipment
  item's mass, frequency or damping ratio) weights the geometry's fixed
  unit matrices (:func:`railss.model.sensitivity.coefficient_tangents`);
* a *geometric* parameter moves the unit matrices themselves.  Those with an
  exact tangent here are the link heights of eq. (10) and an equipment
  item's position:

  - ``h_c``, ``h_b``: the longitudinal link of bogie i stretches by
    ``g = x_b + h_b θ_b + h_c w'(pivot)``, and adds ``2 g gᵀ`` to the unit
    of ``k_xc`` (:mod:`railss.model.assembly`); ``g`` is linear in the
    heights, so ``∂_h(2 g gᵀ) = 2 (g_h gᵀ + g g_hᵀ)`` with ``g_h = θ_b`` for
    ``h_b`` and the carbody's slope row at the pivot for ``h_c``, and
    ``∂K = k_xc ∂U_xc``, ``∂C = c_xc ∂U_xc``;
  - ``eq<i>_x``: :func:`railss.model.mounts.equipment_derivatives`.

  Neither changes M, R or P (the track inputs act on the axles, eq. 14).

:func:`parameter_tangents` gives ``(∂A, ∂B)`` of
:func:`railss.model.statespace.first_order` for any mix of both kinds from
the full matrix derivatives ``(∂M, ∂C, ∂K, ∂R, ∂P)``, with
``∂(M⁻¹X) = M⁻¹(∂X − ∂M M⁻¹ X)`` (M diagonal).  The remaining geometry
(``L``, ``a_c``, ``a_b``) is refused by
:func:`railss.model.sensitivity.check_parameters`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import InputError
from ..vehicle.carbody import carbody_shape
from ..vehicle.equipment import parse_equipment_name
from ..vehicle.params import Vehicle
from .mounts import equipment_derivatives
from .sensitivity import HEIGHTS, coefficient_tangents

__all__ = ["HEIGHTS", "is_geometric", "link_height_derivatives", "parameter_tangents"]


def is_geometric(name: str) -> bool:
    """Whether a differentiable parameter moves the unit matrices (``h_c``, ``h_b``, ``eq<i>_x``).

    Parameters
    ----------
    name : str

    Returns
    -------
    bool
    """
    found = parse_equipment_name(name)
    return name in HEIGHTS or (found is not None and found[1] == "x")


def link_height_derivatives(vehicle: Vehicle, nb: int, name: str) -> np.ndarray:
    """``∂U_xc/∂h``, the derivative of the longitudinal links' unit matrix (eq. 10).

    Parameters
    ----------
    vehicle : Vehicle
    nb : int
        Flexible modes of the model.
    name : {'h_c', 'h_b'}

    Returns
    -------
    ndarray, shape (n, n)
        Over the coordinates of :func:`railss.model.eom.physical_model`.
    """
    n, nc = 8 + nb + len(vehicle.equipment), 2 + nb
    pivots = np.array([vehicle.L / 2 - vehicle.a_c, vehicle.L / 2 + vehicle.a_c])
    slopes = carbody_shape(vehicle, pivots, nb, derivative=1)
    dU = np.zeros((n, n))
    for i in range(2):
        x_b, theta_b = nc + 3 * i + 2, nc + 3 * i + 1
        slope = np.zeros(n)
        slope[:nc] = slopes[i]
        g = vehicle.h_c * slope
        g[x_b] += 1.0
        g[theta_b] += vehicle.h_b
        if name == "h_b":
            dg = np.zeros(n)
            dg[theta_b] = 1.0
        else:
            dg = slope
        dU += 2 * (np.outer(dg, g) + np.outer(g, dg))
    return dU


def _geometric(vehicle: Vehicle, nb: int, name: str) -> tuple[np.ndarray, np.ndarray]:
    """``(∂K, ∂C)`` of a geometric parameter (M, R and P do not move)."""
    if name in HEIGHTS:
        dU = link_height_derivatives(vehicle, nb, name)
        return vehicle.k_xc * dU, vehicle.c_xc * dU
    index = parse_equipment_name(name)[0]
    if index >= len(vehicle.equipment):
        rule = f"names equipment item {index + 1}: the vehicle has {len(vehicle.equipment)}"
        raise InputError("gradient", name, rule)
    model = "flexible" if nb else "rigid"
    d = equipment_derivatives(vehicle, name, model, n_bending=nb if nb else None)
    return d.dK, d.dC


def parameter_tangents(
    vehicle: Vehicle, nb: int, eom, units, names: Sequence[str], *, forces: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Tangents of ``(A, B)`` of :func:`railss.model.statespace.first_order`, per parameter.

    Parameters
    ----------
    vehicle : Vehicle
    nb : int
        Flexible modes of the model.
    eom : EquationsOfMotion
        The model (diagonal M), as :func:`railss.model.eom.unit_model` or
        :func:`railss.active.plant.actuated_model` builds it.
    units : Units
        Its geometry's unit matrices (:func:`railss.model.assembly.geometry_units`).
    names : sequence of str
        Checked names (:func:`railss.model.sensitivity.check_parameters`).
    forces : bool
        Also the columns of the actuator forces, as ``first_order(forces=True)``.

    Returns
    -------
    dA : ndarray, shape (q, 2n, 2n)
    dB : ndarray, shape (q, 2n, 8) or (q, 2n, 8 + f)
    """
    n, q = eom.n_dof, len(names)
    coefficient = [name for name in names if not is_geometric(name)]
    if coefficient:
        dk, dc, dm = coefficient_tangents(vehicle, nb, coefficient)
    width = 4 + nb + len(vehicle.equipment)
    dK, dC = np.zeros((q, n, n)), np.zeros((q, n, n))
    dR, dP = np.zeros((q, n, 4)), np.zeros((q, n, 4))
    dM = np.zeros((q, n))
    U = units.U.reshape(len(units.U), -1)
    j = 0
    for i, name in enumerate(names):
        if is_geometric(name):
            dK[i], dC[i] = _geometric(vehicle, nb, name)
            continue
        kj, cj = dk[j].reshape(width), dc[j].reshape(width)
        dK[i], dC[i] = (kj @ U).reshape(n, n), (cj @ U).reshape(n, n)
        dR[i], dP[i] = kj[3] * units.U_R, cj[3] * units.U_R
        dM[i] = dm[j]
        j += 1
    minv = 1.0 / np.diag(eom.M)
    inputs = [eom.R, eom.P] + ([eom.Bf] if forces else [])
    dX = [dR, dP] + ([np.zeros((q, *eom.Bf.shape))] if forces else [])

    def scaled(d, X):  # ∂(M⁻¹X)
        return minv[:, None] * (d - (dM * minv)[:, :, None] * X)

    dA = np.zeros((q, 2 * n, 2 * n))
    dA[:, n:, :n] = -scaled(dK, eom.K)
    dA[:, n:, n:] = -scaled(dC, eom.C)
    dB = np.zeros((q, 2 * n, sum(X.shape[1] for X in inputs)))
    dB[:, n:] = np.concatenate([scaled(d, X) for d, X in zip(dX, inputs, strict=True)], axis=2)
    return dA, dB
