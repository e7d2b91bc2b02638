"""Random track: exact samples of the irregularity of eq. (23), along the track and under each axle.

The density of eq. (23) is that of two Ornstein-Uhlenbeck components driven by
one white noise; the pair is advanced exactly from sample to sample, so the
samples have the autocorrelation of eq. (23) at every lag (see
``docs/simulation.rst``, "Random track"), for any A, Ω_c, Ω_r (a named or a
fitted spectrum).  The four axles (eq. 6) read one and the same profile: a
random one, or a measured record interpolated at the axle positions
(:func:`measured_axle_inputs`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Integral, Real

import numpy as np

from ..errors import InputError
from ..realvalue import as_real
from ..vehicle.params import Vehicle
from .excitation import axle_offsets, shaping_factor, track_A
from .measured import MeasuredTrack
from .standard import TrackSpectrum, track_spectrum

__all__ = [
    "TrackProfile",
    "axle_inputs",
    "check_positive",
    "check_seed",
    "measured_axle_inputs",
    "random_profile",
    "run_inputs",
    "run_track",
    "sample_profile",
    "sampler_parameters",
]

_BLOCK_DECAY = 30.0  # largest Ω·span inside one block of the exact sampler


# ------------------------------------------------------------------ validation
def check_seed(seed) -> tuple[np.random.Generator, int | None]:
    """The random generator for ``seed``, and the seed itself when it is a number.

    Parameters
    ----------
    seed : int >= 0 or numpy.random.Generator
        A seed, or a generator used as it is.

    Returns
    -------
    rng : numpy.random.Generator
        The generator.
    seed_value : int or None
        ``seed`` as an int, None when a Generator was passed.
    """
    if isinstance(seed, np.random.Generator):
        return seed, None
    if isinstance(seed, bool) or not isinstance(seed, Integral) or seed < 0:
        raise InputError("seed", seed, "must be a whole number >= 0 or a numpy.random.Generator")
    return np.random.default_rng(int(seed)), int(seed)


def check_positive(name: str, value, unit: str) -> float:
    """``value`` as a float, if it is a finite number > 0.

    Parameters
    ----------
    name : str
        Parameter name for the error message.
    value : float
        The value to check.
    unit : str
        Its unit, for the error message.

    Returns
    -------
    float
        ``value``.
    """
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(as_real(value)):
        raise InputError(name, value, f"must be a finite number of {unit}")
    if value <= 0:
        raise InputError(name, value, f"must be > 0 {unit}")
    return float(value)


# ------------------------------------------------------------------ random track
@dataclass(frozen=True, eq=False)
class TrackProfile:
    """Samples of a vertical track irregularity along the distance.

    Parameters
    ----------
    x_m : ndarray
        Positions along the track, m, increasing.
    eta_m : ndarray
        Irregularity at those positions, m.
    track_A : float
        Constant A of eq. (23), rad·m.
    """

    x_m: np.ndarray
    eta_m: np.ndarray
    track_A: float

    def __len__(self) -> int:
        return len(self.x_m)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready dict of the samples.

        Returns
        -------
        dict
            ``{"track_A": A, "x_m": [...], "eta_m": [...]}``.
        """
        return {"track_A": self.track_A, "x_m": self.x_m.tolist(), "eta_m": self.eta_m.tolist()}

    def table(self, step: int = 1) -> str:
        """Positions and irregularity values, every `step`-th sample.

        Parameters
        ----------
        step : int
            Show every `step`-th sample.

        Returns
        -------
        str
            One line per sample shown: x in m, eta in mm.
        """
        lines = [f"{'x [m]':>12}  {'eta [mm]':>10}"]
        lines += [
            f"{x:12.4f}  {1e3 * e:10.4f}"
            for x, e in zip(self.x_m[::step], self.eta_m[::step], strict=True)
        ]
        return "\n".join(lines)

    def to_pandas(self):
        """The samples as a :class:`pandas.DataFrame` (needs pandas).

        Returns
        -------
        pandas.DataFrame
            Columns ``x_m`` and ``eta_m``, one row per sample.
        """
        try:
            import pandas as pd
        except ImportError:
            raise InputError("to_pandas", "pandas", "needs pandas installed") from None
        return pd.DataFrame({"x_m": self.x_m, "eta_m": self.eta_m})

    def plot(self, ax=None):
        """Draw the irregularity against the distance.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw into; None makes a new figure.

        Returns
        -------
        matplotlib.axes.Axes
            The Axes drawn into.
        """
        from ..plots.simulate import plot_profile

        return plot_profile(self, ax=ax)


