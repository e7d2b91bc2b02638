"""Figures of the active suspension: N_MV against the actuator force of a skyhook sweep."""

from __future__ import annotations

from .style import MODEL_STYLE, new_axes, point_colour

__all__ = ["plot_skyhook_sweep"]


def plot_skyhook_sweep(result, forces, ax=None):
    """N_MV at each point and its maximum along the carbody against the r.m.s. force.

    Parameters
    ----------
    result : railss.studies.result.SweepResult
        A sweep with a ``skyhook`` axis.
    forces : mapping of (int, str) to float
        The r.m.s. force of the busier actuator, N, per (case, model).
    ax : matplotlib.axes.Axes, optional
        Draw into these axes (new ones by default).

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn into.
    """
    ax = new_axes(ax)
    k = result.names.index("skyhook")
    lines: dict = {}  # (model, other settings, speed, track, label) -> [(force, N)]
    for row in result.rows:
        f = forces.get((row.case, row.model))
        if f is None:
            continue
        others = tuple(v for i, v in enumerate(row.settings) if i != k)
        key = (row.model, others, row.speed_kmh, row.track_A)
        lines.setdefault((*key, row.point), []).append((f, row.N_MV))
        if row.critical:
            lines.setdefault((*key, "max along the carbody"), []).append((f, row.N_max))
    several = len({key[:4] for key in lines}) > 1
    for i, (key, pts) in enumerate(lines.items()):
        model, _, speed, _, label = key
        pts.sort()
        colour = "k" if label == "max along the carbody" else point_colour(label, i)
        name = f"{label}, {model}" + (f", {speed:g} km/h" if several else "")
        ax.plot(
            [p[0] for p in pts], [p[1] for p in pts], MODEL_STYLE.get(model, "-"),
            color=colour, marker="o", ms=3, label=name,
        )  # fmt: skip
    ax.set_xlabel("r.m.s. force of the busier secondary actuator [N]")
    ax.set_ylabel("comfort index $N_{MV}$ [-]")
    ax.set_title("skyhook F_sec_i = -C v_pivot_i: comfort against force")
    ax.legend(fontsize=7)
    return ax
