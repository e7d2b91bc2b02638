"""The figures of the railss report, drawn from a computed ReportData."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from ..model.eom import POINT_NAMES
from ..ride.comfort_index import model_error
from .comfort import plot_indices
from .frequency import bands_figure, bode_figure, plot_track_spectrum, plot_weighting
from .modes import plot_mode_shapes
from .studies import QUANTITY_LABEL
from .style import MODEL_STYLE, POINT_COLOUR, new_axes

__all__ = ["plot_model_error", "report_figures"]


def plot_model_error(curve, ax=None):
    """Model error of Fig. 3, ``(N_flexible - N_rigid) / N_flexible`` in %, against speed.

    One line per reference point, in the colours of every railss figure (and
    of Fig. 3 from :func:`railss.studies.figures.figure3`).

    Parameters
    ----------
    curve : ComfortResult
        N_MV of both carbody models at the three reference points.
    ax : matplotlib.axes.Axes, optional

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = new_axes(ax)
    for p in POINT_NAMES:
        v, nf = curve.values("flexible", p)
        _, nr = curve.values("rigid", p)
        ax.plot(
            v, 100 * model_error(nf, nr), MODEL_STYLE["flexible"], color=POINT_COLOUR[p],
            lw=1.8, label=p,
        )  # fmt: skip
    ax.axhline(0.0, color="0.5", lw=0.8)
    ax.set_xlabel("speed V [km/h]")
    ax.set_ylabel(QUANTITY_LABEL["model_error"])
    ax.grid(True, alpha=0.4)
    ax.legend()
    return ax


def report_figures(data) -> Iterator[tuple[str, object]]:
    """The report's figures, one at a time, with the key each is saved under.

    Parameters
    ----------
    data : ReportData
        The computed report (:func:`railss.report.build.compute_report`).

    Yields
    ------
    key : str
        ``modes_<model>``, ``bode_<tag>``, ``inputs``, ``comfort_speed``,
        ``model_error``, ``indices_speed``, ``profile_<tag>``, ``bands_<model>_<tag>``.
    figure : matplotlib.figure.Figure
        The figure (the caller saves and closes it).
    """
    import matplotlib.pyplot as plt

    tag = data.speed_tags
    first = data.models[0]
    for m in data.models:
        yield f"modes_{m}", np.atleast_1d(plot_mode_shapes(data.modes[m]))[0].figure
    for s in data.speeds_kmh:
        ax = bode_figure(
            data.responses[s], s, axle_alone=data.axle_alone[s], modes=data.modes[first]
        )
        yield f"bode_{tag[s]}", ax[0, 0].figure
    fig, ax = plt.subplots(1, 2, figsize=(11, 4), constrained_layout=True)
    plot_weighting(data.weighting, ax[0])
    for s in data.speeds_kmh:
        plot_track_spectrum(data.inputs_f_hz, data.track_spectra[s], s, ax=ax[1],
                            label=f"{s:g} km/h")  # fmt: skip
    ax[1].set_title("Track spectrum (eq. 25)", fontsize=10)
    ax[1].legend(fontsize=8)
    yield "inputs", fig
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    data.curve.plot(ax=ax)
    yield "comfort_speed", fig
    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    plot_model_error(data.curve, ax)
    yield "model_error", fig
    if data.indices is not None:
        yield "indices_speed", plot_indices(data.indices, ("nmv", "sperling"))[0, 0].figure
    for s in data.speeds_kmh:
        fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
        for m in data.models:
            data.profiles[(m, s)].plot(ax=ax)
        yield f"profile_{tag[s]}", fig
        for m in data.models:
            yield f"bands_{m}_{tag[s]}", bands_figure(data.bands[(m, s)])[0].figure
