r"""The vertical comfort index N_MV (eq. 29) and the other comfort indices anywhere on the carbody.

Under the paper's Gaussian assumption

.. math::  N_{MV}(x) = 6\,\Phi^{-1}(0.95)\,\sigma_{a_w}(x),

where :math:`\sigma_{a_w}` is the r.m.s. of the Wa·Wb-weighted vertical
acceleration at position ``x``.  This is *not* EN 12299's time-domain N_MV (the
95th percentile of 5-s r.m.s. values); see :mod:`railss.timedomain.run` for that.

Two methods give ``σ²``:

* ``method="covariance"`` (default): the exact covariance of the weighted
  carbody-coordinate accelerations with the axle delays (residue form of the
  lagged cross-covariances, :func:`railss.covariance.spectral.covariance_residue`);
* ``method="integral"``: the direct, error-controlled frequency integral of
  eq. (29), the reference (:func:`railss.covariance.integral.covariance_integral`).

Either gives the covariance matrix Σ of the carbody coordinates once per
(speed, model, weighting); the variance at any ``x`` is the quadratic form
``phi(x) Σ phi(x)ᵀ`` of the mode shapes, so a whole profile costs little more
than one point.

The other comfort indices of :data:`railss.standards.indices.INDICES` (Sperling's Wz,
the ISO 2631-1 and ISO 2631-4 a_w, the vibration dose value) are each a
function of the r.m.s. of the acceleration through their own weighting:
``comfort(..., index=[...])`` computes one Σ per weighting they need, by the
same method, exactly.  The result objects are in :mod:`railss.ride.comfort_result`.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

from ..active.actuator_columns import ActuatorColumns
from ..active.closedloop import closed_loop_of
from ..active.looppoints import loop_point_batch
from ..active.schedule import ScheduledController, controller_at, controller_groups
from ..covariance.batched import covariances, point_variance_batch
from ..covariance.profile import point_variances
from ..covariance.spectral import SpectralModel, spectral_of
from ..engine import Engine
from ..errors import InputError
from ..model.eom import carbody_points, resolve_models
from ..model.prepared import PreparedModel, prepare
from ..model.sensitivity import check_parameters
from ..standards.indices import INDICES, _check_duration, check_indices
from ..standards.weighting import check_standard
from ..track.excitation import track_A
from ..track.spectra import as_speeds, check_speed
from ..track.standard import track_spectrum
from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle
from .comfort_gradient import with_design
from .comfort_result import COMFORT_COLUMNS, ComfortResult, ComfortRow, frozen_array, join_results
from .comfort_row import _data_frame as _data_frame  # railss.studies.result uses it

__all__ = [
    "COMFORT_COLUMNS",
    "METHODS",
    "PHI_95",
    "ComfortResult",
    "ComfortRow",
    "carbody_covariance",
    "comfort",
    "covariance_of",
    "model_error",
    "n_mv",
]

PHI_95 = 1.6448536269514722
"""Φ⁻¹(0.95), the 95 % quantile of the standard normal distribution (eq. 29)."""

METHODS = ("covariance", "integral", "lyapunov")
"""The ways to compute the variance of the weighted acceleration (see above)."""


def model_error(n_flexible, n_rigid):
    """Model error of Fig. 3: ``(N_flexible - N_rigid) / N_flexible``.

    Parameters
    ----------
    n_flexible : float or array_like
        N_MV (eq. 29) of the flexible-carbody model.
    n_rigid : float or array_like
        N_MV of the rigid-carbody model at the same points and speeds.

    Returns
    -------
    ndarray
        The relative error of the rigid model, broadcast over the inputs.
    """
    n_flexible = np.asarray(n_flexible, dtype=float)
    return (n_flexible - np.asarray(n_rigid, dtype=float)) / n_flexible


def n_mv(variance):
    """N_MV = 6 Φ⁻¹(0.95) sqrt(variance) of the weighted acceleration (eq. 29).

    Parameters
    ----------
    variance : float or array_like
        Variance σ² of the Wa·Wb-weighted vertical acceleration, (m/s²)².

    Returns
    -------
    float or ndarray
        The comfort index N_MV (Gaussian definition), same shape.
    """
    return 6 * PHI_95 * np.sqrt(variance)


def _check_method(method: str) -> str:
    if not isinstance(method, str) or method not in METHODS:
        raise InputError("method", method, f"must be one of {', '.join(METHODS)}")
    return method


def carbody_covariance(
    vehicle: Vehicle,
    speed_kmh: float,
    *,
    model: str = "flexible",
    track="poor",
    method: str = "covariance",
    standard: str = "en12299",
) -> np.ndarray:
    """Covariance Σ of the weighted accelerations of the carbody coordinates.

    The weighted acceleration at ``x`` is ``phi(x)·y`` with
    ``phi = carbody_shape(vehicle, x)``, so its variance is ``phi Σ phiᵀ``.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (Table 1 values by default in :class:`railss.vehicle.params.Vehicle`).
    speed_kmh : float
        Running speed, km/h, 0.001 <= v <= 600.
    model : {'flexible', 'rigid'}
        Carbody model.
    track, method
        As for :func:`comfort`.
    standard : {'en12299', 'iso2631'}
        Weighting Wb variant.

    Returns
    -------
    ndarray, shape (nc, nc)
        nc = 4 for the flexible carbody (z_c, theta_c, T_2, T_3), 2 for rigid.
    """
    return covariance_of(prepare(as_vehicle(vehicle), model), speed_kmh, track, method, standard)


def covariance_of(pm: PreparedModel, speed_kmh: float, track, method: str, standard: str):
    """:func:`carbody_covariance` of a prepared model.

    Parameters
    ----------
    pm : PreparedModel
    speed_kmh, track, method, standard
        As for :func:`carbody_covariance`.

    Returns
    -------
    ndarray, shape (nc, nc)
    """
    V = check_speed(speed_kmh) / 3.6
    spec = track_spectrum(track)
    sm = spectral_of(pm, check_standard(standard))
    return covariances(sm, np.array([V]), spec, _track_method(method, spec))[0]


def _track_method(method: str, spec) -> str:
    """The method for this track: the integral for a spectrum without a rational factor."""
    return "integral" if _check_method(method) and spec.method == "integral" else method


def _resolve_indices(index, duration) -> tuple[tuple[str, ...], float | None]:
    """The checked index names and run length; a ``duration`` adds ``vdv``."""
    names = check_indices(index)
    if duration is not None:
        duration = _check_duration(duration)
        if "vdv" not in names:
            names = (*names, "vdv")
    elif "vdv" in names:
        raise InputError("duration", "not given", "is required by the index vdv (run length T, s)")
    return names, duration


def _weightings(standard: str, names: Sequence[str]) -> tuple[str, ...]:
    """``standard`` (N_MV and a_w_rms) first, then each other index's weighting, once."""
    others = (INDICES[n].weighting for n in names if n != "nmv")
    return tuple(dict.fromkeys([standard, *others]))


