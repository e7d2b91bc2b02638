"""Figures of a time-domain run: track, weighted accelerations, running r.m.s., actuators."""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..ride.comfort_index import PHI_95
from ..timedomain.run import RMS_WINDOW
from ..track.sampled import TrackProfile
from .style import POINT_STYLE, new_axes, point_colour

__all__ = [
    "plot_accelerations",
    "plot_actuators",
    "plot_profile",
    "plot_running_rms",
    "plot_simulation",
]

EXCERPT_S = 10.0  # length of the acceleration excerpt shown, s
MAX_POINTS = 5000  # samples drawn per line (the rest is decimated away)


def _decimate(*arrays, limit: int = MAX_POINTS):
    step = max(len(arrays[0]) // limit, 1)
    return [a[::step] for a in arrays]


def plot_profile(profile, ax=None):
    """Draw the irregularity (mm) against the distance along the track.

    Parameters
    ----------
    profile : railss.track.sampled.TrackProfile
        The samples.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; None makes a new figure.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn into.
    """
    ax = new_axes(ax)
    x, eta = _decimate(profile.x_m, profile.eta_m)
    ax.plot(x, 1e3 * eta, lw=0.6, color="0.3")
    ax.set_xlabel("distance along the track [m]")
    ax.set_ylabel(r"irregularity $\eta$ [mm]")
    ax.grid(True, alpha=0.4)
    return ax


def plot_accelerations(result, ax=None, excerpt: float = EXCERPT_S):
    """Draw the first `excerpt` seconds of the weighted accelerations after the transient.

    Parameters
    ----------
    result : railss.timedomain.run.SimulationResult
        The run.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; None makes a new figure.
    excerpt : float
        Length shown, s.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn into.
    """
    ax = new_axes(ax)
    n = min(len(result.t), round(excerpt / result.dt))
    for i, label in enumerate(result.labels):
        t, a = _decimate(result.t[:n], result.a_w[:n, i])
        style = POINT_STYLE.get(label, "-.")
        ax.plot(t, a, style, color=point_colour(label, i), lw=0.7, label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"weighted acceleration $a_w$ [m/s$^2$]")
    ax.grid(True, alpha=0.4)
    ax.legend(loc="upper right", fontsize="small")
    return ax


def plot_running_rms(result, ax=None):
    """Draw the 5-s r.m.s. values against time, with the spectral r.m.s. of eq. (29) as a line.

    Parameters
    ----------
    result : railss.timedomain.run.SimulationResult
        The run.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; None makes a new figure.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes drawn into.
    """
    ax = new_axes(ax)

    window = round(RMS_WINDOW / result.dt) * result.dt
    # each value is held over its whole window: edges t0, t0 + w, ..., t0 + n w
    edges = result.t[0] + window * np.arange(result.rms_5s.shape[0] + 1)
    factor = 6 * PHI_95  # N_MV = 6 Φ⁻¹(0.95) r.m.s. (eq. 29)
    for i, label in enumerate(result.labels):
        values = result.rms_5s[:, i]
        (line,) = ax.step(
            edges, np.append(values, values[-1]), POINT_STYLE.get(label, "-."), where="post",
            color=point_colour(label, i), lw=0.9, label=f"{label}: 5-s r.m.s.",
        )  # fmt: skip
        ax.axhline(
            result.N_MV_spectral[i] / factor, color=line.get_color(), lw=1.6, alpha=0.5,
            label=f"{label}: spectral r.m.s. (eq. 29)",
        )  # fmt: skip
        ax.axhline(result.a_rms[i], color=line.get_color(), lw=0.8, ls=(0, (1, 1)))
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"r.m.s. of $a_w$ [m/s$^2$]")
    ax.set_title("dotted: r.m.s. of the whole record", fontsize="small")
    ax.grid(True, alpha=0.4)
    ax.legend(fontsize="x-small", ncol=3, loc="best")
    return ax


def plot_actuators(result, ax=None, excerpt: float = EXCERPT_S):
    """Draw the first `excerpt` seconds of the actuator forces, and the strokes on a second axis.

    Parameters
    ----------
    result : railss.timedomain.run.SimulationResult
        A run with a controller in the loop (``result.actuators``).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into; None makes a new figure.
    excerpt : float
        Length shown, s.

    Returns
    -------
    matplotlib.axes.Axes
        The Axes of the forces (the strokes are on its twin).
    """
    rec = result.actuators
    if rec is None:
        rule = "must come from a run with a controller in the loop (it has no actuators)"
        raise InputError("result", "a passive run", rule)
    ax = new_axes(ax)
    n = min(len(result.t), round(excerpt / result.dt))
    for i, name in enumerate(rec.names):
        t, f = _decimate(result.t[:n], rec.force[:n, i])
        ax.plot(t, 1e-3 * f, lw=0.8, color=f"C{i}", label=name)
    twin = ax.twinx()
    for k, name in enumerate(("d_sec1", "d_sec2")):
        t, d = _decimate(result.t[:n], rec.stroke[:n, k])
        twin.plot(t, 1e3 * d, ":", lw=0.8, color=f"{0.2 + 0.35 * k:.2f}", label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("actuator force [kN]")
    twin.set_ylabel("stroke (dotted) [mm]")
    ax.grid(True, alpha=0.4)
    lines = ax.get_lines() + twin.get_lines()
    ax.legend(lines, [line.get_label() for line in lines], loc="upper right", fontsize="small")
    return ax


def plot_simulation(result, ax=None):
    """Draw three panels (profile, accelerations, running r.m.s.), or the last one on one Axes.

    With a controller in the loop a fourth panel shows the actuators
    (:func:`plot_actuators`).

    Parameters
    ----------
    result : railss.timedomain.run.SimulationResult
        The run.
    ax : matplotlib.axes.Axes or sequence of 3 or 4 Axes, optional
        Three Axes receive the three panels, a fourth (with a controller)
        the actuators; a single Axes receives the running r.m.s. only; None
        makes a new figure of three panels (four with a controller).

    Returns
    -------
    matplotlib.axes.Axes or ndarray of Axes
        The Axes drawn into (an array of three or four for the full figure).
    """
    if ax is None:
        import matplotlib.pyplot as plt

        rows = 3 if result.actuators is None else 4
        _, axes = plt.subplots(rows, 1, figsize=(8, 3 * rows), constrained_layout=True)
    elif np.ndim(ax) == 0:
        return plot_running_rms(result, ax=ax)
    else:
        axes = np.asarray(ax, dtype=object).ravel()
        wanted = (3,) if result.actuators is None else (3, 4)
        if len(axes) not in wanted:
            raise ValueError(f"ax: {len(axes)} Axes given, {' or '.join(map(str, wanted))} needed")
    n = min(len(result.t), round(EXCERPT_S / result.dt))
    profile = result.profile
    plot_profile(TrackProfile(profile.x_m[:n], profile.eta_m[:n], profile.track_A), ax=axes[0])
    axes[0].set_title(
        f"{result.model} carbody, {result.speed_kmh:g} km/h, seed {result.seed}: "
        f"track under axle 1, first {EXCERPT_S:g} s after the transient",
        fontsize="medium",
    )
    plot_accelerations(result, ax=axes[1])
    plot_running_rms(result, ax=axes[2])
    if len(axes) == 4:
        plot_actuators(result, ax=axes[3])
    return axes
