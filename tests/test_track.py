"""Tests of railss.track.spectra (track irregularities, eqs. 23-25)."""

from __future__ import annotations

import itertools
import math

import control as ct
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.linalg import solve_continuous_lyapunov

from railss.errors import InputError
from railss.track import spectra as track
from railss.track import standard

A_POOR = 1.080e-6  # paper, section 3.1
SPEEDS = [10 / 3.6, 100 / 3.6, 200 / 3.6, 250 / 3.6, 350 / 3.6]
OMEGA = np.logspace(-3, 3, 400)


def test_constants_from_paper():
    # paper, section 3.1, after eq. (23)
    assert track.OMEGA_C == 0.8246
    assert track.OMEGA_R == 0.0206
    assert track.TRACK_QUALITY == {"poor": 1.080e-6, "good": 4.032e-7}


def test_track_constant():
    assert track.track_constant() == A_POOR
    assert track.track_constant("good") == 4.032e-7
    assert track.track_constant(2e-6) == 2e-6
    assert track.track_constant(np.float64(3e-7)) == 3e-7


def test_spatial_psd_eq23():
    Om = np.array([0.0, 0.0206, 0.1, 0.8246, 5.0])
    expected = A_POOR * 0.8246**2 / ((Om**2 + 0.0206**2) * (Om**2 + 0.8246**2))
    np.testing.assert_allclose(track.spatial_psd(Om, A_POOR), expected, rtol=1e-15)
    assert track.spatial_psd(0.1, "poor") == track.spatial_psd(0.1, A_POOR)


@pytest.mark.parametrize("V", SPEEDS)
def test_temporal_psd_is_scaled_spatial_psd(V):
    # eq. (24)
    np.testing.assert_allclose(
        track.temporal_psd(OMEGA, V, A_POOR), track.spatial_psd(OMEGA / V, A_POOR) / V, rtol=1e-13
    )


def test_irregularity_variance_value():
    # model notes, section 4: about 2.56e-5 m² for A = 1.080e-6
    assert track.irregularity_variance(A_POOR) == pytest.approx(2.56e-5, rel=2e-3)
    assert track.irregularity_variance("good") == pytest.approx(
        4.032e-7 * 0.8246 / (2 * 0.0206 * (0.0206 + 0.8246)), rel=1e-15
    )


def test_spatial_variance_by_quad():
    var = quad(track.spatial_psd, 0, np.inf, args=(A_POOR,), epsabs=0, epsrel=1e-12)[0] / np.pi
    assert var == pytest.approx(track.irregularity_variance(A_POOR), rel=1e-9)


@pytest.mark.parametrize("V", SPEEDS)
def test_shaping_gain_poles_reproduce_G(V):
    g, (p1, p2) = track.shaping_gain_poles(V, A_POOR)
    assert g == pytest.approx(math.sqrt(A_POOR * 0.8246**2 * V**3), rel=1e-15)
    assert (p1, p2) == pytest.approx((-V * 0.8246, -V * 0.0206), rel=1e-15)
    s = 1j * OMEGA
    H = g / ((s - p1) * (s - p2))
    np.testing.assert_allclose(np.abs(H) ** 2, track.temporal_psd(OMEGA, V, A_POOR), rtol=1e-12)


@pytest.mark.parametrize("V", SPEEDS)
def test_shaping_filter_response(V):
    A, B, C, D = track.shaping_abcd(V, A_POOR)
    assert A.shape == (2, 2)
    assert B.shape == (2, 1)
    assert C.shape == (2, 2)
    np.testing.assert_array_equal(D, np.zeros((2, 1)))
    s = 1j * OMEGA
    H = np.array([(C @ np.linalg.solve(si * np.eye(2) - A, B) + D)[:, 0] for si in s])
    eta, eta_dot = H[:, 0], H[:, 1]
    np.testing.assert_allclose(np.abs(eta) ** 2, track.temporal_psd(OMEGA, V, A_POOR), rtol=1e-12)
    # eta_dot is the derivative of eta
    np.testing.assert_allclose(eta_dot, s * eta, rtol=1e-12)

    sys = track.shaping_filter(V, A_POOR)
    resp = np.asarray(ct.frequency_response(sys, OMEGA).complex)
    np.testing.assert_allclose(resp[0, 0], eta, rtol=1e-12)
    np.testing.assert_allclose(resp[1, 0], eta_dot, rtol=1e-12)


def test_shaping_filter_names():
    sys = track.shaping_filter(50.0, "good")
    assert sys.input_labels == ["w"]
    assert sys.output_labels == ["eta", "eta_dot"]
    assert sys.state_labels == ["eta", "eta_dot"]


