"""Covariance of the weighted carbody accelerations within a frequency band (eq. 29 over a band).

Sperling's index of GB/T 5599 is evaluated over 0.5-40 Hz
(:data:`railss.standards.indices.GBT5599_BAND`); the full band is
:func:`railss.ride.comfort_index.carbody_covariance`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..model.eom import check_model
from ..standards.indices import GBT5599_BAND
from ..standards.weighting import check_standard
from ..track.excitation import axle_offsets, temporal_density, wave_numbers
from ..track.spectra import check_speed
from ..track.standard import track_spectrum
from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle
from .spectral import SpectralModel, spectral_model

__all__ = ["band_covariance", "band_covariance_model"]


def _check_band(band) -> tuple[float, float]:
    try:
        lo, hi = (float(b) for b in band)
    except (TypeError, ValueError):
        raise InputError("band", band, "must be two frequencies (f_lo, f_hi) in Hz") from None
    if not (0.0 <= lo < hi and np.isfinite(lo) and not np.isnan(hi)):
        raise InputError("band", band, "must satisfy 0 <= f_lo < f_hi (f_hi may be inf)")
    return lo, hi


def _band_integrand(sm: SpectralModel, V: float, A, omega: np.ndarray) -> np.ndarray:
    """(1/π) G(ω) Re[g gᴴ], g = Σ_j G_j(iω) e^{iωτ_j}: shape (len(ω), nc, nc)."""
    tau = axle_offsets(sm.vehicle) / V
    g = np.einsum("njc,nj->nc", sm.G(1j * omega), np.exp(1j * omega[:, None] * tau[None, :]))
    scale = temporal_density(A, omega, V) / np.pi
    return scale[:, None, None] * np.real(g[:, :, None] * np.conj(g[:, None, :]))


_XG, _WG = np.polynomial.legendre.leggauss(20)


def _gauss(sm, V, A, lo, hi):
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    omega = (mid[:, None] + half[:, None] * _XG[None, :]).ravel()
    f = _band_integrand(sm, V, A, omega).reshape(len(lo), len(_XG), *([sm.n_carbody] * 2))
    return np.einsum("k,pkab->pab", _WG, f) * half[:, None, None]


def band_covariance_model(
    sm: SpectralModel, V: float, A: float, band, *, rtol: float = 1e-10
) -> np.ndarray:
    """Covariance of the weighted carbody-coordinate accelerations within a band.

    The integral of eq. (29) over ``2π f_lo <= ω <= 2π f_hi`` only, with the
    weighted response ``G_j(s)`` of :meth:`SpectralModel.G` and the delay
    factors ``exp(i ω τ_j)``; the same integrand as
    :func:`railss.covariance.integral.covariance_integral`, which integrates over all
    frequencies.  Adaptive 20-point Gauss-Legendre panels (each accepted
    when its two halves agree with it to its share of `rtol`); an infinite
    ``f_hi`` maps ``ω > 2π·5 kHz`` onto a finite panel.

    Parameters
    ----------
    sm : SpectralModel
        The vehicle, model and weighting.
    V : float
        Speed, m/s.
    A : float, str or TrackSpectrum
        Track constant of eq. (23), rad·m, or any track of
        :func:`railss.track.spectra.track_spectrum`.
    band : (float, float)
        ``(f_lo, f_hi)`` in Hz, ``0 <= f_lo < f_hi``; ``f_hi`` may be inf.
    rtol : float
        Relative accuracy, normalised with the full-band diagonal.

    Returns
    -------
    ndarray, shape (nc, nc)
        The band part of Σ; the variance at a point is ``phi Σ phiᵀ``.
    """
    f_lo, f_hi = _check_band(band)
    w_lo, w_top = 2 * np.pi * f_lo, 2 * np.pi * min(f_hi, 5000.0)
    lam = sm.vehicle_poles[0]
    lam = lam[lam.imag > 0]
    span = 2 * (sm.vehicle.a_c + sm.vehicle.a_b) / V
    corners = V * wave_numbers(A)
    pts = [w_lo, w_top, *np.geomspace(max(w_lo, 1e-3 * corners[0]), w_top, 200)]
    for wn, width in zip(np.abs(lam), -lam.real, strict=True):
        pts += list(wn + width * np.array([-4, -1, 0, 1, 4]))
    pts += list(np.arange(w_lo, min(w_top, 2 * np.pi * 400.0), np.pi / span))
    pts = np.unique(np.clip(pts, w_lo, w_top))
    lo, hi = pts[:-1], pts[1:]
    nc = sm.n_carbody
    total = np.zeros((nc, nc))
    if f_hi > 5000.0:  # ∫_{w_top}^∞ with ω = w_top / t, t ∈ (0, 1]
        t = (_XG + 1) / 2
        f = _band_integrand(sm, V, A, w_top / t) * (w_top / t**2)[:, None, None]
        total += np.einsum("k,kab->ab", _WG, f) / 2
    whole = _gauss(sm, V, A, lo, hi)
    for _ in range(40):
        mid = (lo + hi) / 2
        left, right = _gauss(sm, V, A, lo, mid), _gauss(sm, V, A, mid, hi)
        est = total + whole.sum(axis=0)
        d = np.sqrt(np.abs(np.diag(est)))
        norm = np.outer(d, d)
        norm[norm == 0] = 1.0
        err = (np.abs(left + right - whole) / norm).max(axis=(1, 2))
        good = err <= rtol * np.maximum((hi - lo) / (w_top - w_lo), 1e-6)
        total += (left + right)[good].sum(axis=0)
        if good.all():
            return (total + total.T) / 2
        bad = ~good
        lo, hi = np.concatenate([lo[bad], mid[bad]]), np.concatenate([mid[bad], hi[bad]])
        whole = np.concatenate([left[bad], right[bad]])
    raise RuntimeError("band integral did not converge")  # pragma: no cover


def band_covariance(
    vehicle: Vehicle,
    speed_kmh: float,
    band=GBT5599_BAND,
    *,
    model: str = "flexible",
    track="poor",
    standard: str = "sperling",
    rtol: float = 1e-10,
) -> np.ndarray:
    """Band-limited covariance Σ of the weighted carbody accelerations.

    :func:`band_covariance_model` for a vehicle, a speed and a track; with
    ``band=(0, inf)`` it equals
    :func:`railss.ride.comfort_index.carbody_covariance`.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (Table 1 by default elsewhere).
    speed_kmh : float
        Speed, km/h.
    band : (float, float)
        ``(f_lo, f_hi)`` in Hz; :data:`GBT5599_BAND` by default.
    model : {'flexible', 'rigid'}
        Carbody model.
    track : str, float or TrackSpectrum
        A track of :func:`railss.track.spectra.track_spectrum` (a name, the A of
        eq. (23), rad·m, or a spectrum).
    standard : str
        Weighting (see :mod:`railss.standards.weighting`); Sperling's B_z by default.
    rtol : float
        Relative accuracy of the integral.

    Returns
    -------
    ndarray, shape (nc, nc)
        nc = 4 for the flexible carbody (z_c, theta_c, T_2, T_3), 2 for rigid.
    """
    V = check_speed(speed_kmh) / 3.6
    A = track_spectrum(track)
    sm = spectral_model(as_vehicle(vehicle), check_model(model), check_standard(standard))
    return band_covariance_model(sm, V, A, band, rtol=rtol)
