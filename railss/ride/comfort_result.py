"""Result objects of the comfort indices: rows per (speed, model, point) and profiles along x.

:func:`railss.ride.comfort_index.comfort` returns a :class:`ComfortResult` of
:class:`ComfortRow` and :func:`railss.ride.comfort_index.comfort_profile` a
:class:`~railss.ride.profile_result.ProfileResult`.  Every row carries N_MV (eq. 29) and the r.m.s.
of the
Wa·Wb-weighted acceleration; the other comfort indices of
:data:`railss.standards.indices.INDICES` that were asked for are in ``indices``, keyed by
the index name, and appear in tables and dicts under their column names
(``Wz``, ``a_w_iso2631_1``, ``a_w_iso2631_4``, ``VDV``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..active.loopcov import ActuatorRow, actuator_table
from ..errors import InputError
from ..standards.indices import INDICES, row_value
from .suspension_result import ProfileMaxRow, SuspensionRow, profile_lines, suspension_table

__all__ = ["COMFORT_COLUMNS", "ComfortResult", "ComfortRow"]

COMFORT_COLUMNS = ("speed_kmh", "model", "point", "x_m", "N_MV", "a_w_rms")
"""Columns of :meth:`ComfortResult.to_pandas` for N_MV alone (the other indices follow)."""


def _data_frame(records: list[dict[str, object]], columns: Sequence[str]):
    """A :class:`pandas.DataFrame` of ``records``; pandas is imported here, on first use."""
    try:
        import pandas as pd
    except ImportError:
        raise InputError("to_pandas", "pandas", "needs pandas installed") from None
    return pd.DataFrame(records, columns=list(columns))


def _flat(d: dict) -> dict:
    """A row's dict with its gradients as columns ``dN_MV/d<p>`` (``d<name>/d<p>``)."""
    out = {k: v for k, v in d.items() if not k.startswith("gradient")}
    for key, grad in d.items():
        if key.startswith("gradient"):
            of = key[len("gradient_") :] or next(k for k in ("rms", "N_max", "N_MV") if k in d)
            out.update({f"d{of}/d{p}": g for p, g in grad.items()})
    return out


def _extra(indices: Sequence[str]) -> list[str]:
    """The indices other than ``nmv`` (whose value is the N_MV field), in order."""
    return [name for name in indices if name != "nmv"]


def _column(name: str) -> str:
    return INDICES[name].column


def _actuator_lines(rows, suspension=(), profile=()) -> list[str]:
    out = ["", actuator_table(rows)] if rows else []
    out += ["", suspension_table(suspension)] if suspension else []
    return out + (["", profile_lines(profile)] if profile else [])


@dataclass(frozen=True)
class ComfortRow:
    """N_MV, and any other comfort index asked for, at one (speed, model, point).

    Parameters
    ----------
    speed_kmh : float
        Running speed, km/h.
    model : str
        ``flexible`` or ``rigid``.
    point : str
        ``front``, ``centre``, ``rear`` or ``x=<value>``.
    x_m : float
        Distance from the front end of the carbody, m.
    N_MV : float
        Comfort index of eq. (29) (Gaussian definition).
    a_w_rms : float
        r.m.s. of the Wa·Wb-weighted vertical acceleration, m/s².
    indices : dict of str to float
        The other indices asked for, by name (``sperling``, ``iso2631-1``,
        ``iso2631-4``, ``vdv``; :data:`railss.standards.indices.INDICES`); empty for
        N_MV alone.
    gradient : dict of str to float
        dN_MV/dp per named parameter, SI per unit of the parameter
        (``comfort(..., gradient=[...])``); empty otherwise.
    index_gradient : dict of str to dict
        The same for each other index, by index name.
    """

    speed_kmh: float
    model: str
    point: str
    x_m: float
    N_MV: float
    a_w_rms: float
    indices: dict[str, float] = field(default_factory=dict, hash=False)
    gradient: dict[str, float] = field(default_factory=dict, hash=False)
    index_gradient: dict[str, dict[str, float]] = field(default_factory=dict, hash=False)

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

    def to_dict(self) -> dict[str, object]:
        """The row as a JSON-ready dict.

        Returns
        -------
        dict
            ``speed_kmh``, ``model``, ``point``, ``x_m``, ``N_MV``, ``a_w_rms``,
            then one entry per other index under its column name (``Wz``, ...).
        """
        out: dict[str, object] = {
            "speed_kmh": self.speed_kmh,
            "model": self.model,
            "point": self.point,
            "x_m": self.x_m,
            "N_MV": self.N_MV,
            "a_w_rms": self.a_w_rms,
        }
        for name, val in self.indices.items():
            out[_column(name)] = val
        if self.gradient:
            out["gradient"] = dict(self.gradient)
        for name, grad in self.index_gradient.items():
            out[f"gradient_{_column(name)}"] = dict(grad)
        return out


@dataclass(frozen=True)
class ComfortResult:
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
