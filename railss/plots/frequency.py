"""Figures of frequency responses, weighted spectra, cumulative variance and band shares."""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..ride.bands import resonant_frequencies
from .style import MODEL_COLOUR, new_axes, point_colour

__all__ = [
    "bands_figure",
    "bode_figure",
    "plot_band_shares",
    "plot_bode",
    "plot_cumulative",
    "plot_psd",
    "plot_track_spectrum",
    "plot_weighting",
]


def _label_of(signal: str) -> str:
    return signal.removeprefix("acc_")


def unwrapped_phase_deg(h: np.ndarray) -> np.ndarray:
    """The phase of a response along its frequency grid, unwrapped, in degrees.

    The ±180° jumps of :func:`numpy.angle` are removed (:func:`numpy.unwrap`),
    so that the axles' delays show as a steady fall instead of a comb of
    wraps.  Unique while the phase moves less than 180° between neighbouring
    grid points.

    Parameters
    ----------
    h : ndarray of complex
        The response on an increasing frequency grid.

    Returns
    -------
    ndarray
    """
    return np.degrees(np.unwrap(np.angle(h)))


def _phase_ticks(ax) -> None:
    """Ticks at a multiple of 90° that gives about six of them."""
    from matplotlib.ticker import MultipleLocator

    lo, hi = ax.get_ylim()
    step = 90.0
    while (hi - lo) / step > 8:
        step *= 2
    ax.yaxis.set_major_locator(MultipleLocator(step))


def plot_bode(responses, ax=None, *, labels=None, styles=None, natural_hz=(), legend=True):
    """Magnitude and unwrapped phase against frequency (Hz), one column per output.

    Parameters
    ----------
    responses : FrequencyResponseData or sequence of them
        Single-input responses with the same outputs (``acc_<point>``).
    ax : ndarray of Axes, shape (2, noutputs), optional
        Magnitude (top) and phase panels; a new figure by default.
    labels : sequence of str, optional
        Legend entry of each response.
    styles : sequence of dict, optional
        Keyword arguments of ``Axes.plot`` for each response.
    natural_hz : sequence of float
        Natural frequencies marked with faint vertical lines.
    legend : bool
        Draw a legend in the last magnitude panel.

    Returns
    -------
    ndarray of Axes, shape (2, noutputs)
    """
    responses = [responses] if hasattr(responses, "frdata") else list(responses)
    outputs = responses[0].output_labels
    for r in responses:
        if r.ninputs != 1 or r.output_labels != outputs:
            raise InputError("responses", r.name, "must be single-input with the same outputs")
    labels = [r.name for r in responses] if labels is None else list(labels)
    styles = [{} for _ in responses] if styles is None else list(styles)
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(
            2, len(outputs), figsize=(4.3 * len(outputs) + 0.6, 5.6), sharex=True,
            squeeze=False, constrained_layout=True,
            gridspec_kw={"height_ratios": [1.6, 1.0]},
        )  # fmt: skip
    ax = np.asarray(ax, dtype=object).reshape(2, len(outputs))
    for j, out in enumerate(outputs):
        mag_ax, ph_ax = ax[0, j], ax[1, j]
        for r, lab, st in zip(responses, labels, styles, strict=True):
            f = r.omega / (2 * np.pi)
            h = r.frdata[j, 0]
            mag_ax.loglog(f, np.abs(h), label=lab, **st)
            ph_ax.semilogx(f, unwrapped_phase_deg(h), **st)
        for fn in natural_hz:
            for a in (mag_ax, ph_ax):
                a.axvline(fn, color="0.8", lw=0.7, zorder=0)
        mag_ax.set_title(_label_of(out), fontsize=10)
        mag_ax.grid(True, which="both", alpha=0.3)
        ph_ax.grid(True, which="both", alpha=0.3)
        _phase_ticks(ph_ax)
        ph_ax.set_xlabel("frequency f [Hz]")
    ax[0, 0].set_ylabel("|acceleration / irregularity| [(m/s²)/m]")
    ax[1, 0].set_ylabel("phase, unwrapped [deg]")
    if legend:
        ax[0, -1].legend(fontsize=8, loc="lower right")
    return ax


