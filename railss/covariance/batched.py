"""The covariance of eq. (29) at many speeds at once: the residue form, batched.

Only the two shaping-filter poles ``-V Ω_c`` and ``-V Ω_r`` depend on the
speed (Ω_c, Ω_r those of the track's eq. (23) spectrum,
:func:`railss.track.excitation.shaping_factor`).  For the vehicle and weighting
poles the sum over the second pole of a pair is ``G_k(-p)``, a
speed-independent table, and the ten axle pairs have five distinct lags,
so the covariance at every speed is one matrix product
(:func:`covariance_batch`); it agrees with the one-speed
:func:`railss.covariance.spectral.covariance_residue` to rounding.
"""

from __future__ import annotations

import numpy as np

from ..track.excitation import shaping_factor
from .heap import settle_heap
from .integral import covariance_integral
from .spectral import SpectralModel, covariance_lyapunov
from .tables import _PAIR_J, _PAIR_K, _PAIR_WEIGHT, GAP, _BatchTables

__all__ = [
    "batch_tables",
    "covariance_batch",
    "covariance_rows",
    "covariances",
    "fallback_speeds",
    "rowwise_product",
]


def batch_tables(sm: SpectralModel) -> _BatchTables:
    """The speed-independent tables of :func:`covariance_batch` (kept on ``sm``).

    :attr:`SpectralModel.batch_tables`, made by :func:`railss.covariance.tables.residue_tables`.

    Parameters
    ----------
    sm : SpectralModel

    Returns
    -------
    NamedTuple
        Poles, lags, the lag-sum table, residues, the axle-pair distances and
        the intervals of ``V Ω`` of the Lyapunov fallback (whatever the track).
    """
    return sm.batch_tables


def _shaping_weights(tb: _BatchTables, Oc: float, Or: float) -> np.ndarray:
    """(..., 2, 4, 4): pair weights ``w e^{-Ω d_jk}`` of the shaping poles -V Ω_c, -V Ω_r."""
    W = np.zeros((*tb.dist.shape[:-1], 2, 4, 4))
    decay = np.exp(-np.array([[Oc], [Or]]) * tb.dist[..., None, :])
    W[..., _PAIR_J, _PAIR_K] = _PAIR_WEIGHT * decay
    return W


def fallback_speeds(sm: SpectralModel, V, track="poor") -> np.ndarray:
    """Which speeds take the Lyapunov form in :func:`covariance_batch`.

    Parameters
    ----------
    sm : SpectralModel
    V : array_like of float
        Speeds, m/s.
    track : str, float or TrackSpectrum
        A track with a stable spectral factor (its Ω_c, Ω_r place the
        shaping poles; :func:`railss.track.excitation.shaping_factor`).

    Returns
    -------
    ndarray of bool, shape (len(V),)
        True where a shaping-filter pole ``-V Ω_c`` or ``-V Ω_r`` lies within
        the relative gap 1e-3 of a vehicle or weighting pole (the test of
        :func:`covariance_residue`), or everywhere when the vehicle's own
        poles make the residue form ill conditioned
        (:attr:`SpectralModel.residue_form_ok`) or the two shaping poles
        nearly coincide (``|Ω_c − Ω_r| < 1e-3 Ω_c``).
    """
    V = np.atleast_1d(np.asarray(V, dtype=float))
    _, Oc, Or = shaping_factor(track)
    if not sm.residue_form_ok or abs(Oc - Or) < GAP * max(Oc, Or):
        return np.ones(len(V), dtype=bool)
    near = np.zeros(len(V), dtype=bool)
    speed = V
    for lo, hi in batch_tables(sm).near:
        for Om in (Oc, Or):
            near |= (speed > lo / Om) & (speed < hi / Om)
    return near


