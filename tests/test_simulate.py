"""Tests of railss.timedomain.run: the time-domain run, N_MV from the record, results and CLI."""

from __future__ import annotations

import json
import math
import time

import matplotlib

matplotlib.use("Agg")

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest

from railss.cli.main import main
from railss.covariance.spectral import spectral_model
from railss.errors import InputError
from railss.model.eom import carbody_shape
from railss.ride.comfort_index import PHI_95, carbody_covariance, comfort
from railss.standards.weighting import wab_abcd
from railss.timedomain.run import (
    MAX_STEPS,
    RMS_WINDOW,
    n_mv_en12299,
    simulate,
    sliding_rms,
    vibration_dose,
    window_rms,
)
from railss.timedomain.scatter import predicted_scatter
from railss.track.spectra import OMEGA_C, OMEGA_R
from railss.vehicle.params import Vehicle

A_POOR = 1.080e-6  # paper, section 3.1
KAPPA = math.sqrt(A_POOR) * OMEGA_C / (OMEGA_C - OMEGA_R)


# ------------------------------------------------------------ EN 12299 helpers
def test_window_rms_and_en12299_percentile():
    # 100 windows of 5 s of a 2 Hz sine (10 periods each) with r.m.s. 0.01 i:
    # np.percentile(·, 95) interpolates at rank 0.95·99 = 94.05, i.e. 0.9505,
    # so N_MV = 6 · 0.9505 = 5.703 (definition of eq. 26).
    dt = 1e-3
    t = dt * np.arange(5000)
    a = np.concatenate([math.sqrt(2) * 0.01 * i * np.sin(2 * np.pi * 2 * t) for i in range(1, 101)])
    rms = window_rms(a, dt)
    np.testing.assert_allclose(rms, 0.01 * np.arange(1, 101), rtol=1e-12)
    assert n_mv_en12299(a, dt) == pytest.approx(6 * 0.9505, rel=1e-12)
    with pytest.raises(InputError, match="window"):
        window_rms(a[:4000], dt)


# ------------------------------------------------------------ agreement
@pytest.fixture(scope="module")
def run600():
    return simulate(Vehicle(), 200, model="flexible", duration=600.0, seed=2024)


def test_600s_at_200_within_6_percent_of_spectral(run600):
    # issue 6, section 5; N_MV_spectral is railss.comfort (eq. 29)
    ref = comfort(Vehicle(), 200, models="flexible")
    np.testing.assert_allclose(run600.N_MV_spectral, [r.N_MV for r in ref.rows], rtol=1e-12)
    err = run600.N_MV_time / run600.N_MV_spectral - 1
    assert np.all(np.abs(err) < 0.06), err
    # the predicted sd of a 585-s estimate is 1.2-1.7 %, so 6 % is more than 3 sd
    assert np.all(run600.cv_time < 0.02)
    assert run600.duration == pytest.approx(600.0 - run600.transient, abs=2e-3)
    np.testing.assert_allclose(run600.N_MV_time, 6 * PHI_95 * np.sqrt(np.mean(run600.a_w**2, 0)))


def test_same_seed_gives_the_same_number(run600):
    again = simulate(Vehicle(), 200, model="flexible", duration=600.0, seed=2024)
    np.testing.assert_array_equal(again.N_MV_time, run600.N_MV_time)
    np.testing.assert_array_equal(again.N_MV_en12299, run600.N_MV_en12299)


def test_en12299_index_below_gaussian_index(run600):
    # N_MV_en12299 ≈ 6 σ (1 + Φ⁻¹(0.95) c5), c5 the relative sd of a 5-s r.m.s.
    # (predicted_scatter); N_MV_time = 6 Φ⁻¹(0.95) σ (docs/simulation.rst).
    sm = spectral_model(Vehicle(), "flexible")
    phi = carbody_shape(Vehicle(), [p[1] for p in run600.points], 2)
    _, c5 = predicted_scatter(sm, phi, 200 / 3.6, A_POOR, 5.0)
    expected = (1 + PHI_95 * c5) / PHI_95
    ratio = run600.N_MV_en12299 / run600.N_MV_time
    np.testing.assert_allclose(ratio, expected, rtol=0.08)
    assert np.all(ratio < 0.8)


