"""Tests of the closed loop on every track: covariance = integral, FRA, measured tracks, CLI."""

from __future__ import annotations

import json
from pathlib import Path

import control as ct
import numpy as np
import pytest
from test_closedloop import _evaluate, dynamic_controller, nmv_at, skyhook

import railss
from railss.active.closedloop import closed_loop
from railss.active.loopbatch import loop_covariance_batch, loop_fallback_speeds
from railss.active.loopcov import actuator_rows, loop_covariances
from railss.active.loopint import loop_integral, loop_integrals
from railss.cli.comfort import ACTUATOR_KEYS
from railss.cli.main import main
from railss.covariance.integral import covariance_integral
from railss.covariance.spectral import spectral_model
from railss.errors import InputError
from railss.ride.comfort_index import PHI_95, comfort
from railss.ride.measured_comfort import measured_comfort
from railss.standards.weighting import wab_response
from railss.timedomain.run import simulate
from railss.track.estimate import estimate_track
from railss.track.excitation import axle_offsets, estimated_spectrum
from railss.track.measured import read_track
from railss.track.spectra import OMEGA_C
from railss.track.standard import TRACK_SPECTRA, ore_b176
from railss.vehicle.params import Vehicle

# eq. (23) with corner wave numbers far from the paper's 0.8246 and 0.0206 rad/m
OTHER = ore_b176(2.0e-6, 1.3, 0.05, name="other")
TRACK_FILE = Path(__file__).parents[1] / "examples" / "measured_track.csv"


def decaying_controller() -> ct.StateSpace:
    """dynamic_controller without the direct acc_bogie1 term (its force then falls off fast).

    acc_bogie1 has η' feedthrough: a direct term makes the force spectrum fall
    as ω⁻² only, and the integral's tail above 5 kHz then limits it to ~1e-5.
    """
    K = dynamic_controller(scale=0.5)
    D = K.D.copy()
    D[:, 2] = 0.0
    return ct.ss(K.A, K.B, K.C, D, inputs=K.input_labels, outputs=K.output_labels)


def _rows(cl, kmh, aux):
    return np.array(
        [
            [r.force_rms_N, r.stroke_rms_m or 0.0, r.power_mean_W]
            for r in actuator_rows(cl, kmh, aux)
        ]
    )


# ------------------------------------------------------------ any eq. (23) spectrum
CASES = [
    ("skyhook", "flexible", (5.0, 120.0, 500.0)),
    ("skyhook", "rigid", (5.0, 300.0)),
    ("dynamic", "flexible", (30.0, 250.0, 500.0)),
    ("dynamic", "rigid", (60.0, 420.0)),
]


@pytest.mark.parametrize(("kind", "model", "speeds"), CASES)
def test_covariance_equals_integral_on_a_non_paper_spectrum(kind, model, speeds):
    # the exact covariance (one speed and batched) with OTHER's own shaping poles
    # -V Ω_c, -V Ω_r against the direct integral over OTHER's S(Ω): the loop solved at
    # each frequency from M, C, K, the sensor rows and K(iω), the delays exact
    v = Vehicle()
    K = skyhook(3e4) if kind == "skyhook" else decaying_controller()
    cl = closed_loop(v, model, K)
    xs = np.linspace(0, v.L, 7)
    V = np.array(speeds) / 3.6
    acc_b, aux_b = loop_covariance_batch(cl, V, OTHER)
    for i, kmh in enumerate(speeds):
        S, aux = loop_covariances(cl, V[i], OTHER)
        ref, ref_aux, err = loop_integrals(cl, V[i], OTHER)
        assert err < 1e-9, (kmh, err)
        ref_nmv = nmv_at(v, model, ref, xs)
        for acc in (S, acc_b[i]):
            assert np.max(np.abs(nmv_at(v, model, acc, xs) / ref_nmv - 1)) < 1e-8
        want = _rows(cl, kmh, ref_aux)
        for got in (_rows(cl, kmh, aux), _rows(cl, kmh, aux_b[i])):
            np.testing.assert_allclose(got, want, rtol=1e-8, atol=1e-8 * np.abs(want).max())
    # the paper's spectrum gives other numbers: OTHER's poles did enter
    paper = loop_covariances(cl, V[0], 1.080e-6)[0]
    assert abs(nmv_at(v, model, paper, xs)[3] / nmv_at(v, model, S, xs)[3] - 1) > 0.01


