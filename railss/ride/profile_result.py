"""The result of :func:`railss.comfort_profile`: N_MV and the other indices along the carbody."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .comfort_result import _column, _data_frame

__all__ = ["IndexProfile", "ProfileResult"]


@dataclass(frozen=True)
class IndexProfile:
    """One comfort index along the carbody, and its maximum.

    Parameters
    ----------
    index : str
        Name of the index (:data:`railss.standards.indices.INDICES`).
    values : ndarray
        The index at the grid positions of the profile.
    x_max : float
        Location of its maximum (the critical point by this index), m.
    value_max : float
        The maximum.
    """

    index: str
    values: np.ndarray
    x_max: float
    value_max: float


@dataclass(frozen=True)
class ProfileResult:
    """N_MV(x), and any other comfort index asked for, along the carbody at one speed and model.

    Parameters
    ----------
    speed_kmh : float
        Running speed, km/h.
    model : str
        ``flexible`` or ``rigid``.
    x_m : ndarray
        Positions from the front end, m.
    N_MV : ndarray
        Comfort index of eq. (29) at ``x_m``.
    x_max : float
        Location of the maximum of N_MV(x) (the true critical point), m.
    N_max : float
        The maximum of N_MV(x).
    indices : dict of str to IndexProfile
        The other indices asked for, by name; empty for N_MV alone.
    """

    speed_kmh: float
    model: str
    x_m: np.ndarray
    N_MV: np.ndarray
    x_max: float
    N_max: float
    indices: dict[str, IndexProfile] = field(default_factory=dict)

    def profile(self, index: str = "nmv") -> np.ndarray:
        """One comfort index along the carbody.

        Parameters
        ----------
        index : str
            ``nmv`` (default) or a name in :attr:`indices`.

        Returns
        -------
        ndarray
            The index at :attr:`x_m`.
        """
        return self.N_MV if index == "nmv" else self._get(index).values

    def maximum(self, index: str = "nmv") -> tuple[float, float]:
        """Location and value of the maximum of one index along the carbody.

        Parameters
        ----------
        index : str
            ``nmv`` (default) or a name in :attr:`indices`.

        Returns
        -------
        x_max : float
            Distance of the maximum from the front end, m.
        value_max : float
            The maximum of the index.
        """
        if index == "nmv":
            return self.x_max, self.N_max
        p = self._get(index)
        return p.x_max, p.value_max

    def _get(self, index: str) -> IndexProfile:
        if index not in self.indices:
            have = ", ".join(["nmv", *self.indices])
            raise InputError("index", index, f"was not computed (this profile has {have})")
        return self.indices[index]

    def to_dict(self) -> dict[str, object]:
        """The profile as a JSON-ready dict.

        Returns
        -------
        dict
            ``speed_kmh``, ``model``, ``x_m`` and ``N_MV`` (lists), ``x_max``,
            ``N_max``; with other indices, ``indices``: ``{column: {"values",
            "x_max", "max"}}``.
        """
        out: dict[str, object] = {
            "speed_kmh": self.speed_kmh,
            "model": self.model,
            "x_m": self.x_m.tolist(),
            "N_MV": self.N_MV.tolist(),
            "x_max": self.x_max,
            "N_max": self.N_max,
        }
        if self.indices:
            out["indices"] = {
                _column(n): {"values": p.values.tolist(), "x_max": p.x_max, "max": p.value_max}
                for n, p in self.indices.items()
            }
        return out

    def to_pandas(self):
        """The profile as a table.

        Returns
        -------
        pandas.DataFrame
            One row per grid position, with the columns ``x_m``, ``N_MV`` and
            the column of each other index.

        Raises
        ------
        InputError
            When pandas is not installed.
        """
        cols = ["x_m", "N_MV", *(_column(n) for n in self.indices)]
        data = np.column_stack([self.x_m, self.N_MV, *(p.values for p in self.indices.values())])
        return _data_frame([dict(zip(cols, map(float, row), strict=True)) for row in data], cols)

    def table(self, step: int = 1) -> str:
        """Positions and N_MV (and the other indices), with the maxima.

        Parameters
        ----------
        step : int
            Show every ``step``-th grid position.

        Returns
        -------
        str
            A header, one line per shown position, and the maximum of each index.
        """
        names = list(self.indices)
        cols = [_column(n) for n in names]
        head = f"{'x [m]':>8}  {'N_MV':>8}" + "".join(f"  {c:>13}" for c in cols)
        lines = [head]
        values = [p.values[::step] for p in self.indices.values()]
        for i, (x, n) in enumerate(zip(self.x_m[::step], self.N_MV[::step], strict=True)):
            lines.append(f"{x:8.3f}  {n:8.4f}" + "".join(f"  {v[i]:13.4f}" for v in values))
        lines.append(f"maximum N_MV = {self.N_max:.4f} at x = {self.x_max:.3f} m")
        for name, col in zip(names, cols, strict=True):
            p = self.indices[name]
            lines.append(f"maximum {col} = {p.value_max:.4f} at x = {p.x_max:.3f} m")
        return "\n".join(lines)

    __str__ = table

    def plot(self, ax=None):
        """Draw N_MV against position, with the maximum marked.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Draw into these axes (new ones by default).

        Returns
        -------
        matplotlib.axes.Axes
            The axes drawn into.
        """
        from ..plots.comfort import plot_profile

        return plot_profile(self, ax=ax)
