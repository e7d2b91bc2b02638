"""Controllers of the active suspension: constructors, controller files, the LQG design."""

import json

import numpy as np
import pytest
import scipy.linalg

from railss.active.controllers import (
    check_signals,
    controller_from_file,
    modal_skyhook,
    skyhook,
    static_gain,
)
from railss.design.lqg import design_comfort, lqg_design
from railss.design.pade import pade_n_mv
from railss.errors import InputError
from railss.vehicle.carbody import carbody_shape
from railss.vehicle.params import Vehicle

TABLE1 = Vehicle()


# ------------------------------------------------------------------ skyhook
def test_skyhook_is_minus_c_on_each_pivot_velocity():
    K = skyhook(3.5e4)
    assert K.input_labels == ["v_pivot1", "v_pivot2"]
    assert K.output_labels == ["F_sec1", "F_sec2"]
    assert K.nstates == 0
    assert K.dt == 0  # continuous time
    np.testing.assert_array_equal(K.D, [[-3.5e4, 0.0], [0.0, -3.5e4]])
    assert not np.signbit(skyhook(0.0).D).any()  # C = 0 is +0.0, the passive vehicle


@pytest.mark.parametrize("C", [-1.0, float("nan"), float("inf"), True, "1e4", None])
def test_skyhook_refuses_a_bad_gain(C):
    with pytest.raises(InputError, match=r"^C = .*must be a finite number >= 0"):
        skyhook(C)


# ------------------------------------------------------------ modal skyhook
def _pivot_velocities(vehicle, zdot, thdot):
    # rigid carbody: the rows of eq. (1) at the pivots (carbody_shape, an independent route)
    phi = carbody_shape(vehicle, [vehicle.L / 2 - vehicle.a_c, vehicle.L / 2 + vehicle.a_c], 0)
    return phi @ np.array([zdot, thdot])


@pytest.mark.parametrize("seed", range(3))
def test_modal_skyhook_gives_the_modal_force_and_moment(seed):
    rng = np.random.default_rng(seed)
    v = TABLE1.replace(a_c=float(rng.uniform(6, 11)))
    cb, cp = rng.uniform(1e4, 1e5), rng.uniform(1e5, 1e7)
    zdot, thdot = rng.normal(size=2)
    F = modal_skyhook(cb, cp, vehicle=v).D @ _pivot_velocities(v, zdot, thdot)
    x = np.array([v.L / 2 - v.a_c, v.L / 2 + v.a_c])
    np.testing.assert_allclose(F.sum(), -cb * zdot, rtol=1e-12)  # total bounce force
    # nose-up moment about the centre: a force at x has the lever arm L/2 - x (eq. 1)
    np.testing.assert_allclose(F @ (v.L / 2 - x), -cp * thdot, rtol=1e-12)


def test_skyhook_is_a_modal_skyhook():
    C, a = 4e4, TABLE1.a_c
    np.testing.assert_allclose(
        modal_skyhook(2 * C, 2 * C * a**2).D, skyhook(C).D, rtol=1e-14, atol=1e-9
    )


