r"""Exact covariances and their exact parameter derivatives, for any LTI channel (eqs. 25, 29).

A channel is ``x' = A x + B e``, ``y = C x + D e`` with ``e = [η1..η4, η1'..η4']``
(the four axles and their rates); with ``η' = s η`` folded in, the output per
unit displacement under axle j is

.. math::  H_j(s) = D_{0,j} + s E_j + \sum_v \frac{\rho_{jv}}{s - \lambda_v},

``D_0 = D_η + C B_{η'}``, ``E = D_{η'}``.  The outputs are either taken as they
are (strokes, wheel forces: a damper term ``s E`` is allowed, since the
shaping filter ``F`` of eq. (25) falls as ``1/s²``) or through a comfort
weighting ``W`` (poles ``p_w``, residues ``r_w``).  With ``G_j`` the chosen
response (poles ``p``, residues ``r_jp``, feedthrough) and the axle-pair
distances ``d`` (eq. 6), the covariance at speed V is, as in
:func:`railss.covariance.batched.covariance_batch`,

.. math::  Σ = \mathrm{Re}\sum_{\text{pairs}} w_{jk}\Big[\sum_p e^{p d/V} F(p)F(-p)\,
           r_{jp} G_k(-p)^T + \sum_{s_0} κ_{s_0} e^{s_0 d / V} G_j(s_0) G_k(-s_0)^T\Big]
           + \text{transpose},

over the shaping poles ``s_0 = -VΩ_c, -VΩ_r``.

**Derivatives.**  A parameter θ moves A, B, C, D (tangents ``dA`` ...).  The
poles and residues follow from first-order eigen-perturbation:
``Ê = V⁻¹ dA V``, ``dλ_v = Ê_vv``, ``dV = V F`` with
``F_uv = Ê_uv / (λ_v − λ_u)`` (u ≠ v), ``d(V⁻¹) = −F V⁻¹``; the residue
``ρ_jv = (C V)_{:v} (V⁻¹ B)_{vj}`` does not depend on the eigenvectors'
scaling, so ``F_vv`` is free (0).  Everything downstream is an explicit
rational-exponential function of the poles and residues, differentiated
term by term (:func:`covariance_tangents`), all parameters at once on a
leading axis.  The axle delays do not depend on θ.

:func:`covariance_tangents` forms the whole matrix in complex arithmetic
over every pole; :func:`railss.covariance.gradient_batch.entry_tangents`
forms chosen entries of the same sums in real arithmetic (what the comfort,
suspension and profile rows use; it is checked against this one).

When a shaping pole comes within a relative ``1e-3`` of a pole of ``G``
(the residues then cancel), :func:`lyapunov_tangents` gives the same
derivative from the Lyapunov form of the chain whose every vehicle copy is
doubled into ``[[A, dA], [0, A]]`` (the tangent system, driven by the same
noise; each tangent scaled by a power of two to the size of the system first,
so that a parameter of large units keeps its digits); it is also the
independent check of the residue route in the tests.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..standards.weighting import wab_abcd, wab_poles_residues
from ..track.excitation import shaping_factor, shaping_matrices
from .spectral import _GAP
from .tables import _DIST_LAGS, _LAG_WEIGHTS, _PAIR_J, _PAIR_K, _PAIR_WEIGHT

__all__ = ["Channel", "covariance_tangents", "lyapunov_tangents", "residue_form"]


class Channel(NamedTuple):
    """An LTI channel and its tangents (one per parameter, on a leading axis).

    ``x' = A x + B e``, ``y = C x + D e``, ``e = [η; η']`` (4 + 4 columns).

    Parameters
    ----------
    A, B, C, D : ndarray
        Shapes (n, n), (n, 8), (m, n), (m, 8).
    dA, dB, dC, dD : ndarray
        Their derivatives per parameter, shapes (q, ...) of the same.
    """

    A: np.ndarray  # (n, n)
    B: np.ndarray  # (n, 8)
    C: np.ndarray  # (m, n)
    D: np.ndarray  # (m, 8)
    dA: np.ndarray  # (q, n, n)
    dB: np.ndarray  # (q, n, 8)
    dC: np.ndarray  # (q, m, n)
    dD: np.ndarray  # (q, m, 8)


_REPEATED = 1e-6
"""Relative distance below which two poles of H_j count as one repeated pole (no tangents)."""


class _Form(NamedTuple):
    """Poles, residues and feedthroughs of G_j, with their tangents (leading axis q)."""

    p: np.ndarray  # (np,)
    r: np.ndarray  # (4, np, m)
    D: np.ndarray  # (4, m)
    E: np.ndarray  # (4, m)
    dp: np.ndarray  # (q, np)
    dr: np.ndarray  # (q, 4, np, m)
    dD: np.ndarray  # (q, 4, m)
    dE: np.ndarray  # (q, 4, m)
    repeated: bool = False  # two poles of H_j within _REPEATED: no residue-form tangents


def _vehicle_form(ch: Channel) -> _Form:
    """``H_j`` in poles and residues, and their first-order perturbation."""
    A, B, C, D = ch.A, ch.B, ch.C, ch.D
    lam, V = np.linalg.eig(A)
    Vinv = np.linalg.inv(V)
    Bd = B[:, 4:]
    Bh = B[:, :4] + A @ Bd
    D0, E = (D[:, :4] + C @ Bd).T, D[:, 4:].T
    dBh = ch.dB[..., :4] + ch.dA @ Bd + A @ ch.dB[..., 4:]
    dD0 = np.swapaxes(ch.dD[..., :4] + ch.dC @ Bd + C @ ch.dB[..., 4:], 1, 2)
    dE = np.swapaxes(ch.dD[..., 4:], 1, 2)
    left, right = Vinv @ Bh, C @ V  # (ns, 4), (m, ns)
    Eh = Vinv @ ch.dA @ V  # (q, ns, ns)
    dlam = np.diagonal(Eh, axis1=1, axis2=2).copy()
    gap = lam[None, :] - lam[:, None]
    np.fill_diagonal(gap, 1.0)
    # poles that coincide, as when a zero gain cuts two equal filters off the loop (1e-16
    # apart, or 1e-8 for a defective pair): their eigenvector tangents do not exist, and
    # every speed takes lyapunov_tangents (the two bogies' bounce of Table 1 are 1.6e-5 apart)
    close = np.abs(gap) <= _REPEATED * np.abs(lam)[None, :]
    np.fill_diagonal(close, False)
    F = np.divide(Eh, gap, out=np.zeros_like(Eh), where=~close)
    F[:, np.arange(len(lam)), np.arange(len(lam))] = 0.0
    dleft = Vinv @ dBh - F @ left
    dright = ch.dC @ V + right @ F
    rho = left.T[:, :, None] * right.T[None, :, :]  # rho[j, v, c]
    drho = np.swapaxes(dleft, 1, 2)[..., None] * right.T[None, None] + (
        left.T[None, :, :, None] * np.swapaxes(dright, 1, 2)[:, None]
    )
    return _Form(lam, rho, D0, E, dlam, drho, dD0, dE, bool(close.any()))


def _at(f: _Form, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``G_j(s)`` and its tangents at points s: shapes (len(s), 4, m), (q, len(s), 4, m)."""
    inv = 1.0 / (s[:, None] - f.p[None, :])  # (S, np)
    q, (_, n, m) = f.dp.shape[0], f.r.shape
    r = np.swapaxes(f.r, 0, 1).reshape(n, 4 * m)
    dr = np.swapaxes(f.dr, 1, 2).reshape(q, n, 4 * m)
    G = (inv @ r).reshape(len(s), 4, m) + f.D + s[:, None, None] * f.E
    dG = (inv @ dr + (inv * inv)[None] * f.dp[:, None, :] @ r).reshape(q, len(s), 4, m)
    dG += f.dD[:, None] + s[None, :, None, None] * f.dE[:, None]
    return G, dG


