r"""The weighted acceleration spectrum of the carbody and its cumulative variance per point.

Where the comfort index comes from
----------------------------------
The weighted acceleration at a point has the one-sided density

.. math::  S_{a_w}(f) = 2\,G(ω)\,|W_{ab}(iω)|^2\,|H(x, iω)|^2, \quad ω = 2πf,

in (m/s²)²/Hz, so that ``σ² = ∫_0^∞ S_{a_w} df`` is the variance of eq. (29)
(G is the two-sided density of eq. (25) in rad/s).  :func:`comfort_spectrum`
integrates it panel by panel with Gauss-Legendre rules (panels resolve every
resonance, the track corners and every half-period of the slowest delay
factor, the tail above 2 kHz is mapped onto a finite panel), and returns the
cumulative variance against frequency: an independent route to
``a_w_rms²`` of :func:`railss.ride.comfort_index.comfort`.

The bands around the natural frequencies that split this variance are in
:mod:`railss.ride.bands`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..standards.weighting import check_standard, wab_poles_residues, wab_response
from ..track.excitation import temporal_density, track_A, wave_numbers
from ..track.spectra import OMEGA_C, OMEGA_R
from ..track.standard import track_spectrum
from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle
from .comfort_index import n_mv
from .frequency import _frequencies, _points, _spectral, _speed, filtered_accelerations

__all__ = [
    "ComfortSpectrum",
    "check_spectrum_speed",
    "comfort_spectrum",
    "lowest_speed_kmh",
    "weighted_psd",
]

_F_TOP_HZ = 2000.0  # above: one mapped tail panel
_F_DELAY_HZ = 150.0  # below: panels no wider than half a period of the slowest delay factor
_MAX_DELAY_PANELS = 100_000
"""The most panels the axle delays may ask for: 2 F span, span = 2 (a_c + a_b) / V.