def test_modal_skyhook_bending_term_ignores_rigid_motion():
    v = TABLE1
    K = modal_skyhook(2e4, 1e6, c_bending=3e4, sensor_x=11.0, actuator_x=v.L / 2)
    assert K.input_labels == ["v_pivot1", "v_pivot2", "v_x11"]
    assert K.output_labels == ["F_sec1", "F_sec2", "F_x13p2"]
    # rigid-body velocities at the pivots and at the sensor, from eq. (1)
    phi = carbody_shape(v, [v.L / 2 - v.a_c, v.L / 2 + v.a_c, 11.0], 0)
    y = phi @ np.array([0.3, -0.05])
    assert abs((K.D @ y)[2]) < 1e-9 * 3e4
    # with the pivots at rest, it pushes against the sensor's velocity
    np.testing.assert_allclose((K.D @ [0.0, 0.0, 0.2])[2], -3e4 * 0.2, rtol=1e-14)
    # a bending sensor at the actuator by default, the centre
    K = modal_skyhook(0, 0, c_bending=1e3)
    assert K.input_labels[2] == "v_x13p2"
    assert K.output_labels[2] == "F_x13p2"


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"c_bounce": -1.0, "c_pitch": 0.0}, "c_bounce"),
        ({"c_bounce": 0.0, "c_pitch": float("nan")}, "c_pitch"),
        ({"c_bounce": 0.0, "c_pitch": 0.0, "c_bending": -2.0}, "c_bending"),
        ({"c_bounce": 0.0, "c_pitch": 0.0, "c_bending": 1.0, "actuator_x": 30.0}, "actuators_x"),
        ({"c_bounce": 0.0, "c_pitch": 0.0, "c_bending": 1.0, "sensor_x": -1.0}, "sensor_x"),
    ],
)
def test_modal_skyhook_refuses_bad_values(kwargs, name):
    with pytest.raises(InputError) as info:
        modal_skyhook(**kwargs)
    assert info.value.name == name


# ----------------------------------------------------------- signal names
def test_check_signals_accepts_the_plant_names_and_returns_positions():
    sensors, actuators = check_signals(
        ["v_pivot1", "acc_front", "w_x3p7", "v_x26p4", "d_sec2", "acc_bogie1"],
        ["F_sec1", "F_x13p2", "F_x0"],
    )
    assert sensors == [3.7, 26.4]
    assert actuators == [13.2, 0.0]


@pytest.mark.parametrize(
    ("inputs", "outputs", "rule"),
    [
        (["v_pivot3"], ["F_sec1"], "not a signal of the plant"),
        (["speed"], ["F_sec1"], "not a signal of the plant"),
        (["v_pivot1"], ["F_sec3"], "not a signal of the plant"),
        (["v_pivot1"], ["v_pivot1"], "not a signal of the plant"),
        (["acc_x30"], ["F_sec1"], "off the carbody"),
        (["v_pivot1"], ["F_x27"], "off the carbody"),
        (["v_pivot1", "v_pivot1"], ["F_sec1"], "given twice"),
        ([3], ["F_sec1"], "must be a signal name"),
    ],
)
def test_check_signals_refuses_names_the_plant_lacks(inputs, outputs, rule):
    with pytest.raises(InputError, match=rule):
        check_signals(inputs, outputs)


# --------------------------------------------------------- controller files
def _write(tmp_path, data, name="k.json"):
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path


DYNAMIC = {
    "A": [[-10.0, 0.0], [1.0, -3.0]],
    "B": [[1.0, 0.0], [0.0, 2.0]],
    "C": [[-500.0, 0.0], [0.0, -700.0], [100.0, 0.0]],
    "D": [[-1e4, 0.0], [0.0, -1e4], [0.0, 0.0]],
    "inputs": ["v_pivot1", "acc_centre"],
    "outputs": ["F_sec1", "F_sec2", "F_x13p2"],
}


def test_controller_file_dynamic(tmp_path):
    K = controller_from_file(_write(tmp_path, DYNAMIC))
    for key in "ABCD":
        np.testing.assert_array_equal(getattr(K, key), DYNAMIC[key])
    assert K.input_labels == DYNAMIC["inputs"]
    assert K.output_labels == DYNAMIC["outputs"]
    assert K.dt == 0


def test_controller_file_static_gain_equals_skyhook(tmp_path):
    data = {
        "A": [],
        "B": [],
        "C": [],
        "D": [[-2e4, 0], [0, -2e4]],
        "inputs": ["v_pivot1", "v_pivot2"],
        "outputs": ["F_sec1", "F_sec2"],
    }
    K = controller_from_file(_write(tmp_path, data), option="--controller")
    assert K.nstates == 0
    np.testing.assert_array_equal(K.D, skyhook(2e4).D)


