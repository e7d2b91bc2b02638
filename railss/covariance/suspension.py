r"""The suspension outputs and the passive vehicle as channels for exact covariances and gradients.

Outputs (a deflection is the upper body minus the lower one; bogie 1 leads):

* ``d_sec1``, ``d_sec2``: the carbody at pivot i minus bogie i (eq. 8), m;
* ``d_prim1`` .. ``d_prim4``: bogie at axle j (``z_b ± a_b θ_b``, eq. 14)
  minus the irregularity under it, m;
* ``Q_dyn1`` .. ``Q_dyn4``: the primary vertical force on axle j, both sides,
  spring plus damper, ``2 k_zb d_prim + 2 c_zb d_prim'``, N.  Its damper
  term reads the track velocity ``η_j'`` directly; the shaping filter of
  eq. (25) falls as ``1/s²``, so the covariance of
  :mod:`railss.covariance.gradient` is finite and exact (the direct
  integral converges only as ``1/ω``: :func:`railss.covariance.gradient`'s
  users check it with an analytic tail);
* ``Q_ratio1`` .. ``Q_ratio4``: ``Q_dyn`` over the static axle load
  (:func:`static_axle_loads`).

The channels carry their tangents with respect to named parameters
(:mod:`railss.model.sensitivity`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ..model.assembly import geometry_units, suspension_values
from ..model.eom import model_bending, unit_model
from ..model.statespace import first_order
from ..model.tangents import parameter_tangents
from ..track.excitation import axle_offsets
from ..vehicle.carbody import carbody_shape
from ..vehicle.equipment import parse_equipment_name
from ..vehicle.equipment import static_axle_loads as equipment_axle_loads
from ..vehicle.params import Vehicle
from .gradient import Channel

__all__ = [
    "G_ACCEL",
    "LOAD_SHARES",
    "SUSPENSION_OUTPUTS",
    "load_tangent",
    "passive_channels",
    "static_axle_loads",
    "suspension_rows",
]

G_ACCEL = 9.81
"""Gravity for the static axle load, m/s²."""

SUSPENSION_OUTPUTS = (
    *((f"d_sec{i}", "m") for i in (1, 2)),
    *((f"d_prim{j}", "m") for j in (1, 2, 3, 4)),
    *((f"Q_dyn{j}", "N") for j in (1, 2, 3, 4)),
    *((f"Q_ratio{j}", "-") for j in (1, 2, 3, 4)),
)
"""``(name, unit)`` of each suspension output, in the order of the rows."""

LOAD_SHARES: list[Callable[[Vehicle], np.ndarray]] = []
"""Extra static loads on the four axles, N, one function of the vehicle each.

