"""The terms of an optimisation: worst comfort per speed over a region, and suspension outputs.

For one vehicle, one track and the speeds of the envelope,
:func:`comfort_terms` gives the values and the exact gradients of

* the comfort index over the region, one term per speed (``carbody``,
  ``between-pivots``: the maximum along it, whose gradient is the gradient at
  the maximiser, Danskin's theorem) or per (speed, point) (``points``);
* the r.m.s. suspension outputs at each speed (strokes ``d_sec`` and the
  wheel-load ratios ``Q_ratio``).

All of it comes from one call of
:func:`railss.ride.comfort_gradient.design_evaluation`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..covariance.suspension import SUSPENSION_OUTPUTS
from ..errors import InputError
from ..model.sensitivity import HEIGHTS, PARAMETERS
from ..realvalue import finite_real
from ..ride.comfort_gradient import design_evaluation
from ..track.standard import track_spectrum
from ..vehicle.carbody import carbody_points
from ..vehicle.params import Vehicle

__all__ = [
    "BETWEEN_PIVOTS_POINTS",
    "DIFFERENTIABLE",
    "TermSpec",
    "Terms",
    "check_at",
    "comfort_terms",
]

DIFFERENTIABLE = (*PARAMETERS, *HEIGHTS)
"""The parameters with exact gradients, which :func:`railss.optimize` can tune."""

BETWEEN_PIVOTS_POINTS = 97
"""Grid points between the pivots (both included) over which that region's maximum is taken."""


@dataclass(frozen=True)
class TermSpec:
    """What the terms are: speeds, region, index, model, controller, whether suspension outputs.

    Parameters
    ----------
    speeds_kmh : tuple of float
    region : {'carbody', 'between-pivots', 'points'}
    at : tuple, optional
        Points of ``region='points'`` (names or x in m); the three named points by default.
    index : str
    model : str
    controller : optional
    suspension : bool
    """

    speeds_kmh: tuple
    region: str
    at: tuple | None
    index: str
    model: str
    controller: object
    suspension: bool


@dataclass(frozen=True, eq=False)
class Terms:
    """Values and gradients for one vehicle on one track.

    Parameters
    ----------
    speeds_kmh : ndarray, shape (S,)
    track_label : str
    objective : ndarray, shape (m,)
        The comfort terms: one per speed, or per (speed, point) for ``points``.
    objective_gradient : ndarray, shape (m, n)
    where : tuple
        Each term's location: x in m, or the point's name.
    term_speed : ndarray, shape (m,)
        Each term's speed, km/h.
    suspension_names : tuple of str
    suspension : ndarray, shape (S, k)
        r.m.s. of each suspension output (empty without constraints).
    suspension_gradient : ndarray, shape (S, k, n)
    force_names : tuple of str
        The actuators (``forces=True``), else empty.
    forces : ndarray, shape (S, F)
        r.m.s. force of each actuator, N.
    force_gradient : ndarray, shape (S, F, n)
    """

    speeds_kmh: np.ndarray
    track_label: str
    objective: np.ndarray
    objective_gradient: np.ndarray
    where: tuple
    term_speed: np.ndarray
    suspension_names: tuple
    suspension: np.ndarray
    suspension_gradient: np.ndarray
    force_names: tuple = ()
    forces: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    force_gradient: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0)))

    @property
    def per_speed(self) -> np.ndarray:
        """The worst term at each speed."""
        return np.array([self.objective[self.term_speed == v].max() for v in self.speeds_kmh])

    @property
    def worst(self) -> tuple[float, float | str]:
        """``(speed_kmh, where)`` of the largest term."""
        k = int(np.argmax(self.objective))
        return float(self.term_speed[k]), self.where[k]


def check_at(vehicle: Vehicle, at, region: str) -> tuple | None:
    """The points ``at`` of ``region='points'``, checked: names and positions, or None.

    Parameters
    ----------
    vehicle : Vehicle
        Whose carbody the positions lie on.
    at : str, sequence or None
        A point name, or a list (or tuple, or array) of point names and
        positions x from the front end, m (0 <= x <= L).
    region : str
        The region; ``at`` goes with ``'points'`` only.

    Returns
    -------
    tuple or None
        The names and the positions (as floats), in order.

    Raises
    ------
    InputError
        Naming ``at``: not a name, a position or a list of them, an unknown
        name, a position off the carbody, an empty list, or ``at`` with
        another region.
    """
    if at is None:
        return None
    if region != "points":
        raise InputError("at", at, "goes with region='points'")
    if isinstance(at, str):
        at = [at]
    elif isinstance(at, np.ndarray) and at.ndim == 1:
        at = at.tolist()
    elif not isinstance(at, list | tuple):
        raise InputError("at", at, "must be a point name or a list of point names and positions, m")
    if not at:
        raise InputError("at", at, "must name at least one point or position")
    points = [p if isinstance(p, str) else finite_real("at", p, error=InputError) for p in at]
    for p in points:
        try:
            carbody_points(vehicle, **({"at": [p]} if isinstance(p, str) else {"x": [p]}))
        except InputError as err:
            raise InputError("at", p, err.rule) from None
    return tuple(points)


