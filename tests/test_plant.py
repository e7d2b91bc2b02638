"""Actuators, sensors and the control plants against independent routes."""

import os

import control as ct
import numpy as np
import pytest
import scipy.linalg

from railss.active.plant import (
    PIVOT_SIGNALS,
    actuated_model,
    actuated_pm_models,
    plant,
    plant_matrices,
    pm_force_modes,
)
from railss.design.pade import design_plant, design_plant_matrices, pade_n_mv
from railss.errors import InputError
from railss.model.eom import carbody_points, carbody_shape
from railss.model.pm import pm_transform
from railss.ride.comfort_index import carbody_covariance, n_mv
from railss.standards.weighting import wab_response
from railss.vehicle.params import Vehicle
from tests.conftest import perturbed_vehicle, ss_response

OMEGA = np.array([0.3, 2 * np.pi * 1.2, 2 * np.pi * 8.0, 2 * np.pi * 22.0, 300.0])
VEHICLES = [Vehicle(), perturbed_vehicle(1), perturbed_vehicle(2)]


def _direct_outputs(vehicle, eom, xs, omega, rhs):
    """The plant's signals for one input column, from (K + iωC − ω²M) q = rhs(ω)."""
    nb = eom.n_dof - 8
    pivots = [vehicle.L / 2 - vehicle.a_c, vehicle.L / 2 + vehicle.a_c]
    zb = [eom.coordinates.index("z_b1"), eom.coordinates.index("z_b2")]
    out = []
    for w, f in zip(omega, rhs, strict=True):
        q = np.linalg.solve(eom.K + 1j * w * eom.C - w**2 * eom.M, f)
        disp = carbody_shape(vehicle, xs, nb) @ q[: 2 + nb]
        piv = carbody_shape(vehicle, pivots, nb) @ q[: 2 + nb]
        per_point = np.column_stack([disp, 1j * w * disp, -(w**2) * disp]).ravel()
        out.append(np.concatenate([per_point, 1j * w * piv, piv - q[zb], -(w**2) * q[zb]]))
    return np.array(out).T  # (outputs, freqs)


@pytest.mark.parametrize(("model", "n_bending"), [("flexible", 2), ("flexible", 4), ("rigid", 2)])
@pytest.mark.parametrize("vehicle", [Vehicle(), perturbed_vehicle(3)])
def test_plant_frequency_response_equals_direct_solve(vehicle, model, n_bending):
    xs = [0.0, 0.3 * vehicle.L, 0.5 * vehicle.L, vehicle.L]
    acts = [0.5 * vehicle.L, 0.8 * vehicle.L]
    sys = plant(vehicle, model, x=xs, actuators_x=acts, n_bending=n_bending)
    eom = actuated_model(vehicle, model, n_bending=n_bending, actuators_x=acts)
    H = ss_response(sys, OMEGA)  # (outputs, inputs, freqs)
    columns = [*eom.R.T, *eom.P.T, *eom.Bf.T]  # eta_j, eta_j_dot and forces, each alone
    assert len(columns) == sys.ninputs == 12
    for k, col in enumerate(columns):
        ref = _direct_outputs(vehicle, eom, xs, OMEGA, [col] * len(OMEGA))
        scale = np.abs(ref).max(axis=1, keepdims=True)
        assert np.all(np.abs(H[:, k, :] - ref) <= 1e-9 * scale), sys.input_labels[k]


def test_signal_names():
    sys = plant(at=["front", "centre"], x=[3.7], actuators_x=[3.7, 13.2])
    assert sys.input_labels == [
        "eta1", "eta2", "eta3", "eta4", "eta1_dot", "eta2_dot", "eta3_dot", "eta4_dot",
        "F_sec1", "F_sec2", "F_x3p7", "F_x13p2",
    ]  # fmt: skip
    assert sys.output_labels == [
        "w_front", "v_front", "acc_front", "w_centre", "v_centre", "acc_centre",
        "w_x3p7", "v_x3p7", "acc_x3p7", *PIVOT_SIGNALS,
    ]  # fmt: skip
    assert "T_2_dot" in sys.state_labels


