r"""A min-max problem in its epigraph form, solved on exact gradients.

The worst of several smooth functions, :math:`\min_u \max_i f_i(u)`, is not
smooth where two of them are equal, so it is solved as the smooth problem

.. math::

    \min_{u, t} \; t \quad \text{s.t.} \quad f_i(u) \le t, \quad
    g_j(u) \le 1, \quad 0 \le u \le 1,

with the variables ``u`` scaled to the unit box and the constraints ``g``
scaled by their limits.  Where a term is itself a maximum over a continuum
(N_MV along the carbody), its gradient is the gradient at the maximiser
(Danskin's theorem), which the caller supplies.  :func:`solve_epigraph` runs
:func:`scipy.optimize.minimize` (SLSQP) and keeps every evaluation.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from numbers import Integral

import numpy as np

from ..errors import InputError

__all__ = ["MAX_ITER", "EpigraphSolution", "Evaluation", "check_max_iter", "solve_epigraph"]

MAX_ITER = 10_000
"""The largest iteration limit accepted: SLSQP takes a C int, and each
iteration costs at least one evaluation of the whole envelope."""

FEASIBILITY_TOL = 1e-6
"""Relative amount by which a scaled constraint may exceed its limit and still count as met."""

ACTIVE_TOL = 1e-3
"""A constraint within this relative distance of its limit is reported active."""


def check_max_iter(max_iter: object, name: str = "max_iter") -> int:
    """An iteration limit: an integer from 1 to :data:`MAX_ITER`, else an input error.

    Parameters
    ----------
    max_iter : object
        The limit as given: an ``int`` or a numpy integer (not a bool, a float
        or a string).
    name : str
        The argument the error names.

    Returns
    -------
    int

    Raises
    ------
    InputError
        For anything else, or a value out of range.
    """
    whole = isinstance(max_iter, Integral) and not isinstance(max_iter, bool | np.bool_)
    if not whole or not 1 <= max_iter <= MAX_ITER:
        raise InputError(name, max_iter, f"must be an integer from 1 to {MAX_ITER}")
    return int(max_iter)


@dataclass(frozen=True, eq=False)
class Evaluation:
    """The terms of the problem at one point ``u`` and their gradients.

    Parameters
    ----------
    f : ndarray, shape (m,)
        The terms whose maximum is minimised.
    df : ndarray, shape (m, n)
        Their gradients with respect to ``u``.
    g : ndarray, shape (k,)
        Constraint values divided by their limits (met where ``g <= 1``).
    dg : ndarray, shape (k, n)
        Their gradients with respect to ``u``.
    """

    f: np.ndarray
    df: np.ndarray
    g: np.ndarray
    dg: np.ndarray

    @property
    def objective(self) -> float:
        """The worst term, ``max f``."""
        return float(np.max(self.f))

    @property
    def feasible(self) -> bool:
        """Whether every constraint is met, within :data:`FEASIBILITY_TOL`."""
        return bool(np.all(self.g <= 1 + FEASIBILITY_TOL))


@dataclass(frozen=True, eq=False)
class EpigraphSolution:
    """What :func:`solve_epigraph` found.

    Parameters
    ----------
    u : ndarray
        The best point in the unit box.
    start, final : Evaluation
        The problem at the start and at ``u``.
    success : bool
        Whether SLSQP reported convergence.
    message : str
        SLSQP's message.
    iterations : int
        SLSQP's iterations.
    history : list of (ndarray, Evaluation)
        Every point evaluated, in order.
    """

    u: np.ndarray
    start: Evaluation
    final: Evaluation
    success: bool
    message: str
    iterations: int
    history: list


def solve_epigraph(
    evaluate: Callable[[np.ndarray], Evaluation],
    u0: np.ndarray,
    *,
    max_iter: int = 100,
    ftol: float = 1e-9,
    callback: Callable[[np.ndarray, Evaluation], None] | None = None,
) -> EpigraphSolution:
    """Minimise the worst term of ``evaluate(u)`` over the unit box, subject to its constraints.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(u) -> Evaluation`` for ``u`` in the unit box; called once per new point.
    u0 : ndarray, shape (n,)
        Start, in the unit box.
    max_iter : int
        SLSQP's iteration limit, 1 to :data:`MAX_ITER`.
    ftol : float
        SLSQP's tolerance on the objective.
    callback : callable, optional
        Called with ``(u, evaluation)`` after each new evaluation (a progress bar).

    Returns
    -------
    EpigraphSolution
        The best feasible point seen (the best infeasible one if none is feasible).
    """
    from scipy.optimize import minimize

    max_iter = check_max_iter(max_iter)
    history: list[tuple[np.ndarray, Evaluation]] = []
    memo: dict[bytes, Evaluation] = {}

    def at(u: np.ndarray) -> Evaluation:
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        key = u.tobytes()
        if key not in memo:
            ev = evaluate(u)
            memo[key] = ev
            history.append((u.copy(), ev))
            if callback is not None:
                callback(u, ev)
        return memo[key]

    n = len(u0)
    start = at(u0)
    t0 = start.objective
    scale = max(abs(t0), 1e-12)  # the objective t is solved in units of the start's worst term

    def split(z):
        return z[:n], z[n]

    constraints = [
        {
            "type": "ineq",
            "fun": lambda z: split(z)[1] - at(split(z)[0]).f / scale,
            "jac": lambda z: np.hstack([-at(split(z)[0]).df / scale, np.ones((len(start.f), 1))]),
        }
    ]
    if len(start.g):
        constraints.append(
            {
                "type": "ineq",
                "fun": lambda z: 1.0 - at(split(z)[0]).g,
                "jac": lambda z: np.hstack([-at(split(z)[0]).dg, np.zeros((len(start.g), 1))]),
            }
        )
    z0 = np.append(np.asarray(u0, dtype=float), 1.0)
    e_t = np.zeros(n + 1)
    e_t[n] = 1.0
    res = minimize(
        lambda z: z[n],
        z0,
        jac=lambda z: e_t,
        method="SLSQP",
        bounds=[(0.0, 1.0)] * n + [(None, None)],
        constraints=constraints,
        options={"maxiter": max_iter, "ftol": ftol},
    )
    final_u = np.clip(res.x[:n], 0.0, 1.0)
    best_u, best = final_u, at(final_u)
    for u, ev in history:  # never report a point worse than one already seen
        if (ev.feasible, -ev.objective) > (best.feasible, -best.objective):
            best_u, best = u, ev
    return EpigraphSolution(
        u=best_u,
        start=start,
        final=best,
        success=bool(res.success),
        message=str(res.message),
        iterations=int(res.nit),
        history=history,
    )