def _point_variances(
    sm: SpectralModel, speeds: Sequence[float], phi: np.ndarray, A, method: str
) -> np.ndarray:
    """Variances at the points ``phi`` for one spectral model: shape (len(speeds), P)."""
    V = np.array(speeds) / 3.6
    if method == "covariance":  # the variances at the points only, batched
        var = point_variance_batch(sm, V, A, phi)
    else:
        var = point_variances(covariances(sm, V, A, method), phi)
    bad = ~(np.isfinite(var) & (var >= 0)).all(axis=1)
    if bad.any():
        v = speeds[int(np.argmax(bad))]
        raise InputError("vehicle", "parameters", f"give a non-finite N_MV at {v:g} km/h")
    return var


def _index_columns(
    var: dict[str, np.ndarray], standard: str, names: Sequence[str], duration: float | None
) -> dict[str, np.ndarray]:
    """The value columns of one model from the variances of each weighting (``var[weighting]``).

    Returns
    -------
    dict of str to ndarray, shape (len(speeds), P)
        ``N_MV`` (eq. 29), ``a_w_rms``, then the column of each other index.
    """
    sigma = {w: np.sqrt(v) for w, v in var.items()}
    out = {"N_MV": n_mv(var[standard]), "a_w_rms": sigma[standard]}
    for n in names:
        if n != "nmv":
            out[INDICES[n].column] = INDICES[n].value(sigma[INDICES[n].weighting], duration)
    return out


