"""The covariance of eq. (29) at many speeds at once: the residue form, batched.

Only the two shaping-filter poles ``-V Ω_c`` and ``-V Ω_r`` depend on the
speed (Ω_c, Ω_r those of the track's eq. (23) spectrum,
:func:`railss.track.excitation.shaping_factor`).  For the vehicle and weighting
poles the sum over the second pole of a pair is ``G_k(-p)``, a
speed-independent table, and the ten axle pairs have five distinct lags,
so the covariance at a speed is one product with that table plus the
shaping poles' part (:func:`covariance_batch`, by the kernel of
:mod:`railss.covariance.kernel`); it agrees with the one-speed
:func:`railss.covariance.spectral.covariance_residue` to rounding.
:func:`point_variance_batch` folds the shapes of fixed points into the
tables, for the variances at the points alone (what :func:`railss.comfort`
reads).
"""

from __future__ import annotations

import numpy as np

from ..track.excitation import shaping_factor
from .heap import settle_heap
from .integral import covariance_integral
from .kernel import kernel_values, rowwise_product
from .profile import point_variances
from .spectral import SpectralModel, covariance_lyapunov
from .tables import GAP, KernelTables, _BatchTables

__all__ = [
    "batch_tables",
    "covariance_batch",
    "covariance_rows",
    "covariances",
    "fallback_speeds",
    "point_variance_batch",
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
    return _fallback(sm, V, *shaping_factor(track)[1:])


def _fallback(sm: SpectralModel, V: np.ndarray, Oc: float, Or: float) -> np.ndarray:
    """:func:`fallback_speeds` for the shaping poles' Ω_c, Ω_r."""
    if not sm.residue_form_ok or abs(Oc - Or) < GAP * max(Oc, Or):
        return np.ones(len(V), dtype=bool)
    near, speed = np.zeros(len(V), dtype=bool), V
    for lo, hi in batch_tables(sm).near:
        for Om in (Oc, Or):
            near |= (speed > lo / Om) & (speed < hi / Om)
    return near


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
      pairs of one distance form a speed-independent table, so each speed
      is one product with it (:mod:`railss.covariance.kernel`);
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
    nc, n = sm.n_carbody, len(V)
    out = np.empty((n, nc, nc))
    shaping = shaping_factor(A)
    slow = _fallback(sm, V, *shaping[1:])
    for i in np.flatnonzero(slow):
        out[i] = covariance_lyapunov(sm, float(V[i]), A)
    if slow.all():
        return out
    fast = ~slow
    out[fast] = _residue_rows(batch_tables(sm), V[fast] if slow.any() else V, shaping)
    return out


def covariance_rows(tables: _BatchTables, V: np.ndarray, A) -> np.ndarray:
    """The residue form of :func:`covariance_batch`, each speed with its own vehicle's tables.

    Parameters
    ----------
    tables : NamedTuple
        :func:`batch_tables` but ``near``, each array with a leading axis of
        the rows (:func:`railss.covariance.tables.stack_tables`, indexed by
        the vehicle of each row).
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
    settle_heap()
    return _residue_rows(tables, np.asarray(V, dtype=float), shaping_factor(A))


def _residue_rows(tb: _BatchTables, Vf: np.ndarray, shaping) -> np.ndarray:
    """Σ at the speeds Vf from the tables, shared (one vehicle) or one per speed."""
    nc = tb.kernel.R.shape[-1] // 4
    rows, cols = np.triu_indices(nc)
    out = np.empty((len(Vf), nc, nc))
    entries = kernel_values(tb.kernel, Vf, shaping, tb.T, (rows, cols))
    out[:, rows, cols] = entries
    out[:, cols, rows] = entries
    return out


def _point_tables(sm: SpectralModel, phi: np.ndarray) -> tuple[KernelTables, np.ndarray]:
    """The kernel's tables mapped to the variances at the points ``phi`` (kept on ``sm``)."""
    key = ("batched.points", phi.tobytes(), phi.shape)

    def make():
        tb = batch_tables(sm)
        nc, P = phi.shape[1], len(phi)
        i, j = np.triu_indices(nc)
        form = (2.0 - (i == j)) * phi[:, i] * phi[:, j]  # phi Σ phiᵀ from the entries i <= j
        R = tb.kernel.R.reshape(-1, 4, nc) @ phi.T  # G at the points instead of the coordinates
        kt = tb.kernel._replace(R=R.reshape(-1, 4 * P))
        return kt, tb.T @ form.T

    return sm.derived(key, make)


def point_variance_batch(sm: SpectralModel, V, A, phi) -> np.ndarray:
    """Variances ``phi_p Σ phi_pᵀ`` at fixed points at many speeds, without all of Σ.

    The residue form of :func:`covariance_batch` with the shapes of the
    points folded into its tables: the fixed poles' table maps to one column
    per point, and ``G_j`` is taken at the points, so that the shaping poles'
    part is a variance per point.  The speeds of :func:`fallback_speeds`
    take :func:`covariance_lyapunov` and
    :func:`railss.covariance.profile.point_variances`.

    Parameters
    ----------
    sm : SpectralModel
    V : array_like of float
        Speeds, m/s, each > 0.
    A : float, str or TrackSpectrum
        As for :func:`covariance_batch`.
    phi : ndarray, shape (P, nc)
        Shape rows of the points (:func:`railss.model.eom.carbody_shape`).

    Returns
    -------
    ndarray, shape (len(V), P)
        The variances of eq. (1)'s weighted acceleration at the points, (m/s²)².
    """
    V = np.atleast_1d(np.asarray(V, dtype=float))
    phi = np.ascontiguousarray(phi, dtype=float)
    settle_heap()
    out = np.empty((len(V), len(phi)))
    shaping = shaping_factor(A)
    slow = _fallback(sm, V, *shaping[1:])
    if slow.any():
        S = np.array([covariance_lyapunov(sm, float(v), A) for v in V[slow]])
        out[slow] = point_variances(S, phi)
    if not slow.all():
        kt, T = _point_tables(sm, phi)
        out[~slow] = kernel_values(kt, V[~slow], shaping, T)
    return out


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