@pytest.mark.parametrize("vehicle", VEHICLES)
@pytest.mark.parametrize(("model", "nb"), [("flexible", 2), ("rigid", 0)])
def test_pm_route_equals_physical_with_actuators(vehicle, model, nb):
    # the printed ± systems take the actuators as modal forces; transformed by
    # eqs. (15)-(18) the physical Bf must give the same columns
    acts = [0.0, 0.1 * vehicle.L, 0.5 * vehicle.L, 0.77 * vehicle.L, vehicle.L]
    phys = actuated_model(vehicle, model, actuators_x=acts)
    plus, minus = actuated_pm_models(vehicle, model, actuators_x=acts)
    _S, W, _U = pm_transform(nb)
    G_plus, G_minus = pm_force_modes(len(acts))
    ref = np.vstack([plus.Bf @ G_plus, minus.Bf @ G_minus])
    assert np.max(np.abs(W @ phys.Bf - ref)) <= 1e-12 * np.max(np.abs(ref))
    assert plus.force_names[0] == "F_sec_plus"
    assert minus.force_names[0] == "F_sec_minus"
    assert plus.force_names[1:] == minus.force_names[1:] == phys.force_names[2:]


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_pm_route_frequency_response_with_actuators(model):
    # the same check through the dynamics: a physical force through the ± systems
    v = Vehicle()
    acts = [4.0]
    phys = actuated_model(v, model, actuators_x=acts)
    plus, minus = actuated_pm_models(v, model, actuators_x=acts)
    S, _, _ = pm_transform(phys.n_dof - 8)
    G_plus, G_minus = pm_force_modes(1)
    q = phys.force_response(OMEGA)  # (freqs, n, 3)
    p = np.concatenate(
        [plus.force_response(OMEGA) @ G_plus, minus.force_response(OMEGA) @ G_minus], axis=1
    )
    assert np.allclose(np.einsum("ij,fjk->fik", S, p), q, rtol=1e-10, atol=1e-12 * np.abs(q).max())


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_secondary_actuator_is_equal_and_opposite(model):
    v = perturbed_vehicle(4)
    eom = actuated_model(v, model)
    c = eom.coordinates
    for i, name in enumerate(("F_sec1", "F_sec2")):
        col = eom.Bf[:, eom.force_names.index(name)]
        zb = c.index(f"z_b{i + 1}")
        # momentum: the generalized force on z_c is the total vertical force on the
        # carbody (free-free bending modes carry no momentum); the bogie gets -F
        assert col[c.index("z_c")] == 1.0
        assert col[zb] == -1.0
        assert col[c.index("z_c")] + col[c.index("z_b1")] + col[c.index("z_b2")] == 0
        # nothing on the bogie pitch and longitudinal coordinates
        assert not any(col[c.index(f"{q}{j}")] for q in ("theta_b", "x_b") for j in (1, 2))
        # and no net moment: +F at s_i on the carbody, -F at s_i on bogie i
        s_i = v.a_c if i == 0 else -v.a_c
        assert col[c.index("theta_c")] == pytest.approx(s_i, rel=1e-14)
        assert col[c.index("theta_c")] + s_i * col[zb] == pytest.approx(0, abs=1e-14)


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_static_deflections_by_hand(model):
    v = Vehicle()
    sys = plant(v, model, at=["centre"], actuators_x=[v.L / 2])
    G = sys.dcgain()
    o, i = sys.output_labels.index, sys.input_labels.index
    # equal forces F at both pivots: a force pair inside the secondary suspension, so
    # each secondary spring (2 k_zc) carries F back and the primary carries nothing
    both = G[:, i("F_sec1")] + G[:, i("F_sec2")]
    assert both[o("d_sec1")] == pytest.approx(1 / (2 * v.k_zc), rel=1e-9)
    assert both[o("d_sec2")] == pytest.approx(1 / (2 * v.k_zc), rel=1e-9)
    if model == "rigid":
        # the bogies stay put, so the carbody rises by the secondary deflection
        assert both[o("w_centre")] == pytest.approx(1 / (2 * v.k_zc), rel=1e-9)
        # a point force at the centre: 4 k_zc (carbody) in series with 8 k_zb (track)
        ref = 1 / (4 * v.k_zc) + 1 / (8 * v.k_zb)
        assert G[o("w_centre"), i("F_x13p2")] == pytest.approx(ref, rel=1e-9)


def test_centre_force_excites_no_pitch_and_no_antisymmetric_mode():
    v = perturbed_vehicle(5)
    acts = [v.L / 2]
    eom = actuated_model(v, "flexible", n_bending=4, actuators_x=acts)
    col = eom.Bf[:, 2]
    for name in ("theta_c", "T_3", "T_5"):
        assert abs(col[eom.coordinates.index(name)]) <= 1e-12
    assert abs(col[eom.coordinates.index("T_2")]) > 0.1  # it does drive the first bending
    # so front and rear move alike (the vehicle is symmetric)
    sys = plant(v, "flexible", at=["front", "rear"], actuators_x=acts, n_bending=4)
    H = ss_response(sys, OMEGA)[:, sys.input_labels.index(eom.force_names[2]), :]
    o = sys.output_labels.index
    assert np.allclose(H[o("acc_front")], H[o("acc_rear")], rtol=1e-9, atol=0)
    _, minus = actuated_pm_models(v, "flexible", actuators_x=acts)
    assert np.max(np.abs(minus.Bf[:, 1])) <= 1e-12


