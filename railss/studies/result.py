"""The result of a study: one row per case × model × point, its views and its exports."""

from __future__ import annotations

import math
import os
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import InputError
from ..io.output import json_text, write_atomic
from ..ride.comfort_index import _data_frame, model_error
from ..standards.indices import INDICES
from .cases import ALIASES, Case, CaseFailure, CaseTable
from .rows import StudyRow, column_values, row_values, study_csv, study_table

__all__ = ["COLUMNS", "StudyRow", "SweepResult"]

COLUMNS: tuple[str, ...] = ("case", "speed_kmh", "track_A", "model", "point", "x_m", "N_MV")
COLUMNS += ("a_w_rms", "model_error", "critical", "x_max", "N_max", "error")
"""Columns of a study table after ``case`` and the swept vehicle parameters (N_MV alone).

With other comfort indices, their columns (``Wz``, ``a_w_iso2631_1``,
``a_w_iso2631_4``, ``VDV``) follow ``a_w_rms`` and the critical point by each
(``critical_Wz``, ...) follows ``critical``.
"""

_NUMERIC = ("N_MV", "a_w_rms", "model_error", "x_max", "N_max", "x_m")


_MAX_LISTED_FAILURES = 20


@dataclass(frozen=True, eq=False)
class SweepResult:
    """A study: one row per case × model × point, in grid order.

    The results are arrays; :attr:`rows` and :attr:`cases` are built from
    them on first use.

    Parameters
    ----------
    axes : tuple of (name, values)
        Every axis of the grid, speed and track included.
    grid : CaseTable
        The cases, in grid order (:class:`railss.studies.cases.CaseTable`).
    models : tuple of str
        The carbody models evaluated.
    points : tuple of str
        The point labels.
    x_m : ndarray, shape (n_cases, n_points)
        Positions of the points from the front end, m (NaN for a failed case).
    N_MV, a_w_rms : ndarray, shape (n_cases, n_models, n_points)
        N_MV (eq. 29) and the r.m.s. weighted acceleration, m/s².
    x_max, N_max : ndarray, shape (n_cases, n_models)
        Location (m) and value of the maximum of N_MV(x) along the carbody.
    errors : mapping of int to str
        Why a case failed, by grid index.
    method, standard : str
        The variance method and the weighting standard of the study.
    indices : tuple of str
        The comfort indices asked for (names of :data:`railss.standards.indices.INDICES`).
    duration : float or None
        Run length T of the vibration dose value, s (None without ``vdv``).
    index_values : mapping of str to ndarray, shape (n_cases, n_models, n_points)
        The value of each index other than ``nmv``, by name.
    """

    axes: tuple[tuple[str, tuple[float, ...]], ...]
    grid: CaseTable
    models: tuple[str, ...]
    points: tuple[str, ...]
    x_m: np.ndarray
    N_MV: np.ndarray
    a_w_rms: np.ndarray
    x_max: np.ndarray
    N_max: np.ndarray
    errors: Mapping[int, str]
    method: str
    standard: str
    indices: tuple[str, ...] = ("nmv",)
    duration: float | None = None
    index_values: Mapping[str, np.ndarray] = field(default_factory=dict)

    def __len__(self) -> int:
        return self.N_MV.size

    def __iter__(self):
        return iter(self.rows)

    # ----------------------------------------------------------- access
    @property
    def names(self) -> tuple[str, ...]:
        """The swept vehicle parameters (columns after ``case``)."""
        return self.grid.names

    @cached_property
    def cases(self) -> tuple[Case, ...]:
        """The cases of the grid, in grid order."""
        return self.grid.cases()

    @property
    def critical_index(self) -> np.ndarray:
        """Index of the critical point per case and model (n_cases, n_models); -1 if failed."""
        return self.critical_by("nmv")

    @property
    def extra(self) -> tuple[str, ...]:
        """The comfort indices other than ``nmv``, in order."""
        return tuple(n for n in self.indices if n != "nmv")

    def _check(self, index: str) -> str:
        if index != "nmv" and index not in self.indices:
            have = ", ".join(dict.fromkeys(["nmv", *self.indices]))
            raise InputError("index", index, f"was not computed (this study has {have})")
        return index

    def critical_by(self, index: str = "nmv") -> np.ndarray:
        """Index of the critical point by a comfort index, per case and model; -1 if failed.

        Parameters
        ----------
        index : str
            ``nmv`` (default) or another index of :attr:`indices`.

        Returns
        -------
        ndarray of int, shape (n_cases, n_models)
            The point with the largest value of the index.
        """
        values = self.N_MV if self._check(index) == "nmv" else self.index_values[index]
        with np.errstate(invalid="ignore"):
            ok = np.all(np.isfinite(values), axis=2)
        crit = np.argmax(np.where(ok[:, :, None], values, 0.0), axis=2)
        return np.where(ok, crit, -1)

    @property
    def model_error(self) -> np.ndarray:
        """(N_flexible - N_rigid) / N_flexible per case and point (Fig. 3); NaN with one model."""
        if "flexible" in self.models and "rigid" in self.models:
            nf = self.N_MV[:, self.models.index("flexible")]
            return model_error(nf, self.N_MV[:, self.models.index("rigid")])
        return np.full(self.x_m.shape, math.nan)

    def _row_values(self) -> Iterator[tuple]:
        """Values of every row, in :class:`StudyRow` order, settings as one tuple."""
        return row_values(self)

    def _column_values(self) -> Iterator[tuple]:
        """Values of every row, in :attr:`columns` order."""
        return column_values(self)

    @cached_property
    def rows(self) -> tuple[StudyRow, ...]:
        """One :class:`StudyRow` per case × model × point, in grid order."""
        return tuple(StudyRow(*v) for v in self._row_values())

    @property
    def columns(self) -> tuple[str, ...]:
        """Column names of the long table (see :data:`COLUMNS`)."""
        cols = [INDICES[n].column for n in self.extra]
        return (
            "case", *self.names, *COLUMNS[1:8], *cols, *COLUMNS[8:10],
            *(f"critical_{c}" for c in cols), *COLUMNS[10:],
        )  # fmt: skip

    def records(self) -> list[dict[str, object]]:
        """The rows as dicts keyed by :attr:`columns`.

        Returns
        -------
        list of dict
            One dict per row, in grid order.
        """
        columns = self.columns
        return [dict(zip(columns, v, strict=True)) for v in self._column_values()]

    @property
    def failures(self) -> tuple[CaseFailure, ...]:
        """The cases that failed, in grid order."""
        start = self.grid.start
        return tuple(
            CaseFailure(i, self.grid[i - start].describe(), self.errors[i])
            for i in sorted(self.errors)
        )

    def failure_summary(self) -> str:
        """One line per failed case, headed by the count.

        Returns
        -------
        str
            The summary (the first 20 failed cases, then a count of the
            others), or ``''`` when every case succeeded.
        """
        fails = self.failures
        if not fails:
            return ""
        lines = [f"{len(fails)} of {len(self.grid)} cases failed:"]
        shown = fails[:_MAX_LISTED_FAILURES]
        lines += [f"  case {f.case} ({f.description}): {f.error}" for f in shown]
        if len(fails) > len(shown):
            lines.append(f"  ... and {len(fails) - len(shown)} more (see the table or the CSV)")
        return "\n".join(lines)

    def _column(self, row: StudyRow, name: str) -> float:
        if name in self.names:
            return row.settings[self.names.index(name)]
        if name in ("speed_kmh", "track_A"):
            return getattr(row, name)
        raise InputError("along", name, f"must be a swept name: {', '.join(self.swept)}")

    @property
    def swept(self) -> tuple[str, ...]:
        """Names of the axes with more than one value."""
        return tuple(n for n, v in self.axes if len(v) > 1)

    def select(
        self,
        *,
        model: str | None = None,
        point: str | None = None,
        where: Mapping | None = None,
        critical: bool | None = None,
    ) -> list[StudyRow]:
        """Rows matching a model, a point, fixed axis values and/or the critical flag.

        Parameters
        ----------
        model : str, optional
            Keep the rows of this model only.
        point : str, optional
            Keep the rows of this point label only.
        where : mapping, optional
            ``{swept name: value}``: keep the rows with these values
            (``speed`` and ``A`` are accepted as aliases).
        critical : bool, optional
            Keep only the critical rows (True) or only the others (False).

        Returns
        -------
        list of StudyRow
            The matching rows, in grid order.
        """
        where = {ALIASES.get(k, k): v for k, v in (where or {}).items()}
        return [
            r
            for r in self.rows
            if (model is None or r.model == model)
            and (point is None or r.point == point)
            and (critical is None or r.critical == critical)
            and all(np.isclose(self._column(r, k), v, rtol=1e-12, atol=0) for k, v in where.items())
        ]

    def values(
        self,
        model: str,
        point: str,
        *,
        along: str | None = None,
        quantity: str = "N_MV",
        where: Mapping | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(axis values, quantity)`` for one model and point along one axis.

        Parameters
        ----------
        model, point : str
            The model and the point label.
        along : str, optional
            The swept name on the abscissa; defaults to the only axis with
            more than one value.
        quantity : str
            A numeric column: ``N_MV``, ``a_w_rms``, ``model_error``, ``x_max``,
            ``N_max``, or the column of another index of the study (``Wz``, ...).
        where : mapping, optional
            Fixed values of the other swept axes.

        Returns
        -------
        values, quantity : ndarray
            The axis values and the quantity of the matching rows.
        """
        along = self._default_along(along)
        by_column = {INDICES[n].column: n for n in self.extra}
        if quantity not in _NUMERIC and quantity not in by_column:
            raise InputError("quantity", quantity, "must be a numeric column of the table")
        rows = self.select(model=model, point=point, where=where)
        xs = np.array([self._column(r, along) for r in rows])
        if len(np.unique(xs)) != len(xs):
            raise InputError(
                "along", along, "other swept axes vary too: fix them with where={name: value}"
            )
        if quantity in by_column:
            return xs, np.array([r.indices[by_column[quantity]] for r in rows], dtype=float)
        return xs, np.array([getattr(r, quantity) for r in rows], dtype=float)

    def _default_along(self, along: str | None) -> str:
        if along is not None:
            return ALIASES.get(along, along)
        swept = self.swept
        if not swept:
            return "speed_kmh"
        if len(swept) != 1:
            raise InputError("along", along, f"name the axis to plot against: {', '.join(swept)}")
        return swept[0]

    def critical(self, index: str = "nmv") -> list[dict[str, object]]:
        """The critical reference point of each case and model, and the profile maximum.

        The critical point by Sperling's Wz or an ISO 2631 a_w need not be the
        one by N_MV: each index has its own weighting.

        Parameters
        ----------
        index : str
            ``nmv`` (default) or another index of :attr:`indices`: the point
            with the largest value of that index.

        Returns
        -------
        list of dict
            One dict per case × model: ``case``, the swept values, ``speed_kmh``,
            ``track_A``, ``model``, ``point``, ``x_m``, ``N_MV``, then the
            index's column for another index, and ``x_max``, ``N_max`` (the
            maximum of N_MV(x) along the carbody).
        """
        index = self._check(index)
        keep = ["case", *self.names, *COLUMNS[1:7]]
        flag = "critical"
        if index != "nmv":
            keep.append(INDICES[index].column)
            flag = f"critical_{INDICES[index].column}"
        keep += ["x_max", "N_max"]
        return [{k: d[k] for k in keep} for d in self.records() if d[flag]]

    # ----------------------------------------------------------- export
    def to_dict(self) -> dict[str, object]:
        """The study as a JSON-ready dict.

        Returns
        -------
        dict
            ``axes``, ``models``, ``method``, ``standard``, then
            ``indices`` (with other indices than N_MV) and ``duration``
            (with the VDV), ``columns``, ``results`` (the records, NaN as
            null) and ``failures``.
        """
        return {
            "axes": [
                {"name": n, "values": [x if x == x else None for x in v]} for n, v in self.axes
            ],
            "models": list(self.models),
            "method": self.method,
            "standard": self.standard,
            **({"indices": list(self.indices)} if self.extra else {}),
            **({"duration": self.duration} if self.duration is not None else {}),
            "columns": list(self.columns),
            "results": [
                {
                    k: None if isinstance(v, float) and not math.isfinite(v) else v
                    for k, v in d.items()
                }
                for d in self.records()
            ],
            "failures": [
                {"case": f.case, "description": f.description, "error": f.error}
                for f in self.failures
            ],
        }

    def to_json(self, path: str | os.PathLike | None = None) -> str:
        """The JSON text of :meth:`to_dict`.

        Parameters
        ----------
        path : str or os.PathLike, optional
            Also write the text there, atomically.

        Returns
        -------
        str
            The JSON text, ending with a newline.
        """
        text = json_text(self.to_dict())
        if path is not None:
            write_atomic(path, text)
        return text

    def to_csv(self, path: str | os.PathLike | None = None) -> str:
        """The long table as CSV (full precision, empty cells for NaN/None).

        Parameters
        ----------
        path : str or os.PathLike, optional
            Also write the text there, atomically.

        Returns
        -------
        str
            The CSV text, a header line first.
        """
        text = study_csv(self.columns, self._column_values())
        if path is not None:
            write_atomic(path, text)
        return text

    def to_pandas(self):
        """The long table as a data frame.

        Returns
        -------
        pandas.DataFrame
            One row per :meth:`records` entry, with the :attr:`columns`.

        Raises
        ------
        InputError
            When pandas is not installed.
        """
        return _data_frame(self.records(), self.columns)

    def table(self, *, failures: bool = True) -> str:
        """A readable table; ``*`` marks the critical point of each case and model.

        With other comfort indices each of their columns carries its own mark
        (:func:`railss.studies.rows.study_table`).

        Parameters
        ----------
        failures : bool
            Close the table with the :meth:`failure_summary`.

        Returns
        -------
        str
            A header, one line per row and a legend.
        """
        return study_table(self, failures=failures)

    __str__ = table

    def plot(
        self,
        ax=None,
        *,
        along: str | None = None,
        quantity: str = "N_MV",
        models: Sequence[str] | None = None,
        mark_critical: bool = True,
    ):
        """Draw the quantity against one axis, a line per model and point.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Draw into these axes (new ones by default).
        along : str, optional
            The swept name on the abscissa (as for :meth:`values`).
        quantity : str
            A numeric column, as for :meth:`values`.
        models : sequence of str, optional
            The models to draw (default: all of the study's).
        mark_critical : bool
            Mark the critical point of each case.

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn into.
        """
        from ..plots.studies import plot_sweep

        return plot_sweep(
            self, ax=ax, along=along, quantity=quantity, models=models, mark_critical=mark_critical
        )