def test_fallback_speed_follows_the_tracks_own_pole():
    # at V = -λ/Ω_c of OTHER, OTHER's shaping pole sits on a real closed-loop pole λ:
    # the batch takes the joint-state form there (not at the paper's Ω_c), and it
    # still equals the direct integral
    v = Vehicle()
    cl = closed_loop(v, "flexible", decaying_controller())
    Oc = OTHER.parameters["Omega_c"]
    lam = cl.poles[(np.abs(cl.poles.imag) < 1e-9) & (-cl.poles.real * 3.6 / Oc > 20)]
    lam = lam[-lam.real * 3.6 / Oc < 500]
    V = -lam.real.max() / Oc
    assert loop_fallback_speeds(cl, [V], OTHER)[0]
    assert not loop_fallback_speeds(cl, [V])[0]  # the paper's Ω_c = 0.8246 is elsewhere
    acc, aux = loop_covariance_batch(cl, [V], OTHER)
    ref, ref_aux, _ = loop_integrals(cl, V, OTHER)
    xs = np.linspace(0, v.L, 7)
    nmv = nmv_at(v, "flexible", acc[0], xs) / nmv_at(v, "flexible", ref, xs)
    assert np.max(np.abs(nmv - 1)) < 1e-8
    np.testing.assert_allclose(_rows(cl, 1, aux[0]), _rows(cl, 1, ref_aux), rtol=1e-8)


def test_actuator_integral_equals_the_covariance_on_the_papers_track():
    # the new actuator integral (loop_aux_response: forces, d_sec, relative velocities
    # from the frequency-by-frequency solve) against the exact aux covariance of the
    # state-space closed loop, on the paper's track, with the carbody actuator too
    v = Vehicle()
    cl = closed_loop(v, "flexible", decaying_controller())
    for kmh in (40.0, 250.0):
        _, aux = loop_covariances(cl, kmh / 3.6, "poor")
        _, ref, _ = loop_integrals(cl, kmh / 3.6, "poor")
        d = np.sqrt(np.outer(np.diag(aux), np.diag(aux)))
        assert np.max(np.abs(aux - ref) / d) < 1e-8
    assert cl.actuators == ("F_sec1", "F_sec2", "F_x13p2")


# ------------------------------------------------------------ FRA: no stable factor
@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_fra_with_zero_gain_is_the_passive_integral(model):
    # K = 0: the closed loop's integral solves (K + iωC − ω²M) q = (R + iωP) η as the
    # passive integral does, over the same band: the same numbers
    v = Vehicle()
    cl = closed_loop(v, model, skyhook(0.0))
    sm = spectral_model(v, model)
    for kmh in (5.0, 100.0, 400.0):
        V = kmh / 3.6
        passive, _ = covariance_integral(sm, V, "fra-3")
        np.testing.assert_allclose(loop_integral(cl, V, "fra-3")[0], passive, rtol=1e-12)
        acc, aux, _ = loop_integrals(cl, V, "fra-3")
        d = np.sqrt(np.outer(np.diag(passive), np.diag(passive)))
        assert np.max(np.abs(acc - passive) / d) < 1e-12
        assert not np.any(aux[:2])  # no force
        assert not np.any(aux[:, :2])


