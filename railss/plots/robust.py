"""Figures of a robustness sweep: the maximum of N_MV against a swept vehicle parameter."""

from __future__ import annotations

from .style import new_axes

__all__ = ["plot_robust"]


def plot_robust(result, ax=None):
    """The maximum of N_MV along the carbody against the first swept name, per speed and model.

    Parameters
    ----------
    result : railss.studies.robust.RobustResult
    ax : matplotlib.axes.Axes, optional
        Draw into these axes (new ones by default).

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = new_axes(ax)
    name = result.names[0] if result.names else None
    lines: dict = {}
    for r in result.rows:
        key = (r.model, r.speed_kmh) if name else (r.model, r.case)
        x = r.settings[name] if name else r.speed_kmh
        lines.setdefault(key, []).append((x, r.N_max))
    for (model, other), pts in lines.items():
        xs, ys = zip(*sorted(pts), strict=True)
        label = f"{model}, {other:g} km/h" if name else f"{model}, case {other}"
        ax.plot(xs, ys, marker="o", label=label)
    ax.set_xlabel(name or "speed [km/h]")
    ax.set_ylabel("max N_MV along the carbody")
    ax.legend(fontsize="small")
    return ax