def _result(speeds, models, points, columns, method, A, names, duration, actuators=None):
    """The :class:`ComfortResult` of the value columns of each model (``columns[model]``)."""
    if len(models) == 1:  # a view with a leading axis, no copy
        data = {c: frozen_array(a[None]) for c, a in columns[models[0]].items()}
    else:
        data = {
            c: frozen_array(np.stack([columns[m][c] for m in models])) for c in columns[models[0]]
        }
    at = tuple((label, float(x)) for label, x in points)
    return ComfortResult._of_arrays(speeds, models, at, data, method, A, names, duration, actuators)


def comfort(
    vehicle: Vehicle | None = None,
    speeds_kmh: float | Iterable[float] = 250.0,
    *,
    models: str | Iterable[str] = "flexible",
    at=None,
    x=None,
    track="poor",
    method: str = "covariance",
    standard: str = "en12299",
    index: str | Iterable[str] = "nmv",
    duration: float | None = None,
    engine: Engine | None = None,
    controller=None,
    suspension: bool = False,
    profile: bool = False,
    gradient=None,
    controller_gradient=None,
    actuator=None,
) -> ComfortResult:
    """N_MV (eq. 29), the weighted r.m.s. acceleration and other comfort indices per point.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speeds_kmh : float or iterable of float
        Speeds, km/h, each 0.001 <= v <= 600.
    models : str or iterable of str
        ``flexible``, ``rigid``, or both (``"both"`` is accepted too).
    at : iterable of str, optional
        Named points ``front``, ``centre``, ``rear``.
    x : iterable of float, optional
        Positions from the front end, m (0 <= x <= L).  With neither ``at``
        nor ``x``, the three named points.
    track : str, float or TrackSpectrum
        A name of :data:`railss.track.spectra.TRACK_SPECTRA` (``poor``, ``good``: aliases),
        the A > 0 of eq. (23), rad·m, or a spectrum (see docs/tracks.rst).
    method : {'covariance', 'integral', 'lyapunov'}
        ``covariance`` is exact and fast; ``integral`` is the direct frequency
        integral (the reference); ``lyapunov`` is the state-space form of the
        covariance method.  Every index is computed by this method.  A track
        without a rational factor (FRA, a measured estimate) takes ``integral``.
    standard : {'en12299', 'iso2631-4', 'iso2631-1', 'sperling'}
        Weighting of N_MV and ``a_w_rms`` (EN 12299's Wa·Wb by default).
    index : str or iterable of str
        Comfort indices of :data:`railss.standards.indices.INDICES`: one name, a list
        or a comma-separated string (``"nmv,sperling"``).  N_MV is always in
        the rows; each other index is in ``row.indices`` under its name, from
        the r.m.s. through its own weighting.
    duration : float, optional
        Run length T, s, of the vibration dose value; giving it adds ``vdv``
        (which needs it).
    engine : Engine, optional
        Spread the (model, speed) pairs over a :class:`railss.engine.Engine`
        (an executor or Dask).  By default, and with a serial engine, the
        work runs in this process; the rows are the same in every case, in
        the same (model, speed, point) order.
    controller : control.StateSpace or control.TransferFunction, optional
        A controller in the loop, wired by its signal names
        (:func:`railss.active.closedloop.closed_loop`),
        on any track (the method of :func:`railss.track.excitation.closed_loop_track`): the
        result then holds the actuator table too; it runs here, not on ``engine``.
    suspension : bool
        Also the r.m.s. of the suspension outputs (``d_sec``, ``d_prim``,
        ``Q_dyn``, ``Q_ratio``; :mod:`railss.covariance.suspension`), exact,
        in :attr:`ComfortResult.suspension`; in closed loop with a controller.
    profile : bool
        Also the maximum of N_MV along the whole carbody per (model, speed),
        in :attr:`ComfortResult.profile`.
    gradient : str or iterable of str, optional
        Vehicle parameters (:data:`railss.model.sensitivity.PARAMETERS`): each
        row gets ``gradient = {name: dN_MV/dp}`` (and ``index_gradient`` for
        the other indices), the suspension and profile rows likewise; exact
        (:mod:`railss.ride.comfort_gradient`).
    controller_gradient : mapping, optional
        ``{name: (dA_k, dB_k, dC_k, dD_k)}``: derivatives of the controller's
        realization with respect to its own parameters, differentiated too.
        A :class:`railss.active.schedule.ScheduledController` closes the loop
        at each speed with the controller its rule gives.
    actuator : None, float, Actuator or LTI system, optional
        Actuator dynamics (:mod:`railss.active.actuator`; a number is the
        first-order lag's bandwidth in Hz): each force follows the
        controller's command through it.

    Returns
    -------
    ComfortResult
        One row per (model, speed, point), models outermost.
    """
    vehicle = as_vehicle(vehicle)
    models = resolve_models(models)
    speeds = as_speeds(250.0 if speeds_kmh is None else speeds_kmh)
    for name, flag in (("suspension", suspension), ("profile", profile)):
        if not isinstance(flag, bool | np.bool_ | int | np.integer) or flag not in (0, 1):
            raise InputError(name, flag, "must be True or False")
    if isinstance(gradient, np.ndarray):  # checked once, as a list (no truth value)
        gradient = check_parameters(gradient)
    if controller_gradient is not None and not isinstance(controller_gradient, Mapping):
        rule = "must be a mapping of names to four arrays (dA_k, dB_k, dC_k, dD_k)"
        raise InputError("controller_gradient", controller_gradient, rule)
    points = carbody_points(vehicle, at, x)
    spec = track_spectrum(track)
    A = track_A(spec)  # NaN for a spectrum of another form
    method = _track_method(method, spec)
    standard = check_standard(standard)
    names, duration = _resolve_indices(index, duration)
    if suspension or profile or gradient is not None or controller_gradient:
        if isinstance(controller, ScheduledController):
            rule = "takes no suspension, profile or gradient yet: give one LTI controller"
            raise InputError("controller", "a ScheduledController", rule)
        if controller is None and method == "covariance" and actuator is None and engine is None:
            design = (suspension, profile, gradient, None, controller_gradient)
            # the values from the variances the gradients are computed with: computed once

            def rows_of(model, var):
                return _index_columns(var, standard, names, duration)

            at = tuple((label, float(xm)) for label, xm in points)  # no value arrays yet
            empty = ComfortResult._of_arrays(speeds, models, at, {}, method, A, names, duration)
            return with_design(empty, vehicle, models, speeds, points, spec, standard, *design,
                               rows_of=rows_of)  # fmt: skip
        if controller is not None:
            controller = controller_at(controller, None, actuator)
        result = comfort(
            vehicle, speeds, models=models, at=at, x=x, track=spec, method=method,
            standard=standard, index=names, duration=duration, engine=engine,
            controller=controller,
        )  # fmt: skip
        design = (suspension, profile, gradient, controller, controller_gradient)
        return with_design(result, vehicle, models, speeds, points, spec, standard, *design)
    if controller is not None:
        options = (vehicle, speeds, models, points, spec, method, standard, names, duration)
        return _comfort_closed_loop(*options, controller, actuator)
    if actuator is not None:
        raise InputError("actuator", actuator, "needs a controller (the passive vehicle has none)")
    if engine is not None:
        if not isinstance(engine, Engine):
            raise InputError("engine", engine, "must be a railss.engine.Engine")
        work = [(m, v) for m in models for v in speeds]
        options = (vehicle, at, x, spec, method, standard, names, duration)
        chunks = engine.map(_comfort_chunk, work, args=(options,), desc="comfort")
        return join_results(list(itertools.chain.from_iterable(chunks)))
    xs = np.array([p[1] for p in points])
    columns = {}
    for model in models:
        pm = prepare(vehicle, model)
        phi = pm.shapes(xs)
        var = {
            w: _point_variances(spectral_of(pm, w), speeds, phi, spec, method)
            for w in _weightings(standard, names)
        }
        columns[model] = _index_columns(var, standard, names, duration)
    return _result(speeds, models, points, columns, method, A, names, duration)