def test_fra_against_a_quadrature_of_the_interconnected_loop():
    # independent route: python-control's interconnection of railss.plant and K, its
    # response C (iωI - A)⁻¹ B + D from (η_j, η_j'), the exact delays, and a composite
    # 10-point Gauss-Legendre quadrature of (1/π) |h|² S(ω/V)/V over the FRA band
    # V [Ω_min, Ω_max] (the band cut-off at Ω_min removes FRA's pole at Ω = 0); the full
    # 20-state controller, its direct acc_bogie1 term too (the band ends far below 5 kHz)
    v = Vehicle()
    K = dynamic_controller(scale=0.5)
    P = railss.plant(v, "flexible", at=["centre"], x=[3.7], actuators_x=[13.2])
    i_in = [P.output_labels.index(n) for n in K.input_labels]
    i_out = [P.input_labels.index(n) for n in K.output_labels]
    Sy, Su = np.eye(P.noutputs)[i_in], np.eye(P.ninputs)[i_out].T
    loop = ct.feedback(P, ct.ss(K.A, K.B @ Sy, Su @ K.C, Su @ K.D @ Sy), sign=1)
    spec, kmh = TRACK_SPECTRA["fra-3"], 100.0
    V = kmh / 3.6
    lo, hi = V * np.array(spec.band)
    x, w = np.polynomial.legendre.leggauss(10)
    edges = np.linspace(lo, hi, 4001)
    mid, half = (edges[1:] + edges[:-1]) / 2, (edges[1:] - edges[:-1]) / 2
    omega = (mid[:, None] + half[:, None] * x).ravel()
    weight = (half[:, None] * w).ravel() * spec.psd(omega / V) / V / np.pi
    G = _evaluate(loop.A, loop.B[:, :8], loop.C, loop.D[:, :8], omega)
    Y = G[:, :4] + 1j * omega * G[:, 4:]  # per axle, η' = iω η
    Kw = _evaluate(K.A, K.B, K.C, K.D, omega)
    F = np.einsum("oin,ijn->ojn", Kw, Y[i_in])  # the forces K·y
    rows = [P.output_labels.index(n) for n in ("acc_centre", "d_sec1", "d_sec2")]
    H = np.concatenate([F, Y[rows]])
    h = np.einsum("ojn,jn->on", H, np.exp(1j * omega[None, :] * (axle_offsets(v) / V)[:, None]))
    h[3] *= wab_response(1j * omega, "en12299")  # acc_centre, weighted
    ms = (np.abs(h) ** 2) @ weight
    res = comfort(v, kmh, at=["centre"], track="fra-3", controller=K)
    assert res.method == "integral"
    np.testing.assert_allclose(res.rows[0].N_MV, 6 * PHI_95 * np.sqrt(ms[3]), rtol=1e-8)
    forces = [r.force_rms_N for r in res.actuators]
    np.testing.assert_allclose(forces, np.sqrt(ms[:3]), rtol=1e-8)
    np.testing.assert_allclose([r.stroke_rms_m for r in res.actuators[:2]], np.sqrt(ms[4:]), 1e-8)
    power = np.real(h[:2] * np.conj(1j * omega * h[4:])) @ weight
    np.testing.assert_allclose([r.power_mean_W for r in res.actuators[:2]], power, rtol=1e-7)


def test_no_covariance_without_a_stable_factor():
    # FRA has no spectral factor: the covariance forms say so, naming track; the
    # time domain has no sampler for it, with or without a controller
    cl = closed_loop(Vehicle(), "flexible", skyhook(2e4))
    with pytest.raises(InputError, match="no stable rational spectral factor") as info:
        loop_covariances(cl, 250 / 3.6, "fra-3")
    assert info.value.name == "track"
    with pytest.raises(InputError, match="no exact stationary sampler") as info:
        simulate(Vehicle(), 200, duration=30.0, track="fra-3", controller=skyhook(2e4))
    assert info.value.name == "track"


