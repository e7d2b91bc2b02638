r"""Tuned controller structures over the operating envelope: :func:`tune`.

The parameters θ of a controller structure
(:class:`railss.active.structures.ControllerStructure`: a band-pass skyhook,
the modal skyhook, a centre actuator's gain) are chosen within their bounds
for the lowest worst N_MV over a speed range, with every actuator's r.m.s.
force within a budget at every speed:

.. math::

    \min_{\theta \in [\theta_{lo}, \theta_{hi}]} \; \max_{V, x \in R} N_{MV}(x; V, \theta)
    \quad \text{s.t.} \quad \sigma_{F_a}(V, \theta) \le F_{max}
    \ \text{for every actuator } a \text{ and speed } V.

The values are the exact closed-loop covariances and the gradients are exact
(the structure's tangents ``dA_k/dθ ... dD_k/dθ`` through
:func:`railss.active.loopgrad.loop_channels`); the min-max is solved in its
epigraph form (:func:`railss.design.epigraph.solve_epigraph`), as
:func:`railss.optimize` does for vehicle parameters.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from ..active.structures import ControllerStructure
from ..errors import InputError
from ..progress import progress_bar
from ..realvalue import finite_real
from ..ride.comfort_profile import comfort_profile
from ..track.spectra import as_speeds
from ..vehicle.argument import as_vehicle
from .epigraph import ACTIVE_TOL, Evaluation, check_max_iter, solve_epigraph
from .optimize_result import ConstraintValue, OptimizeResult
from .terms import TermSpec, check_at, comfort_terms

__all__ = ["FORCE_CONSTRAINT", "FORCE_TARGET_MIN", "ControllerStructure", "tune"]

FORCE_CONSTRAINT = "force_rms_N"
"""The name of the force budget among the result's constraints."""

FORCE_TARGET_MIN = 1e-3
"""The smallest force budget accepted, N.  The solver works on the forces
divided by the budget (and their gradients likewise); a budget of a
millinewton keeps those quotients far inside the float range for any force a
railway actuator can give (a budget of 5e-324 N makes them infinite), and no
actuator is sized below it."""

_REGIONS = ("carbody", "between-pivots", "points")


class _Map:
    """The unit box of the solver to the structure's parameters (linear or log per parameter)."""

    def __init__(self, structure: ControllerStructure) -> None:
        self.names = structure.names
        self.lo = np.array([structure.bounds[n][0] for n in self.names])
        self.hi = np.array([structure.bounds[n][1] for n in self.names])
        self.log = np.array([structure.scales[n] == "log" for n in self.names])

    def theta(self, u: np.ndarray) -> np.ndarray:
        u = np.asarray(u, float)
        lin = self.lo + u * (self.hi - self.lo)
        with np.errstate(divide="ignore", invalid="ignore"):
            log = self.lo * (self.hi / self.lo) ** u
        return np.clip(np.where(self.log, log, lin), self.lo, self.hi)  # no rounding past a bound

    def dtheta(self, u: np.ndarray) -> np.ndarray:
        """dθ/du, elementwise."""
        with np.errstate(divide="ignore", invalid="ignore"):
            dlog = self.theta(u) * np.log(self.hi / self.lo)
        return np.where(self.log, dlog, self.hi - self.lo)

    def unit(self, theta: np.ndarray) -> np.ndarray:
        with np.errstate(divide="ignore", invalid="ignore"):
            log = np.log(theta / self.lo) / np.log(self.hi / self.lo)
        return np.where(self.log, log, (theta - self.lo) / (self.hi - self.lo))

    def values(self, u: np.ndarray) -> dict[str, float]:
        return dict(zip(self.names, self.theta(u).tolist(), strict=True))


def _check_target(force_rms_target) -> float:
    value = finite_real("force_rms_target", force_rms_target, error=InputError)
    if not value >= FORCE_TARGET_MIN:
        rule = f"must be a force of at least {FORCE_TARGET_MIN:g} N (and finite)"
        raise InputError("force_rms_target", force_rms_target, rule)
    return value


