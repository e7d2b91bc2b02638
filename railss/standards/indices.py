r"""Comfort indices from the r.m.s. σ of a weighted acceleration: one registry.

Every index railss reports is a function of the r.m.s. value σ (m/s²) of the
vertical acceleration through one weighting of :mod:`railss.standards.weighting`; the
covariance machinery (:func:`railss.ride.comfort_index.carbody_covariance` with
``standard=`` the index's weighting) gives σ exactly.

============  ===========  ==============================  ==========  ==================
name          weighting    value                           unit        source
============  ===========  ==============================  ==========  ==================
nmv           en12299      N_MV = 6 Φ⁻¹(0.95) σ            (none)      EN 12299, eq. (29)
sperling      sperling     Wz = (2·10⁴ σ²)^0.15            (none)      Sperling, DB B_z
iso2631-1     iso2631-1    a_w = σ                         m/s²        ISO 2631-1, Wk
iso2631-4     iso2631-4    a_w = σ                         m/s²        ISO 2631-4, Wb
vdv           iso2631-1    VDV = (3T)^(1/4) σ              m/s^1.75    ISO 2631-1, Wk
============  ===========  ==============================  ==========  ==================

Sperling's Wz
    In its original form Wz = 0.896 (b³/f)^(1/10) for a sinusoid of
    frequency f and peak acceleration b in cm/s²; with the weighting B_z
    folded in, a band-limited random signal gives ``Wz = (2·10⁴ a_B²)^0.15
    ≈ 4.42 a_B^0.3``, a_B the r.m.s. B_z-weighted acceleration in m/s²
    over all frequencies (the factor 2·10⁴ carries the cm/s² and the
    peak-value convention).  This r.m.s. form is a *2nd power, 6.67th root*
    sum: over bands i with r.m.s. values σ_i, ``Wz = (2·10⁴ Σ σ_i²)^0.15``.
    The *3rd power, 10th root* band sum of the post-processing tools,
    ``Wz = (Σ Wz_i^10)^(1/10) = (Σ (2·10⁴ σ_i²)^1.5)^(1/10)``, agrees with it
    for one band only: since ``Σ σ_i³ < (Σ σ_i²)^(3/2)`` it is always lower,
    and for a continuous spectrum it falls as the bands get narrower (it
    tends to 0), so it depends on the analysis resolution.  railss uses the
    r.m.s. form, which is exact from σ.  An optional frequency band (GB/T
    5599 evaluates 0.5-40 Hz) is
    :func:`railss.covariance.band.band_covariance`.

Vibration dose value
    For a stationary Gaussian weighted acceleration of r.m.s. σ,
    ``E[a⁴] = 3 σ⁴``, so the expected fourth-power dose over T seconds is
    ``E[∫ a⁴ dt] = 3 T σ⁴``: VDV = (3T)^(1/4) σ, the fourth root of the
    expected dose (the mean of the fourth root is lower by a relative
    O(τ/T), τ the correlation time; negligible over a run of minutes).
    railss takes the Wk of
    ISO 2631-1 (the standard that defines VDV), so it shares σ with the
    ``iso2631-1`` index.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..realvalue import as_real

__all__ = [
    "GBT5599_BAND",
    "INDICES",
    "PHI_95",
    "ComfortIndex",
    "check_index",
    "check_indices",
    "index_values",
    "row_value",
    "sperling_wz",
    "vdv",
]

PHI_95 = 1.6448536269514722
"""Φ⁻¹(0.95) = 1.644853626951472714..., the standard normal 95 % quantile (eq. 29).

The double nearest to it, written out so that the command line does not import
scipy.special (a test checks it against ``scipy.special.ndtri(0.95)``).
"""

GBT5599_BAND = (0.5, 40.0)
"""Frequency band of GB/T 5599 for Sperling's index, Hz."""


def sperling_wz(sigma):
    """Sperling's index ``Wz = (2·10⁴ σ²)^0.15`` from the B_z-weighted r.m.s. σ.

    Parameters
    ----------
    sigma : array_like of float
        r.m.s. of the B_z-weighted vertical acceleration, m/s².

    Returns
    -------
    ndarray of float
        Wz, dimensionless (the module docstring gives the convention).
    """
    return (2.0e4 * np.asarray(sigma, dtype=float) ** 2) ** 0.15


def vdv(sigma, duration):
    """Expected vibration dose value ``(3T)^(1/4) σ`` of a Gaussian response.

    Parameters
    ----------
    sigma : array_like of float
        r.m.s. of the weighted acceleration (Wk of ISO 2631-1), m/s².
    duration : float
        Length T of the run, s, ``0 < T <= DURATION_MAX`` (1e9 s: every
        accepted T gives a finite VDV).

    Returns
    -------
    ndarray of float
        VDV, m/s^1.75.

    Raises
    ------
    InputError
        If `duration` is not a number in ``(0, DURATION_MAX]``.
    """
    T = _check_duration(duration)
    return (3.0 * T) ** 0.25 * np.asarray(sigma, dtype=float)


DURATION_MAX = 1e9
"""Longest run length T accepted for the VDV, s (about 32 years; ISO 2631-1 doses are of a day)."""


def _check_duration(duration: object) -> float:
    ok = isinstance(duration, int | float | np.integer | np.floating) and not isinstance(
        duration, bool
    )
    if not ok or not (math.isfinite(as_real(duration)) and 0 < duration <= DURATION_MAX):
        raise InputError(
            "duration", duration, f"must be a number of seconds, 0 < T <= {DURATION_MAX:g}"
        )
    return float(duration)


