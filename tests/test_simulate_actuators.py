"""Tests of railss.timedomain.actuator_records: the actuators' force and stroke records of a
closed-loop run.

The long 600-s runs (record r.m.s. within the predicted scatter of the exact
values) are in tests/test_closedloop.py, next to the N_MV check of the same runs.
"""

from __future__ import annotations

import dataclasses
import json

import control as ct
import numpy as np
import pytest
from test_closedloop import dynamic_controller, skyhook

from railss.active.closedloop import closed_loop
from railss.active.plant import plant
from railss.cli.main import main
from railss.errors import InputError
from railss.timedomain.actuator_records import ACTUATOR_KEYS, STROKES, _delayed, actuator_scatter
from railss.timedomain.run import simulate
from railss.timedomain.scatter import grid_squared_integral
from railss.track.excitation import axle_offsets
from railss.track.sampled import check_seed, run_inputs, run_track
from railss.vehicle.params import Vehicle

SEED, DURATION, SPEED = 5, 25.0, 160.0


def strictly_proper(K: ct.StateSpace) -> ct.StateSpace:
    """K without its direct term: python-control's interconnect then has no algebraic loop."""
    return ct.ss(K.A, K.B, K.C, 0 * K.D, inputs=K.input_labels, outputs=K.output_labels)


def python_control_loop(run, K, actuators_x=()):
    """The same run by an independent route: plant and K closed by ct.interconnect.

    The plant is railss.active.plant.plant (inputs eta, eta_dot, forces); the loop is
    closed by python-control's own interconnect, shifted to displacement inputs
    (x~ = x - B_eta' eta, exact for a piecewise-linear eta) and integrated by
    ct.forced_response (linear interpolation between samples, matrix
    exponential) from the static state of the first sample, over the whole
    run's axle inputs regenerated from the seed as simulate draws them.
    """
    v = Vehicle()
    t = run.dt * np.arange(round(DURATION / run.dt) + 1)
    eta, _ = run_inputs(v, run.speed_kmh / 3.6, t, run_track("poor"), rng=check_seed(SEED)[0])
    P = plant(v, "flexible", at=["centre"], x=[3.7, *actuators_x], actuators_x=actuators_x)
    driven = list(K.output_labels)
    idle = [u for u in P.input_labels[8:] if u not in driven]  # forces K does not drive: 0
    signals = ["v_pivot1", "v_pivot2", *STROKES]
    loop = ct.interconnect(
        [P, K], inputs=list(P.input_labels[:8]) + idle, outputs=driven + signals,
        check_unused=False,
    )  # fmt: skip
    A, B, C, D = (np.asarray(m) for m in (loop.A, loop.B, loop.C, loop.D))
    assert np.all(D[:, 4:8] == 0)  # no output fed straight from a track rate
    Bs, Ds = B[:, :4] + A @ B[:, 4:8], D[:, :4] + C @ B[:, 4:8]
    x0 = -np.linalg.solve(A, Bs @ eta[0])
    out = ct.forced_response(ct.ss(A, Bs, C, Ds), t, eta.T, X0=x0).outputs.T
    return dict(zip(driven + signals, out[len(t) - len(run.t) :].T, strict=True))


def test_skyhook_force_is_minus_c_times_pivot_velocity():
    C = 2e4
    run = simulate(Vehicle(), SPEED, duration=DURATION, seed=SEED, controller=skyhook(C))
    rec = run.actuators
    assert rec.names == ("F_sec1", "F_sec2")
    ref = python_control_loop(run, skyhook(C))
    for i, name in enumerate(rec.names):
        scale = rec.force_rms[i]
        # the skyhook's definition on the independently integrated pivot velocity:
        # measured 1.5e-13 of the r.m.s. (two exact first-order-hold routes, rounding only)
        v_pivot = ref[f"v_pivot{i + 1}"]
        np.testing.assert_allclose(rec.force[:, i], -C * v_pivot, rtol=0, atol=1e-11 * scale)
        np.testing.assert_allclose(rec.force[:, i], ref[name], rtol=0, atol=1e-11 * scale)
    for k, name in enumerate(STROKES):
        np.testing.assert_allclose(
            rec.stroke[:, k], ref[name], rtol=0, atol=1e-11 * rec.stroke_rms[k]
        )


