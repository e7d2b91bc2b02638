"""Actuator dynamics, speed-scheduled controllers, controller files and robustness sweeps."""

from __future__ import annotations

import json

import control as ct
import numpy as np
import pytest
import scipy.linalg
from test_closedloop import dynamic_controller

import railss
from railss.active.actuator import Actuator
from railss.active.closedloop import closed_loop
from railss.active.controllers import skyhook
from railss.active.loopcov import loop_covariances
from railss.active.loopint import loop_integrals
from railss.active.schedule import (
    ScheduledController,
    controller_at,
    read_controller,
    write_controller,
)
from railss.cli.main import main
from railss.errors import InputError


def _rel(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


# ------------------------------------------------------------ actuator dynamics
SECOND_ORDER = ct.tf([1.0], [1 / (2 * np.pi * 15) ** 2, 2 * 0.6 / (2 * np.pi * 15), 1.0])


@pytest.mark.parametrize(
    ("K", "actuator", "model", "speed"),
    [
        (skyhook(6e4), 10.0, "flexible", 60.0),
        (dynamic_controller(6), 10.0, "flexible", 250.0),
        (dynamic_controller(6), SECOND_ORDER, "rigid", 160.0),
    ],
)
def test_closed_loop_with_actuator_equals_the_direct_integral(K, actuator, model, speed):
    # the exact covariances (residue form of the closed loop with the actuator states)
    # against the frequency-by-frequency solve of the second-order model with K(iω) G(iω)
    cl = closed_loop(None, model, controller_at(K, speed, actuator))
    acc, aux = loop_covariances(cl, speed / 3.6, "poor")
    acc_i, aux_i, err = loop_integrals(cl, speed / 3.6, "poor", rtol=1e-11)
    assert err < 1e-9
    assert _rel(acc, acc_i) < 1e-8
    assert _rel(aux, aux_i) < 1e-8


def test_actuated_controller_is_the_controller_times_the_lag():
    # K(iω) / (1 + iω/ω_a), the lag written out here, against the series realization
    K = dynamic_controller(5)
    Ka = controller_at(K, None, 7.0)
    wa = 2 * np.pi * 7.0
    for w in (0.3, 10.0, 80.0):
        assert np.allclose(Ka(1j * w), K(1j * w) / (1 + 1j * w / wa), rtol=1e-10, atol=0)
    general = Actuator(system=SECOND_ORDER)
    w = np.array([1.0, 50.0])
    assert np.allclose(general.response(w), [SECOND_ORDER(1j * x) for x in w], rtol=1e-12)


def test_plant_with_actuator_delays_each_force():
    # the plant's response from each command is the ideal plant's from the force times the lag
    ideal = railss.plant()
    lagged = railss.plant(actuator=5.0)
    assert lagged.nstates == ideal.nstates + 2
    wa = 2 * np.pi * 5.0
    for w in (2.0, 40.0):
        H0, H1 = ideal(1j * w), lagged(1j * w)
        assert np.allclose(H1[:, 8:], H0[:, 8:] / (1 + 1j * w / wa), rtol=1e-9, atol=1e-14)
        assert np.allclose(H1[:, :8], H0[:, :8], rtol=1e-9, atol=1e-14)  # the track inputs


def test_actuator_refuses_bad_models():
    with pytest.raises(InputError, match="bandwidth_hz"):
        Actuator(bandwidth_hz=-1.0)
    with pytest.raises(InputError, match="stable"):
        Actuator(system=ct.tf([1.0], [1.0, -1.0]))
    with pytest.raises(InputError, match="needs a controller"):
        railss.comfort(None, 200.0, actuator=10.0)


# ------------------------------------------------------------ schedules
def test_schedule_rules_and_range():
    Ks = [skyhook(c) for c in (1e4, 2e4, 3e4)]
    S = ScheduledController([100.0, 200.0, 300.0], Ks)
    # nearest, the faster design at the halfway point, the end designs held outside
    assert [S.index(v) for v in (50, 140, 150, 160, 260, 400)] == [0, 0, 1, 1, 2, 2]
    lower = ScheduledController([100.0, 200.0, 300.0], Ks, rule="lower")
    assert [lower.index(v) for v in (50, 199, 200, 299, 301)] == [0, 0, 1, 1, 2]
    refuse = ScheduledController([100.0, 200.0, 300.0], Ks, outside="refuse")
    with pytest.raises(InputError, match="scheduled range"):
        refuse.at(350.0)
    linear = ScheduledController([100.0, 300.0], [skyhook(1e4), skyhook(3e4)], rule="linear")
    assert np.allclose(linear.at(150.0).D, skyhook(1.5e4).D)  # the gain interpolated by hand
    with pytest.raises(InputError, match="static gains"):
        ScheduledController([100.0, 300.0], [skyhook(1e4), dynamic_controller(3)], rule="linear")
    with pytest.raises(InputError, match="increasing"):
        ScheduledController([200.0, 100.0], Ks[:2])


def test_comfort_with_a_schedule_uses_each_speeds_controller():
    K1, K2 = skyhook(2e4), dynamic_controller(4, scale=0.3)
    S = ScheduledController([100.0, 250.0], [K1, K2])
    speeds = [240.0, 90.0, 120.0]  # 240 -> K2, 90 and 120 -> K1 (nearest)
    got = railss.comfort(None, speeds, controller=S, actuator=20.0)
    rows, actuators = [], []
    for v, K in zip(speeds, (K2, K1, K1), strict=True):  # one speed at a time
        ref = railss.comfort(None, v, controller=K, actuator=20.0)
        rows += ref.rows
        actuators += ref.actuators
    assert [r.speed_kmh for r in got.rows] == [r.speed_kmh for r in rows]
    assert np.allclose([r.N_MV for r in got.rows], [r.N_MV for r in rows], rtol=1e-12)
    assert [(a.speed_kmh, a.name) for a in got.actuators] == [
        (a.speed_kmh, a.name) for a in actuators
    ]
    assert np.allclose(
        [a.force_rms_N for a in got.actuators], [a.force_rms_N for a in actuators], rtol=1e-12
    )
    prof = railss.comfort_profile(None, 240.0, controller=S)
    assert prof.N_max == pytest.approx(railss.comfort_profile(None, 240.0, controller=K2).N_max)


def test_controller_files_round_trip(tmp_path):
    K = dynamic_controller(5)
    write_controller(K, tmp_path / "k.json")
    back = read_controller(tmp_path / "k.json")
    assert back.input_labels == K.input_labels
    assert back.output_labels == K.output_labels
    assert np.allclose(back(3j), K(3j), rtol=1e-14)
    S = ScheduledController([80.0, 200.0], [skyhook(1e4), K], rule="lower", outside="refuse")
    write_controller(S, tmp_path / "s.json")
    data = json.loads((tmp_path / "s.json").read_text())
    assert [e["speed_kmh"] for e in data["schedule"]] == [80.0, 200.0]
    T = read_controller(tmp_path / "s.json")
    assert isinstance(T, ScheduledController)
    assert (T.speeds_kmh, T.rule, T.outside) == ((80.0, 200.0), "lower", "refuse")
    assert np.allclose(T.at(200.0)(2j), K(2j), rtol=1e-14)
    data["schedule"][1]["speed_kmh"] = 50.0  # not increasing
    (tmp_path / "bad.json").write_text(json.dumps(data))
    with pytest.raises(InputError, match="increasing"):
        read_controller(tmp_path / "bad.json", option="--controller")


# ------------------------------------------------------------ robustness
def test_robust_sweep_rows_damping_and_unstable_status():
    # a skyhook of the wrong sign pumps energy in: large enough, the loop is unstable
    bad = ct.ss([], [], [], 2e5 * np.eye(2), inputs=["v_pivot1", "v_pivot2"],
                outputs=["F_sec1", "F_sec2"])  # fmt: skip
    S = ScheduledController([100.0, 300.0], [skyhook(3e4), bad])
    result = railss.sweep({"load": [1.0, 1.25]}, controller=S, speeds_kmh=[120.0, 280.0],
                          models="flexible")  # fmt: skip
    assert [r.status for r in result.rows] == ["ok", "unstable", "ok", "unstable"]
    assert all(r.zeta_min < 0 for r in result.rows if r.status == "unstable")
    ok = result.rows[2]  # load 1.25 at 120 km/h, the skyhook
    v = railss.Vehicle().replace(m_c=railss.Vehicle().m_c * 1.25, J_c=railss.Vehicle().J_c * 1.25)
    # the poles of the loop closed by hand on the plant's state space: A + B_F D C_v
    P = railss.plant(v)
    i_v = [P.output_labels.index(s) for s in ("v_pivot1", "v_pivot2")]
    A_cl = P.A + P.B[:, 8:10] @ skyhook(3e4).D @ P.C[i_v]
    lam = scipy.linalg.eigvals(A_cl)
    assert ok.zeta_min == pytest.approx(np.min(-lam.real / np.abs(lam)), rel=1e-9)
    ref = railss.comfort(v, 120.0, controller=skyhook(3e4))
    assert np.allclose(ok.N_MV, [r.N_MV for r in ref.rows], rtol=1e-12)
    assert "unstable" in result.table()
    frame = result.to_pandas()
    assert list(frame["status"]) == ["ok", "unstable", "ok", "unstable"]
    ax = result.plot()
    assert ax.get_xlabel() == "load"
    assert len(ax.lines) == 2  # one line per speed (N_max is NaN where unstable)


# ------------------------------------------------------------ design
def test_regulator_newton_kleinman_is_the_riccati_gain():
    from railss.design.pade import design_plant_matrices
    from railss.design.target import Regulator

    P = design_plant_matrices(None, 200.0, pade_order=2, force_weight=1.0)
    acc = [i for i, s in enumerate(P.outputs) if s.startswith("z_acc_")]
    Cz, Dz, Bu = P.C[acc], P.D[acc][:, 1:], P.B[:, 1:]
    reg = Regulator(P.A, Bu, Cz, Dz)
    reg.gain(1e-4)  # the direct solve, then Newton-Kleinman from it
    K = reg.gain(3e-5)
    R = Dz.T @ Dz + 9e-10 * np.eye(2)
    X = scipy.linalg.solve_continuous_are(P.A, Bu, Cz.T @ Cz, R, s=Cz.T @ Dz)
    assert _rel(K, np.linalg.solve(R, Bu.T @ X + Dz.T @ Cz)) < 1e-7
    assert reg.n_lyap >= 2


def test_cli_design_skyhook_and_lqg(tmp_path, capsys):
    out = tmp_path / "sky.json"
    code = main(["design", "skyhook", "--speed", "200", "--force-rms", "1500", "--out", str(out)])
    assert code == 0
    K = read_controller(out)
    force = max(a.force_rms_N for a in railss.comfort(None, 200.0, controller=K).actuators)
    assert force == pytest.approx(1500.0, rel=1e-5)
    capsys.readouterr()
    sched = tmp_path / "lqg.json"
    argv = ["design", "lqg", "--speed", "150:250:2", "--force-rms", "1500", "--json"]
    assert main([*argv, "--out", str(sched)]) == 0
    designs = json.loads(capsys.readouterr().out)["designs"]
    S = read_controller(sched)
    assert S.speeds_kmh == (150.0, 250.0)
    for d in designs:  # each design meets the budget from below and beats passive
        assert 0.99 * 1500 <= max(d["forces_rms_N"].values()) <= 1500.0
        assert d["N_max"] < d["N_max_passive"]
    code = main(["comfort", "--speed", "200", "--controller", str(sched),
                 "--actuator-bandwidth", "0"])  # fmt: skip
    assert code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "--actuator-bandwidth" in err
    assert main(["comfort", "--speed", "200", "--actuator-bandwidth", "10"]) == 2
    missing = tmp_path / "none.json"
    assert main(["design", "skyhook", "--speed", "200", "--force-rms", "-1",
                 "--out", str(missing)]) == 2  # fmt: skip
    assert not missing.exists()


def test_force_target_solvers_meet_the_band_from_below():
    import math

    from railss.design.target import solve_force_target, solve_with_proxy

    # a force falling nearly as rho^-0.8 (the LQG's), with a smooth 5 % ripple the proxy lacks
    def force(x):
        return 2000.0 * math.exp(-0.8 * (x + 9.0)) * (1 + 0.05 * math.sin(3 * x))

    calls = []

    def exact(x):
        calls.append(x)
        return "K", force(x)

    K, x, n = solve_force_target(exact, 1500.0, -12.0)
    assert K == "K"
    assert n == len(calls)
    assert 0.99 * 1500 <= force(x) <= 1500
    calls.clear()
    K, x, n = solve_with_proxy(exact, lambda x: math.exp(-0.8 * x), 1500.0, -12.0)
    assert 0.99 * 1500 <= force(x) <= 1500
    assert n == len(calls) <= 4
    # unstable below some rho (inf): both step up to where the force is finite
    calls.clear()
    K, x, n = solve_force_target(lambda x: ("K", math.inf if x < -9.2 else force(x)), 1900, -11)
    assert 0.99 * 1900 <= force(x) <= 1900
    with pytest.raises(InputError, match="force_rms_target"):
        solve_force_target(lambda x: ("K", 1.0), 1500.0, -12.0)  # no rho gives the force


def test_time_domain_with_a_lag_matches_python_control():
    from test_simulate_actuators import DURATION, SEED, SPEED, python_control_loop

    from railss.timedomain.run import simulate

    S = ScheduledController([100.0, 200.0], [skyhook(1e4), skyhook(3e4)])
    run = simulate(None, SPEED, duration=DURATION, seed=SEED, controller=S, actuator=8.0)
    # the schedule gives skyhook(3e4) at 160 km/h; python-control integrates the plant
    # with that skyhook followed by the lag, written out here as a transfer function
    lag = ct.tf([1.0], [1 / (2 * np.pi * 8.0), 1.0])
    K = ct.ss(ct.append(lag, lag)) * ct.ss([], [], [], skyhook(3e4).D)
    K = ct.ss(K.A, K.B, K.C, K.D, inputs=["v_pivot1", "v_pivot2"], outputs=["F_sec1", "F_sec2"])
    ref = python_control_loop(run, K)
    rec = run.actuators
    for i, name in enumerate(rec.names):
        np.testing.assert_allclose(rec.force[:, i], ref[name], rtol=0, atol=1e-9 * rec.force_rms[i])
