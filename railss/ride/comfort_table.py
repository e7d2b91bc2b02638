"""The flat views of a :class:`~railss.ride.comfort_result.ComfortResult`, read from its arrays.

Each function gives what the rows would give (``[r.to_dict() for r in
result.rows]``, the text table, the data frame) without making the
:class:`~railss.ride.comfort_row.ComfortRow` objects: every column is turned
into Python scalars once (``ndarray.tolist``) and the views are zipped from
those lists.
"""

from __future__ import annotations

import numpy as np

from ..active.loopcov import actuator_table
from ..standards.indices import INDICES
from .comfort_row import _column, _data_frame, _extra, _flat
from .suspension_result import profile_lines, suspension_table

__all__ = ["comfort_records", "comfort_text", "flat_columns", "gradient_frame"]


def flat_columns(result) -> dict[str, list]:
    """Every column of ``result`` as one list over its rows, in row order.

    Parameters
    ----------
    result : ComfortResult

    Returns
    -------
    dict of str to list
        ``speed_kmh``, ``model``, ``point``, ``x_m``, then each value column
        of ``result.data``; with gradients also ``gradient:<column>``, one
        list of the q derivatives per row.
    """
    M, S, P = result.shape
    out: dict[str, list] = {"speed_kmh": np.repeat(np.tile(result.speeds_kmh, M), P).tolist()}
    out["model"] = [m for m in result.models for _ in range(S * P)]
    out["point"] = [label for label, _ in result.points] * (M * S)
    out["x_m"] = [x for _, x in result.points] * (M * S)
    for name, a in result.data.items():
        out[name] = a.ravel().tolist()
    q = len(result.gradient_names)
    for name, g in result.gradients.items():
        out[f"gradient:{name}"] = g.reshape(q, -1).T.tolist()
    return out


def _gradient_keys(result) -> list[tuple[str, str]]:
    """(dict key, column) of each gradient of a row dict, in the rows' order."""
    if not result.gradient_names:
        return []
    cols = [_column(n) for n in _extra(result.indices)]
    return [("gradient", "N_MV"), *((f"gradient_{c}", c) for c in cols)]


def comfort_records(result) -> list[dict[str, object]]:
    """``[row.to_dict() for row in result.rows]``, from the arrays.

    Parameters
    ----------
    result : ComfortResult

    Returns
    -------
    list of dict
    """
    flat, columns = result._flat, result.columns
    records = [
        dict(zip(columns, v, strict=True)) for v in zip(*(flat[c] for c in columns), strict=True)
    ]
    names = result.gradient_names
    for key, col in _gradient_keys(result):
        for rec, g in zip(records, flat[f"gradient:{col}"], strict=True):
            rec[key] = dict(zip(names, g, strict=True))
    return records


def gradient_frame(result, table: str = "comfort"):
    """The data frame of :meth:`ComfortResult.to_pandas` (``table`` checked by the caller).

    Parameters
    ----------
    result : ComfortResult
    table : {'comfort', 'suspension', 'profile'}

    Returns
    -------
    pandas.DataFrame
        The comfort table with a column ``d<column>/d<p>`` per gradient, or
        the suspension or profile rows flattened the same way.
    """
    if table in ("suspension", "profile"):
        records = [_flat(r.to_dict()) for r in getattr(result, table)]
        return _data_frame(records, list(records[0]) if records else [])
    flat = result._flat
    frame = {c: flat[c] for c in result.columns}
    for _, col in _gradient_keys(result):
        by_row = flat[f"gradient:{col}"]
        for k, p in enumerate(result.gradient_names):
            frame[f"d{col}/d{p}"] = [g[k] for g in by_row]
    return _data_frame(frame, list(frame))


def _tail(result) -> list[str]:
    rows, susp, prof = result.actuators, result.suspension, result.profile
    out = ["", actuator_table(rows)] if rows else []
    out += ["", suspension_table(susp)] if susp else []
    return out + (["", profile_lines(prof)] if prof else [])


def comfort_text(result) -> str:
    """The text of :meth:`ComfortResult.table`; ``*`` marks the critical points.

    Parameters
    ----------
    result : ComfortResult

    Returns
    -------
    str
    """
    extra = _extra(result.indices)
    crit = {n: set(result._critical_flat(n)) for n in ["nmv", *extra]}
    widths = {n: max(9, len(_column(n)) + 1) for n in extra}
    head = (
        f"{'speed [km/h]':>12}  {'model':<8}  {'point':<10}  {'x [m]':>7}  "
        f"{'a_w rms [m/s2]':>14}  {'N_MV':>7}"
    )
    lines = [head + "".join(f"  {_column(n):>{widths[n]}}" for n in extra)]
    flat = result._flat
    order = ("speed_kmh", "model", "point", "x_m", "a_w_rms", "N_MV")
    base = zip(*(flat[c] for c in order), strict=True)
    others = [flat[_column(n)] for n in extra]
    for k, (v, model, point, x, a_w, N) in enumerate(base):
        line = f"{v:12.6g}  {model:<8}  {point:<10}  {x:7.3f}  {a_w:14.5f}  {N:7.4f}"
        if not extra:  # N_MV alone: the mark follows the row
            lines.append(line + ("  *" if k in crit["nmv"] else ""))
            continue
        line += "*" if k in crit["nmv"] else " "
        for n, vals in zip(extra, others, strict=True):
            line += f" {vals[k]:{widths[n]}.4f}{'*' if k in crit[n] else ' '}"
        lines.append(line.rstrip())
    if not extra:
        lines.append("* critical point (largest N_MV) of each model and speed")
        return "\n".join(lines + _tail(result))
    lines.append("* critical point (largest value of the column) of each model and speed")
    units = ", ".join(f"{_column(n)} in {INDICES[n].unit}" for n in extra if INDICES[n].unit)
    if units:
        vdv = f"; VDV over T = {result.duration:g} s" if "vdv" in result.indices else ""
        lines.append(f"({units}{vdv})")
    return "\n".join(lines + _tail(result))
