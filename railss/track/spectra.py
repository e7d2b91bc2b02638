"""Vertical track irregularities: power spectral densities and shaping filter (eqs. 23-25).

The vertical (nivelment) irregularity ``eta`` is a stationary Gaussian random
process with the spatial density of eq. (23),

    S(Ω) = A Ω_c² / ((Ω² + Ω_r²)(Ω² + Ω_c²)),

Ω in rad/m, and, for a vehicle at speed V, the temporal density of
eqs. (24)-(25),

    G(ω) = S(ω/V) / V = A Ω_c² V³ / ((ω² + (V Ω_c)²)(ω² + (V Ω_r)²)),

ω in rad/s, both two-sided in the paper's sense: ``σ_η² = (1/π) ∫_0^∞ G dω
= (1/π) ∫_0^∞ S dΩ = A Ω_c / (2 Ω_r (Ω_r + Ω_c))``, independent of V (about
2.56e-5 m² for the poor track).  Unit white noise through ``H(s) = sqrt(A Ω_c²
V³) / ((s + V Ω_c)(s + V Ω_r))`` has the density G: a state-space shaping
filter with outputs ``eta`` and ``eta_dot`` and no feedthrough.

Named standard spectra, in the same convention: :data:`~railss.track.standard.TRACK_SPECTRA`.
"""

from __future__ import annotations

import contextlib
import math
from numbers import Real
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import control as ct

from railss.errors import InputError
from railss.vehicle.params import as_real

__all__ = [
    "MAX_SPEED_KMH",
    "MIN_SPEED_KMH",
    "MIN_TRACK_A",
    "OMEGA_C",
    "OMEGA_R",
    "TRACK_QUALITY",
    "as_speeds",
    "check_speed",
    "irregularity_variance",
    "shaping_abcd",
    "shaping_filter",
    "shaping_gain_poles",
    "spatial_psd",
    "temporal_psd",
    "track_constant",
]

# Dumitriu, section 3.1, after eq. (23)
OMEGA_C = 0.8246  # rad/m
OMEGA_R = 0.0206  # rad/m

# Dumitriu, section 3.1: track-quality constant A of eq. (23), rad·m (the values
# of the German high-speed spectra, high and low irregularity, below)
TRACK_QUALITY = {"poor": 1.080e-6, "good": 4.032e-7}

MIN_TRACK_A = 1e-300
"""Smallest A of eq. (23) taken, rad·m: the variances, proportional to A, stay normal floats."""


def _is_real_number(x: object) -> bool:
    return isinstance(x, Real) and not isinstance(x, bool)


def track_constant(track: str | float = "poor") -> float:
    """The constant A of eq. (23).

    Parameters
    ----------
    track : {"poor", "good"} or float
        A track quality of :data:`TRACK_QUALITY` (``"poor"`` is the track of
        the paper's figures), or the value of A itself, rad·m, from
        :data:`MIN_TRACK_A` to 1.

    Returns
    -------
    float
        A, rad·m.

    Raises
    ------
    InputError
        Named ``"track"`` for an unknown name or type, ``"track_A"`` for a
        number outside ``[MIN_TRACK_A, 1]`` (NaN included).
    """
    if isinstance(track, str) and track in TRACK_QUALITY:
        return TRACK_QUALITY[track]
    if not _is_real_number(track):
        rule = f"must be one of {', '.join(TRACK_QUALITY)} or a number A > 0"
        raise InputError("track", track, rule)
    A = as_real(track)  # inf for an int too large for a float
    if not MIN_TRACK_A <= A <= 1.0:  # NaN and inf fail too; the poor track has 1.08e-6
        rule = f"must be a finite number from {MIN_TRACK_A:g} to 1 (rad·m)"
        raise InputError("track_A", track, rule)
    return A


MAX_SPEED_KMH = 600.0  # the highest running speed railss accepts, km/h
MIN_SPEED_KMH = 1e-3  # the lowest (1 m/h): slower, the rates V·Ω of the track underflow


