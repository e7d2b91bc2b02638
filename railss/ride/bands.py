r"""The band breakdown: the comfort-index variance in bands around the natural frequencies.

:func:`band_breakdown` splits the variance into bands around the natural
frequencies.  The bands partition ``[0, ∞)``:

* they are centred on the *resonant* modes, those with damping ratio
  ``ζ < 1/√2`` (a mode damped more heavily has no resonance peak; in Table 1
  these are the bogie longitudinal modes, ζ ≈ 0.76);
* modes whose frequencies lie within 5 % of each other (the symmetric and
  antisymmetric bogie modes) share one band;
* the boundary between two adjacent bands is the geometric mean of the
  highest natural frequency below it and the lowest above it; the first band
  starts at 0 and the last ends at ∞.

The band shares of a point therefore sum to 1.  ``index=`` cuts the variance
through the weighting of any comfort index of :data:`railss.standards.indices.INDICES`
(Sperling's B_z for Wz, Wk for the ISO 2631-1 a_w), so the bands show where
each index comes from.  A band's share is the variance
of the weighted acceleration in that frequency range, whatever motion
produces it: it tells where in frequency comfort is lost, which is where each
mode resonates.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..model.eom import check_model
from ..model.modal import ModalResult, modal_analysis
from ..standards.indices import INDICES, check_index
from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle
from .spectrum import ComfortSpectrum, _pandas, comfort_spectrum

__all__ = [
    "MERGE",
    "ZETA_RESONANT",
    "Band",
    "BandBreakdown",
    "band_breakdown",
    "mode_bands",
    "resonant_frequencies",
]

ZETA_RESONANT = 1.0 / math.sqrt(2.0)
"""Modes damped less than this have a resonance peak and get a band."""

MERGE = 0.05
"""Modes within this relative distance in frequency share one band."""


@dataclass(frozen=True)
class Band:
    """A frequency band around the natural frequency of one or more modes.

    Parameters
    ----------
    label : str
        The modes' label (``"carbody bounce"``, ``"bogie bounce"``, ...).
    frequencies_hz : tuple of float
        Natural frequencies of the modes in the band, Hz.
    damping_ratios : tuple of float
    f_low, f_high : float
        Band limits, Hz (``f_low = 0`` for the first band, ``f_high = inf``
        for the last).
    """

    label: str
    frequencies_hz: tuple[float, ...]
    damping_ratios: tuple[float, ...]
    f_low: float
    f_high: float

    def to_dict(self) -> dict[str, object]:
        """JSON-ready dict (``f_high`` of the last band is ``None``).

        Returns
        -------
        dict
        """
        return {
            "label": self.label,
            "frequencies_hz": list(self.frequencies_hz),
            "damping_ratios": list(self.damping_ratios),
            "f_low": self.f_low,
            "f_high": None if math.isinf(self.f_high) else self.f_high,
        }


def resonant_frequencies(modes: ModalResult, *, zeta_max: float = ZETA_RESONANT) -> list[float]:
    """Natural frequencies of the modes damped less than `zeta_max` (those with a peak), Hz.

    Parameters
    ----------
    modes : ModalResult
    zeta_max : float
        Damping-ratio limit (1/√2: a mode damped more has no resonance peak).

    Returns
    -------
    list of float
    """
    return [m.frequency_hz for m in modes.modes if m.damping_ratio < zeta_max]


def mode_bands(
    modes: ModalResult, *, zeta_max: float = ZETA_RESONANT, merge: float = MERGE
) -> tuple[Band, ...]:
    """Bands that partition [0, ∞) around the resonant natural frequencies.

    Modes with ``ζ < zeta_max`` are kept; neighbours closer than ``merge``
    (relative to the lower frequency) share a band; a boundary is the
    geometric mean of the natural frequencies on either side of it.

    Parameters
    ----------
    modes : ModalResult
    zeta_max : float
    merge : float

    Returns
    -------
    tuple of Band
        Sorted by frequency; contiguous, from 0 to ∞.
    """
    keep = [m for m in modes.modes if m.damping_ratio < zeta_max]
    if not keep:
        raise InputError("zeta_max", zeta_max, "leaves no mode to centre a band on")
    groups: list[list] = [[keep[0]]]
    for m in keep[1:]:
        if m.frequency_hz <= groups[-1][-1].frequency_hz * (1 + merge):
            groups[-1].append(m)
        else:
            groups.append([m])
    bounds = [0.0]
    for a, b in itertools.pairwise(groups):
        bounds.append(math.sqrt(a[-1].frequency_hz * b[0].frequency_hz))
    bounds.append(math.inf)
    bands = []
    for i, g in enumerate(groups):
        labels = list(dict.fromkeys(m.label for m in g))
        bands.append(
            Band(
                " + ".join(labels),
                tuple(m.frequency_hz for m in g),
                tuple(m.damping_ratio for m in g),
                bounds[i],
                bounds[i + 1],
            )
        )
    return tuple(bands)


@dataclass(frozen=True, eq=False)
class BandBreakdown:
    """Weighted-acceleration variance in bands around the natural frequencies.

    Parameters
    ----------
    spectrum : ComfortSpectrum
        The spectrum the bands were cut from.
    bands : tuple of Band
    variance : ndarray, shape (nbands, npts)
        Variance in each band at each point, (m/s²)².
    index : str
        The comfort index whose weighting the variance is of
        (:data:`railss.standards.indices.INDICES`; ``nmv`` by default).
    """

    spectrum: ComfortSpectrum
    bands: tuple[Band, ...]
    variance: np.ndarray
    index: str = "nmv"

    @property
    def value(self) -> np.ndarray:
        """The comfort index at each point from the total variance (the r.m.s. a_w for ``vdv``).

        Returns
        -------
        ndarray, shape (npts,)
            N_MV, Wz or a_w (m/s²) of :attr:`index`.
        """
        if self.index == "nmv":
            return self.spectrum.N_MV
        if self.index == "vdv":
            return np.sqrt(self.total)
        return INDICES[self.index].value(np.sqrt(self.total))

    @property
    def points(self) -> tuple[str, ...]:
        """Point labels."""
        return self.spectrum.points

    @property
    def total(self) -> np.ndarray:
        """Total variance per point (the sum over the bands), (m/s²)²."""
        return self.spectrum.variance

    @property
    def shares(self) -> np.ndarray:
        """Share of each band in each point's variance, shape (nbands, npts); columns sum to 1."""
        return self.variance / self.total[None, :]

    def dominant(self, point: str) -> tuple[Band, float]:
        """The band with the largest share at a point, and that share.

        Parameters
        ----------
        point : str
            One of :attr:`points`.

        Returns
        -------
        band : Band
        share : float
            Its share of the point's variance, from 0 to 1.
        """
        if point not in self.points:
            raise InputError("point", point, f"must be one of {', '.join(self.points)}")
        i = self.points.index(point)
        k = int(np.argmax(self.shares[:, i]))
        return self.bands[k], float(self.shares[k, i])

    def to_dict(self) -> dict[str, object]:
        """JSON-ready dict: the bands, and per point the variance and shares.

        Returns
        -------
        dict
        """
        s = self.spectrum
        return {
            "speed_kmh": s.speed_kmh,
            "model": s.model,
            **({"index": self.index} if self.index != "nmv" else {}),
            "standard": s.standard,
            "track_A": s.track_A,
            "bands": [b.to_dict() for b in self.bands],
            "points": [
                {
                    "point": p,
                    "x_m": x,
                    "variance": float(self.total[i]),
                    "band_variance": self.variance[:, i].tolist(),
                    "shares": self.shares[:, i].tolist(),
                }
                for i, (p, x) in enumerate(zip(s.points, s.x_m, strict=True))
            ],
        }

    def to_pandas(self):
        """The breakdown as a long :class:`pandas.DataFrame`: one row per band and point.

        Returns
        -------
        pandas.DataFrame
            Columns ``band``, ``f_low``, ``f_high`` (Hz), ``point``, ``x_m``,
            ``variance`` ((m/s²)²) and ``share`` (of the point's variance).
        """
        pd = _pandas()
        s = self.spectrum
        rows = [
            (b.label, b.f_low, b.f_high, p, x, float(self.variance[k, i]),
             float(self.shares[k, i]))
            for k, b in enumerate(self.bands)
            for i, (p, x) in enumerate(zip(s.points, s.x_m, strict=True))
        ]  # fmt: skip
        columns = ["band", "f_low", "f_high", "point", "x_m", "variance", "share"]
        return pd.DataFrame(rows, columns=columns)

    def table(self) -> str:
        """One row per band: range, modes, and the share (%) at each point.

        Returns
        -------
        str
        """
        s = self.spectrum
        head = f"{'band':<30}  {'range [Hz]':>15}  {'modes [Hz]':<16}"
        head += "".join(f"  {p:>9}" for p in s.points)
        lines = [f"{s.model} carbody, {s.speed_kmh:g} km/h: share of the weighted variance", head]
        for b, row in zip(self.bands, self.shares, strict=True):
            rng = f"{b.f_low:.2f}-" + ("inf" if math.isinf(b.f_high) else f"{b.f_high:.2f}")
            modes = ", ".join(f"{f:.2f}" for f in b.frequencies_hz)
            shares = "".join(f"  {100 * v:8.1f}%" for v in row)
            lines.append(f"{b.label:<30}  {rng:>15}  {modes:<16}" + shares)
        name = "a_w (Wk)" if self.index == "vdv" else INDICES[self.index].column
        lines.append(f"{name:<30}  {'':>15}  {'':<16}" + "".join(f"  {v:9.4f}" for v in self.value))
        return "\n".join(lines)

    __str__ = table

    def plot(self, ax=None):
        """Grouped bars of the shares, one group per band.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Axes to draw into; a new figure by default.

        Returns
        -------
        matplotlib.axes.Axes
        """
        from ..plots.frequency import plot_band_shares

        return plot_band_shares(self, ax=ax)