def tune(
    structure: ControllerStructure,
    vehicle=None,
    *,
    speeds_kmh,
    force_rms_target: float,
    region: str = "carbody",
    at: Sequence | None = None,
    track="poor",
    model: str = "flexible",
    max_iter: int = 100,
    progress: bool | None = None,
) -> OptimizeResult:
    """Tune a controller structure for the lowest worst N_MV under a force budget.

    Parameters
    ----------
    structure : ControllerStructure
        The family and its start values and bounds
        (:mod:`railss.active.structures`).
    vehicle : Vehicle, optional
        Table 1 by default (kept fixed).
    speeds_kmh : float or sequence of float
        The speeds of the envelope, km/h.
    force_rms_target : float
        The budget: r.m.s. force of each actuator at every speed and on every
        track at most this, N; finite and at least :data:`FORCE_TARGET_MIN`
        (1e-3 N).
    region : {'carbody', 'between-pivots', 'points'}
        Where N_MV is judged (as for :func:`railss.optimize`).
    at : str or sequence, optional
        Points for ``region='points'`` (names and positions, as for
        :func:`railss.optimize`).
    track : track or sequence of tracks
        The worst over all counts.
    model : {'flexible', 'rigid'}
    max_iter : int
        Iteration limit of the solver, an integer from 1 to
        :data:`railss.design.epigraph.MAX_ITER` (10000).
    progress : bool, optional
        Show a progress bar; by default when standard error is a terminal.

    Returns
    -------
    OptimizeResult
        ``parameters`` are the structure's, ``controller`` the tuned
        controller (``start_controller`` the start), ``constraints`` the
        worst actuator force (``force_rms_N``) against the budget;
        ``vehicle`` is the (unchanged) vehicle.

    Raises
    ------
    InputError
        For a structure that is not a ControllerStructure, a budget that is
        not a finite force of at least 1e-3 N, an iteration limit out of
        range, no speeds, an unknown region, bad points ``at``, or a closed
        loop the structure leaves unstable.
    """
    if not isinstance(structure, ControllerStructure):
        rule = "must be a railss.active.structures.ControllerStructure"
        raise InputError("structure", type(structure).__name__, rule)
    vehicle = as_vehicle(vehicle)
    target = _check_target(force_rms_target)
    max_iter = check_max_iter(max_iter)
    speeds = as_speeds(speeds_kmh)
    if not speeds:
        raise InputError("speeds_kmh", speeds_kmh, "must give at least one speed")
    if not isinstance(region, str) or region not in _REGIONS:
        raise InputError("region", region, f"must be one of {', '.join(_REGIONS)}")
    at = check_at(vehicle, at, region)
    tracks = tuple(track) if isinstance(track, list | tuple) else (track,)
    if not tracks:
        raise InputError("track", track, "must give at least one track")
    spec = TermSpec(tuple(speeds), region, at, "nmv", model, None, False)
    m = _Map(structure)
    kept: dict[bytes, list] = {}

    def evaluate(u):
        theta = m.values(u)
        K = structure.realize(theta)
        tangents = structure.tangents(theta)
        scale = m.dtheta(u)
        f, df, g, dg, terms = [], [], [], [], []
        for tr in tracks:
            t = comfort_terms(
                vehicle, replace(spec, controller=K), track=tr, gradient=(),
                controller_gradient=tangents, forces=True,
            )  # fmt: skip
            f.append(t.objective)
            df.append(t.objective_gradient * scale)
            g.append(t.forces.ravel() / target)
            dg.append(t.force_gradient.reshape(-1, len(m.names)) * scale / target)
            terms.append(t)
        kept[np.asarray(u).tobytes()] = terms
        n = len(m.names)
        return Evaluation(
            np.concatenate(f), np.concatenate(df).reshape(-1, n),
            np.concatenate(g), np.concatenate(dg).reshape(-1, n),
        )  # fmt: skip

    u0 = np.clip(m.unit(np.array([structure.start[n] for n in m.names])), 0.0, 1.0)
    with progress_bar(max_iter, enabled=progress, desc="tune", unit="eval") as bar:
        sol = solve_epigraph(evaluate, u0, max_iter=max_iter, callback=lambda u, ev: bar.update())
    start_terms, final_terms = kept[sol.history[0][0].tobytes()], kept[sol.u.tobytes()]
    theta0, theta = m.values(sol.history[0][0]), m.values(sol.u)
    K0, K = structure.realize(theta0), structure.realize(theta)
    feasible = sol.final.feasible
    status = "infeasible" if not feasible else ("converged" if sol.success else "not converged")
    return OptimizeResult(
        vehicle=vehicle,
        start_vehicle=vehicle,
        parameters=theta,
        start_parameters=theta0,
        bounds=dict(structure.bounds),
        objective=sol.final.objective,
        start_objective=sol.start.objective,
        constraints=(_force_value(final_terms, target),),
        start_constraints=(_force_value(start_terms, target),),
        status=status,
        message=sol.message,
        evaluations=len(sol.history),
        iterations=sol.iterations,
        history=tuple(
            (m.values(u), ev.objective, float(np.max(ev.g)) if len(ev.g) else 0.0)
            for u, ev in sol.history
        ),
        speeds_kmh=tuple(speeds),
        region=region,
        index="nmv",
        start_terms=tuple(start_terms),
        final_terms=tuple(final_terms),
        start_profile=_profile(vehicle, K0, final_terms, model, tracks),
        final_profile=_profile(vehicle, K, final_terms, model, tracks),
        controller=K,
        start_controller=K0,
    )


def _force_value(terms: list, target: float) -> ConstraintValue:
    worst = max(float(t.forces.max()) for t in terms)
    return ConstraintValue(
        FORCE_CONSTRAINT, worst, target, "N", abs(worst / target - 1) <= ACTIVE_TOL
    )


def _profile(vehicle, K, terms: list, model: str, tracks: tuple):
    """``(x, N(x))`` along the carbody with ``K`` at the optimum's worst speed and track."""
    k = int(np.argmax([float(np.max(t.objective)) for t in terms]))
    prof = comfort_profile(vehicle, terms[k].worst[0], model=model, track=tracks[k], controller=K)
    return np.asarray(prof.x_m), np.asarray(prof.N_MV)