def _nmv(sigma):
    return 6.0 * PHI_95 * np.asarray(sigma, dtype=float)


def _rms(sigma):
    return np.asarray(sigma, dtype=float)


@dataclass(frozen=True)
class ComfortIndex:
    """One comfort index: a weighting and a formula in its r.m.s. σ.

    Parameters
    ----------
    name : str
        Registry key (``nmv``, ``sperling``, ...).
    column : str
        Column name of the index in tables (``N_MV``, ``Wz``, ...).
    weighting : str
        Name of its weighting in :mod:`railss.standards.weighting`.
    formula : str
        The value in terms of σ (and T), as text.
    unit : str
        Unit of the value (empty when dimensionless).
    source : str
        Standard or reference that defines it.
    needs_duration : bool
        Whether the value depends on the run length T.
    """

    name: str
    column: str
    weighting: str
    formula: str
    unit: str
    source: str
    needs_duration: bool = False

    def value(self, sigma, duration=None):
        """The index from the weighted r.m.s. σ.

        Parameters
        ----------
        sigma : array_like of float
            r.m.s. of the acceleration weighted with :attr:`weighting`, m/s².
        duration : float, optional
            Run length T, s; required when :attr:`needs_duration`.

        Returns
        -------
        ndarray of float
            The index, same shape as `sigma`.
        """
        if self.needs_duration:
            if duration is None:
                raise InputError("duration", None, f"is required by the index {self.name!r}")
            return vdv(sigma, duration)
        return _FORMULAS[self.name](sigma)


_FORMULAS = {"nmv": _nmv, "sperling": sperling_wz, "iso2631-1": _rms, "iso2631-4": _rms}

INDICES = {
    "nmv": ComfortIndex(
        "nmv", "N_MV", "en12299", "6 Φ⁻¹(0.95) σ", "", "EN 12299 (Gaussian form), eq. (29)"
    ),
    "sperling": ComfortIndex(
        "sperling", "Wz", "sperling", "(2·10⁴ σ²)^0.15", "", "Sperling, DB weighting B_z"
    ),
    "iso2631-1": ComfortIndex(
        "iso2631-1", "a_w_iso2631_1", "iso2631-1", "σ", "m/s²", "ISO 2631-1:1997, Wk"
    ),
    "iso2631-4": ComfortIndex(
        "iso2631-4", "a_w_iso2631_4", "iso2631-4", "σ", "m/s²", "ISO 2631-4:2001, Wb"
    ),
    "vdv": ComfortIndex(
        "vdv", "VDV", "iso2631-1", "(3T)^(1/4) σ", "m/s^1.75", "ISO 2631-1:1997, Wk", True
    ),
}
"""The comfort indices by name, in the order railss reports them."""


def check_index(name: object) -> str:
    """Validate the name of a comfort index.

    Parameters
    ----------
    name : str
        One of the keys of :data:`INDICES` (case-insensitive).

    Returns
    -------
    str
        The name in lower case.

    Raises
    ------
    InputError
        If `name` is not one of the keys of :data:`INDICES`.
    """
    key = name.strip().lower() if isinstance(name, str) else None
    if key not in INDICES:
        raise InputError("index", name, f"must be one of {', '.join(INDICES)}")
    return key


def check_indices(names: str | Iterable[str]) -> tuple[str, ...]:
    """Validate one index, a comma-separated list or a sequence of indices.

    Parameters
    ----------
    names : str or iterable of str
        For instance ``"nmv,sperling"`` or ``["nmv", "iso2631-1"]``.

    Returns
    -------
    tuple of str
        The names, checked with :func:`check_index`, duplicates removed, in
        the given order.

    Raises
    ------
    InputError
        If a name is unknown or none is given.
    """
    if isinstance(names, str):
        items = names.split(",")
    elif isinstance(names, Iterable) and not isinstance(names, Mapping | bytes | np.ndarray):
        items = list(names)
    elif isinstance(names, np.ndarray) and names.ndim == 1:
        items = names.tolist()
    else:
        rule = f"must be an index name or a list of them: {', '.join(INDICES)}"
        raise InputError("index", names, rule)
    out = tuple(dict.fromkeys(check_index(n) for n in items))
    if not out:
        raise InputError("index", names, "must name at least one index")
    return out


def row_value(N_MV: float, indices: Mapping[str, float], index: str) -> float:
    """The value of one comfort index in a result row (``ComfortRow``, ``StudyRow``).

    Parameters
    ----------
    N_MV : float
        The row's N_MV (eq. 29).
    indices : Mapping of str to float
        The row's other indices, by name.
    index : str
        ``nmv`` or a name in ``indices``.

    Returns
    -------
    float
        The index value (its unit is ``INDICES[index].unit``).

    Raises
    ------
    InputError
        The index was not computed for the row.
    """
    if index == "nmv":
        return N_MV
    if index not in indices:
        have = ", ".join(["nmv", *indices])
        raise InputError("index", index, f"was not computed (this row has {have})")
    return indices[index]


def index_values(name: str, sigma, duration=None):
    """Value of the comfort index `name` from its weighted r.m.s. σ.

    Parameters
    ----------
    name : str
        One of the keys of :data:`INDICES`.
    sigma : array_like of float
        r.m.s. of the acceleration weighted with the index's weighting
        (``INDICES[name].weighting``), m/s².
    duration : float, optional
        Run length T, s; required by ``vdv``, ignored by the others.

    Returns
    -------
    ndarray of float
        The index, same shape as `sigma`.
    """
    return INDICES[check_index(name)].value(sigma, duration)
