"""A self-contained HTML report on one vehicle: compute it, then write ``index.html`` and PNGs.

The report holds the vehicle parameters and the derived ones, the modal tables
and mode shapes of the rigid and the flexible carbody, Bode plots at the three
reference points, N_MV against speed and the model error, the critical points,
the other comfort indices (Sperling's Wz, the ISO 2631-1 and ISO 2631-4 a_w)
with the critical point by each, and the frequency-band breakdown of the
comfort index.  Every number comes
from the public API (:func:`railss.ride.comfort_index.comfort`,
:func:`railss.ride.comfort_index.comfort_profile`, :func:`railss.model.modal.modal_analysis`,
:func:`railss.ride.bands.band_breakdown`, :mod:`railss.ride.frequency`), the same calls
as ``railss comfort`` and ``railss modes``.

The report is written whole or not at all: it is built in a hidden temporary
directory next to the target and renamed into place at the end
(:func:`railss.io.output.atomic_dir`); on any error the temporary directory is
removed and the target is left as it was.

This module computes (:func:`compute_report`) and writes (:func:`write_report`);
the page is :func:`railss.report.html.report_html` and the figures are
:func:`railss.plots.report.report_figures`.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.figure import save_figure
from ..io.output import atomic_dir, check_dir_target, output_errors
from ..model.eom import POINT_NAMES
from ..model.modal import modal_analysis
from ..progress import progress_bar
from ..ride.bands import band_breakdown
from ..ride.comfort_index import ComfortResult, comfort
from ..ride.comfort_profile import comfort_profile
from ..ride.frequency import (
    acceleration_response,
    axle_response,
    default_frequencies,
    track_spectrum,
    weighting_response,
)
from ..ride.spectrum import check_spectrum_speed
from ..track.excitation import track_A
from ..track.spectra import as_speeds
from ..track.standard import track_spectrum as resolve_track
from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle
from .html import GENERATOR, report_html

__all__ = ["ReportData", "compute_report", "write_report"]

MODELS_SHOWN = ("flexible", "rigid")
"""The carbody models the report compares."""

WEIGHTINGS_SHOWN = ("en12299", "iso2631")
"""The comfort weightings drawn in the inputs figure."""

MAX_SPEEDS = 12
"""Most speeds in one report (each adds tables, profiles, band breakdowns and figures)."""

MAX_CURVE_SPEEDS = 2000
"""Most speeds on the N_MV and model-error curves."""

INDICES_SHOWN = ("nmv", "sperling", "iso2631-1", "iso2631-4")
"""The comfort indices of the indices table and figure
(:data:`railss.standards.indices.INDICES`)."""


@dataclass(frozen=True, eq=False)
class ReportData:
    """Everything the report shows, computed before anything is written.

    Parameters
    ----------
    vehicle : Vehicle
    speeds_kmh : tuple of float
        The speeds of the tables, the Bode plots and the band breakdown.
    curve_speeds_kmh : ndarray
        The speeds of the N_MV and model-error curves.
    track_A : float
    standard : str
    modes : dict of str to ModalResult
    table : ComfortResult
        N_MV at ``speeds_kmh``, both models, the three points.
    curve : ComfortResult
        The same on ``curve_speeds_kmh``.
    profiles : dict of (str, float) to ProfileResult
        N_MV(x) per (model, speed), with the true critical point.
    bands : dict of (str, float) to BandBreakdown
    responses : dict of float to dict of str to FrequencyResponseData
        Per speed, per model, the carbody acceleration per unit irregularity
        at the three points (:func:`railss.ride.frequency.acceleration_response`).
    axle_alone : dict of float to FrequencyResponseData
        Per speed, the flexible carbody's response to axle 1 alone.
    weighting : dict of str to FrequencyResponseData
        Wa·Wb of each standard of ``WEIGHTINGS_SHOWN`` on ``inputs_f_hz``.
    inputs_f_hz : ndarray
        Frequencies of ``weighting`` and ``track_spectra``, Hz.
    track_spectra : dict of float to ndarray
        Per speed, G(ω) of eq. (25) on ``inputs_f_hz``.
    indices : ComfortResult
        Every index of ``INDICES_SHOWN`` at the three points, both models, on
        the union of ``speeds_kmh`` and ``curve_speeds_kmh``.
    track : str
        The track as given (a name), or ``"eq. (23)"`` for a number A;
        ``track_A`` is NaN for a spectrum not of the eq. (23) form.
    controller : str or None
        The controller in the loop of the comfort tables, curves and
        profiles (its name), or None; the modes, frequency responses and
        band breakdown are the passive vehicle's.
    """

    vehicle: Vehicle
    speeds_kmh: tuple[float, ...]
    curve_speeds_kmh: np.ndarray
    track_A: float
    standard: str
    modes: dict
    table: ComfortResult
    curve: ComfortResult
    profiles: dict
    bands: dict
    responses: dict
    axle_alone: dict
    weighting: dict
    inputs_f_hz: np.ndarray
    track_spectra: dict
    indices: ComfortResult | None = None
    track: str = "poor"
    controller: str | None = None

    @property
    def models(self) -> tuple[str, ...]:
        """The carbody models shown, in order."""
        return tuple(self.modes)

    @cached_property
    def speed_tags(self) -> dict[float, str]:
        """File-name tag per speed, unique even for speeds equal to 6 digits (250, 250.0001)."""
        return {v: f"{i}_{v:g}kmh" for i, v in enumerate(self.speeds_kmh, 1)}


MIN_DPI, MAX_DPI = 30, 600
"""The resolutions of the report's figures, dots per inch (below 30 the text cannot be drawn)."""