def _ou_component(x: np.ndarray, lam: float, z0: float, e: np.ndarray) -> np.ndarray:
    """``z_{k+1} = e^{-lam (x_{k+1} - x_k)} z_k + e_k`` for all k, vectorized in blocks.

    Inside a block starting at index s, ``z_i = e^{-lam d_i} (z_s + Σ_{k<i} e^{lam d_{k+1}} e_k)``
    with ``d = x - x_s``; blocks keep ``lam · d`` below ``_BLOCK_DECAY`` so the
    scaling neither overflows nor loses precision.
    """
    n = len(x)
    z = np.empty(n)
    z[0] = z0
    reach = _BLOCK_DECAY / lam  # longest span of one block, m
    s = 0
    while s < n - 1:
        stop = int(np.searchsorted(x, x[s] + reach, side="right")) - 1
        if stop <= s + 1:  # a single step (possibly a long gap): advance it directly
            z[s + 1] = math.exp(-lam * (x[s + 1] - x[s])) * z[s] + e[s]
            s += 1
            continue
        stop = min(stop, n - 1)
        d = x[s + 1 : stop + 1] - x[s]
        acc = np.cumsum(np.exp(lam * d) * e[s:stop])
        z[s + 1 : stop + 1] = np.exp(-lam * d) * (z[s] + acc)
        s = stop
    return z


def sample_profile(positions, *, track="poor", rng: np.random.Generator) -> np.ndarray:
    """Exact samples of the irregularity of eq. (23) at increasing positions.

    Parameters
    ----------
    positions : array_like of float
        Distances along the track, m, non-decreasing (equal positions give
        equal values).
    track : str, float or TrackSpectrum
        A spectrum of the eq. (23) form: ``"poor"``, ``"good"``, a name of
        :data:`railss.track.spectra.TRACK_SPECTRA`, the constant A, rad·m, or a
        spectrum such as a fitted one.  The FRA spectra (a pole at Ω = 0, an
        infinite variance) have no stationary sampler: an InputError.
    rng : numpy.random.Generator
        Source of the Gaussian numbers (``2 len(positions)`` standard normals).

    Returns
    -------
    ndarray
        eta at `positions`, m: a zero-mean stationary Gaussian sequence with
        ``E[eta(ξ) eta(ξ')] = R(ξ − ξ')``, R the inverse transform of S(Ω).

    Notes
    -----
    ``eta = κ (z_r − z_c)`` with two
    Ornstein-Uhlenbeck components driven by one white noise, advanced exactly
    from sample to sample.
    """
    A, Oc, Or = sampler_parameters(track)
    x = np.asarray(positions, dtype=float)
    if x.ndim != 1 or len(x) == 0:
        raise InputError("positions", "array", "must be a non-empty 1-D array of metres")
    h = np.diff(x)
    if not np.all(np.isfinite(x)) or np.any(h < 0):
        raise InputError("positions", "array", "must be finite and non-decreasing")
    lam = np.array([Or, Oc])
    kappa = math.sqrt(A) * Oc / (Oc - Or)
    g = rng.standard_normal((2, len(x)))
    # stationary start: covariance P_ab = 1 / (lam_a + lam_b)
    P = 1.0 / (lam[:, None] + lam[None, :])
    z0 = np.linalg.cholesky(P) @ g[:, 0]
    # increments over each gap: covariance (1 - exp(-(la + lb) h)) / (la + lb)
    q11 = -np.expm1(-2 * lam[0] * h) / (2 * lam[0])
    q22 = -np.expm1(-2 * lam[1] * h) / (2 * lam[1])
    q12 = -np.expm1(-(lam[0] + lam[1]) * h) / (lam[0] + lam[1])
    l11 = np.sqrt(q11)
    l21 = np.divide(q12, l11, out=np.zeros_like(q12), where=l11 > 0)
    l22 = np.sqrt(np.clip(q22 - l21**2, 0.0, None))
    e1 = l11 * g[0, 1:]
    e2 = l21 * g[0, 1:] + l22 * g[1, 1:]
    z_r = _ou_component(x, lam[0], z0[0], e1)
    z_c = _ou_component(x, lam[1], z0[1], e2)
    return kappa * (z_r - z_c)