# ------------------------------------------------------------ C = 0 is passive
@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_zero_skyhook_is_passive_on_every_track_kind(model):
    # the paper's track, another eq. (23), FRA, a measured Welch estimate: skyhook C = 0
    # gives the passive vehicle's N_MV, each by the method the track takes
    estimate = estimate_track(read_track(TRACK_FILE))
    tracks = ("poor", OTHER, "fra-3", estimated_spectrum(estimate))
    for track in tracks:
        kw = {"models": model, "x": np.linspace(0, 26.4, 5), "track": track}
        passive = comfort(Vehicle(), [20.0, 250.0], **kw)
        active = comfort(Vehicle(), [20.0, 250.0], controller=skyhook(0.0), **kw)
        assert active.method == passive.method
        p, a = ([r.N_MV for r in res.rows] for res in (passive, active))
        np.testing.assert_allclose(a, p, rtol=1e-12, atol=0)
        assert all(r.force_rms_N == 0 for r in active.actuators)
    passive = measured_comfort(estimate, speeds_kmh=120.0, models=model)
    active = measured_comfort(estimate, speeds_kmh=120.0, models=model, controller=skyhook(0.0))
    for p, a in zip(passive.records(), active.records(), strict=True):
        assert a["N_MV_estimate"] == pytest.approx(p["N_MV_estimate"], rel=1e-12)
        assert a["N_MV_fitted"] == pytest.approx(p["N_MV_fitted"], rel=1e-12)


def test_measured_comfort_with_a_controller_takes_both_routes():
    # the estimate by the closed-loop integral, the fit by the closed-loop covariance
    estimate = estimate_track(read_track(TRACK_FILE))
    res = measured_comfort(estimate, speeds_kmh=[200.0, 250.0], controller=skyhook(2e4))
    on_estimate = comfort(
        Vehicle(), [200.0, 250.0], track=estimated_spectrum(estimate), controller=skyhook(2e4)
    )
    on_fit = comfort(Vehicle(), [200.0, 250.0], track=estimate.fitted, controller=skyhook(2e4))
    assert [r["N_MV_estimate"] for r in res.records()] == [r.N_MV for r in on_estimate.rows]
    assert [r["N_MV_fitted"] for r in res.records()] == [r.N_MV for r in on_fit.rows]
    assert res.from_estimate.method == "integral"
    assert res.from_fit.method == "covariance"
    d = res.to_dict()
    assert [a["spectrum"] for a in d["actuators"]] == ["estimate"] * 4 + ["fitted"] * 4
    assert d["actuators"][4]["force_rms_N"] == on_fit.actuators[0].force_rms_N
    assert "actuators, fitted" in res.table()
    assert "actuators" not in measured_comfort(estimate, speeds_kmh=200.0).to_dict()