def check_speed(speed_kmh: object, name: str = "speed") -> float:
    """Validate a running speed in km/h: a finite real number, 0.001 <= v <= 600.

    Parameters
    ----------
    speed_kmh : real scalar
        The speed, km/h: any real scalar :func:`railss.vehicle.params.as_real` takes.
    name : str
        The name the error gives the value (``--speed`` in the CLI).

    Returns
    -------
    float
        The speed, km/h.

    Raises
    ------
    InputError
        If the speed is not a real number or lies outside ``[MIN_SPEED_KMH, MAX_SPEED_KMH]``.
    """
    try:
        value = as_real(speed_kmh)
    except TypeError:
        raise InputError(name, speed_kmh, "must be a number of km/h") from None
    if not (math.isfinite(value) and 0 < value <= MAX_SPEED_KMH):
        raise InputError(name, speed_kmh, f"must satisfy 0 < speed <= {MAX_SPEED_KMH:g} km/h")
    if value < MIN_SPEED_KMH:
        raise InputError(name, speed_kmh, f"must be at least {MIN_SPEED_KMH:g} km/h (1 m/h)")
    return value


_PLAIN = {float, int, np.float64, np.int64}
"""Types of speed that :func:`as_speeds` checks as one array (float() of each is one rounding)."""


def as_speeds(speeds_kmh: object, *, name: str = "speeds_kmh") -> list[float]:
    """One speed or several, as a list of checked speeds in km/h.

    Parameters
    ----------
    speeds_kmh : real scalar or iterable of real scalars
        A single speed (a numpy scalar or a 0-d array is a single speed too)
        or an iterable of them (a list, a tuple, a 1-d array, ...).
    name : str
        The name errors about the whole argument give it.

    Returns
    -------
    list of float
        The speeds, km/h, in the order given, each checked by
        :func:`check_speed`.

    Raises
    ------
    InputError
        Named ``name`` for neither a speed nor an iterable, or no speed; named
        ``speed`` for a value :func:`check_speed` refuses.
    """
    a = speeds_kmh  # an array of valid speeds: check_speed's values without a call per speed
    if isinstance(a, list | tuple) and a and set(map(type, a)) <= _PLAIN:  # plain numbers too
        with contextlib.suppress(OverflowError):  # an int beyond a float: check_speed names it
            a = np.array(a, dtype=float)
    fast = isinstance(a, np.ndarray) and a.ndim == 1 and a.size and a.dtype.kind in "fiu"
    if fast and np.all((a >= MIN_SPEED_KMH) & (a <= MAX_SPEED_KMH)):  # NaN: checked below
        return a.astype(float, copy=False).tolist()
    if isinstance(speeds_kmh, str | bytes):  # a text is not a list of characters
        return [check_speed(speeds_kmh)]
    if not isinstance(speeds_kmh, list | tuple):  # a list is no number (and its repr is slow)
        try:
            as_real(speeds_kmh)
        except TypeError:
            pass
        else:
            return [check_speed(speeds_kmh)]
    try:
        items = list(speeds_kmh)
    except TypeError:
        raise InputError(name, speeds_kmh, "must be a speed in km/h or a list of them") from None
    if not items:
        raise InputError(name, speeds_kmh, "must hold at least one speed")
    return [check_speed(v) for v in items]


def _check_speed(V: object) -> float:
    if not _is_real_number(V) or not (math.isfinite(float(V)) and float(V) > 0.0):
        raise InputError("V", V, "must be a finite speed > 0 m/s")
    return float(V)


def spatial_psd(Omega, A) -> np.ndarray:
    """Spatial density S(Ω) of the vertical irregularity, eq. (23).

    Parameters
    ----------
    Omega : array_like of float
        Wave number, rad/m.
    A : float or {"poor", "good"}
        Track constant, rad·m (see :func:`track_constant`).

    Returns
    -------
    ndarray
        S(Ω), m²/(rad/m), two-sided: σ_η² = (1/π) ∫_0^∞ S dΩ.
    """
    A = track_constant(A)
    Omega = np.asarray(Omega, dtype=float)
    return A * OMEGA_C**2 / ((Omega**2 + OMEGA_R**2) * (Omega**2 + OMEGA_C**2))


