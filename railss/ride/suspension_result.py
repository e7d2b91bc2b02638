"""Rows of the suspension outputs and of the maximum of N_MV along the carbody, with gradients."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["ProfileMaxRow", "SuspensionRow", "profile_lines", "suspension_table"]


@dataclass(frozen=True)
class SuspensionRow:
    """The r.m.s. of one suspension output at one (speed, model).

    Parameters
    ----------
    speed_kmh : float
    model : str
    name : str
        ``d_sec1``, ``d_prim3``, ``Q_dyn2``, ``Q_ratio4``, ...
        (:data:`railss.covariance.suspension.SUSPENSION_OUTPUTS`).
    rms : float
        In ``unit``.
    unit : str
        ``m``, ``N`` or ``-``.
    gradient : dict of str to float
        d rms / d parameter, per unit of the parameter (empty without a request).
    """

    speed_kmh: float
    model: str
    name: str
    rms: float
    unit: str
    gradient: dict[str, float] = field(default_factory=dict, hash=False)

    def to_dict(self) -> dict[str, object]:
        """The row as a JSON-ready dict.

        Returns
        -------
        dict
            ``{speed_kmh, model, name, rms, unit}`` and ``gradient`` when there is one.
        """
        out: dict[str, object] = {
            "speed_kmh": self.speed_kmh,
            "model": self.model,
            "name": self.name,
            "rms": self.rms,
            "unit": self.unit,
        }
        return out | ({"gradient": dict(self.gradient)} if self.gradient else {})


@dataclass(frozen=True)
class ProfileMaxRow:
    """The maximum of N_MV(x) along the whole carbody at one (speed, model).

    Parameters
    ----------
    speed_kmh : float
    model : str
    x_max_m : float
        Where the maximum is, m from the front end.
    N_max : float
        The maximum (eq. 29).
    gradient : dict of str to float
        dN_max / d parameter: by Danskin's theorem the derivative of N_MV at
        the fixed location ``x_max`` (where the maximum is unique).
    """

    speed_kmh: float
    model: str
    x_max_m: float
    N_max: float
    gradient: dict[str, float] = field(default_factory=dict, hash=False)

    def to_dict(self) -> dict[str, object]:
        """The row as a JSON-ready dict.

        Returns
        -------
        dict
            ``{speed_kmh, model, x_max_m, N_max}`` and ``gradient`` when there is one.
        """
        out: dict[str, object] = {
            "speed_kmh": self.speed_kmh,
            "model": self.model,
            "x_max_m": self.x_max_m,
            "N_max": self.N_max,
        }
        return out | ({"gradient": dict(self.gradient)} if self.gradient else {})


def suspension_table(rows) -> str:
    """A text table: one line per (speed, model), one column per output.

    Parameters
    ----------
    rows : sequence of SuspensionRow

    Returns
    -------
    str
    """
    if not rows:
        return ""
    names = list(dict.fromkeys(r.name for r in rows))
    units = {r.name: r.unit for r in rows}
    head = f"{'speed [km/h]':>12}  {'model':<8}" + "".join(
        f"  {n + ' [' + units[n] + ']':>14}" for n in names
    )
    lines, by_key = [head], {}
    for r in rows:
        by_key.setdefault((r.speed_kmh, r.model), {})[r.name] = r.rms
    for (v, model), vals in by_key.items():
        lines.append(f"{v:12.6g}  {model:<8}" + "".join(f"  {vals[n]:14.5g}" for n in names))
    lines.append("suspension outputs, r.m.s. (exact covariance, whole band)")
    return "\n".join(lines)


def profile_lines(rows) -> str:
    """One line per (speed, model): the maximum of N_MV along the carbody and where it is.

    Parameters
    ----------
    rows : sequence of ProfileMaxRow

    Returns
    -------
    str
    """
    return "\n".join(
        f"max N_MV along the carbody at {r.speed_kmh:g} km/h ({r.model}): "
        f"{r.N_max:.4f} at x = {r.x_max_m:.3f} m"
        for r in rows
    )
