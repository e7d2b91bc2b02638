"""Free-free beam modes (eqs. 2-5, 19-20)."""

import numpy as np
import pytest

from railss.vehicle.beam import beam_modes, free_free_roots
from railss.vehicle.params import Vehicle


def test_roots_of_eq4():
    # model notes, section 4: beta L = 4.730041, 7.853205 (standard free-free values)
    r = free_free_roots(4)
    assert r[0] == pytest.approx(4.730041, abs=5e-7)
    assert r[1] == pytest.approx(7.853205, abs=5e-7)
    x = np.array(r)
    assert np.allclose(np.cos(x) * np.cosh(x), 1.0, rtol=0, atol=1e-9 * np.cosh(x))


def test_mode_values_at_front_bogie():
    v = Vehicle()
    b = beam_modes(v.L, 2)
    xi = np.array([v.L / 2 + v.a_c])  # front pivot, from the rear end
    # model notes, section 4: X2 = -0.72402, X2' = -0.34351, X3 = -0.10746, X3' = 0.49901
    assert b.shape(xi)[:, 0] == pytest.approx([-0.72402, -0.10746], abs=6e-6)
    assert b.shape(xi, 1)[:, 0] == pytest.approx([-0.34351, 0.49901], abs=6e-6)


def test_symmetry_relations_eq19_20():
    v = Vehicle()
    b = beam_modes(v.L, 2)
    l1, l2 = v.L / 2 + v.a_c, v.L / 2 - v.a_c
    X = b.shape(np.array([l1, l2]))
    dX = b.shape(np.array([l1, l2]), 1)
    assert X[0, 0] == pytest.approx(X[0, 1], rel=1e-12)  # eps+ = X2(l1) = X2(l2)
    assert X[1, 0] == pytest.approx(-X[1, 1], rel=1e-12)  # eps- = X3(l1) = -X3(l2)
    assert dX[0, 0] == pytest.approx(-dX[0, 1], rel=1e-12)  # lambda+
    assert dX[1, 0] == pytest.approx(dX[1, 1], rel=1e-12)  # lambda-


@pytest.mark.parametrize("n", [2, 6])
def test_orthogonality(n):
    b = beam_modes(26.4, n)
    scale = b.L * 2.0  # |X| ~ 2
    assert np.max(np.abs(b.integral("1"))) < 1e-12 * scale
    assert np.max(np.abs(b.integral("x"))) < 1e-12 * scale * b.L
    G = b.gram()
    off = G - np.diag(np.diag(G))
    assert np.max(np.abs(off)) < 1e-12 * np.max(np.diag(G))


def test_free_end_conditions_and_eigen_relation():
    b = beam_modes(26.4, 6)
    ends = np.array([0.0, 26.4])
    for d in (2, 3):  # free ends: no moment, no shear
        vals = b.shape(ends, d)
        assert (
            np.max(np.abs(vals)) < 1e-9 * np.max(np.abs(b.shape(ends, d - 2))) * b.beta.max() ** d
        )
    # integration by parts: ∫ X''^2 = beta^4 ∫ X^2 for free-free modes
    assert np.allclose(b.modal_curvature, b.beta**4 * b.modal_mass, rtol=1e-10)


def test_derivatives_by_finite_differences():
    b = beam_modes(26.4, 3)
    xi = np.linspace(0.5, 25.9, 9)
    h = 1e-5
    for d in (1, 2, 3):
        fd = (b.shape(xi + h, d - 1) - b.shape(xi - h, d - 1)) / (2 * h)
        assert np.allclose(b.shape(xi, d), fd, rtol=1e-6, atol=1e-7)