def test_mean_over_seeds_consistent_with_spectral():
    # 10 seeds × 60 s (45 s analysed): the mean of N_MV_time / N_MV_spectral is
    # within 3 standard errors of 1, the standard error taken from the seeds;
    # their scatter agrees with predicted_scatter within a factor of 2
    # (sample sd of 10 values: ±25 %; the prediction is an approximation).
    # The same for the dose ∫ a_wk⁴ dt against its expectation 3 T σ_wk⁴: the sd of
    # VDV / VDV_spectral lies between cv and 1.155 cv of the Wk r.m.s. (see
    # test_vdv_within_its_sampling_error), so within [cv / 2, 2.31 cv] here.
    ratios, doses, cv = [], [], None
    for seed in range(10):
        r = simulate(Vehicle(), 200, duration=60.0, seed=100 + seed)
        ratios.append(r.N_MV_time / r.N_MV_spectral)
        doses.append((r.VDV / r.VDV_spectral) ** 4)
        cv = r.cv_time
    ratios = np.array(ratios)
    se = ratios.std(axis=0, ddof=1) / math.sqrt(len(ratios))
    assert np.all(np.abs(ratios.mean(axis=0) - 1) < 3 * se), (ratios.mean(axis=0), se)
    sd = ratios.std(axis=0, ddof=1)
    assert np.all((sd > cv / 2) & (sd < 2 * cv)), (sd, cv)
    doses = np.array(doses)
    se = doses.std(axis=0, ddof=1) / math.sqrt(len(doses))
    assert np.all(np.abs(doses.mean(axis=0) - 1) < 3 * se), (doses.mean(axis=0), se)
    _, cv_k = predicted_scatter(
        spectral_model(Vehicle(), "flexible", "iso2631-1"),
        carbody_shape(Vehicle(), [p[1] for p in r.points], 2), 200 / 3.6, A_POOR, r.duration,
    )  # fmt: skip
    sd = (doses**0.25).std(axis=0, ddof=1)
    assert np.all((sd > cv_k / 2) & (sd < 2 * 1.155 * cv_k)), (sd, cv_k)


def test_vdv_within_its_sampling_error(run600):
    # Expected VDV (railss.standards.indices.vdv): E[∫ a⁴ dt] = 3 T σ⁴ for a Gaussian record, σ the
    # Wk r.m.s. of eq. (29) (here by hand from carbody_covariance).  Its sampling error:
    # for a standard bivariate normal Cov(x⁴, y⁴) = 72 ρ² + 24 ρ⁴ (Isserlis), so
    # Var(∫ a⁴ dt) ≈ T σ⁸ ∫ (72 ρ² + 24 ρ⁴) dτ, and with 0 <= ρ⁴ <= ρ² and
    # ∫ ρ² dτ = 2 T cv² (cv the relative sd of the T-second r.m.s., predicted_scatter)
    # the relative sd of the dose lies in [4 cv, 4.62 cv], that of VDV = dose^(1/4) in
    # [cv, 1.155 cv].  The bias of the fourth root is -(3/32) (4.62 cv)² < 0.1 %, the
    # first-order hold's below 1e-3 (docs/simulation.rst).
    v = Vehicle()
    phi = carbody_shape(v, [p[1] for p in run600.points], 2)
    S = carbody_covariance(v, 200, standard="iso2631-1")
    sigma = np.sqrt(np.einsum("pa,ab,pb->p", phi, S, phi))
    T = run600.duration
    np.testing.assert_allclose(run600.VDV_spectral, (3 * T) ** 0.25 * sigma, rtol=1e-12)
    np.testing.assert_allclose(run600.VDV, (np.sum(run600.a_wk**4, axis=0) * run600.dt) ** 0.25)
    sm = spectral_model(v, "flexible", "iso2631-1")
    _, cv = predicted_scatter(sm, phi, 200 / 3.6, A_POOR, T)
    assert np.all(cv < 0.02)  # so the check below has teeth: 4 sd < 9.3 %
    err = run600.VDV / run600.VDV_spectral - 1
    assert np.all(np.abs(err) < 4 * 1.155 * cv), (err, cv)


