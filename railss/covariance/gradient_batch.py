r"""Chosen covariance entries and their exact tangents at many speeds, in real arithmetic.

The same sums as :func:`railss.covariance.gradient.covariance_tangents`
(eqs. 25, 29 in the residue form), arranged for cost:

* **only the entries asked for.**  The outputs are first mapped by a matrix
  (the carbody shapes of eq. (14) at the points, for N_MV: ``φ Σ φᵀ``) and
  only the entries ``Σ[a_t, b_t]`` of the list are formed: the diagonal for
  variances, the upper triangle for a whole matrix;
* **one pole of each complex-conjugate pair.**  Every sum over poles is the
  real part of a sum over conjugate pairs, so the pole with ``Im p > 0``
  stands for its pair with the factor 2 folded into its tables (a real pole
  keeps 1), and every complex product is a real matrix product on
  interleaved real and imaginary parts (as :mod:`railss.covariance.batched`
  does for the values);
* **the parameters contracted before the speeds.**  The speed enters only
  through the shaping filter; the tangent of the pole-pair coefficient
  ``c = e^{p d/V} F(p)F(−p)`` is ``c · ∂log c/∂p · dp``, so the tables carry
  ``dp · T`` and ``dT`` for all parameters side by side, and each speed is
  one row of a single real product giving the values and every tangent.

The shaping poles ``s_0 = −VΩ_c, −VΩ_r`` need ``G_j`` and its tangents at
the four real points ``∓VΩ`` of each speed, again one real product of
``[1/(s − p), 1/(s − p)²]`` with the residue tables.
"""

from __future__ import annotations

import numpy as np

from ..track.excitation import shaping_factor
from .tables import _DIST_LAGS, _LAG_WEIGHTS, _PAIR_J, _PAIR_K, _PAIR_WEIGHT

__all__ = ["entry_tangents", "project_form"]

_CHUNK = 256  # speeds per block: the work arrays stay in cache
_SMALL = 1 << 17  # multiply-adds per matrix product kept below a BLAS's threading threshold


