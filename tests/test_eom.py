"""Equations of motion: the printed (corrected) ± matrices against the physical assembly."""

import numpy as np
import pytest

from railss.errors import InputError
from railss.model.eom import EquationsOfMotion, carbody_points, physical_model
from railss.model.pm import antisymmetric_model, pm_transform, symmetric_model
from railss.vehicle.params import Vehicle
from tests.conftest import perturbed_vehicle

VEHICLES = [Vehicle(), perturbed_vehicle(1), perturbed_vehicle(2)]


def _blocks(a, b, rows, cols):
    out = np.zeros((a.shape[0] + b.shape[0], cols))
    out[: a.shape[0], : a.shape[1]] = a
    out[a.shape[0] :, cols - b.shape[1] :] = b
    return out


@pytest.mark.parametrize("vehicle", VEHICLES)
@pytest.mark.parametrize(("model", "nb"), [("flexible", 2), ("rigid", 0)])
def test_pm_matrices_equal_transformed_physical_model(vehicle, model, nb):
    phys = physical_model(vehicle, model)
    S, W, U = pm_transform(nb)
    plus, minus = symmetric_model(vehicle, model), antisymmetric_model(vehicle, model)
    n = plus.n_dof
    for name in "MCK":
        T = W @ getattr(phys, name) @ S
        ref = _blocks(getattr(plus, name), getattr(minus, name), 2 * n, 2 * n)
        assert np.max(np.abs(T - ref)) <= 1e-12 * np.max(np.abs(ref)), name
    for name in "RP":
        T = W @ getattr(phys, name) @ U
        ref = _blocks(getattr(plus, name), getattr(minus, name), 2 * n, 4)
        assert np.max(np.abs(T - ref)) <= 1e-12 * np.max(np.abs(ref)), name


def test_systems_decouple_exactly():
    phys = physical_model(Vehicle())
    S, W, _ = pm_transform(2)
    for name in "MCK":
        T = W @ getattr(phys, name) @ S
        # zero to rounding (X_2(l1) and X_2(l2) agree to the last few bits only)
        assert np.max(np.abs(T[:5, 5:])) <= 1e-15 * np.max(np.abs(T))
        assert np.max(np.abs(T[5:, :5])) <= 1e-15 * np.max(np.abs(T))


def test_printed_misprints_are_corrected():
    v = Vehicle()
    plus, minus = symmetric_model(v), antisymmetric_model(v)
    # notes section 3: K(3,3) = 2k_zc + 4k_zb, K-(1,3) = -4k_zc a_c, R(4,2) = 4k_zb a_b
    assert plus.K[2, 2] == pytest.approx(2 * v.k_zc + 4 * v.k_zb)
    assert plus.C[2, 2] == pytest.approx(2 * v.c_zc + 4 * v.c_zb)
    assert minus.K[0, 2] == pytest.approx(-4 * v.k_zc * v.a_c)
    assert minus.C[0, 2] == pytest.approx(-4 * v.c_zc * v.a_c)
    assert plus.R[3, 1] == pytest.approx(4 * v.k_zb * v.a_b)
    assert plus.P[3, 1] == pytest.approx(4 * v.c_zb * v.a_b)


@pytest.mark.parametrize("vehicle", VEHICLES)
def test_rigid_is_flexible_without_bending(vehicle):
    flex, rigid = physical_model(vehicle, "flexible"), physical_model(vehicle, "rigid")
    keep = [i for i, c in enumerate(flex.coordinates) if not c.startswith("T_")]
    assert rigid.coordinates == tuple(flex.coordinates[i] for i in keep)
    for name in "MCK":
        assert np.allclose(getattr(rigid, name), getattr(flex, name)[np.ix_(keep, keep)],
                           rtol=1e-14, atol=0)  # fmt: skip
    for name in "RP":
        assert np.allclose(getattr(rigid, name), getattr(flex, name)[keep], rtol=1e-14, atol=0)


