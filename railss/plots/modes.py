"""Mode-shape figures: the carbody's deformed line and the bogies' motions."""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..model.eom import carbody_shape
from ..vehicle.carbody import profile_grid
from .style import MODEL_COLOUR

__all__ = ["plot_mode_shapes"]

_Y_CARBODY = 1.0  # display level of the carbody neutral axis
_Y_BOGIE = 0.0  # display level of the bogie frames
_Y_WHEEL = -0.42  # display level of the wheel centres
_AMPLITUDE = 0.3  # largest vertical displacement, display units
_SHIFT = 1.5  # largest longitudinal displacement drawn, m


def _mode_geometry(result, mode, x):
    """Carbody line w(x) and bogie frame end points of one mode, in metres."""
    v = result.vehicle
    idx = {c: i for i, c in enumerate(result.coordinates)}
    nb = sum(1 for c in result.coordinates if c.startswith("T_"))
    q = np.asarray(mode.shape, dtype=float)
    nc = 2 + nb
    w = carbody_shape(v, x, nb) @ q[:nc]
    pivots = (v.L / 2 - v.a_c, v.L / 2 + v.a_c)
    w_pivot = carbody_shape(v, list(pivots), nb) @ q[:nc]
    bogies = []
    for i, xp in enumerate(pivots, start=1):
        z, th, xb = (q[idx[f"{name}{i}"]] for name in ("z_b", "theta_b", "x_b"))
        # eq. (14): the leading (front, smaller x) end is at z_b + a_b theta_b;
        # x_b is positive rearward, i.e. towards larger x
        bogies.append(
            {
                "pivot": xp,
                "x": np.array([xp - v.a_b, xp + v.a_b]),
                "dz": np.array([z + v.a_b * th, z - v.a_b * th]),
                "dz_centre": z,
                "dx": xb,
            }
        )
    return w, w_pivot, bogies


def _draw_mode(ax, result, k, *, colour="C0"):
    v = result.vehicle
    mode = result.modes[k]
    x = profile_grid(v, 241)
    w, w_pivot, bogies = _mode_geometry(result, mode, x)
    d_max = max(
        np.max(np.abs(w)),
        *(np.max(np.abs(b["dz"])) for b in bogies),
        *(abs(b["dx"]) for b in bogies),
    )
    d_max = d_max if d_max > 0 else 1.0
    vs = _AMPLITUDE / d_max  # display units per metre of vertical displacement
    hs = _SHIFT / d_max  # metres drawn per metre of longitudinal displacement
    grey = dict(color="0.65", lw=1.0, ls="--")

    # undeformed carbody and bogies
    ax.plot([0, v.L], [_Y_CARBODY] * 2, **grey)
    for b in bogies:
        ax.plot(b["x"], [_Y_BOGIE] * 2, **grey)
    # wheels and primary suspension (the track does not move in a free vibration)
    for b in bogies:
        for xa, dz in zip(b["x"], b["dz"], strict=True):
            ax.plot([xa + hs * b["dx"], xa], [_Y_BOGIE + vs * dz, _Y_WHEEL], color="0.45", lw=0.8)
            ax.plot([xa], [_Y_WHEEL], "o", mfc="white", mec="0.3", ms=7, mew=0.9, zorder=3)
    ax.plot([-0.5, v.L + 0.5], [_Y_WHEEL - 0.075] * 2, color="0.3", lw=1.2)
    # secondary suspension, bogie frames and carbody line
    for b, wp in zip(bogies, w_pivot, strict=True):
        ax.plot(
            [b["pivot"], b["pivot"] + hs * b["dx"]],
            [_Y_CARBODY + vs * wp, _Y_BOGIE + vs * b["dz_centre"]],
            color="0.45", lw=0.8,
        )  # fmt: skip
        ax.plot(b["x"] + hs * b["dx"], _Y_BOGIE + vs * b["dz"], color="C1", lw=3.0,
                solid_capstyle="round")  # fmt: skip
    ax.plot(x, _Y_CARBODY + vs * w, color=colour, lw=2.2)
    for name, xp in (("front", v.L / 2 - v.a_c), ("centre", v.L / 2), ("rear", v.L / 2 + v.a_c)):
        ax.plot([xp], [_Y_CARBODY + vs * np.interp(xp, x, w)], "o", color=colour, ms=3.5)
        ax.annotate(name, (xp, _Y_CARBODY + 0.42), ha="center", fontsize=7, color="0.35")
    ax.set_title(
        f"{k + 1}. {mode.label}: {mode.frequency_hz:.3f} Hz, "
        f"ζ = {mode.damping_ratio:.3f} ({mode.symmetry})",
        fontsize=9,
    )
    ax.set_xlim(-0.8, v.L + 0.8)
    ax.set_ylim(_Y_WHEEL - 0.3, _Y_CARBODY + 0.55)
    ax.set_yticks([])
    for side in ("left", "right", "top"):
        ax.spines[side].set_visible(False)
    ax.tick_params(labelsize=8)


