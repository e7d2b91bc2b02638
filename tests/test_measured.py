"""Tests of railss.track.measured (track files, Welch estimate, eq. (23) fit) and ``railss
track``."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.signal import lfilter
from scipy.special import polygamma

from railss.cli.main import main
from railss.errors import InputError
from railss.track import estimate, measured, standard
from railss.track.estimate import estimate_track, fit_ore_b176, welch_psd
from railss.track.measured import MeasuredTrack, read_track
from railss.track.sampled import random_profile

EXAMPLE = Path(__file__).parent.parent / "examples" / "measured_track.csv"
A_POOR = 1.080e-6  # paper, section 3.1


def _write(tmp_path, x, eta, name="track.csv"):
    path = tmp_path / name
    lines = ["distance_m,eta_m"] + [f"{a:.10g},{b:.7e}" for a, b in zip(x, eta, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return path


def _bin_factor(nperseg):
    return estimate._welch_statistics(nperseg, 10 * nperseg)[1]


# ------------------------------------------------------------------ the convention
def test_white_noise_density_is_sigma2_dx():
    # a white sequence of variance σ² at step dx has, in the paper's convention
    # σ² = (1/π) ∫_0^{π/dx} S dΩ, the flat density S = σ² dx
    sigma, dx = 2e-3, 0.5
    rng = np.random.default_rng(3)
    eta = sigma * rng.standard_normal(2**17)
    t = MeasuredTrack(dx * np.arange(len(eta)), eta, dx, "white")
    Omega, S, dof, segment = welch_psd(t)
    assert segment == 2000.0
    assert Omega[-1] == pytest.approx(np.pi / dx)
    inner = S[1:-1]
    # relative standard error of the mean of M correlated chi-square bins
    rel = math.sqrt(2.0 / dof * _bin_factor(round(segment / dx)) / len(inner))
    assert np.mean(inner) / (sigma**2 * dx) == pytest.approx(1.0, abs=4 * rel)


def test_ar1_density_in_the_papers_convention():
    # x_n = a x_{n-1} + e_n, var e = q: discrete density per cycle/m (one-sided)
    # P(f) = 2 q dx / |1 - a exp(-2πi f dx)|²; the paper's S(Ω) = P(Ω/2π)/2
    a, q, dx = 0.97, 1e-8, 0.25
    rng = np.random.default_rng(5)
    eta = lfilter([1.0], [1.0, -a], math.sqrt(q) * rng.standard_normal(2**18))
    t = MeasuredTrack(dx * np.arange(len(eta)), eta, dx, "ar1")
    Omega, S, dof, segment = welch_psd(t, segment_m=500.0)
    exact = q * dx / np.abs(1 - a * np.exp(-1j * Omega * dx)) ** 2
    band = slice(3, len(Omega) - 1)
    log_ratio = np.log(S[band] / exact[band]) - estimate._log_bias(dof)
    # var ln(χ²_ν/ν) = ψ'(ν/2), widened by the bin correlation of the Hann window
    se = math.sqrt(polygamma(1, dof / 2) * _bin_factor(round(segment / dx)) / log_ratio.size)
    assert abs(np.mean(log_ratio)) < 4 * se
    # a factor 2, π or 2π off would be a shift of at least ln 2
    assert 4 * se < 0.05


def test_equivalent_dof_of_hann_50_percent():
    # Percival & Walden (1993), eq. (292b): Hann at 50 % overlap over K segments
    # gives ν = 36 K² / (19 K - 1)
    n, L = 64 * 100, 64 * 8
    dof, bins = estimate._welch_statistics(L, n)
    K = (n - L) // (L // 2) + 1
    assert dof == pytest.approx(36 * K**2 / (19 * K - 1), rel=2e-3)
    # neighbouring Hann bins: |W2(1)|²/W2(0)² = (2/3)² = 4/9, next (1/6)² = 1/36
    assert bins == pytest.approx(1 + 2 * (4 / 9 + 1 / 36), rel=1e-3)


# ------------------------------------------------------------------ the fit
@pytest.mark.parametrize(
    ("A", "Oc", "Or"), [(A_POOR, 0.8246, 0.0206), (3e-7, 0.5, 0.05), (2e-5, 2.0, 0.01)]
)
def test_fit_of_an_exact_density(A, Oc, Or):
    Omega = np.logspace(-3, 1, 200)
    S = standard.ore_b176(A, Oc, Or).psd(Omega)
    fitted, err = fit_ore_b176(Omega, S)
    p = fitted.parameters
    assert (p["A"], p["Omega_c"], p["Omega_r"]) == pytest.approx((A, Oc, Or), rel=1e-8)
    assert max(err.values()) < 1e-8  # no residual, no error
    assert fitted.method == "covariance"


def test_fit_needs_six_bins():
    with pytest.raises(InputError, match="at least 6"):
        fit_ore_b176([0.1, 0.2, 0.3], [1.0, 1.0, 1.0])


# ------------------------------------------------------------------ the round trip
def test_round_trip_through_a_file(tmp_path):
    # a poor-track profile from the exact sampler, 20 km at 0.25 m, written as CSV
    prof = random_profile(20000.0, 0.25, track="poor", seed=1)
    est = estimate_track(_write(tmp_path, prof.x_m, prof.eta_m))
    p, err = est.fitted.parameters, est.stderr
    assert est.length_m == 20000.0
    assert est.dx_m == 0.25
    # the bound: 3 standard errors of the fit (checked against the scatter over
    # seeds in test_fit_errors_match_the_scatter); about ±8 % here
    assert err["A"] < 0.04
    assert abs(math.log(p["A"] / A_POOR)) < 3 * err["A"]
    assert abs(math.log(p["Omega_c"] / 0.8246)) < 3 * err["Omega_c"]
    assert abs(math.log(p["Omega_r"] / 0.0206)) < 3 * err["Omega_r"]
    assert est.nearest[0][0] == "german-high"


def test_fit_errors_match_the_scatter():
    # 12 independent 20-km records: the spread of ln Â over them is the sampling
    # error that the fit's standard error claims to be
    lnA, claimed = [], []
    for seed in range(100, 112):
        prof = random_profile(20000.0, 0.25, track="poor", seed=seed)
        est = estimate_track(MeasuredTrack(prof.x_m, prof.eta_m, 0.25))
        lnA.append(math.log(est.fitted.parameters["A"] / A_POOR))
        claimed.append(est.stderr["A"])
    spread, sigma = np.std(lnA, ddof=1), np.mean(claimed)
    # the sample s.d. of 12 values lies within [0.6, 1.6] σ with probability > 0.99
    assert 0.6 * sigma < spread < 1.6 * sigma
    assert abs(np.mean(lnA)) < 3 * sigma / math.sqrt(len(lnA))  # no bias


def test_example_file_leaves_omega_r_unresolved():
    est = estimate_track(EXAMPLE)
    assert EXAMPLE.stat().st_size < 20_000
    # 1.2 km cannot resolve Ω_r = 0.0206 rad/m (305 m): its error is inf,
    # while A and Ω_c stay determined
    assert est.stderr["Omega_r"] == math.inf
    assert math.isfinite(est.stderr["A"])
    assert abs(math.log(est.fitted.parameters["A"] / A_POOR)) < 3 * est.stderr["A"]
    assert "not resolved" in est.table()


# ------------------------------------------------------------------ files
GOOD = "distance_m,eta_m\n" + "".join(f"{i * 0.5},{1e-3 * math.sin(i)}\n" for i in range(200))


def test_header_comments_bom_crlf(tmp_path):
    path = tmp_path / "t.csv"
    text = "# recorded 2026\n\n" + GOOD.replace("\n", "\r\n")
    path.write_bytes(b"\xef\xbb\xbf" + text.encode())
    t = read_track(path)
    assert len(t) == 200
    assert t.dx_m == 0.5
    assert t.length_m == 99.5
    assert t.eta_m[3] == pytest.approx(1e-3 * math.sin(3))
    assert t.source == str(path)
    no_header = measured.parse_track(GOOD.split("\n", 1)[1])
    np.testing.assert_array_equal(no_header.x_m, t.x_m)


def _rows(n, step=1.0):
    return [f"{i * step},0.001" for i in range(n)]


@pytest.mark.parametrize(
    ("text", "line", "rule"),
    [
        ("x,eta,extra\n" + "\n".join(_rows(40)), 1, "a header must have two columns"),
        ("distance\n" + "\n".join(_rows(40)), 1, "a header must have two columns"),
        ("\n".join([*_rows(5), "5,0.001,3", *_rows(40)[6:]]), 6, "two columns"),
        ("\n".join([*_rows(5), "5", *_rows(40)[6:]]), 6, "(found 1)"),
        ("\n".join([*_rows(3), "3,nan", *_rows(40)[4:]]), 4, "finite numbers"),
        ("\n".join([*_rows(3), "inf,0", *_rows(40)[4:]]), 4, "finite numbers"),
        ("\n".join([*_rows(30), "10,0", *_rows(40)[31:]]), 31, "distance must increase"),
        ("\n".join([*_rows(30), "29,0", *_rows(40)[31:]]), 31, "distance must increase"),
        ("\n".join([*_rows(9), "abc,def", *_rows(40)[10:]]), 10, "must hold two numbers"),
        ("\n".join(_rows(12)), 12, "shorter than one vehicle (21.56 m"),
        ("d,e\n", 1, "0 m long"),
        ("0 0.001\n1 0.002\n", 1, "separate the two columns with a comma"),
        ("", 1, "0 m long"),
        ("\n".join([*_rows(20), *(f"{20 + 1.01 * i},0" for i in range(20))]), 22, "resample"),
    ],
)
def test_bad_files_name_the_line(tmp_path, text, line, rule):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        read_track(path)
    assert info.value.name == "--track-file"
    assert info.value.value == f"line {line}"
    assert rule in info.value.rule


def test_spacing_tolerance_is_documented():
    # steps within 0.1 % of the median pass; this one is 0.05 % off
    rows = [f"{i * 1.0},0" for i in range(30)] + [f"{30.0005 + i},0" for i in range(20)]
    assert len(measured.parse_track("\n".join(rows))) == 50
    assert measured.SPACING_RTOL == 1e-3


def test_not_a_regular_file(tmp_path):
    with pytest.raises(InputError) as info:
        read_track(tmp_path)
    assert info.value.name == "--track-file"
    assert "directory" in info.value.rule
    with pytest.raises(InputError, match="cannot read the track file"):
        read_track(tmp_path / "missing.csv")


def test_too_short_for_a_spectrum():
    x = 0.5 * np.arange(60)  # 29.5 m: longer than the vehicle, a quarter holds 15 samples
    with pytest.raises(InputError, match="too short for a spectrum") as info:
        estimate_track(MeasuredTrack(x, np.zeros(60), 0.5, "short.csv"))
    assert info.value.name == "--track-file"
    with pytest.raises(InputError, match="segment_m"):
        welch_psd(MeasuredTrack(x, np.zeros(60), 0.5), segment_m=-1.0)


# ------------------------------------------------------------------ the result
def test_estimate_outputs():
    pd = pytest.importorskip("pandas")
    est = estimate_track(EXAMPLE)
    d = est.to_dict()
    json.dumps(d, allow_nan=False)
    assert d["relative_stderr"]["Omega_r"] is None  # not resolved (inf)
    assert d["welch"] == {"window": "hann", "segment_m": 300.0, "overlap": 0.5}
    assert set(d["fit"]) == {"A", "Omega_c", "Omega_r", "ok", "reason", "at_bound", "scatter"}
    assert d["fit"]["ok"] is True  # Omega_r at its lower bound is "not resolved", not a flag
    assert d["nearest"][0]["name"] == est.nearest[0][0]
    assert len(d["nearest"]) == len(standard.TRACK_SPECTRA)
    assert "psd" in est.to_dict(details=True)
    df = est.to_pandas()
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == ["Omega", "psd", "fitted", "in_band"]
    assert df["in_band"].sum() == np.count_nonzero(est.in_band) > 6
    assert "A       =" in est.table()
    assert "(1/pi) convention" in est.table()  # stated where the spectra are listed


def test_plot():
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    est = estimate_track(EXAMPLE)
    ax = est.plot()
    labels = [line.get_label() for line in ax.get_lines()]
    assert labels[:2] == ["Welch estimate", labels[1]]
    assert labels[1].startswith("fit:")
    assert [n for n, _ in est.nearest[:3]] == labels[2:5]
    plt.close(ax.figure)
    fig, own = plt.subplots()
    assert est.plot(ax=own) is own
    plt.close(fig)


def test_no_matplotlib_on_import():
    code = "import railss.track.measured, railss.cli.track, sys; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# ------------------------------------------------------------------ the command
def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_table_and_json(capsys):
    code, out, err = run(capsys, "track", str(EXAMPLE))
    assert code == 0
    assert err == ""
    est = estimate_track(EXAMPLE)
    assert f"{est.fitted.parameters['A']:.4e}" in out
    assert est.nearest[0][0] in out
    code, out, _ = run(capsys, "track", str(EXAMPLE), "--json", "--segment", "200")
    data = json.loads(out)
    assert code == 0
    assert data["welch"]["segment_m"] == 200.0
    ref = estimate_track(EXAMPLE, segment_m=200.0)
    assert data["fit"]["A"] == ref.fitted.parameters["A"]


def test_cli_plot(capsys, tmp_path):
    png = tmp_path / "track.png"
    code, _, err = run(capsys, "track", str(EXAMPLE), "--plot", str(png))
    assert code == 0
    assert err == ""
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    ("content", "argv", "needle"),
    [
        ("0,0\n1,0\n0.5,0\n", [], "FILE = 'line 3': distance must increase"),
        ("0,0\n1,nan\n", [], "FILE = 'line 2'"),
        (GOOD, ["--segment", "x"], "--segment = 'x'"),
        (GOOD, ["--plot", "out.txt"], "--plot = 'out.txt'"),
    ],
)
def test_cli_bad_input(capsys, tmp_path, content, argv, needle):
    path = tmp_path / "bad.csv"
    path.write_text(content)
    code, out, err = run(capsys, "track", str(path), *argv)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1
    assert needle in err


def test_cli_missing_file(capsys, tmp_path):
    code, out, err = run(capsys, "track", str(tmp_path / "none.csv"))
    assert (code, out, err.count("\n")) == (2, "", 1)
    assert "FILE" in err  # railss track takes the file as its FILE argument
    assert "none.csv" in err