def _points(vehicle: Vehicle, spec: TermSpec) -> tuple[list, list[float]]:
    if spec.region == "between-pivots":
        named = dict(carbody_points(vehicle))
        x = np.linspace(named["front"], named["rear"], BETWEEN_PIVOTS_POINTS)
        return [float(v) for v in x], [float(v) for v in x]
    at = spec.at if spec.at is not None else ("front", "centre", "rear")
    pairs = carbody_points(
        vehicle,
        at=[p for p in at if isinstance(p, str)],
        x=[p for p in at if not isinstance(p, str)],
    )
    return [label for label, _ in pairs], [float(x) for _, x in pairs]


def comfort_terms(
    vehicle: Vehicle,
    spec: TermSpec,
    *,
    track,
    gradient,
    controller_gradient=None,
    forces: bool = False,
) -> Terms:
    """The terms of :class:`TermSpec` for one vehicle and track, with their gradients.

    Parameters
    ----------
    vehicle : Vehicle
        The design, validated.
    spec : TermSpec
        The region, speeds, index, model and controller.
    track : str, float or TrackSpectrum
        The track.
    gradient : sequence of str
        The parameters (of :data:`DIFFERENTIABLE`).
    controller_gradient : mapping, optional
        Tangents of the controller's realization, ``{name: (dA_k, dB_k,
        dC_k, dD_k)}``; their gradients follow the vehicle's.
    forces : bool
        Also the r.m.s. actuator forces and their gradients.

    Returns
    -------
    Terms
    """
    region = spec.region
    labels, xs = (["centre"], [vehicle.L / 2]) if region == "carbody" else _points(vehicle, spec)
    indices = () if spec.index == "nmv" else (spec.index,)
    ev = design_evaluation(
        vehicle, spec.model, spec.speeds_kmh, track_spectrum(track), x=xs, gradient=gradient,
        indices=("nmv", *indices), controller=spec.controller, suspension=spec.suspension,
        profile=region == "carbody", controller_gradient=controller_gradient, forces=forces,
    )  # fmt: skip
    speeds = np.asarray(spec.speeds_kmh, float)
    n = len(ev.names)
    if region == "carbody":
        if spec.index != "nmv":
            raise InputError("index", spec.index, "region 'carbody' is judged by nmv only")
        f = np.array([r.N_max for r in ev.profile])
        df = np.array([[r.gradient[p] for p in ev.names] for r in ev.profile]).reshape(-1, n)
        where = tuple(r.x_max_m for r in ev.profile)
        term_speed = speeds
    else:
        val = ev.N if spec.index == "nmv" else ev.index[spec.index]  # (S, P)
        dval = ev.dN if spec.index == "nmv" else ev.d_index[spec.index]  # (n, S, P)
        if region == "between-pivots":  # the grid maximum, its gradient at the maximiser
            k = np.argmax(val, axis=1)
            rows = np.arange(len(speeds))
            f, df = val[rows, k], dval[:, rows, k].T
            where = tuple(xs[i] for i in k)
            term_speed = speeds
        else:
            f, df = val.ravel(), dval.reshape(n, -1).T
            where = tuple(labels) * len(speeds)
            term_speed = np.repeat(speeds, len(labels))
    names = tuple(name for name, _ in SUSPENSION_OUTPUTS)
    if ev.suspension:
        rms = np.array([r.rms for r in ev.suspension]).reshape(len(speeds), len(names))
        drms = np.array([[r.gradient[p] for p in ev.names] for r in ev.suspension])
        drms = drms.reshape(len(speeds), len(names), n)
    else:
        rms, drms = np.zeros((len(speeds), 0)), np.zeros((len(speeds), 0, n))
        names = ()
    force = (ev.force_names, ev.force_rms, np.moveaxis(ev.d_force_rms, 0, -1)) if forces else ()
    label = track_spectrum(track).name
    return Terms(speeds, label, f, df, where, term_speed, names, rms, drms, *force)