@pytest.mark.parametrize("V", SPEEDS)
@pytest.mark.parametrize("A_track", ["poor", "good", 5e-6])
def test_lyapunov_variance(V, A_track):
    A, B, C, _ = track.shaping_abcd(V, A_track)
    P = solve_continuous_lyapunov(A, -B @ B.T)
    var_eta = (C @ P @ C.T)[0, 0]
    assert var_eta == pytest.approx(track.irregularity_variance(A_track), rel=1e-12)


@pytest.mark.parametrize("V", SPEEDS)
def test_variance_by_quad(V):
    # σ_η² = (1/π) ∫_0^∞ G dω, split at the two corner frequencies
    edges = [0.0, V * 0.0206, V * 0.8246, np.inf]
    pieces = [
        quad(track.temporal_psd, a, b, args=(V, A_POOR), epsabs=0, epsrel=1e-12)[0]
        for a, b in itertools.pairwise(edges)
    ]
    assert sum(pieces) / np.pi == pytest.approx(track.irregularity_variance(A_POOR), rel=1e-9)


@pytest.mark.parametrize("bad", ["average", "POOR", "", None, [1e-6], True])
def test_bad_track_name(bad):
    with pytest.raises(InputError, match="track = ") as info:
        track.track_constant(bad)
    assert info.value.name == "track"
    assert info.value.value == bad
    assert "must be one of poor, good" in str(info.value)


@pytest.mark.parametrize("bad", [0.0, -1e-6, math.inf, math.nan, -math.inf, 5e-324, 2.0])
def test_bad_track_number(bad):
    with pytest.raises(ValueError, match="track_A = ") as info:
        track.track_constant(bad)
    assert isinstance(info.value, InputError)
    assert info.value.name == "track_A"
    assert "finite number from 1e-300 to 1" in str(info.value)
    with pytest.raises(InputError, match="track_A"):
        track.shaping_abcd(10.0, bad)


@pytest.mark.parametrize("bad", [0.0, -10.0, math.inf, math.nan, "fast", None])
def test_bad_speed(bad):
    for func in (
        lambda: track.temporal_psd(1.0, bad, A_POOR),
        lambda: track.shaping_gain_poles(bad, A_POOR),
        lambda: track.shaping_abcd(bad, A_POOR),
        lambda: track.shaping_filter(bad, A_POOR),
    ):
        with pytest.raises(InputError, match="V = ") as info:
            func()
        assert info.value.name == "V"
        assert "must be a finite speed > 0 m/s" in str(info.value)


# ------------------------------------------------------------- named spectra
# Hamid & Yang (1981), FRA classes 1-6, vertical profile: A_v in cm²·rad/m,
# Ω_c = 0.8245 rad/m, k = 0.25 (typed here from the published table)
FRA_AV_CM2 = {1: 1.2107, 2: 1.0181, 3: 0.6816, 4: 0.5376, 5: 0.2095, 6: 0.0339}


def test_registry_names():
    assert set(standard.TRACK_SPECTRA) == {"german-low", "german-high"} | {
        f"fra-{c}" for c in range(1, 7)
    }
    assert dict(standard.TRACK_ALIASES) == {"poor": "german-high", "good": "german-low"}


@pytest.mark.parametrize("alias", ["poor", "good"])
def test_aliases_keep_todays_numbers(alias):
    spec = standard.track_spectrum(alias)
    assert spec is standard.TRACK_SPECTRA[standard.TRACK_ALIASES[alias]]
    # paper, section 3.1: A of the alias, Ω_c = 0.8246, Ω_r = 0.0206
    assert dict(spec.parameters) == {
        "A": {"poor": 1.080e-6, "good": 4.032e-7}[alias], "Omega_c": 0.8246, "Omega_r": 0.0206,
    }  # fmt: skip
    np.testing.assert_array_equal(spec.psd(OMEGA), track.spatial_psd(OMEGA, alias))
    for V in SPEEDS:
        assert spec.gain_poles(V) == track.shaping_gain_poles(V, alias)
    assert spec.variance() == track.irregularity_variance(alias)
    assert spec.method == "covariance"
    assert spec.method == "covariance"


@pytest.mark.parametrize("cls", range(1, 7))
def test_fra_classes(cls):
    spec = standard.TRACK_SPECTRA[f"fra-{cls}"]
    A_v = FRA_AV_CM2[cls] * 1e-4  # cm² -> m²
    Om = np.array([0.03, 0.3, 0.8245, 3.0])
    expected = 0.25 * A_v * 0.8245**2 / (Om**2 * (Om**2 + 0.8245**2))
    np.testing.assert_allclose(spec.psd(Om), expected, rtol=1e-14)
    # the factor sqrt(k A_v) Ω_c / (s (s + Ω_c)) has a pole at s = 0: no covariance method
    s = 1j * Om
    h = np.sqrt(0.25 * A_v) * 0.8245 / (s * (s + 0.8245))
    np.testing.assert_allclose(np.abs(h) ** 2, spec.psd(Om), rtol=1e-12)
    assert spec.rational
    assert spec.method == "integral"
    assert spec.method == "integral"
    assert spec.variance() == math.inf
    assert spec.band == pytest.approx((2 * np.pi / 300, 2 * np.pi / 1.5))
    with pytest.raises(InputError, match="no stable spectral factor") as info:
        spec.gain_poles(50.0)
    assert info.value.name == "track"
    assert spec.psd(0.0) == math.inf


