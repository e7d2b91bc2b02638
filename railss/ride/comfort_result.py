"""The result of :func:`railss.comfort`: arrays per (model, speed, point), rows made on demand.

:func:`railss.ride.comfort_index.comfort` returns a :class:`ComfortResult` that
holds its values as arrays (the way python-control keeps a frequency or time
response): one array of shape (n_models, n_speeds, n_points) per column,
N_MV (eq. 29), the r.m.s. of the Wa·Wb-weighted acceleration and each other
comfort index of :data:`railss.standards.indices.INDICES` that was asked for,
under its column name (``Wz``, ``a_w_iso2631_1``, ``a_w_iso2631_4``, ``VDV``);
with gradients, one array of shape (n_parameters, n_models, n_speeds,
n_points) per column.  The :class:`~railss.ride.comfort_row.ComfortRow` views
(``result.rows``, iteration, ``result[i]``, :meth:`ComfortResult.select`,
:meth:`ComfortResult.critical`) are made from the arrays when asked for;
:meth:`ComfortResult.to_dict`, :meth:`ComfortResult.to_pandas` and
:meth:`ComfortResult.table` read the arrays directly
(:mod:`railss.ride.comfort_table`).
:func:`railss.ride.comfort_index.comfort_profile` returns a
:class:`~railss.ride.profile_result.ProfileResult`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType

import numpy as np

from ..active.actuator_columns import ActuatorColumns
from ..active.loopcov import ActuatorRow
from ..errors import InputError
from .comfort_row import COMFORT_COLUMNS, ComfortRow, _column, _extra
from .comfort_row import _data_frame as _data_frame  # railss.ride.profile_result uses it
from .comfort_table import comfort_records, comfort_text, flat_columns, gradient_frame
from .suspension_result import ProfileMaxRow, SuspensionRow

__all__ = ["COMFORT_COLUMNS", "ComfortResult", "ComfortRow", "frozen_array", "join_results"]


def _readonly(a) -> np.ndarray:
    """``a`` as a read-only float array: a copy unless it is one already (then kept as given)."""
    a = np.asarray(a, dtype=float)
    if a.flags.writeable:
        a = a.copy()
        a.flags.writeable = False
    return a


def frozen_array(a: np.ndarray) -> np.ndarray:
    """An array its caller has just made and holds alone, made read-only in place (no copy).

    Parameters
    ----------
    a : ndarray

    Returns
    -------
    ndarray
        ``a`` itself, no longer writeable.
    """
    a.flags.writeable = False
    return a


@dataclass(frozen=True, eq=False)
class ComfortResult:
    """Comfort indices per (model, speed, point), held as arrays; rows made on demand.

    Parameters
    ----------
    speeds_kmh : ndarray, shape (S,)
        The running speeds, km/h.
    models : tuple of str
        The carbody models (``flexible``, ``rigid``), M of them.
    points : tuple of (str, float)
        Label and distance from the front end (m) of each of the P points.
    data : mapping of str to ndarray
        The value columns by column name, each of shape (M, S, P): ``N_MV``
        (eq. 29), ``a_w_rms`` (m/s²) and the column of each other index of
        ``indices`` (``Wz``, ...).
    method : str
        How the variances were computed (see :func:`railss.ride.comfort_index.comfort`).
    track_A : float
        Track constant A of eq. (23), rad·m.
    indices : tuple of str
        The comfort indices asked for (names of :data:`railss.standards.indices.INDICES`).
    duration : float or None
        Run length T of the vibration dose value, s (None without ``vdv``).
    actuator_columns : ActuatorColumns, optional
        With a controller in the loop, force, stroke and mean power of each
        actuator per (model, speed) (:class:`railss.active.actuator_columns.ActuatorColumns`;
        its rows are :attr:`actuators`).
    gradient_names : tuple of str
        The parameters of the gradients (``comfort(..., gradient=[...])``), q of them.
    gradients : mapping of str to ndarray
        With ``gradient_names``, the derivative of each value column but
        ``a_w_rms``, shape (q, M, S, P).
    suspension : tuple of SuspensionRow
        With ``suspension=True``, the r.m.s. of the suspension outputs per
        (model, speed) (:class:`railss.ride.suspension_result.SuspensionRow`).
    profile : tuple of ProfileMaxRow
        With ``profile=True``, the maximum of N_MV along the carbody per
        (model, speed) (:class:`railss.ride.suspension_result.ProfileMaxRow`).

    Notes
    -----
    The rows are in the order models outermost, then speeds, then points:
    row ``i`` is the entry ``numpy.unravel_index(i, result.shape)`` of the arrays.
    """

    speeds_kmh: np.ndarray
    models: tuple[str, ...]
    points: tuple[tuple[str, float], ...]
    data: Mapping[str, np.ndarray]
    method: str
    track_A: float
    indices: tuple[str, ...] = ("nmv",)
    duration: float | None = None
    actuator_columns: ActuatorColumns | None = None
    gradient_names: tuple[str, ...] = ()
    gradients: Mapping[str, np.ndarray] = field(default_factory=dict)
    suspension: tuple[SuspensionRow, ...] = ()
    profile: tuple[ProfileMaxRow, ...] = ()

    def __post_init__(self) -> None:
        speeds = _readonly(np.asarray(self.speeds_kmh, dtype=float).reshape(-1))
        points = tuple((str(label), float(x)) for label, x in self.points)
        shape = (len(self.models), len(speeds), len(points))
        need = ("N_MV", "a_w_rms", *(_column(n) for n in _extra(self.indices)))
        if set(self.data) != set(need):
            raise InputError("data", sorted(self.data), f"must hold the columns {', '.join(need)}")
        data = {c: _readonly(self.data[c]) for c in need}
        names = tuple(self.gradient_names)
        grads = {c: _readonly(self.gradients[c]) for c in need if c in self.gradients}
        checks = [("data", c, a, shape) for c, a in data.items()]
        checks += [("gradients", c, a, (len(names), *shape)) for c, a in grads.items()]
        for what, c, a, want in checks:
            if a.shape != want:
                raise InputError(what, c, f"must be an array of shape {want}")
        if names and set(grads) != set(need) - {"a_w_rms"}:
            raise InputError("gradients", sorted(grads), "must hold each value column's gradient")
        for key, value in (("speeds_kmh", speeds), ("models", tuple(self.models))):
            object.__setattr__(self, key, value)
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "data", MappingProxyType(data))
        object.__setattr__(self, "gradient_names", names)
        object.__setattr__(self, "gradients", MappingProxyType(grads if names else {}))
        object.__setattr__(self, "suspension", tuple(self.suspension))
        object.__setattr__(self, "profile", tuple(self.profile))

    @classmethod
    def _of_arrays(
        cls, speeds_kmh, models, points, data, method, track_A, indices, duration, actuators=None
    ) -> ComfortResult:
        """A result of arrays that :func:`railss.comfort` has just made and checked.

        ``speeds_kmh`` a list of floats, ``points`` of (str, float), each array
        of ``data`` read-only and of shape (M, S, P): the fields are taken as
        they are, without the checks and copies of the constructor.
        """
        out = cls.__new__(cls)
        out.__dict__.update(
            speeds_kmh=frozen_array(np.array(speeds_kmh, dtype=float)),
            models=tuple(models),
            points=tuple(points),
            data=MappingProxyType(data),
            method=method,
            track_A=track_A,
            indices=indices,
            duration=duration,
            actuator_columns=actuators,
            gradient_names=(),
            gradients=MappingProxyType({}),
            suspension=(),
            profile=(),
        )
        return out

    def __reduce__(self):
        fields = (self.speeds_kmh, self.models, self.points, dict(self.data), self.method)
        fields += (self.track_A, self.indices, self.duration, self.actuator_columns)
        fields += (self.gradient_names, dict(self.gradients), self.suspension, self.profile)
        return (type(self), fields)

    def _key(self) -> tuple:
        return (
            self.rows, self.method, self.track_A, self.indices, self.duration,
            self.actuators, self.suspension, self.profile,
        )  # fmt: skip

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, ComfortResult):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    @property
    def shape(self) -> tuple[int, int, int]:
        """(number of models, of speeds, of points): the shape of the value arrays."""
        return len(self.models), len(self.speeds_kmh), len(self.points)

    def __len__(self) -> int:
        M, S, P = self.shape
        return M * S * P

    def __iter__(self):
        return iter(self.rows)

    def __getitem__(self, i):
        if isinstance(i, slice) or "rows" in self.__dict__:
            return self.rows[i]
        n = len(self)
        k = int(i) + n if int(i) < 0 else int(i)
        if not 0 <= k < n:
            raise IndexError(f"row index {i} out of range for {n} rows")
        return self._row(k)

    def _row(self, k: int) -> ComfortRow:
        """Row ``k`` alone, from the arrays."""
        m, s, p = (int(j) for j in np.unravel_index(k, self.shape))
        at = {c: a[m, s, p].item() for c, a in self.data.items()}
        label, xm = self.points[p]
        extra = _extra(self.indices)
        ix = {n: at[_column(n)] for n in extra}
        fields = (self.speeds_kmh[s].item(), self.models[m], label, xm, at["N_MV"], at["a_w_rms"])
        names, grads = self.gradient_names, self.gradients
        if not names:
            return ComfortRow(*fields, ix)
        grad = dict(zip(names, grads["N_MV"][:, m, s, p].tolist(), strict=True))
        other = {
            n: dict(zip(names, grads[_column(n)][:, m, s, p].tolist(), strict=True)) for n in extra
        }
        return ComfortRow(*fields, ix, grad, other)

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

    def array(self, index: str = "nmv") -> np.ndarray:
        """The values of one comfort index as an array over (model, speed, point).

        Parameters
        ----------
        index : str
            ``nmv`` (default), another index of :attr:`indices`, or ``a_w_rms``.

        Returns
        -------
        ndarray, shape (M, S, P)
            Read-only.
        """
        if index == "a_w_rms":
            return self.data["a_w_rms"]
        return self.data[_column(self._check(index))]

    @cached_property
    def _flat(self) -> dict[str, list]:
        """Every column (and gradient) as one list over the rows (Python scalars, row order)."""
        return flat_columns(self)

    @cached_property
    def rows(self) -> tuple[ComfortRow, ...]:
        """One :class:`ComfortRow` per (model, speed, point), models outermost, then speeds."""
        flat = self._flat
        base = zip(*(flat[c] for c in COMFORT_COLUMNS), strict=True)
        extra, names = _extra(self.indices), self.gradient_names
        if not extra and not names:
            return tuple(ComfortRow(*b) for b in base)
        ix = zip(*(flat[_column(n)] for n in extra), strict=True) if extra else None
        if not names:
            return tuple(ComfortRow(*b, dict(zip(extra, next(ix), strict=True))) for b in base)
        g = {c: flat[f"gradient:{c}"] for c in ("N_MV", *(_column(n) for n in extra))}
        rows = []
        for k, b in enumerate(base):
            ixk = dict(zip(extra, next(ix), strict=True)) if extra else {}
            grad = dict(zip(names, g["N_MV"][k], strict=True))
            other = {n: dict(zip(names, g[_column(n)][k], strict=True)) for n in extra}
            rows.append(ComfortRow(*b, ixk, grad, other))
        return tuple(rows)

    @cached_property
    def actuators(self) -> tuple[ActuatorRow, ...]:
        """With a controller in the loop, force, stroke and mean power of each actuator.

        One :class:`railss.active.loopcov.ActuatorRow` per (model, speed,
        actuator), models outermost; empty without a controller.
        """
        return () if self.actuator_columns is None else self.actuator_columns.rows()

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
        a = self.array(self._check(index))
        mi = [i for i, m in enumerate(self.models) if m == model]
        pi = [j for j, (label, _) in enumerate(self.points) if label == point]
        sel = a[mi][:, :, pi]
        speeds = np.broadcast_to(self.speeds_kmh[None, :, None], sel.shape)
        return speeds.ravel().astype(float), sel.ravel().astype(float)

    def _critical_flat(self, index: str) -> list[int]:
        """Row numbers of the critical point of each (model, speed), by one index."""
        M, S, P = self.shape
        if len(set(self.speeds_kmh.tolist())) < S:  # a speed twice: one entry for both
            best: dict[tuple[str, float], int] = {}
            rows = self.rows
            for k, r in enumerate(rows):
                key = (r.model, r.speed_kmh)
                if key not in best or r.value(index) > rows[best[key]].value(index):
                    best[key] = k
            return list(best.values())
        a = self.array(index).reshape(M * S, P)
        nan = np.isnan(a)
        k = np.argmax(np.where(nan, -np.inf, a), axis=1)  # the first of equal maxima
        k[nan[:, 0]] = 0  # nothing is larger than a NaN in the first place
        return (np.arange(M * S) * P + k).tolist()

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
        rows = self.rows  # the same objects as result.rows (callers compare them by identity)
        return [rows[k] for k in self._critical_flat(self._check(index))]

    def to_dict(self) -> dict[str, list[dict[str, object]]]:
        """The result as a JSON-ready dict.

        Returns
        -------
        dict
            ``{"results": [...]}``, one :meth:`ComfortRow.to_dict` per row;
            with a controller also ``"actuators"`` (:meth:`ActuatorRow.to_dict`),
            and ``"suspension"`` and ``"profile"`` when asked for.
        """
        out: dict[str, list[dict[str, object]]] = {"results": comfort_records(self)}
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
        if table not in ("comfort", "suspension", "profile"):
            raise InputError("table", table, "must be comfort, suspension or profile")
        return gradient_frame(self, table)

    def table(self) -> str:
        """A readable table; ``*`` marks the critical point of each (model, speed).

        With N_MV alone the mark follows the row; with other indices each
        value column carries its own mark (the critical point by that index).

        Returns
        -------
        str
            One line per row, a header and a legend.
        """
        return comfort_text(self)

    __str__ = table

    def plot(self, ax=None):
        """Draw N_MV against speed, one line per point and model.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Draw into these axes (new ones by default).

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn into.
        """
        from ..plots.comfort import plot_comfort

        return plot_comfort(self, ax=ax)


def join_results(parts: Sequence[ComfortResult]) -> ComfortResult:
    """One result from parts that split the (model, speed) pairs of one call in order.

    Parameters
    ----------
    parts : sequence of ComfortResult
        Results of one vehicle, points and options without gradients, each
        for consecutive (model, speed) pairs of the pairs ``[(m, v) for m in
        models for v in speeds]`` (the chunks of an engine), in order.

    Returns
    -------
    ComfortResult
        The result of the whole call, models outermost.
    """
    first = parts[0]
    by_model: dict[str, list[tuple[ComfortResult, int]]] = {}
    for part in parts:
        for i, m in enumerate(part.models):
            by_model.setdefault(m, []).append((part, i))
    models = tuple(by_model)
    speeds = np.concatenate([p.speeds_kmh for p, _ in by_model[models[0]]])
    data = {
        name: frozen_array(
            np.stack([np.concatenate([p.data[name][i] for p, i in by_model[m]]) for m in models])
        )
        for name in first.data
    }
    fields = (first.method, first.track_A, first.indices, first.duration)
    return ComfortResult._of_arrays(speeds.tolist(), models, first.points, data, *fields)