def test_wk_record_is_the_raw_record_through_wk(short_run):
    # independent route: the unweighted accelerations through Wk (python-control,
    # linear between samples) give a_wk once the filter's start has died out
    import control

    Wk = control.ss(*wab_abcd("iso2631-1"))
    keep = short_run.t - short_run.t[0] > 10.0
    for p in range(3):
        sim = control.forced_response(Wk, short_run.t, short_run.a[:, p]).outputs
        err = sim[keep] - short_run.a_wk[keep, p]
        assert np.sqrt(np.mean(err**2)) < 1e-2 * np.sqrt(np.mean(short_run.a_wk[:, p] ** 2))
    # and Wk is not Wa·Wb: the two records differ by more than that
    diff = short_run.a_wk - short_run.a_w
    assert np.all(np.sqrt(np.mean(diff**2, axis=0)) > 0.05 * short_run.a_rms)


def test_sliding_rms_and_dose_of_known_signals():
    # a sine of amplitude b has r.m.s. b/sqrt(2) over whole periods, and ∫ sin⁴ = 3T/8
    dt, b = 1e-3, 0.3
    t = dt * np.arange(20000)
    a = b * np.sin(2 * np.pi * 2.0 * t)  # 2 Hz: 10 periods in each 5-s window
    cc = sliding_rms(a, dt)
    assert cc.shape == (20000 - 5000 + 1,)
    np.testing.assert_allclose(cc, b / math.sqrt(2), rtol=1e-9)
    assert vibration_dose(a, dt) == pytest.approx((3 * 20.0 / 8) ** 0.25 * b, rel=1e-9)
    step = (np.arange(20000) >= 10000).astype(float)  # value k covers samples k..k+4999
    cc = sliding_rms(step, dt)
    assert cc[5000] == 0.0
    assert cc[5001] == pytest.approx(math.sqrt(1 / 5000), rel=1e-12)
    assert cc[-1] == 1.0
    with pytest.raises(InputError, match="window"):
        sliding_rms(a[:4000], dt)


def test_rigid_model_runs_and_agrees():
    r = simulate(Vehicle(), 250, model="rigid", duration=120.0, seed=1, at=["front", "rear"])
    assert r.labels == ["front", "rear"]
    # paper Table-1 values at 250 km/h (railss.comfort): rigid front 1.5666, rear 1.8834
    np.testing.assert_allclose(r.N_MV_spectral, [1.5666, 1.8834], atol=1e-4)
    assert np.all(np.abs(r.N_MV_time / r.N_MV_spectral - 1) < 4 * r.cv_time)


# ------------------------------------------------------------ errors
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"duration": 0.0}, "duration"),
        ({"duration": -5.0}, "duration"),
        ({"duration": float("nan")}, "duration"),
        ({"duration": "600"}, "duration"),
        ({"duration": 18.0}, "duration"),  # 15 s transient + 5 s window do not fit
        ({"seed": -1}, "seed"),
        ({"seed": 1.5}, "seed"),
        ({"seed": True}, "seed"),
        ({"sample_rate": 100.0}, "sample_rate"),
        ({"speed_kmh": 0.0}, "speed"),
        ({"model": "elastic"}, "model"),
        ({"x": [30.0]}, "x"),
        ({"track": -1.0}, "track_A"),
    ],
)
def test_bad_input(kwargs, name):
    kw = {"duration": 30.0, **kwargs}
    with pytest.raises(InputError) as info:
        simulate(Vehicle(), **kw)
    assert info.value.name == name
    assert isinstance(info.value, ValueError)


def test_no_points_is_an_error():
    # an empty list of points would give an empty result; railss.model.eom.carbody_points
    # or simulate() itself must refuse it
    with pytest.raises(InputError):
        simulate(Vehicle(), 200, duration=30.0, at=[])


# ------------------------------------------------------------ result objects
@pytest.fixture(scope="module")
def short_run():
    return simulate(Vehicle(), 200, duration=30.0, seed=9)