def test_fra_classes_get_better_with_the_class():
    psd = [standard.TRACK_SPECTRA[f"fra-{c}"].psd(0.5) for c in range(1, 7)]
    assert psd == sorted(psd, reverse=True)


@pytest.mark.parametrize("name", ["german-low", "german-high", "fitted"])
@pytest.mark.parametrize("V", SPEEDS)
def test_stable_factor_reproduces_S_and_G(name, V):
    spec = (
        standard.ore_b176(2.3e-6, 0.6, 0.05, name="fitted")
        if name == "fitted"
        else standard.TRACK_SPECTRA[name]
    )
    # unit speed: |gain / ∏(jΩ - p)|² = S(Ω)
    s = 1j * OMEGA
    h = spec.gain / np.prod([s - p for p in spec.poles], axis=0)
    np.testing.assert_allclose(np.abs(h) ** 2, spec.psd(OMEGA), rtol=1e-12)
    # speed V: |H(jω)|² = S(ω/V)/V (eq. 24)
    g, poles = spec.gain_poles(V)
    H = g / np.prod([s - p for p in poles], axis=0)
    np.testing.assert_allclose(np.abs(H) ** 2, spec.psd(OMEGA / V) / V, rtol=1e-12)
    assert all(p < 0 for p in poles)


@pytest.mark.parametrize("name", ["german-low", "german-high"])
def test_standard_variance_by_quad_and_lyapunov(name):
    spec = standard.TRACK_SPECTRA[name]
    Oc, Or = spec.parameters["Omega_c"], spec.parameters["Omega_r"]
    edges = [0.0, Or, Oc, np.inf]
    pieces = [quad(spec.psd, a, b, epsabs=0, epsrel=1e-12)[0] for a, b in itertools.pairwise(edges)]
    assert sum(pieces) / np.pi == pytest.approx(spec.variance(), rel=1e-9)
    g, (p1, p2) = spec.gain_poles(30.0)
    A = np.array([[0.0, 1.0], [-p1 * p2, p1 + p2]])
    B = np.array([[0.0], [g]])
    P = solve_continuous_lyapunov(A, -B @ B.T)
    assert P[0, 0] == pytest.approx(spec.variance(), rel=1e-12)


def test_track_spectrum_arguments():
    spec = standard.track_spectrum(2e-6)  # a number: eq. (23) with the paper's corners
    assert dict(spec.parameters) == {"A": 2e-6, "Omega_c": 0.8246, "Omega_r": 0.0206}
    np.testing.assert_array_equal(spec.psd(OMEGA), track.spatial_psd(OMEGA, 2e-6))
    assert standard.track_spectrum(spec) is spec
    assert standard.track_spectrum("fra-3") is standard.TRACK_SPECTRA["fra-3"]
    assert standard.track_spectrum() is standard.TRACK_SPECTRA["german-high"]


@pytest.mark.parametrize("bad", ["average", "FRA-1", "fra-7", "", None, [1e-6], True])
def test_track_spectrum_bad(bad):
    with pytest.raises(InputError) as info:
        standard.track_spectrum(bad)
    assert info.value.name == "track"
    assert info.value.value == bad
    if isinstance(bad, str):
        assert "poor, good, german-low, german-high, fra-1" in info.value.rule
    with pytest.raises(InputError, match="track_A"):
        standard.track_spectrum(-1.0)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"A": 0.0}, "A"), ({"A": math.nan}, "A"), ({"Omega_c": -1.0}, "Omega_c"),
     ({"Omega_r": math.inf}, "Omega_r"), ({"Omega_r": "0.02"}, "Omega_r")],
)  # fmt: skip
def test_ore_b176_bad(kwargs, name):
    args = {"A": 1e-6} | kwargs
    with pytest.raises(InputError) as info:
        standard.ore_b176(**args)
    assert info.value.name == name


def test_spectra_are_immutable():
    spec = standard.TRACK_SPECTRA["german-high"]
    with pytest.raises(AttributeError):
        spec.name = "x"
    with pytest.raises(TypeError):
        spec.parameters["A"] = 1.0
    with pytest.raises(TypeError):
        standard.TRACK_SPECTRA["mine"] = spec
    d = spec.to_dict()
    assert d["method"] == "covariance"
    assert d["poles"] == [-0.8246, -0.0206]
    assert standard.TRACK_SPECTRA["fra-1"].to_dict()["poles"] is None
