"""The printed (±) route: the paper's symmetric and antisymmetric systems (eqs. 21-22).

The carbody centre splits the vehicle into a symmetric and an antisymmetric
half; the printed matrices, with the misprints of the paper corrected, are
checked against the physical assembly of :mod:`railss.model.eom`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..vehicle.beam import beam_modes
from ..vehicle.modaldata import BeamCarbody
from ..vehicle.params import Vehicle
from .eom import EquationsOfMotion, Model, check_model

__all__ = ["antisymmetric_model", "pm_transform", "symmetric_model"]


# ------------------------------------------------------------ printed (±) route
def _pm_parts(v: Vehicle, sign: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Corrected printed M±, C±, K± of eqs. (21)-(22) for the flexible carbody."""
    modes = beam_modes(v.L, 2)
    l1 = np.array([v.L / 2 + v.a_c])  # front pivot, from the rear end (eq. 19)
    X = modes.shape(l1)[:, 0]
    dX = modes.shape(l1, 1)[:, 0]
    m_m, k_m, c_m = v.modal_mass(2), v.modal_stiffness(2), v.modal_damping(2)

    def block(kz: float, kx: float, kth: float, kb: float, km: float, eps: float, lam: float):
        A2 = 2 * (kx * v.h_c * v.h_b - kth)  # K_2 / C_2
        A3 = 4 * kb * v.a_b**2 + 2 * kx * v.h_b**2 + 2 * kth  # K_3 / C_3
        rot = kx * v.h_c**2 + kth
        A_mode = km + 4 * kz * eps**2 + 4 * rot * lam**2  # K_1 / C_1, K_6 / C_6
        if sign > 0:
            return np.array(
                [
                    [4 * kz, 4 * kz * eps, -4 * kz, 0, 0],
                    [4 * kz * eps, A_mode, -4 * kz * eps, 2 * A2 * lam, 4 * kx * v.h_c * lam],
                    [-2 * kz, -2 * kz * eps, 2 * kz + 4 * kb, 0, 0],  # printed: 2k_zc
                    [0, A2 * lam, 0, A3, 2 * kx * v.h_b],
                    [0, 2 * kx * v.h_c * lam, 0, 2 * kx * v.h_b, 2 * kx],
                ]
            )
        A4 = 4 * (kz * v.a_c**2 + rot)
        A5 = 4 * (kz * v.a_c * eps + rot * lam)
        return np.array(
            [
                [A4, A5, -4 * kz * v.a_c, 2 * A2, 4 * kx * v.h_c],  # printed: -4k_zc
                [A5, A_mode, -4 * kz * eps, 2 * A2 * lam, 4 * kx * v.h_c * lam],
                [-2 * kz * v.a_c, -2 * kz * eps, 2 * kz + 4 * kb, 0, 0],  # printed: 2k_zc
                [A2, A2 * lam, 0, A3, 2 * kx * v.h_b],
                [2 * kx * v.h_c, 2 * kx * v.h_c * lam, 0, 2 * kx * v.h_b, 2 * kx],
            ]
        )

    j = 0 if sign > 0 else 1
    K = block(v.k_zc, v.k_xc, v.k_thc, v.k_zb, k_m[j], X[j], dX[j])
    C = block(v.c_zc, v.c_xc, v.c_thc, v.c_zb, c_m[j], X[j], dX[j])
    M = np.diag([v.m_c if sign > 0 else v.J_c, m_m[j], v.m_b, v.J_b, v.m_b])
    return M, C, K


def _pm_model(vehicle: Vehicle, model: Model, sign: int) -> EquationsOfMotion:
    check_model(model)
    carbody = vehicle.carbody
    beam = isinstance(carbody, BeamCarbody)
    if not beam or (model == "flexible" and carbody.n_bending != 2):
        raise InputError(
            "vehicle",
            f"{carbody.n_bending} bending modes" if beam else f"carbody from {carbody.name}",
            "the printed ± systems of eqs. (21)-(22) hold only for the paper's beam with two "
            "bending modes: use railss.model.eom.physical_model (and pm_transform to split it)",
        )
    if vehicle.equipment:
        raise InputError(
            "vehicle",
            f"{len(vehicle.equipment)} equipment items",
            "the printed ± systems of eqs. (21)-(22) have no equipment: use "
            "railss.model.eom.physical_model",
        )
    M, C, K = _pm_parts(vehicle, sign)
    # P and R of eqs. (21)-(22); printed row 4 lacks the moment arm a_b
    R = np.zeros((5, 2))
    P = np.zeros((5, 2))
    R[2, 0], R[3, 1] = 4 * vehicle.k_zb, 4 * vehicle.k_zb * vehicle.a_b
    P[2, 0], P[3, 1] = 4 * vehicle.c_zb, 4 * vehicle.c_zb * vehicle.a_b
    tag = "plus" if sign > 0 else "minus"
    coords = tuple(f"p{i}_{tag}" for i in range(1, 6))
    inputs = (f"eta1_{tag}", f"eta2_{tag}")
    if model == "rigid":
        keep = [0, 2, 3, 4]
        M, C, K = (a[np.ix_(keep, keep)] for a in (M, C, K))
        R, P = R[keep], P[keep]
        coords = tuple(coords[i] for i in keep)
    return EquationsOfMotion(M, C, K, R, P, coords, inputs)


