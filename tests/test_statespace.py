"""python-control systems against a direct solve of the equations of motion."""

import control as ct
import numpy as np
import pytest

from railss.model.eom import carbody_shape, physical_model
from railss.model.pm import antisymmetric_model, symmetric_model
from railss.model.statespace import first_order, pm_systems, vehicle_system
from railss.vehicle.params import Vehicle
from tests.conftest import perturbed_vehicle, ss_response

OMEGA = np.array([0.3, 2 * np.pi * 1.2, 2 * np.pi * 8.0, 2 * np.pi * 22.0, 300.0])


@pytest.mark.parametrize("model", ["flexible", "rigid"])
@pytest.mark.parametrize("vehicle", [Vehicle(), perturbed_vehicle(3)])
def test_frequency_response_equals_direct_solve(model, vehicle):
    xs = [0.0, 0.2 * vehicle.L, 0.5 * vehicle.L, vehicle.L]
    sys = vehicle_system(vehicle, model, x=xs)
    eom = physical_model(vehicle, model)
    nb = eom.n_dof - 8
    H = ss_response(sys, OMEGA)  # (outputs, inputs, freqs)
    q = eom.frequency_response(OMEGA)  # (freqs, n, 4), direct solve
    phi = carbody_shape(vehicle, xs, nb)
    for j in range(4):
        # eta_j with eta_j_dot = i w eta_j
        resp = H[:, j, :] + 1j * OMEGA * H[:, 4 + j, :]
        w = phi @ q[:, : 2 + nb, j].T
        for p in range(4):
            acc = -(OMEGA**2) * w[p]
            assert np.allclose(resp[2 * p], w[p], rtol=1e-9, atol=1e-12 * np.abs(w[p]).max())
            assert np.allclose(resp[2 * p + 1], acc, rtol=1e-9, atol=1e-12 * np.abs(acc).max())
        coords = resp[8:]
        assert np.allclose(coords, q[:, :, j].T, rtol=1e-9, atol=1e-15)


def test_signal_names():
    sys = vehicle_system(at=["front", "centre"], x=[3.7])
    assert sys.input_labels == [
        "eta1", "eta2", "eta3", "eta4", "eta1_dot", "eta2_dot", "eta3_dot", "eta4_dot",
    ]  # fmt: skip
    assert sys.output_labels[:6] == ["w_front", "acc_front", "w_centre", "acc_centre",
                                     "w_x3p7", "acc_x3p7"]  # fmt: skip
    assert "theta_b1" in sys.output_labels
    assert "T_2_dot" in sys.state_labels


def test_static_gain_lifts_carbody():
    sys = vehicle_system(at=["front", "centre", "rear"])
    G = sys.dcgain()
    total = G[:, :4].sum(axis=1)  # unit displacement under all four axles
    assert np.allclose(total[[0, 2, 4]], 1.0, atol=1e-12)
    assert np.allclose(total[[1, 3, 5]], 0.0, atol=1e-9)


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_pm_systems_against_direct_solve(model):
    v = Vehicle()
    plus, minus = pm_systems(v, model)
    for sys, eom in ((plus, symmetric_model(v, model)), (minus, antisymmetric_model(v, model))):
        H = ss_response(sys, OMEGA)
        direct = eom.frequency_response(OMEGA)
        for k in range(2):
            resp = H[:, k, :] + 1j * OMEGA * H[:, 2 + k, :]
            assert np.allclose(resp, direct[:, :, k].T, rtol=1e-9, atol=1e-15)
        assert sys.input_labels[0].endswith(("_plus", "_minus"))


def test_interconnect_by_name():
    # users connect by signal names: feed all four axles from one input
    veh = vehicle_system(at=["centre"], coordinates=False)
    D = np.vstack([np.ones((4, 1)), np.zeros((4, 1))])  # u drives eta1..eta4 (statically)
    src = ct.ss([], [], [], D, inputs=["u"],
                outputs=[*veh.input_labels])  # fmt: skip
    sys = ct.interconnect([src, veh], inputs=["u"], outputs=["w_centre"], check_unused=False)
    assert sys.dcgain() == pytest.approx(1.0, abs=1e-9)


def test_first_order_force_columns():
    from railss.active.plant import actuated_model

    eom = actuated_model(Vehicle(), actuators_x=[5.0])
    A, B = first_order(eom)
    A2, B2 = first_order(eom, forces=True)
    assert np.array_equal(A, A2)
    assert np.array_equal(B, B2[:, :8])
    n = eom.n_dof
    # x' = A x + B u: the force columns are [0; M⁻¹ Bf]
    assert np.all(B2[:n, 8:] == 0)
    assert np.allclose(eom.M @ B2[n:, 8:], eom.Bf, rtol=1e-14, atol=1e-14)
