"""Figures of N_MV and the other comfort indices against speed and along the carbody."""

from __future__ import annotations

from collections.abc import Sequence

from .style import MODEL_COLOUR, POINT_STYLE, new_axes, point_colour

__all__ = ["INDEX_LABEL", "plot_comfort", "plot_indices", "plot_profile"]

INDEX_LABEL = {
    "nmv": "comfort index $N_{MV}$ [-]",
    "sperling": "Sperling's index $W_z$ [-]",
    "iso2631-1": "$a_w$, ISO 2631-1 (Wk) [m/s²]",
    "iso2631-4": "$a_w$, ISO 2631-4 (Wb) [m/s²]",
    "vdv": "VDV, ISO 2631-1 (Wk) [m/s$^{1.75}$]",
}
"""Axis label of each comfort index of :data:`railss.standards.indices.INDICES`."""

# ``new_axes`` is re-exported from :mod:`railss.plots.style` for older importers.


def plot_comfort(result, ax=None):
    """N_MV against speed, one line per point and model.

    Parameters
    ----------
    result : ComfortResult
        From :func:`railss.ride.comfort_index.comfort`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure by default.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = new_axes(ax)
    keys = dict.fromkeys((r.model, r.point) for r in result.rows)
    for model, point in keys:
        v, n = result.values(model, point)
        ax.plot(
            v,
            n,
            POINT_STYLE.get(point, "-."),
            color=MODEL_COLOUR.get(model),
            marker="o" if len(v) < 3 else None,
            label=f"{point} ({model})",
        )
    ax.set_xlabel("speed V [km/h]")
    ax.set_ylabel("comfort index $N_{MV}$ [-]")
    ax.grid(True, alpha=0.4)
    ax.legend()
    return ax


def plot_profile(profile, ax=None):
    """N_MV along the carbody with its maximum marked.

    Parameters
    ----------
    profile : ProfileResult
        From :func:`railss.ride.comfort_index.comfort_profile`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; a new figure by default.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = new_axes(ax)
    ax.plot(profile.x_m, profile.N_MV, color=MODEL_COLOUR.get(profile.model), label=profile.model)
    ax.plot([profile.x_max], [profile.N_max], "kv", label=f"max at x = {profile.x_max:.2f} m")
    ax.set_xlabel("position from the front end x [m]")
    ax.set_ylabel("comfort index $N_{MV}$ [-]")
    ax.set_title(f"{profile.speed_kmh:g} km/h")
    ax.grid(True, alpha=0.4)
    ax.legend()
    return ax


def plot_indices(result, indices: Sequence[str] = ("nmv", "sperling"), axes=None):
    """Comfort indices against speed at each point, with the critical point by each marked.

    One panel per index (rows) and carbody model (columns), one line per
    point; dots in the point's colour mark, at each speed, the point with
    the largest value of that index (:meth:`railss.ride.comfort_result.ComfortResult.critical`),
    so the panels show where the critical point by Wz differs from the one
    by N_MV.

    Parameters
    ----------
    result : ComfortResult
        From :func:`railss.ride.comfort_index.comfort` with ``index=`` holding
        `indices` (``nmv`` is always there).
    indices : sequence of str
        The indices to draw, one row of panels each.
    axes : array_like of matplotlib.axes.Axes, optional
        Shape ``(len(indices), number of models)``; a new figure by default.

    Returns
    -------
    ndarray of matplotlib.axes.Axes
        Shape ``(len(indices), number of models)``.
    """
    import numpy as np

    indices = list(indices)
    models = list(dict.fromkeys(r.model for r in result.rows))
    points = list(dict.fromkeys(r.point for r in result.rows))
    if axes is None:
        import matplotlib.pyplot as plt

        shape = (len(indices), len(models))
        _, axes = plt.subplots(
            *shape, figsize=(5.5 * shape[1], 3.6 * shape[0]), squeeze=False,
            constrained_layout=True,
        )  # fmt: skip
    axes = np.asarray(axes, dtype=object).reshape(len(indices), len(models))
    for i, name in enumerate(indices):
        for j, model in enumerate(models):
            ax = axes[i, j]
            for k, point in enumerate(points):
                v, y = result.values(model, point, name)
                ax.plot(v, y, "-", color=point_colour(point, k), lw=1.6, label=point)
            crit = [r for r in result.critical(name) if r.model == model]
            ax.scatter(
                [r.speed_kmh for r in crit], [r.value(name) for r in crit], s=14, zorder=3,
                c=[point_colour(r.point, points.index(r.point)) for r in crit],
                edgecolors="k", linewidths=0.5, label="critical point",
            )  # fmt: skip
            ax.set_title(f"{model} carbody", fontsize=10)
            ax.set_xlabel("speed V [km/h]")
            ax.set_ylabel(INDEX_LABEL.get(name, name))
            ax.grid(True, alpha=0.4)
            ax.legend(fontsize=8)
    return axes