def _weighted(f: _Form, standard: str) -> _Form:
    """``G_j = W·H_j`` for a strictly proper weighting W (its poles do not move)."""
    pw, rw = wab_poles_residues(standard)
    inv = 1.0 / (f.p[:, None] - pw[None, :])  # (nv, nw)
    W, dW = inv @ rw, -(inv * inv) @ rw  # W(λ), W'(λ)
    Hw, dHw = _at(f, pw)  # (nw, 4, m)
    r = np.concatenate([f.r * W[None, :, None], np.swapaxes(Hw, 0, 1) * rw[None, :, None]], 1)
    dr_v = f.dr * W[None, None, :, None] + f.r[None] * (dW * f.dp)[:, None, :, None]
    dr = np.concatenate([dr_v, np.swapaxes(dHw, 1, 2) * rw[None, None, :, None]], axis=2)
    q, m = f.dp.shape[0], f.r.shape[-1]
    p = np.concatenate([f.p, pw])
    dp = np.concatenate([f.dp, np.zeros((q, len(pw)))], axis=1)
    zero = np.zeros((4, m))
    dz = np.zeros((q, 4, m))
    return _Form(p, r, zero, zero, dp, dr, dz, dz, f.repeated)


def residue_form(ch: Channel, standard: str | None) -> _Form:
    """Poles and residues of the channel, weighted by ``standard`` or as it is (None).

    Parameters
    ----------
    ch : Channel
    standard : str or None
        A weighting of :mod:`railss.standards.weighting`, or None.

    Returns
    -------
    _Form
        Poles, residues, feedthroughs and their tangents.
    """
    f = _vehicle_form(ch)
    return f if standard is None else _weighted(f, standard)


