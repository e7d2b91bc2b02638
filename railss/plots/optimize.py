"""The figure of an optimisation: N_MV against speed before and after, the profile, convergence."""

from __future__ import annotations

__all__ = ["plot_optimize"]


def plot_optimize(result, fig=None):
    """Three panels of a :class:`~railss.design.optimize_result.OptimizeResult`.

    Left, the worst index over the region against speed for the start and
    the optimum (and the limit of a constraint where one is given, on a second
    axis of stroke); middle, the profile along the carbody at the optimum's
    worst speed, before and after; right, the worst index of each evaluation.

    Parameters
    ----------
    result : OptimizeResult
        A computed result (its ``start_profile`` and ``final_profile``).
    fig : matplotlib.figure.Figure, optional
        The figure to draw into.

    Returns
    -------
    matplotlib.figure.Figure
    """
    if fig is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(13.2, 4.2), layout="constrained")
    ax_v, ax_x, ax_h = fig.subplots(1, 3)
    label = result.index if result.index != "nmv" else "N_MV"
    for terms, name, style in (
        (result.start_terms, "start", dict(color="0.45", ls="--")),
        (result.final_terms, "optimum", dict(color="C0", ls="-")),
    ):
        for k, t in enumerate(terms):
            track = f" ({t.track_label})" if len(terms) > 1 else ""
            ax_v.plot(
                t.speeds_kmh,
                t.per_speed,
                marker="o",
                ms=3,
                label=f"{name}{track}" if k == 0 or track else None,
                **style,
            )
    ax_v.set_xlabel("speed [km/h]")
    ax_v.set_ylabel(f"worst {label} over the {result.region}")
    ax_v.legend(fontsize=8)
    ax_v.set_title("over the envelope")
    speed = result.worst[0]
    for prof, name, style in (
        (result.start_profile, "start", dict(color="0.45", ls="--")),
        (result.final_profile, "optimum", dict(color="C0", ls="-")),
    ):
        ax_x.plot(prof[0], prof[1], label=name, **style)
    ax_x.set_xlabel("x from the front end [m]")
    ax_x.set_ylabel(label)
    ax_x.set_title(f"along the carbody at {speed:g} km/h")
    ax_x.legend(fontsize=8)
    objective = [f for _, f, _ in result.history]
    ax_h.plot(range(1, len(objective) + 1), objective, marker=".", color="C0")
    ax_h.set_xlabel("evaluation")
    ax_h.set_ylabel(f"worst {label}")
    ax_h.set_title(f"convergence ({result.status})")
    return fig