def rowwise_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a @ b`` with each row computed the same way whatever the number of rows.

    A matrix-matrix product rounds a row differently (in the last bit)
    depending on how many rows there are and where the row falls in the
    blocks of the BLAS kernels; a stack of row-by-matrix products does not,
    so that a speed gives bitwise the same result alone or in any batch.

    Parameters
    ----------
    a : ndarray, shape (m, k)
    b : ndarray, shape (k, n)

    Returns
    -------
    ndarray, shape (m, n)
    """
    return np.matmul(a[:, None, :], b)[:, 0]


_BATCH = 256  # speeds per chunk in covariance_batch


def covariance_batch(sm: SpectralModel, V, A) -> np.ndarray:
    r"""Covariance of the weighted carbody-coordinate accelerations at many speeds.

    The residue form of :func:`covariance_residue`, arranged so that the
    speed enters only through the shaping filter
    ``F(s) = g / ((s + a)(s + b))``, ``a = V Ω_c``, ``b = V Ω_r``,
    ``g² = A Ω_c² V³`` (eq. 25).  With ``G_j`` the weighted response of axle j
    (poles p, residues ``r_jp``) and the axle-pair distances ``d``:

    * vehicle and weighting poles contribute
      ``e^{p d / V} F(p) F(−p) r_jp G_k(−p)ᵀ``, where ``G_k(−p)`` (the
      partial-fraction sum over the second pole) and the sum over the axle
      pairs of one distance form a speed-independent table, so all speeds
      are one matrix product;
    * the shaping poles ``−a`` and ``−b`` contribute
      ``κ e^{−Ω d} G_j(∓a) G_k(±a)ᵀ`` with ``κ = g² / ((b − a) 2a (a + b))``
      (likewise for b), which needs G at four real points per speed.

    Speeds where a shaping pole nearly coincides with another pole
    (:func:`fallback_speeds`) take :func:`covariance_lyapunov` instead.

    Parameters
    ----------
    sm : SpectralModel
    V : array_like of float
        Speeds, m/s, each > 0.
    A : float, str or TrackSpectrum
        Track constant of eq. (23), rad·m, or a track with a stable spectral
        factor: its ``A Ω_c²``, Ω_c and Ω_r (:func:`railss.track.excitation.shaping_factor`).

    Returns
    -------
    ndarray, shape (len(V), nc, nc)
        ``E[y yᵀ]`` at each speed, as :func:`covariance_residue`.
    """
    V = np.atleast_1d(np.asarray(V, dtype=float))
    settle_heap()  # the chunks' temporaries from the heap, not fresh pages (railss.covariance.heap)
    if len(V) > _BATCH:  # chunks whose work arrays stay in cache
        return np.concatenate(
            [covariance_batch(sm, V[i : i + _BATCH], A) for i in range(0, len(V), _BATCH)]
        )
    nc, n = sm.n_carbody, len(V)
    out = np.empty((n, nc, nc))
    c0, Oc, Or = shaping_factor(A)
    slow = fallback_speeds(sm, V, A)
    for i in np.flatnonzero(slow):
        out[i] = covariance_lyapunov(sm, float(V[i]), A)
    if slow.all():
        return out
    fast = ~slow
    out[fast] = _residue_rows(batch_tables(sm), V[fast] if slow.any() else V, c0, Oc, Or)
    return out


def covariance_rows(tables: _BatchTables, V: np.ndarray, A) -> np.ndarray:
    """The residue form of :func:`covariance_batch`, each speed with its own vehicle's tables.

    Parameters
    ----------
    tables : NamedTuple
        The fields of :func:`batch_tables` but ``near``, each with a leading
        axis of the rows (:func:`stack_tables`, indexed by the vehicle of
        each row).
    V : ndarray, shape (m,)
        Speed of each row, m/s; none of them a speed of :func:`fallback_speeds`
        for its vehicle.
    A : float, str or TrackSpectrum
        As for :func:`covariance_batch`.

    Returns
    -------
    ndarray, shape (m, nc, nc)
        Σ of each row, as :func:`covariance_batch` gives it for the row's vehicle.
    """
    c0, Oc, Or = shaping_factor(A)
    settle_heap()
    return _residue_rows(tables, np.asarray(V, dtype=float), c0, Oc, Or)


def _residue_rows(tb: _BatchTables, Vf: np.ndarray, c0: float, Oc: float, Or: float):
    """Σ at the speeds Vf from the tables, shared (one vehicle) or one per speed."""
    nc = tb.r_half.shape[-1] // 4
    m, p = len(Vf), tb.half
    nh = p.shape[-1]
    a, b = Vf * Oc, Vf * Or
    g2 = c0 * Vf**3
    # vehicle and weighting poles: c[speed, (lag, pole)] @ T, with
    # c = e^{p d / V} F(p) F(-p) and F(p) F(-p) = g² / ((a² - p²)(b² - p²));
    # the five lags are 0, d1, d2, d1 + d2 and 2 d1 + d2, so two exponentials do
    c = np.empty((m, 5, nh), dtype=complex)
    FF = c[:, 0]
    np.multiply((a * a)[:, None] - p * p, (b * b)[:, None] - p * p, out=FF)
    FF_real = FF.view(float).reshape(m, nh, 2)  # 1/z = conj(z) / |z|², in real arithmetic
    scale = g2[:, None] / (FF_real[..., 0] ** 2 + FF_real[..., 1] ** 2)
    FF_real[..., 0] *= scale
    FF_real[..., 1] *= -scale
    E1 = np.exp(p * (tb.lags[..., 1] / Vf)[:, None])
    E2 = np.exp(p * (tb.lags[..., 2] / Vf)[:, None])
    np.multiply(E1, FF, out=c[:, 1])
    np.multiply(E2, FF, out=c[:, 2])
    np.multiply(E2, c[:, 1], out=c[:, 3])
    np.multiply(E1, c[:, 3], out=c[:, 4])
    X = rowwise_product(c.view(float).reshape(m, -1), tb.T).reshape(m, nc, nc)
    # shaping-filter poles -a and -b: G_j at -a, a, -b, b (real there)
    # Re 1/(s - p) = (s - Re p) / ((s - Re p)² + (Im p)²), Im 1/(s - p) = Im p / (...)
    s = np.empty((m, 4, 1))
    s[:, 0, 0], s[:, 1, 0], s[:, 2, 0], s[:, 3, 0] = -a, a, -b, b
    dr = s - p.real[..., None, :]  # (m, 4, nh)
    den = 1.0 / (dr * dr + (p.imag * p.imag)[..., None, :])
    dr *= den
    den *= p.imag[..., None, :]
    Gs = (dr @ tb.r_half[..., 0, :, :] - den @ tb.r_half[..., 1, :, :]).reshape(m, 4, 4, nc)
    left = np.empty((m, 8, nc))
    np.multiply(Gs[:, 0], (g2 / ((b - a) * 2 * a * (a + b)))[:, None, None], out=left[:, :4])
    np.multiply(Gs[:, 2], (g2 / ((a - b) * 2 * b * (a + b)))[:, None, None], out=left[:, 4:])
    right = np.empty((m, 8, nc))
    W_shape = _shaping_weights(tb, Oc, Or)
    np.matmul(W_shape[..., 0, :, :], Gs[:, 1], out=right[:, :4])
    np.matmul(W_shape[..., 1, :, :], Gs[:, 3], out=right[:, 4:])
    X += np.matmul(np.swapaxes(left, 1, 2), right)
    return X + np.swapaxes(X, 1, 2)


def covariances(sm: SpectralModel, V, track, method: str = "covariance") -> np.ndarray:
    """Σ at each speed by one method: the batched residue form, Lyapunov or the integral.

    Parameters
    ----------
    sm : SpectralModel
    V : array_like of float
        Speeds, m/s, each > 0.
    track : str, float or TrackSpectrum
        See :func:`railss.track.spectra.track_spectrum`.
    method : {'covariance', 'lyapunov', 'integral'}
        :func:`covariance_batch`, :func:`railss.covariance.spectral.covariance_lyapunov`
        or :func:`railss.covariance.integral.covariance_integral` (speed by speed).

    Returns
    -------
    ndarray, shape (len(V), nc, nc)
    """
    V = np.atleast_1d(np.asarray(V, dtype=float))
    if method == "covariance":
        return covariance_batch(sm, V, track)
    if method == "lyapunov":
        return np.array([covariance_lyapunov(sm, float(v), track) for v in V])
    return np.array([covariance_integral(sm, float(v), track)[0] for v in V])
