"""The track as the numerics take it: shaping factor, temporal density, measured spectrum.

Every function here takes a track as :func:`railss.track.spectra.track_spectrum`
does (a name of :data:`~railss.track.spectra.TRACK_SPECTRA` or an alias, the A of
eq. (23), or a :class:`~railss.track.spectra.TrackSpectrum`).

* A spectrum with a stable rational factor (the eq. (23) form, named or
  fitted) has, at speed V, the shaping filter ``g / ((s + V Ω_c)(s + V Ω_r))``
  with ``g² = A Ω_c² V³`` (eq. 25): :func:`shaping_factor` gives
  ``(A Ω_c², Ω_c, Ω_r)``, so that the covariance method stays exact.
* Every spectrum has the temporal density ``G(ω) = S(ω/V) / V`` of eq. (24)
  over its band (:func:`temporal_density`), for the integral method.
* A measured record's Welch estimate is a spectrum too
  (:func:`estimated_spectrum`): log-interpolated between its bins, over the
  bins it has, integral method only.
"""

from __future__ import annotations

import copyreg
import math
import types
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..vehicle.params import Vehicle
from .estimate import TrackEstimate
from .standard import TrackSpectrum, track_spectrum

__all__ = [
    "EstimatedSpectrum",
    "axle_offsets",
    "closed_loop_track",
    "estimated_spectrum",
    "shaping_factor",
    "shaping_matrices",
    "temporal_density",
    "track_A",
    "wave_numbers",
]


def shaping_factor(track) -> tuple[float, float, float]:
    """``(A Ω_c², Ω_c, Ω_r)`` of a spectrum of the eq. (23) form.

    At speed V the shaping filter of eq. (25) is
    ``g / ((s + V Ω_c)(s + V Ω_r))`` with ``g² = (A Ω_c²) V³``: the spectrum's
    stable poles times V.

    Parameters
    ----------
    track : str, float or TrackSpectrum
        See :func:`railss.track.spectra.track_spectrum`.

    Returns
    -------
    c : float
        ``A Ω_c²``, so that ``g² = c V³``.
    Omega_c, Omega_r : float
        The corner wave numbers, rad/m (the poles at unit speed are their
        negatives).

    Raises
    ------
    InputError
        Named ``"track"`` for a spectrum without a stable rational factor
        (``spec.method == "integral"``: the FRA spectra, a measured estimate).
    """
    spec = track_spectrum(track)
    if spec.method != "covariance" or spec.family != "ore-b176":
        rule = "has no stable rational spectral factor: only the integral method takes it"
        raise InputError("track", spec.name, rule)
    p = spec.parameters
    return p["A"] * p["Omega_c"] ** 2, p["Omega_c"], p["Omega_r"]


def shaping_matrices(track, V: float) -> tuple[np.ndarray, np.ndarray]:
    """State matrix and input of the shaping filter at speed V, states ``[eta, eta_dot]``.

    ``eta'' = (p1 + p2) eta' - p1 p2 eta + g w`` for unit white noise ``w``
    (eq. 25, the form of :func:`railss.track.spectra.shaping_abcd`).

    Parameters
    ----------
    track : str, float or TrackSpectrum
        A spectrum with a stable factor (see :func:`shaping_factor`).
    V : float
        Speed, m/s.

    Returns
    -------
    A : ndarray, shape (2, 2)
    B : ndarray, shape (2, 1)
    """
    c, Oc, Or = shaping_factor(track)
    g, p1, p2 = math.sqrt(c * V**3), -V * Oc, -V * Or
    return np.array([[0.0, 1.0], [-p1 * p2, p1 + p2]]), np.array([[0.0], [g]])


