"""One row of a comfort result: N_MV and the other indices at one (speed, model, point).

The rows of :class:`railss.ride.comfort_result.ComfortResult` are
:class:`ComfortRow` objects made from its arrays when asked for; a row can
also be built and compared by hand.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from ..errors import InputError
from ..standards.indices import INDICES, row_value

__all__ = ["COMFORT_COLUMNS", "ComfortRow"]

COMFORT_COLUMNS = ("speed_kmh", "model", "point", "x_m", "N_MV", "a_w_rms")
"""Columns of :meth:`ComfortResult.to_pandas` for N_MV alone (the other indices follow)."""


def _data_frame(records, columns: Sequence[str]):
    """A :class:`pandas.DataFrame` of ``records`` (dicts, or lists by column); pandas on use."""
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
