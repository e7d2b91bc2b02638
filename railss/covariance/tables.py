"""The speed-independent tables of the batched residue form, from poles and residues alone.

The sums of :func:`railss.covariance.batched.covariance_batch` over the second
pole of a pair and over the axle pairs of one lag do not depend on the speed:
they are tables of the weighted responses' poles and residues (eqs. 27-28)
and of the axle offsets (eq. 6).  They are built here from arrays, so that
:attr:`railss.covariance.spectral.SpectralModel.batch_tables` keeps them on
the spectral model and the batched form reads them there: the calls go one
way, from the batched form to the spectral model to this module.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["GAP", "KernelTables", "residue_tables", "stack_tables", "take_rows"]

GAP = 1e-3
"""Relative distance below which two poles count as coinciding (the Lyapunov fallback)."""


class KernelTables(NamedTuple):
    """The fixed poles, lags, residues and axle distances of :mod:`railss.covariance.kernel`.

    Each array may carry a leading axis of the speeds (one vehicle per
    speed, as in a sweep), or none (one vehicle or closed loop for all).

    Parameters
    ----------
    half : ndarray, shape (..., nh)
        One pole of each conjugate pair of ``G_j`` (Im p > 0), the complex
        ones first; a pole kept as complex may have Im p = 0.
    n_complex : int
        How many of ``half`` are taken as complex.
    lags : ndarray, shape (..., 5)
        The axle-pair lags 0, d1, d2, d1 + d2 and 2 d1 + d2 (eq. 6), m.
    R : ndarray, shape (..., nC + nh + n_direct, 4 mo)
        Rows of ``G_j`` at a point s from ``1/(s - p)``: ``Re r, -Im r`` of
        each complex pole in turn (the factor 2 of ``2 Re`` folded in), the
        residue of each real pole, then the direct part ``De``, ``Dd``;
        columns (axle j, output).
    n_direct : int
        0, or 2 when ``G_j`` has a direct part ``De_j + s Dd_j``.
    dist : ndarray, shape (..., 10)
        Axle-pair distances ``d_jk >= 0`` of the pairs ``j <= k``, m.
    """

    half: np.ndarray  # (..., nh): one pole of each conjugate pair, the complex ones first
    n_complex: int  # how many of ``half`` are complex
    lags: np.ndarray  # (..., 5): axle-pair lags 0, d1, d2, d1 + d2, 2 d1 + d2, m
    R: np.ndarray  # (..., nC + nh + n_direct, 4 mo): Re r, -Im r of each complex pole, real, De, Dd
    n_direct: int  # 0, or 2 when G_j has a direct part De_j + s Dd_j
    dist: np.ndarray  # (..., 10): axle-pair distances d_jk >= 0 (j <= k), m


def take_rows(kt: KernelTables, rows) -> KernelTables:
    """The tables of some rows of tables that have a leading axis (one vehicle per row).

    Parameters
    ----------
    kt : KernelTables
        Tables with a leading axis.
    rows : int, slice or ndarray of int
        The rows taken (an int drops the axis).

    Returns
    -------
    KernelTables
    """
    return kt._replace(half=kt.half[rows], lags=kt.lags[rows], R=kt.R[rows], dist=kt.dist[rows])


class _BatchTables(NamedTuple):
    """Speed-independent parts of the residue form, for :func:`covariance_batch`.

    Every pole is kept as complex (``n_complex`` is the pole count: a real
    pole has ``Im = 0``), one of each conjugate pair (``half``), with the
    factor 2 of ``2 Re`` folded into the tables (real poles keep 1).
    Complex coefficients multiply the tables as interleaved real arrays
    (``c.view(float)``), so the rows of ``T`` are ``Re T, −Im T`` in turn;
    its columns are the entries ``i <= j`` of Σ, each as ``X[i, j] + X[j, i]``.
    """

    kernel: KernelTables  # poles, lags, residues R (rows Re r, -Im r), distances
    T: np.ndarray  # (5 * 2 nh, nc (nc + 1) / 2): Σ over the pairs of a lag of w r_jp G_k(-p)ᵀ
    near: np.ndarray | None  # (k, 2): intervals of u = V Ω (rad/s) where -u meets a pole of G


def _interleave(z: np.ndarray) -> np.ndarray:
    """Rows ``Re z[i], -Im z[i]`` in turn: ``c.view(float) @ out == Re(c @ z)``."""
    out = np.empty((z.shape[0], 2, *z.shape[1:]))
    out[:, 0], out[:, 1] = z.real, -z.imag
    return out.reshape(2 * z.shape[0], *z.shape[1:])


def _interleave_rows(z: np.ndarray) -> np.ndarray:
    """:func:`_interleave` of each matrix of a stack ``z[v]`` of shape (n, k)."""
    out = np.empty((z.shape[0], z.shape[1], 2, z.shape[2]))
    out[:, :, 0], out[:, :, 1] = z.real, -z.imag
    return out.reshape(z.shape[0], 2 * z.shape[1], z.shape[2])


# the axle pairs j <= k (np.triu_indices(4)) and their weights (1/2 on the diagonal,
# whose sum X + Xᵀ counts twice); their distances are n1 d1 + n2 d2 with
# d1 = 2 a_b, d2 = 2 (a_c - a_b) (eq. 6), in the groups (0, 0), (1, 0), (0, 1),
# (1, 1) and (2, 1) of the lags 0, d1, d2, d1 + d2, 2 d1 + d2
_PAIR_J = np.array([0, 0, 0, 0, 1, 1, 1, 2, 2, 3])
_PAIR_K = np.array([0, 1, 2, 3, 1, 2, 3, 2, 3, 3])
_PAIR_WEIGHT = np.where(_PAIR_J == _PAIR_K, 0.5, 1.0)
_PAIR_LAG = np.array([0, 1, 3, 4, 0, 2, 3, 0, 1, 0])
_LAG_WEIGHTS = np.zeros((5, 4, 4))
_LAG_WEIGHTS[_PAIR_LAG, _PAIR_J, _PAIR_K] = _PAIR_WEIGHT
# offsets @ _DIST_LAGS: the ten distances offset_j - offset_k, then the lags 0, d1 = offset_1 -
# offset_2, d2 = offset_2 - offset_3, d1 + d2 and 2 d1 + d2
_DIST_LAGS = np.zeros((4, 15))
_DIST_LAGS[_PAIR_J, np.arange(10)] += 1.0
_DIST_LAGS[_PAIR_K, np.arange(10)] -= 1.0
_DIST_LAGS[:, 11:] = np.array([[1, 0, 1, 2], [-1, 1, 0, -1], [0, -1, -1, -1], [0, 0, 0, 0]])


def residue_tables(
    poles: np.ndarray, rG: np.ndarray, M_GG: np.ndarray, offsets: np.ndarray
) -> _BatchTables:
    """The speed-independent tables of :func:`railss.covariance.batched.covariance_batch`.

    Parameters
    ----------
    poles, rG, M_GG : ndarray
        :attr:`railss.covariance.spectral.SpectralModel.weighted_poles` of one vehicle.
    offsets : ndarray, shape (4,)
        The axle offsets of eq. (6) (:func:`railss.track.excitation.axle_offsets`).

    Returns
    -------
    _BatchTables
        Poles, lags, the lag-sum table, residues, the axle-pair distances and
        the intervals of ``V Ω`` of the Lyapunov fallback (whatever the track).
    """
    kt, T = stack_tables(poles[None], rG[None], M_GG[None], offsets[None])
    # |u + p| < gap u for u = V Ω: (1 - gap²) u² + 2 Re p u + |p|² < 0 between two
    # roots, which are real only for poles with |Im p| < gap |Re p| / sqrt(1 - gap²)
    near = []
    for q in poles[np.abs(poles.imag) < GAP * np.abs(poles.real)].tolist():
        disc = q.real**2 - (1 - GAP**2) * abs(q) ** 2
        if disc > 0:
            u = np.array([-q.real - disc**0.5, -q.real + disc**0.5]) / (1 - GAP**2)
            near.append(u)
    near = np.array(near).reshape(-1, 2)
    return _BatchTables(take_rows(kt, 0), T[0], near)


def stack_tables(
    poles: np.ndarray, rG: np.ndarray, M_GG: np.ndarray, offsets: np.ndarray
) -> tuple[np.ndarray, ...]:
    """The tables of :func:`residue_tables` for a stack of vehicles (leading axis).

    Parameters
    ----------
    poles, rG, M_GG : ndarray
        :func:`railss.covariance.spectral.weighted_residues` of each vehicle, shapes
        (nv, n), (nv, 4, n, nc) and (nv, n, n); every vehicle with as many
        poles of ``Im p >= 0``.
    offsets : ndarray, shape (nv, 4)
        :func:`railss.covariance.spectral.axle_offsets` of each vehicle.

    Returns
    -------
    kernel : KernelTables
        Poles, lags, residues and distances, each with a leading axis of the vehicles.
    T : ndarray, shape (nv, 5 * 2 nh, nc (nc + 1) / 2)
        The lag-sum table of each vehicle (:class:`_BatchTables`).
    """
    nv, nc = rG.shape[0], rG.shape[-1]
    keep = np.nonzero(poles.imag >= 0)[1].reshape(nv, -1)
    nh = keep.shape[1]
    at = (np.arange(nv)[:, None], keep)
    half = poles[at]
    factor = np.where(half.imag > 0, 2.0, 1.0)
    r_h = np.swapaxes(rG.swapaxes(1, 2)[at], 1, 2) * factor[:, None, :, None]
    # U_k(p) = G_k(-p) = Σ_q rG[k, q] / (-(p + q)): the sum over the second pole
    Gm_h = np.matmul(M_GG[at][:, None], rG)  # Gm_h[k, p] = G_k(-p) for the poles kept
    # distances d_jk >= 0 (axle j ahead of axle k) and the five lags, linear in the offsets
    dist_lags = np.matmul(offsets[:, None, :], _DIST_LAGS)[:, 0]
    dist, lags = dist_lags[:, :10], dist_lags[:, 10:]
    Y = np.matmul(_LAG_WEIGHTS, Gm_h.reshape(nv, 1, 4, -1)).reshape(nv, 5, 4, nh, nc)
    # T[lag, p] = Σ_jk w r_jp G_k(-p)ᵀ over the pairs of that lag
    T = np.matmul(np.transpose(r_h, (0, 2, 3, 1))[:, None], np.swapaxes(Y, 2, 3))
    T = _interleave_rows(T.reshape(nv, 5 * nh, nc * nc))
    i, j = np.triu_indices(nc)
    T = T[..., i * nc + j] + T[..., j * nc + i]  # the entries i <= j of X + Xᵀ
    r_flat = np.swapaxes(r_h, 1, 2).reshape(nv, nh, 4 * nc)
    R = np.empty((nv, 2 * nh, 4 * nc))
    R[:, 0::2], R[:, 1::2] = r_flat.real, -r_flat.imag
    return KernelTables(half, nh, lags, R, 0, dist), T