def _speeds(speeds_kmh, name: str = "speeds_kmh", limit: int = MAX_SPEEDS) -> tuple[float, ...]:
    values = as_speeds(speeds_kmh, name=name)
    if not values:
        raise InputError(name, speeds_kmh, "must hold at least one speed")
    if len(values) > limit:  # before any work: the cost grows with the count
        raise InputError(name, f"{len(values)} speeds", f"at most {limit} in one report")
    return tuple(dict.fromkeys(values))


def compute_report(
    vehicle: Vehicle | None = None,
    speeds_kmh: float | Iterable[float] = 250.0,
    *,
    track="poor",
    standard: str = "en12299",
    curve_speeds_kmh: Sequence[float] | None = None,
    controller=None,
    controller_name: str | None = None,
    progress: bool | None = None,
) -> ReportData:
    """Compute every number and curve of the report (see :func:`write_report`).

    Parameters
    ----------
    vehicle, speeds_kmh, track, standard, curve_speeds_kmh, controller, controller_name, progress
        As for :func:`write_report`.

    Returns
    -------
    ReportData
    """
    vehicle = as_vehicle(vehicle)
    speeds = _speeds(speeds_kmh)
    for v in speeds:  # the band breakdown's spectrum, before any work
        check_spectrum_speed(vehicle, v, "speeds_kmh")
    A = resolve_track(track)
    if curve_speeds_kmh is None:
        top = max(300.0, *speeds)
        curve = np.unique(np.concatenate([np.arange(10.0, top + 1e-9, 5.0), speeds]))
    else:
        curve = np.array(_speeds(curve_speeds_kmh, "curve_speeds_kmh", MAX_CURVE_SPEEDS))
    with progress_bar(7, enabled=progress, desc="report", unit="step") as bar:
        return _compute(vehicle, speeds, A, track, standard, curve, controller,
                        controller_name, bar)  # fmt: skip


def _compute(vehicle, speeds, A, track, standard, curve, controller, name, bar) -> ReportData:
    """The report's numbers once the inputs are checked; ``bar`` moves once per step."""
    modes = {m: modal_analysis(vehicle, m) for m in MODELS_SHOWN}
    kw = {"track": A, "standard": standard}
    loop = {} if controller is None else {"controller": controller}
    bar.update()
    table = comfort(vehicle, list(speeds), models=list(MODELS_SHOWN), at=POINT_NAMES, **kw, **loop)
    curve_result = comfort(vehicle, curve.tolist(), models=list(MODELS_SHOWN), **kw, **loop)
    bar.update()
    every = np.union1d(curve, speeds).tolist()
    indices = comfort(vehicle, every, models=list(MODELS_SHOWN), index=INDICES_SHOWN, **kw, **loop)
    bar.update()
    profiles = {
        (m, v): comfort_profile(vehicle, v, model=m, **kw, **loop)
        for m in MODELS_SHOWN
        for v in speeds
    }
    bar.update()
    bands = {
        (m, v): band_breakdown(vehicle, v, model=m, modes=modes[m], **kw)
        for m in MODELS_SHOWN
        for v in speeds
    }
    bar.update()
    responses = {
        v: {m: acceleration_response(vehicle, v, model=m) for m in MODELS_SHOWN} for v in speeds
    }
    bar.update()
    alone = axle_response(vehicle, model=MODELS_SHOWN[0], axle=1)
    f_inputs = default_frequencies(0.1, 200.0, 800)
    weighting = {w: weighting_response(f_inputs, w) for w in WEIGHTINGS_SHOWN}
    spectra = {v: track_spectrum(f_inputs, v, A) for v in speeds}
    bar.update()
    if controller is not None and name is None:
        name = str(getattr(controller, "name", None) or "controller")
    return ReportData(
        vehicle, speeds, curve, track_A(A), standard, modes, table, curve_result, profiles, bands,
        responses, dict.fromkeys(speeds, alone), weighting, f_inputs, spectra, indices,
        track if isinstance(track, str) else "eq. (23)" if A.family == "ore-b176" else A.name,
        name,
    )  # fmt: skip


