"""The epigraph min-max solver (railss.design.epigraph) on problems solved by hand."""

import numpy as np
import pytest

from railss.design.epigraph import Evaluation, solve_epigraph


def _quadratics(centres, constraint=None):
    """f_i = 1 + |u - c_i|², each a bowl; the min-max lies where the bowls meet."""
    centres = np.asarray(centres, dtype=float)

    def evaluate(u):
        d = u[None, :] - centres
        f = 1 + (d**2).sum(axis=1)
        df = 2 * d
        if constraint is None:
            return Evaluation(f, df, np.zeros(0), np.zeros((0, len(u))))
        g, dg = constraint(u)
        return Evaluation(f, df, g, dg)

    return evaluate


def test_min_max_of_two_bowls_is_halfway():
    # by symmetry the worst of two equal bowls centred at (0.2, 0.5) and (0.8, 0.5)
    # is least at (0.5, 0.5), where each is 1 + 0.3² = 1.09 (the max is not smooth there)
    sol = solve_epigraph(_quadratics([[0.2, 0.5], [0.8, 0.5]]), np.array([0.1, 0.9]))
    assert sol.success
    np.testing.assert_allclose(sol.u, [0.5, 0.5], atol=1e-5)
    assert sol.final.objective == pytest.approx(1.09, abs=1e-8)
    assert sol.start.objective > sol.final.objective


def test_an_active_constraint_holds_the_optimum_at_its_limit():
    # one bowl at (0.5, 1.0) with u2 <= 0.3 (g = u2 / 0.3): the optimum is (0.5, 0.3),
    # f = 1 + 0.7² = 1.49, with the constraint exactly at its limit
    def cons(u):
        return np.array([u[1] / 0.3]), np.array([[0.0, 1 / 0.3]])

    sol = solve_epigraph(_quadratics([[0.5, 1.0]], cons), np.array([0.2, 0.1]))
    assert sol.success
    assert sol.final.feasible
    np.testing.assert_allclose(sol.u, [0.5, 0.3], atol=1e-6)
    assert sol.final.g[0] == pytest.approx(1.0, abs=1e-7)


def test_an_infeasible_problem_is_reported_infeasible():
    # g = 3 - u1 <= 1 would need u1 >= 2, outside the unit box
    def cons(u):
        return np.array([3.0 - u[0]]), np.array([[-1.0, 0.0]])

    sol = solve_epigraph(_quadratics([[0.5, 0.5]], cons), np.array([0.5, 0.5]))
    assert not sol.final.feasible


def test_history_keeps_every_new_point_and_the_start_first():
    calls = []

    def evaluate(u):
        calls.append(u.copy())
        return _quadratics([[0.3, 0.3]])(u)

    sol = solve_epigraph(evaluate, np.array([0.9, 0.9]))
    assert len(sol.history) == len(calls)  # each point evaluated once (memoised)
    np.testing.assert_array_equal(sol.history[0][0], [0.9, 0.9])
    assert sol.final.objective == pytest.approx(1.0, abs=1e-8)