def _product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` in blocks of rows small enough to run on one BLAS thread.

    A product of a few million multiply-adds is split over threads by
    OpenBLAS; on a loaded machine the threads' hand-over costs far more
    than the product (10 ms against 0.1 ms measured here), so the rows go
    in blocks below that size.
    """
    rows = max(1, _SMALL // max(1, a.shape[1] * b.shape[1]))
    if a.shape[0] <= rows:
        return a @ b
    out = np.empty((a.shape[0], b.shape[1]))
    for i in range(0, a.shape[0], rows):
        np.matmul(a[i : i + rows], b, out=out[i : i + rows])
    return out


def project_form(f, P: np.ndarray):
    """The residue form of the outputs ``P y`` (a fixed linear map of the outputs).

    Parameters
    ----------
    f : _Form
        :func:`railss.covariance.gradient.residue_form` of a channel.
    P : ndarray, shape (k, m)
        The map (the carbody shapes at points; the identity for the outputs).

    Returns
    -------
    _Form
        Of the k outputs ``P y``.
    """
    Pt = np.asarray(P, float).T
    return f._replace(r=f.r @ Pt, D=f.D @ Pt, E=f.E @ Pt, dr=f.dr @ Pt, dD=f.dD @ Pt, dE=f.dE @ Pt)


def _pair_factor(p: np.ndarray) -> np.ndarray:
    """2 on the pole of ``Im p > 0`` of each conjugate pair, 1 on a real pole, 0 on the other.

    If the poles are not closed under conjugation exactly (they are, from a
    real matrix's eigenvalues and the weighting's pole list), every pole
    keeps 1 and the sums run over all of them.
    """
    up, down = p[p.imag > 0], p[p.imag < 0]
    if len(up) == len(down) and np.array_equal(np.sort_complex(up), np.sort_complex(down.conj())):
        return np.where(p.imag > 0, 2.0, np.where(p.imag == 0, 1.0, 0.0))
    return np.ones(len(p))


def _interleave(z: np.ndarray) -> np.ndarray:
    """Rows ``Re z[i], −Im z[i]`` in turn, so that ``c.view(float) @ out == Re(c @ z)``."""
    out = np.empty((z.shape[0], 2, *z.shape[1:]))
    out[:, 0], out[:, 1] = z.real, -z.imag
    return out.reshape(2 * z.shape[0], *z.shape[1:])


def _lag_tables(f, keep, fac, ia, ib):
    """The rows ``[T | dT]`` and ``[0 | dp·T]`` per (lag, kept pole), for the entries (ia, ib).

    ``T[l, h, t] = fac_h Σ_jk w_l[j, k] (r_jh,a U_kh,b + r_jh,b U_kh,a)``
    with ``U_k(p_h) = G_k(−p_h)`` (the sum over the second pole of a pair).
    """
    p, r, q = f.p, f.r, f.dp.shape[0]
    ph, dph = p[keep], f.dp[:, keep]  # (h,), (q, h)
    M = -1.0 / (ph[:, None] + p[None, :])  # (h, n)
    U = M @ r + f.D[:, None, :] - ph[None, :, None] * f.E[:, None, :]  # (4, h, m)
    dM = M * M * (dph[:, :, None] + f.dp[:, None, :])  # (q, h, n)
    dU = M @ f.dr + dM[:, None] @ r[None]  # (q, 4, h, m)
    dU += f.dD[:, :, None, :] - dph[:, None, :, None] * f.E[None, :, None, :]
    dU -= ph[None, None, :, None] * f.dE[:, :, None, :]
    h, m = len(ph), r.shape[-1]
    WU = (_LAG_WEIGHTS @ U.reshape(4, h * m)).reshape(5, 4, h, m)
    dWU = (_LAG_WEIGHTS[None] @ dU.reshape(q, 1, 4, h * m)).reshape(q, 5, 4, h, m)
    R1 = np.concatenate([r[None], f.dr])[:, :, keep] * fac[None, None, :, None]  # (1+q, 4, h, m)
    WU1 = np.concatenate([WU[None], dWU])  # (1+q, 5, 4, h, m)
    # e[0] = 2 T and e[i] = dT_i: the product rule on (r, U), with (a ↔ b)
    e = _table_sum(R1, WU1, ia, ib)
    if np.array_equal(ia, ib):
        e *= 2
    else:
        e += _table_sum(R1, WU1, ib, ia)
    T, dT = e[0] / 2, e[1:]  # (5, h, K), (q, 5, h, K)
    K = len(ia)
    first = np.concatenate([T[..., None, :], np.moveaxis(dT, 0, 2)], axis=2)  # (5, h, 1+q, K)
    second = T[:, :, None, :] * dph.T[None, :, :, None]  # (5, h, q, K): dp_h T
    first = _interleave(first.reshape(5 * h, (1 + q) * K))
    second = _interleave(second.reshape(5 * h, q * K))
    return np.concatenate([first, np.concatenate([np.zeros((10 * h, K)), second], axis=1)])


def _pick(x: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """``x[..., idx]``, without a copy when idx takes every output in order."""
    return x if np.array_equal(idx, np.arange(x.shape[-1])) else x[..., idx]


def _table_sum(R1, WU1, ia, ib):
    """``Σ_j (R1[i, j, h, a] WU1[0, l, j, h, b] + R1[0, j, h, a] WU1[i, l, j, h, b])``."""
    Ra, Wb = _pick(R1, ia), _pick(WU1, ib)
    return np.einsum("ijha,ljha->ilha", Ra, Wb[0]) + np.einsum("jha,iljha->ilha", Ra[0], Wb)


def _residue_tables(f, keep, fac):
    """The rows ``[R | dR]``, ``[0 | dp·R]``, ``[D | dD]``, ``[E | dE]`` that
    ``[1/(s − p), 1/(s − p)², 1, s]`` multiply into ``G_j(s)`` and its tangents.

    The kept poles' residues, interleaved (real and imaginary parts); the
    columns are (value or parameter, output, axle), axle last.
    """
    m = f.r.shape[-1]
    r = np.concatenate([f.r[None], f.dr])[:, :, keep] * fac[None, None, :, None]  # (1+q, 4, h, m)
    h = len(keep)
    first = _interleave(np.transpose(r, (2, 0, 3, 1)).reshape(h, -1))  # rows (h, re/im)
    second = np.transpose(r[0][None] * f.dp[:, None, keep, None], (2, 0, 3, 1)).reshape(h, -1)
    second = np.concatenate([np.zeros((2 * h, 4 * m)), _interleave(second)], axis=1)
    feed = np.concatenate([f.D[None], f.dD]), np.concatenate([f.E[None], f.dE])
    feed = [np.swapaxes(x, 1, 2).reshape(1, -1) for x in feed]  # (1+q, m, 4) flat
    return np.concatenate([first, second, *feed])


def entry_tangents(
    f, offsets: np.ndarray, V: np.ndarray, track, ia, ib
) -> tuple[np.ndarray, np.ndarray]:
    r"""Covariance entries ``Σ[ia, ib]`` at many speeds and their tangents (residue form).

    Equal to the entries of :func:`railss.covariance.gradient.covariance_tangents`
    to rounding; see the module text for the arrangement.

    Parameters
    ----------
    f : _Form
        :func:`railss.covariance.gradient.residue_form` (or :func:`project_form`).
    offsets : ndarray, shape (4,)
        Axle offsets (:func:`railss.track.excitation.axle_offsets`), m.
    V : ndarray, shape (S,)
        Speeds, m/s (none of :func:`railss.covariance.gradient.near_speeds`).
    track : str, float or TrackSpectrum
        A track with a rational factor (:func:`railss.track.excitation.shaping_factor`).
    ia, ib : sequence of int
        The entries: output indices of the rows and of the columns.

    Returns
    -------
    S : ndarray, shape (S, K)
        ``Σ[ia[t], ib[t]]`` at each speed.
    dS : ndarray, shape (q, S, K)
        Their tangents.
    """
    ia, ib = np.asarray(ia, int), np.asarray(ib, int)
    fac = _pair_factor(f.p)
    keep = np.flatnonzero(fac)
    fac = fac[keep]
    lag_table = _lag_tables(f, keep, fac, ia, ib)
    res_table = _residue_tables(f, keep, fac)
    V = np.atleast_1d(np.asarray(V, float))
    out = [
        _block(f, keep, offsets, V[i : i + _CHUNK], track, ia, ib, lag_table, res_table)
        for i in range(0, len(V), _CHUNK)
    ]  # fmt: skip
    q, K = f.dp.shape[0], len(ia)
    if not out:
        return np.zeros((0, K)), np.zeros((q, 0, K))
    S = np.concatenate([o[0] for o in out])
    dS = np.concatenate([o[1] for o in out], axis=1)
    return S, dS


def _block(f, keep, offsets, V, track, ia, ib, lag_table, res_table):
    """:func:`entry_tangents` at one block of speeds."""
    c0, Oc, Or = shaping_factor(track)
    q, m, K = f.dp.shape[0], f.r.shape[-1], len(ia)
    ph = f.p[keep]
    h, n = len(ph), len(V)
    dist_lags = offsets @ _DIST_LAGS
    dist, lags = dist_lags[:10], dist_lags[10:]
    a, b, g2 = V * Oc, V * Or, c0 * V**3
    # vehicle and weighting poles: c = e^{p d/V} F(p)F(-p), and c ∂log c/∂p for the tangents;
    # the lags are 0, d1, d2, d1 + d2, 2 d1 + d2, so two exponentials give all five
    a2p, b2p = (a * a)[:, None] - ph * ph, (b * b)[:, None] - ph * ph  # (S, h)
    cc = np.empty((n, 2, 5, h), dtype=complex)
    c = cc[:, 0]
    np.divide(g2[:, None], a2p * b2p, out=c[:, 0])
    E1 = np.exp(ph * (lags[1] / V)[:, None])
    E2 = np.exp(ph * (lags[2] / V)[:, None])
    np.multiply(E1, c[:, 0], out=c[:, 1])
    np.multiply(E2, c[:, 0], out=c[:, 2])
    np.multiply(E2, c[:, 1], out=c[:, 3])
    np.multiply(E1, c[:, 3], out=c[:, 4])
    tau = lags[None, :, None] / V[:, None, None]  # (S, 5, 1)
    np.multiply(c, tau + (2 * ph / a2p + 2 * ph / b2p)[:, None, :], out=cc[:, 1])
    X = _product(cc.reshape(n, -1).view(float), lag_table).reshape(n, 1 + q, K)
    # shaping poles -a (κ_a) and -b (κ_b): G_j and its tangents at ∓a, ∓b (real there),
    # from [1/(s - p), 1/(s - p)², 1, s] times the residue and feedthrough table
    s = np.stack([-a, a, -b, b], axis=1).reshape(-1, 1)  # (4S, 1)
    left = np.empty((4 * n, 4 * h + 2))
    inv = left[:, : 2 * h].view(complex)
    np.divide(1.0, s - ph[None, :], out=inv)
    np.multiply(inv, inv, out=left[:, 2 * h : 4 * h].view(complex))
    left[:, 4 * h], left[:, 4 * h + 1] = 1.0, s[:, 0]
    G = _product(left, res_table).reshape(n, 4, 1 + q, m, 4)  # G_j, then dG_j per parameter
    kappa = np.stack([g2 / ((b - a) * 2 * a * (a + b)), g2 / ((a - b) * 2 * b * (a + b))], 1)
    Gm = G[:, 0::2] * kappa[:, :, None, None, None]  # κ G_j(s0), (S, 2, 1+q, m, 4)
    right = np.empty_like(Gm)  # Σ_k W_jk G_k(-s0), the pairs weighted by e^{-Ω d}
    for t, Om in enumerate((Oc, Or)):
        Wp = np.zeros((4, 4))
        Wp[_PAIR_J, _PAIR_K] = _PAIR_WEIGHT * np.exp(-Om * dist)
        right[:, t] = (G[:, 2 * t + 1].reshape(-1, 4) @ Wp.T).reshape(n, 1 + q, m, 4)
    # Σ_j Gm_aj right_bj + (a ↔ b), and the product rule on both factors for the tangents:
    # the sum e below counts the value twice and each tangent once
    diag = np.array_equal(ia, ib)
    e = _entry_sum(Gm, right, ia, ib)
    if not diag:
        e += _entry_sum(Gm, right, ib, ia)
    else:
        e *= 2
    X[:, 0] += e[:, 0] / 2
    X[:, 1:] += e[:, 1:]
    return X[:, 0], np.moveaxis(X[:, 1:], 1, 0)


def _entry_sum(Gm: np.ndarray, right: np.ndarray, ia, ib) -> np.ndarray:
    """``Σ_tj (Gm[:, t, i, a, j] R[:, t, 0, b, j] + Gm[:, t, 0, a, j] R[:, t, i, b, j])``.

    ``R`` is ``right``; ``a, b`` run over the entries ``(ia, ib)``.
    """
    La, Rb = np.swapaxes(_pick(np.swapaxes(Gm, -1, -2), ia), -1, -2), right[..., ib, :]
    return np.einsum("stiaj,staj->sia", La, Rb[:, :, 0]) + np.einsum(
        "staj,stiaj->sia", La[:, :, 0], Rb
    )