def _comfort_closed_loop(
    vehicle, speeds, models, points, spec, method, standard, names, dur, K, act
):
    """:func:`comfort` with a controller in the loop, on any track: rows and actuator table.

    A schedule closes the loop at each speed with its controller (speeds that
    share one are computed together); the rows keep the order of ``speeds``.
    """
    xs, V, columns, blocks = np.array([p[1] for p in points]), np.array(speeds) / 3.6, {}, []
    groups = controller_groups(K, speeds, act)
    if len(groups) == 1:  # one controller at every speed, in order: slices, no index lists
        groups = [(groups[0][0], slice(None))]
    for model in models:
        pm = prepare(vehicle, model)
        phi = pm.shapes(xs)
        var = {}
        found: list = []  # (speed indices, actuator names, actuator covariances) per group
        for w in _weightings(standard, names):
            var[w] = np.empty((len(speeds), len(phi)))
            for Kv, idx in groups:
                cl = closed_loop_of(pm, Kv, standard=w)
                # its speeds at once, the entries the rows read only
                var[w][idx], aux = loop_point_batch(cl, V[idx], spec, phi, method)
                if w == standard:
                    found.append((idx, tuple(cl.actuators), aux))
        columns[model] = _index_columns(var, standard, names, dur)
        blocks += _actuator_blocks(model, speeds, found)
    table = ActuatorColumns(blocks)
    return _result(speeds, models, points, columns, method, track_A(spec), names, dur, table)