# ------------------------------------------------------------ CLI
def test_cli_fra_with_skyhook(capsys):
    argv = ["comfort", "--speed", "250", "--skyhook", "2e4", "--track", "fra-3"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "F_sec1" in out
    assert "stroke rms" in out
    assert main([*argv, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    ref = comfort(Vehicle(), 250.0, track="fra-3", controller=skyhook(2e4))
    assert [r["N_MV"] for r in data["results"]] == [r.N_MV for r in ref.rows]
    assert [tuple(a) for a in data["actuators"]] == [ACTUATOR_KEYS] * 2
    assert [a["force_rms_N"] for a in data["actuators"]] == [a.force_rms_N for a in ref.actuators]


def test_cli_track_file_with_skyhook(capsys):
    argv = ["comfort", "--speed", "250", "--skyhook", "2e4", "--track-file", str(TRACK_FILE)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "controller in the loop" in out
    assert "actuators, estimate" in out
    assert main([*argv, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data.pop("inputs")["track"] == {"file": str(TRACK_FILE)}
    ref = measured_comfort(read_track(TRACK_FILE), speeds_kmh=250.0, controller=skyhook(2e4))
    assert data == json.loads(json.dumps(ref.to_dict()))
    assert len(data["actuators"]) == 4


@pytest.mark.parametrize(
    ("extra", "fragment"),
    [
        (["--track", "fra-3", "--skyhook", "-1"], "--skyhook = '-1'"),
        (["--track-file", str(TRACK_FILE), "--skyhook", "abc"], "--skyhook = 'abc'"),
        (["--track-file", str(TRACK_FILE), "--controller", "missing.json"], "--controller = "),
        (["--track-file", str(TRACK_FILE), "--controller", "UNSTABLE"], "closed-loop pole"),
        (["--track", "fra-3", "--controller", "UNSTABLE"], "closed-loop pole"),
        (["--track", "fra-3", "--skyhook", "2e4", "--speed", "0.01"], "too low"),
    ],
)
def test_cli_bad_closed_loop_input_exit_2(capsys, tmp_path, extra, fragment):
    unstable = tmp_path / "unstable.json"  # positive velocity feedback: negative damping
    unstable.write_text(
        '{"A": [], "B": [], "C": [], "D": [[1e7]], "inputs": ["v_pivot1"], "outputs": ["F_sec1"]}'
    )
    extra = [str(unstable) if e == "UNSTABLE" else e for e in extra]
    assert main(["comfort", "--speed", "250", *extra]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert len(err.strip().splitlines()) == 1, err
    assert fragment in err
    if str(unstable) in extra:
        assert "--controller = " in err


def test_cli_skyhook_sweep_on_fra(capsys, tmp_path):
    # the sweep's N_MV (railss.studies.sweep) and its actuator columns on the sweep's own
    # track, each equal to comfort with the same skyhook on that track
    import csv

    out = tmp_path / "sweep.csv"
    argv = ["sweep", "--param", "skyhook", "--values", "0,5e4", "--speed", "250"]
    assert main([*argv, "--track", "fra-3", "--csv", str(out)]) == 0
    rows = list(csv.DictReader(out.read_text().splitlines()))
    ref = comfort(Vehicle(), 250.0, models="both", track="fra-3", controller=skyhook(5e4))
    last = [r for r in rows if float(r["skyhook"]) == 5e4]
    np.testing.assert_allclose([float(r["N_MV"]) for r in last], [r.N_MV for r in ref.rows], 1e-12)
    forces = {(r["model"], float(r["F_sec2_rms_N"])) for r in last}
    assert forces == {(a.model, a.force_rms_N) for a in ref.actuators if a.name == "F_sec2"}


# ------------------------------------------------------------ time domain
def test_simulation_in_closed_loop_on_a_non_paper_spectrum():
    # the closed loop's cascade over OTHER's exact random track: as the passive test of
    # tests/test_simulate.py, a 600-s record within 6 % (> 3 predicted sd) of eq. (29)
    # with OTHER's own shaping poles
    K = skyhook(2e4)
    run = simulate(Vehicle(), 200, duration=600.0, seed=2024, track=OTHER, controller=K)
    ref = comfort(Vehicle(), 200, track=OTHER, controller=K)
    np.testing.assert_allclose(run.N_MV_spectral, [r.N_MV for r in ref.rows], rtol=1e-12)
    err = run.N_MV_time / run.N_MV_spectral - 1
    assert np.all(np.abs(err) < 0.06), err
    assert np.all(run.cv_time < 0.02)
    paper = comfort(Vehicle(), 200, controller=K)
    assert run.N_MV_spectral[1] != pytest.approx(paper.rows[1].N_MV, rel=1e-2)
    assert OTHER.parameters["Omega_c"] != OMEGA_C


def test_simulation_in_closed_loop_on_a_measured_record():
    # a measured record drives the closed loop as it is; its spectral reference is
    # the closed-loop covariance with the record's fit
    track = read_track(TRACK_FILE)
    K = skyhook(2e4)
    run = simulate(Vehicle(), 100.0, duration=30.0, track=track, controller=K)
    fit = comfort(Vehicle(), 100.0, track=estimate_track(track).fitted, controller=K)
    np.testing.assert_array_equal(run.N_MV_spectral, [r.N_MV for r in fit.rows])
    assert run.track_file == str(TRACK_FILE)