def test_bad_actuators_named():
    with pytest.raises(InputError, match="actuators_x"):
        plant(actuators_x=[-1.0])
    with pytest.raises(InputError, match="actuators_x"):
        plant(actuators_x=[3.0, 3.0])
    with pytest.raises(InputError, match="actuators_x"):
        plant(actuators_x=["front"])
    with pytest.raises(InputError, match="force_weight"):
        design_plant(force_weight=0.0)
    with pytest.raises(InputError, match="force_weight"):
        design_plant(actuators_x=[5.0], force_weight=[1e-4, 1e-4])
    with pytest.raises(InputError, match="pade_order"):
        design_plant(pade_order=11)
    with pytest.raises(InputError, match="input"):
        plant_matrices().select(inputs=["F_x1"])


def test_plant_matrices_select_by_name():
    pm = plant_matrices(at=["centre"], actuators_x=[2.0])
    sub = pm.select(inputs=["F_x2", "F_sec1"], outputs="acc_centre")
    assert sub.inputs == ("F_x2", "F_sec1")
    assert sub.outputs == ("acc_centre",)
    assert np.array_equal(sub.B[:, 0], pm.B[:, pm.inputs.index("F_x2")])
    assert sub.D[0, 1] == pm.D[pm.outputs.index("acc_centre"), pm.inputs.index("F_sec1")]


# ----------------------------------------------------------------- design plant
def _passive_n_mv(dp, points):
    """N_MV of the weighted outputs from a Lyapunov solve on the design plant (w only)."""
    Bw = dp.B[:, :1]
    P = scipy.linalg.solve_continuous_lyapunov(dp.A, -Bw @ Bw.T)
    rows = [dp.outputs.index(f"z_acc_{p}") for p in points]
    return n_mv(np.diag(dp.C[rows] @ P @ dp.C[rows].T))


def _exact_n_mv(vehicle, speed, points):
    S = carbody_covariance(vehicle, speed)
    phi = carbody_shape(vehicle, [p[1] for p in carbody_points(vehicle, points)], 2)
    return n_mv(np.einsum("pi,ij,pj->p", phi, S, phi))


@pytest.mark.parametrize("speed", [400.0, 500.0])
def test_design_plant_variance_approaches_exact_with_pade_order(speed):
    v, points = Vehicle(), ("front", "centre", "rear")
    exact = _exact_n_mv(v, speed, points)
    errors = []
    for order in (4, 6, 8, 10):
        dp = design_plant_matrices(v, speed, at=list(points), pade_order=order)
        got = _passive_n_mv(dp, points)
        # the same rational model, realized otherwise (spectral model, eta' folded in)
        ref = pade_n_mv(v, speed, order=order)
        assert np.allclose(got, ref, rtol=1e-8, atol=0)
        errors.append(np.max(np.abs(got / exact - 1)))
    # docs/comfort.rst: at 400-500 km/h the error falls with the order, below 0.1 % at 10
    assert errors == sorted(errors, reverse=True)
    assert errors[-1] < 1e-3 < errors[0]


def test_design_plant_at_250_kmh_order_10():
    v = Vehicle()
    got = _passive_n_mv(design_plant_matrices(v, 250, at=["centre"], pade_order=10), ["centre"])
    # docs/comfort.rst: 1.1 % at 250 km/h for order 10 (the worst of three points)
    assert abs(got[0] / _exact_n_mv(v, 250, ["centre"])[0] - 1) < 0.02


def test_design_plant_structure_in_frequency():
    # forces to the weighted acceleration: Wa·Wb times the plant's acceleration
    v = Vehicle()
    dp = design_plant(v, 300, at=["centre", "rear"], actuators_x=[6.0], force_weight=[1, 2, 3])
    pl = plant(v, at=["centre", "rear"], actuators_x=[6.0])
    assert dp.input_labels == ["w", "F_sec1", "F_sec2", "F_x6"]
    assert dp.output_labels[:5] == ["z_acc_centre", "z_acc_rear", "z_F_sec1", "z_F_sec2", "z_F_x6"]
    assert dp.output_labels[5:] == pl.output_labels
    Hd, Hp = ss_response(dp, OMEGA), ss_response(pl, OMEGA)
    W = wab_response(1j * OMEGA)
    for k, force in enumerate(["F_sec1", "F_sec2", "F_x6"]):
        col = dp.input_labels.index(force)
        ref = W * Hp[pl.output_labels.index("acc_rear"), pl.input_labels.index(force)]
        assert np.allclose(Hd[1, col], ref, rtol=1e-9, atol=0)
        assert np.allclose(Hd[2 + k, col], k + 1.0)  # z_F = rho F
        assert np.allclose(Hd[5:, col], Hp[:, pl.input_labels.index(force)], rtol=1e-9)
    # w reaches no output directly (the shaping filter has relative degree 2)
    assert np.all(dp.D[:, 0] == 0)


