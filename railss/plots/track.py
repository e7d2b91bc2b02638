"""Figures of track spectra: a measured estimate against its fit and the standard spectra."""

from __future__ import annotations

import numpy as np

from ..track.standard import TRACK_SPECTRA
from .style import new_axes

__all__ = ["plot_estimate", "plot_spectra"]

N_STANDARD = 3
"""Standard spectra drawn with an estimate: the nearest ones."""


def plot_spectra(names=None, ax=None, *, Omega=None):
    """Standard spectra S(Ω) of :data:`railss.track.spectra.TRACK_SPECTRA` on log axes.

    Parameters
    ----------
    names : iterable of str, optional
        Which spectra (all when None).
    ax : matplotlib.axes.Axes, optional
        Axes to draw into.
    Omega : array_like, optional
        Wave numbers, rad/m (default 1e-3 to 10 rad/m).

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = new_axes(ax)
    Omega = np.logspace(-3, 1, 400) if Omega is None else np.asarray(Omega, dtype=float)
    for i, name in enumerate(TRACK_SPECTRA if names is None else names):
        spec = TRACK_SPECTRA[name]
        ax.loglog(Omega, spec.psd(Omega), ":", lw=1.0, color=f"C{(i + 2) % 10}", label=name)
    _labels(ax)
    return ax


def plot_estimate(estimate, ax=None):
    """A :class:`railss.track.measured.TrackEstimate`: estimate, fit and nearest spectra.

    Parameters
    ----------
    estimate : TrackEstimate
        The estimate.
    ax : matplotlib.axes.Axes, optional
        Axes to draw into.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ax = new_axes(ax)
    Om, S = estimate.Omega[1:], estimate.psd[1:]
    ax.loglog(Om, S, lw=0.7, color="0.55", label="Welch estimate")
    band = estimate.in_band[1:]
    p = estimate.fitted.parameters
    ax.loglog(
        Om[band], estimate.fitted.psd(Om[band]), "-", lw=1.6, color="C0",
        label=f"fit: A={p['A']:.3g}, $\\Omega_c$={p['Omega_c']:.3g}, "
        f"$\\Omega_r$={p['Omega_r']:.3g}",
    )  # fmt: skip
    names = [name for name, _ in estimate.nearest[:N_STANDARD]]
    plot_spectra(names, ax=ax, Omega=Om[band])
    ax.axvspan(estimate.band[0], estimate.band[1], color="C0", alpha=0.05, lw=0)
    ax.legend(fontsize="small")
    return ax


def _labels(ax) -> None:
    ax.set_xlabel(r"wave number $\Omega$ [rad/m]")
    ax.set_ylabel(r"$S(\Omega)$ [m$^2$/(rad/m)]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