def test_result_table_and_dict(short_run):
    text = short_run.table()
    for word in ("front", "centre", "rear", "N_MV_time", "N_MV_en12299", "N_MV_spectral"):
        assert word in text
    d = short_run.to_dict()
    assert list(d) == ["results"]
    assert [list(r) for r in d["results"]] == [
        ["point", "x_m", "N_MV_time", "N_MV_en12299", "N_MV_spectral", "VDV", "VDV_spectral",
         "Cc_z_p50", "Cc_z_p95", "Cc_z_max"]
    ] * 3  # fmt: skip
    for word in ("VDV", "Cc_z p50"):
        assert word in text
    # EN 12299 gives typical values of Cc, not class limits: none is reported
    assert "Cc_z_ge" not in json.dumps(d)
    assert "time at Cc_z" not in text
    assert d["results"][0]["x_m"] == pytest.approx(3.7)
    json.dumps(short_run.to_dict(details=True))
    assert short_run.to_dict(details=True)["simulation"]["seed"] == 9


def test_result_plot_draws_and_returns(short_run, tmp_path, monkeypatch):
    # .plot() draws and returns; it writes no file (the CLI saves the figure)
    from matplotlib.figure import Figure

    def refuse(*args, **kwargs):
        raise AssertionError(".plot() must not save the figure")

    monkeypatch.setattr(Figure, "savefig", refuse)
    monkeypatch.chdir(tmp_path)
    axes = short_run.plot()
    assert len(axes) == 3
    assert len(axes[1].get_lines()) == 3  # one weighted acceleration per point
    plt.close(axes[0].figure)
    _, ax = plt.subplots()
    assert short_run.plot(ax=ax) is ax
    assert short_run.profile.plot() is not None
    plt.close("all")
    assert "eta" in short_run.profile.table(step=5000)
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(TypeError):
        short_run.plot(path=tmp_path / "run.png")


def test_result_to_pandas(short_run):
    # one row per point, the same numbers as to_dict(details=True)
    df = short_run.to_pandas()
    rows = short_run.to_dict(details=True)["results"]
    assert list(df.columns) == list(rows[0])
    assert df["point"].tolist() == ["front", "centre", "rear"]
    np.testing.assert_array_equal(df["N_MV_time"], short_run.N_MV_time)
    np.testing.assert_array_equal(df["a_w_rms"], short_run.a_rms)
    prof = short_run.profile.to_pandas()
    assert list(prof.columns) == ["x_m", "eta_m"]
    np.testing.assert_array_equal(prof["eta_m"], short_run.profile.eta_m)
    assert len(prof) == len(short_run.profile)


def test_time_response_is_the_record(short_run):
    import control

    tr = short_run.to_time_response()
    assert isinstance(tr, control.TimeResponseData)
    np.testing.assert_array_equal(tr.time, short_run.t)
    assert tr.output_labels == [f"a[{p}]" for p in short_run.labels] + [
        f"a_w[{p}]" for p in short_run.labels
    ]
    assert tr.input_labels == ["eta[1]", "eta[2]", "eta[3]", "eta[4]"]
    np.testing.assert_array_equal(tr.outputs[3:], short_run.a_w.T)
    np.testing.assert_array_equal(tr.inputs[0], short_run.profile.eta_m)  # axle 1 leads
    assert tr.inputs.shape == (4, len(short_run.t))
    # Independent route: the unweighted outputs through Wa·Wb by python-control
    # (forced_response, linear between samples) give the weighted outputs once the
    # filter's own start (slowest decay 1.77 1/s) has died out, to the hold error.
    Wab = control.ss(*wab_abcd())
    keep = short_run.t - short_run.t[0] > 10.0
    for p in range(3):
        sim_w = control.forced_response(Wab, tr.time, tr.outputs[p]).outputs
        err = sim_w[keep] - short_run.a_w[keep, p]
        assert np.sqrt(np.mean(err**2)) < 1e-2 * short_run.a_rms[p]