def temporal_psd(omega, V, A) -> np.ndarray:
    """Temporal density G(ω) = S(ω/V)/V of the irregularity at speed V, eqs. (24)-(25).

    Parameters
    ----------
    omega : array_like of float
        Angular frequency, rad/s.
    V : float
        Vehicle speed, m/s.
    A : float or {"poor", "good"}
        Track constant, rad·m (see :func:`track_constant`).

    Returns
    -------
    ndarray
        G(ω), m²/(rad/s), two-sided: σ_η² = (1/π) ∫_0^∞ G dω.
    """
    V = _check_speed(V)
    A = track_constant(A)
    omega = np.asarray(omega, dtype=float)
    wc, wr = V * OMEGA_C, V * OMEGA_R
    return A * OMEGA_C**2 * V**3 / ((omega**2 + wc**2) * (omega**2 + wr**2))


def irregularity_variance(A) -> float:
    """Variance of the irregularity, σ_η² = (1/π) ∫_0^∞ G dω (eq. 25), in closed form.

    Parameters
    ----------
    A : float or {"poor", "good"}
        Track constant, rad·m (see :func:`track_constant`).

    Returns
    -------
    float
        ``A Ω_c / (2 Ω_r (Ω_r + Ω_c))``, m², the same at every speed
        (2.5575e-5 m² for the poor track).
    """
    A = track_constant(A)
    return A * OMEGA_C / (2.0 * OMEGA_R * (OMEGA_R + OMEGA_C))


def shaping_gain_poles(V, A) -> tuple[float, tuple[float, float]]:
    """Gain and poles of the shaping filter of G(ω), eq. (25).

    Unit-intensity white noise through ``H(s) = g / ((s - p1)(s - p2))`` has
    the density ``|H(jω)|² = G(ω)``.

    Parameters
    ----------
    V : float
        Vehicle speed, m/s.
    A : float or {"poor", "good"}
        Track constant, rad·m (see :func:`track_constant`).

    Returns
    -------
    g : float
        ``sqrt(A Ω_c² V³)``, m/s^(3/2).
    (p1, p2) : tuple of float
        ``(-V Ω_c, -V Ω_r)``, rad/s.
    """
    V = _check_speed(V)
    A = track_constant(A)
    return math.sqrt(A * OMEGA_C**2 * V**3), (-V * OMEGA_C, -V * OMEGA_R)


def shaping_abcd(V, A) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """State-space shaping filter of the irregularity, eq. (25).

    States and outputs are ``[eta, eta_dot]``; the input is unit-intensity
    white noise ``w``:

        eta'' = (p1 + p2) eta' - p1 p2 eta + g w.

    The filter has relative degree 2, so neither output has feedthrough.

    Parameters
    ----------
    V : float
        Vehicle speed, m/s.
    A : float or {"poor", "good"}
        Track constant, rad·m (see :func:`track_constant`).

    Returns
    -------
    A : ndarray, shape (2, 2)
    B : ndarray, shape (2, 1)
    C : ndarray, shape (2, 2), the identity
    D : ndarray, shape (2, 1), zero
    """
    g, (p1, p2) = shaping_gain_poles(V, A)
    Am = np.array([[0.0, 1.0], [-p1 * p2, p1 + p2]])
    B = np.array([[0.0], [g]])
    C = np.eye(2)
    D = np.zeros((2, 1))
    return Am, B, C, D


def shaping_filter(V, A) -> ct.StateSpace:
    """The shaping filter of :func:`shaping_abcd` as a named python-control system.

    Parameters
    ----------
    V : float
        Vehicle speed, m/s.
    A : float or {"poor", "good"}
        Track constant, rad·m (see :func:`track_constant`).

    Returns
    -------
    control.StateSpace
        Input ``w``; outputs and states ``eta``, ``eta_dot``.
    """
    import control as ct

    Am, B, C, D = shaping_abcd(V, A)
    return ct.ss(
        Am, B, C, D,
        inputs=["w"], outputs=["eta", "eta_dot"], states=["eta", "eta_dot"],
    )  # fmt: skip
