"""The actuator table of a closed-loop comfort result as arrays, its rows made on demand.

:func:`railss.comfort` with a controller keeps the r.m.s. force, the r.m.s.
stroke and the mean power of each actuator as flat arrays, one entry per
(model, speed, actuator) in that nesting order; :meth:`ActuatorColumns.rows`
gives the same :class:`railss.active.loopcov.ActuatorRow` objects, with the
same values, as :func:`railss.active.loopcov.actuator_rows` read from the
same covariances.  A speed-scheduled controller may drive other actuators at
other speeds: each entry names its own actuator.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .closedloop import ClosedLoop
from .loopcov import ActuatorRow
from .plant import SECONDARY_ACTUATORS

__all__ = ["ActuatorColumns", "actuator_block"]


def _readonly(a) -> np.ndarray:
    a = np.array(a)
    a.flags.writeable = False
    return a


def actuator_block(cl: ClosedLoop, aux: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Force, stroke and power of each actuator at each speed, as ``actuator_rows`` reads them.

    Parameters
    ----------
    cl : ClosedLoop
    aux : ndarray, shape (n, m, m)
        Covariance of the actuator signals at each of n speeds
        (:func:`railss.active.loopbatch.loop_covariance_batch`).

    Returns
    -------
    force_rms_N, stroke_rms_m, power_mean_W : ndarray, shape (n, f)
        r.m.s. force (N), r.m.s. secondary deflection (m; NaN for a carbody
        actuator, which has none) and mean power ``E[F v]`` (W) of the f
        actuators, in the controller's output order.
    """
    f = len(cl.actuators)
    rms = np.sqrt(np.clip(np.diagonal(aux, axis1=1, axis2=2), 0.0, None))
    k = {name: f + i for i, name in enumerate(SECONDARY_ACTUATORS)}
    stroke = np.full((len(aux), f), np.nan)
    for i, n in enumerate(cl.actuators):
        if n in k:
            stroke[:, i] = rms[:, k[n]]
    power = aux[:, np.arange(f), f + 2 + np.arange(f)]
    return rms[:, :f], stroke, power


@dataclass(frozen=True, eq=False)
class ActuatorColumns:
    """The actuator table of a comfort result, one entry per (model, speed, actuator).

    Parameters
    ----------
    speed_kmh : ndarray, shape (R,)
        Running speed of each entry, km/h.
    model : tuple of str
        ``flexible`` or ``rigid``, per entry.
    name : tuple of str
        The actuator (``F_sec1``, ``F_sec2``, ``F_x<pos>``), per entry.
    force_rms_N, stroke_rms_m, power_mean_W : ndarray, shape (R,)
        r.m.s. force (N), r.m.s. stroke (m; NaN for a carbody actuator,
        whose row carries None) and mean power (W).
    """

    speed_kmh: np.ndarray
    model: tuple[str, ...]
    name: tuple[str, ...]
    force_rms_N: np.ndarray
    stroke_rms_m: np.ndarray
    power_mean_W: np.ndarray

    def __post_init__(self) -> None:
        for key in ("speed_kmh", "force_rms_N", "stroke_rms_m", "power_mean_W"):
            object.__setattr__(self, key, _readonly(np.asarray(getattr(self, key), dtype=float)))

    @classmethod
    def from_blocks(cls, blocks: Sequence[tuple]) -> ActuatorColumns:
        """The table from blocks ``(model, speeds_kmh, names, force, stroke, power)``.

        Parameters
        ----------
        blocks : sequence of tuple
            In row order; each block holds n speeds and the f actuators its
            controller drives, ``force``, ``stroke`` and ``power`` of shape
            (n, f) (:func:`actuator_block`).

        Returns
        -------
        ActuatorColumns
        """
        speed, model, name, force, stroke, power = [], [], [], [], [], []
        for m, speeds, names, fr, sr, pw in blocks:
            f, n = len(names), len(speeds)
            speed.append(np.repeat(np.asarray(speeds, dtype=float), f))
            model += [m] * (n * f)
            name += list(names) * n
            force.append(np.asarray(fr).reshape(-1))
            stroke.append(np.asarray(sr).reshape(-1))
            power.append(np.asarray(pw).reshape(-1))
        cat = (lambda a: np.concatenate(a)) if blocks else (lambda a: np.zeros(0))
        return cls(cat(speed), tuple(model), tuple(name), cat(force), cat(stroke), cat(power))

    def __len__(self) -> int:
        return len(self.model)

    def rows(self) -> tuple[ActuatorRow, ...]:
        """One :class:`railss.active.loopcov.ActuatorRow` per entry, in order.

        Returns
        -------
        tuple of ActuatorRow
        """
        has = [n in SECONDARY_ACTUATORS for n in self.name]
        stroke = [s if h else None for s, h in zip(self.stroke_rms_m.tolist(), has, strict=True)]
        values = (self.speed_kmh.tolist(), self.model, self.name, self.force_rms_N.tolist())
        return tuple(
            ActuatorRow(*r) for r in zip(*values, stroke, self.power_mean_W.tolist(), strict=True)
        )