def _bad(**changes):
    data = {k: v for k, v in DYNAMIC.items() if k not in changes or changes[k] is not ...}
    data.update({k: v for k, v in changes.items() if v is not ...})
    return data


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ('{"A": [[1.0]], ', "is not valid JSON"),
        ("[1, 2]", "must hold a JSON object"),
        (_bad(A=...), "key 'A' is missing"),
        (_bad(D=...), "key 'D' is missing"),
        (_bad(inputs=...), "key 'inputs' is missing"),
        (_bad(outputs=...), "key 'outputs' is missing"),
        (_bad(E=[[1.0]]), "key 'E' is not one of"),
        (_bad(A=[[-1.0, 0.0]]), "key 'A' has shape 1 x 2, but must be square"),
        (_bad(A=[[-1.0, 0.0], [0.0]]), "key 'A' has rows of different lengths"),
        (_bad(B=[[1.0, 0.0]]), "key 'B' has shape 1 x 2, but must be 2 x 2"),
        (_bad(C=[[1.0, 0.0]]), "key 'C' has shape 1 x 2, but must be 3 x 2"),
        (_bad(D=[[0.0, 0.0]]), "key 'D' has shape 1 x 2, but must be 3 x 2"),
        (_bad(B=[]), "key 'B' has shape 0 x 0, but must be 2 x 2"),
        (_bad(A="[[1]]"), "key 'A' must be a list of rows"),
        (_bad(B=[[1.0, "x"], [0.0, 1.0]]), "key 'B' holds 'x', which is not a number"),
        (_bad(C=[[True, 0.0], [0.0, 1.0], [0.0, 0.0]]), "key 'C' holds True"),
        (json.dumps(DYNAMIC).replace("-10.0", "NaN"), "key 'A' holds nan: every number"),
        (json.dumps(DYNAMIC).replace("-10000.0", "-1e999", 1), "key 'D' holds -inf"),
        (_bad(inputs=[]), "key 'inputs' must be a non-empty list"),
        (_bad(outputs="F_sec1"), "key 'outputs' must be a non-empty list"),
        (_bad(inputs=["v_pivot1", "v_bogie"]), "key 'inputs': 'v_bogie' is not a signal"),
        (_bad(outputs=["F_sec1", "F_sec2", "F_x99"]), "key 'outputs': 'F_x99' is off the"),
    ],
)
def test_controller_file_refuses_a_bad_file_naming_the_key(tmp_path, data, message):
    path = _write(tmp_path, data)
    with pytest.raises(InputError, match=message) as info:
        controller_from_file(path, option="--controller")
    assert info.value.name == "--controller"
    assert str(path) in str(info.value)


def test_controller_file_must_be_a_regular_file(tmp_path):
    with pytest.raises(InputError, match="must be a regular controller file"):
        controller_from_file(tmp_path, option="--controller")
    with pytest.raises(InputError, match="cannot read the controller file"):
        controller_from_file(tmp_path / "missing.json", option="--controller")


def test_static_gain_shape():
    K = static_gain([[1.0, 2.0]], ["acc_front", "acc_rear"], ["F_x13p2"])
    assert (K.ninputs, K.noutputs, K.nstates) == (2, 1, 0)


# --------------------------------------------------------- the design plant
def test_design_comfort_of_the_passive_vehicle_is_the_pade_value():
    # skyhook(0) closes no loop: the design plant's N_MV is pade_n_mv's, another realization
    N, F = design_comfort(skyhook(0.0), speed_kmh=200.0, pade_order=6, track="good")
    expected = pade_n_mv(speed_kmh=200.0, order=6, track="good")
    np.testing.assert_allclose(N, expected, rtol=1e-8)
    np.testing.assert_array_equal(F, [0.0, 0.0])


