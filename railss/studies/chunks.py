"""One chunk of a sweep: N_MV at the points and the profile maximum of each case.

A chunk's new vehicles are prepared together, batch by batch.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from ..active.closedloop import ClosedLoop, closed_loop_of
from ..active.controllers import skyhook
from ..active.loopbatch import loop_covariance_batch
from ..covariance.batched import covariances as _covariances
from ..covariance.profile import point_variances
from ..covariance.spectral import spectral_of
from ..covariance.stacked import fill_stacked
from ..errors import InputError
from ..model.eom import resolve_models
from ..model.prepared import PreparedModel, new_model, prepare
from ..ride.comfort_index import METHODS, _resolve_indices, _weightings, n_mv
from ..ride.comfort_profile import profile_max_of
from ..standards.indices import INDICES
from ..standards.weighting import check_standard
from ..track.standard import TrackSpectrum
from ..vehicle.argument import as_vehicle
from ..vehicle.carbody import POINT_NAMES, carbody_points
from ..vehicle.params import Vehicle
from .cases import CaseTable, _is_0d, _vehicles, real_number
from .result import SweepResult

__all__ = ["BATCH", "DEFAULT_PROFILE_POINTS", "Study"]


DEFAULT_PROFILE_POINTS = 265
"""Grid points of the profile N_MV(x) whose maximum each case locates."""

BATCH = 256
"""Cases evaluated together: the grid is cut into batches at multiples of this index.

