r"""Derivatives of the model matrices with respect to the equipment parameters.

An equipment item ``i`` (:mod:`railss.vehicle.equipment`) enters the physical
model of :func:`railss.model.eom.physical_model` through its mass on the
diagonal of M and its mount, ``K += k_e U_e`` and ``C += c_e U_e`` with the
unit ``U_e = g gᵀ``, ``g = e_ze - φ(x)`` (φ: the carbody's row of eq. 1 at the
item's x; :mod:`railss.model.assembly`).  With ``ω = 2πf``,
``k_e = m ω²`` and ``c_e = 2 ζ m ω``, so that

.. math::
   \partial_m (\mathbf M, \mathbf C, \mathbf K)
        &= (\mathbf e \mathbf e^\mathsf T,\ 2\zeta\omega\,\mathbf U_e,\ \omega^2 \mathbf U_e), \\
   \partial_f (\mathbf C, \mathbf K) &= (4\pi\zeta m\,\mathbf U_e,\ 4\pi m\omega\,\mathbf U_e),
   \qquad \partial_\zeta \mathbf C = 2 m \omega\,\mathbf U_e, \\
   \partial_x (\mathbf C, \mathbf K) &= (c_e, k_e)\,(\mathbf g'\mathbf g^\mathsf T
        + \mathbf g\,\mathbf g'^\mathsf T), \qquad \mathbf g' = -\partial_x \boldsymbol\varphi,

and R, P (the track inputs, on the bogies) do not change.  These are exact;
``tests/test_equipment.py`` checks them against central differences of the
assembled matrices.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..vehicle.argument import as_vehicle
from ..vehicle.carbody import carbody_shape
from ..vehicle.equipment import parse_equipment_name
from ..vehicle.params import Vehicle
from .eom import model_bending

__all__ = ["MatrixDerivatives", "equipment_derivatives"]


@dataclass(frozen=True, eq=False)
class MatrixDerivatives:
    """The derivatives of M, C, K, R and P with respect to one parameter.

    Parameters
    ----------
    name : str
        The parameter (``eq1_freq``, ...).
    dM, dC, dK : ndarray, shape (n, n)
        Over the coordinates of :func:`railss.model.eom.physical_model`.
    dR, dP : ndarray, shape (n, 4)
        Zero for the equipment parameters.
    """

    name: str
    dM: np.ndarray
    dC: np.ndarray
    dK: np.ndarray
    dR: np.ndarray
    dP: np.ndarray


def equipment_derivatives(
    vehicle: Vehicle | None, name: str, model: str = "flexible", *, n_bending: int | None = None
) -> MatrixDerivatives:
    """The exact derivatives of the model matrices with respect to an equipment parameter.

    Parameters
    ----------
    vehicle : Vehicle
        With the item named.
    name : str
        ``eq<i>_mass`` (per kg), ``eq<i>_freq`` (per Hz), ``eq<i>_zeta`` or
        ``eq<i>_x`` (per m), item ``i`` counted from 1.
    model : {'flexible', 'rigid'}
    n_bending : int, optional
        Flexible modes, as for :func:`railss.model.eom.physical_model`.

    Returns
    -------
    MatrixDerivatives

    Raises
    ------
    InputError
        For a name of another form or an item the vehicle does not have.
    """
    vehicle = as_vehicle(vehicle)
    found = parse_equipment_name(name)
    if found is None or found[0] >= len(vehicle.equipment):
        have = len(vehicle.equipment)
        raise InputError(
            "name", name, f"must be eq<i>_mass|freq|zeta|x for an item i <= {have} of the vehicle"
        )
    index, field = found
    item = vehicle.equipment[index]
    nb = model_bending(model, vehicle, n_bending)
    nc, ne = 2 + nb, len(vehicle.equipment)
    n = nc + 6 + ne
    dof = nc + 6 + index
    g = np.zeros(n)
    g[:nc], g[dof] = -carbody_shape(vehicle, [item.x], nb)[0], 1.0
    U = np.outer(g, g)
    w, m, z = item.omega, item.mass, item.zeta
    dM, dC, dK = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    if field == "mass":
        dM[dof, dof] = 1.0
        dC, dK = 2 * z * w * U, w**2 * U
    elif field == "frequency_hz":
        dC, dK = 4 * np.pi * z * m * U, 4 * np.pi * m * w * U
    elif field == "zeta":
        dC = 2 * m * w * U
    else:  # x: g' = -dφ/dx = dφ/ds, the nose-up slope row of eq. (1)
        dg = np.zeros(n)
        dg[:nc] = carbody_shape(vehicle, [item.x], nb, derivative=1)[0]
        dU = np.outer(dg, g) + np.outer(g, dg)
        dC, dK = item.damping * dU, item.stiffness * dU
    zero = np.zeros((n, 4))
    return MatrixDerivatives(name, dM, dC, dK, zero, zero.copy())