def test_dynamic_controller_with_a_carbody_actuator_matches_python_control():
    # a 20-state controller reading every kind of signal and driving F_x13p2 too
    K = strictly_proper(dynamic_controller(scale=0.5))
    run = simulate(Vehicle(), SPEED, duration=DURATION, seed=SEED, controller=K)
    rec = run.actuators
    assert rec.names == ("F_sec1", "F_sec2", "F_x13p2")
    ref = python_control_loop(run, K, actuators_x=(13.2,))
    for i, name in enumerate(rec.names):  # measured 1.4e-13 to 4.3e-13 of the r.m.s.
        np.testing.assert_allclose(
            rec.force[:, i], ref[name], rtol=0, atol=1e-11 * rec.force_rms[i]
        )
    for k, name in enumerate(STROKES):
        np.testing.assert_allclose(
            rec.stroke[:, k], ref[name], rtol=0, atol=1e-11 * rec.stroke_rms[k]
        )
    rows = run.to_dict()["actuators"]
    assert [r["name"] for r in rows] == list(rec.names)
    assert rows[2]["stroke_rms_m"] is None  # a carbody actuator has no secondary stroke
    assert rows[0]["stroke_rms_m"] == pytest.approx(rec.stroke_rms[0], rel=1e-15)


def test_zero_skyhook_gives_zero_forces_and_the_passive_run():
    passive = simulate(Vehicle(), 200, duration=DURATION, seed=7)
    off = simulate(Vehicle(), 200, duration=DURATION, seed=7, controller=skyhook(0.0))
    assert np.all(off.actuators.force == 0.0)
    assert np.all(off.actuators.force_rms_spectral == 0.0)
    np.testing.assert_array_equal(off.eta, passive.eta)
    for name in ("a", "a_w", "a_wk"):
        np.testing.assert_array_equal(getattr(off, name), getattr(passive, name))
    assert passive.actuators is None
    assert "actuators" not in passive.to_dict()
    assert "actuator" not in passive.table()
    assert not any(k.startswith(("F[", "d_sec")) for k in passive.series())
    # the strokes still move: the passive secondary suspension deflects
    assert np.all(off.actuators.stroke_rms > 1e-3)


def test_scatter_exact_lag_integral_equals_frequency_grid():
    # (4/T) ∫ (1 - τ/T) R² over the residue form against (2/T) (1/π) ∫ G² dω on the
    # direct frequency response: equal up to the O(τ_c / T) end term (measured < 3e-4)
    cl = closed_loop(Vehicle(), "flexible", skyhook(2e4))
    V, T = 200 / 3.6, 600.0
    aux, cv = actuator_scatter(cl, V, "poor", T)
    tau = axle_offsets(cl.vehicle) / V
    grid = grid_squared_integral(lambda w: _delayed(cl, w, tau), tau, V, "poor") * 2 / T
    np.testing.assert_allclose(cv, np.sqrt(grid) / np.diagonal(aux) / 2, rtol=2e-3)
    # the ill-conditioned branch takes the grid: same values
    bad = dataclasses.replace(cl)
    bad.__dict__["residue_form_ok"] = False
    np.testing.assert_allclose(actuator_scatter(bad, V, "poor", T)[1], cv, rtol=2e-3)
    assert np.all((cv > 0.005) & (cv < 0.05))


def test_record_table_and_series():
    K = strictly_proper(dynamic_controller(scale=0.5))
    run = simulate(Vehicle(), SPEED, duration=DURATION, seed=SEED, controller=K)
    rec = run.actuators
    rows = run.to_dict()["actuators"]
    assert all(tuple(r) == ACTUATOR_KEYS for r in rows)
    json.dumps(rows)  # JSON-ready
    text = run.table()
    assert "force rms [N]" in text
    assert "d_sec2" in text
    assert "F_x13p2" in text
    cols = run.series()
    np.testing.assert_array_equal(cols["F[F_x13p2]"], rec.force[:, 2])
    np.testing.assert_array_equal(cols["d_sec1"], rec.stroke[:, 0])
    assert rec.force.shape == (len(run.t), 3)
    assert rec.stroke.shape == (len(run.t), 2)
    # the mean power is the record's mean of F times the relative velocity
    assert rec.power_mean[0] == pytest.approx(np.mean(rec.force[:, 0] * rec.velocity[:, 0]))