def test_lqg_design_names_and_order():
    full = lqg_design(force_weight=1e-4, pade_order=2, hsv_tol=None)
    assert full.input_labels == ["v_pivot1", "v_pivot2", "acc_front", "acc_centre", "acc_rear"]
    assert full.output_labels == ["F_sec1", "F_sec2"]
    # shaping filter 2, Padé 3 x 2, vehicle 20, Wa·Wb 8 per penalised point (3 + the 2 ends)
    assert full.nstates == 2 + 6 + 20 + 8 * 5
    assert full.dt == 0
    K = lqg_design(force_weight=1e-4, pade_order=2)  # reduced by balanced truncation
    assert K.nstates < full.nstates
    assert K.input_labels == full.input_labels
    w = np.logspace(-1, 2.5, 50)
    gain = max(np.linalg.norm(full(1j * x), 2) for x in w)
    err = max(np.linalg.norm(full(1j * x) - K(1j * x), 2) for x in w)
    assert err < 1e-3 * gain
    N, F = design_comfort(K, pade_order=2, x=[0.0, TABLE1.L])
    assert np.all(np.isfinite(N))
    assert np.all(F > 0)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({}, "force_weight"),
        ({"force_weight": 1e-4, "force_rms_target": 1e3}, "force_weight"),
        ({"force_weight": 1e-4, "measured": ["v_x5"]}, "measured"),
        ({"force_weight": 1e-4, "sensor_noise": [1.0, 2.0]}, "sensor_noise"),
        ({"force_weight": 1e-4, "sensor_noise": -1.0}, "sensor_noise"),
        ({"force_weight": -1.0}, "force_weight"),
        ({"force_rms_target": 0.0}, "force_rms_target"),
    ],
)
def test_lqg_design_refuses_bad_values(kwargs, name):
    with pytest.raises(InputError) as info:
        lqg_design(pade_order=1, **kwargs)
    assert info.value.name == name