def _actuator_blocks(model: str, speeds: Sequence[float], found: list) -> list[tuple]:
    """The actuator blocks of one model in the order of ``speeds`` (a schedule's groups merged)."""
    if len(found) == 1:  # every speed, in order
        return [(model, speeds, *found[0][1:])]
    if len({acts for _, acts, _ in found}) == 1:  # one set of actuators: one block
        aux = np.empty((len(speeds), *found[0][2].shape[1:]))
        for idx, _, a in found:
            aux[idx] = a
        return [(model, speeds, found[0][1], aux)]
    by_speed: list = [None] * len(speeds)  # another set of actuators per group: a block per speed
    for idx, acts, a in found:
        for n, i in enumerate(idx):
            by_speed[i] = (model, [speeds[i]], acts, a[n : n + 1])
    return by_speed


def _comfort_chunk(options: tuple, work: Sequence[tuple[str, float]]) -> list[ComfortResult]:
    """The results of :func:`comfort` for a chunk of (model, speed) pairs, serially, by model."""
    vehicle, at, x, spec, method, standard, names, duration = options
    parts: list[ComfortResult] = []
    for model, group in itertools.groupby(work, key=lambda pair: pair[0]):
        speeds = [v for _, v in group]
        result = comfort(
            vehicle, speeds, models=model, at=at, x=x, track=spec, method=method,
            standard=standard, index=names, duration=duration,
        )  # fmt: skip
        parts.append(result)
    return parts