def test_plot_has_an_actuator_panel(tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    from railss.plots.simulate import plot_actuators

    def refuse(*args, **kwargs):
        raise AssertionError(".plot() must not save the figure")

    monkeypatch.setattr(Figure, "savefig", refuse)
    run = simulate(Vehicle(), SPEED, duration=DURATION, seed=SEED, controller=skyhook(2e4))
    axes = run.plot()
    assert len(axes) == 4
    drawn = axes[3].get_lines()[0].get_ydata()
    # the first 10 s (10 000 samples) drawn in kN, every 2nd sample (5000 points a line)
    np.testing.assert_array_equal(drawn, 1e-3 * run.actuators.force[:10_000:2, 0])
    assert len(axes[3].get_lines()) == 2  # the forces; the strokes are on the twin axis
    plt.close("all")
    _, three = plt.subplots(3, 1)
    assert len(run.plot(ax=three)) == 3  # three Axes still take the three panels
    passive = simulate(Vehicle(), SPEED, duration=DURATION, seed=SEED)
    with pytest.raises(InputError, match="result"):
        plot_actuators(passive)
    plt.close("all")


# ------------------------------------------------------------ CLI
def _cli(capsys, *argv):
    code = main(["simulate", "--speed", "160", "--duration", "25", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_skyhook_text_and_json(capsys):
    code, out, err = _cli(capsys, "--skyhook", "2e4")
    assert code == 0
    assert err == ""
    assert "F_sec1" in out
    assert "d_sec1" in out
    code, out, _ = _cli(capsys, "--skyhook", "2e4", "--json")
    assert code == 0
    data = json.loads(out)
    acts = data["actuators"]
    assert [a["name"] for a in acts] == ["F_sec1", "F_sec2"]
    assert all(tuple(a) == ACTUATOR_KEYS for a in acts)
    run = simulate(Vehicle(), SPEED, duration=DURATION, seed=0, controller=skyhook(2e4))
    assert acts[1]["force_rms_N"] == run.actuators.force_rms[1]  # the run's record


def test_cli_controller_file(capsys, tmp_path):
    path = tmp_path / "k.json"
    path.write_text(
        json.dumps(
            {
                "A": [],
                "B": [],
                "C": [],
                "D": [[-1e4]],
                "inputs": ["v_x13p2"],
                "outputs": ["F_x13p2"],
            }
        ),
        "utf-8",
    )
    code, out, _ = _cli(capsys, "--controller", str(path), "--json")
    assert code == 0
    assert [a["name"] for a in json.loads(out)["actuators"]] == ["F_x13p2"]


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--skyhook", "abc"], "--skyhook = 'abc'"),
        (["--skyhook", "-1"], "must be a finite number C >= 0"),
        (["--controller", "/no/such/k.json"], "--controller = '/no/such/k.json'"),
        (["--controller", "FEED"], "--controller = 'feedthrough from the track rates'"),
    ],
)
def test_cli_bad_controller(capsys, tmp_path, argv, fragment):
    if argv[-1] == "FEED":  # acc_bogie1 straight to a force: the run's inputs are displacements
        path = tmp_path / "feed.json"
        path.write_text(
            json.dumps(
                {
                    "A": [],
                    "B": [],
                    "C": [],
                    "D": [[10.0]],
                    "inputs": ["acc_bogie1"],
                    "outputs": ["F_sec1"],
                }
            ),
            "utf-8",
        )
        argv = [argv[0], str(path)]
    code, out, err = _cli(capsys, *argv)
    assert code == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1
    assert fragment in err