def symmetric_model(vehicle: Vehicle, model: Model = "flexible") -> EquationsOfMotion:
    """The symmetric system of eq. (21), printed matrices with misprints corrected.

    Coordinates p+ of eq. (15): ``z_c, T_2, (z_b1+z_b2)/2, (theta_b1-theta_b2)/2,
    (x_b1-x_b2)/2`` (``T_2`` dropped for the rigid carbody).  Inputs are the
    symmetric excitation modes eta1+, eta2+ of eq. (17).  Rows are the paper's
    combined equations (row 3 is the average of the two bogie bounce
    equations), which is why C+ and K+ are not symmetric.

    Parameters
    ----------
    vehicle : Vehicle
        With the beam carbody of two bending modes (the paper's).
    model : {'flexible', 'rigid'}

    Returns
    -------
    EquationsOfMotion

    Raises
    ------
    InputError
        The vehicle's carbody is modal data, or a beam with other than two
        bending modes, or it has equipment: use :func:`physical_model`.
    """
    return _pm_model(vehicle, model, +1)


def antisymmetric_model(vehicle: Vehicle, model: Model = "flexible") -> EquationsOfMotion:
    """The antisymmetric system of eq. (22), printed matrices with misprints corrected.

    Coordinates p- of eq. (16): ``theta_c, T_3, (z_b1-z_b2)/2,
    (theta_b1+theta_b2)/2, (x_b1+x_b2)/2``; inputs eta1-, eta2- of eq. (18).

    Parameters
    ----------
    vehicle : Vehicle
        With the beam carbody of two bending modes (the paper's).
    model : {'flexible', 'rigid'}

    Returns
    -------
    EquationsOfMotion

    Raises
    ------
    InputError
        As for :func:`symmetric_model`.
    """
    return _pm_model(vehicle, model, -1)


def pm_transform(n_bending: int = 2) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The change of coordinates and of equations of eqs. (15)-(18).

    Returns ``(S, W, U)`` such that the physical coordinates are
    ``q = S [p+; p-]``, the combined equations are ``W`` times the physical
    ones, and the per-axle inputs are ``eta = U [eta+; eta-]``.  Then
    ``W M S`` is block-diagonal with blocks M+ and M- (likewise C, K), and
    ``W R U`` is block-diagonal with blocks R (the ± systems decouple).

    The symmetric bending modes T_2, T_4, ... go to the + system and the
    antisymmetric T_3, T_5, ... to the - system.

    Parameters
    ----------
    n_bending : int
        Number of bending modes of the physical model (0 for the rigid one).

    Returns
    -------
    S : ndarray, shape (8 + n_bending, 8 + n_bending)
    W : ndarray, shape (8 + n_bending, 8 + n_bending)
    U : ndarray, shape (4, 4)
    """
    nc = 2 + n_bending
    n = nc + 6
    sym = [0, *range(2, nc, 2)]  # z_c, T_2, T_4, ...
    anti = [1, *range(3, nc, 2)]  # theta_c, T_3, ...
    zb1, tb1, xb1, zb2, tb2, xb2 = range(nc, nc + 6)
    cols = []
    for group, bogie in ((sym, ((1, 1), (1, -1), (1, -1))), (anti, ((1, -1), (1, 1), (1, 1)))):
        for i in group:
            col = np.zeros(n)
            col[i] = 1
            cols.append(col)
        for (a, b), (r1, r2) in zip(bogie, ((zb1, zb2), (tb1, tb2), (xb1, xb2)), strict=True):
            col = np.zeros(n)
            col[r1], col[r2] = a, b
            cols.append(col)
    S = np.column_stack(cols)
    W = S.T.copy()
    W[np.abs(S.T).sum(axis=1) == 2] /= 2  # bogie rows: average of the two bogie equations
    h = np.array([[1, 1, 1, 1], [1, -1, -1, 1], [1, 1, -1, -1], [1, -1, 1, -1]]) / 4.0
    U = np.linalg.inv(h)  # eqs. (17)-(18): [eta+; eta-] = h eta
    return S, W, U
