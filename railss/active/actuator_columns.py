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
from functools import cached_property

import numpy as np

from .loopcov import ActuatorRow
from .plant import SECONDARY_ACTUATORS

__all__ = ["ActuatorColumns", "actuator_block"]


def _readonly(a) -> np.ndarray:
    """``a`` as a read-only view (the caller's array keeps its own flag)."""
    a = np.asarray(a, dtype=float).view()
    a.flags.writeable = False
    return a


def actuator_block(names: Sequence[str], aux: np.ndarray) -> tuple[np.ndarray, ...]:
    """Force, stroke and power of each actuator at each speed, as ``actuator_rows`` reads them.

    Parameters
    ----------
    names : sequence of str
        The actuators the controller drives, in its output order (``ClosedLoop.actuators``).
    aux : ndarray, shape (n, m, m)
        Covariance of the actuator signals at each of n speeds
        (:func:`railss.active.loopbatch.loop_covariance_batch`), or only the entries
        read here (:func:`railss.active.looppoints.loop_point_batch`, NaN elsewhere).

    Returns
    -------
    force_rms_N, stroke_rms_m, power_mean_W : ndarray, shape (n, f)
        r.m.s. force (N), r.m.s. secondary deflection (m; NaN for a carbody
        actuator, which has none) and mean power ``E[F v]`` (W) of the f
        actuators, in the controller's output order.
    """
    f, aux = len(names), np.asarray(aux)
    rms = np.sqrt(np.clip(np.diagonal(aux, axis1=1, axis2=2), 0.0, None))
    k = {name: f + i for i, name in enumerate(SECONDARY_ACTUATORS)}
    stroke = np.full((len(aux), f), np.nan)
    for i, n in enumerate(names):
        if n in k:
            stroke[:, i] = rms[:, k[n]]
    power = aux[:, np.arange(f), f + 2 + np.arange(f)]
    return rms[:, :f], stroke, power


class ActuatorColumns:
    """The actuator table of a comfort result, one entry per (model, speed, actuator).

    Held as blocks of the actuator-signal covariances, one per (model, run of
    speeds that share a controller); the flat arrays below are read from them
    when first asked for, as :func:`actuator_block` reads them.

    Parameters
    ----------
    blocks : sequence of tuple
        ``(model, speeds_kmh, names, aux)`` in row order: n speeds, the f
        actuators the controller drives (its output order) and the covariance
        ``aux`` of the actuator signals at each speed, shape (n, m, m)
        (:func:`railss.active.looppoints.loop_point_batch`: the entries
        :func:`actuator_block` reads, NaN elsewhere).

    Attributes
    ----------
    speed_kmh : ndarray, shape (R,)
        Running speed of each entry, km/h.
    model, name : tuple of str
        The carbody model and the actuator (``F_sec1``, ``F_sec2``, ``F_x<pos>``) per entry.
    force_rms_N, stroke_rms_m, power_mean_W : ndarray, shape (R,)
        r.m.s. force (N), r.m.s. stroke (m; NaN for a carbody actuator,
        whose row carries None) and mean power (W).
    """

    def __init__(self, blocks: Sequence[tuple]) -> None:
        self.blocks = tuple((m, tuple(v), tuple(n), _readonly(a)) for m, v, n, a in blocks)

    def __len__(self) -> int:
        return sum(len(v) * len(n) for _, v, n, _ in self.blocks)

    def __reduce__(self):
        return (type(self), (self.blocks,))

    @cached_property
    def _flat(self) -> dict:
        speed, model, name, values = [], [], [], [[], [], []]
        for m, speeds, names, aux in self.blocks:
            f, n = len(names), len(speeds)
            speed.append(np.repeat(np.asarray(speeds, dtype=float), f))
            model += [m] * (n * f)
            name += list(names) * n
            for into, v in zip(values, actuator_block(names, aux), strict=True):
                into.append(v.reshape(-1))
        cat = [np.concatenate(c) if c else np.zeros(0) for c in (speed, *values)]
        for a in cat:
            a.flags.writeable = False
        keys = ("speed_kmh", "force_rms_N", "stroke_rms_m", "power_mean_W")
        return dict(zip(keys, cat, strict=True)) | {"model": tuple(model), "name": tuple(name)}

    speed_kmh = property(lambda self: self._flat["speed_kmh"])
    model = property(lambda self: self._flat["model"])
    name = property(lambda self: self._flat["name"])
    force_rms_N = property(lambda self: self._flat["force_rms_N"])
    stroke_rms_m = property(lambda self: self._flat["stroke_rms_m"])
    power_mean_W = property(lambda self: self._flat["power_mean_W"])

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
