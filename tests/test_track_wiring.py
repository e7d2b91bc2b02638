"""Tests of the tracks wired into the numerics: named spectra, fitted spectra, measured tracks.

railss.track.excitation (shaping factor, temporal density, the estimate as a
spectrum), the covariance route for any eq. (23) spectrum, the integral
route for the FRA spectra and a Welch estimate, the sampler for any eq. (23)
spectrum, a measured profile under the axles, and the CLI's --track NAME and
--track-file.
"""

from __future__ import annotations

import json
import math
import pickle

import numpy as np
import pytest

from railss.cli.main import main
from railss.covariance.batched import covariance_batch, fallback_speeds
from railss.covariance.integral import covariance_integral
from railss.covariance.spectral import (
    _GAP,
    _min_gap,
    covariance_lyapunov,
    covariance_residue,
    spectral_model,
)
from railss.errors import InputError
from railss.model.eom import carbody_shape
from railss.ride.comfort_index import comfort
from railss.ride.comfort_profile import comfort_profile
from railss.ride.measured_comfort import measured_comfort
from railss.studies.sweep import sweep
from railss.timedomain.run import simulate
from railss.timedomain.scatter import predicted_scatter
from railss.track.estimate import estimate_track
from railss.track.excitation import (
    estimated_spectrum,
    shaping_factor,
    shaping_matrices,
    temporal_density,
)
from railss.track.measured import MeasuredTrack
from railss.track.sampled import measured_axle_inputs, random_profile, sample_profile
from railss.track.spectra import shaping_abcd, temporal_psd
from railss.track.standard import TRACK_SPECTRA, ore_b176, track_spectrum
from railss.vehicle.params import Vehicle

A_POOR = 1.080e-6  # paper, section 3.1
# an eq. (23) spectrum with corners far from the paper's (a fitted track could be so)
OTHER = ore_b176(2.5e-6, 1.9, 0.045, name="other")