def sampler_parameters(track) -> tuple[float, float, float]:
    """A, Ω_c, Ω_r of a track the exact sampler of :func:`sample_profile` takes.

    Parameters
    ----------
    track : str, float or TrackSpectrum
        See :func:`railss.track.spectra.track_spectrum`.

    Returns
    -------
    A, Omega_c, Omega_r : float
        Of the eq. (23) form, rad·m and rad/m; an InputError named
        ``"track"`` for a spectrum of another form (FRA: a pole at Ω = 0)
        or with Ω_c = Ω_r.
    """
    spec = track_spectrum(track)
    try:
        shaping_factor(spec)
    except InputError:
        rule = (
            "has no exact stationary sampler (a spectrum of the eq. (23) form is needed); "
            "drive a measured profile instead"
        )
        raise InputError("track", spec.name, rule) from None
    p = spec.parameters
    if not abs(p["Omega_c"] - p["Omega_r"]) > 1e-9 * p["Omega_c"]:
        raise InputError("track", spec.name, "needs Omega_c != Omega_r for the exact sampler")
    return p["A"], p["Omega_c"], p["Omega_r"]


def random_profile(
    length: float, dx: float, *, track="poor", seed: int | np.random.Generator = 0
) -> TrackProfile:
    """A random irregularity profile on a uniform grid, from S(Ω) of eq. (23).

    Parameters
    ----------
    length : float
        Length of track, m (> 0); the grid is ``0, dx, ..., <= length``.
    dx : float
        Sample spacing, m (> 0).
    track : str, float or TrackSpectrum
        A spectrum of the eq. (23) form (see :func:`sample_profile`).
    seed : int >= 0 or numpy.random.Generator
        The same seed gives the same profile.

    Returns
    -------
    TrackProfile
        Positions ``0, dx, ...`` and the irregularity there.
    """
    length = check_positive("length", length, "m")
    dx = check_positive("dx", dx, "m")
    rng, _ = check_seed(seed)
    x = dx * np.arange(math.floor(length / dx + 1e-9) + 1)
    return TrackProfile(x, sample_profile(x, track=track, rng=rng), track_A(track))


