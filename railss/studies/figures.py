"""The paper's Figures 2-6, computed through :func:`railss.studies.sweep.sweep`.

* Fig. 2: N_MV against speed (up to 300 km/h) at the three reference points,
  (a) rigid and (b) flexible carbody, with the critical point marked;
* Fig. 3: the model error (N_flexible - N_rigid)/N_flexible against speed,
  (a) above the front bogie, (b) at the centre, (c) above the rear bogie;
* Fig. 4: N_MV at 250 km/h against EI from 1e9 to 1e10 N·m², (a)-(c) as in
  Fig. 3, flexible against rigid;
* Fig. 5: N_MV at 250 km/h against ζ_c (eq. 32), (a) rigid, (b) flexible;
* Fig. 6: the same against ζ_b.

The paper's track: A = 1.080e-6 rad·m ("poor").  Every function computes its
sweep here and draws it with :mod:`railss.plots.paper`; it returns a
:class:`matplotlib.figure.Figure` made without pyplot (nothing to close).
:func:`write_figures` saves them.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from ..covariance.spectral import spectral_model
from ..errors import InputError
from ..io.figure import save_figure
from ..io.output import atomic_dir, check_dir_target, output_errors
from ..vehicle.params import Vehicle
from .sweep import sweep

__all__ = [
    "FIGURES",
    "FORMATS",
    "figure2",
    "figure3",
    "figure4",
    "figure5",
    "figure6",
    "paper_figures",
    "write_figures",
]

FIGURES = ("fig2", "fig3", "fig4", "fig5", "fig6")
FORMATS = ("png", "pdf", "svg")

SPEEDS_KMH = np.arange(2.0, 301.0, 2.0)
EI_VALUES = np.linspace(1e9, 1e10, 91)
ZETA_C_VALUES = np.round(np.arange(0.05, 0.4001, 0.025), 4)
ZETA_B_VALUES = np.round(np.arange(0.05, 0.4001, 0.025), 4)


def _sweep(axes, vehicle, **kw):
    """:func:`railss.studies.sweep.sweep` of a figure, refusing what ``railss comfort`` refuses.

    The vehicle is checked first (both models, as :func:`railss.ride.comfort_index.comfort`
    does: an undamped or overflowing vehicle raises the same :class:`InputError`);
    a case that still fails raises instead of leaving a gap in the figure.
    """
    for model in ("flexible", "rigid"):  # comfort's order: the same error for the same vehicle
        spectral_model(vehicle, model)  # the public entry point checks the vehicle
    result = sweep(axes, vehicle, n_profile=0, **kw)
    failed = result.failures
    if failed:
        raise InputError("vehicle", failed[0].description, failed[0].error)
    return result


def figure2(
    vehicle: Vehicle | None = None, *, speeds_kmh: Iterable[float] | None = None, track="poor"
):
    """Fig. 2: N_MV against speed at the three points, (a) rigid, (b) flexible carbody.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speeds_kmh : iterable of float, optional
        Speeds, km/h (default :data:`SPEEDS_KMH`).
    track : {'poor', 'good'} or float
        Track quality or the constant A of eq. (25), rad·m.

    Returns
    -------
    matplotlib.figure.Figure
    """
    speeds = SPEEDS_KMH if speeds_kmh is None else np.asarray(list(speeds_kmh), float)
    result = _sweep(None, vehicle, speeds_kmh=speeds, track=track)
    from ..plots.paper import sweep_by_model

    return sweep_by_model(
        result, "speed_kmh", "Fig. 2 – position of the critical point against the running speed"
    )


def figure3(
    vehicle: Vehicle | None = None, *, speeds_kmh: Iterable[float] | None = None, track="poor"
):
    """Fig. 3: the model error (N_flex - N_rigid)/N_flex against speed at each point.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speeds_kmh : iterable of float, optional
        Speeds, km/h (default :data:`SPEEDS_KMH`).
    track : {'poor', 'good'} or float
        Track quality or the constant A of eq. (25), rad·m.

    Returns
    -------
    matplotlib.figure.Figure
    """
    speeds = SPEEDS_KMH if speeds_kmh is None else np.asarray(list(speeds_kmh), float)
    result = _sweep(None, vehicle, speeds_kmh=speeds, track=track)
    from ..plots.paper import sweep_by_point

    return sweep_by_point(
        result, "speed_kmh", "model_error", "Fig. 3 – model error of the “rigid carbody” model"
    )


def figure4(
    vehicle: Vehicle | None = None,
    *,
    EI: Iterable[float] | None = None,
    speed_kmh: float = 250.0,
    track="poor",
):
    """Fig. 4: N_MV at 250 km/h against the bending stiffness EI, flexible and rigid.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    EI : iterable of float, optional
        Values of the bending stiffness, N·m² (default :data:`EI_VALUES`).
    speed_kmh : float
    track : {'poor', 'good'} or float
        Track quality or the constant A of eq. (25), rad·m.

    Returns
    -------
    matplotlib.figure.Figure
    """
    values = EI_VALUES if EI is None else np.asarray(list(EI), float)
    result = _sweep({"EI": values}, vehicle, speeds_kmh=speed_kmh, track=track)
    from ..plots.paper import sweep_by_point

    return sweep_by_point(
        result,
        "EI",
        "N_MV",
        f"Fig. 4 – influence of the carbody bending stiffness at {speed_kmh:g} km/h",
    )


def figure5(
    vehicle: Vehicle | None = None,
    *,
    zeta_c: Iterable[float] | None = None,
    speed_kmh: float = 250.0,
    track="poor",
):
    """Fig. 5: N_MV at 250 km/h against ζ_c (eq. 32), critical point marked.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    zeta_c : iterable of float, optional
        Values of ζ_c (default :data:`ZETA_C_VALUES`).
    speed_kmh : float
    track : {'poor', 'good'} or float
        Track quality or the constant A of eq. (25), rad·m.

    Returns
    -------
    matplotlib.figure.Figure
    """
    values = ZETA_C_VALUES if zeta_c is None else np.asarray(list(zeta_c), float)
    result = _sweep({"zeta_c": values}, vehicle, speeds_kmh=speed_kmh, track=track)
    from ..plots.paper import sweep_by_model

    return sweep_by_model(
        result,
        "zeta_c",
        f"Fig. 5 – critical point at {speed_kmh:g} km/h against the secondary suspension damping",
    )


def figure6(
    vehicle: Vehicle | None = None,
    *,
    zeta_b: Iterable[float] | None = None,
    speed_kmh: float = 250.0,
    track="poor",
):
    """Fig. 6: N_MV at 250 km/h against ζ_b (eq. 32), critical point marked.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    zeta_b : iterable of float, optional
        Values of ζ_b (default :data:`ZETA_B_VALUES`).
    speed_kmh : float
    track : {'poor', 'good'} or float
        Track quality or the constant A of eq. (25), rad·m.

    Returns
    -------
    matplotlib.figure.Figure
    """
    values = ZETA_B_VALUES if zeta_b is None else np.asarray(list(zeta_b), float)
    result = _sweep({"zeta_b": values}, vehicle, speeds_kmh=speed_kmh, track=track)
    from ..plots.paper import sweep_by_model

    return sweep_by_model(
        result,
        "zeta_b",
        f"Fig. 6 – critical point at {speed_kmh:g} km/h against the primary suspension damping",
    )


_MAKERS = {"fig2": figure2, "fig3": figure3, "fig4": figure4, "fig5": figure5, "fig6": figure6}


def _which(which) -> list[str]:
    if which is None:
        return list(FIGURES)
    names = [which] if isinstance(which, str) else list(which)
    out = []
    for name in names:
        key = f"fig{name}" if str(name).isdigit() else str(name)
        if key not in _MAKERS:
            raise InputError("figure", name, f"must be one of {', '.join(FIGURES)} (or 2-6)")
        out.append(key)
    return out


def paper_figures(vehicle: Vehicle | None = None, *, which=None, track="poor") -> dict:
    """The figures by name (``fig2`` ... ``fig6``); ``which`` selects some.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    which : str, int or sequence of them, optional
        Figures to make (``fig3``, ``3``, ...); all by default.
    track : {'poor', 'good'} or float
        Track quality or the constant A of eq. (25), rad·m.

    Returns
    -------
    dict of str to matplotlib.figure.Figure
    """
    return {name: _MAKERS[name](vehicle, track=track) for name in _which(which)}


def _is_figures(path: Path) -> bool:
    """Whether a directory holds only figures that :func:`write_figures` writes."""
    names = {f"{n}.{f}" for n in FIGURES for f in FORMATS}
    try:
        return all(p.name in names and p.is_file() and not p.is_symlink() for p in path.iterdir())
    except OSError:
        return False


def _keep(old: Path, new: Path, drawn: set[str]) -> None:
    """Carry the earlier figures that are not drawn again from ``old`` into ``new``."""
    if not old.is_dir():
        return
    for p in old.iterdir():
        if p.name not in drawn:
            try:
                os.link(p, new / p.name)
            except OSError:  # another file system, or links not allowed
                shutil.copy2(p, new / p.name)


def write_figures(
    out_dir: str | os.PathLike,
    *,
    fmt: str = "png",
    vehicle: Vehicle | None = None,
    which=None,
    dpi: int = 110,
    track="poor",
    option: str = "out_dir",
) -> list[Path]:
    """Write the figures to ``out_dir/figN.<fmt>``, the directory whole or not at all.

    ``out_dir`` must be new, empty, or hold only figures written here; its
    parent must exist.  Its location is checked before the figures are
    computed; they are saved into a hidden temporary directory that then
    replaces ``out_dir`` (:func:`railss.io.output.atomic_dir`), keeping earlier
    figures that are not drawn again.  On any error or interruption
    ``out_dir`` is left as it was and nothing else is left behind.

    Parameters
    ----------
    out_dir : path
        Target directory.
    fmt : str
        File format, one of :data:`FORMATS`.
    vehicle : Vehicle, optional
        Defaults to Table 1; an undamped vehicle is refused as by
        :func:`railss.ride.comfort_index.comfort`.
    which : str, int or sequence of them, optional
        As for :func:`paper_figures`.
    dpi : int
        Resolution of raster formats.
    track : {'poor', 'good'} or float
        Track quality or the constant A of eq. (25), rad·m.
    option : str
        The name given in errors about ``out_dir`` (``--out`` on the command line).

    Returns
    -------
    list of Path
        The files written, in figure order.

    Raises
    ------
    InputError
        For a bad format, figure name or vehicle, or when ``out_dir`` cannot
        be written (the :class:`OSError` is chained).
    """
    if fmt not in FORMATS:
        raise InputError("format", fmt, f"must be one of {', '.join(FORMATS)}")
    where = {"option": option, "replaceable": _is_figures, "kind": "a directory of railss figures"}
    names = _which(which)
    out = check_dir_target(out_dir, **where)
    # the working directory first: an unwritable location fails before any work
    with atomic_dir(out, **where) as tmp:
        figures = paper_figures(vehicle, which=names, track=track)
        with output_errors(option, out):
            _keep(out, tmp, {f"{name}.{fmt}" for name in figures})
            for name, fig in figures.items():
                save_figure(fig, tmp / f"{name}.{fmt}", format=fmt, dpi=dpi)
    return [Path(out_dir) / f"{name}.{fmt}" for name in figures]