def bode_figure(responses, speed_kmh: float, *, axle_alone=None, modes=None):
    """Bode figure of the carbody acceleration at the points, with the wheelbase filtering.

    Solid lines: the responses to the irregularity with the four axles' delays
    (:func:`railss.ride.frequency.acceleration_response`, eqs. 29-31), one per
    model.  Dashed: axle 1 alone, without the filtering
    (:func:`railss.ride.frequency.axle_response`).  Faint vertical lines: the
    resonant natural frequencies (ζ < 1/√2).  Nothing is computed here.

    Parameters
    ----------
    responses : mapping of str to FrequencyResponseData
        Carbody model (``flexible``, ``rigid``) to its response at the
        points; all with the same outputs.
    speed_kmh : float
        Speed of the responses, km/h (for the legend).
    axle_alone : FrequencyResponseData, optional
        The response to axle 1 alone, of the first model, drawn dashed.
    modes : ModalResult, optional
        Modes of the first model, whose resonant frequencies are marked.

    Returns
    -------
    ndarray of Axes, shape (2, npoints)
    """
    models = list(responses)
    curves = [responses[m] for m in models]
    labels = [f"{m}, four axles at {speed_kmh:g} km/h" for m in models]
    styles = [{"color": MODEL_COLOUR.get(m), "lw": 1.4} for m in models]
    if axle_alone is not None:
        curves.append(axle_alone)
        labels.append(f"{models[0]}, axle 1 alone")
        styles.append({"color": "0.35", "lw": 1.0, "ls": "--"})
    natural = () if modes is None else resonant_frequencies(modes)
    ax = plot_bode(curves, labels=labels, styles=styles, natural_hz=natural, legend=False)
    fig = ax[0, 0].figure
    fig.suptitle("Carbody vertical acceleration per unit track irregularity", fontsize=11)
    fig.legend(
        *ax[0, 0].get_legend_handles_labels(), loc="outside lower center",
        ncols=len(curves), fontsize=8, frameon=False,
    )  # fmt: skip
    return ax


