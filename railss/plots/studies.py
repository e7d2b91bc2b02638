"""Figures of studies: N_MV or the model error against a swept parameter."""

from __future__ import annotations

from .style import MODEL_STYLE, POINT_COLOUR, new_axes

__all__ = ["AXIS_LABEL", "POINT_LABEL", "QUANTITY_LABEL", "axis_label", "plot_sweep", "point_label"]

POINT_LABEL = {
    "front": "above the front bogie",
    "centre": "carbody centre",
    "rear": "above the rear bogie",
}
AXIS_LABEL = {
    "speed_kmh": "speed V [km/h]",
    "track_A": "track constant A [rad·m]",
    "EI": "carbody bending stiffness EI [N·m²]",
    "zeta_c": r"secondary suspension damping ratio $\zeta_c$ [-]",
    "zeta_b": r"primary suspension damping ratio $\zeta_b$ [-]",
}
QUANTITY_LABEL = {
    "N_MV": "comfort index $N_{MV}$ [-]",
    "model_error": r"model error $(N_{flex}-N_{rigid})/N_{flex}$ [%]",
    "a_w_rms": "weighted r.m.s. acceleration [m/s²]",
    "x_max": "location of the maximum of $N_{MV}(x)$ [m]",
    "N_max": "maximum of $N_{MV}(x)$ along the carbody [-]",
}


def axis_label(name: str) -> str:
    """Axis label with unit for a swept name.

    Parameters
    ----------
    name : str
        A swept name (``speed_kmh``, ``EI``, a parameter of Table 1, ...).

    Returns
    -------
    str
    """
    if name in AXIS_LABEL:
        return AXIS_LABEL[name]
    from ..vehicle.params import PARAMETER_NAMES, parameter_doc

    if name in PARAMETER_NAMES:
        meaning = parameter_doc(name).split(";")[0]
        return f"{name}: {meaning}"
    return name


def point_label(point: str) -> str:
    """Readable name of a reference point.

    Parameters
    ----------
    point : str
        ``front``, ``centre``, ``rear`` or another point label.

    Returns
    -------
    str
    """
    return POINT_LABEL.get(point, point)


def plot_sweep(
    result,
    ax=None,
    *,
    along: str | None = None,
    quantity: str = "N_MV",
    models=None,
    points=None,
    where=None,
    mark_critical: bool = True,
    show_max: bool = True,
    legend: bool = True,
):
    """A quantity of a :class:`railss.studies.sweep.SweepResult` against one swept axis.

    One line per model and point (colour: point, line style: model).  With
    ``mark_critical`` and ``quantity="N_MV"``, a black marker shows the
    critical point (largest N_MV among the points) at each abscissa value;
    on more than 60 values, a grey band follows it instead.

    Parameters
    ----------
    result : SweepResult
        From :func:`railss.studies.sweep.sweep`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure by default.
    along : str, optional
        The swept name on the x axis (the only one swept by default).
    quantity : str
        Column drawn: ``N_MV``, ``model_error``, ``a_w_rms``, ``x_max``, ``N_max``.
    models : sequence of str, optional
        Models drawn; all by default.
    points : sequence of str, optional
        Points drawn; all by default.
    where : dict, optional
        Fixed values of the other swept names, as for
        :meth:`railss.studies.sweep.SweepResult.values`.
    mark_critical : bool
        Mark the critical point at each abscissa value.
    show_max : bool
        With ``quantity="N_MV"``, also draw the maximum of N_MV(x) along the
        whole carbody (``N_max``, black, one line per model) where the sweep
        computed it: it can lie well above the reference points.
    legend : bool
        Draw a legend.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = new_axes(ax)
    along = result._default_along(along)
    models = list(result.models if models is None else models)
    if points is None:
        points = list(dict.fromkeys(r.point for r in result.rows))
    scale = 100.0 if quantity == "model_error" else 1.0
    for model in models:
        for point in points:
            xs, ys = result.values(model, point, along=along, quantity=quantity, where=where)
            label = point_label(point) + (f" ({model})" if len(models) > 1 else "")
            ax.plot(
                xs,
                scale * ys,
                MODEL_STYLE.get(model, "-."),
                color=POINT_COLOUR.get(point),
                lw=1.6,
                label=label,
            )
            if quantity == "model_error":
                break  # the same for both models
        if quantity == "model_error":
            break
    if mark_critical and quantity == "N_MV":
        for k, model in enumerate(models):
            crit = [
                r
                for r in result.select(model=model, where=where, critical=True)
                if r.point in points
            ]
            xs = [result._column(r, along) for r in crit]
            ys = [r.N_MV for r in crit]
            label = "critical point" if k == 0 else None
            if len(xs) > 60:
                ax.plot(xs, ys, "-", color="0.2", lw=6, alpha=0.18, label=label, zorder=1)
            else:
                ax.plot(xs, ys, "o", mfc="none", mec="k", ms=7, mew=1.3, label=label, zorder=3)
    if show_max and quantity == "N_MV" and points:
        _plot_max(ax, result, models, points[0], along, where)
    ax.set_xlabel(axis_label(along))
    ax.set_ylabel(QUANTITY_LABEL.get(quantity, quantity))
    ax.grid(True, alpha=0.4)
    if legend:
        ax.legend(fontsize="small")
    return ax


def _plot_max(ax, result, models, point, along, where) -> None:
    """N_max (one value per case and model, the same in every point's row) against ``along``."""
    import numpy as np

    for model in models:
        xs, ys = result.values(model, point, along=along, quantity="N_max", where=where)
        if np.all(np.isnan(ys)):
            continue
        label = "maximum along the carbody" + (f" ({model})" if len(models) > 1 else "")
        ax.plot(xs, ys, MODEL_STYLE.get(model, "-."), color="k", lw=2.0, label=label, zorder=2)
