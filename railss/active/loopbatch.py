r"""The closed loop's covariances at many speeds at once: the residue form, batched.

As for the passive vehicle (:mod:`railss.covariance.batched`), only the two
shaping-filter poles ``-V Ω_c`` and ``-V Ω_r`` of eq. (25) depend on the
speed (and on the track: its own Ω_c, Ω_r, any spectrum of the eq. (23)
form).  The closed-loop and Wa·Wb poles ``p`` are fixed, so the sum over
the second pole of a pair, ``G_k(-p)``, and the sum over the axle pairs of
each of the five distinct lags form tables built once per closed loop
(:func:`loop_batch_tables`); the covariance at a chunk of speeds is then one
product per speed, plus the shaping poles' terms, which need the closed-loop
``G_j`` at four real points per speed.  Here ``G_j`` carries a direct part
``De_j + s Dd_j`` beside its partial fractions (the force feedthrough of
the controller and the rate inputs ``η'``).

The arithmetic is the passive vehicle's kernel (:mod:`railss.covariance.kernel`),
which computes any fixed linear map of the entries, so that
:mod:`railss.active.looppoints` asks for the comfort values only;
``_residue_batch_former`` keeps an earlier arrangement as a reference and baseline.

Speeds where a shaping pole lies within the relative gap 1e-5 of a fixed
pole (:func:`loop_fallback_speeds`) take the joint-state form of
:mod:`railss.active.loopcov` instead, and only those; a closed loop whose residue
form is ill conditioned takes the Lyapunov form at every speed.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..covariance.heap import settle_heap
from ..covariance.kernel import _BATCH, kernel_values, rowwise_product
from ..covariance.tables import (
    _LAG_WEIGHTS,
    _PAIR_J,
    _PAIR_K,
    _PAIR_WEIGHT,
    KernelTables,
    _interleave,
)
from ..track.excitation import closed_loop_track, shaping_factor
from .closedloop import ClosedLoop
from .loopcov import _SHAPING_GAP, _g_fix, _modal, _modal_covariance, loop_covariances
from .loopint import loop_integrals

__all__ = [
    "loop_batch_tables",
    "loop_covariance_batch",
    "loop_fallback_speeds",
]


class _LoopTables(NamedTuple):
    """Speed-independent parts of the batched closed-loop residue form.

    One pole of each complex-conjugate pair is kept (``kernel.half``: the
    complex poles first, then the real ones), with the factor 2 of ``2 Re``
    folded into the tables.  A complex pole has two rows of the table per lag
    (``Re T``, ``-Im T``, for ``c.view(float)``), a real pole one (its
    coefficient is real).  Only the entries ``i <= j``
    of the two diagonal blocks (weighted accelerations, actuator signals)
    are computed, each as ``X[i, j] + X[j, i]`` (the symmetric sum).
    """

    T: np.ndarray  # (5 (2 n_complex + n_real), n_entries): Σ over a lag's pairs of w r_jp G_k(-p)ᵀ
    r_re: np.ndarray  # (nh, 4 m): Re of the residues r_jp (factor 2 folded)
    r_im: np.ndarray  # (n_complex, 4 m): their Im, complex poles only
    De: np.ndarray  # (4, m): the direct part of G_j in η
    Dd: np.ndarray  # (4, m): the direct part of G_j in η'
    rows: np.ndarray  # (n_entries,) row i of each entry
    cols: np.ndarray  # (n_entries,) column j of each entry
    near: np.ndarray  # (k, 2): intervals of u = V Ω (rad/s) where -u meets a fixed pole, sorted
    reach: np.ndarray  # (k,): the largest upper end of the intervals up to each (cumulative max)
    kernel: KernelTables  # poles (half, n_complex), lags, rows of G_j, axle-pair distances


def loop_batch_tables(cl: ClosedLoop) -> _LoopTables:
    """The speed-independent tables of :func:`loop_covariance_batch` (cached on ``cl``).

    Parameters
    ----------
    cl : ClosedLoop

    Returns
    -------
    NamedTuple
        Fixed poles, lags, the lag-sum table, residues and direct parts of
        ``G_j``, the axle-pair distances, the entries computed and
        the intervals of ``V Ω`` where the joint-state form is taken.
    """
    cached = cl.__dict__.get("_loop_tables")
    if cached is not None:
        return cached
    md = _modal(cl)
    m = md.r.shape[2]
    keep = np.concatenate([np.flatnonzero(md.poles.imag > 0), np.flatnonzero(md.poles.imag == 0)])
    half = md.poles[keep]
    nC = int(np.sum(half.imag > 0))
    factor = np.where(half.imag > 0, 2.0, 1.0)
    r_h = md.r[:, keep] * factor[None, :, None]  # (4, nh, m)
    Gm = np.transpose(_g_fix(md, -half), (1, 0, 2))  # (4, nh, m): G_k(-p), the second-pole sum
    dist = md.offsets[_PAIR_J] - md.offsets[_PAIR_K]  # >= 0: axle j ahead of axle k
    d1, d2 = md.offsets[0] - md.offsets[1], md.offsets[1] - md.offsets[2]
    lags = np.array([0.0, d1, d2, d1 + d2, 2 * d1 + d2])
    nh = len(half)
    Y = np.matmul(_LAG_WEIGHTS, Gm.reshape(4, -1)).reshape(5, 4, nh, m)
    T = np.matmul(np.transpose(r_h, (1, 2, 0)), np.swapaxes(Y, 1, 2))  # (5, nh, m, m)
    T = T + np.swapaxes(T, 2, 3)
    nc = md.m_acc
    blocks = [np.triu_indices(nc), tuple(i + nc for i in np.triu_indices(m - nc))]
    rows = np.concatenate([b[0] for b in blocks])
    cols = np.concatenate([b[1] for b in blocks])
    T = T.reshape(5, nh, m * m)[:, :, rows * m + cols]
    T = np.concatenate([_interleave(T[:, :nC].reshape(5 * nC, -1)).reshape(5, 2 * nC, -1),
                        T[:, nC:].real], axis=1).reshape(5 * (nC + nh), -1)  # fmt: skip
    r_flat = np.transpose(r_h, (1, 0, 2)).reshape(nh, 4 * m)
    # |u + p| <= gap u for u = V Ω: (1 - gap²) u² + 2 Re p u + |p|² <= 0 between two
    # roots, real only for poles with |Im p| < gap |Re p| / sqrt(1 - gap²)
    g2 = 1.0 - _SHAPING_GAP**2
    near = []
    for q in md.poles[np.abs(md.poles.imag) < _SHAPING_GAP * np.abs(md.poles.real)].tolist():
        disc = q.real**2 - g2 * abs(q) ** 2
        if disc >= 0:
            near.append([(-q.real - disc**0.5) / g2, (-q.real + disc**0.5) / g2])
    r_re, r_im = r_flat.real.copy(), r_flat[:nC].imag.copy()
    near = np.array(sorted(near)).reshape(-1, 2)
    reach = np.maximum.accumulate(near[:, 1]) if len(near) else near[:, 1]
    # the kernel's rows of G_j: Re r, -Im r of each complex pole in turn, the real poles, De, Dd
    R = np.empty((nC + nh + 2, 4 * m))
    R[: 2 * nC : 2], R[1 : 2 * nC : 2], R[2 * nC : nC + nh] = r_re[:nC], -r_im, r_re[nC:]
    R[-2], R[-1] = md.De.reshape(-1), md.Dd.reshape(-1)
    kernel = KernelTables(half, nC, lags, R, 2, dist)
    out = _LoopTables(T, r_re, r_im, md.De, md.Dd, rows, cols, near, reach, kernel)
    cl.__dict__["_loop_tables"] = out
    return out


def loop_fallback_speeds(cl: ClosedLoop, V, track="poor") -> np.ndarray:
    """Which speeds :func:`loop_covariance_batch` takes off the batched residue form.

    Parameters
    ----------
    cl : ClosedLoop
    V : array_like of float
        Speeds, m/s.
    track : float, str or TrackSpectrum
        A spectrum with a stable factor (its Ω_c, Ω_r give the shaping poles;
        :func:`railss.track.excitation.shaping_factor`).

    Returns
    -------
    ndarray of bool, shape (len(V),)
        True where a shaping-filter pole ``-V Ω_c`` or ``-V Ω_r`` (eq. 25)
        lies within the relative gap 1e-5 of a closed-loop or Wa·Wb pole (the
        rule of :func:`railss.active.loopcov.loop_covariances`; the joint-state form
        is taken there), or everywhere when the closed loop's residue form is
        ill conditioned (:attr:`ClosedLoop.residue_form_ok`; the Lyapunov form).
    """
    V = np.atleast_1d(np.asarray(V, dtype=float))
    if not cl.residue_form_ok:
        return np.ones(len(V), dtype=bool)
    tb = loop_batch_tables(cl)
    u = V[:, None] * np.array(shaping_factor(track)[1:])  # (nV, 2)
    near = _within(u, tb.near, tb.reach)
    return near[:, 0] | near[:, 1]  # either shaping pole (np.any over 2 columns costs 20 µs)


def _within(u: np.ndarray, near: np.ndarray, reach: np.ndarray) -> np.ndarray:
    """Whether each u lies in one of the closed intervals ``[lo, hi]``, rows of ``near``.

    ``near`` is sorted by ``lo`` and ``reach`` is the cumulative maximum of
    its ``hi``: u is inside when the intervals with ``lo <= u`` reach it.
    """
    if not len(near):
        return np.zeros(u.shape, dtype=bool)
    last = np.searchsorted(near[:, 0], u, side="right") - 1
    return (last >= 0) & (u <= reach[np.maximum(last, 0)])


def _residue_batch(cl: ClosedLoop, V: np.ndarray, track) -> np.ndarray:
    """Both channels' covariance (n, m, m) at speeds V off the fallback, in chunks.

    :func:`railss.covariance.kernel.residue_kernel` with every entry of the
    two diagonal blocks; the cross block is zero.
    """
    tb = loop_batch_tables(cl)
    m, nv = tb.De.shape[1], len(V)
    shaping = shaping_factor(track)  # the spectrum's own shaping poles (eq. 25)
    X = np.zeros((nv, m, m))  # the cross block stays zero
    entries = kernel_values(tb.kernel, V, shaping, tb.T, (tb.rows, tb.cols))
    X[:, tb.rows, tb.cols] = entries
    X[:, tb.cols, tb.rows] = entries
    return X


def _residue_batch_former(cl: ClosedLoop, V: np.ndarray, track) -> np.ndarray:
    """The former arrangement of :func:`_residue_batch` (kept as its reference and baseline).

    Fixed poles p contribute ``e^{p d/V} F(p) F(-p) r_jp G_k(-p)ᵀ`` (the
    table, so a chunk of speeds is one matrix product); the shaping poles
    ``-a``, ``-b`` contribute ``κ_a e^{-Ω_c d} G_j(-a) G_k(a)ᵀ`` (likewise b),
    ``κ_a = g² / ((b - a) 2a (a + b))``.  Only the two diagonal blocks are
    filled; the cross block is zero.
    """
    if len(V) > _BATCH:  # chunks whose work arrays stay in cache
        return np.concatenate(
            [_residue_batch_former(cl, V[i : i + _BATCH], track) for i in range(0, len(V), _BATCH)]
        )
    tb = loop_batch_tables(cl)
    kt = tb.kernel
    m, nv, p, nC = tb.De.shape[1], len(V), kt.half, kt.n_complex
    c2, Oc, Or = shaping_factor(track)  # the spectrum's own shaping poles (eq. 25)
    a, b = V * Oc, V * Or
    g2 = c2 * V**3
    # c = e^{p d / V} F(p) F(-p), F(p) F(-p) = g² / ((a² - p²)(b² - p²)), at the five lags
    # 0, d1, d2, d1 + d2, 2 d1 + d2 (two exponentials); real for a real pole
    coef = []
    for q in (p[:nC], p[nC:].real):
        c = np.empty((nv, 5, len(q)), dtype=q.dtype)
        c[:, 0] = g2[:, None] / (((a * a)[:, None] - q * q) * ((b * b)[:, None] - q * q))
        E1 = np.exp(q * (kt.lags[1] / V)[:, None])
        E2 = np.exp(q * (kt.lags[2] / V)[:, None])
        np.multiply(E1, c[:, 0], out=c[:, 1])
        np.multiply(E2, c[:, 0], out=c[:, 2])
        np.multiply(E2, c[:, 1], out=c[:, 3])
        np.multiply(E1, c[:, 3], out=c[:, 4])
        coef.append(c.view(float))
    entries = rowwise_product(np.concatenate(coef, axis=2).reshape(nv, -1), tb.T)
    # G_j at -a, a, -b, b (real there): Re 1/(s - p) = (s - Re p) / |s - p|²,
    # Im 1/(s - p) = Im p / |s - p|²
    s = np.stack([-a, a, -b, b], axis=1)[:, :, None]  # (nv, 4, 1)
    dr = s - p.real
    den = 1.0 / (dr * dr + p.imag * p.imag)
    dr *= den
    im = den[:, :, :nC] * p[:nC].imag  # zero for the real poles
    G = (dr @ tb.r_re - im @ tb.r_im).reshape(nv, 4, 4, m)
    G += tb.De + s[:, :, :, None] * tb.Dd
    ka = g2 / ((b - a) * 2 * a * (a + b))
    kb = g2 / ((a - b) * 2 * b * (a + b))
    W = np.zeros((2, 4, 4))  # pair weights w e^{-Ω d_jk} of the shaping poles -V Ω_c, -V Ω_r
    W[:, _PAIR_J, _PAIR_K] = _PAIR_WEIGHT * np.exp(-np.outer([Oc, Or], kt.dist))
    S = np.matmul(np.swapaxes(G[:, 0] * ka[:, None, None], 1, 2), W[0] @ G[:, 1])
    S += np.matmul(np.swapaxes(G[:, 2] * kb[:, None, None], 1, 2), W[1] @ G[:, 3])
    entries += S[:, tb.rows, tb.cols] + S[:, tb.cols, tb.rows]
    X = np.zeros((nv, m, m))
    X[:, tb.rows, tb.cols] = entries
    X[:, tb.cols, tb.rows] = entries
    return X


def loop_covariance_batch(
    cl: ClosedLoop, V, track, method: str = "covariance"
) -> tuple[np.ndarray, np.ndarray]:
    """The covariances of :func:`railss.active.loopcov.loop_covariances` at many speeds at once.

    Parameters
    ----------
    cl : ClosedLoop
    V : array_like of float
        Speeds, m/s.
    track : float, str or TrackSpectrum
        Any track of :func:`railss.track.spectra.track_spectrum`: one with a stable
        factor (eq. 23 with any A, Ω_c, Ω_r) by the method asked for, one
        without (FRA, a measured estimate) by the integral
        (:func:`railss.track.excitation.closed_loop_track`).
    method : {'covariance', 'lyapunov', 'integral'}
        As for :func:`railss.comfort`: ``covariance`` is the batched residue
        form, with the joint-state form at the speeds of
        :func:`loop_fallback_speeds` (the Lyapunov form at every speed when
        the residue form is ill conditioned); ``lyapunov`` the Lyapunov form;
        ``integral`` both covariances by :func:`railss.active.loopint.loop_integrals`.

    Returns
    -------
    acc : ndarray, shape (len(V), nc, nc)
        Covariance of the Wa·Wb-weighted carbody-coordinate accelerations.
    aux : ndarray, shape (len(V), len(cl.aux_names), len(cl.aux_names))
        Covariance of the actuator signals (unweighted).
    """
    V = np.atleast_1d(np.asarray(V, dtype=float))
    spec, method = closed_loop_track(track, method)
    nc = cl.n_carbody
    if method == "integral":
        pairs = [loop_integrals(cl, float(v), spec) for v in V]
        return np.array([q[0] for q in pairs]), np.array([q[1] for q in pairs])
    if method == "lyapunov" or not cl.residue_form_ok:
        pairs = [loop_covariances(cl, float(v), spec, method="lyapunov") for v in V]
        return np.array([q[0] for q in pairs]), np.array([q[1] for q in pairs])
    settle_heap()  # the chunks' temporaries from the heap, not fresh pages (railss.covariance.heap)
    slow = loop_fallback_speeds(cl, V, spec)
    if slow.any():
        X = np.empty((len(V), *(2 * (_modal(cl).r.shape[2],))))
        for i in np.flatnonzero(slow):
            X[i] = _modal_covariance(cl, float(V[i]), spec)
        if not slow.all():
            X[~slow] = _residue_batch(cl, V[~slow], spec)
    else:
        X = _residue_batch(cl, V, spec)
    return X[:, :nc, :nc], X[:, nc:, nc:]