The hook for suspended equipment: an element that adds weight appends a
function giving its share on axles 1-4 (and registers the tangents of its
parameters in :data:`LOAD_TANGENTS`).
"""

LOAD_TANGENTS: dict[str, Callable[[Vehicle], np.ndarray]] = {
    "m_c": lambda v: np.full(4, G_ACCEL / 4),
    "m_b": lambda v: np.full(4, G_ACCEL / 2),
}
"""Parameter -> derivative of :func:`static_axle_loads` (N per unit); others have none."""


def load_tangent(name: str) -> Callable[[Vehicle], np.ndarray]:
    """The derivative of :func:`static_axle_loads` with respect to a parameter, N per unit.

    :data:`LOAD_TANGENTS`, an equipment item's mass (its statical share on
    each axle) and its position (the share moves from the front pivot to the
    rear one as x grows); zero for any other parameter.

    Parameters
    ----------
    name : str

    Returns
    -------
    callable
        ``f(vehicle) -> ndarray, shape (4,)``.
    """
    if name in LOAD_TANGENTS:
        return LOAD_TANGENTS[name]
    found = parse_equipment_name(name)
    if found is not None and found[1] == "mass":

        def share(vehicle: Vehicle) -> np.ndarray:
            item = vehicle.equipment[found[0]]
            s = 0.5 + (vehicle.L / 2 - item.x) / (2 * vehicle.a_c)  # on the front pivot
            return G_ACCEL / 2 * np.array([s, s, 1 - s, 1 - s])

        return share
    if found is not None and found[1] == "x":

        def moved(vehicle: Vehicle) -> np.ndarray:  # ∂s/∂x = -1/(2 a_c) of the share above
            item = vehicle.equipment[found[0]]
            return -G_ACCEL * item.mass / (4 * vehicle.a_c) * np.array([1.0, 1.0, -1.0, -1.0])

        return moved
    return lambda vehicle: np.zeros(4)


def static_axle_loads(vehicle: Vehicle) -> np.ndarray:
    """The static load on each axle, N: ``(m_c/2 + m_b) g / 2`` plus :data:`LOAD_SHARES`.

    With equipment, its share by statics
    (:func:`railss.vehicle.equipment.static_axle_loads`).

    Parameters
    ----------
    vehicle : Vehicle

    Returns
    -------
    ndarray, shape (4,)
    """
    base = np.full(4, (vehicle.m_c / 2 + vehicle.m_b) * G_ACCEL / 2)
    if vehicle.equipment:
        base = np.array(equipment_axle_loads(vehicle, G_ACCEL))
    return base + sum((share(vehicle) for share in LOAD_SHARES), np.zeros(4))


def suspension_rows(vehicle: Vehicle, nb: int, n_states: int) -> tuple[np.ndarray, np.ndarray]:
    """Output rows of d_sec, d_prim and Q_dyn on the state ``[q; q']`` and ``[η; η']``.

    Parameters
    ----------
    vehicle : Vehicle
    nb : int
        Bending modes of the model.
    n_states : int
        Columns of the state (``2 n_dof``, more for a closed loop: zeros).

    Returns
    -------
    C : ndarray, shape (10, n_states)
    D : ndarray, shape (10, 8)
    """
    n, nc = 8 + nb + len(vehicle.equipment), 2 + nb
    pivots = np.array([vehicle.L / 2 - vehicle.a_c, vehicle.L / 2 + vehicle.a_c])
    w = carbody_shape(vehicle, pivots, nb)  # (2, nc)
    C, D = np.zeros((10, n_states)), np.zeros((10, 8))
    for i in range(2):
        zb, thb = nc + 3 * i, nc + 3 * i + 1
        C[i, :nc] = w[i]
        C[i, zb] -= 1.0
        for side, j in ((1.0, 2 * i), (-1.0, 2 * i + 1)):
            g = np.zeros(n)
            g[zb], g[thb] = 1.0, side * vehicle.a_b
            C[2 + j, :n] = g
            D[2 + j, j] = -1.0
            C[6 + j, :n] = 2 * vehicle.k_zb * g
            C[6 + j, n : 2 * n] = 2 * vehicle.c_zb * g
            D[6 + j, j], D[6 + j, 4 + j] = -2 * vehicle.k_zb, -2 * vehicle.c_zb
    return C, D


def _force_tangents(C, D, vehicle: Vehicle, names: Sequence[str], n: int):
    """Tangents of the Q_dyn rows: they scale with k_zb (displacement) and c_zb (rate)."""
    q = len(names)
    dC, dD = np.zeros((q, *C.shape)), np.zeros((q, *D.shape))
    for i, name in enumerate(names):
        if name == "k_zb":
            dC[i, 6:10, :n] = C[6:10, :n] / vehicle.k_zb
            dD[i, 6:10, :4] = D[6:10, :4] / vehicle.k_zb
        elif name == "c_zb":
            dC[i, 6:10, n : 2 * n] = C[6:10, n : 2 * n] / vehicle.c_zb
            dD[i, 6:10, 4:] = D[6:10, 4:] / vehicle.c_zb
    return dC, dD


def passive_channels(
    vehicle: Vehicle, model: str, names: Sequence[str]
) -> tuple[Channel, Channel, np.ndarray]:
    """The carbody accelerations and the suspension outputs of the passive vehicle, with tangents.

    Parameters
    ----------
    vehicle : Vehicle
    model : {'flexible', 'rigid'}
    names : sequence of str
        Parameters of :data:`railss.model.sensitivity.PARAMETERS` (may be empty).

    Returns
    -------
    acc : Channel
        Carbody-coordinate accelerations (before the weighting).
    susp : Channel
        d_sec1-2, d_prim1-4, Q_dyn1-4.
    offsets : ndarray, shape (4,)
        Axle offsets, m (eq. 6).
    """
    nb = model_bending(model, vehicle)
    units = geometry_units(vehicle, nb)
    k, c, m = suspension_values([vehicle], nb)
    eom = unit_model(units, k[0], c[0], m[0])
    A, B = first_order(eom)
    if names:
        dA, dB = parameter_tangents(vehicle, nb, eom, units, names)
    else:
        dA, dB = np.zeros((0, *A.shape)), np.zeros((0, *B.shape))
    n, nc = eom.n_dof, 2 + nb
    acc = Channel(A, B, A[n : n + nc], B[n : n + nc], dA, dB, dA[:, n : n + nc], dB[:, n : n + nc])
    Cs, Ds = suspension_rows(vehicle, nb, 2 * n)
    susp = Channel(A, B, Cs, Ds, dA, dB, *_force_tangents(Cs, Ds, vehicle, names, n))
    return acc, susp, axle_offsets(vehicle)