def band_breakdown(
    vehicle: Vehicle | None = None,
    speed_kmh: float = 250.0,
    *,
    model: str = "flexible",
    at=None,
    x=None,
    track="poor",
    standard: str = "en12299",
    zeta_max: float = ZETA_RESONANT,
    merge: float = MERGE,
    modes: ModalResult | None = None,
    index: str = "nmv",
) -> BandBreakdown:
    """Share of the weighted-acceleration variance in bands around each natural frequency.

    The bands are those of :func:`mode_bands` (see the module docstring); the
    variance in each is integrated exactly between its limits from the
    spectrum of :func:`comfort_spectrum`, so the shares of a point sum to 1.

    Parameters
    ----------
    vehicle, speed_kmh, model, at, x, track, standard
        As for :func:`comfort_spectrum`.
    zeta_max, merge
        As for :func:`mode_bands`.
    modes : ModalResult, optional
        The vehicle's modes (computed when not given).
    index : str
        The comfort index (:data:`railss.standards.indices.INDICES`) whose weighting is
        cut into bands: ``nmv`` (default) takes `standard`, as N_MV does in
        :func:`railss.ride.comfort_index.comfort`; any other takes its own
        (``sperling``: B_z, ``iso2631-1`` and ``vdv``: Wk, ``iso2631-4``: ISO
        Wb).  The band variances then add up to that index's a_w².

    Returns
    -------
    BandBreakdown
    """
    vehicle = as_vehicle(vehicle)
    index = check_index(index)
    if index != "nmv":
        standard = INDICES[index].weighting
    modes = modal_analysis(vehicle, check_model(model)) if modes is None else modes
    bands = mode_bands(modes, zeta_max=zeta_max, merge=merge)
    inner = [b.f_high for b in bands[:-1]]
    spec = comfort_spectrum(
        vehicle, speed_kmh, model=model, at=at, x=x, track=track, standard=standard,
        edges_hz=inner,
    )  # fmt: skip
    idx = [0, *(int(np.argmin(np.abs(spec.f_hz - f))) for f in inner)]
    cum = spec.cumulative[:, idx]  # (npts, nbands)
    upper = np.concatenate([cum[:, 1:], spec.variance[:, None]], axis=1)
    return BandBreakdown(spec, bands, (upper - cum).T, index)
