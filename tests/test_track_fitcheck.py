"""Whether a measured-track fit of eq. (23) can be used (railss.track.fitcheck), its scatter,
and how ``comfort --track-file`` reports a fit that cannot be used and the band it covers."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.special import polygamma

from railss.cli.main import main
from railss.ride.measured_comfort import WEIGHTING_BAND_HZ, measured_comfort
from railss.track.estimate import estimate_track
from railss.track.fitcheck import ABOVE_BAND, SCATTER_LIMIT, check_fit
from railss.track.measured import MeasuredTrack
from railss.track.sampled import random_profile

EXAMPLE = Path(__file__).parent.parent / "examples" / "measured_track.csv"
DOCS = Path(__file__).parent.parent / "docs"


def _record(x, eta, name="r"):
    return MeasuredTrack(np.asarray(x, float), np.asarray(eta, float), float(x[1] - x[0]), name)


def _write(tmp_path, x, eta, name):
    path = tmp_path / f"{name}.csv"
    rows = ["distance_m,eta_m"] + [f"{a:.10g},{b:.10e}" for a, b in zip(x, eta, strict=True)]
    path.write_text("\n".join(rows) + "\n")
    return path


def _example():
    x, eta = np.loadtxt(EXAMPLE, delimiter=",", skiprows=1).T
    return x, eta


def _hostile(kind):
    x, eta = _example()
    if kind == "millimetres":
        return x, 1000 * eta
    if kind == "scaled_1e150":
        return x, 1e150 * eta
    if kind == "pure_sine":
        return x, 1e-3 * np.sin(2 * np.pi * x / 20.0)
    # a 10 m step: white noise over 50 km, so that the record is long enough for a spectrum
    xx = np.arange(0.0, 50000.0, 10.0)
    return xx, 1e-3 * np.random.default_rng(10).standard_normal(len(xx))


# where each flag comes from: the bound the fit reaches for these records (by hand, see the
# issue's list): the level at A's upper bound, a tone at A's lower bound, a 10 m step with no
# upper corner below its Nyquist wave number π/10 rad/m
BOUND = {
    "millimetres": ("A", "upper"),
    "scaled_1e150": ("A", "upper"),
    "pure_sine": ("A", "lower"),
    "step_10m": ("Omega_c", "upper"),
}


@pytest.mark.parametrize("kind", sorted(BOUND))
def test_unusable_fit_is_flagged_nulled_and_warned_once(capsys, tmp_path, kind):
    path = _write(tmp_path, *_hostile(kind), kind)
    code = main(["comfort", "--speed", "250", "--track-file", str(path), "--json"])
    out, err = capsys.readouterr()
    assert code == 0
    data = json.loads(out)
    fit = data["track"]["fit"]
    assert fit["ok"] is False
    assert BOUND[kind] in {(b["parameter"], b["bound"]) for b in fit["at_bound"]}
    assert "bound" in fit["reason"]
    assert all(r["N_MV_fitted"] is None for r in data["results"])
    assert all(r["N_MV_estimate"] > 0 for r in data["results"])
    lines = err.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("railss: warning: ")
    assert "N_MV_fitted not given" in lines[0]
    # the table: "-" in the fitted and diff columns, the same single warning
    assert main(["comfort", "--speed", "250", "--track-file", str(path)]) == 0
    out, err = capsys.readouterr()
    rows = [ln for ln in out.splitlines() if ln.strip().startswith("250")]
    assert len(rows) == 3
    assert all(ln.split()[5:7] == ["-", "-"] for ln in rows)
    assert len(err.splitlines()) == 1


def test_usable_fit_is_not_flagged(capsys):
    code = main(["comfort", "--speed", "250", "--track-file", str(EXAMPLE), "--json"])
    out, err = capsys.readouterr()
    assert code == 0
    assert err == ""
    data = json.loads(out)
    assert data["track"]["fit"]["ok"] is True
    assert all(isinstance(r["N_MV_fitted"], float) for r in data["results"])


def test_covered_band_is_the_record_band_at_speed():
    # independent: the lowest bin is 1/segment cycles per metre, the Nyquist 1/(2 dx); at V the
    # frequencies are V/segment and V/(2 dx) (segment 300 m, a quarter of the 1200 m record)
    result = measured_comfort(EXAMPLE, speeds_kmh=[60.0, 250.0, 400.0], at=["centre"])
    for row in result.records():
        V = row["speed_kmh"] / 3.6
        assert row["covered_hz"] == pytest.approx([V / 300.0, V / 2.0], rel=1e-12)
        lo, hi = row["covered_hz"]
        assert row["band_complete"] == (lo <= WEIGHTING_BAND_HZ[0] and hi >= WEIGHTING_BAND_HZ[1])
    assert not result.records()[1]["band_complete"]  # 250 km/h: 0.23-34.7 Hz, short of 100 Hz


def test_gaussian_scatter_matches_gaussian_records():
    # generated Gaussian records of eq. (23) (railss's exact sampler): random A, step and length;
    # every fit usable, and the measured scatter of ln S within 30 % of sqrt(ψ'(ν/2)) (the
    # log-χ² law of a Welch bin; the sample r.m.s. of ~100 correlated bins varies by ~10 %)
    rng = np.random.default_rng(1919)
    ratios = []
    for seed in range(12):
        A = 10 ** rng.uniform(-7.5, -5.0)
        dx = float(rng.choice([0.1, 0.25, 0.5]))
        length = float(rng.uniform(800.0, 3000.0))
        prof = random_profile(length, dx, track=A, seed=seed)
        est = estimate_track(_record(prof.x_m, prof.eta_m))
        assert est.check.ok, est.check.reason
        assert est.check.scatter_gaussian == pytest.approx(math.sqrt(polygamma(1, est.dof / 2)))
        ratios.append(est.check.scatter / est.check.scatter_gaussian)
    assert 0.7 < min(ratios) <= max(ratios) < 1.3


def test_generated_hostile_records_are_flagged():
    # scaled copies of a Gaussian record (1e3 to 1e150: a level no track has in metres) and pure
    # tones of random wavelength and amplitude: every fit flagged
    rng = np.random.default_rng(77)
    prof = random_profile(1500.0, 0.25, track="poor", seed=3)
    flagged = 0
    for _ in range(6):
        scale = 10 ** rng.uniform(3, 150)
        est = estimate_track(_record(prof.x_m, scale * prof.eta_m))
        assert not est.check.ok
        assert ("A", "upper", 1.0) in est.check.bounds
        flagged += 1
    x = prof.x_m
    for _ in range(6):
        wave, amp = rng.uniform(2.0, 60.0), 10 ** rng.uniform(-4, -2)
        est = estimate_track(_record(x, amp * np.sin(2 * np.pi * x / wave + rng.uniform(0, 6))))
        assert not est.check.ok, (wave, amp)
        flagged += 1
    assert flagged == 12


def test_fixed_amplitude_cosines_scatter_less_than_gaussian():
    # a sum of cosines of fixed amplitude with the poor track's spectrum and random phases: each
    # periodogram bin is less scattered than a χ² one, so the measured scatter is below the
    # Gaussian one (the documented source of A's upward bias)
    rng = np.random.default_rng(5)
    dx, n = 0.25, 8000
    x = dx * np.arange(n)
    Omega = 2 * np.pi * np.arange(1, n // 2) / (n * dx)
    A, Oc, Or = 1.080e-6, 0.8246, 0.0206  # poor track, paper section 3.1
    S = A * Oc**2 / ((Omega**2 + Or**2) * (Omega**2 + Oc**2))
    amp = np.sqrt(2 * S * (Omega[1] - Omega[0]) / np.pi)  # σ² = (1/π) ∫ S dΩ per cosine
    phase = rng.uniform(0, 2 * np.pi, len(Omega))
    eta = np.sum(amp[:, None] * np.cos(Omega[:, None] * x[None, :] + phase[:, None]), axis=0)
    est = estimate_track(_record(x, eta))
    assert est.check.scatter < est.check.scatter_gaussian


def test_check_fit_rules_by_hand():
    # a fit in the box with a Gaussian residual: ok; Omega_r at its lower bound: still ok
    ok = check_fit({"A": 1e-6, "Omega_c": 0.8, "Omega_r": 1e-4}, np.full(50, 0.3), 0.3)
    assert ok.ok
    assert ok.bounds == ()
    # the residual at SCATTER_LIMIT times the Gaussian one (n - 3 dof): flagged just above it
    r = np.full(53, 1.0)
    gauss = math.sqrt(53 / 50) / SCATTER_LIMIT
    assert check_fit({"A": 1e-6, "Omega_c": 0.8, "Omega_r": 0.02}, r, gauss * 1.001).ok
    assert not check_fit({"A": 1e-6, "Omega_c": 0.8, "Omega_r": 0.02}, r, gauss * 0.999).ok
    # Omega_c swapped onto Omega_r's upper bound (10 rad/m) counts as a bound too
    swapped = check_fit({"A": 1e-6, "Omega_c": 10.0, "Omega_r": 0.02}, np.zeros(50), 0.3)
    assert ("Omega_c", "upper", 10.0) in swapped.bounds
    # a corner above ABOVE_BAND times the band's top is not resolved: flagged; just below: ok
    p = {"A": 1e-6, "Omega_c": 0.99 * ABOVE_BAND, "Omega_r": 0.02}
    assert check_fit(p, np.zeros(50), 0.3, band_top=1.0).ok
    p["Omega_c"] = 1.01 * ABOVE_BAND
    above = check_fit(p, np.zeros(50), 0.3, band_top=1.0)
    assert not above.ok
    assert "not resolved" in above.reason


def test_docs_state_the_fit_rules():
    text = " ".join((DOCS / "tracks.rst").read_text().split())
    for needle in ("fitcheck", "N_MV_fitted", "covered_hz", "0.4-100 Hz", "scatter"):
        assert needle in text


@pytest.mark.parametrize("scale", [1e155, 1e200, 1e-152, 1e-200])
def test_records_outside_double_precision_are_refused(capsys, tmp_path, scale):
    # r.m.s. of the example 5.9e-3 m: times these scales it leaves RMS_RANGE_M (1e-150-1e150 m)
    x, eta = _example()
    path = _write(tmp_path, x, scale * eta, "scaled")
    code = main(["comfort", "--speed", "250", "--track-file", str(path)])
    out, err = capsys.readouterr()
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1
    assert err.startswith(f"railss: error: --track-file = '{path}'")


def test_transformed_records_keep_the_contract():
    # generated variations of the example (trends, offsets, spikes, steps, tones, noise,
    # clipping, quantisation): each gives finite estimates and either a usable fit or a
    # flagged one with N_MV_fitted None; never an exception or a numpy warning
    import warnings

    x, eta = _example()
    rng = np.random.default_rng(4)
    variants = {
        "trend": eta + 0.01 * x / 1000,
        "offset": eta + 1e6,
        "spike": eta + (np.arange(len(x)) == 600) * 0.5,
        "step": eta + (x > 600) * 0.05,
        "square": 1e-3 * np.sign(np.sin(2 * np.pi * x / 25)),
        "white": 1e-3 * rng.standard_normal(len(x)),
        "random_walk": 1e-4 * np.cumsum(rng.standard_normal(len(x))),
        "two_tones": 1e-3 * (np.sin(2 * np.pi * x / 20) + np.sin(2 * np.pi * x / 3)),
        "clipped": np.clip(eta, -1e-3, 1e-3),
        "quantised": np.round(eta, 2),
    }
    flagged = set()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name, e in variants.items():
            result = measured_comfort(_record(x, e, name), speeds_kmh=[100.0, 300.0])
            rows = result.records()
            assert all(math.isfinite(r["N_MV_estimate"]) for r in rows)
            assert all((r["N_MV_fitted"] is None) == (not result.fit_ok) for r in rows)
            assert (result.warning is None) == result.fit_ok
            if not result.fit_ok:
                flagged.add(name)
            else:  # an accepted fit has its corners within ABOVE_BAND times the band's top
                p, top = result.estimate.fitted.parameters, result.estimate.band[1]
                assert max(p["Omega_c"], p["Omega_r"]) <= ABOVE_BAND * top
    # a random walk (S ~ Ω⁻²) has no upper corner at all: eq. (23) ends at Omega_c's bound
    assert "random_walk" in flagged
    assert "trend" not in flagged  # the Welch segments remove their means, not trends: still ok


def test_simulate_over_a_record_with_an_unusable_fit_warns_once(capsys, tmp_path):
    # simulate's spectral reference is the fit: a record in millimetres makes it no reference
    path = _write(tmp_path, *_hostile("millimetres"), "mm")
    argv = ["simulate", "--speed", "100", "--duration", "22", "--track-file", str(path)]
    assert main(argv) == 0
    _, err = capsys.readouterr()
    assert len(err.splitlines()) == 1
    assert err.startswith("railss: warning: ")
    assert "N_MV_spectral" in err
    # ... and the reference it cannot give is left out: null in the JSON, '-' in the table
    assert main([*argv, "--json"]) == 0
    out, err = capsys.readouterr()
    rows = json.loads(out)["results"]
    assert len(err.splitlines()) == 1
    assert all(r["N_MV_spectral"] is None and r["VDV_spectral"] is None for r in rows)
    assert all(r["N_MV_time"] > 0 and r["VDV"] > 0 for r in rows)


def test_simulate_over_a_record_with_a_usable_fit_keeps_its_reference(capsys):
    # the example record's fit is usable (tests above): its spectral reference stays a number
    argv = ["simulate", "--speed", "100", "--duration", "22", "--track-file", str(EXAMPLE)]
    assert main([*argv, "--json"]) == 0
    out, err = capsys.readouterr()
    assert err == ""
    assert all(r["N_MV_spectral"] > 0 for r in json.loads(out)["results"])