def _write(path, x, eta):
    lines = ["distance [m], irregularity [m]"]
    lines += [f"{a:.3f},{b:.12e}" for a, b in zip(x, eta, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return path


# ------------------------------------------------------------------ the paper's tracks
@pytest.mark.parametrize(
    "spelling", ["poor", "german-high", A_POOR, TRACK_SPECTRA["german-high"], ore_b176(A_POOR)]
)
def test_every_spelling_of_the_poor_track_gives_the_same_bits(spelling):
    # the same A, Ω_c, Ω_r reach the same arithmetic: identical floats, not merely close
    ref = comfort(Vehicle(), [10.0, 120.0, 250.0, 600.0], models="both")
    got = comfort(Vehicle(), [10.0, 120.0, 250.0, 600.0], models="both", track=spelling)
    assert [r.N_MV for r in got.rows] == [r.N_MV for r in ref.rows]
    assert got.track_A == A_POOR
    prof = comfort_profile(Vehicle(), 200.0, track=spelling)
    assert prof.N_max == comfort_profile(Vehicle(), 200.0).N_max


def test_shaping_factor_is_that_of_eq_25():
    # shaping_factor: g² = (A Ω_c²) V³, poles -V Ω_c, -V Ω_r; the track layer's
    # shaping_abcd (eq. 25) is the independent statement of the same filter
    for track in ("poor", "good", 3e-7):
        V = 200 / 3.6
        Am, B = shaping_matrices(track, V)
        Ar, Br, _, _ = shaping_abcd(V, track)
        np.testing.assert_array_equal(Am, Ar)
        np.testing.assert_array_equal(B, Br)
    c, Oc, Or = shaping_factor(OTHER)
    assert (c, Oc, Or) == (2.5e-6 * 1.9**2, 1.9, 0.045)
    with pytest.raises(InputError, match="no stable rational spectral factor"):
        shaping_factor("fra-3")


def test_temporal_density_is_S_over_V():
    # eq. (24): G(ω) = S(ω/V)/V; for eq. (23) the track layer's temporal_psd
    w = np.geomspace(1e-2, 1e3, 50)
    V = 150 / 3.6
    np.testing.assert_array_equal(temporal_density("poor", w, V), temporal_psd(w, V, A_POOR))
    np.testing.assert_allclose(temporal_density(OTHER, w, V), OTHER.psd(w / V) / V, rtol=1e-13)
    fra = TRACK_SPECTRA["fra-2"]
    G = temporal_density(fra, w, V)
    lo, hi = V * np.array(fra.band)
    inside = (w >= lo) & (w <= hi)
    np.testing.assert_allclose(G[inside], fra.psd(w[inside] / V) / V, rtol=1e-13)
    assert np.all(G[~inside] == 0)
    assert np.any(~inside)


# ------------------------------------------------------------------ covariance, any eq. (23)
@pytest.mark.parametrize("kmh", [20.0, 160.0, 400.0])
def test_covariance_exact_for_another_eq23_spectrum(kmh):
    # three routes with OTHER's poles × V: residue (batched and one speed),
    # Lyapunov, and the direct frequency integral of S(ω/V)/V (the reference)
    sm = spectral_model(Vehicle(), "flexible")
    V = kmh / 3.6
    batch = covariance_batch(sm, [V], OTHER)[0]
    one = covariance_residue(sm, V, OTHER)
    lyap = covariance_lyapunov(sm, V, OTHER)
    ref, err = covariance_integral(sm, V, OTHER)
    d = np.sqrt(np.diag(ref))
    scale = np.outer(d, d)
    assert err < 1e-9
    assert np.max(np.abs(batch - ref) / scale) < 1e-8
    assert np.max(np.abs(one - batch) / scale) < 1e-12
    assert np.max(np.abs(lyap - ref) / scale) < 1e-8
    # and it is not the poor track's answer
    assert not np.allclose(batch, covariance_batch(sm, [V], "poor")[0], rtol=0.1)


def test_fallback_rule_uses_the_spectrum_poles():
    # Vehicle(c_xc=2e5) has real poles that -V Ω cross; the batched fallback must
    # follow the one-speed rule _min_gap(-V (Ω_c, Ω_r), poles) < gap for OTHER's Ω
    sm = spectral_model(Vehicle(c_xc=2e5), "flexible")
    poles = sm.weighted_poles[0]
    real = -poles[poles.imag == 0].real
    centres = np.concatenate([real / 1.9, real / 0.045])
    centres = centres[(centres > 0.2) & (centres < 160)][:2]
    assert len(centres) == 2
    V = np.concatenate([c * (1 + np.linspace(-3e-3, 3e-3, 301)) for c in centres])
    rule = np.array([_min_gap(np.array([-v * 1.9, -v * 0.045]), poles) < _GAP for v in V])
    slow = fallback_speeds(sm, V, OTHER)
    assert rule.sum() > 50
    assert np.sum(rule != slow) <= 2
    # the paper's corners put the crossings elsewhere
    assert np.sum(fallback_speeds(sm, V, "poor") != slow) > 50
    # through the crossings, batched (with its fallback) = one speed at a time
    Vs = V[::60]
    batch = covariance_batch(sm, Vs, OTHER)
    for v, S in zip(Vs, batch, strict=True):
        one = covariance_residue(sm, v, OTHER)
        d = np.sqrt(np.diag(one))
        assert np.max(np.abs(S - one) / np.outer(d, d)) < 1e-10


def test_coinciding_corners_take_lyapunov():
    # Ω_c = Ω_r: the residues of the shaping filter divide by Ω_c - Ω_r; every
    # speed falls back, and the result is the direct integral's
    twin = ore_b176(1e-6, 0.5, 0.5 * (1 + 1e-5), name="twin")
    sm = spectral_model(Vehicle(), "rigid")
    assert fallback_speeds(sm, [30.0, 60.0], twin).all()
    S = covariance_batch(sm, [60.0], twin)[0]
    ref, _ = covariance_integral(sm, 60.0, twin)
    np.testing.assert_allclose(S, ref, rtol=1e-8)


# ------------------------------------------------------------------ FRA: the integral
def _quadrature(sm, phi, V, spec):
    """(1/π) ∫ G |Wab H e^{iωτ}|² dω over the band by the residue-form G (another route)."""
    from railss.track.excitation import axle_offsets

    lo, hi = V * np.array(spec.band)
    w = np.geomspace(lo, hi, 400_001)
    tau = axle_offsets(sm.vehicle) / V
    h = np.einsum("njc,nj,pc->np", sm.G(1j * w), np.exp(1j * w[:, None] * tau[None, :]), phi)
    f = spec.psd(w / V)[:, None] / V * np.abs(h) ** 2
    return np.trapezoid(f, w, axis=0) / np.pi


def test_fra_takes_the_integral_method():
    # the FRA spectra have a pole at Ω = 0: comfort switches to the integral over
    # their band and says so; checked by a dense quadrature on the residue-form G
    r = comfort(Vehicle(), 250.0, track="fra-4")
    assert r.method == "integral"
    assert math.isnan(r.track_A)
    same = comfort(Vehicle(), 250.0, track="fra-4", method="integral")
    assert [x.N_MV for x in r.rows] == [x.N_MV for x in same.rows]
    sm = spectral_model(Vehicle(), "flexible")
    phi = carbody_shape(Vehicle(), [row.x_m for row in r.rows], 2)
    var = _quadrature(sm, phi, 250 / 3.6, TRACK_SPECTRA["fra-4"])
    np.testing.assert_allclose([row.a_w_rms for row in r.rows], np.sqrt(var), rtol=1e-5)
    # class 6 is the best track, class 1 the worst
    n = [comfort(Vehicle(), 250.0, track=f"fra-{k}", at=["centre"]).rows[0].N_MV for k in (1, 6)]
    assert n[0] > n[1]


def test_sweep_takes_a_named_track():
    # sweep with a registry name = comfort with it, case by case
    res = sweep({"EI": [3.2e9]}, speeds_kmh=[200.0], models="flexible", track="fra-5", n_profile=0)
    ref = comfort(Vehicle(), 200.0, track="fra-5")
    assert [r.N_MV for r in res.rows] == [r.N_MV for r in ref.rows]
    poor = sweep({"EI": [3.2e9]}, speeds_kmh=[200.0], models="flexible", n_profile=0)
    by_A = sweep({"EI": [3.2e9]}, speeds_kmh=[200.0], models="flexible", track=A_POOR, n_profile=0)
    assert [r.N_MV for r in poor.rows] == [r.N_MV for r in by_A.rows]


def test_spectra_cross_to_worker_processes():
    for spec in (TRACK_SPECTRA["fra-1"], OTHER, track_spectrum(2e-6)):
        back = pickle.loads(pickle.dumps(spec))
        assert back.to_dict() == spec.to_dict()
        np.testing.assert_array_equal(back.psd([0.1, 1.0]), spec.psd([0.1, 1.0]))
    # comfort on an engine of worker processes gives the serial rows, bit for bit
    from concurrent.futures import ProcessPoolExecutor

    from railss.engine import Engine

    with ProcessPoolExecutor(2) as pool:
        engine = Engine(executor=pool, chunk_size=1)
        for track in ("fra-4", OTHER):
            a = comfort(Vehicle(), [100.0, 200.0], track=track, engine=engine)
            b = comfort(Vehicle(), [100.0, 200.0], track=track)
            assert [r.N_MV for r in a.rows] == [r.N_MV for r in b.rows]
            assert a.method == b.method


# ------------------------------------------------------------------ sampling
def test_sampler_takes_any_eq23_spectrum():
    # the same numbers for every spelling of the poor track; for OTHER the
    # sample variance of 400 km (many correlation lengths 1/Ω_r = 22 m) is within
    # 4 standard errors of its variance A Ω_c / (2 Ω_r (Ω_r + Ω_c)) (eq. 25)
    x = np.linspace(0.0, 500.0, 1001)
    a = sample_profile(x, track=A_POOR, rng=np.random.default_rng(5))
    b = sample_profile(x, track="german-high", rng=np.random.default_rng(5))
    np.testing.assert_array_equal(a, b)
    prof = random_profile(400_000.0, 0.5, track=OTHER, seed=3)
    assert prof.track_A == 2.5e-6
    n_eff = 400_000.0 * 0.045 / 2  # independent stretches of about 2/Ω_r
    assert abs(np.var(prof.eta_m) / OTHER.variance() - 1) < 4 * math.sqrt(2 / n_eff)


def test_fra_has_no_sampler():
    with pytest.raises(InputError, match="no exact stationary sampler") as info:
        simulate(Vehicle(), 200.0, duration=30.0, track="fra-4")
    assert info.value.name == "track"
    with pytest.raises(InputError, match="no exact stationary sampler"):
        random_profile(100.0, 1.0, track="fra-1")


# ------------------------------------------------------------------ a measured track
def test_measured_profile_under_the_axles():
    # the rear axle starts on the first sample; axle j is offset_j ahead of the centre
    v = Vehicle()
    x = 100.0 + 0.5 * np.arange(2001)
    eta = np.sin(x / 7.0) * 1e-3
    track = MeasuredTrack(x, eta, 0.5, "sine")
    t = np.arange(0.0, 10.0, 0.01)
    vals, pos = measured_axle_inputs(v, 50.0, t, track)
    span = 2 * (v.a_c + v.a_b)
    np.testing.assert_allclose(pos[:, 3], 100.0 + 50.0 * t, rtol=0, atol=1e-12)
    np.testing.assert_allclose(pos[:, 0] - pos[:, 3], span, rtol=1e-13)
    # linear interpolation of a sine at 0.5 m: error <= (0.5²/8) max|η''| = 6.4e-7 m
    np.testing.assert_allclose(vals, np.sin(pos / 7.0) * 1e-3, rtol=0, atol=1e-3 * 0.25 / 8 / 49)
    with pytest.raises(InputError, match="track-file has 1000 m") as info:
        measured_axle_inputs(v, 50.0, np.arange(0.0, 20.0, 0.01), track)
    assert info.value.name == "duration"


def test_estimate_as_a_spectrum():
    prof = random_profile(20000.0, 0.5, track="poor", seed=4)
    est = estimate_track(MeasuredTrack(prof.x_m, prof.eta_m, 0.5, "gen"))
    spec = estimated_spectrum(est)
    assert spec.method == "integral"
    assert track_spectrum(spec) is spec
    keep = est.Omega > 0
    # the interpolant passes through every bin (log-linear in between)
    np.testing.assert_allclose(spec.psd(est.Omega[keep]), est.psd[keep], rtol=1e-12)
    mid = np.sqrt(est.Omega[5] * est.Omega[6])
    expected = math.sqrt(est.psd[5] * est.psd[6])
    assert spec.psd(mid) == pytest.approx(expected, rel=1e-12)
    assert spec.band == (est.Omega[1], math.pi / 0.5)
    # its variance is the poor track's over the same band, (1/π) ∫_band S dΩ (eq. 25),
    # within the sampling error of a 20-km record: ten seeds scatter by 4.3 %, so 3 sd
    from scipy.integrate import quad

    band_var = quad(TRACK_SPECTRA["german-high"].psd, *spec.band, limit=200)[0] / math.pi
    assert spec.variance() == pytest.approx(band_var, rel=0.13)
    back = pickle.loads(pickle.dumps(spec))
    np.testing.assert_array_equal(back.psd([0.1, 1.0]), spec.psd([0.1, 1.0]))
    with pytest.raises(InputError, match="no stable spectral factor"):
        spec.gain_poles(50.0)


@pytest.fixture(scope="module")
def poor_file(tmp_path_factory):
    # the round trip: a poor-track profile from railss's own exact sampler, 20 km at 0.25 m
    prof = random_profile(20000.0, 0.25, track="poor", seed=1)
    return _write(tmp_path_factory.mktemp("track") / "poor.csv", prof.x_m, prof.eta_m)


def test_measured_comfort_both_ways(poor_file):
    # the estimate by the integral and the fit by the covariance agree with the
    # poor track's N_MV to within the spectral estimate's own error: the Welch
    # bins have ~37 dof each, the band the vehicle weights holds ~100 of them,
    # so a few per cent (here within 5 %)
    res = measured_comfort(poor_file, Vehicle(), [100.0, 250.0])
    ref = comfort(Vehicle(), [100.0, 250.0])
    assert res.from_estimate.method == "integral"
    assert res.from_fit.method == "covariance"
    for r, a, b in zip(ref.rows, res.from_estimate.rows, res.from_fit.rows, strict=True):
        assert (a.point, b.point) == (r.point, r.point)
        assert abs(a.N_MV / r.N_MV - 1) < 0.05
        assert abs(b.N_MV / r.N_MV - 1) < 0.05
    fit = comfort(Vehicle(), [100.0, 250.0], track=res.estimate.fitted)
    assert [r.N_MV for r in res.from_fit.rows] == [r.N_MV for r in fit.rows]


def test_cli_comfort_track_file(poor_file, capsys):
    assert main(["comfort", "--speed", "250", "--track-file", str(poor_file), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    rows = out["results"]
    assert [r["point"] for r in rows] == ["front", "centre", "rear"]
    assert set(out["methods"]) == {"N_MV_estimate", "N_MV_fitted"}
    direct = measured_comfort(poor_file, Vehicle(), 250.0)
    assert [r["N_MV_estimate"] for r in rows] == [r.N_MV for r in direct.from_estimate.rows]
    assert [r["N_MV_fitted"] for r in rows] == [r.N_MV for r in direct.from_fit.rows]
    # (a) of the round trip: A back within 3 of its stated errors (railss.track.measured)
    est = direct.estimate
    assert abs(math.log(out["track"]["fit"]["A"] / A_POOR)) < 3 * est.stderr["A"]
    assert main(["comfort", "--speed", "250", "--track-file", str(poor_file)]) == 0
    table = capsys.readouterr().out
    assert "N_MV estimate" in table
    assert "N_MV fitted" in table


@pytest.mark.parametrize(
    ("text", "line"),
    [
        ("x,eta\n0,0\n1,nan\n", "line 3"),
        ("0,0\n2,0\n1,0\n", "line 3"),
        ("0,0,0\n", "line 1"),
        ("0,0\n1,0\n", "line 2"),  # shorter than one vehicle
    ],
)
@pytest.mark.parametrize("command", ["comfort", "simulate"])
def test_cli_bad_track_file(tmp_path, capsys, text, line, command):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    assert main([command, "--speed", "200", "--track-file", str(path)]) == 2
    err = capsys.readouterr().err
    assert "--track-file" in err
    assert line in err
    assert len(err.strip().splitlines()) == 1


def test_cli_track_names(capsys):
    # --track NAME on comfort, sweep and simulate; the aliases print today's numbers
    def results(out, track):  # the document less its provenance, whose track is as given
        doc = json.loads(out)
        assert doc.pop("inputs")["track"] == track
        return doc

    assert main(["comfort", "--speed", "250", "--track", "german-high", "--json"]) == 0
    named = results(capsys.readouterr().out, "german-high")
    assert main(["comfort", "--speed", "250", "--json"]) == 0
    assert results(capsys.readouterr().out, "poor") == named
    assert main(["comfort", "--speed", "250", "--track", "fra-3", "--json"]) == 0
    fra = json.loads(capsys.readouterr().out)["results"]
    ref = comfort(Vehicle(), 250.0, track="fra-3")
    assert [r["N_MV"] for r in fra] == [r.N_MV for r in ref.rows]
    argv = ["sweep", "--param", "EI", "--values", "3.2e9", "--speed", "250", "--json"]
    assert main([*argv, "--track", "german-low"]) == 0
    low = results(capsys.readouterr().out, "german-low")
    assert main([*argv, "--track", "good"]) == 0
    assert results(capsys.readouterr().out, "good") == low
    # a spectrum not of the eq. (23) form has no A: null in strict JSON, not NaN
    assert main([*argv, "--track", "fra-4"]) == 0

    def no_constants(name):
        raise AssertionError(f"{name} in the JSON")

    out = json.loads(capsys.readouterr().out, parse_constant=no_constants)
    assert out["axes"][-1] == {"name": "track_A", "values": [None]}
    assert main(["simulate", "--speed", "200", "--track", "fra-3"]) == 2
    assert "--track = 'fra-3'" in capsys.readouterr().err
    assert main(["comfort", "--speed", "200", "--track", "fra-9"]) == 2
    assert "fra-6" in capsys.readouterr().err


# ------------------------------------------------------------------ (b) of the round trip
def test_round_trip_simulate_over_the_file(poor_file):
    # simulate over the profile the exact sampler made for the poor track; its
    # N_MV_time must match the poor track's spectral N_MV (eq. 29) within the
    # Monte Carlo bound of tests/test_simulate.py: 4 predicted standard
    # deviations of the estimate (railss.timedomain.scatter.predicted_scatter)
    ref = comfort(Vehicle(), 200.0)
    sm = spectral_model(Vehicle(), "flexible")
    phi = carbody_shape(Vehicle(), [r.x_m for r in ref.rows], 2)
    track = _read(poor_file)
    run = simulate(Vehicle(), 200.0, duration=300.0, track=track)
    _, cv = predicted_scatter(sm, phi, 200 / 3.6, A_POOR, run.duration)
    spectral = np.array([r.N_MV for r in ref.rows])
    assert np.all(np.abs(run.N_MV_time / spectral - 1) < 4 * cv), (run.N_MV_time / spectral, cv)
    # the run's own spectral reference is the fit's (covariance)
    fit = comfort(Vehicle(), 200.0, track=estimate_track(track).fitted)
    np.testing.assert_array_equal(run.N_MV_spectral, [r.N_MV for r in fit.rows])
    assert run.seed is None
    assert run.track_file == str(poor_file)


def test_cli_simulate_track_file(poor_file, capsys):
    argv = ["simulate", "--speed", "200", "--duration", "30", "--track-file", str(poor_file)]
    assert main([*argv, "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["results"]
    run = simulate(Vehicle(), 200.0, duration=30.0, track=_read(poor_file))
    assert [r["N_MV_time"] for r in rows] == run.N_MV_time.tolist()
    assert main(argv) == 0
    assert f"track {poor_file}" in capsys.readouterr().out
    # longer than the record (20 km at 55.6 m/s: 359 s): refused, naming --duration
    assert main([*argv[:4], "400", *argv[5:]]) == 2
    assert "--duration" in capsys.readouterr().err


def _read(path):
    from railss.track.measured import read_track

    return read_track(path)


# ------------------------------------------------------------------ spectra of the response
def test_weighted_spectrum_takes_a_named_track():
    # railss.ride.spectrum integrates the weighted PSD on fixed Gauss-Legendre panels;
    # railss.covariance.integral adaptively with the direct solve: the same variance for FRA
    from railss.ride.frequency import track_spectrum as input_spectrum
    from railss.ride.spectrum import comfort_spectrum

    cs = comfort_spectrum(Vehicle(), 250.0, track="fra-4")
    ref = comfort(Vehicle(), 250.0, track="fra-4")
    np.testing.assert_allclose(cs.variance, [r.a_w_rms**2 for r in ref.rows], rtol=1e-9)
    assert math.isnan(cs.track_A)
    poor = comfort_spectrum(Vehicle(), 250.0, track="german-high")
    np.testing.assert_array_equal(poor.variance, comfort_spectrum(Vehicle(), 250.0).variance)
    f = np.array([0.01, 1.0, 10.0, 500.0])
    G = input_spectrum(f, 100.0, "fra-4")
    spec, V = TRACK_SPECTRA["fra-4"], 100 / 3.6
    np.testing.assert_allclose(G[1:3], spec.psd(2 * np.pi * f[1:3] / V) / V, rtol=1e-13)
    assert G[0] == 0  # 0.01 Hz at 100 km/h: a wavelength of 2.8 km, outside 1.5-300 m
    assert G[3] == 0


# ------------------------------------------------------------------ with a controller
def test_closed_loop_takes_every_track():
    # poor, german-high and its A are one spectrum: the same numbers by every spelling;
    # the other spectra (a non-paper eq. (23), FRA) run too, and comfort_profile on the
    # grid agrees with comfort at the same points (profile: one speed, loop_covariance_batch;
    # comfort: all speeds, loop_covariance_batch). tests/test_loop_tracks.py checks the values
    import control as ct

    K = ct.ss(
        [], [], [], -2e4 * np.eye(2), inputs=["v_pivot1", "v_pivot2"], outputs=["F_sec1", "F_sec2"]
    )
    a = comfort(Vehicle(), 250.0, controller=K)
    b = comfort(Vehicle(), 250.0, controller=K, track="german-high")
    c = comfort(Vehicle(), 250.0, controller=K, track=1.080e-6)
    assert [r.N_MV for r in a.rows] == [r.N_MV for r in b.rows] == [r.N_MV for r in c.rows]
    for track, method in (("fra-4", "integral"), (OTHER, "covariance")):
        prof = comfort_profile(Vehicle(), 250.0, controller=K, track=track, n_points=5)
        res = comfort(Vehicle(), 250.0, controller=K, track=track, x=prof.x_m)
        assert res.method == method
        np.testing.assert_allclose(prof.N_MV, [r.N_MV for r in res.rows], rtol=1e-12)
        assert len(res.actuators) == 2