def temporal_density(track, omega, V: float) -> np.ndarray:
    """Temporal density ``G(ω) = S(ω/V) / V`` (eq. 24), zero outside ``V · band``.

    Parameters
    ----------
    track : str, float or TrackSpectrum
        See :func:`railss.track.spectra.track_spectrum`.
    omega : array_like of float
        Angular frequency, rad/s, >= 0.
    V : float
        Speed, m/s.

    Returns
    -------
    ndarray
        G(ω), m²/(rad/s), in the convention ``σ² = (1/π) ∫_0^∞ G dω``; for
        eq. (23) exactly the expression of :func:`railss.track.spectra.temporal_psd`.
    """
    spec = track_spectrum(track)
    omega = np.asarray(omega, dtype=float)
    if spec.family == "ore-b176":
        c, Oc, Or = shaping_factor(spec)
        wc, wr = V * Oc, V * Or
        return c * V**3 / ((omega**2 + wc**2) * (omega**2 + wr**2))
    G = np.zeros_like(omega)
    lo, hi = spec.band if spec.band is not None else (0.0, math.inf)
    inside = (omega >= V * lo) & (omega <= V * hi) & (omega > 0)
    G[inside] = spec.psd(omega[inside] / V) / V
    return G


def wave_numbers(track) -> np.ndarray:
    """Wave numbers where S(Ω) changes its form, rad/m: breakpoints for integrators.

    Parameters
    ----------
    track : str, float or TrackSpectrum
        See :func:`railss.track.spectra.track_spectrum`.

    Returns
    -------
    ndarray
        Corner wave numbers (Ω_r, Ω_c), band edges, and for a measured
        estimate every bin in the band; sorted, > 0.
    """
    spec = track_spectrum(track)
    points = [v for k, v in spec.parameters.items() if k.startswith("Omega")]
    if spec.band is not None:
        points += list(spec.band)
    if isinstance(spec, EstimatedSpectrum):
        points += spec.Omega_k.tolist()
    return np.unique(np.array([p for p in points if p > 0 and math.isfinite(p)]))


def closed_loop_track(track, method: str = "covariance") -> tuple[TrackSpectrum, str]:
    """The spectrum a closed loop runs on, and the method the closed loop takes there.

    A spectrum with a stable factor (eq. 23 with any A, Ω_c, Ω_r: the
    paper's, a standard one, :func:`railss.track.spectra.ore_b176`, a record's fit)
    takes the method asked for: the exact covariance (:mod:`railss.active.loopcov`,
    :mod:`railss.active.loopbatch`, with the spectrum's own shaping poles
    ``-V Ω_c``, ``-V Ω_r`` of eq. 25) or the direct integral.  A spectrum
    without one (the FRA spectra, a measured Welch estimate) takes the direct
    integral (:func:`railss.active.loopint.loop_integrals`), for the accelerations
    and the actuator signals alike, whatever was asked.

    Parameters
    ----------
    track : str, float or TrackSpectrum
        See :func:`railss.track.spectra.track_spectrum`.
    method : {'covariance', 'lyapunov', 'integral'}
        The method asked for (checked by the caller).

    Returns
    -------
    spec : TrackSpectrum
    method : str
        ``method``, or ``"integral"`` for a spectrum without a stable factor.
    """
    spec = track_spectrum(track)
    return spec, "integral" if spec.method == "integral" else method


def track_A(track) -> float:
    """The A of eq. (23) of a track, rad·m; NaN for a spectrum of another form.

    Parameters
    ----------
    track : str, float or TrackSpectrum
        See :func:`railss.track.spectra.track_spectrum`.

    Returns
    -------
    float
        ``A`` (the value of today's ``track_A`` fields).
    """
    spec = track_spectrum(track)
    return float(spec.parameters["A"]) if spec.family == "ore-b176" else math.nan


