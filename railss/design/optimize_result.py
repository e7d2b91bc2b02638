"""The result of :func:`railss.optimize`: the optimum, its constraints and how it was reached."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..vehicle.params import Vehicle

__all__ = ["ConstraintValue", "OptimizeResult"]

BOUND_RTOL = 1e-6
"""A parameter within this share of its range from a bound is reported at the bound."""


@dataclass(frozen=True)
class ConstraintValue:
    """A constraint at the optimum: its worst value over the envelope and its limit.

    Parameters
    ----------
    name : str
        ``stroke_rms_m`` or ``q_ratio``.
    value : float
        The worst value over speeds, tracks and the outputs it limits.
    limit : float
        The limit.
    unit : str
        ``m`` for a stroke, empty for a ratio.
    active : bool
        Whether the value is at its limit (within 0.1 %).
    """

    name: str
    value: float
    limit: float
    unit: str
    active: bool

    @property
    def met(self) -> bool:
        """Whether the value is within its limit (to a relative 1e-6)."""
        return self.value <= self.limit * (1 + 1e-6)

    def to_dict(self) -> dict[str, object]:
        """The constraint as JSON.

        Returns
        -------
        dict
            ``{name, value, limit, active}``.
        """
        return {"name": self.name, "value": self.value, "limit": self.limit, "active": self.active}


@dataclass(frozen=True, eq=False)
class OptimizeResult:
    """An optimised design over the operating envelope (:func:`railss.optimize`).

    Parameters
    ----------
    vehicle, start_vehicle : Vehicle
        The optimal and the start design.
    parameters, start_parameters : dict
        The tuned parameters' values, name to value (SI).
    bounds : dict
        Their bounds, name to ``(lo, hi)``.
    objective, start_objective : float
        The worst comfort index over the envelope at the optimum and at the
        start, each from its own exact evaluation.
    constraints, start_constraints : tuple of ConstraintValue
        The constraints at the optimum and at the start.
    status : str
        ``"converged"``, ``"not converged"`` (the solver stopped before its
        tolerance; the design is the best feasible one seen) or
        ``"infeasible"`` (no evaluated design met the constraints).
    message : str
        The solver's own message.
    evaluations, iterations : int
        Exact evaluations (value and gradient) and solver iterations.
    history : tuple of (dict, float, float)
        Each evaluation's parameters, worst index and largest constraint
        ratio (value over limit; 0 without constraints).
    speeds_kmh : tuple of float
    region, index : str
    start_terms, final_terms : tuple
        The evaluations at the start and at the optimum, one per track
        (:class:`railss.design.terms.Terms`), for the plots.
    start_profile, final_profile : (ndarray, ndarray)
        ``(x, N(x))`` along the carbody for the start and the optimum, at
        the speed and on the track where the optimum is worst.
    controller, start_controller : control.StateSpace, optional
        For a tuned controller structure (:func:`railss.design.tune.tune`):
        the controller at the optimum and at the start; None otherwise.
    """

    vehicle: Vehicle
    start_vehicle: Vehicle
    parameters: dict
    start_parameters: dict
    bounds: dict
    objective: float
    start_objective: float
    constraints: tuple
    start_constraints: tuple
    status: str
    message: str
    evaluations: int
    iterations: int
    history: tuple
    speeds_kmh: tuple
    region: str
    index: str
    start_terms: tuple
    final_terms: tuple
    start_profile: tuple
    final_profile: tuple
    controller: object = None
    start_controller: object = None

    @property
    def converged(self) -> bool:
        """Whether the solver converged to a feasible design."""
        return self.status == "converged"

    @property
    def start_feasible(self) -> bool:
        """Whether the start design met every constraint."""
        return all(c.met for c in self.start_constraints)

    @property
    def bounds_hit(self) -> dict[str, str]:
        """The parameters at a bound at the optimum: name to ``"lower"`` or ``"upper"``."""
        out = {}
        for name, value in self.parameters.items():
            lo, hi = self.bounds[name]
            tol = BOUND_RTOL * (hi - lo)
            if value <= lo + tol:
                out[name] = "lower"
            elif value >= hi - tol:
                out[name] = "upper"
        return out

    @property
    def worst(self) -> tuple[float, float | str]:
        """Where the worst value lies at the optimum: ``(speed_kmh, x_m or point)``."""
        return _worst(self.final_terms)

    @property
    def start_worst(self) -> tuple[float, float | str]:
        """Where the worst value lies at the start: ``(speed_kmh, x_m or point)``."""
        return _worst(self.start_terms)

    def warnings(self) -> list[str]:
        """Plain statements of what makes this optimum less than it seems.

        Returns
        -------
        list of str
            One sentence each: an infeasible start, a solver that stopped, no
            feasible design, a parameter at a bound; empty when none applies.
        """
        out = []
        if not self.start_feasible:
            bad = ", ".join(
                f"{c.name} = {c.value:.4g} > {c.limit:.4g}"
                for c in self.start_constraints
                if not c.met
            )
            out.append(f"the start design is infeasible ({bad})")
        if self.status == "not converged":
            out.append(f"the solver did not converge: {self.message}")
        if self.status == "infeasible":
            out.append("no evaluated design meets the constraints: this is not an optimum")
        for name, side in self.bounds_hit.items():
            out.append(f"{name} is at its {side} bound {self.bounds[name][side == 'upper']:g}")
        return out

    def table(self) -> str:
        """The optimum as text: status, objective, parameters and constraints.

        Returns
        -------
        str
            The table, with a ``warning:`` line for each of :meth:`warnings`.
        """
        speed, where = self.worst
        s0, w0 = self.start_worst
        loc = f"{where:.2f} m" if isinstance(where, float) else where
        loc0 = f"{w0:.2f} m" if isinstance(w0, float) else w0
        lines = [
            f"status: {self.status} ({self.evaluations} evaluations, {self.iterations} iterations)",
            f"worst {self.index} over the envelope: {self.start_objective:.4f} "
            f"(at {s0:g} km/h, {loc0}) -> {self.objective:.4f} (at {speed:g} km/h, {loc})",
            f"{'parameter':<12}{'start':>14}{'optimum':>14}{'lo':>12}{'hi':>12}",
        ]
        for name, value in self.parameters.items():
            lo, hi = self.bounds[name]
            lines.append(
                f"{name:<12}{self.start_parameters[name]:>14.6g}{value:>14.6g}{lo:>12.4g}{hi:>12.4g}"
            )
        if self.constraints:
            lines.append(f"{'constraint':<14}{'start':>12}{'optimum':>12}{'limit':>12}  active")
            for c0, c in zip(self.start_constraints, self.constraints, strict=True):
                lines.append(
                    f"{c.name:<14}{c0.value:>12.5g}{c.value:>12.5g}{c.limit:>12.5g}  "
                    f"{'yes' if c.active else 'no'}"
                )
        lines += [f"warning: {w}" for w in self.warnings()]
        return "\n".join(lines)

    def to_dict(self) -> dict[str, object]:
        """The JSON form of ``railss optimize --json``.

        Returns
        -------
        dict
            ``status``, ``objective``, ``start_objective``, ``parameters``,
            ``constraints``, ``evaluations``, ``speeds_kmh``, ``region`` and the
            rest of the result, JSON-ready.
        """
        return {
            "status": self.status,
            "message": self.message,
            "objective": self.objective,
            "start_objective": self.start_objective,
            "parameters": dict(self.parameters),
            "start_parameters": dict(self.start_parameters),
            "bounds": {n: list(b) for n, b in self.bounds.items()},
            "constraints": [c.to_dict() for c in self.constraints],
            "start_feasible": self.start_feasible,
            "bounds_hit": self.bounds_hit,
            "warnings": self.warnings(),
            "evaluations": self.evaluations,
            "iterations": self.iterations,
            "speeds_kmh": list(self.speeds_kmh),
            "region": self.region,
            "index": self.index,
            "worst": {"speed_kmh": self.worst[0], "where": self.worst[1]},
            **({"controller": _controller_dict(self.controller)} if self.controller else {}),
        }

    def to_pandas(self):
        """The history, one row per evaluation: the parameters, the objective and the constraints.

        Returns
        -------
        pandas.DataFrame
            Columns ``evaluation``, each parameter, ``objective`` and
            ``constraint_ratio`` (the largest value over its limit).
        """
        try:
            import pandas as pd
        except ImportError:
            raise InputError("to_pandas", "pandas", "needs pandas installed") from None
        rows = [
            {"evaluation": k, **p, "objective": f, "constraint_ratio": g}
            for k, (p, f, g) in enumerate(self.history)
        ]
        return pd.DataFrame(rows)

    def plot(self, fig=None):
        """N_MV against speed before and after, the profile at the worst speed, convergence.

        Parameters
        ----------
        fig : matplotlib.figure.Figure, optional
            The figure to draw into; a new one by default.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from ..plots.optimize import plot_optimize

        return plot_optimize(self, fig=fig)


def _controller_dict(K) -> dict[str, object]:
    """A controller in the file form of :func:`railss.active.controllers.controller_from_file`."""
    n = K.nstates
    mats = {
        "A": np.asarray(K.A, float).reshape(n, n),
        "B": np.asarray(K.B, float).reshape(n, K.ninputs),
        "C": np.asarray(K.C, float).reshape(K.noutputs, n),
        "D": np.asarray(K.D, float).reshape(K.noutputs, K.ninputs),
    }
    out: dict[str, object] = {k: v.tolist() for k, v in mats.items()}
    out.update(inputs=list(K.input_labels), outputs=list(K.output_labels))
    return out


def _worst(terms) -> tuple[float, float | str]:
    best = max(terms, key=lambda t: float(np.max(t.objective)))
    return best.worst
