"""The spectrum of a measured track: a Welch estimate over distance and the fit of eq. (23).

The spectrum is a Welch estimate over distance (:func:`scipy.signal.welch`,
Hann window, segments of ``min(segment_m, length / 4)`` metres, 50 % overlap,
the mean removed from each segment), converted from scipy's one-sided density
P(f), m²/(cycle/m) with ``σ² = ∫_0^{f_N} P df``, to the paper's convention of
eq. (25), ``σ² = (1/π) ∫_0^∞ S dΩ`` with Ω = 2π f rad/m: **S(Ω) = P(Ω/2π) / 2**.

The fit of the eq. (23) form (A, Ω_c, Ω_r) is a least-squares fit of
``ln S`` over the fit band, each bin's log-chi-square bias removed.  Its
standard errors come from the residuals and the Jacobian, widened for the
correlation of neighbouring bins that the window causes.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..vehicle.params import Vehicle
from .fitcheck import FIT_BOUNDS, FitCheck, check_fit
from .measured import OPTION, MeasuredTrack, read_track
from .standard import TRACK_SPECTRA, TrackSpectrum, ore_b176

__all__ = [
    "DEFAULT_SEGMENT_M",
    "RMS_RANGE_M",
    "TrackEstimate",
    "estimate_track",
    "fit_ore_b176",
    "welch_psd",
]


DEFAULT_SEGMENT_M = 2000.0
"""Length of the Welch segments, m (shortened to a quarter of a shorter record)."""

OMEGA_R_MIN = FIT_BOUNDS["Omega_r"][0]  # lower bound of the fitted Ω_r, rad/m (63 km)
MIN_SEGMENT_SAMPLES = 32  # fewest samples in one Welch segment

RMS_RANGE_M = (1e-150, 1e150)
"""The r.m.s. a record may have, m: its density and integrals stay within double precision."""


def _segment_samples(track: MeasuredTrack, segment_m: float | None, option: str = OPTION) -> int:
    seg = DEFAULT_SEGMENT_M if segment_m is None else segment_m
    if not (isinstance(seg, int | float) and math.isfinite(seg) and seg > 0):
        raise InputError("segment_m", segment_m, "must be a finite length > 0 m")
    nperseg = round(min(seg, track.length_m / 4.0) / track.dx_m)
    if nperseg < MIN_SEGMENT_SAMPLES:
        rule = f"is too short for a spectrum ({nperseg} < {MIN_SEGMENT_SAMPLES} samples a segment)"
        raise InputError(option, track.source or "track", rule)
    return int(nperseg)


def _welch_statistics(L: int, n: int) -> tuple[float, float]:
    """Equivalent dof of a Hann Welch estimate (50 % overlap), and its bin-correlation factor."""
    from scipy.signal import get_window

    window, step = get_window("hann", L), L - L // 2
    K = (n - L) // step + 1
    w2 = np.sum(window**2)
    # overlap correlation of segment periodograms (Welch 1967), lag m segments
    total = 0.0
    for m in range(1, K):
        shift = m * step
        if shift >= L:
            break
        rho = np.sum(window[: L - shift] * window[shift:]) / w2
        total += (1.0 - m / K) * rho**2
    dof = 2.0 * K / (1.0 + 2.0 * total)
    # correlation of neighbouring frequency bins: |W2(k)|² / W2(0)², W2 the DFT of w²
    kernel = np.abs(np.fft.rfft(window**2)) ** 2 / w2**2
    bins = 1.0 + 2.0 * float(np.sum(kernel[1:8]))
    return float(dof), bins


def welch_psd(
    track: MeasuredTrack, *, segment_m: float | None = None, option: str = OPTION
) -> tuple[np.ndarray, np.ndarray, float, float]:
    """Welch estimate of S(Ω) over distance, in the paper's convention (eq. 25).

    Parameters
    ----------
    track : MeasuredTrack
        The record.
    segment_m : float, optional
        Segment length, m (default :data:`DEFAULT_SEGMENT_M`), shortened to a
        quarter of the record; Hann window, 50 % overlap, mean removed.
    option : str
        The option that named the record, for the errors.

    Returns
    -------
    Omega : ndarray
        Wave numbers 2π k / L_seg, rad/m, from 0 to the Nyquist π/dx.
    S : ndarray
        ``P(Ω/2π) / 2``, m²/(rad/m), P scipy's one-sided density per cycle/m:
        ``(1/π) ∫_0^{π/dx} S dΩ`` is the variance of the record.
    dof, segment : float
        Equivalent degrees of freedom of each bin (Welch 1967); segment, m.
    """
    from scipy.signal import welch

    nperseg = _segment_samples(track, segment_m, option)
    eta = np.asarray(track.eta_m, dtype=float)
    scale = float(np.max(np.abs(eta - np.mean(eta)))) or 1.0  # no overflow inside welch
    f, P = welch(
        eta / scale, fs=1.0 / track.dx_m, window="hann", nperseg=nperseg,
        noverlap=nperseg // 2, detrend="constant", scaling="density",
    )  # fmt: skip
    with np.errstate(over="ignore", under="ignore"):  # refused by estimate_track if so
        P = P * scale * scale
    dof = _welch_statistics(nperseg, len(track))[0]
    return 2.0 * np.pi * f, P / 2.0, dof, nperseg * track.dx_m


def _log_bias(dof: float) -> float:
    """E[ln(χ²_ν / ν)] = ψ(ν/2) − ln(ν/2)."""
    from scipy.special import digamma

    return float(digamma(dof / 2.0) - math.log(dof / 2.0))


def _model_log(theta: np.ndarray, Omega: np.ndarray) -> np.ndarray:
    lnA, lnOc, lnOr = theta
    O2, Oc2, Or2 = Omega**2, np.exp(2 * lnOc), np.exp(2 * lnOr)
    return lnA + 2 * lnOc - np.log(O2 + Or2) - np.log(O2 + Oc2)


def _jacobian(theta: np.ndarray, Omega: np.ndarray) -> np.ndarray:
    """d ln S / d (ln A, ln Ω_c, ln Ω_r)."""
    O2, Oc2, Or2 = Omega**2, np.exp(2 * theta[1]), np.exp(2 * theta[2])
    one, dc, dr = np.ones_like(Omega), 2.0 - 2.0 * Oc2 / (O2 + Oc2), -2.0 * Or2 / (O2 + Or2)
    return np.column_stack([one, dc, dr])


def fit_ore_b176(
    Omega, S, *, dof: float = math.inf, bin_factor: float = 1.0
) -> tuple[TrackSpectrum, dict[str, float]]:
    """Least-squares fit of the eq. (23) form to a density, in log space.

    Minimises ``Σ (ln S_i − b − ln S(Ω_i; A, Ω_c, Ω_r))²`` over ``ln A, ln Ω_c,
    ln Ω_r``; ``b = ψ(ν/2) − ln(ν/2)`` is the mean log of a chi-square estimate.

    Parameters
    ----------
    Omega, S : array_like of float
        Wave numbers, rad/m, and the density there, m²/(rad/m); > 0.
    dof : float
        Degrees of freedom of each value (inf for an exact density).
    bin_factor : float
        Variance factor ``1 + 2 Σ ρ_k`` for correlated neighbouring values.

    Returns
    -------
    spectrum : TrackSpectrum
        The fitted spectrum, named ``"fitted"``.
    stderr : dict
        Standard errors of ``ln A``, ``ln Omega_c``, ``ln Omega_r`` from the
        residuals and the Jacobian; inf for an Ω_r below a third of the lowest
        wave number, which the data do not resolve (A and Ω_c then come from
        the other two columns).  Fewer than 6 positive values: an InputError.
    """
    from scipy.optimize import least_squares

    Omega, S = np.asarray(Omega, dtype=float), np.asarray(S, dtype=float)
    keep = (Omega > 0) & (S > 0) & np.isfinite(S)
    Omega, S = Omega[keep], S[keep]
    if len(Omega) < 6:
        raise InputError("Omega", len(Omega), "the fit needs at least 6 positive bins")
    y = np.log(S) - (0.0 if math.isinf(dof) else _log_bias(dof))
    # start: the paper's corners, A from the level of the middle band
    theta0 = np.array([0.0, math.log(0.8246), math.log(0.0206)])
    theta0[0] = float(np.median(y - _model_log(theta0, Omega)))
    lo, hi = (np.log([FIT_BOUNDS[k][i] for k in ("A", "Omega_c", "Omega_r")]) for i in (0, 1))
    theta0 = np.clip(theta0, lo + 1e-9, hi - 1e-9)
    result = least_squares(
        lambda th: _model_log(th, Omega) - y, theta0, bounds=(lo, hi), method="trf",
        x_scale=1.0, xtol=1e-12, ftol=1e-12,
    )  # fmt: skip
    theta = result.x
    if theta[2] > theta[1]:  # the form is symmetric in the corners: Ω_r is the lower one
        theta = theta[[0, 2, 1]]
    s2 = float(np.sum((_model_log(theta, Omega) - y) ** 2)) / max(len(y) - 3, 1)
    # Ω_r far below the band is not resolved: its column vanishes; A and Ω_c stay determined
    cols = [0, 1, 2] if np.exp(theta[2]) >= Omega.min() / 3 else [0, 1]
    sub = _jacobian(theta, Omega)[:, cols]
    err = np.full(3, math.inf)
    err[cols] = np.sqrt(np.clip(np.diag(np.linalg.pinv(sub.T @ sub)) * s2 * bin_factor, 0, None))
    A, Oc, Or = np.exp(theta)
    spectrum = ore_b176(
        float(A), float(Oc), float(Or), name="fitted",
        source="least-squares fit of eq. (23) to a Welch estimate",
    )  # fmt: skip
    return spectrum, {"A": float(err[0]), "Omega_c": float(err[1]), "Omega_r": float(err[2])}


def _pm(err: float) -> str:
    if math.isfinite(err):
        return f"(± {100 * err:.1f}%)"
    return "(not resolved: below the band, the record is too short)"


def _distance_db(S: np.ndarray, Omega: np.ndarray, spectrum: TrackSpectrum) -> float:
    return float(np.sqrt(np.mean((10.0 * (np.log10(S) - np.log10(spectrum.psd(Omega)))) ** 2)))


@dataclass(frozen=True, eq=False)
class TrackEstimate:
    """Spectrum of a measured track, its eq. (23) fit and the nearest standard spectra.

    Parameters
    ----------
    source : str
        The record's name.
    length_m, dx_m, segment_m, dof : float
        Length and step of the record, m; Welch segment length, m (Hann
        window, 50 % overlap); equivalent degrees of freedom of each bin.
    Omega, psd : ndarray
        Wave numbers, rad/m, and the estimate S(Ω), m²/(rad/m), eq. (25).
    band : tuple of float
        Wave numbers fitted, rad/m: from the third bin to half the Nyquist.
    fitted : TrackSpectrum
        The fitted eq. (23) spectrum (covariance-exact).
    stderr : dict
        Relative standard errors of A, Omega_c, Omega_r.
    nearest : tuple of (str, float)
        Every standard spectrum with its r.m.s. distance in dB from the
        estimate over the band, nearest first.
    check : FitCheck, optional
        Whether the fit can be used, and the measured and Gaussian scatter of
        ``ln S`` about it (:mod:`railss.track.fitcheck`).
    """

    source: str
    length_m: float
    dx_m: float
    segment_m: float
    dof: float
    Omega: np.ndarray
    psd: np.ndarray
    band: tuple[float, float]
    fitted: TrackSpectrum
    stderr: dict[str, float]
    nearest: tuple[tuple[str, float], ...]
    check: FitCheck | None = None

    @property
    def in_band(self) -> np.ndarray:
        """Mask of the bins inside the fit band."""
        return (self.Omega >= self.band[0]) & (self.Omega <= self.band[1])

    def table(self) -> str:
        """The fit with its standard errors and the three nearest standard spectra.

        Returns
        -------
        str
            A readable table.
        """
        p = self.fitted.parameters
        lines = [
            f"track {self.source or '(samples)'}: {self.length_m:g} m, step {self.dx_m:g} m; "
            f"Welch: Hann, {self.segment_m:g} m segments, 50% overlap, {self.dof:.1f} dof",
            f"fit of eq. (23) over Omega = {self.band[0]:.4g}-{self.band[1]:.4g} rad/m:",
            f"  A       = {p['A']:.4e} rad·m  {_pm(self.stderr['A'])}",
            f"  Omega_c = {p['Omega_c']:.4f} rad/m  {_pm(self.stderr['Omega_c'])}",
            f"  Omega_r = {p['Omega_r']:.4f} rad/m  {_pm(self.stderr['Omega_r'])}",
            "nearest standard spectra (r.m.s. difference over the band):",
        ]
        if self.check is not None:
            lines.insert(5, "  " + self.check.line())
        lines += [f"  {name:<12} {db:6.2f} dB" for name, db in self.nearest[:3]]
        lines.append(
            "S in the paper's (1/pi) convention, sigma² = (1/pi)∫S dOmega, for every spectrum "
            "(FRA too); read one-sided per rad/m, N_MV would be sqrt(pi) times higher"
        )
        return "\n".join(lines)

    def to_dict(self, details: bool = False) -> dict[str, object]:
        """JSON-ready dict: record, Welch settings, fit, errors and nearest spectra.

        Parameters
        ----------
        details : bool
            Also the estimate itself (``Omega``, ``psd``).

        Returns
        -------
        dict
            Plain numbers, strings and lists.
        """
        out: dict[str, object] = {k: getattr(self, k) for k in ("source", "length_m", "dx_m")}
        out |= {
            "welch": {"window": "hann", "segment_m": self.segment_m, "overlap": 0.5},
            "dof": self.dof,
            "band_rad_per_m": list(self.band),
            "fit": dict(self.fitted.parameters) | (self.check.to_dict() if self.check else {}),
            # None for a parameter the record does not resolve (JSON has no inf)
            "relative_stderr": {k: v if math.isfinite(v) else None for k, v in self.stderr.items()},
            "nearest": [{"name": n, "rms_db": db} for n, db in self.nearest],
        }
        if details:
            out |= {"Omega": self.Omega.tolist(), "psd": self.psd.tolist()}
        return out

    def to_pandas(self):
        """The estimate and the fitted spectrum bin by bin as a DataFrame (needs pandas).

        Returns
        -------
        pandas.DataFrame
            Columns ``Omega``, ``psd``, ``fitted``, ``in_band``.
        """
        try:
            import pandas as pd
        except ImportError:
            raise InputError("to_pandas", "pandas", "needs pandas installed") from None
        fitted = self.fitted.psd(self.Omega)
        columns = {"Omega": self.Omega, "psd": self.psd, "fitted": fitted, "in_band": self.in_band}
        return pd.DataFrame(columns)

    def plot(self, ax=None):
        """The estimate against its fit and the nearest standard spectra.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw into (a new figure when None).

        Returns
        -------
        matplotlib.axes.Axes
        """
        from ..plots.track import plot_estimate

        return plot_estimate(self, ax=ax)


def estimate_track(
    track: MeasuredTrack | str | os.PathLike,
    *,
    segment_m=None,
    vehicle: Vehicle | None = None,
    option: str = OPTION,
) -> TrackEstimate:
    """Welch estimate, eq. (23) fit and nearest standard spectra of a measured track.

    Parameters
    ----------
    track : MeasuredTrack or path
        The record, or a track file (:func:`~railss.track.measured.read_track`).
    segment_m : float, optional
        Welch segment length, m (see :func:`welch_psd`).
    vehicle : Vehicle, optional
        For the length check of a file (see :func:`~railss.track.measured.parse_track`).
    option : str
        The option or argument that named the record (``--track-file``; ``FILE``
        for ``railss track``): every error names it.

    Returns
    -------
    TrackEstimate
        Or an InputError for a bad file or a record too short for a spectrum.
    """
    if not isinstance(track, MeasuredTrack):
        track = read_track(track, vehicle=vehicle, option=option)
    Omega, S, dof, segment = welch_psd(track, segment_m=segment_m, option=option)
    eta = np.asarray(track.eta_m, dtype=float)
    dev = np.max(np.abs(eta - np.mean(eta)))
    if not dev > 1e-12 * np.max(np.abs(eta)):  # constant or all zero: nothing to fit
        rule = "has no usable spectrum: the record is constant once its mean is removed"
        raise InputError(option, track.source or "track", rule)
    rms = float(np.sqrt(np.mean(((eta - np.mean(eta)) / dev) ** 2))) * dev
    if not RMS_RANGE_M[0] <= rms <= RMS_RANGE_M[1]:
        rule = (
            f"has r.m.s. {rms:.3g} m: must lie within {RMS_RANGE_M[0]:g} to {RMS_RANGE_M[1]:g} m, "
            "where its density and the integrals over it stay within double precision"
        )
        raise InputError(option, track.source or "track", rule)
    bins = _welch_statistics(round(segment / track.dx_m), len(track))[1]
    band = (float(Omega[2]) if len(Omega) > 2 else math.inf, math.pi / (2.0 * track.dx_m))
    mask = (Omega >= band[0]) & (Omega <= band[1])
    if np.count_nonzero(mask) < 6:
        rule = f"is too short for a fit: {np.count_nonzero(mask)} bins in the band, fewer than 6"
        raise InputError(option, track.source or "track", rule)
    usable = np.isfinite(S[mask]) & (S[mask] > 0)
    if not np.all(np.isfinite(S)) or np.count_nonzero(usable) < 6:  # out of double precision
        rule = (
            f"has no usable spectrum: its density is outside double precision (r.m.s. "
            f"{rms:.3g} m): give the irregularity in metres"
        )
        raise InputError(option, track.source or "track", rule)
    fitted, stderr = fit_ore_b176(Omega[mask], S[mask], dof=dof, bin_factor=bins)
    from scipy.special import polygamma

    residuals = np.log(S[mask]) - _log_bias(dof) - np.log(fitted.psd(Omega[mask]))
    gaussian = math.sqrt(float(polygamma(1, dof / 2.0)))
    check = check_fit(dict(fitted.parameters), residuals, gaussian, band[1])
    unbiased = S[mask] * math.exp(-_log_bias(dof))
    nearest = sorted(
        ((name, _distance_db(unbiased, Omega[mask], spec)) for name, spec in TRACK_SPECTRA.items()),
        key=lambda item: item[1],
    )
    return TrackEstimate(
        source=track.source, length_m=track.length_m, dx_m=track.dx_m, segment_m=segment,
        dof=dof, Omega=Omega, psd=S, band=band, fitted=fitted, stderr=stderr,
        nearest=tuple(nearest), check=check,
    )  # fmt: skip
