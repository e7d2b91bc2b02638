"""The rows of a study (one per case × model × point) and their text views: table and CSV."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from ..standards.indices import INDICES, row_value

__all__ = ["StudyRow", "column_values", "row_values", "study_csv", "study_table"]

_NO_INDICES = MappingProxyType({})

_HEAD = "V [km/h]  model     point       x [m]     N_MV  mod.err  x_max [m]    N_max"


@dataclass(frozen=True)
class StudyRow:
    """One row of a study: case × model × point.

    Parameters
    ----------
    case : int
        Index of the case in the grid.
    settings : tuple of float
        Values of the swept vehicle parameters (:attr:`SweepResult.names`).
    speed_kmh, track_A : float
        Running speed, km/h, and track constant A of eq. (23), rad·m.
    model, point : str
        Carbody model (``flexible``, ``rigid``) and point label.
    x_m : float
        Position from the front end, m (NaN for a failed case).
    N_MV : float
        Comfort index of eq. (29) (NaN for a failed case).
    a_w_rms : float
        r.m.s. weighted acceleration, m/s².
    model_error : float
        (N_flexible - N_rigid) / N_flexible at this case and point (Fig. 3);
        NaN unless both models are evaluated.
    critical : bool
        This point has the largest N_MV among the case's points for this model.
    x_max, N_max : float
        Location (m) and value of the maximum of N_MV(x) along the whole
        carbody for this case and model (NaN without a profile).
    error : str or None
        Why the case failed.
    indices : dict of str to float
        The other comfort indices asked for, by name (``sperling``, ...;
        :data:`railss.standards.indices.INDICES`); empty for N_MV alone.
    critical_for : tuple of str
        The other indices by which this point is the critical one (the
        largest value among the case's points for this model).
    """

    case: int
    settings: tuple[float, ...]
    speed_kmh: float
    track_A: float
    model: str
    point: str
    x_m: float
    N_MV: float
    a_w_rms: float
    model_error: float
    critical: bool
    x_max: float
    N_max: float
    error: str | None
    indices: Mapping[str, float] = field(default_factory=dict, hash=False)
    critical_for: tuple[str, ...] = ()

    def value(self, index: str = "nmv") -> float:
        """The value of one comfort index in this row.

        Parameters
        ----------
        index : str
            ``nmv`` (the N_MV field) or a name in :attr:`indices`.

        Returns
        -------
        float
            The index value (its unit is ``INDICES[index].unit``).
        """
        return row_value(self.N_MV, self.indices, index)

    def is_critical(self, index: str = "nmv") -> bool:
        """Whether this point is the critical one of its case and model by an index.

        Parameters
        ----------
        index : str
            ``nmv`` (the :attr:`critical` field) or a name in :attr:`indices`.

        Returns
        -------
        bool
            True when the point has the largest value of the index.
        """
        if index == "nmv":
            return self.critical
        self.value(index)  # raises for an index that was not computed
        return index in self.critical_for


def _flat(values: np.ndarray) -> list[float]:
    """The values as a flat list of floats, NaN as the one object ``math.nan``.

    Rows then compare equal when their NaN cells are in the same places.
    """
    nan = math.nan
    return [nan if v != v else v for v in values.ravel().tolist()]


def row_values(result) -> Iterator[tuple]:
    """Values of every row of a study, in :class:`StudyRow` order, settings as one tuple.

    Parameters
    ----------
    result : SweepResult
        The study, its results as arrays.

    Yields
    ------
    tuple
        One row: the fields of :class:`StudyRow`, in order.
    """
    n, n_models, n_points = result.N_MV.shape
    with np.errstate(invalid="ignore", divide="ignore"):
        err = _flat(result.model_error)
    crit = result.critical_index.ravel().tolist()
    N, aw = _flat(result.N_MV), _flat(result.a_w_rms)
    xm, xmax, Nmax = _flat(result.x_m), _flat(result.x_max), _flat(result.N_max)
    settings = [tuple(s) for s in result.grid.settings.tolist()]
    speeds, tracks = result.grid.speed_kmh.tolist(), result.grid.track_A.tolist()
    errors, extra = result.errors, result.extra
    ix = {k: _flat(result.index_values[k]) for k in extra}
    ix_crit = {k: result.critical_by(k).ravel().tolist() for k in extra}
    for i, case in enumerate(range(result.grid.start, result.grid.start + n)):
        e = errors.get(case)
        for m, model in enumerate(result.models):
            im = i * n_models + m
            for p, point in enumerate(result.points):
                if extra:
                    values = {k: ix[k][im * n_points + p] for k in extra}
                    crit_for = tuple(k for k in extra if ix_crit[k][im] == p)
                else:
                    values, crit_for = _NO_INDICES, ()
                yield (
                    case,
                    settings[i],
                    speeds[i],
                    tracks[i],
                    model,
                    point,
                    xm[i * n_points + p],
                    N[im * n_points + p],
                    aw[im * n_points + p],
                    err[i * n_points + p],
                    crit[im] == p,
                    xmax[im],
                    Nmax[im],
                    e,
                    values,
                    crit_for,
                )


def column_values(result) -> Iterator[tuple]:
    """Values of every row of a study, in the order of its columns.

    Parameters
    ----------
    result : SweepResult
        The study.

    Yields
    ------
    tuple
        One row, in the order of :attr:`railss.studies.result.SweepResult.columns`.
    """
    extra = result.extra
    if not extra:
        for v in row_values(result):
            yield (v[0], *v[1], *v[2:14])
        return
    for v in row_values(result):
        crit = tuple(k in v[15] for k in extra)
        yield (v[0], *v[1], *v[2:9], *v[14].values(), *v[9:11], *crit, *v[11:14])


def _cell(value):
    """A CSV cell: full precision, empty for NaN and None."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return repr(value) if isinstance(value, float) else value


def _cells(column: tuple) -> list:
    """The CSV cells of one column: :func:`_cell` of each value, each distinct float once.

    The settings, the speed, the track and the positions repeat down a study's
    column, and ``repr`` of a float is most of the cost of the CSV text.
    """
    if not all(type(v) is float for v in column):
        return [_cell(v) for v in column]
    distinct = set(column)
    if 2 * len(distinct) > len(column):
        return ["" if v != v else repr(v) for v in column]
    text = {v: "" if v != v else repr(v) for v in distinct}
    try:
        return [text[v] for v in column]
    except KeyError:  # a NaN that is not the one object math.nan
        return ["" if v != v else repr(v) for v in column]


def study_csv(columns, rows) -> str:
    """The long table as CSV: full precision, empty cells for NaN and None.

    Parameters
    ----------
    columns : sequence of str
        The header (:attr:`railss.studies.result.SweepResult.columns`).
    rows : iterable of sequence
        The values of each row, in the order of `columns`.

    Returns
    -------
    str
        The CSV text, a header line first.
    """
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    columns = [_cells(c) for c in zip(*rows, strict=True)]  # column by column
    w.writerows(zip(*columns, strict=True))
    return buf.getvalue()


def study_table(result, *, failures: bool = True) -> str:
    """A readable table of a study; ``*`` marks the critical point of each case and model.

    With N_MV alone the mark follows the row; with other comfort indices each
    of their columns carries its own mark, the critical point by that index.

    Parameters
    ----------
    result : SweepResult
        The study (:func:`railss.studies.sweep.sweep`).
    failures : bool
        Close the table with the :meth:`~railss.studies.result.SweepResult.failure_summary`.

    Returns
    -------
    str
        A header, one line per row and a legend.
    """
    extra = result.extra
    cols = [INDICES[n].column for n in extra]
    widths = [max(9, len(c) + 1) for c in cols]
    head = [f"{'case':>5}", *(f"{n:>10}" for n in result.names), _HEAD]
    lines = ["  ".join(head) + "".join(f"  {c:>{w}}" for c, w in zip(cols, widths, strict=True))]
    for r in result.rows:
        cells = [f"{r.case:5d}", *(f"{v:10.4g}" for v in r.settings)]
        cells += [f"{r.speed_kmh:8.1f}", f"{r.model:<8}", f"{r.point:<8}"]
        if r.error is not None:
            cells.append(f"failed: {r.error}")
            lines.append("  ".join(cells))
            continue
        err = "" if math.isnan(r.model_error) else f"{100 * r.model_error:6.1f}%"
        cells += [f"{r.x_m:7.3f}", f"{r.N_MV:7.4f}", f"{err:>7}", f"{r.x_max:9.3f}"]
        if not extra:  # N_MV alone: the mark follows the row
            cells.append(f"{r.N_max:7.4f}" + ("  *" if r.critical else ""))
            lines.append("  ".join(cells))
            continue
        line = "  ".join([*cells, f"{r.N_max:7.4f}"]) + ("*" if r.critical else " ")
        for n, w in zip(extra, widths, strict=True):
            line += f" {r.indices[n]:{w}.4f}{'*' if n in r.critical_for else ' '}"
        lines.append(line.rstrip())
    if not extra:
        lines.append(
            "* critical reference point; mod.err = (N_flexible - N_rigid)/N_flexible; "
            "x_max, N_max: maximum of N_MV(x) along the carbody"
        )
    else:
        lines.append(
            "* critical reference point by N_MV (after N_max) and by each other index; "
            "mod.err = (N_flexible - N_rigid)/N_flexible; x_max, N_max: maximum of N_MV(x)"
        )
        units = ", ".join(
            f"{INDICES[n].column} in {INDICES[n].unit}" for n in extra if INDICES[n].unit
        )
        if units:
            vdv = f"; VDV over T = {result.duration:g} s" if "vdv" in extra else ""
            lines.append(f"({units}{vdv})")
    summary = result.failure_summary() if failures else ""
    if summary:
        lines.append(summary)
    return "\n".join(lines)