# ---------------------------------------------------------------- writing
def _render(data: ReportData, where: Path, dpi: int) -> dict[str, str]:
    """Save every figure of the report into ``where``; the file name of each by key."""
    import matplotlib.pyplot as plt

    from ..plots.report import report_figures

    figures: dict[str, str] = {}
    for key, fig in report_figures(data):
        name = f"{key}.png"
        if key in figures:  # pragma: no cover - a programming error, never user input
            plt.close(fig)
            raise RuntimeError(f"figure {name} would be written twice")
        try:
            save_figure(fig, where / name, dpi=dpi)
        finally:
            plt.close(fig)
        figures[key] = name
    return figures


def _is_report(path: Path) -> bool:
    index = path / "index.html"
    try:
        head = index.read_text(encoding="utf-8", errors="replace")[:2000]
    except OSError:
        return False
    return f'<meta name="generator" content="{GENERATOR}' in head


def write_report(
    out_dir: str | os.PathLike,
    vehicle: Vehicle | None = None,
    speeds_kmh: float | Iterable[float] = 250.0,
    *,
    track="poor",
    standard: str = "en12299",
    curve_speeds_kmh: Sequence[float] | None = None,
    dpi: int = 90,
    controller=None,
    controller_name: str | None = None,
    progress: bool | None = None,
) -> Path:
    """Write the HTML report ``index.html`` and its PNG figures into a directory.

    Parameters
    ----------
    out_dir : path
        Target directory.  Its parent must exist.  An existing empty directory
        or an earlier railss report there is replaced; anything else is refused.
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speeds_kmh : float or iterable of float
        Speeds of the tables, Bode plots, N_MV profiles and band breakdowns.
    track : {'poor', 'good'} or float
    standard : {'en12299', 'iso2631'}
    curve_speeds_kmh : sequence of float, optional
        Speeds of the N_MV and model-error curves (default 10 to 300 km/h in
        steps of 5, plus `speeds_kmh`).
    dpi : int
        Resolution of the figures, dots per inch, a whole number from
        :data:`MIN_DPI` to :data:`MAX_DPI`.
    controller : control.StateSpace, optional
        A controller in the loop (as for :func:`railss.ride.comfort_index.comfort`)
        of the summary, the N_MV tables, curves, indices and profiles; the
        modes, frequency responses and band breakdown stay passive.
    controller_name : str, optional
        How the page names the controller (its python-control name by default).
    progress : bool or None
        A progress bar on stderr; ``None``: when stderr is a terminal
        (:func:`railss.progress.progress_enabled`).

    Returns
    -------
    Path
        The report directory.

    Raises
    ------
    InputError
        For bad input, a target that is not a new or empty directory nor an
        earlier report, or a location that cannot be written (named ``--out``;
        the :class:`OSError` is chained).  Nothing is left behind.
    """
    from importlib.metadata import PackageNotFoundError, version

    try:
        ver = version("railss")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        ver = "unknown"
    whole = isinstance(dpi, int | np.integer) and not isinstance(dpi, bool)
    if not whole or not MIN_DPI <= dpi <= MAX_DPI:
        raise InputError("dpi", dpi, f"must be a whole number from {MIN_DPI} to {MAX_DPI}")
    where = {"option": "--out", "replaceable": _is_report, "kind": "a railss report"}
    out = check_dir_target(out_dir, **where)
    # the working directory first: an unwritable location fails before any work
    with atomic_dir(out, **where) as tmp:
        data = compute_report(
            vehicle, speeds_kmh, track=track, standard=standard,
            curve_speeds_kmh=curve_speeds_kmh, controller=controller,
            controller_name=controller_name, progress=progress,
        )  # fmt: skip
        with output_errors("--out", out):
            figures = _render(data, tmp, dpi)
            (tmp / "index.html").write_text(report_html(data, figures, ver), encoding="utf-8")
    return out
