"""The named track spectra: the ORE B176 form of eq. (23) and the FRA classes.

Each is a :class:`TrackSpectrum`; :func:`track_spectrum` resolves a name, an A or a spectrum.
"""

from __future__ import annotations

import math
import types
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from railss.errors import InputError

from .spectra import (
    MIN_TRACK_A,
    OMEGA_C,
    OMEGA_R,
    TRACK_QUALITY,
    _check_speed,
    _is_real_number,
    track_constant,
)

__all__ = ["TRACK_ALIASES", "TRACK_SPECTRA", "TrackSpectrum", "ore_b176", "track_spectrum"]


# ------------------------------------------------------------- named spectra
FRA_OMEGA_C = 0.8245  # rad/m, FRA vertical profile, all classes
FRA_K = 0.25  # FRA safety factor k, between 0.25 and 1.0; 0.25 as usually tabulated
# FRA A_v of classes 1-6 (class 6 the best track), Hamid & Yang (1981): 1.2107, 1.0181,
# 0.6816, 0.5376, 0.2095, 0.0339 cm²·rad/m, here in m²·rad/m
FRA_A_V = (1.2107e-4, 1.0181e-4, 0.6816e-4, 0.5376e-4, 0.2095e-4, 0.0339e-4)
FRA_BAND = (2 * math.pi / 300.0, 2 * math.pi / 1.5)  # rad/m: wavelengths 300 to 1.5 m
_GERMAN = "ORE B176 form of eq. (23): German high-speed spectrum, {} irregularity (Zhai 2020)"
_FRA = "FRA track class {}, vertical profile (Hamid & Yang 1981; Garg & Dukkipati 1984)"
# The one table of standard spectra: name -> (family, SI parameters, source; docs/tracks.rst)
_TABLE: dict[str, tuple[str, dict[str, float], str]] = {
    "german-low": ("ore-b176", {"A": TRACK_QUALITY["good"]}, _GERMAN.format("low")),
    "german-high": ("ore-b176", {"A": TRACK_QUALITY["poor"]}, _GERMAN.format("high")),
    **{
        f"fra-{cls}": ("fra", {"A_v": A_v, "Omega_c": FRA_OMEGA_C, "k": FRA_K}, _FRA.format(cls))
        for cls, A_v in enumerate(FRA_A_V, start=1)
    },
}


@dataclass(frozen=True, eq=False)
class TrackSpectrum:
    """A spatial density S(Ω) of the vertical irregularity, with its source.

    S is read in the paper's convention, ``σ_η² = (1/π) ∫_0^∞ S dΩ`` (eq. 25).
    With a stable factor, ``S(Ω) = |gain / ∏ (jΩ - p_k)|²``, the covariance
    method is exact; without one use the integral method over `band`.

    Parameters
    ----------
    name, source : str
        Registry name (``"german-high"``, ``"fra-4"``, ``"fitted"``, ...), and
        where the formula and the numbers come from.
    family : {"ore-b176", "fra"}
        ``"ore-b176"``: eq. (23); ``"fra"``: ``k A_v Ω_c² / (Ω² (Ω² + Ω_c²))``.
    parameters : Mapping of str to float
        ``A``, ``Omega_c``, ``Omega_r`` or ``A_v``, ``Omega_c``, ``k``; SI units.
    rational : bool
        S is a rational function of Ω (true for both families).
    gain, poles : float and tuple of float, or None
        The stable factor at unit speed, ``sqrt(A) Ω_c`` and ``(-Ω_c, -Ω_r)``;
        None for FRA (a pole at Ω = 0, an infinite variance).
    band : tuple of float, or None
        Wave numbers (Ω_min, Ω_max), rad/m, of the integral method; None: all.
    """

    name: str
    family: str
    parameters: Mapping[str, float]
    source: str
    rational: bool = True
    gain: float | None = None
    poles: tuple[float, ...] | None = None
    band: tuple[float, float] | None = None

    @property
    def method(self) -> str:
        """``"covariance"`` (exact) with a stable spectral factor, else ``"integral"``."""
        return "integral" if self.poles is None else "covariance"

    def psd(self, Omega) -> np.ndarray:
        """The spatial density S(Ω), m²/(rad/m), in the paper's convention (eq. 23).

        Parameters
        ----------
        Omega : array_like of float
            Wave number, rad/m (Ω = 0 gives inf for FRA spectra).

        Returns
        -------
        ndarray
            S(Ω).
        """
        p, O2, Oc = self.parameters, np.asarray(Omega, dtype=float) ** 2, self.parameters["Omega_c"]
        if self.family == "ore-b176":
            return p["A"] * Oc**2 / ((O2 + p["Omega_r"] ** 2) * (O2 + Oc**2))
        with np.errstate(divide="ignore"):
            return p["k"] * p["A_v"] * Oc**2 / (O2 * (O2 + Oc**2))

    def gain_poles(self, V) -> tuple[float, tuple[float, float]]:
        """The shaping filter's gain and poles at speed V (eq. 25).

        Those of :func:`~railss.track.spectra.shaping_gain_poles` with this
        spectrum's A, Ω_c, Ω_r.

        Parameters
        ----------
        V : float
            Vehicle speed, m/s.

        Returns
        -------
        g : float
            ``sqrt(A Ω_c² V³)``; an InputError named ``"track"`` without a factor.
        (p1, p2) : tuple of float
            ``(-V Ω_c, -V Ω_r)``, rad/s.
        """
        V = _check_speed(V)
        if self.poles is None:
            raise InputError("track", self.name, "has no stable spectral factor: use integrals")
        p = self.parameters
        return math.sqrt(p["A"] * p["Omega_c"] ** 2 * V**3), (-V * p["Omega_c"], -V * p["Omega_r"])

    def variance(self) -> float:
        """Variance (1/π) ∫_0^∞ S dΩ, m² (eq. 25): inf for FRA (1/Ω² at Ω → 0).

        Returns
        -------
        float
            ``A Ω_c / (2 Ω_r (Ω_r + Ω_c))`` for eq. (23).
        """
        if self.family == "fra":
            return math.inf
        A, Oc, Or = self.parameters.values()  # in the order of ore_b176
        return A * Oc / (2.0 * Or * (Or + Oc))

    def to_dict(self) -> dict[str, object]:
        """JSON-ready description: name, family, parameters, source, method, factor.

        Returns
        -------
        dict
            Plain numbers, strings and lists (None where not defined).
        """
        keys = ("name", "family", "source", "rational", "method", "gain", "poles", "band")
        out = {k: getattr(self, k) for k in keys} | {"parameters": dict(self.parameters)}
        return {k: list(v) if isinstance(v, tuple) else v for k, v in out.items()}