def _tables(f: _Form, offsets: np.ndarray):
    """The speed-independent lag tables T[lag, p] and their tangents."""
    p, r = f.p, f.r
    M = -1.0 / (p[:, None] + p[None, :])
    U = np.einsum("pq,kqm->kpm", M, r) + f.D[:, None, :] - p[None, :, None] * f.E[:, None, :]
    dM = M * M * (f.dp[:, :, None] + f.dp[:, None, :])
    dU = np.einsum("pq,ikqm->ikpm", M, f.dr) + np.einsum("ipq,kqm->ikpm", dM, r)
    dU += f.dD[:, :, None, :] - f.dp[:, None, :, None] * f.E[None, :, None, :]
    dU -= p[None, None, :, None] * f.dE[:, :, None, :]
    # T[l, p] = Σ_jk w_l[j, k] r_jp U_kpᵀ over the pairs of lag l
    WU = np.einsum("ljk,kpb->ljpb", _LAG_WEIGHTS, U)
    T = np.einsum("jpa,ljpb->lpab", r, WU)
    dT = np.einsum("ijpa,ljpb->ilpab", f.dr, WU)
    dT += np.einsum("jpa,ljk,ikpb->ilpab", r, _LAG_WEIGHTS, dU, optimize=True)
    dist_lags = offsets @ _DIST_LAGS
    return T, dT, dist_lags[:10], dist_lags[10:]


def near_speeds(f: _Form, V: np.ndarray, track) -> np.ndarray:
    """Speeds where a shaping pole lies within the relative gap 1e-3 of a pole of G.

    Parameters
    ----------
    f : _Form
    V : ndarray
        Speeds, m/s.
    track : str, float or TrackSpectrum
        A track with a rational factor.

    Returns
    -------
    ndarray of bool
        Every speed when two poles of G nearly coincide (``f.repeated``).
    """
    _, Oc, Or = shaping_factor(track)
    if f.repeated or abs(Oc - Or) < _GAP * max(Oc, Or):
        return np.ones(len(V), dtype=bool)
    s0 = -np.concatenate([V * Oc, V * Or])
    d = np.abs(s0[:, None] - f.p[None, :]) / np.abs(s0)[:, None]
    return (d.min(axis=1) < _GAP).reshape(2, -1).any(axis=0)