def axle_inputs(
    vehicle: Vehicle, V: float, t: np.ndarray, *, track="poor", rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Irregularity under each axle at times t, all four from one profile (eq. 6).

    Parameters
    ----------
    vehicle : Vehicle
        Provides the axle positions (:func:`railss.track.excitation.axle_offsets`).
    V : float
        Speed, m/s.
    t : ndarray
        Sampling times, s (the carbody centre is at ``X = V t``).
    track : str, float or TrackSpectrum
        A spectrum of the eq. (23) form (see :func:`sample_profile`).
    rng : numpy.random.Generator
        Source of the Gaussian numbers.

    Returns
    -------
    eta : ndarray, shape (len(t), 4)
        ``eta(V t + offset_j)`` for axles 1-4 (axle 1 leads).
    positions : ndarray, shape (len(t), 4)
        The track positions ``V t + offset_j``, m.
    """
    offsets = axle_offsets(vehicle)
    pos = V * np.asarray(t, dtype=float)[:, None] + offsets[None, :]
    flat = pos.ravel()
    order = np.argsort(flat, kind="stable")
    values = np.empty_like(flat)
    values[order] = sample_profile(flat[order], track=track, rng=rng)
    return values.reshape(pos.shape), pos


def measured_axle_inputs(
    vehicle: Vehicle, V: float, t: np.ndarray, track: MeasuredTrack
) -> tuple[np.ndarray, np.ndarray]:
    """A measured record under each axle at times t, linearly interpolated (eq. 6).

    The rear axle starts on the record's first sample: the carbody centre is
    at ``x_0 + (a_c + a_b) + V t``.  Between samples the profile is taken as
    linear, which is also how the time-domain cascade holds its input
    (:mod:`railss.timedomain.cascade`, first-order hold).

    Parameters
    ----------
    vehicle : Vehicle
        Provides the axle positions (:func:`railss.track.excitation.axle_offsets`).
    V : float
        Speed, m/s.
    t : ndarray
        Sampling times, s, from 0.
    track : MeasuredTrack
        The record (:func:`railss.track.measured.read_track`).

    Returns
    -------
    eta : ndarray, shape (len(t), 4)
        The record at ``x_0 + (a_c + a_b) + V t + offset_j`` for axles 1-4.
    positions : ndarray, shape (len(t), 4)
        Those positions, m, in the record's distances.

    Raises
    ------
    InputError
        Named ``"duration"`` when the run needs more track than the record
        has: ``V t_end + 2 (a_c + a_b)`` must not exceed its length.
    """
    offsets = axle_offsets(vehicle)
    t = np.asarray(t, dtype=float)
    span = float(offsets[0] - offsets[-1])
    need = V * float(t[-1]) + span
    if need > track.length_m * (1 + 1e-12):
        longest = (track.length_m - span) / V
        rule = (
            f"needs {need:.6g} m of track at {3.6 * V:g} km/h (run × speed + {span:g} m of "
            f"axles), but --track-file has {track.length_m:g} m: at most {longest:.6g} s"
        )
        raise InputError("duration", round(float(t[-1]), 9), rule)
    pos = track.x_m[0] + offsets[0] + V * t[:, None] + offsets[None, :]
    np.clip(pos, track.x_m[0], track.x_m[-1], out=pos)  # rounding at the two ends only
    return np.interp(pos, track.x_m, track.eta_m), pos


def run_track(track) -> TrackSpectrum | MeasuredTrack:
    """The track of a time-domain run: a measured record as it is, or a spectrum it can sample.

    The same with a controller in the loop: the closed loop takes any track
    (:func:`railss.track.excitation.closed_loop_track`), its spectral reference
    the covariance with the spectrum's own shaping poles.

    Parameters
    ----------
    track : str, float, TrackSpectrum or MeasuredTrack
        A measured record, or a spectrum of the eq. (23) form
        (:func:`sampler_parameters`; the FRA spectra are refused).

    Returns
    -------
    TrackSpectrum or MeasuredTrack
        Or an InputError named ``"track"``.
    """
    if isinstance(track, MeasuredTrack):
        return track
    spec = track_spectrum(track)
    sampler_parameters(spec)
    return spec


def run_inputs(
    vehicle: Vehicle, V: float, t: np.ndarray, track, *, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """The irregularity under each axle: :func:`measured_axle_inputs` or :func:`axle_inputs`.

    Parameters
    ----------
    vehicle : Vehicle
    V : float
        Speed, m/s.
    t : ndarray
        Sampling times, s.
    track : TrackSpectrum or MeasuredTrack
        From :func:`run_track`.
    rng : numpy.random.Generator
        Source of the Gaussian numbers (unused for a measured record).

    Returns
    -------
    eta, positions : ndarray, shape (len(t), 4)
    """
    if isinstance(track, MeasuredTrack):
        return measured_axle_inputs(vehicle, V, t, track)
    return axle_inputs(vehicle, V, t, track=track, rng=rng)