def plot_mode_shapes(result, ax=None, *, modes=None, ncols: int = 2, colour: str | None = None):
    """Draw each mode: the carbody's deformed line w(x) and the bogie frames.

    The carbody neutral axis is drawn from the front end (x = 0, left) to the
    rear; the deformed line is ``w(x) = z_c + (L/2 - x) theta_c + Σ X_n T_n``
    (eq. 1, :func:`railss.model.eom.carbody_shape`) with the mode's carbody
    coordinates.  Each bogie frame is a segment between its axles, displaced
    by ``z_b`` and rotated by ``theta_b`` (eq. 14: the leading end moves by
    ``z_b + a_b theta_b``) and shifted by ``x_b`` (positive rearward).  The
    dashed grey lines are the undeformed positions; the wheels stay on the
    rail.  Vertical motions are scaled so that the largest is 0.3 of the
    carbody-bogie gap; the longitudinal motion is drawn at most 1.5 m.

    Parameters
    ----------
    result : ModalResult
    ax : Axes or sequence of Axes, optional
        One Axes per mode drawn; a new figure by default.
    modes : iterable of int, optional
        Indices (0-based) of the modes to draw; all by default.
    ncols : int
        Columns of the new figure.
    colour : str, optional
        Colour of the carbody line; by default the model's colour
        (:data:`railss.plots.style.MODEL_COLOUR`).

    Returns
    -------
    Axes or ndarray of Axes
        The Axes of the single mode drawn, otherwise an array, one per mode.
    """
    colour = MODEL_COLOUR.get(result.model, "C0") if colour is None else colour
    index = list(range(len(result.modes))) if modes is None else [int(i) for i in modes]
    for i in index:
        if not 0 <= i < len(result.modes):
            raise InputError("modes", i, f"must be a mode index in 0..{len(result.modes) - 1}")
    if not index:
        raise InputError("modes", modes, "must select at least one mode")
    if ax is None:
        import matplotlib.pyplot as plt

        ncols = max(1, min(int(ncols), len(index)))
        nrows = math.ceil(len(index) / ncols)
        fig, axes = plt.subplots(
            nrows, ncols, figsize=(5.6 * ncols, 2.0 * nrows + 0.5), squeeze=False,
            constrained_layout=True,
        )  # fmt: skip
        axes = axes.ravel()
        for extra in axes[len(index) :]:
            extra.set_visible(False)
        fig.suptitle(
            f"Modes of the {result.model} carbody (front at the left, travelling left)",
            fontsize=10,
        )
        for a in axes[len(index) - ncols if len(index) > ncols else 0 : len(index)]:
            a.set_xlabel("x from the front end [m]", fontsize=8)
    else:
        axes = np.atleast_1d(np.asarray(ax, dtype=object)).ravel()
        if len(axes) < len(index):
            raise InputError("ax", f"{len(axes)} Axes", f"needs one Axes per mode ({len(index)})")
    for a, k in zip(axes, index, strict=False):
        _draw_mode(a, result, k, colour=colour)
    used = axes[: len(index)]
    return used[0] if len(used) == 1 else np.asarray(used)
