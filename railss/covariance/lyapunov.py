"""The Lyapunov form of the covariance of eq. (29): the chain's state covariance, lags exact.

The chain shaping filter → Wa·Wb → one copy of the vehicle per axle is driven
by unit white noise; ``A P + P Aᵀ + B Bᵀ = 0`` gives its state covariance and
``R_jk(Δ) = C_j expm(A Δ) P C_kᵀ`` the lagged cross-covariances.  Slower than
the residue form of :mod:`railss.covariance.spectral`, the same mathematics in
state-space form, and its fallback when poles nearly coincide.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..standards.weighting import wab_abcd
from ..track.excitation import axle_offsets, shaping_matrices
from ..vehicle.params import Vehicle

if TYPE_CHECKING:
    from .spectral import SpectralModel

__all__ = ["covariance_lyapunov", "lagged_lyapunov"]


def _pair_lags(vehicle: Vehicle, V: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    tau = axle_offsets(vehicle) / V
    j, k = np.triu_indices(4)
    weight = np.where(j == k, 0.5, 1.0)
    return j, k, tau[j] - tau[k], weight


def _chain(sm: SpectralModel, V: float, track):
    """State-space chain w -> F -> Wa·Wb -> vehicle copy per axle; outputs z_j."""
    A_v, B_eff, C_v, D_v = sm.state_space
    nv, nc = A_v.shape[0], sm.n_carbody
    Aw, Bw, Cw, _ = wab_abcd(sm.standard)
    Af, Bf = shaping_matrices(track, V)  # states (eta, eta'), no feedthrough
    nw = Aw.shape[0]
    n = 2 + nw + 4 * nv
    Abig = np.zeros((n, n))
    Abig[:2, :2] = Af
    Abig[2 : 2 + nw, 2 : 2 + nw] = Aw
    Abig[2 : 2 + nw, 0:1] = Bw  # weighting driven by eta
    Cxi = np.zeros((1, n))
    Cxi[0, 2 : 2 + nw] = Cw[0]  # xi = Wab eta (weighting commutes with the vehicle)
    Cs = []
    for j in range(4):
        sl = slice(2 + nw + j * nv, 2 + nw + (j + 1) * nv)
        Abig[sl, sl] = A_v
        Abig[sl, :] += B_eff[:, j : j + 1] @ Cxi
        Cj = np.zeros((nc, n))
        Cj[:, sl] = C_v
        Cj += D_v[:, j : j + 1] @ Cxi
        Cs.append(Cj)
    Bbig = np.zeros((n, 1))
    Bbig[:2] = Bf
    return Abig, Bbig, Cs


def covariance_lyapunov(sm: SpectralModel, V: float, A) -> np.ndarray:
    """Covariance of the weighted carbody-coordinate accelerations (Lyapunov form).

    ``R_jk(Δ) = C_j expm(A Δ) P C_kᵀ`` with ``A P + P Aᵀ + B Bᵀ = 0``, summed
    over the axle pairs; see the module docstring.  Same result as
    :func:`covariance_residue`.

    Parameters
    ----------
    sm : SpectralModel
    V : float
        Speed, m/s.
    A : float, str or TrackSpectrum
        Track constant of eq. (23), rad·m, or a track with a stable spectral
        factor (:func:`railss.track.excitation.shaping_factor`).

    Returns
    -------
    ndarray, shape (nc, nc)
    """
    return lagged_lyapunov(sm.vehicle, V, *_chain(sm, V, A))


def lagged_lyapunov(vehicle: Vehicle, V: float, Abig, Bbig, Cs) -> np.ndarray:
    """``Σ_jk R_jk(Δ_jk) + transpose`` from the chain's Lyapunov solution, the lags exact.

    The chain (shaping filter → (Wa·Wb →) one copy of the system per axle)
    mixes states of very different scales, and the Lyapunov solve is accurate
    only relative to the largest state covariance, so it is balanced first.

    Parameters
    ----------
    vehicle : Vehicle
        Gives the axle lags (:func:`_pair_lags`).
    V : float
        Speed, m/s.
    Abig, Bbig : ndarray
        The chain driven by unit white noise.
    Cs : sequence of ndarray
        The output rows of axle j's copy, one matrix per axle.

    Returns
    -------
    ndarray, shape (m, m)
        With ``R_jk(Δ) = C_j expm(A Δ) P C_kᵀ``.
    """
    import scipy.linalg  # the fallback only: not at start-up

    _, (d, _) = scipy.linalg.matrix_balance(Abig, permute=False, separate=True)
    Abig = Abig * (1.0 / d)[:, None] * d[None, :]
    Bbig = Bbig / d[:, None]
    Cs = [C * d[None, :] for C in Cs]
    Q = Bbig @ Bbig.T
    P = scipy.linalg.solve_continuous_lyapunov(Abig, -(Q + Q.T) / 2)
    X = np.zeros((Cs[0].shape[0], Cs[0].shape[0]))
    for jj, kk, dt, w in zip(*_pair_lags(vehicle, V), strict=True):
        X += w * Cs[jj] @ scipy.linalg.expm(Abig * dt) @ P @ Cs[kk].T
    return X + X.T