def covariance_tangents(
    f: _Form, offsets: np.ndarray, V: np.ndarray, track
) -> tuple[np.ndarray, np.ndarray]:
    """Covariances Σ(V) of the outputs and their tangents dΣ/dθ (residue form).

    Parameters
    ----------
    f : _Form
        :func:`residue_form` of the channel.
    offsets : ndarray, shape (4,)
        Axle offsets (:func:`railss.track.excitation.axle_offsets`), m.
    V : ndarray, shape (S,)
        Speeds, m/s.
    track : str, float or TrackSpectrum
        A track with a rational factor (:func:`railss.track.excitation.shaping_factor`).

    Returns
    -------
    S : ndarray, shape (S, m, m)
    dS : ndarray, shape (q, S, m, m)
    """
    c0, Oc, Or = shaping_factor(track)
    T, dT, dist, lags = _tables(f, offsets)
    p, q, m = f.p, f.dp.shape[0], f.r.shape[-1]
    n = len(p)
    V = np.asarray(V, float)
    a, b, g2 = V * Oc, V * Or, c0 * V**3
    a2, b2, p2 = (a * a)[:, None], (b * b)[:, None], p * p
    FF = g2[:, None] / ((a2 - p2) * (b2 - p2))  # (S, np)
    E = np.exp(p[None, None, :] * (lags[None, :, None] / V[:, None, None]))  # (S, 5, np)
    c = E * FF[:, None, :]
    slope = (
        lags[None, :, None] / V[:, None, None] + (2 * p / (a2 - p2) + 2 * p / (b2 - p2))[:, None, :]
    )  # d log c / dp
    dc = (c * slope)[None] * f.dp[:, None, None, :]
    T2 = T.reshape(5 * n, m * m)
    X = (c.reshape(len(V), -1) @ T2).real.reshape(len(V), m, m)
    dX = (dc.reshape(q, len(V), 5 * n) @ T2).real
    dX += np.matmul(c.reshape(1, len(V), 5 * n), dT.reshape(q, 5 * n, m * m)).real
    dX = dX.reshape(q, len(V), m, m)
    # shaping poles -a (κ_a) and -b (κ_b), pairs weighted by e^{-Ω d}
    for s0, kappa, Om in (
        (-a, g2 / ((b - a) * 2 * a * (a + b)), Oc),
        (-b, g2 / ((a - b) * 2 * b * (a + b)), Or),
    ):
        Gm, dGm = _at(f, s0)
        Gp, dGp = _at(f, -s0)
        Wp = np.zeros((4, 4))
        Wp[_PAIR_J, _PAIR_K] = _PAIR_WEIGHT * np.exp(-Om * dist)
        right, dright = np.einsum("jk,skb->sjb", Wp, Gp), np.einsum("jk,iskb->isjb", Wp, dGp)
        k = kappa[:, None, None]
        X += k * np.einsum("sja,sjb->sab", Gm, right).real
        dX += (
            k[None]
            * (
                np.einsum("isja,sjb->isab", dGm, right) + np.einsum("sja,isjb->isab", Gm, dright)
            ).real
        )
    return X + np.swapaxes(X, -1, -2), dX + np.swapaxes(dX, -1, -2)


def lyapunov_tangents(
    ch: Channel, offsets: np.ndarray, V: float, track, standard: str | None
) -> tuple[np.ndarray, np.ndarray]:
    """Σ and dΣ/dθ at one speed from the Lyapunov form of the tangent chain.

    For each parameter the chain shaping filter → (W →) one copy per axle of
    ``[[A, dA], [0, A]]`` with inputs ``[dB; B]`` and outputs ``[C, dC]``
    (the output's tangent) and ``[0, C]`` (the output) is solved by
    :func:`railss.covariance.spectral.lagged_lyapunov`; the derivative is the
    sum of the two cross blocks of its covariance.

    Parameters
    ----------
    ch : Channel
    offsets : ndarray, shape (4,)
        Axle offsets, m.
    V : float
        Speed, m/s.
    track : str, float or TrackSpectrum
        A track with a rational factor.
    standard : str or None
        Weighting of the outputs (None: the outputs as they are).

    Returns
    -------
    S : ndarray, shape (m, m)
    dS : ndarray, shape (q, m, m)
    """
    m = ch.C.shape[0]
    out, dS = None, []
    for i in range(ch.dA.shape[0]):
        n = ch.A.shape[0]
        # the tangent scaled by a power of two to the size of the system (a parameter of
        # large units, EI in N·m², has a tiny tangent that the balancing would lose)
        w = _tangent_scale(ch, i)
        Aa = np.block([[ch.A, w * ch.dA[i]], [np.zeros((n, n)), ch.A]])
        Ba = np.vstack([w * ch.dB[i], ch.B])
        Ca = np.vstack([np.hstack([ch.C, w * ch.dC[i]]), np.hstack([np.zeros_like(ch.C), ch.C])])
        Da = np.vstack([w * ch.dD[i], ch.D])
        X = _lagged_sum(offsets, V, *_chain(Aa, Ba, Ca, Da, V, track, standard))
        out = X[m:, m:]
        dS.append((X[:m, m:] + X[m:, :m]) / w)
    return out, np.array(dS)