# ------------------------------------------------ balanced truncation
def test_balanced_truncation_keeps_within_its_error_bound():
    import control as ct

    from railss.design.lqg import balanced_truncation

    rng = np.random.default_rng(7)
    n = 12
    A = rng.normal(size=(n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + 0.5) * np.eye(n)  # stable
    A[-1, -1] += 0  # keep it general
    B, C = rng.normal(size=(n, 2)), rng.normal(size=(3, n))
    K = ct.ss(A, B, C, np.zeros((3, 2)), inputs=["v_pivot1", "v_pivot2"],
              outputs=["F_sec1", "F_sec2", "F_x0"], dt=0)  # fmt: skip
    Kr = balanced_truncation(K, hsv_tol=1e-2)
    assert 0 < Kr.nstates < n
    assert Kr.input_labels == K.input_labels
    assert Kr.output_labels == K.output_labels
    # the a-priori bound: ||K - Kr||_inf <= 2 * (sum of the dropped Hankel singular values)
    Wc = scipy.linalg.solve_continuous_lyapunov(A, -B @ B.T)
    Wo = scipy.linalg.solve_continuous_lyapunov(A.T, -C.T @ C)
    hsv = np.sort(np.sqrt(np.abs(np.linalg.eigvals(Wc @ Wo))))[::-1]
    bound = 2 * hsv[Kr.nstates :].sum()
    w = np.logspace(-2, 3, 400)
    err = [np.linalg.norm(K(1j * x) - Kr(1j * x), 2) for x in w]
    assert max(err) <= bound * (1 + 1e-9)
    assert max(err) > 0
    # an unstable part is kept whole
    Au = A.copy()
    Au[0, 0] += 40.0
    Ku = ct.ss(Au, B, C, np.zeros((3, 2)), dt=0)
    Kru = balanced_truncation(Ku, hsv_tol=1e-2)
    n_unstable = int(np.sum(np.linalg.eigvals(Au).real > 0))
    assert n_unstable >= 1
    assert int(np.sum(np.linalg.eigvals(np.asarray(Kru.A)).real > 0)) == n_unstable


# ------------------------------------------------ closed loop, exactly (railss.comfort)
@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_skyhook_zero_is_the_passive_vehicle(model):
    import railss

    speeds = [1.0, 80.0, 250.0, 500.0]
    passive = railss.comfort(speeds_kmh=speeds, models=model, x=[0.0, 7.3, 26.4])
    active = railss.comfort(speeds_kmh=speeds, models=model, x=[0.0, 7.3, 26.4],
                            controller=skyhook(0.0))  # fmt: skip
    np.testing.assert_allclose(
        [r.N_MV for r in active.rows], [r.N_MV for r in passive.rows], rtol=1e-12
    )
    assert all(a.force_rms_N == 0 for a in active.actuators)
    p0 = railss.comfort_profile(speed_kmh=250.0, model=model)
    p1 = railss.comfort_profile(speed_kmh=250.0, model=model, controller=skyhook(0.0))
    np.testing.assert_allclose(p1.N_MV, p0.N_MV, rtol=1e-12)


def test_design_plant_is_close_to_the_exact_loop_at_high_order():
    import railss

    # the Padé error of order 10 at 250 km/h is about 1 % passive (docs/comfort.rst);
    # with a skyhook in the loop the design plant must stay as close to the exact value
    K = skyhook(5e4)
    N_pade, F_pade = design_comfort(K, speed_kmh=250.0, pade_order=10)
    exact = railss.comfort(speeds_kmh=250.0, controller=K)
    np.testing.assert_allclose(N_pade, [r.N_MV for r in exact.rows], rtol=0.02)
    np.testing.assert_allclose(F_pade, [a.force_rms_N for a in exact.actuators], rtol=0.02)


def test_lqg_beats_the_skyhook_of_the_same_force_at_the_worst_point():
    from scipy.optimize import brentq

    import railss

    budget, speed = 2000.0, 250.0

    def busiest(K):
        return max(a.force_rms_N for a in railss.comfort(speeds_kmh=speed, controller=K).actuators)

    # N_MV falls steadily with C (docs/active.rst), so the skyhook at the budget is the best one
    C = brentq(lambda c: busiest(skyhook(c)) - budget, 1.0, 2e6, rtol=1e-8)
    K = lqg_design(speed_kmh=speed, force_rms_target=budget)
    assert 0.99 * budget <= busiest(K) <= budget  # the tuned force weight meets it from below
    N_sky = railss.comfort_profile(speed_kmh=speed, controller=skyhook(C)).N_max
    N_lqg = railss.comfort_profile(speed_kmh=speed, controller=K).N_max
    N_passive = railss.comfort_profile(speed_kmh=speed).N_max
    assert N_lqg < N_sky < N_passive
    assert N_lqg < 0.7 * N_sky  # by a wide margin, not by rounding


# ------------------------------------------------ the skyhook axis of a sweep
def test_sweep_skyhook_axis_is_the_closed_loop():
    import railss
    from railss.studies.sweep import sweep

    gains, speeds = [0.0, 4e4, 1.2e5], [150.0, 250.0]
    result = sweep({"skyhook": gains}, speeds_kmh=speeds, models="both")
    assert result.names == ("skyhook",)
    passive = sweep(None, speeds_kmh=speeds, models="both")
    for C in gains:
        rows = result.select(where={"skyhook": C})
        ref = railss.comfort(speeds_kmh=speeds, models="both", controller=skyhook(C))
        # same (model, speed, point) order: models outermost in comfort, speed inside
        key = {(r.model, r.speed_kmh, r.point): r.N_MV for r in ref.rows}
        np.testing.assert_allclose(
            [r.N_MV for r in rows], [key[r.model, r.speed_kmh, r.point] for r in rows], rtol=1e-10
        )
        for r in rows:
            prof = railss.comfort_profile(
                speed_kmh=r.speed_kmh, model=r.model, controller=skyhook(C)
            )
            assert r.N_max == pytest.approx(prof.N_max, rel=1e-9)
    # C = 0 is the passive sweep
    np.testing.assert_allclose(
        [r.N_MV for r in result.select(where={"skyhook": 0.0})],
        [r.N_MV for r in passive.rows],
        rtol=1e-12,
    )


def test_sweep_skyhook_axis_refuses_a_negative_gain():
    from railss.studies.sweep import sweep

    with pytest.raises(InputError) as info:
        sweep({"skyhook": [0.0, -1.0]})
    assert info.value.name == "skyhook"