def ore_b176(
    A: float, Omega_c: float = OMEGA_C, Omega_r: float = OMEGA_R, *, name: str = "ore-b176",
    source: str = "eq. (23) with the given parameters",
) -> TrackSpectrum:  # fmt: skip
    """A spectrum of the eq. (23) form with any A, Ω_c, Ω_r (e.g. a fitted one).

    Parameters
    ----------
    A, Omega_c, Omega_r : float
        Track constant, rad·m (at least :data:`railss.track.spectra.MIN_TRACK_A`),
        corner wave numbers, rad/m: finite and > 0.
    name, source : str
        Its name, and where it comes from.

    Returns
    -------
    TrackSpectrum
        With the stable factor ``sqrt(A) Ω_c / ((s + Ω_c)(s + Ω_r))``.
    """
    p = {"A": A, "Omega_c": Omega_c, "Omega_r": Omega_r}
    for key, value in p.items():
        if not _is_real_number(value) or not (math.isfinite(value) and value > 0):
            raise InputError(key, value, "must be a finite number > 0")
    if A < MIN_TRACK_A:  # the variances are proportional to A
        raise InputError("A", A, f"must be at least {MIN_TRACK_A:g} rad·m")
    p = types.MappingProxyType({k: float(v) for k, v in p.items()})
    factor = math.sqrt(p["A"] * p["Omega_c"] ** 2), (-p["Omega_c"], -p["Omega_r"])  # eq. (25), V=1
    return TrackSpectrum(name, "ore-b176", p, source, True, *factor)


# fra: the factor sqrt(k A_v) Ω_c / (s (s + Ω_c)) has a pole at s = 0: no factor
TRACK_SPECTRA: Mapping[str, TrackSpectrum] = types.MappingProxyType({
    name: ore_b176(p["A"], name=name, source=src) if family == "ore-b176"
    else TrackSpectrum(name, family, types.MappingProxyType(p), src, band=FRA_BAND)
    for name, (family, p, src) in _TABLE.items()
})  # fmt: skip
"""The standard spectra by name (read only)."""

TRACK_ALIASES = types.MappingProxyType({"poor": "german-high", "good": "german-low"})
"""The paper's two tracks (section 3.1) as names of :data:`TRACK_SPECTRA`."""


def track_spectrum(track: str | float | TrackSpectrum = "poor") -> TrackSpectrum:
    """The named standard spectrum, an alias, a number A of eq. (23), or a spectrum.

    Parameters
    ----------
    track : str, float or TrackSpectrum
        A name of :data:`TRACK_SPECTRA` or :data:`TRACK_ALIASES`, the A of
        eq. (23) in rad·m (with the paper's Ω_c, Ω_r), or a spectrum (returned).

    Returns
    -------
    TrackSpectrum
        An InputError named ``"track"`` (``"track_A"`` for a bad number) if none.
    """
    if isinstance(track, TrackSpectrum):
        return track
    if isinstance(track, str):
        if (key := TRACK_ALIASES.get(track, track)) in TRACK_SPECTRA:
            return TRACK_SPECTRA[key]
        names = ", ".join([*TRACK_ALIASES, *TRACK_SPECTRA])
        raise InputError("track", track, f"must be one of {names} or a number A > 0")
    A = track_constant(track)
    return ore_b176(A, name=f"A={A:g}", source="eq. (23), Dumitriu section 3.1, with this A")
