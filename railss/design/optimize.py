r"""Suspension optimisation over the operating envelope: :func:`optimize`.

The design problem of a railway engineer: choose a few vehicle parameters,
each within bounds, so that the worst comfort index over a range of speeds
(and tracks, and a region of the carbody) is as low as it can be, while the
suspension's r.m.s. strokes and dynamic wheel loads stay within limits at
every speed:

.. math::

    \min_{p \in [p_{lo}, p_{hi}]} \; \max_{V, \text{track}, x \in R} N_{MV}(x; V, p)
    \quad \text{s.t.} \quad \sigma_{d_{sec}}(V, p) \le d_{max}, \quad
    \sigma_{Q}(V, p) / Q_{stat} \le r_{max}.

Every value is the exact covariance of eq. (29) and every gradient is exact
(:func:`railss.design.terms.comfort_terms`); the whole-carbody maximum enters
through the location of the profile maximum (Danskin's theorem), and the
min-max is solved in its epigraph form (:mod:`railss.design.epigraph`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..model.sensitivity import REFUSED
from ..progress import progress_bar
from ..realvalue import finite_bounds
from ..ride.comfort_profile import comfort_profile
from ..standards.indices import check_index
from ..track.spectra import as_speeds
from ..vehicle.argument import as_vehicle
from ..vehicle.equipment import equipment_parameters
from ..vehicle.params import Vehicle, parameter_range
from .epigraph import ACTIVE_TOL, Evaluation, check_max_iter, solve_epigraph
from .optimize_result import ConstraintValue, OptimizeResult
from .terms import DIFFERENTIABLE, TermSpec, check_at, comfort_terms
from .tune import FORCE_CONSTRAINT, ControllerStructure, tune

__all__ = ["CONSTRAINTS", "OBJECTIVES", "REGIONS", "optimize"]

REGIONS = ("carbody", "between-pivots", "points")
"""Where the comfort index is judged: the whole carbody (ends included), the
length between the pivots, or named points (``at``)."""

OBJECTIVES = ("max",)
"""The objective over the envelope: the worst value."""

CONSTRAINTS = {
    "stroke_rms_m": (("d_sec1", "d_sec2"), "m", "r.m.s. secondary deflection at each pivot"),
    "q_ratio": (
        ("Q_ratio1", "Q_ratio2", "Q_ratio3", "Q_ratio4"),
        "",
        "r.m.s. dynamic axle load over the static axle load",
    ),
}
"""Constraint name -> (the suspension outputs it limits, unit, meaning); each
limit holds at every speed and on every track."""


@dataclass(frozen=True)
class _Problem:
    vehicle: Vehicle
    names: tuple[str, ...]
    lo: np.ndarray
    hi: np.ndarray
    spec: TermSpec
    tracks: tuple
    limits: tuple[tuple[str, float], ...]

    def vehicle_at(self, u: np.ndarray) -> Vehicle:
        p = self.lo + np.asarray(u) * (self.hi - self.lo)
        return self.vehicle.replace(**dict(zip(self.names, p.tolist(), strict=True)))

    def evaluate(self, u: np.ndarray) -> tuple[Evaluation, list]:
        """The objective terms and the scaled constraints at ``u``, with their gradients."""
        vehicle = self.vehicle_at(u)
        width = self.hi - self.lo
        f, df, g, dg, terms = [], [], [], [], []
        for track in self.tracks:
            t = comfort_terms(vehicle, self.spec, track=track, gradient=self.names)
            f.append(t.objective)
            df.append(t.objective_gradient * width)
            for name, limit in self.limits:
                outputs = CONSTRAINTS[name][0]
                idx = [t.suspension_names.index(o) for o in outputs]
                g.append(t.suspension[:, idx].ravel() / limit)
                dg.append(
                    t.suspension_gradient[:, idx].reshape(-1, len(self.names)) * width / limit
                )
            terms.append(t)
        n = len(self.names)
        ev = Evaluation(
            f=np.concatenate(f),
            df=np.concatenate(df).reshape(-1, n),
            g=np.concatenate(g) if g else np.zeros(0),
            dg=np.concatenate(dg).reshape(-1, n) if dg else np.zeros((0, n)),
        )
        return ev, terms


def _check_params(vehicle: Vehicle, params) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    if not isinstance(params, Mapping) or not params:
        raise InputError("params", params, "must be a non-empty mapping {name: (lo, hi)}")
    names, lo, hi = [], [], []
    equipment = equipment_parameters(vehicle)
    for name, bounds in params.items():
        if name not in DIFFERENTIABLE and name not in equipment:
            why = REFUSED.get(name) or (
                f"is not a continuous parameter; known: {', '.join(DIFFERENTIABLE)}"
                + (f", {', '.join(equipment)}" if equipment else "")
            )
            raise InputError("params", name, why)
        a, b = finite_bounds(name, bounds)
        if name in equipment:  # the item's own rules, at both bounds
            for value in (a, b):
                try:
                    vehicle.replace(**{name: value})
                except InputError as err:
                    raise InputError(name, bounds, f"bound {value:g}: {err.rule}") from None
            start = equipment[name]
        else:
            low, high = parameter_range(name)
            if a < low or b > high:
                raise InputError(name, bounds, f"bounds must lie within [{low:g}, {high:g}]")
            start = getattr(vehicle, name)
        if not a <= start <= b:
            raise InputError(name, bounds, f"bounds must contain the start value {start:g}")
        names.append(name)
        lo.append(a)
        hi.append(b)
    return tuple(names), np.array(lo), np.array(hi)


def _check_constraints(constraints) -> tuple[tuple[str, float], ...]:
    if constraints is None:
        return ()
    if not isinstance(constraints, Mapping):
        raise InputError("constraints", constraints, "must be a mapping {name: limit}")
    out = []
    for name, limit in constraints.items():
        if name not in CONSTRAINTS:
            raise InputError(
                "constraints", name, f"is not a constraint; known: {', '.join(CONSTRAINTS)}"
            )
        try:
            value = float(limit)
        except (TypeError, ValueError):
            raise InputError(name, limit, "the limit must be a number") from None
        if not (math.isfinite(value) and value > 0):
            raise InputError(name, limit, "the limit must be positive and finite")
        out.append((name, value))
    return tuple(out)


def _constraint_values(problem: _Problem, terms: list, ev: Evaluation) -> list[ConstraintValue]:
    out = []
    for name, limit in problem.limits:
        outputs, unit, _ = CONSTRAINTS[name]
        worst = max(
            float(t.suspension[:, [t.suspension_names.index(o) for o in outputs]].max())
            for t in terms
        )
        out.append(ConstraintValue(name, worst, limit, unit, abs(worst / limit - 1) <= ACTIVE_TOL))
    return out


def optimize(
    vehicle: Vehicle | None = None,
    *,
    params: Mapping[str, tuple[float, float]] | None = None,
    speeds_kmh,
    region: str = "carbody",
    at: Sequence | None = None,
    index: str = "nmv",
    track="poor",
    model: str = "flexible",
    controller=None,
    constraints: Mapping[str, float] | None = None,
    objective: str = "max",
    max_iter: int = 100,
    progress: bool | None = None,
) -> OptimizeResult:
    """Tune vehicle parameters within bounds for the lowest worst comfort index.

    Parameters
    ----------
    vehicle : Vehicle, optional
        The start design; Table 1 by default.
    params : mapping
        ``{name: (lo, hi)}``: the continuous parameters to tune, each with its
        bounds (required); the start value must lie within them.
    speeds_kmh : float or sequence of float
        The speeds of the envelope, km/h.
    region : {'carbody', 'between-pivots', 'points'}
        Where the index is judged: the maximum along the whole carbody (ends
        included), between the pivots, or at the named points ``at``.
    at : str or sequence, optional
        Points for ``region='points'``: a name, or a list of names
        (``front``, ``centre``, ``rear``) and positions x from the front end
        (m, 0 to L); the three named points by default.
    index : str
        Comfort index (:data:`railss.standards.indices.INDICES`).
    track : track or sequence of tracks
        One or several tracks; the worst over all counts.
    model : {'flexible', 'rigid'}
        Carbody model.
    controller : optional
        A controller in the loop, as for :func:`railss.comfort` (kept fixed);
        or a :class:`railss.active.structures.ControllerStructure`, whose
        parameters are then tuned instead (:func:`railss.design.tune.tune`,
        no ``params``; the force budget is ``constraints={"force_rms_N": F}``).
    constraints : mapping, optional
        Limits over all speeds and tracks: ``stroke_rms_m`` (r.m.s. secondary
        deflection at each pivot, m) and ``q_ratio`` (r.m.s. dynamic axle load
        over the static axle load).
    objective : {'max'}
        The worst value over the envelope.
    max_iter : int
        Iteration limit of the solver, an integer from 1 to
        :data:`railss.design.epigraph.MAX_ITER` (10000).
    progress : bool, optional
        Show a progress bar; by default when standard error is a terminal.

    Returns
    -------
    OptimizeResult
        The optimum and how it was reached; ``status`` is ``"converged"``,
        ``"not converged"`` or ``"infeasible"``, and the result says plainly
        when the start was infeasible or a bound is hit.
    """
    if isinstance(controller, ControllerStructure):
        return _tune(controller, vehicle, params, speeds_kmh, region, at, index, track, model,
                     constraints, max_iter, progress)  # fmt: skip
    vehicle = as_vehicle(vehicle)
    max_iter = check_max_iter(max_iter)
    names, lo, hi = _check_params(vehicle, params)
    speeds = as_speeds(speeds_kmh)
    if not speeds:
        raise InputError("speeds_kmh", speeds_kmh, "must give at least one speed")
    if not isinstance(region, str) or region not in REGIONS:
        raise InputError("region", region, f"must be one of {', '.join(REGIONS)}")
    at = check_at(vehicle, at, region)
    if not isinstance(objective, str) or objective not in OBJECTIVES:
        raise InputError("objective", objective, f"must be one of {', '.join(OBJECTIVES)}")
    tracks = tuple(track) if isinstance(track, list | tuple) else (track,)
    if not tracks:
        raise InputError("track", track, "must give at least one track")
    limits = _check_constraints(constraints)
    spec = TermSpec(
        speeds_kmh=tuple(speeds),
        region=region,
        at=at,
        index=check_index(index),
        model=model,
        controller=controller,
        suspension=bool(limits),
    )
    problem = _Problem(vehicle, names, lo, hi, spec, tracks, limits)
    values0 = equipment_parameters(vehicle)
    values0.update({n: getattr(vehicle, n) for n in names if n not in values0})
    u0 = (np.array([float(values0[n]) for n in names]) - lo) / (hi - lo)
    kept: dict[bytes, list] = {}

    def evaluate(u):
        ev, terms = problem.evaluate(u)
        kept[np.asarray(u).tobytes()] = terms
        return ev

    with progress_bar(max_iter, enabled=progress, desc="optimize", unit="eval") as bar:
        sol = solve_epigraph(evaluate, u0, max_iter=max_iter, callback=lambda u, ev: bar.update())
    start_terms = kept[sol.history[0][0].tobytes()]
    final_terms = kept[sol.u.tobytes()]
    best = problem.vehicle_at(sol.u)
    values = dict(zip(names, (lo + sol.u * (hi - lo)).tolist(), strict=True))
    feasible = sol.final.feasible
    status = "infeasible" if not feasible else ("converged" if sol.success else "not converged")
    return OptimizeResult(
        vehicle=best,
        start_vehicle=vehicle,
        parameters=values,
        start_parameters=dict(zip(names, (lo + u0 * (hi - lo)).tolist(), strict=True)),
        bounds={n: (float(a), float(b)) for n, a, b in zip(names, lo, hi, strict=True)},
        objective=sol.final.objective,
        start_objective=sol.start.objective,
        constraints=tuple(_constraint_values(problem, final_terms, sol.final)),
        start_constraints=tuple(_constraint_values(problem, start_terms, sol.start)),
        status=status,
        message=sol.message,
        evaluations=len(sol.history),
        iterations=sol.iterations,
        history=tuple(
            (
                dict(zip(names, (lo + u * (hi - lo)).tolist(), strict=True)),
                ev.objective,
                float(np.max(ev.g)) if len(ev.g) else 0.0,
            )
            for u, ev in sol.history
        ),
        speeds_kmh=tuple(speeds),
        region=region,
        index=spec.index,
        start_terms=tuple(start_terms),
        final_terms=tuple(final_terms),
        start_profile=_profile(vehicle, final_terms, spec, tracks),
        final_profile=_profile(best, final_terms, spec, tracks),
    )


def _tune(structure, vehicle, params, speeds, region, at, index, track, model, constraints,
          max_iter, progress) -> OptimizeResult:  # fmt: skip
    """:func:`optimize` of a controller structure: :func:`railss.design.tune.tune`."""
    if params is not None:
        raise InputError(
            "params", params, "goes with vehicle parameters, not a controller structure"
        )
    if check_index(index) != "nmv":
        raise InputError("index", index, "a controller structure is tuned on nmv")
    if not isinstance(constraints, Mapping) or set(constraints) != {FORCE_CONSTRAINT}:
        rule = f"a controller structure needs exactly the force budget {{{FORCE_CONSTRAINT!r}: N}}"
        raise InputError("constraints", constraints, rule)
    return tune(
        structure, vehicle, speeds_kmh=speeds, force_rms_target=constraints[FORCE_CONSTRAINT],
        region=region, at=at, track=track, model=model, max_iter=max_iter, progress=progress,
    )  # fmt: skip


def _profile(vehicle: Vehicle, terms: list, spec: TermSpec, tracks: tuple):
    """``(x, N(x))`` along the carbody at the optimum's worst speed and track."""
    k = int(np.argmax([float(np.max(t.objective)) for t in terms]))
    prof = comfort_profile(
        vehicle, terms[k].worst[0], model=spec.model, track=tracks[k], controller=spec.controller
    )
    return np.asarray(prof.x_m), np.asarray(prof.N_MV)
