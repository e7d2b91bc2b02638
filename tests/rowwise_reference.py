"""The comfort result as it was before it held arrays: a tuple of rows, built eagerly.

A frozen copy of the former railss code, for tests/test_columnar.py, which
compares every public view of :class:`railss.ride.comfort_result.ComfortResult`
with the views of this row-by-row form: :class:`RowwiseResult` is the former
``ComfortResult`` (railss/ride/comfort_result.py at commit fc695cd, its
methods unchanged), and :func:`rowwise_comfort` is the former assembly of
``comfort()`` (``_index_rows``, the closed-loop actuator rows by schedule
group, and the gradient rows of ``with_design``, whose passive values come
from the variances the gradients are computed with), fed by the same
variance and gradient numerics.  It must not import the columnar code
(railss.ride.comfort_result, comfort_table, railss.active.actuator_columns).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from railss.active.closedloop import closed_loop_of
from railss.active.loopcov import ActuatorRow, actuator_rows, actuator_table
from railss.active.looppoints import loop_point_batch
from railss.active.schedule import controller_at, controller_groups
from railss.covariance.spectral import spectral_of
from railss.errors import InputError
from railss.model.eom import carbody_points, resolve_models
from railss.model.prepared import prepare
from railss.ride.comfort_gradient import design_evaluation
from railss.ride.comfort_index import _point_variances, _resolve_indices, _weightings, n_mv
from railss.ride.comfort_row import ComfortRow
from railss.ride.suspension_result import (
    ProfileMaxRow,
    SuspensionRow,
    profile_lines,
    suspension_table,
)
from railss.standards.indices import INDICES
from railss.track.excitation import track_A
from railss.track.spectra import as_speeds
from railss.track.standard import track_spectrum
from railss.vehicle.params import Vehicle

COMFORT_COLUMNS = ("speed_kmh", "model", "point", "x_m", "N_MV", "a_w_rms")


def _data_frame(records, columns):
    import pandas as pd

    return pd.DataFrame(records, columns=list(columns))


def _flat(d: dict) -> dict:
    out = {k: v for k, v in d.items() if not k.startswith("gradient")}
    for key, grad in d.items():
        if key.startswith("gradient"):
            of = key[len("gradient_") :] or next(k for k in ("rms", "N_max", "N_MV") if k in d)
            out.update({f"d{of}/d{p}": g for p, g in grad.items()})
    return out


def _extra(indices):
    return [name for name in indices if name != "nmv"]


def _column(name: str) -> str:
    return INDICES[name].column


def _index_rows(model, speeds, points, var, standard, names, duration) -> list[ComfortRow]:
    """The rows of one model from the variances of each weighting (``var[weighting]``)."""
    sigma = {w: np.sqrt(v) for w, v in var.items()}
    extra = [n for n in names if n != "nmv"]
    values = {n: INDICES[n].value(sigma[INDICES[n].weighting], duration) for n in extra}
    # Python floats by tolist(): one conversion per array, not one per entry
    N, a_w = n_mv(var[standard]).tolist(), sigma[standard].tolist()
    values = {n: values[n].tolist() for n in extra}
    at = [(label, float(xm)) for label, xm in points]
    rows = []
    for i, v in enumerate(speeds):
        Ni, ai = N[i], a_w[i]
        for p, (label, xm) in enumerate(at):
            ix = {n: values[n][i][p] for n in extra} if extra else {}
            rows.append(ComfortRow(v, model, label, xm, Ni[p], ai[p], ix))
    return rows


def rowwise_comfort(
    speeds_kmh,
    *,
    models="flexible",
    at=None,
    x=None,
    track="poor",
    standard="en12299",
    index="nmv",
    duration=None,
    controller=None,
    actuator=None,
    suspension=False,
    profile=False,
    gradient=None,
    controller_gradient=None,
    vehicle=None,
) -> RowwiseResult:
    """``comfort(vehicle, ...)`` by the former row-by-row code (covariance method)."""
    vehicle, method = vehicle or Vehicle(), "covariance"
    models, speeds = resolve_models(models), as_speeds(speeds_kmh)
    points = carbody_points(vehicle, at, x)
    spec = track_spectrum(track)
    names, duration = _resolve_indices(index, duration)
    xs, V, rows, actuators = np.array([p[1] for p in points]), np.array(speeds) / 3.6, [], []
    for model in models:
        pm = prepare(vehicle, model)
        phi = pm.shapes(xs)
        var, by_speed = {}, [()] * len(speeds)
        for w in _weightings(standard, names):
            if controller is None:
                var[w] = _point_variances(spectral_of(pm, w), speeds, phi, spec, method)
                continue
            var[w] = np.empty((len(speeds), len(phi)))
            for Kv, idx in controller_groups(controller, speeds, actuator):
                cl = closed_loop_of(pm, Kv, standard=w)
                var[w][idx], aux = loop_point_batch(cl, V[idx], spec, phi, method)
                if w == standard:
                    f = len(cl.actuators)
                    found = actuator_rows(cl, [speeds[i] for i in idx], aux)
                    for n, i in enumerate(idx):
                        by_speed[i] = found[n * f : (n + 1) * f]
        rows += _index_rows(model, speeds, points, var, standard, names, duration)
        actuators += [r for group in by_speed for r in group]
    result = RowwiseResult(tuple(rows), method, track_A(spec), names, duration, tuple(actuators))
    if not (suspension or profile or gradient is not None or controller_gradient):
        return result
    K = None if controller is None else controller_at(controller, None, actuator)
    # passive, the values come from the variances the gradients are computed with
    own = controller is None and actuator is None
    rows, susp, prof, i = [] if own else list(result.rows), [], [], 0
    for model in models:
        ev = design_evaluation(
            vehicle, model, speeds, spec, x=list(xs), gradient=gradient, standard=standard,
            indices=names, duration=duration, controller=K,
            controller_gradient=controller_gradient, suspension=suspension, profile=profile,
        )  # fmt: skip
        if own:
            rows += _index_rows(model, speeds, points, ev.variances, standard, names, duration)
        for s in range(len(speeds)):
            for p in range(len(xs)):
                grad = {n: float(ev.dN[k, s, p]) for k, n in enumerate(ev.names)}
                other = {
                    ix: {n: float(d[k, s, p]) for k, n in enumerate(ev.names)}
                    for ix, d in ev.d_index.items()
                }
                rows[i] = replace(rows[i], gradient=grad, index_gradient=other if grad else {})
                i += 1
        susp += ev.suspension
        prof += ev.profile
    return replace(result, rows=tuple(rows), suspension=tuple(susp), profile=tuple(prof))


def _actuator_lines(rows, suspension=(), profile=()) -> list[str]:
    out = ["", actuator_table(rows)] if rows else []
    out += ["", suspension_table(suspension)] if suspension else []
    return out + (["", profile_lines(profile)] if profile else [])


@dataclass(frozen=True)
class RowwiseResult:
    """Comfort indices per (speed, model, point), in that nesting order.

    Parameters
    ----------
    rows : tuple of ComfortRow
        The rows, models outermost, then speeds, then points.
    method : str
        How the variances were computed (see :func:`railss.ride.comfort_index.comfort`).
    track_A : float
        Track constant A of eq. (23), rad·m.
    indices : tuple of str
        The comfort indices asked for (names of :data:`railss.standards.indices.INDICES`).
    duration : float or None
        Run length T of the vibration dose value, s (None without ``vdv``).
    actuators : tuple of ActuatorRow
        With a controller in the loop, force, stroke and mean power of each
        actuator per (model, speed) (:class:`railss.active.loopcov.ActuatorRow`).
    suspension : tuple of SuspensionRow
        With ``suspension=True``, the r.m.s. of the suspension outputs per
        (model, speed) (:class:`railss.ride.suspension_result.SuspensionRow`).
    profile : tuple of ProfileMaxRow
        With ``profile=True``, the maximum of N_MV along the carbody per
        (model, speed) (:class:`railss.ride.suspension_result.ProfileMaxRow`).
    """

    rows: tuple[ComfortRow, ...]
    method: str
    track_A: float
    indices: tuple[str, ...] = ("nmv",)
    duration: float | None = None
    actuators: tuple[ActuatorRow, ...] = ()
    suspension: tuple[SuspensionRow, ...] = ()
    profile: tuple[ProfileMaxRow, ...] = ()

    def __len__(self) -> int:
        return len(self.rows)

    def __iter__(self):
        return iter(self.rows)

    def _check(self, index: str) -> str:
        if index != "nmv" and index not in self.indices:
            have = ", ".join(dict.fromkeys(["nmv", *self.indices]))
            raise InputError("index", index, f"was not computed (this result has {have})")
        return index

    @property
    def columns(self) -> tuple[str, ...]:
        """Columns of :meth:`to_pandas` and of each row's :meth:`ComfortRow.to_dict`.

        Returns
        -------
        tuple of str
            :data:`COMFORT_COLUMNS`, then the column of each other index.
        """
        return COMFORT_COLUMNS + tuple(_column(n) for n in _extra(self.indices))

    def select(self, *, model: str | None = None, point: str | None = None) -> list[ComfortRow]:
        """Rows matching a model and/or a point label.

        Parameters
        ----------
        model : str, optional
            Keep the rows of this model only.
        point : str, optional
            Keep the rows of this point label only (``front``, ``x=5``, ...).

        Returns
        -------
        list of ComfortRow
            The matching rows, in order.
        """
        return [
            r
            for r in self.rows
            if (model is None or r.model == model) and (point is None or r.point == point)
        ]

    def values(self, model: str, point: str, index: str = "nmv") -> tuple[np.ndarray, np.ndarray]:
        """One comfort index against speed for one model and point.

        Parameters
        ----------
        model : str
            ``flexible`` or ``rigid``.
        point : str
            A point label of the rows.
        index : str
            ``nmv`` (default) or another index of :attr:`indices`.

        Returns
        -------
        speeds_kmh, values : ndarray
            The speeds (km/h) and the index of the matching rows.
        """
        index = self._check(index)
        rows = self.select(model=model, point=point)
        return np.array([r.speed_kmh for r in rows]), np.array([r.value(index) for r in rows])

    def critical(self, index: str = "nmv") -> list[ComfortRow]:
        """The critical point (largest value of an index) of each (model, speed).

        The critical point by Sperling's Wz or by an ISO 2631 a_w need not be
        the one by N_MV: each index has its own weighting.

        Parameters
        ----------
        index : str
            ``nmv`` (default) or another index of :attr:`indices`.

        Returns
        -------
        list of ComfortRow
            One row per (model, speed), in order.
        """
        index = self._check(index)
        best: dict[tuple[str, float], ComfortRow] = {}
        for r in self.rows:
            key = (r.model, r.speed_kmh)
            if key not in best or r.value(index) > best[key].value(index):
                best[key] = r
        return list(best.values())

    def to_dict(self) -> dict[str, list[dict[str, object]]]:
        """The result as a JSON-ready dict.

        Returns
        -------
        dict
            ``{"results": [...]}``, one :meth:`ComfortRow.to_dict` per row;
            with a controller also ``"actuators"`` (:meth:`ActuatorRow.to_dict`).
        """
        out = {"results": [r.to_dict() for r in self.rows]}
        for key in ("actuators", "suspension", "profile"):
            if getattr(self, key):
                out[key] = [r.to_dict() for r in getattr(self, key)]
        return out

    def to_pandas(self, table: str = "comfort"):
        """The rows as a table.

        Parameters
        ----------
        table : {'comfort', 'suspension', 'profile'}
            The comfort rows (with a column ``dN_MV/d<p>`` per gradient
            parameter), the suspension outputs or the profile maxima.

        Returns
        -------
        pandas.DataFrame
            One row per (model, speed, point), with the columns :attr:`columns`
            (and the gradients); one per (model, speed, output) for
            ``suspension``; one per (model, speed) for ``profile``.

        Raises
        ------
        InputError
            When pandas is not installed.
        """
        if table in ("suspension", "profile"):
            rows = getattr(self, table)
            records = [_flat(r.to_dict()) for r in rows]
            return _data_frame(records, list(records[0]) if records else [])
        if table != "comfort":
            raise InputError("table", table, "must be comfort, suspension or profile")
        records = [_flat(r.to_dict()) for r in self.rows]
        extra = [k for k in (records[0] if records else {}) if k.startswith("d")]
        return _data_frame(records, [*self.columns, *extra])

    def table(self) -> str:
        """A readable table; ``*`` marks the critical point of each (model, speed).

        With N_MV alone the mark follows the row; with other indices each
        value column carries its own mark (the critical point by that index).

        Returns
        -------
        str
            One line per row, a header and a legend.
        """
        extra = _extra(self.indices)
        crit = {n: {id(r) for r in self.critical(n)} for n in ["nmv", *extra]}
        widths = {n: max(9, len(_column(n)) + 1) for n in extra}
        head = (
            f"{'speed [km/h]':>12}  {'model':<8}  {'point':<10}  {'x [m]':>7}  "
            f"{'a_w rms [m/s2]':>14}  {'N_MV':>7}"
        )
        lines = [head + "".join(f"  {_column(n):>{widths[n]}}" for n in extra)]
        for r in self.rows:
            line = (
                f"{r.speed_kmh:12.6g}  {r.model:<8}  {r.point:<10}  {r.x_m:7.3f}  "
                f"{r.a_w_rms:14.5f}  {r.N_MV:7.4f}"
            )
            if not extra:  # N_MV alone: the mark follows the row
                lines.append(line + ("  *" if id(r) in crit["nmv"] else ""))
                continue
            line += "*" if id(r) in crit["nmv"] else " "
            for n in extra:
                line += f" {r.indices[n]:{widths[n]}.4f}{'*' if id(r) in crit[n] else ' '}"
            lines.append(line.rstrip())
        if not extra:
            lines.append("* critical point (largest N_MV) of each model and speed")
            return "\n".join(lines + _actuator_lines(self.actuators, self.suspension, self.profile))
        lines.append("* critical point (largest value of the column) of each model and speed")
        units = ", ".join(f"{_column(n)} in {INDICES[n].unit}" for n in extra if INDICES[n].unit)
        if units:
            vdv = f"; VDV over T = {self.duration:g} s" if "vdv" in self.indices else ""
            lines.append(f"({units}{vdv})")
        return "\n".join(lines + _actuator_lines(self.actuators, self.suspension, self.profile))

    __str__ = table