def plot_weighting(responses, ax=None):
    """``|Wa·Wb|`` of eqs. (27)-(28) against frequency, one line per standard.

    Parameters
    ----------
    responses : mapping of str to FrequencyResponseData
        Standard (``en12299``, ``iso2631``) to its
        :func:`railss.ride.frequency.weighting_response`; solid, then dashed.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = new_axes(ax, figsize=(6, 4))
    for (standard, r), st in zip(responses.items(), ("-", "--", ":", "-."), strict=False):
        ax.loglog(r.omega / (2 * np.pi), np.abs(r.frdata[0, 0]), st, label=standard.upper())
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("|Wa·Wb| [-]")
    ax.set_title("Comfort weighting (eqs. 27-28)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def plot_track_spectrum(f_hz, G, speed_kmh: float, ax=None, label=None):
    """G(ω) of eq. (25) at a speed, against frequency in Hz.

    Parameters
    ----------
    f_hz : array_like
        Frequencies, Hz.
    G : array_like
        :func:`railss.ride.frequency.track_spectrum` at `f_hz`, m²/(rad/s).
    speed_kmh : float
        Speed of the spectrum, km/h (for the title).
    ax : matplotlib.axes.Axes, optional
    label : str, optional
        Legend entry (a default colour when not given).

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = new_axes(ax, figsize=(6, 4))
    ax.loglog(f_hz, G, color=None if label else "C4", label=label)
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("G(ω) [m²/(rad/s)]")
    ax.set_title(f"Track spectrum at {speed_kmh:g} km/h (eq. 25)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    return ax


def plot_psd(spectrum, ax=None):
    """One-sided weighted acceleration PSD per point.

    Parameters
    ----------
    spectrum : ComfortSpectrum
        From :func:`railss.ride.spectrum.comfort_spectrum`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure by default.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = new_axes(ax, figsize=(6, 4))
    f = spectrum.f_hz
    keep = f > 0
    for i, p in enumerate(spectrum.points):
        ax.loglog(f[keep], spectrum.psd[i, keep], color=point_colour(p, i), label=p)
    ax.set_xlim(0.1, 100.0)
    top = float(np.max(spectrum.psd[:, keep]))
    ax.set_ylim(top * 1e-6, top * 3)
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("weighted PSD [(m/s²)²/Hz]")
    ax.set_title(f"{spectrum.model} carbody, {spectrum.speed_kmh:g} km/h", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return ax


CUMULATIVE_XLIM = (0.1, 100.0)
"""Frequency range of :func:`plot_cumulative`, Hz."""

LABEL_STRIP_TOP = 1.36
"""Top of the y axis of :func:`plot_cumulative` with bands: the band labels sit
in the strip above 1 (the cumulative shares never exceed 1), clear of the curves."""


def _spread(u: list[float], gap: float, lo: float, hi: float) -> list[float]:
    """Positions ``u`` (increasing) moved apart to at least ``gap``, within [lo, hi]."""
    out = [min(max(v, lo), hi) for v in u]
    for k in range(1, len(out)):  # push right
        out[k] = max(out[k], out[k - 1] + gap)
    if out and out[-1] > hi:  # then back from the right end
        out[-1] = hi
        for k in range(len(out) - 2, -1, -1):
            out[k] = min(out[k], out[k + 1] - gap)
    return out


def _shade_bands(ax, bands, xlim=CUMULATIVE_XLIM, fontsize: float = 7.0):
    """Shade every other band and label each one in the strip above the curves."""
    log_lo, log_hi = math.log10(xlim[0]), math.log10(xlim[1])
    centres = []
    for k, b in enumerate(bands):
        hi = b.f_high if math.isfinite(b.f_high) else 1e4
        if k % 2:
            ax.axvspan(max(b.f_low, 1e-3), hi, color="0.93", zorder=0)
        lo = max(b.f_low, 0.5 * b.frequencies_hz[0])
        centre = math.sqrt(lo * min(hi, 2 * b.frequencies_hz[-1]))
        centres.append((math.log10(centre) - log_lo) / (log_hi - log_lo))
    # neighbouring labels at least 1.6 line heights apart (x in axes fraction)
    width_in = max(ax.get_position().width * ax.figure.get_figwidth(), 1.0)
    gap = 1.6 * fontsize / 72.0 / width_in
    for b, u in zip(bands, _spread(centres, gap, 0.5 * gap, 1 - 0.5 * gap), strict=True):
        ax.annotate(
            b.label, (u, 1 - 0.012 * LABEL_STRIP_TOP), xycoords="axes fraction", ha="center",
            va="top", rotation=90, fontsize=fontsize, color="0.35",
        )  # fmt: skip


def plot_cumulative(spectrum, ax=None, *, bands=()):
    """Cumulative share of the weighted variance against frequency, per point.

    Parameters
    ----------
    spectrum : ComfortSpectrum
        From :func:`railss.ride.spectrum.comfort_spectrum`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure by default.
    bands : sequence of Band
        Shaded alternately and labelled, in a strip above the curves
        (y from 1 to :data:`LABEL_STRIP_TOP`), when given.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = new_axes(ax, figsize=(6, 4))
    f = spectrum.f_hz
    keep = f > 0
    for i, p in enumerate(spectrum.points):
        ax.semilogx(
            f[keep], spectrum.share[i, keep], color=point_colour(p, i),
            label=f"{p} (N_MV = {spectrum.N_MV[i]:.3f})",
        )  # fmt: skip
    ax.set_xlim(*CUMULATIVE_XLIM)
    if len(bands):
        _shade_bands(ax, bands)
        ax.set_ylim(0, LABEL_STRIP_TOP)
        ax.set_yticks(np.linspace(0.0, 1.0, 6))
        ax.axhline(1.0, color="0.6", lw=0.6, zorder=1)
    else:
        ax.set_ylim(0, 1.0)
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("cumulative share of σ²(a_w) [-]")
    ax.set_title(f"Cumulative variance, {spectrum.model} carbody", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="center left")
    return ax


def plot_band_shares(breakdown, ax=None):
    """Grouped bars: the share of each band in the variance at each point.

    Parameters
    ----------
    breakdown : BandBreakdown
        From :func:`railss.ride.bands.band_breakdown`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure by default.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = new_axes(ax, figsize=(7, 4))
    bands, shares, points = breakdown.bands, breakdown.shares, breakdown.points
    n = len(points)
    width = 0.8 / n
    pos = np.arange(len(bands))
    for i, p in enumerate(points):
        ax.bar(
            pos + (i - (n - 1) / 2) * width, 100 * shares[:, i], width,
            color=point_colour(p, i), label=p,
        )  # fmt: skip
    names = [
        b.label.replace(" + ", " +\n").replace(" ", "\n", 1)
        + "\n"
        + "/".join(f"{f:.2f}" for f in sorted(set(np.round(b.frequencies_hz, 2))))
        + " Hz"
        for b in bands
    ]
    ax.set_xticks(pos, names, fontsize=7.5)
    ax.set_ylabel("share of σ²(a_w) [%]")
    ax.set_ylim(0, 100)
    ax.set_title(
        f"Variance by band, {breakdown.spectrum.model} carbody, "
        f"{breakdown.spectrum.speed_kmh:g} km/h",
        fontsize=10,
    )
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def bands_figure(breakdown):
    """PSD, cumulative variance with the bands, and the band shares side by side.

    Parameters
    ----------
    breakdown : BandBreakdown
        From :func:`railss.ride.bands.band_breakdown`.

    Returns
    -------
    ndarray of Axes, shape (3,)
    """
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(1, 3, figsize=(16, 4.6), constrained_layout=True)
    plot_psd(breakdown.spectrum, ax=ax[0])
    plot_cumulative(breakdown.spectrum, ax=ax[1], bands=breakdown.bands)
    plot_band_shares(breakdown, ax=ax[2])
    return ax
