"""The Lyapunov form of the covariance of eq. (29): the chain's state covariance, lags exact.

The chain shaping filter → Wa·Wb (fed the track's acceleration) → one copy of
the vehicle per axle (:func:`acceleration_chain`) is driven by unit white
noise; ``A P + P Aᵀ + B Bᵀ = 0`` gives its state covariance and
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

__all__ = ["acceleration_chain", "covariance_lyapunov", "lagged_lyapunov"]


def _pair_lags(vehicle: Vehicle, V: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    tau = axle_offsets(vehicle) / V
    j, k = np.triu_indices(4)
    weight = np.where(j == k, 0.5, 1.0)
    return j, k, tau[j] - tau[k], weight


def _chain(sm: SpectralModel, V: float, track):
    """State-space chain w -> F -> Wa·Wb -> vehicle copy per axle; outputs z_j."""
    A_v, B_eff, C_v, _ = sm.state_space
    return acceleration_chain(track, V, sm.standard, A_v, B_eff, C_v)


def acceleration_chain(track, V: float, standard: str, A_v, B_e, C_v):
    """The Lyapunov chain for weighted accelerations, driven by the track's acceleration.

    White noise → shaping filter (``eta``, ``eta'``) → Wa·Wb fed ``eta''`` →
    one copy per axle of ``G̃ = (A_v, A_v⁻² B_e, C_v, 0)``.  An acceleration
    response ``G(s) = D + C_v (sI − A_v)⁻¹ B_e`` of a stable vehicle has
    ``G(0) = G'(0) = 0`` (a constant or ramp displacement of the track moves
    the vehicle with it, unaccelerated), so ``G(s) = s² G̃(s)`` exactly, and
    ``z_j = G̃_j Wab (s² F) w``: the weighting and the vehicle copies see the
    track's acceleration, not its displacement.  In the displacement-driven
    chain, the weighting's states and the vehicle's follow the large, slow
    track displacement quasi-statically, and the small accelerations are
    differences of them: at 2 km/h that cost seven digits.

    Parameters
    ----------
    track : str, float or TrackSpectrum
        A spectrum with a stable factor.
    V : float
        Speed, m/s.
    standard : str
        The weighting (:func:`railss.standards.weighting.wab_abcd`).
    A_v, B_e, C_v : ndarray
        The vehicle (or closed loop): states, the displacement input per axle
        (velocity inputs folded in, ``B_e = B_eta + A B_eta'``), and the
        acceleration outputs.

    Returns
    -------
    Abig, Bbig : ndarray
        The chain driven by unit white noise.
    Cs : list of ndarray
        The output rows of axle j's copy.
    """
    nv, nc = A_v.shape[0], C_v.shape[0]
    Aw, Bw, Cw, _ = wab_abcd(standard)
    Af, Bf = shaping_matrices(track, V)  # states (eta, eta'), no feedthrough
    nw = Aw.shape[0]
    n = 2 + nw + 4 * nv
    Abig = np.zeros((n, n))
    Abig[:2, :2] = Af
    Abig[2 : 2 + nw, 2 : 2 + nw] = Aw
    Abig[2 : 2 + nw, :2] = Bw @ Af[1:2]  # eta'' = Af[1] (eta, eta') + g w
    Bbig = np.zeros((n, 1))
    Bbig[:2] = Bf
    Bbig[2 : 2 + nw] = Bw * Bf[1, 0]
    Cxi = np.zeros((1, n))
    Cxi[0, 2 : 2 + nw] = Cw[0]  # xi'' = Wab eta'' (no feedthrough: Wab strictly proper)
    Bt = np.linalg.solve(A_v, np.linalg.solve(A_v, B_e))
    Cs = []
    for j in range(4):
        sl = slice(2 + nw + j * nv, 2 + nw + (j + 1) * nv)
        Abig[sl, sl] = A_v
        Abig[sl, :] += Bt[:, j : j + 1] @ Cxi
        Cj = np.zeros((nc, n))
        Cj[:, sl] = C_v
        Cs.append(Cj)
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
    return lagged_lyapunov(sm.vehicle, V, *_chain(sm, V, A), rescale=True)


def lagged_lyapunov(
    vehicle: Vehicle, V: float, Abig, Bbig, Cs, *, rescale: bool = False
) -> np.ndarray:
    """``Σ_jk R_jk(Δ_jk) + transpose`` from the chain's Lyapunov solution, the lags exact.

    The chain (shaping filter → (Wa·Wb →) one copy of the system per axle)
    mixes states of very different scales, and the Lyapunov solve is accurate
    only relative to the largest state covariance, so the chain is balanced
    first.  With ``rescale`` it is solved again with every state scaled by
    its standard deviation from the first solve: in the chain of
    :func:`acceleration_chain` the slow track poles at low speed give the
    shaping filter's two states a variance many orders above the rest, which
    all live on the scale of the outputs (2 km/h: 1e-10 → 4e-12 against the
    direct integral).  The displacement-driven chains of the closed loop's
    forces and strokes are solved once: there the scaling loses digits.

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
    rescale : bool
        Solve a second time with the states scaled by their deviations.

    Returns
    -------
    ndarray, shape (m, m)
        With ``R_jk(Δ) = C_j expm(A Δ) P C_kᵀ``.
    """
    import scipy.linalg  # the fallback only: not at start-up

    _, (d, _) = scipy.linalg.matrix_balance(Abig, permute=False, separate=True)
    for _ in range(2 if rescale else 1):  # balanced (then scaled by the states' deviations)
        Abig = Abig * (1.0 / d)[:, None] * d[None, :]
        Bbig = Bbig / d[:, None]
        Cs = [C * d[None, :] for C in Cs]
        Q = Bbig @ Bbig.T
        P = scipy.linalg.solve_continuous_lyapunov(Abig, -(Q + Q.T) / 2)
        d = np.sqrt(np.abs(np.diag(P)))
        d[~(d > 0)] = 1.0
    X = np.zeros((Cs[0].shape[0], Cs[0].shape[0]))
    for jj, kk, dt, w in zip(*_pair_lags(vehicle, V), strict=True):
        X += w * Cs[jj] @ scipy.linalg.expm(Abig * dt) @ P @ Cs[kk].T
    return X + X.T