def test_lqr_and_lqe_on_the_design_plant():
    P = design_plant(Vehicle(), 250, at=["front", "centre", "rear"], pade_order=4)
    u = ["F_sec1", "F_sec2"]
    z = [s for s in P.output_labels if s.startswith(("z_acc_", "z_F_"))]
    Pzu = P[z, u]
    C1, D12 = Pzu.C, Pzu.D
    K, S, E = ct.lqr(Pzu, C1.T @ C1, D12.T @ D12, C1.T @ D12)
    Bw = P[z, ["w"]].B
    Acl = P.A - Pzu.B @ K
    assert np.max(np.linalg.eigvals(Acl).real) < 0
    assert np.max(E.real) < 0
    # the closed-loop H2 cost E[zᵀz] from a Lyapunov solve is the Riccati value, and
    # below the passive one (K = 0 is admissible, so the optimum cannot be worse)
    Pc = scipy.linalg.solve_continuous_lyapunov(Acl, -Bw @ Bw.T)
    Ccl = C1 - D12 @ K
    cost = np.trace(Ccl @ Pc @ Ccl.T)
    assert cost == pytest.approx(np.trace(Bw.T @ S @ Bw), rel=1e-6)
    P0 = scipy.linalg.solve_continuous_lyapunov(P.A, -Bw @ Bw.T)
    assert cost < 0.9 * np.trace(C1 @ P0 @ C1.T)
    # a Kalman filter from the measured velocities and deflections
    y = ["v_pivot1", "v_pivot2", "v_centre", "d_sec1", "d_sec2"]
    L, _, Ee = ct.lqe(P[y, ["w"]], np.eye(1), np.diag([1e-6] * 3 + [1e-8] * 2))
    assert L.shape == (P.nstates, 5)
    assert np.max(Ee.real) < 0


def test_full_state_feeds_create_statefbk_iosystem():
    P = design_plant(Vehicle(), 300, at=["centre"], pade_order=2, full_state=True)
    assert P.output_labels[: P.nstates] == P.state_labels
    u = ["F_sec1", "F_sec2"]
    Pzu = P[["z_acc_centre", "z_F_sec1", "z_F_sec2"], u]
    K, _, _ = ct.lqr(Pzu, Pzu.C.T @ Pzu.C, Pzu.D.T @ Pzu.D)
    _, clsys = ct.create_statefbk_iosystem(P[P.state_labels, :], K, control_indices=u)
    assert np.allclose(clsys.A, P.A - Pzu.B @ K)
    assert "w" in clsys.input_labels


def test_sensor_noise_inputs():
    P = design_plant_matrices(at=["centre"], sensor_noise=2e-3)
    y = P.outputs[3:]  # after z_acc_centre, z_F_sec1, z_F_sec2
    assert P.inputs == ("w", *(f"n_{s}" for s in y), "F_sec1", "F_sec2")
    assert np.array_equal(P.D[3:, 1 : 1 + len(y)], 2e-3 * np.eye(len(y)))
    assert not P.D[:3, 1 : 1 + len(y)].any()
    assert not P.B[:, 1 : 1 + len(y)].any()
    with pytest.raises(InputError, match="sensor_noise"):
        design_plant_matrices(sensor_noise=-1.0)


def test_h2syn_on_the_design_plant():
    # the test extra installs slycot, so CI always runs this; elsewhere it may be absent
    if os.environ.get("CI"):
        import slycot  # noqa: F401
    else:
        pytest.importorskip("slycot")
    P = design_plant(Vehicle(), 250, at=["centre"], pade_order=4, sensor_noise=1e-3)
    u = ["F_sec1", "F_sec2"]
    z = ["z_acc_centre", "z_F_sec1", "z_F_sec2"]
    y = ["v_pivot1", "v_pivot2", "acc_centre"]
    w = ["w", *(f"n_{s}" for s in y)]
    G = P[[*z, *y], [*w, *u]]
    K = ct.h2syn(G, len(y), len(u))
    K = ct.ss(K.A, K.B, K.C, K.D, inputs=y, outputs=u)
    cl = ct.interconnect([G, K], inputs=w, outputs=z)
    assert np.max(np.linalg.eigvals(cl.A).real) < 0
    Pc = scipy.linalg.solve_continuous_lyapunov(cl.A, -cl.B @ cl.B.T)
    Pz = G[z, ["w"]]
    P0 = scipy.linalg.solve_continuous_lyapunov(Pz.A, -Pz.B @ Pz.B.T)
    # the H2 optimum is no worse than K = 0 (the passive vehicle, noise-free)
    assert np.trace(cl.C @ Pc @ cl.C.T) < np.trace(Pz.C @ P0 @ Pz.C.T)