def _tangent_scale(ch: Channel, i: int) -> float:
    """A power of two that brings tangent i to the size of (A, B, C, D) (1 for a zero tangent)."""
    size = max(np.abs(x).max(initial=0.0) for x in (ch.A, ch.B, ch.C, ch.D))
    tangent = max(np.abs(x[i]).max(initial=0.0) for x in (ch.dA, ch.dB, ch.dC, ch.dD))
    if not (tangent > 0 and size > 0):
        return 1.0
    return float(2.0 ** np.round(np.log2(size / tangent)))


def _lagged_sum(offsets: np.ndarray, V: float, Ab, Bb, Cs) -> np.ndarray:
    """``Σ_jk w R_jk(Δ_jk) + transpose`` of a balanced chain (as ``lagged_lyapunov``)."""
    import scipy.linalg

    _, (d, _) = scipy.linalg.matrix_balance(Ab, permute=False, separate=True)
    Ab = Ab * (1.0 / d)[:, None] * d[None, :]
    Bb = Bb / d[:, None]
    Cs = [C * d[None, :] for C in Cs]
    Q = Bb @ Bb.T
    P = scipy.linalg.solve_continuous_lyapunov(Ab, -(Q + Q.T) / 2)
    tau = offsets / V
    X = np.zeros((Cs[0].shape[0],) * 2)
    for j, k, w in zip(_PAIR_J, _PAIR_K, _PAIR_WEIGHT, strict=True):
        X += w * Cs[j] @ scipy.linalg.expm(Ab * (tau[j] - tau[k])) @ P @ Cs[k].T
    return X + X.T


def _chain(A, B, C, D, V, track, standard):
    """w → shaping (η, η') → (W →) one copy of (A, B, C, D) per axle; outputs of each copy."""
    Af, Bf = shaping_matrices(track, V)
    nv, m = A.shape[0], C.shape[0]
    Bh, D0, E = B[:, :4] + A @ B[:, 4:], D[:, :4] + C @ B[:, 4:], D[:, 4:]
    if standard is None:
        nw, drive = 0, np.array([[1.0, 0.0]])  # the copies read η, the outputs η and η'
    else:
        if np.any(E):
            raise ValueError("a weighted output must not read η' directly")
        Aw, Bw, Cw, _ = wab_abcd(standard)
        nw = Aw.shape[0]
    n = 2 + nw + 4 * nv
    Ab = np.zeros((n, n))
    Ab[:2, :2] = Af
    xi = np.zeros((1, n))
    xi_dot = np.zeros((1, n))
    if standard is None:
        xi[0, 0], xi_dot[0, 1] = drive[0, 0], 1.0
    else:
        Ab[2 : 2 + nw, 2 : 2 + nw] = Aw
        Ab[2 : 2 + nw, 0:1] = Bw
        xi[0, 2 : 2 + nw] = Cw[0]
    Cs = []
    for j in range(4):
        sl = slice(2 + nw + j * nv, 2 + nw + (j + 1) * nv)
        Ab[sl, sl] = A
        Ab[sl, :] += Bh[:, j : j + 1] @ xi
        Cj = np.zeros((m, n))
        Cj[:, sl] = C
        Cj += D0[:, j : j + 1] @ xi + E[:, j : j + 1] @ xi_dot
        Cs.append(Cj)
    Bb = np.zeros((n, 1))
    Bb[:2] = Bf
    return Ab, Bb, Cs