# ------------------------------------------------------------ CLI
def _cli(capsys, *argv):
    code = main(["simulate", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_json(capsys, tmp_path):
    plot = tmp_path / "sim.png"
    code, out, err = _cli(
        capsys, "--speed", "200", "--duration", "25", "--seed", "4", "--json", "--plot", str(plot)
    )
    assert code == 0, err
    payload = json.loads(out)
    assert list(payload) == ["inputs", "results"]
    assert [r["point"] for r in payload["results"]] == ["front", "centre", "rear"]
    run = simulate(Vehicle(), 200, duration=25.0, seed=4)
    assert _without_added(payload, run) == run.to_dict()
    assert plot.stat().st_size > 1000


def test_cli_table_rigid_x(capsys):
    argv = ["--speed", "150", "--duration", "25", "--model", "rigid", "--x", "5"]
    code, out, _ = _cli(capsys, *argv)
    assert code == 0
    assert "x=5" in out
    assert "rigid" in out


@pytest.mark.parametrize(
    "argv",
    [
        ["--speed", "200", "--duration", "0"],
        ["--speed", "200", "--duration", "12"],
        ["--speed", "200", "--duration", "abc"],
        ["--speed", "200", "--seed", "-1"],
        ["--speed", "200", "--seed", "2.5"],
        ["--speed", "0"],
        ["--speed", "200", "--model", "elastic"],
        ["--speed", "200", "--duration", "25", "--x", "99"],
        ["--speed", "200", "--duration", "25", "--plot", "/nonexistent-dir/x.png"],
    ],
)
def test_cli_bad_input(capsys, argv):
    code, out, err = _cli(capsys, *argv)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1
    assert err.startswith("railss: error:")


def test_very_low_speed_runs_quickly_with_bounded_scatter():
    # At 0.1 km/h the delays are 2.6 min and the track's correlation time
    # 1/(V Ω_r) = 29 min; a frequency grid resolving the delay ripple took 26 s and
    # 4.5 GB here.  For any T the relative sd of a mean square is at most sqrt(2)
    # (Var(ms) <= E[y⁴] − σ⁴ = 2σ⁴, Gaussian), so that of the r.m.s. at most 1/sqrt(2).
    t0 = time.perf_counter()
    r = simulate(Vehicle(), 0.1, duration=21.0, seed=1)
    assert time.perf_counter() - t0 < 5.0
    assert np.all(np.isfinite(r.N_MV_time))
    assert np.all(r.N_MV_time > 0)
    assert np.all((r.cv_time > 0) & (r.cv_time <= 1 / math.sqrt(2)))
    t0 = time.perf_counter()
    sm = spectral_model(Vehicle(), "flexible")
    _, cv = predicted_scatter(sm, carbody_shape(Vehicle(), [13.2], 2), 1e-3 / 3.6, A_POOR, 6.0)
    assert time.perf_counter() - t0 < 1.0
    assert 0 < cv[0] <= 1 / math.sqrt(2)


# ------------------------------------------------------------ run size
@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"duration": 1e12}, "duration"),
        ({"duration": MAX_STEPS / 1000.0 + 1.0}, "duration"),
        ({"sample_rate": 1e9}, "sample_rate"),
    ],
)
def test_run_size_is_capped(kwargs, name):
    # MAX_STEPS = 1e7 time steps (about 0.5 kB each at the peak): rejected before any work
    t0 = time.perf_counter()
    with pytest.raises(InputError) as info:
        simulate(Vehicle(), 200, **{"duration": 30.0, **kwargs})
    assert time.perf_counter() - t0 < 1.0
    assert info.value.name == name
    assert "1e+07 steps" in info.value.rule


# ------------------------------------------------------------ figures
def test_running_rms_panel_draws_whole_windows(short_run):
    # each 5-s value spans its window: from the first analysed sample to n windows later
    _, ax = plt.subplots()
    short_run.plot(ax=ax)
    line = ax.get_lines()[0]
    x, y = line.get_xdata(), line.get_ydata()
    n = short_run.rms_5s.shape[0]
    window = round(RMS_WINDOW / short_run.dt) * short_run.dt
    assert x[0] == pytest.approx(short_run.t[0])
    assert x[-1] == pytest.approx(short_run.t[0] + n * window)
    assert line.get_drawstyle() == "steps-post"
    np.testing.assert_array_equal(y[:n], short_run.rms_5s[:, 0])
    plt.close("all")