Their number grows as 1/V (23 000 at 1 km/h for Table 1, 23 million at 1 m/h, with
work arrays of 55 GiB), so the spectrum takes speeds from 600 (a_c + a_b) / 100 000
m/s on (:func:`lowest_speed_kmh`): 0.233 km/h for Table 1.
"""


def lowest_speed_kmh(vehicle: Vehicle) -> float:
    """The lowest speed of the spectrum and its bands, km/h (:data:`_MAX_DELAY_PANELS`).

    Parameters
    ----------
    vehicle : Vehicle
        Whose axle spacing (``a_c``, ``a_b``) sets the delays.

    Returns
    -------
    float
        ``4 F (a_c + a_b) / 100 000`` m/s in km/h, F = 150 Hz: 0.233 km/h for Table 1.
    """
    return 2 * _F_DELAY_HZ * 2 * (vehicle.a_c + vehicle.a_b) / _MAX_DELAY_PANELS * 3.6


def check_spectrum_speed(vehicle: Vehicle, speed_kmh: float, name: str = "speed") -> None:
    """Refuse a speed below :func:`lowest_speed_kmh`, naming ``name``.

    Parameters
    ----------
    vehicle : Vehicle
    speed_kmh : float
        A checked speed, km/h.
    name : str
        The argument named by the error.

    Raises
    ------
    InputError
        ``must be at least ... km/h for the spectrum of this vehicle``.
    """
    lowest = lowest_speed_kmh(vehicle)
    if speed_kmh < lowest:
        rule = (
            f"must be at least {lowest:.3g} km/h for the spectrum of this vehicle "
            f"(slower, its axle delays need more than {_MAX_DELAY_PANELS} panels)"
        )
        raise InputError(name, speed_kmh, rule)


_GL = np.polynomial.legendre.leggauss(8)


def _pandas():
    """pandas, imported on first use (an :class:`InputError` when it is missing)."""
    try:
        import pandas as pd
    except ImportError:
        raise InputError("to_pandas", "pandas", "needs pandas installed") from None
    return pd


def weighted_psd(
    vehicle: Vehicle | None = None,
    speed_kmh: float = 250.0,
    *,
    model: str = "flexible",
    at=None,
    x=None,
    f_hz=None,
    track="poor",
    standard: str = "en12299",
) -> np.ndarray:
    """One-sided density of the weighted acceleration, (m/s²)²/Hz, per point.

    ``S(f) = 2 G(ω) |Wa·Wb(iω)|² |Σ_j H_j e^{iω tau_j}|²`` at ``ω = 2πf``, so
    that the variance of eq. (29) is ``∫_0^∞ S df``.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speed_kmh : float
    model : {'flexible', 'rigid'}
    at, x
        Points, as for :func:`railss.ride.frequency.acceleration_response`.
    f_hz : array_like, optional
        Frequencies, Hz (default :func:`railss.ride.frequency.default_frequencies`).
    track : {'poor', 'good'} or float
        A track of :func:`railss.track.spectra.track_spectrum` (a name, the A of
        eq. (23), rad·m, or a spectrum).
    standard : {'en12299', 'iso2631'}

    Returns
    -------
    ndarray, shape (npts, len(f_hz))
        Rows in the order of :func:`railss.model.eom.carbody_points`.
    """
    vehicle = as_vehicle(vehicle)
    V = _speed(speed_kmh)
    f = _frequencies(f_hz)
    _, phi = _points(vehicle, model, at, x)
    A = track_spectrum(track)
    return _psd(vehicle, model, V, A, check_standard(standard), 2 * np.pi * f, phi)


def _psd(vehicle, model, V, A, standard, omega, phi) -> np.ndarray:
    h = filtered_accelerations(vehicle, model, V, omega, phi)
    scale = 2.0 * temporal_density(A, omega, V) * np.abs(wab_response(1j * omega, standard)) ** 2
    return (scale[:, None] * np.abs(h) ** 2).T


# ---------------------------------------------------------------- integration
def _edges(vehicle: Vehicle, model: str, standard: str, V: float, extra_hz) -> np.ndarray:
    """Panel edges in rad/s, from 0 to the top; `extra_hz` are kept exactly."""
    w_top = 2 * np.pi * _F_TOP_HZ
    lam = _spectral(vehicle, model).vehicle_poles[0]
    pw, _ = wab_poles_residues(standard)
    poles = np.concatenate([lam, pw])
    wn, width = np.abs(poles), np.maximum(-poles.real, 1e-3 * np.abs(poles))
    pts = [np.array([0.0, w_top, V * OMEGA_R, V * OMEGA_C])]
    pts.append(np.geomspace(1e-3 * V * OMEGA_R, w_top, 400))
    offsets = np.array([-8, -4, -2, -1, -0.5, 0, 0.5, 1, 2, 4, 8])
    pts.append((wn[:, None] + width[:, None] * offsets[None, :]).ravel())
    span = 2 * (vehicle.a_c + vehicle.a_b) / V
    check_spectrum_speed(vehicle, V * 3.6)
    pts.append(np.arange(0.0, 2 * np.pi * _F_DELAY_HZ, np.pi / span))
    edges = np.concatenate(pts)
    edges = edges[(edges >= 0) & (edges <= w_top)]
    extra = 2 * np.pi * np.asarray(extra_hz, dtype=float)
    extra = extra[(extra > 0) & (extra < w_top)]
    # keep the exact extra edges: drop grid points too close to them
    if extra.size:
        near = np.min(np.abs(edges[:, None] - extra[None, :]), axis=1) < 1e-9 * w_top
        edges = np.concatenate([edges[~near], extra])
    edges = np.unique(edges)
    return edges


def _integrate(vehicle, model, standard, V, A, phi, extra_hz):
    """Panel integrals of the weighted PSD: (edges_rad_s, panel (npts, np), tail (npts,))."""
    x, w = _GL
    if A.family != "ore-b176":  # corners and band edges of another spectrum as edges
        extra_hz = [*extra_hz, *(V * wave_numbers(A) / (2 * np.pi))]
    edges = _edges(vehicle, model, standard, V, extra_hz)
    lo, hi = edges[:-1], edges[1:]
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    omega = (mid[:, None] + half[:, None] * x[None, :]).ravel()
    # S(f) df = S(ω/2π) dω / 2π
    s = _psd(vehicle, model, V, A, standard, omega, phi) / (2 * np.pi)
    panel = np.einsum("pnk,k->pn", s.reshape(len(phi), len(lo), len(x)), w) * half[None, :]
    # tail: ω = w_top / t, t in (0, 1]
    w_top = edges[-1]
    t = (x + 1) / 2
    s_tail = _psd(vehicle, model, V, A, standard, w_top / t, phi) / (2 * np.pi)
    tail = (s_tail * (w_top / t**2)[None, :]) @ w / 2
    return edges, panel, tail


# ---------------------------------------------------------------- results
@dataclass(frozen=True, eq=False)
class ComfortSpectrum:
    """The weighted acceleration spectrum and its cumulative variance per point.

    Parameters
    ----------
    speed_kmh : float
    model : str
    standard : str
    track_A : float
        Track constant A, rad·m.
    points : tuple of str
    x_m : tuple of float
        Positions from the front end, m.
    f_hz : ndarray
        Frequencies (the integration panels' edges), Hz, from 0.
    psd : ndarray, shape (npts, nf)
        One-sided weighted acceleration density at ``f_hz``, (m/s²)²/Hz.
    cumulative : ndarray, shape (npts, nf)
        Variance of the weighted acceleration below each frequency, (m/s²)².
    variance : ndarray, shape (npts,)
        Total variance ``∫_0^∞ S df`` (including the tail above ``f_hz[-1]``).
    """

    speed_kmh: float
    model: str
    standard: str
    track_A: float
    points: tuple[str, ...]
    x_m: tuple[float, ...]
    f_hz: np.ndarray
    psd: np.ndarray
    cumulative: np.ndarray
    variance: np.ndarray

    @property
    def a_w_rms(self) -> np.ndarray:
        """r.m.s. weighted acceleration per point, m/s²."""
        return np.sqrt(self.variance)

    @property
    def N_MV(self) -> np.ndarray:
        """Comfort index of eq. (29) per point."""
        return n_mv(self.variance)

    @property
    def share(self) -> np.ndarray:
        """Cumulative variance as a fraction of the total, shape (npts, nf)."""
        return self.cumulative / self.variance[:, None]

    def frequency_at(self, fraction: float) -> np.ndarray:
        """Per point, the frequency below which `fraction` of the variance lies, Hz.

        Parameters
        ----------
        fraction : float
            Share of the variance, 0 < fraction < 1.

        Returns
        -------
        ndarray, shape (npts,)
        """
        if not 0 < fraction < 1:
            raise InputError("fraction", fraction, "must satisfy 0 < fraction < 1")
        return np.array([np.interp(fraction, s, self.f_hz) for s in self.share])

    def to_dict(self) -> dict[str, object]:
        """JSON-ready dict (the arrays as lists).

        Returns
        -------
        dict
        """
        return {
            "speed_kmh": self.speed_kmh,
            "model": self.model,
            "standard": self.standard,
            "track_A": self.track_A,
            "points": [
                {
                    "point": p,
                    "x_m": x,
                    "variance": float(v),
                    "a_w_rms": float(np.sqrt(v)),
                    "N_MV": float(n_mv(v)),
                    "psd": psd.tolist(),
                    "cumulative": c.tolist(),
                }
                for p, x, v, psd, c in zip(
                    self.points, self.x_m, self.variance, self.psd, self.cumulative, strict=True
                )
            ],
            "f_hz": self.f_hz.tolist(),
        }

    def to_pandas(self):
        """The spectrum as a long :class:`pandas.DataFrame`: one row per point and frequency.

        Returns
        -------
        pandas.DataFrame
            Columns ``point``, ``x_m``, ``f_hz``, ``psd`` ((m/s²)²/Hz),
            ``cumulative`` ((m/s²)²) and ``share`` (of the point's variance).
        """
        pd = _pandas()
        nf = len(self.f_hz)
        return pd.DataFrame(
            {
                "point": np.repeat(self.points, nf),
                "x_m": np.repeat(self.x_m, nf),
                "f_hz": np.tile(self.f_hz, len(self.points)),
                "psd": self.psd.ravel(),
                "cumulative": self.cumulative.ravel(),
                "share": self.share.ravel(),
            }
        )

    def table(self) -> str:
        """Per point: variance, r.m.s., N_MV and the median and 90 % frequencies.

        Returns
        -------
        str
        """
        f50, f90 = self.frequency_at(0.5), self.frequency_at(0.9)
        lines = [
            f"{self.model} carbody, {self.speed_kmh:g} km/h: weighted acceleration spectrum",
            f"{'point':<10}  {'x [m]':>7}  {'a_w rms [m/s2]':>14}  {'N_MV':>7}  "
            f"{'f50 [Hz]':>8}  {'f90 [Hz]':>8}",
        ]
        for i, (p, x) in enumerate(zip(self.points, self.x_m, strict=True)):
            lines.append(
                f"{p:<10}  {x:7.3f}  {self.a_w_rms[i]:14.5f}  {self.N_MV[i]:7.4f}  "
                f"{f50[i]:8.3f}  {f90[i]:8.3f}"
            )
        lines.append("f50, f90: frequencies below which 50 % and 90 % of the variance lie")
        return "\n".join(lines)

    __str__ = table

    def plot(self, ax=None, kind: str = "cumulative"):
        """Draw the cumulative variance or the weighted PSD per point.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw into; a new figure by default.
        kind : {'cumulative', 'psd'}
            :func:`railss.plots.frequency.plot_cumulative` or
            :func:`railss.plots.frequency.plot_psd`.

        Returns
        -------
        matplotlib.axes.Axes
        """
        from ..plots.frequency import plot_cumulative, plot_psd

        if kind == "cumulative":
            return plot_cumulative(self, ax=ax)
        if kind == "psd":
            return plot_psd(self, ax=ax)
        raise InputError("kind", kind, "must be 'cumulative' or 'psd'")


def comfort_spectrum(
    vehicle: Vehicle | None = None,
    speed_kmh: float = 250.0,
    *,
    model: str = "flexible",
    at=None,
    x=None,
    track="poor",
    standard: str = "en12299",
    edges_hz: Sequence[float] = (),
) -> ComfortSpectrum:
    """The weighted acceleration PSD and its cumulative variance per point.

    Parameters
    ----------
    vehicle : Vehicle, optional
    speed_kmh : float
    model : {'flexible', 'rigid'}
    at, x
        Points, as for :func:`railss.ride.frequency.acceleration_response`.
    track : {'poor', 'good'} or float
    standard : {'en12299', 'iso2631'}
    edges_hz : sequence of float
        Frequencies that must be panel edges (so the cumulative variance is
        exact there), Hz.

    Returns
    -------
    ComfortSpectrum
    """
    vehicle = as_vehicle(vehicle)
    V = _speed(speed_kmh)
    A = track_spectrum(track)
    standard = check_standard(standard)
    points, phi = _points(vehicle, model, at, x)
    edges, panel, tail = _integrate(vehicle, model, standard, V, A, phi, edges_hz)
    cumulative = np.concatenate([np.zeros((len(points), 1)), np.cumsum(panel, axis=1)], axis=1)
    psd = _psd(vehicle, model, V, A, standard, edges, phi)
    return ComfortSpectrum(
        float(speed_kmh),
        model,
        standard,
        track_A(A),
        tuple(p[0] for p in points),
        tuple(float(p[1]) for p in points),
        edges / (2 * np.pi),
        psd,
        cumulative,
        cumulative[:, -1] + tail,
    )