Chunks are whole batches, so every engine evaluates the same batches and the
results do not depend on where the chunk boundaries fall.
"""


# --------------------------------------------------------------- one chunk
@dataclass(frozen=True, kw_only=True)
class Study:
    """What every case of a sweep evaluates: immutable, validated, small to ship to workers.

    Parameters
    ----------
    vehicle : Vehicle, optional
        The base vehicle (Table 1 by default); each case changes its swept
        parameters.
    models : str or iterable of str
        ``both`` (default), ``flexible`` or ``rigid``; stored as a tuple.
    at, x
        Reference points, as for :func:`railss.ride.comfort_index.comfort`; stored
        as tuples (``None``: the three named points).
    n_profile : int or None
        Grid points for the maximum of N_MV(x) along the carbody; ``None`` or
        0 skips it.
    method, standard
        As for :func:`railss.ride.comfort_index.comfort`.
    index : str or iterable of str
        Comfort indices, as for :func:`~railss.studies.sweep.sweep`; stored as the tuple of
        checked names (``vdv`` added with a `duration`).
    duration : float, optional
        Run length T, s, of the vibration dose value.
    track : TrackSpectrum, optional
        The track of every case when ``track_A`` is not swept (None: each
        case's A of eq. (23)).

    Raises
    ------
    InputError
        For a bad value.
    """

    vehicle: Vehicle | None = None
    models: tuple[str, ...] | str = "both"
    at: tuple[str, ...] | None = None
    x: tuple[float, ...] | None = None
    n_profile: int | None = DEFAULT_PROFILE_POINTS
    method: str = "covariance"
    standard: str = "en12299"
    index: tuple[str, ...] | str = "nmv"
    duration: float | None = None
    track: TrackSpectrum | None = None

    def __post_init__(self) -> None:
        vehicle = as_vehicle(self.vehicle)
        n_profile = 0 if self.n_profile is None else self.n_profile
        if (
            isinstance(n_profile, bool)
            or not isinstance(n_profile, int)
            or n_profile in (1, 2)
            or not 0 <= n_profile <= 1_000_000
        ):
            rule = "must be None, 0 or a whole number from 3 to 1000000"
            raise InputError("n_profile", n_profile, rule)
        at, x = self.at, self.x
        if at is not None and (not isinstance(at, Iterable) or _is_0d(at)):  # no list
            carbody_points(vehicle, at, None)  # refused as by comfort
        at = None if at is None else ((at,) if isinstance(at, str) else tuple(at))
        x = None if x is None else tuple(real_number("x", v) for v in np.atleast_1d(x).tolist())
        if not isinstance(self.method, str) or self.method not in METHODS:
            raise InputError("method", self.method, f"must be one of {', '.join(METHODS)}")
        index, duration = _resolve_indices(self.index, self.duration)
        fields = {
            "index": index,
            "duration": duration,
            "vehicle": vehicle,
            "models": resolve_models(self.models),
            "standard": check_standard(self.standard),
            "n_profile": int(n_profile),
            "at": at,
            "x": x,
        }
        for name, value in fields.items():
            object.__setattr__(self, name, value)
        if not self.labels:
            raise InputError("at" if at is not None else "x", [], "needs at least one point")
        carbody_points(vehicle, at, None)  # validate the names now
        for v in x or ():
            if not v >= 0:
                raise InputError("x", v, "must satisfy 0 <= x <= L")

    @property
    def extra(self) -> tuple[str, ...]:
        """The comfort indices other than ``nmv``, in order."""
        return tuple(n for n in self.index if n != "nmv")

    @property
    def weightings(self) -> tuple[str, ...]:
        """The weightings of the other indices, other than :attr:`standard`, once each."""
        return _weightings(self.standard, self.index)[1:]

    @property
    def labels(self) -> tuple[str, ...]:
        """The point labels, in the order of the results."""
        at = POINT_NAMES if self.at is None and self.x is None else self.at
        return (*(at or ()), *(f"x={v:g}" for v in (self.x or ())))

    def run(self, cases: CaseTable, axes=None) -> SweepResult:
        """Evaluate consecutive cases of a grid, serially in this process.

        Parameters
        ----------
        cases : CaseTable
            The cases (any slice of a grid's table).
        axes : sequence of (name, values), optional
            The axes of the grid, for the result (default: none).

        Returns
        -------
        SweepResult
            The cases' results; ``case`` is the index in the whole grid.
        """
        return self._result(tuple(axes or ()), cases, [_run_chunk(self, cases)])

    def _result(self, axes, table: CaseTable, blocks: list[_Block]) -> SweepResult:
        """The :class:`SweepResult` of the chunks' blocks, joined in order."""
        n_models, n_points = len(self.models), len(self.labels)
        if blocks:
            joined = [np.concatenate([getattr(b, f) for b in blocks]) for f in _FIELDS]
        else:
            joined = [np.empty((0, n_points)), *(np.empty((0, n_models, n_points)),) * 2]
            joined += [np.empty((0, n_models))] * 2
        errors = {k: v for b in blocks for k, v in b.errors.items()}
        shape = (0, n_models, n_points)
        values = {
            n: np.concatenate([b.indices[n] for b in blocks]) if blocks else np.empty(shape)
            for n in self.extra
        }
        return SweepResult(
            axes, table, self.models, self.labels, *joined, errors, self.method, self.standard,
            self.index, self.duration, values,
        )  # fmt: skip


_FIELDS = ("x_m", "N_MV", "a_w_rms", "x_max", "N_max")


@dataclass(frozen=True, eq=False)
class _Block:
    """Results of consecutive cases as arrays (see :class:`SweepResult`)."""

    x_m: np.ndarray  # (n, n_points)
    N_MV: np.ndarray  # (n, n_models, n_points)
    a_w_rms: np.ndarray
    x_max: np.ndarray  # (n, n_models)
    N_max: np.ndarray
    errors: dict  # grid index -> message
    indices: dict  # other index -> (n, n_models, n_points)


def _message(exc: Exception) -> str:
    if isinstance(exc, ArithmeticError):
        return f"{type(exc).__name__}: {exc}"
    return str(exc)  # railss input errors, numpy LinAlgError


def _run_chunk(spec: Study, table: CaseTable) -> _Block:
    """Evaluate consecutive cases, batch by batch (batches at multiples of :data:`BATCH`)."""
    n, n_models = len(table), len(spec.models)
    n_points = len(spec.labels)
    nan = math.nan
    block = _Block(
        np.full((n, n_points), nan),
        np.full((n, n_models, n_points), nan),
        np.full((n, n_models, n_points), nan),
        np.full((n, n_models), nan),
        np.full((n, n_models), nan),
        {},
        {name: np.full((n, n_models, n_points), nan) for name in spec.extra},
    )
    lo = 0
    while lo < n:
        hi = min(n, (table.start + lo) // BATCH * BATCH + BATCH - table.start)
        with np.errstate(all="ignore"):  # non-finite results are reported, not warned
            _run_batch(spec, table[lo:hi], block, lo)
        lo = hi
    return block


class _Errors(dict):
    """Row -> (model number, message); a case reports the failure of its first model."""

    def add(self, rows, m: int, message: str) -> None:
        for i in rows:
            if i not in self or m < self[i][0]:
                self[i] = (m, message)


def _degenerate(model: str, var: np.ndarray) -> str:
    return (
        f"non-finite result for the {model} carbody (variance "
        f"{', '.join(f'{v:.4g}' for v in var)}): the case is numerically degenerate"
    )


def _pair(item) -> bool:
    return isinstance(item, tuple | list) and len(item) == 2


def _runs(table: CaseTable) -> list[tuple[int, int]]:
    """``(lo, hi)`` of the runs of consecutive cases with one vehicle and one track."""
    keys = np.column_stack([table.settings, table.track_A])
    cut = (np.flatnonzero(np.any(keys[1:] != keys[:-1], axis=1)) + 1).tolist()
    return list(zip([0, *cut], [*cut, len(table)], strict=True))


def _prepare(pm: PreparedModel, standard: str, C: float | None):
    """The speed-independent part of a case: the vehicle's, or its closed loop with skyhook C."""
    if C is None:
        return spectral_of(pm, standard)
    return closed_loop_of(pm, skyhook(C), standard=standard)


def _sigmas(sm, V: np.ndarray, track, method: str) -> np.ndarray:
    """Σ of the carbody coordinates at each speed V (m/s), open or closed loop."""
    if isinstance(sm, ClosedLoop):  # any track (railss.track.excitation.closed_loop_track)
        return loop_covariance_batch(sm, V, track, method)[0]
    return _covariances(sm, V, track, method)


def _fill(out, sm, V, track, lo: int, hi: int, method: str, errors: _Errors, m: int):
    """Σ of the run ``lo:hi`` into ``out``, speed by speed if need be; which succeeded."""
    try:
        out[lo:hi] = _sigmas(sm, V[lo:hi], track, method)
        return np.ones(hi - lo, dtype=bool)
    except (ValueError, ArithmeticError):
        ok = np.zeros(hi - lo, dtype=bool)
        for i in range(lo, hi):  # which speeds fail, and why
            try:
                out[i] = _sigmas(sm, V[i : i + 1], track, method)[0]
                ok[i - lo] = True
            except (ValueError, ArithmeticError) as exc:
                errors.add([i], m, _message(exc))
        return ok


def _run_batch(spec: Study, table: CaseTable, block: _Block, offset: int) -> None:
    """Fill rows ``offset + i`` of ``block`` for the cases of ``table``.

    The batch is cut into runs of consecutive cases with one vehicle and one
    track (the grid varies the speed innermost).  The batch's vehicles are
    prepared together (:func:`railss.covariance.stacked.fill_stacked`), the others once
    per model with Σ for all the speeds of a run at once; the point variances
    and profile maxima of the Σ of one carbody geometry are evaluated together.
    """
    n, nan, models = len(table), math.nan, spec.models
    errors = _Errors()
    runs = _runs(table)
    firsts = [lo for lo, _ in runs]
    settings = [tuple(row) for row in table.settings[firsts].tolist()]
    unique = list(dict.fromkeys(settings))
    names, plain, sky = table.names, unique, None
    if "skyhook" in names:  # a controller's gain, not a vehicle parameter
        sky = names.index("skyhook")
        names = names[:sky] + names[sky + 1 :]
        plain = [row[:sky] + row[sky + 1 :] for row in unique]
    vehicle_of = dict(zip(unique, _vehicles(spec.vehicle, names, plain), strict=True))
    V = table.speed_kmh / 3.6
    weightings = (spec.standard, *spec.weightings)  # the other indices': one Σ each
    nbs = [prepare(spec.vehicle, m).n_bending for m in models]  # the swept names keep the carbody
    sigma = {w: [np.full((n, 2 + nb, 2 + nb), nan) for nb in nbs] for w in weightings}
    done = np.zeros((len(models), n), dtype=bool)  # Σ computed without an exception
    geometry: dict = {}  # (L, a_c) -> (x of the points, a vehicle), or the error
    geometry_of = np.full(n, -1)  # index into geometry per case
    prepared: dict = {}  # (settings, model, weighting) -> SpectralModel, or the error
    models_of: dict = {}  # (settings, model) -> PreparedModel, made for this batch only
    listed = [vehicle_of[k] for k in settings] if sky is None else []  # new vehicles together
    stacked = fill_stacked(spec, listed, runs, table.track_A[firsts].tolist(), V, sigma)
    for (lo, hi), key, A in zip(runs, settings, table.track_A[firsts].tolist(), strict=True):
        vehicle = vehicle_of[key]
        if isinstance(vehicle, Exception):
            errors.add(range(lo, hi), -1, _message(vehicle))
            continue
        where = (vehicle.L, vehicle.a_c)
        if where not in geometry:
            try:
                points = carbody_points(vehicle, spec.at, spec.x)
                geometry[where] = (np.array([p[1] for p in points]), vehicle)
            except ValueError as exc:  # a position beyond a swept L
                geometry[where] = exc
        if isinstance(geometry[where], Exception):
            errors.add(range(lo, hi), -1, _message(geometry[where]))
            continue
        geometry_of[lo:hi] = list(geometry).index(where)
        for m, model in enumerate(models):
            for w in weightings:
                if stacked[w][m][lo:hi].all():
                    done[m, lo:hi] |= w == spec.standard
                    continue
                sm = prepared.get((key, model, w))
                if sm is None:
                    try:
                        C = None if sky is None else key[sky]
                        pm = models_of.get((key, model))
                        if pm is None:
                            pm = models_of[key, model] = new_model(vehicle, model)
                        sm = _prepare(pm, w, C)
                    except (ValueError, ArithmeticError) as exc:
                        sm = exc
                    prepared[key, model, w] = sm
                if isinstance(sm, Exception):
                    errors.add(range(lo, hi), m, _message(sm))
                    break
                track = A if spec.track is None else spec.track
                ok = _fill(sigma[w][m], sm, V, track, lo, hi, spec.method, errors, m)
                if w == spec.standard:
                    done[m, lo:hi] = ok
            else:
                continue
            break  # the later models of this vehicle are not evaluated
    var_of = {w: np.full((len(models), n, block.x_m.shape[1]), nan) for w in weightings}
    var = var_of[spec.standard]
    for g, found in enumerate(geometry.values()):
        if isinstance(found, Exception):
            continue
        xs, vehicle = found
        rows = np.flatnonzero(geometry_of == g)
        block.x_m[offset + rows] = xs
        for m, model in enumerate(models):
            phi = new_model(vehicle, model).shapes(xs)
            for w in weightings:
                var_of[w][m, rows] = point_variances(sigma[w][m][rows], phi)
    good = done.copy()  # (n_models, n)
    for v in var_of.values():
        good &= np.all(np.isfinite(v) & (v >= 0), axis=2)
    for m, model in enumerate(models):
        for i in np.flatnonzero(done[m] & ~good[m]).tolist():
            errors.add([i], m, _degenerate(model, var[m, i]))
    block.N_MV[offset : offset + n] = n_mv(var).transpose(1, 0, 2)
    block.a_w_rms[offset : offset + n] = np.sqrt(var).transpose(1, 0, 2)
    for name in spec.extra:
        sigma_w = np.sqrt(var_of[INDICES[name].weighting])
        block.indices[name][offset : offset + n] = (
            INDICES[name].value(sigma_w, spec.duration).transpose(1, 0, 2)
        )
    if spec.n_profile:
        # the profile depends on the carbody length L alone (eqs. 1-2)
        lengths = np.array([w[0] for w in geometry] + [nan])[geometry_of]
        by_length = {w[0]: g for w, g in geometry.items() if not isinstance(g, Exception)}
        for m, model in enumerate(models):
            for length in np.unique(lengths[good[m]]).tolist():
                rows = np.flatnonzero(good[m] & (lengths == length))
                vehicle = by_length[length][1]
                S = sigma[spec.standard][m][rows]
                x_max, N_max = profile_max_of(new_model(vehicle, model), S, n_points=spec.n_profile)
                block.x_max[offset + rows, m] = x_max
                block.N_max[offset + rows, m] = N_max
                failed = rows[~(np.isfinite(x_max) & np.isfinite(N_max))]
                for i in failed.tolist():
                    errors.add([i], m, _degenerate(model, var[m, i]))
    for i, (_, message) in errors.items():
        block.x_m[offset + i] = nan
        block.N_MV[offset + i] = block.a_w_rms[offset + i] = nan
        block.x_max[offset + i] = block.N_max[offset + i] = nan
        for values in block.indices.values():
            values[offset + i] = nan
        block.errors[table.start + i] = message