def test_failed_save_leaves_the_previous_file(capsys, tmp_path, monkeypatch):
    # the CLI writes the figure through railss.io.figure.save_figure: whole or not at all
    from matplotlib.figure import Figure

    path = tmp_path / "run.png"
    path.write_bytes(b"previous figure")

    def broken(self, fname, **kwargs):
        assert kwargs["format"] == "png"  # the format is given, not guessed
        Path(fname).write_bytes(b"\x89PNG half a figure")
        raise OSError("disk full")

    argv = ("--speed", "200", "--duration", "21", "--plot", str(path))
    monkeypatch.setattr(Figure, "savefig", broken)
    code, out, err = _cli(capsys, *argv)
    assert (code, out, err.count("\n")) == (2, "", 1)
    assert err.startswith("railss: error: --plot")
    assert "disk full" in err
    assert path.read_bytes() == b"previous figure"
    assert [p.name for p in tmp_path.iterdir()] == ["run.png"]  # no temporary file left
    monkeypatch.undo()
    code, _, err = _cli(capsys, *argv)
    assert code == 0, err
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["run.png"]


# ------------------------------------------------------------ CLI checks before the run
@pytest.fixture
def no_run(monkeypatch):
    import railss.cli.simulate as cli_sim

    def refuse(*args, **kwargs):
        raise AssertionError("the simulation must not run")

    monkeypatch.setattr(cli_sim, "simulate", refuse)


@pytest.mark.parametrize("name", ["run.xyz", "run", "missing/run.png", "."])
def test_cli_plot_path_checked_before_the_run(capsys, tmp_path, no_run, name):
    code, out, err = _cli(capsys, "--speed", "200", "--plot", str(tmp_path / name))
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1
    assert err.startswith("railss: error: --plot")


def test_cli_unwritable_plot_directory(capsys, tmp_path, no_run, monkeypatch):
    # (running as root, a read-only directory stays writable, so os.access is stubbed)
    import railss.io.output as output

    monkeypatch.setattr(output.os, "access", lambda *a, **k: False)
    code, out, err = _cli(capsys, "--speed", "200", "--plot", str(tmp_path / "run.png"))
    assert (code, out, err.count("\n")) == (2, "", 1)
    assert "not writable" in err


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["--at", ""], "--at"),
        (["--track-A", "-1"], "--track-A"),
        (["--track-A", "abc"], "--track-A"),
    ],
)
def test_cli_rejects_before_the_run(capsys, no_run, argv, option):
    code, out, err = _cli(capsys, "--speed", "200", *argv)
    assert (code, out, err.count("\n")) == (2, "", 1)
    assert option in err


@pytest.mark.parametrize(
    ("argv", "option"),
    [(["--duration", "1e12"], "--duration"), (["--sample-rate", "1e9"], "--sample-rate")],
)
def test_cli_run_size(capsys, argv, option):
    # checked in simulate() before any work (MAX_STEPS), reported with the option's name
    t0 = time.perf_counter()
    code, out, err = _cli(capsys, "--speed", "200", *argv)
    assert time.perf_counter() - t0 < 1.0
    assert (code, out, err.count("\n")) == (2, "", 1)
    assert err.startswith(f"railss: error: {option} = ")
    assert "1e+07 steps" in err


def test_cli_track_A(capsys):
    code, out, err = _cli(
        capsys, "--speed", "200", "--duration", "21", "--track-A", "3e-7", "--json"
    )
    assert code == 0, err
    # the same run through the API with A = 3e-7 rad·m (eq. 23)
    run = simulate(Vehicle(), 200, duration=21.0, track=3e-7)
    payload = json.loads(out)
    assert payload["inputs"]["track"] == 3e-7
    assert _without_added(payload, run) == run.to_dict()


def _without_added(payload: dict, run) -> dict:
    """The CLI document less its provenance and the rows' a_w_rms and critical, checked."""
    payload = dict(payload)
    assert payload.pop("inputs")["method"] == "time domain"
    worst = int(np.argmax(run.N_MV_time))
    rows = []
    for i, row in enumerate(payload["results"]):
        row = dict(row)
        assert row.pop("a_w_rms") == float(run.a_rms[i])
        assert row.pop("critical") is (i == worst)
        rows.append(row)
    return {**payload, "results": rows}


# ------------------------------------------------------------ --save
def _cc_by_convolution(a_w, dt):
    """Sliding 5-s r.m.s. by a direct convolution (not the cumulative sums of sliding_rms)."""
    n = round(RMS_WINDOW / dt)
    kernel = np.ones(n) / n
    return np.sqrt(np.column_stack([np.convolve(a**2, kernel, "valid") for a in a_w.T]))