@pytest.mark.parametrize("vehicle", VEHICLES)
@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_physical_matrices_symmetric_and_definite(vehicle, model):
    e = physical_model(vehicle, model)
    assert np.allclose(e.M, e.M.T)
    assert np.all(np.linalg.eigvalsh(e.M) > 0)
    assert np.allclose(e.K, e.K.T, rtol=1e-14, atol=0)
    assert np.allclose(e.C, e.C.T, rtol=1e-14, atol=0)
    assert np.all(np.linalg.eigvalsh(e.K) > 0)  # no rigid-body mode on a rigid track
    assert np.all(np.linalg.eigvalsh(e.C) > -1e-9 * np.abs(e.C).max())


def test_static_unit_lift():
    # a unit displacement under all four axles lifts the whole vehicle by 1 m
    e = physical_model(Vehicle())
    q = np.linalg.solve(e.K, e.R @ np.ones(4))
    expect = {"z_c": 1.0, "z_b1": 1.0, "z_b2": 1.0}
    for c, val in zip(e.coordinates, q, strict=True):
        assert val == pytest.approx(expect.get(c, 0.0), abs=1e-12)


def test_points_and_bad_positions():
    v = Vehicle()
    pts = carbody_points(v)
    # named points: front = L/2 - a_c, centre = L/2, rear = L/2 + a_c (model notes, section 1)
    assert pts == [("front", 3.7), ("centre", 13.2), ("rear", 22.7)]
    assert carbody_points(v, at=["centre"], x=[0.0, 26.4])[1:] == [("x=0", 0.0), ("x=26.4", 26.4)]
    with pytest.raises(InputError, match=r"x = 26\.5"):
        carbody_points(v, x=[26.5])
    with pytest.raises(InputError, match="point"):
        carbody_points(v, at=["middle"])
    with pytest.raises(InputError, match="model"):
        physical_model(v, "elastic")


def test_passive_models_have_no_forces_and_bf_is_checked():
    eom = physical_model(Vehicle())
    assert eom.Bf.shape == (10, 0)
    assert eom.force_names == ()
    assert not eom.Bf.flags.writeable
    with pytest.raises(ValueError, match="Bf"):
        EquationsOfMotion(eom.M, eom.C, eom.K, eom.R, eom.P, eom.coordinates, eom.inputs,
                          np.ones((10, 2)), ("F_a",))  # fmt: skip


def test_force_response_is_the_direct_solve():
    from railss.active.plant import actuated_model

    eom = actuated_model(Vehicle(), actuators_x=[2.0])
    w = 2 * np.pi * 8.0
    q = eom.force_response([w])[0]
    # (K + iωC − ω²M) q = Bf, column by column
    assert np.allclose(eom.dynamic_stiffness(w) @ q, eom.Bf, atol=1e-12 * np.abs(eom.Bf).max())


@pytest.mark.parametrize("nb", [4, 6])
def test_more_bending_modes_still_split_into_the_pm_systems(nb):
    # eqs. (15)-(18) with T_2, T_4, ... in the + system and T_3, T_5, ... in the - system: the
    # energy assembly with nb beam modes decouples exactly as the paper's two-mode model does
    from railss.vehicle.modaldata import BeamCarbody

    phys = physical_model(Vehicle(carbody=BeamCarbody(nb)))
    assert phys.n_dof == 8 + nb
    S, W, _ = pm_transform(nb)
    half = 4 + nb // 2
    for name in "MCK":
        T = W @ getattr(phys, name) @ S
        assert np.max(np.abs(T[:half, half:])) <= 1e-14 * np.max(np.abs(T))
        assert np.max(np.abs(T[half:, :half])) <= 1e-14 * np.max(np.abs(T))
    # the first two modes' block is the paper's: the same rows as the 2-mode model's
    two = physical_model(Vehicle())
    keep = [0, 1, 2, 3, *range(2 + nb, 8 + nb)]
    np.testing.assert_allclose(phys.M[np.ix_(keep, keep)], two.M, rtol=1e-13)
