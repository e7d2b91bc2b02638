r"""Critical-point studies: N_MV over a grid of parameters, speeds and tracks.

:func:`sweep` evaluates the comfort index N_MV (eq. 29) for every *case* of a
grid (:func:`railss.studies.cases.make_cases`, the Cartesian product of swept values),
for each model and each reference point, and reports

* N_MV and the weighted r.m.s. acceleration per case × model × point (a long
  table, one row each);
* the critical point per case × model: the largest N_MV among the reference
  points (the paper's notion, Figs. 2, 5, 6) and the maximum of N_MV(x) along
  the whole carbody, located by :func:`railss.ride.comfort_index.profile_max`;
* the model error of Fig. 3, :math:`(N_{flex} - N_{rigid}) / N_{flex}`, per
  point, when both models are evaluated;
* with ``index=``, the other comfort indices of :data:`railss.standards.indices.INDICES`
  (Sperling's Wz, the ISO 2631 a_w, the VDV) per row and the critical point by
  each: one more covariance per model and weighting.

The result is a :class:`railss.studies.result.SweepResult`.  Each case costs one
covariance Σ of the carbody coordinates per model (the speeds of one vehicle in
one call of ``railss.covariance.batched.covariance_batch``); the reference points and
the whole profile are quadratic forms of Σ.

A case whose vehicle is not physical (for instance ``a_b >= a_c``) or whose
evaluation fails records the error in its rows; the other cases complete.

The cases run in chunks on a :class:`railss.engine.Engine` (serially, through
any :class:`concurrent.futures.Executor`, or on Dask); the results are
identical to the serial run, in the same order.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import replace

from ..covariance.stacked import case_cost
from ..engine import Engine
from ..errors import InputError
from ..progress import progress_enabled
from ..ride.comfort_index import METHODS, _resolve_indices
from ..standards.weighting import check_standard
from ..track.standard import track_spectrum
from ..vehicle.carbody import carbody_points
from ..vehicle.params import Vehicle
from .cases import ALIASES, CaseTable, axis_items, check_equipment_axes, grid_axes
from .chunks import BATCH, DEFAULT_PROFILE_POINTS, Study, _pair, _run_chunk
from .result import SweepResult
from .robust import robust_sweep

__all__ = ["sweep"]


# ------------------------------------------------------------- the sweep
def sweep(
    axes: Mapping[str, Iterable[float]] | Iterable[tuple[str, Iterable[float]]] | None = None,
    vehicle: Vehicle | None = None,
    *,
    speeds_kmh: float | Iterable[float] | None = None,
    models: str | Iterable[str] = "both",
    at=None,
    x=None,
    track="poor",
    n_profile: int | None = DEFAULT_PROFILE_POINTS,
    method: str = "covariance",
    standard: str = "en12299",
    index: str | Iterable[str] = "nmv",
    duration: float | None = None,
    engine: Engine | None = None,
    controller=None,
    actuator=None,
) -> SweepResult:
    """Evaluate N_MV (eq. 29), and any other comfort index, over a grid of cases.

    Parameters
    ----------
    axes : mapping or sequence of (name, values)
        The swept names and values; the grid is their Cartesian product, the
        first axis outermost (see :func:`railss.studies.cases.make_cases`).
    vehicle : Vehicle, optional
        The base vehicle (Table 1 by default); each case changes its swept
        parameters with :meth:`Vehicle.replace`.
    speeds_kmh : float or iterable of float, optional
        Speeds when ``speed_kmh`` is not an axis (innermost; default 250 km/h).
        Not allowed together with a ``speed_kmh`` axis.
    models : str or iterable of str
        ``both`` (default, gives the model error), ``flexible`` or ``rigid``.
    at, x
        Reference points, as for :func:`railss.ride.comfort_index.comfort` (default: the
        three named points).
    track : str, float or TrackSpectrum
        Track when ``track_A`` is not an axis: a name, A or a spectrum, as for
        :func:`railss.ride.comfort_index.comfort` (FRA: the integral method).
    n_profile : int or None
        Grid points for the maximum of N_MV(x) along the carbody; ``None`` or
        0 skips it (x_max and N_max are then NaN).
    method, standard
        As for :func:`railss.ride.comfort_index.comfort`.
    index : str or iterable of str
        Comfort indices, as for :func:`railss.ride.comfort_index.comfort`; each
        other than ``nmv`` adds a column (``Wz``, ``a_w_iso2631_1``, ...) and
        the critical point by it (``critical_Wz``, ...), from one more
        covariance per case, model and weighting.  With ``controller``, only
        ``nmv`` (and ``standard`` only ``en12299``).
    duration : float, optional
        Run length T, s, of the vibration dose value; giving it adds ``vdv``
        (not with ``controller``).
    engine : Engine, optional
        Where the cases run, in chunks (:class:`railss.engine.Engine`:
        serially, on an executor or on Dask, with or without a progress bar);
        by default serially in this process, with a progress bar when stderr
        is a terminal (:func:`railss.progress.progress_enabled`); with
        ``controller``, the cases run serially here.
    controller : LTI system or ScheduledController, optional
        Judge this controller (or schedule) over the vehicle axes instead:
        :func:`railss.studies.robust.robust_sweep` (a row per case, speed and
        model with N_MV, the force, the least damping ratio and a status; an
        unstable case is a row, not an exception).
    actuator : None, float, Actuator or LTI system, optional
        Actuator dynamics, with ``controller``.

    Returns
    -------
    SweepResult
        Identical, in value and order, whatever the execution engine; a
        :class:`railss.studies.robust.RobustResult` with ``controller``.

    Raises
    ------
    InputError
        Naming the argument at fault: ``axes`` of the wrong kind, an axis
        (``param``) or value that :func:`railss.studies.cases.make_cases`
        refuses, ``speeds_kmh``, ``at``, ``x``, ``index``, ``controller``
        (not an LTI system, non-finite, ...) and so on; a vehicle that is not
        physical is recorded in its case instead.
    """
    if controller is not None:
        _robust_options(index, duration, standard, engine)
        return robust_sweep(
            axes, vehicle, controller=controller, speeds_kmh=250.0 if speeds_kmh is None else
            speeds_kmh, models=models, at=at, x=x, track=track, method=method,
            n_profile=n_profile or 265, actuator=actuator,
        )  # fmt: skip
    study = Study(
        vehicle=vehicle,
        models=models,
        at=at,
        x=x,
        n_profile=n_profile,
        method=method,
        standard=standard,
        index=index,
        duration=duration,
    )
    track = track_spectrum(track)
    axes = axis_items(axes)  # read twice: for the grid and for the swept names
    raw = [a[0] for a in axes if _pair(a) and isinstance(a[0], str)]
    if not any(ALIASES.get(n, n) == "track_A" for n in raw):  # one track for every case
        integral = track.method == "integral" and isinstance(method, str) and method in METHODS
        method = "integral" if integral else method
        study = replace(study, method=method, track=track)
    full_axes = grid_axes(axes, speeds_kmh=speeds_kmh, track=track)
    table = CaseTable.from_axes(full_axes)
    check_equipment_axes(study.vehicle, table.names)  # an item the base lacks: refused now
    if "L" not in table.names:  # positions against L now; per case when L is swept
        carbody_points(study.vehicle, None, study.x)
    if engine is None:  # a bar when stderr is a terminal (railss.progress)
        engine = Engine(progress=progress_enabled())
    elif not isinstance(engine, Engine):
        raise InputError("engine", engine, "must be a railss.engine.Engine")
    cost = case_cost(full_axes, study)  # tasks of at least MIN_TASK_SECONDS of work
    blocks = engine.map(_run_chunk, table, args=(study,), desc="sweep", align=BATCH, cost=cost)
    return study._result(full_axes, table, blocks)


def _robust_options(index, duration, standard, engine) -> None:
    """Refuse, with ``controller``, an option the robustness sweep does not take."""
    names, duration = _resolve_indices(index, duration)
    rule = "is not taken with controller: a robustness sweep gives N_MV by en12299"
    if duration is not None:
        raise InputError("duration", duration, rule)
    if names != ("nmv",):
        raise InputError("index", index, rule)
    if check_standard(standard) != "en12299":
        raise InputError("standard", standard, rule)
    if engine is not None and not isinstance(engine, Engine):
        raise InputError("engine", engine, "must be a railss.engine.Engine")