def test_save_npz_and_csv_round_trip(capsys, tmp_path):
    argv = ("--speed", "200", "--duration", "26", "--seed", "3", "--json")
    code, out, err = _cli(capsys, *argv, "--save", str(tmp_path / "run.npz"))
    assert code == 0, err
    rows = json.loads(out)["results"]
    code, _, err = _cli(capsys, *argv, "--save", str(tmp_path / "run.csv"))
    assert code == 0, err
    run = simulate(Vehicle(), 200, duration=26.0, seed=3)
    series = run.series()
    z = np.load(tmp_path / "run.npz")
    for name, col in series.items():
        np.testing.assert_array_equal(z[name], col)  # npz: exact
    assert z["points"].tolist() == ["front", "centre", "rear"]
    assert float(z["dt_s"]) == run.dt
    with open(tmp_path / "run.csv", encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
    assert [h.rpartition(" [")[0] for h in header] == list(series)  # each with its unit
    assert header[:5] == ["t [s]", "eta[1] [m]", "eta[2] [m]", "eta[3] [m]", "eta[4] [m]"]
    assert header[5:8] == ["a[front] [m/s^2]", "a[centre] [m/s^2]", "a[rear] [m/s^2]"]
    data = np.loadtxt(tmp_path / "run.csv", delimiter=",", skiprows=1)
    assert data.shape == (len(run.t), 14)
    for i, col in enumerate(series.values()):
        np.testing.assert_allclose(data[:, i], col, rtol=1e-9, atol=1e-9 * np.abs(col).max())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.csv", "run.npz"]

    # Cc_z and VDV recomputed from the saved series alone, by other routes
    dt = float(z["t"][1] - z["t"][0])
    a_w = np.column_stack([z[f"a_w[{p}]"] for p in ("front", "centre", "rear")])
    a_wk = np.column_stack([z[f"a_wk[{p}]"] for p in ("front", "centre", "rear")])
    cc = _cc_by_convolution(a_w, dt)
    for i, row in enumerate(rows):
        c = cc[:, i]
        assert row["Cc_z_p50"] == pytest.approx(np.median(c), rel=1e-9)
        assert row["Cc_z_p95"] == pytest.approx(np.quantile(c, 0.95), rel=1e-9)
        assert row["Cc_z_max"] == pytest.approx(c.max(), rel=1e-9)
        dose = np.trapezoid(a_wk[:, i] ** 4, dx=dt)  # trapezoid against the rectangle sum
        assert row["VDV"] == pytest.approx(dose**0.25, rel=1e-3)
    # Cc_z sits around the record's r.m.s.: its median within 10 % of it
    np.testing.assert_allclose([r["Cc_z_p50"] for r in rows], run.a_rms, rtol=0.1)


@pytest.mark.parametrize("name", ["run.txt", "run", "missing/run.csv", "."])
def test_cli_save_path_checked_before_the_run(capsys, tmp_path, no_run, name):
    code, out, err = _cli(capsys, "--speed", "200", "--save", str(tmp_path / name))
    assert (code, out, err.count("\n")) == (2, "", 1)
    assert err.startswith("railss: error: --save")


def test_cli_save_unwritable_directory(capsys, tmp_path, no_run, monkeypatch):
    import railss.io.output

    monkeypatch.setattr(railss.io.output.os, "access", lambda *a, **k: False)
    code, out, err = _cli(capsys, "--speed", "200", "--save", str(tmp_path / "run.npz"))
    assert (code, out, err.count("\n")) == (2, "", 1)
    assert err.startswith("railss: error: --save")
    assert "not writable" in err


def test_cli_failed_save_leaves_the_previous_file(capsys, tmp_path, monkeypatch):
    path = tmp_path / "run.npz"
    path.write_bytes(b"previous series")

    def broken(fh, **arrays):
        fh.write(b"half an archive")
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez", broken)
    code, out, err = _cli(capsys, "--speed", "200", "--duration", "21", "--save", str(path))
    assert (code, out, err.count("\n")) == (2, "", 1)
    assert err.startswith("railss: error: --save")
    assert "disk full" in err
    assert path.read_bytes() == b"previous series"
    assert [p.name for p in tmp_path.iterdir()] == ["run.npz"]
