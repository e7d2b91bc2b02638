"""Closed-form scatter of a T-second mean-square estimate of the weighted acceleration (eq. 29).

The autocovariance of the weighted acceleration is a sum over axle pairs of
lagged exponentials (:func:`railss.covariance.spectral.residue_terms`), so the exact
variance of a finite-record mean square is an integral done in closed form,
with no frequency grid (see ``docs/simulation.rst``, "Comfort indices from the
record").
"""

from __future__ import annotations

from itertools import pairwise

import numpy as np

from ..covariance.spectral import SpectralModel, covariance_residue, residue_terms
from ..track.excitation import axle_offsets, shaping_factor, temporal_density

__all__ = ["grid_squared_integral", "predicted_scatter", "residue_scatter"]

_MAX_EIGVEC_COND = 1e8  # beyond it the residue form is not trusted (see predicted_scatter)
_MAX_GRID = 2**17  # frequencies of the fallback grid of predicted_scatter
_SERIES_RADIUS = 0.5  # |z| below which the phi-functions are summed as series
_SERIES_TERMS = 24  # 0.5**24 / 24! ~ 1e-31: far below double precision


def _phi_functions(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""``φ1 = ∫_0^1 e^{zu} du``, ``φ2 = ∫_0^1 u e^{z(1−u)} du`` and ``ψ = ∫_0^1 u e^{zu} du``.

    Closed forms ``(e^z − 1)/z``, ``(e^z − 1 − z)/z²`` and ``(e^z (z − 1) + 1)/z²``
    for ``|z| >= 0.5`` (only ``Re z <= 0`` occurs, so nothing overflows); the
    Taylor series ``Σ zⁿ/(n+1)!``, ``Σ zⁿ/(n+2)!`` and ``Σ zⁿ/(n! (n+2))`` below,
    where the closed forms would cancel.
    """
    z = np.asarray(z, dtype=complex)
    small = np.abs(z) < _SERIES_RADIUS
    zb = np.where(small, 1.0, z)  # keeps the closed forms finite where they are not used
    em1 = np.expm1(zb)
    p1 = em1 / zb
    p2 = (em1 - zb) / zb**2
    ps = ((em1 + 1) * (zb - 1) + 1) / zb**2
    if np.any(small):
        zs = z[small]
        s1, s2, s3 = np.zeros_like(zs), np.zeros_like(zs), np.zeros_like(zs)
        power, fact = np.ones_like(zs), 1.0  # zⁿ and n!
        for n in range(_SERIES_TERMS):
            if n:
                power = power * zs
                fact *= n
            s1 += power / (fact * (n + 1))
            s2 += power / (fact * (n + 1) * (n + 2))
            s3 += power / (fact * (n + 2))
        p1[small], p2[small], ps[small] = s1, s2, s3
    return p1, p2, ps


def _squared_autocovariance(p: np.ndarray, a: np.ndarray, lags: np.ndarray, T: float) -> np.ndarray:
    r"""``∫_0^T (1 − τ/T) R(τ)² dτ`` for ``R(τ) = Σ_jk R_jk(τ + lags[j, k])``, exactly.

    ``R_jk(Δ) = Σ_q a[:, j, k, q] e^{qΔ}`` for ``Δ >= 0`` and ``R_kj(−Δ)`` for
    ``Δ < 0``.  Between consecutive breakpoints ``−lags[j, k]`` every term is a
    sum of exponentials, written on ``[lo, hi]`` (``s = τ − lo``, ``L = hi − lo``) as
    ``Σ_q α_q e^{qs} + Σ_q β_q e^{q(L − s)}``, each term expanded about the end
    where it is largest, so that no factor exceeds one; products of two such
    sums integrate in closed form (:func:`_phi_functions`).
    """
    n_pts = a.shape[0]
    edges = np.unique(np.concatenate([[0.0, T], lags[(lags > 0) & (lags < T)]]))
    qq = p[:, None] + p[None, :]  # exponent of α·α (and of β·β, mirrored)
    diff = p[:, None] - p[None, :]
    first = p.real[:, None] >= p.real[None, :]  # cross term α_q β_q': e^{qL} leads
    total = np.zeros(n_pts)

    def quad(x, m, y):
        return np.einsum("iq,qr,ir->i", x, m, y).real

    for lo, hi in pairwise(edges):
        L, mid = hi - lo, 0.5 * (lo + hi)
        alpha = np.zeros((n_pts, len(p)), dtype=complex)
        beta = np.zeros((n_pts, len(p)), dtype=complex)
        for j in range(4):
            for k in range(4):
                d = lags[j, k]
                if mid + d > 0:  # argument >= 0 on the whole interval
                    alpha += a[:, j, k] * np.exp(p * max(lo + d, 0.0))
                else:  # R_kj(-(tau + d)), -(tau + d) = -(hi + d) + (L - s)
                    beta += a[:, k, j] * np.exp(p * max(-(hi + d), 0.0))
        f1, f2, fs = _phi_functions(qq * L)
        # ∫ e^{(q+q')s}: L φ1, ∫ s e^{(q+q')s}: L² ψ; mirrored for β·β: L φ1, L² φ2
        i0_aa, i1_aa, i1_bb = L * f1, L**2 * fs, L**2 * f2
        # cross ∫ e^{qs + q'(L−s)}: lead with the slower of e^{qL}, e^{q'L}
        c1, c2, cs = _phi_functions(np.where(first, -diff, diff) * L)
        lead = np.exp(np.where(first, p[:, None], p[None, :]) * L)
        i0_ab = L * lead * c1
        i1_ab = L**2 * lead * np.where(first, c2, cs)
        j0 = quad(alpha, i0_aa, alpha) + quad(beta, i0_aa, beta) + 2 * quad(alpha, i0_ab, beta)
        j1 = quad(alpha, i1_aa, alpha) + quad(beta, i1_bb, beta) + 2 * quad(alpha, i1_ab, beta)
        total += (1 - lo / T) * j0 - j1 / T
    return total


def predicted_scatter(
    sm: SpectralModel, phi: np.ndarray, V: float, A, T: float
) -> tuple[np.ndarray, np.ndarray]:
    r"""Variance and relative scatter of a T-second mean-square estimate.

    For a stationary Gaussian process y with autocovariance R, the mean square
    over a record of length T has

    .. math::  \operatorname{Var}\Big(\frac1T\int_0^T y^2\,dt\Big)
               = \frac{4}{T}\int_0^T \Big(1 - \frac{\tau}{T}\Big) R(\tau)^2\,d\tau,

    which tends to ``(2/T) ∫ R(τ)² dτ`` for T much longer than the correlation
    time.  R of the weighted acceleration at a point is the sum over axle
    pairs of the lagged cross-covariances of eq. (29), in the residue form of
    :func:`railss.covariance.spectral.covariance_residue`; between the lags it is a sum of
    exponentials, so the integral is evaluated exactly, with no frequency grid
    (the cost does not depend on the speed or on T).  The relative standard
    deviation of the r.m.s. (and of N_MV_time) is half that of the mean square.

    Parameters
    ----------
    sm : SpectralModel
        Vehicle, carbody model and weighting (:func:`railss.covariance.spectral.spectral_model`).
    phi : ndarray, shape (P, nc)
        Rows of :func:`railss.model.eom.carbody_shape` for the points.
    V : float
        Speed, m/s.
    A : float, str or TrackSpectrum
        Track constant of eq. (23), rad·m, or a track with a stable spectral
        factor (:func:`railss.track.excitation.shaping_factor`).
    T : float
        Averaging time, s.

    Returns
    -------
    variance : ndarray, shape (P,)
        σ² of the weighted acceleration, (m/s²)² (eq. 29,
        :func:`railss.covariance.spectral.covariance_residue`).
    cv_rms : ndarray, shape (P,)
        Relative standard deviation of the T-second r.m.s. (0 where σ² = 0).
    """
    phi = np.atleast_2d(np.asarray(phi, dtype=float))
    var = np.einsum("pa,ab,pb->p", phi, covariance_residue(sm, V, A), phi)
    if np.linalg.cond(np.linalg.eig(sm.state_space[0])[1]) > _MAX_EIGVEC_COND:
        var_ms = _squared_integral_grid(sm, phi, V, A) * 2 / T
    else:
        Vr = V * (1 + 1e-5) if _near_shaping(sm, V, A) else V  # shaping pole on a vehicle pole
        p, r, U = residue_terms(sm, Vr, A)
        rho = np.einsum("jqc,pc->pjq", r, phi)
        u = np.einsum("kqc,pc->pkq", U, phi)
        var_ms = _lag_scatter(p, rho, u, axle_offsets(sm.vehicle) / Vr, T)
    var_ms = np.clip(var_ms, 0.0, None)
    safe = np.where(var > 0, var, 1.0)
    cv_ms = np.where(var > 0, np.sqrt(var_ms) / safe, 0.0)
    return var, cv_ms / 2


def _lag_scatter(p, rho, u, tau, T) -> np.ndarray:
    """``(4/T) ∫_0^T (1 − τ/T) R(τ)² dτ`` from residues ``rho[c, j, q]`` and lags ``u[c, k, q]``."""
    a = rho[:, :, None, :] * u[:, None, :, :]  # a[c, j, k, q]
    return (4 / T) * _squared_autocovariance(p, a, tau[:, None] - tau[None, :], T)


def residue_scatter(p: np.ndarray, r: np.ndarray, U: np.ndarray, tau: np.ndarray, T: float):
    """Variance of the T-second mean square of each output, from its residue terms.

    The exact integral of :func:`predicted_scatter` for any outputs
    ``z_c`` whose lagged cross-covariances per axle pair are
    ``E[z_j(t + Δ) z_k(t)] = Σ_q e^{qΔ} r[j, q, c] U[k, q, c]`` (``Δ >= 0``),
    the form of :func:`railss.covariance.spectral.residue_terms` and
    :func:`railss.active.loopcov.loop_residue_terms`.

    Parameters
    ----------
    p : ndarray, shape (n,)
        Poles, shaping filter included.
    r, U : ndarray, shape (4, n, m)
        Residues and lag sums per axle.
    tau : ndarray, shape (4,)
        Axle delays ``offset_j / V``, s.
    T : float
        Averaging time, s.

    Returns
    -------
    ndarray, shape (m,)
        Variance of the T-second mean square of each output.
    """
    return _lag_scatter(p, np.transpose(r, (2, 0, 1)), np.transpose(U, (2, 0, 1)), tau, T)


def _squared_integral_grid(sm: SpectralModel, phi: np.ndarray, V: float, A) -> np.ndarray:
    """``∫ R(τ)² dτ`` of the weighted accelerations at ``phi`` (:func:`grid_squared_integral`)."""
    tau = axle_offsets(sm.vehicle) / V

    def delayed(omega):
        E = np.exp(1j * omega[:, None] * tau[None, :])
        return np.einsum("njc,nj,pc->np", sm.G(1j * omega), E, phi)

    return grid_squared_integral(delayed, tau, V, A)


def grid_squared_integral(delayed, tau: np.ndarray, V: float, A) -> np.ndarray:
    """``∫ R(τ)² dτ = (1/π) ∫_0^∞ G_y(ω)² dω`` on a bounded frequency grid.

    Used by :func:`predicted_scatter` only when the vehicle's eigenvectors are
    nearly dependent and the residue form loses its accuracy (and likewise
    for the actuator signals of a closed loop).  The delays make ``G_y``
    oscillate with period ``π / max τ`` in ω; the grid resolves that with 16
    points a period up to :data:`_MAX_GRID` points, and more coarsely (at very
    low speeds) beyond, which keeps the cost bounded.

    Parameters
    ----------
    delayed : callable
        ``delayed(omega)`` -> ndarray, shape (len(omega), m): each output per
        unit track input, the axles' delays ``exp(iωτ_j)`` summed.
    tau : ndarray, shape (4,)
        Axle delays, s.
    V : float
        Speed, m/s.
    A : float, str or TrackSpectrum
        The track (:func:`railss.track.excitation.temporal_density`).

    Returns
    -------
    ndarray, shape (m,)
        ``∫ R(τ)² dτ`` of each output.
    """
    top = 2 * np.pi * 400.0
    step = max(min(np.pi / (16 * np.max(np.abs(tau))), 0.05), top / _MAX_GRID)
    omega = np.linspace(0.0, top, int(top / step) + 1)
    h = delayed(omega)
    Gy = temporal_density(A, omega, V)[:, None] * np.abs(h) ** 2
    return np.trapezoid(Gy**2, omega, axis=0) / np.pi


def _near_shaping(sm: SpectralModel, V: float, A, rtol: float = 1e-6) -> bool:
    _, Oc, Or = shaping_factor(A)
    s0 = np.array([-V * Oc, -V * Or])
    poles = sm.weighted_poles[0]
    return bool(np.any(np.abs(poles[:, None] - s0[None, :]) < rtol * np.abs(s0)[None, :]))