@dataclass(frozen=True, eq=False)
class EstimatedSpectrum(TrackSpectrum):
    """The Welch estimate of a measured track as a spectrum (integral method only).

    ``S(Ω)`` is interpolated linearly in ``ln Ω, ln S`` between the bins
    ``Omega_k`` (the bins from the first above Ω = 0 to the Nyquist wave
    number), and the band is theirs.  It has no spectral factor.

    Parameters
    ----------
    name, family, source : str
        ``"estimate"``, ``"measured"``, and the record it comes from.
    parameters : Mapping of str to float
        ``Omega_min``, ``Omega_max``: the band, rad/m.
    rational : bool
        False.
    gain, poles : None
        No spectral factor (``method`` is ``"integral"``).
    band : tuple of float
        ``(Omega_k[0], Omega_k[-1])``, rad/m.
    Omega_k, S_k : ndarray
        The bins, rad/m, and the estimate there, m²/(rad/m), > 0.
    """

    Omega_k: np.ndarray = field(default=None, repr=False)
    S_k: np.ndarray = field(default=None, repr=False)

    def psd(self, Omega) -> np.ndarray:
        """The log-interpolated estimate S(Ω), m²/(rad/m), held constant beyond the band.

        Parameters
        ----------
        Omega : array_like of float
            Wave number, rad/m, > 0.

        Returns
        -------
        ndarray
            S(Ω).
        """
        lnO = np.log(np.asarray(Omega, dtype=float))
        return np.exp(np.interp(lnO, np.log(self.Omega_k), np.log(self.S_k)))

    def variance(self) -> float:
        """Variance in the band, ``(1/π) ∫ S dΩ`` of the interpolated estimate, m².

        Returns
        -------
        float
            The band-limited variance of the record's estimate.
        """
        grid = np.geomspace(self.band[0], self.band[1], 20 * len(self.Omega_k))
        return float(np.trapezoid(self.psd(grid), grid) / math.pi)

    def __reduce__(self):
        return _estimated, (self.name, self.source, self.Omega_k, self.S_k)


def _estimated(name: str, source: str, Omega_k: np.ndarray, S_k: np.ndarray) -> EstimatedSpectrum:
    band = (float(Omega_k[0]), float(Omega_k[-1]))
    parameters = types.MappingProxyType({"Omega_min": band[0], "Omega_max": band[1]})
    return EstimatedSpectrum(
        name, "measured", parameters, source, False, None, None, band, Omega_k, S_k
    )


def estimated_spectrum(estimate: TrackEstimate) -> EstimatedSpectrum:
    """The Welch estimate of :func:`railss.track.measured.estimate_track` as a spectrum.

    Parameters
    ----------
    estimate : TrackEstimate
        The estimate of a measured record.

    Returns
    -------
    EstimatedSpectrum
        Named ``"estimate"``, over the bins above Ω = 0 with S > 0; its
        ``method`` is ``"integral"``.
    """
    if not isinstance(estimate, TrackEstimate):
        raise InputError("estimate", estimate, "must be a railss.track.measured.TrackEstimate")
    keep = (estimate.Omega > 0) & (estimate.psd > 0) & np.isfinite(estimate.psd)
    Omega_k, S_k = estimate.Omega[keep].copy(), estimate.psd[keep].copy()
    Omega_k.flags.writeable = S_k.flags.writeable = False
    source = f"Welch estimate of {estimate.source or 'a measured track'}"
    return _estimated("estimate", source, Omega_k, S_k)


def _rebuild(name, family, parameters, source, rational, gain, poles, band) -> TrackSpectrum:
    proxy = types.MappingProxyType(dict(parameters))
    return TrackSpectrum(name, family, proxy, source, rational, gain, poles, band)


def _reduce(spec: TrackSpectrum):
    fields = (spec.name, spec.family, dict(spec.parameters), spec.source, spec.rational)
    return _rebuild, (*fields, spec.gain, spec.poles, spec.band)


# a spectrum crosses to worker processes (railss.engine) by value
copyreg.pickle(TrackSpectrum, _reduce)


def axle_offsets(vehicle: Vehicle) -> np.ndarray:
    """Distances of axles 1-4 ahead of the carbody centre, m (eq. 6).

    Parameters
    ----------
    vehicle : Vehicle

    Returns
    -------
    ndarray, shape (4,)
        ``(a_c + a_b, a_c - a_b, -(a_c - a_b), -(a_c + a_b))``: axle 1 leads,
        so ``eta_j(t) = eta(t + tau_j)`` with ``tau_j = offset_j / V``.
    """
    a_c, a_b = vehicle.a_c, vehicle.a_b
    return np.array([a_c + a_b, a_c - a_b, -(a_c - a_b), -(a_c + a_b)])
