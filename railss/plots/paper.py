"""The drawing of the paper's Figures 2-6 from computed sweeps (see
:mod:`railss.studies.figures`)."""

from __future__ import annotations

from .studies import QUANTITY_LABEL, axis_label, plot_sweep
from .style import MODEL_STYLE, POINT_COLOUR

__all__ = ["sweep_by_model", "sweep_by_point"]

PANEL = "abc"


def _figure(ncols: int, width: float = 5.2, height: float = 4.2):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * ncols, height), layout="constrained")
    axes = fig.subplots(1, ncols, sharey=True, squeeze=False)[0]
    return fig, list(axes)


def sweep_by_model(result, along: str, title: str):
    """Two panels, (a) rigid and (b) flexible, three points each, critical marked (Figs. 2, 5, 6).

    Parameters
    ----------
    result : SweepResult
        From :func:`railss.studies.sweep.sweep`, both models.
    along : str
        The swept name on the x axis.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = _figure(2)
    for k, (ax, model) in enumerate(zip(axes, ("rigid", "flexible"), strict=True)):
        plot_sweep(result, ax, along=along, models=[model], mark_critical=True)
        ax.set_title(f"({PANEL[k]}) “{model} carbody” model")
    axes[1].set_ylabel("")
    fig.suptitle(title)
    return fig


def sweep_by_point(result, along: str, quantity: str, title: str):
    """Three panels, (a) front, (b) centre, (c) rear (Figs. 3, 4).

    Parameters
    ----------
    result : SweepResult
        From :func:`railss.studies.sweep.sweep`, both models.
    along : str
        The swept name on the x axis (``EI`` is drawn in 10⁹ N·m²).
    quantity : {'N_MV', 'model_error'}
        ``N_MV`` of both models, or the model error of Fig. 3 in %.
    title : str
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = _figure(3, width=4.4)
    scale = 100.0 if quantity == "model_error" else 1.0
    titles = ("above the front bogie", "carbody centre", "above the rear bogie")
    for k, (ax, point) in enumerate(zip(axes, ("front", "centre", "rear"), strict=True)):
        models = ["flexible"] if quantity == "model_error" else ["flexible", "rigid"]
        for model in models:
            xs, ys = result.values(model, point, along=along, quantity=quantity)
            xs = xs * 1e-9 if along == "EI" else xs
            ax.plot(
                xs,
                scale * ys,
                MODEL_STYLE[model],
                color=POINT_COLOUR[point],
                lw=1.8 if model == "flexible" else 1.4,
                label=f"“{model} carbody”" if quantity == "N_MV" else "flexible vs rigid",
            )
        if quantity == "model_error":
            ax.axhline(0.0, color="0.5", lw=0.8)
        ax.set_title(f"({PANEL[k]}) {titles[k]}")
        ax.set_xlabel(
            "carbody bending stiffness EI [10⁹ N·m²]" if along == "EI" else axis_label(along)
        )
        ax.grid(True, alpha=0.4)
        ax.legend(fontsize="small")
        ax.tick_params(labelleft=True)
    axes[0].set_ylabel(QUANTITY_LABEL[quantity])
    fig.suptitle(title)
    return fig
