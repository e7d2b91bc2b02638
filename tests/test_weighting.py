"""Tests of railss.standards.weighting (Wa·Wb of eqs. 27-28)."""

from __future__ import annotations

import itertools
import re

import control as ct
import numpy as np
import pytest
from scipy.integrate import quad
from scipy.linalg import solve_continuous_lyapunov

from railss.errors import InputError
from railss.standards import weighting as wt
from railss.standards.iso2631 import ISO2631_WK_Q1

F_TEST = np.logspace(np.log10(0.1), np.log10(400.0), 500)


@pytest.mark.parametrize(
    ("f_hz", "expected"),
    # model notes, section 4: |Wa·Wb| of the EN 12299 cascade
    [(4.0, 0.822), (8.0, 1.056), (16.0, 0.918)],
)
def test_en12299_magnitudes_from_notes(f_hz, expected):
    assert wt.wab_magnitude(f_hz) == pytest.approx(expected, abs=1.5e-3)


def test_default_is_en12299():
    assert wt.STANDARDS[0] == "en12299"
    np.testing.assert_array_equal(wt.wab_magnitude(F_TEST), wt.wab_magnitude(F_TEST, "en12299"))


@pytest.mark.parametrize("standard", wt.STANDARDS)
def test_realization_matches_response(standard):
    A, B, C, D = wt.wab_abcd(standard)
    n = 3 if standard == "sperling" else 8
    assert A.shape == (n, n)
    assert B.shape == (n, 1)
    assert C.shape == (1, n)
    np.testing.assert_array_equal(D, np.zeros((1, 1)))
    s = 2j * np.pi * F_TEST
    exact = wt.wab_response(s, standard)
    # C (sI - A)^-1 B + D, one solve per frequency
    direct = np.array([(C @ np.linalg.solve(si * np.eye(n) - A, B) + D)[0, 0] for si in s])
    np.testing.assert_allclose(direct, exact, rtol=1e-10, atol=0)
    # against the closed-form magnitude, computed by a separate formula
    np.testing.assert_allclose(np.abs(direct), wt.wab_magnitude(F_TEST, standard), rtol=1e-12)
    # python-control's own evaluation of the named system
    sys = wt.wab_system(standard)
    resp = ct.frequency_response(sys, 2 * np.pi * F_TEST)
    np.testing.assert_allclose(np.asarray(resp.complex).ravel(), exact, rtol=1e-10, atol=0)


def test_realization_is_well_scaled():
    # entries O(ω): the largest natural frequency is 2π·100 rad/s
    for standard in wt.STANDARDS:
        A, B, C, _ = wt.wab_abcd(standard)
        w_max = 2 * np.pi * 100.0
        assert np.abs(A).max() < 2 * w_max
        assert np.abs(B).max() < 2 * w_max
        assert np.abs(C).max() < 10.0


def test_system_signal_names():
    sys = wt.wab_system("iso2631-4", input="az", output="az_w")
    assert sys.input_labels == ["az"]
    assert sys.output_labels == ["az_w"]
    assert sys.nstates == 8
    assert wt.wab_system().input_labels == ["a"]
    assert wt.wab_system().output_labels == ["a_w"]


@pytest.mark.parametrize("standard", wt.STANDARDS)
def test_partial_fractions(standard):
    poles, residues = wt.wab_poles_residues(standard)
    assert poles.shape == residues.shape == (wt.wab_abcd(standard)[0].shape[0],)
    assert np.all(poles.real < 0)
    rng = np.random.default_rng(12299)
    s = rng.uniform(-50, 50, 40) + 1j * rng.uniform(-3000, 3000, 40)
    s = np.concatenate([s, 2j * np.pi * F_TEST[::25]])
    pf = np.array([np.sum(residues / (si - poles)) for si in s])
    np.testing.assert_allclose(pf, wt.wab_response(s, standard), rtol=1e-12, atol=0)


def test_cached_results_are_read_only():
    poles, residues = wt.wab_poles_residues()
    assert wt.wab_poles_residues() is wt.wab_poles_residues("en12299")
    with pytest.raises(ValueError, match="read-only"):
        poles[0] = 0.0
    with pytest.raises(ValueError, match="read-only"):
        residues[0] = 0.0
    for M in wt.wab_abcd():
        with pytest.raises(ValueError, match="read-only"):
            M[0, 0] = 1.0
    # the system owns copies, so it does not alias the cached arrays
    sys = wt.wab_system()
    sys.A[0, 0] = 123.0
    assert wt.wab_abcd()[0][0, 0] == 0.0


@pytest.mark.parametrize("standard", wt.STANDARDS)
def test_lyapunov_variance(standard):
    A, B, C, _ = wt.wab_abcd(standard)
    P = solve_continuous_lyapunov(A, -B @ B.T)
    var_lyap = (C @ P @ C.T)[0, 0]

    # (1/π) ∫_0^∞ |W(jω)|² dω, split at the corners of the filter
    def integrand(w):
        return np.abs(wt.wab_response(1j * w, standard)) ** 2

    edges = 2 * np.pi * np.array([0.0, 0.4, 0.7, 2.5, 4.0, 6.0, 16.0, 100.0, 1000.0, np.inf])
    pieces = [
        quad(integrand, a, b, limit=200, epsabs=0, epsrel=1e-12)[0]
        for a, b in itertools.pairwise(edges)
    ]
    var_quad = sum(pieces) / np.pi
    assert var_lyap == pytest.approx(var_quad, rel=1e-8)

    # ∫_0^∞ h(t)² dt with h(t) = Σ r_p exp(p t)
    p, r = wt.wab_poles_residues(standard)
    var_res = np.sum(np.outer(r, r) / -(p[:, None] + p[None, :])).real
    assert var_lyap == pytest.approx(var_res, rel=1e-10)


def test_iso_differs_from_en_in_4_to_16_hz():
    f = np.linspace(4.0, 16.0, 241)
    ratio = wt.wab_magnitude(f, "iso2631-4") / wt.wab_magnitude(f, "en12299")
    dev = np.abs(ratio - 1.0)
    # model notes, section 4: "differ by up to about 13% between 4 and 16 Hz"
    assert dev.max() < 0.15
    assert dev.max() > 0.01


def _iso_by_hand(f):
    """|Wa·Wb| of ISO 8041 Wb written out from its constants, section by section.

    Band limit: Butterworth (Q1 = 1/sqrt(2)), |HP| = 1/sqrt(1 + (f1/f)^4),
    |LP| = 1/sqrt(1 + (f/f2)^4).  Transition: |1 + j f/f3| f4² / |f4² - f² + j f f4/Q4|.
    Step: K |f5² - f² + j f f5/Q5| / |f6² - f² + j f f6/Q6|, with K = 1.024, so
    that Wb(0) = 1.024 (2.5/4)² = 0.4.
    """
    hp = 1 / np.sqrt(1 + (0.4 / f) ** 4)
    lp = 1 / np.sqrt(1 + (f / 100.0) ** 4)
    tr = abs(1 + 1j * f / 16.0) * 16.0**2 / abs(16.0**2 - f**2 + 1j * f * 16.0 / 0.55)
    st = 1.024 * abs(2.5**2 - f**2 + 1j * f * 2.5 / 0.9) / abs(4.0**2 - f**2 + 1j * f * 4.0 / 0.95)
    return hp * lp * tr * st


@pytest.mark.parametrize(
    ("f_hz", "rounded"),
    # at 16 Hz (= f3 = f4) the transition is exactly Q4 sqrt(2) = 0.7778, giving 0.8103;
    # at 4 Hz (= f6) the step denominator is exactly j f6²/Q6, giving 0.8891
    [(16.0, 0.8103), (4.0, 0.8891)],
)
def test_iso_against_hand_formula(f_hz, rounded):
    value = wt.wab_magnitude(f_hz, "iso2631-4")
    assert value == pytest.approx(_iso_by_hand(f_hz), rel=1e-12)
    assert value == pytest.approx(rounded, abs=5e-5)


def test_low_frequency_gain_is_K():
    # both forms have Wb(0) = 0.4; at 1 Hz Wa is within 3% of 1
    for standard in ("en12299", "iso2631-4"):
        wb_low = wt.wab_magnitude(1.0, standard)
        assert 0.38 < wb_low < 0.40


def test_check_standard():
    assert wt.check_standard("en12299") == "en12299"
    assert wt.check_standard("ISO2631") == "iso2631-4"
    assert wt.check_standard("iso2631-4") == "iso2631-4"
    assert wt.check_standard("Sperling") == "sperling"
    for name in wt.STANDARDS:
        assert wt.check_standard(name) == name
    # the alias gives the very same filter
    np.testing.assert_array_equal(
        wt.wab_magnitude(F_TEST, "iso2631"), wt.wab_magnitude(F_TEST, "iso2631-4")
    )
    assert wt.wab_poles_residues("iso2631") is wt.wab_poles_residues("iso2631-4")


@pytest.mark.parametrize("bad", ["en-12299", "", None, 12299, "iso2631-2", "wk"])
def test_unknown_standard_raises(bad):
    with pytest.raises(InputError, match=re.escape(f"weighting = {bad!r}")) as info:
        wt.wab_magnitude(1.0, bad)
    assert isinstance(info.value, ValueError)
    assert info.value.name == "weighting"
    assert info.value.value == bad
    with pytest.raises(ValueError, match="must be one of en12299, iso2631-4, iso2631-1, sperling"):
        wt.wab_abcd(bad)


# ISO 2631-1:1997 Table 3, weighting Wk, factor x 1000 at the nominal one-third-octave
# frequencies 0.1-80 Hz (printed to 3 significant digits)
ISO2631_1_TABLE3_WK = {
    0.1: 31.2, 0.125: 48.6, 0.16: 79.0, 0.2: 121, 0.25: 182, 0.315: 263, 0.4: 352,
    0.5: 418, 0.63: 459, 0.8: 477, 1.0: 482, 1.25: 484, 1.6: 494, 2.0: 531, 2.5: 631,
    3.15: 804, 4.0: 967, 5.0: 1039, 6.3: 1054, 8.0: 1036, 10.0: 988, 12.5: 902,
    16.0: 768, 20.0: 636, 25.0: 513, 31.5: 405, 40.0: 314, 50.0: 246, 63.0: 186, 80.0: 132,
}  # fmt: skip


@pytest.mark.parametrize(("f_hz", "table"), ISO2631_1_TABLE3_WK.items())
def test_wk_against_iso2631_1_table3(f_hz, table):
    # within one unit of the table's last printed digit (0.1 below 0.16 Hz, 1 above);
    # the largest deviations are 0.55 (1.25 Hz) and 0.70 (16 Hz) of that unit
    unit = 0.1 if table < 100 else 1.0
    assert 1000 * wt.wab_magnitude(f_hz, "iso2631-1") == pytest.approx(table, abs=unit)


def test_wk_needs_butterworth_band_limit():
    # Table A.2 prints Q1 = 0.71; with it 0.5 Hz would come out 419.8, not 418 (Table 3)
    assert pytest.approx(1 / np.sqrt(2), rel=1e-15) == ISO2631_WK_Q1
    c = wt._CONSTANTS["iso2631-1"]._replace(Q1=0.71)
    assert 1000 * wt._iso_form_magnitude(c, np.array(0.5)) > 419.5


def test_wk_step_and_transition():
    # the step has unit high-frequency gain, so its DC gain (the K of eq. 27) is
    # (f5/f6)^2 = 2.37^2 / 3.35^2 = 5.6169 / 11.2225 = 0.50050345
    c = wt._CONSTANTS["iso2631-1"]
    assert pytest.approx(0.50050345, rel=1e-8) == c.K
    assert wt.wab_response(1e-9j, "iso2631-1") == pytest.approx(0.0, abs=1e-12)  # high-pass


@pytest.mark.parametrize(
    ("f_hz", "by_hand"),
    # |B_z| = 0.588 sqrt((1.911 f² + (0.25 f²)²) / ((1 − 0.277 f²)² + (1.563 f − 0.0368 f³)²)):
    # f = 1:  (1.911 + 0.0625) / (0.723² + 1.5262²) = 1.9735 / 2.85201544 = 0.691967 -> 0.489125
    # f = 2:  (7.644 + 1) / ((-0.108)² + 2.8316²)   = 8.644 / 8.02962256  = 1.076514 -> 0.610081
    # f = 10: (191.1 + 625) / (26.7² + 21.17²)      = 816.1 / 1161.0589   = 0.702891 -> 0.492971
    [(1.0, 0.489125), (2.0, 0.610081), (10.0, 0.492971)],
)
def test_sperling_by_hand(f_hz, by_hand):
    assert wt.wab_magnitude(f_hz, "sperling") == pytest.approx(by_hand, rel=2e-6)
    assert abs(wt.wab_response(2j * np.pi * f_hz, "sperling")) == pytest.approx(by_hand, rel=2e-6)


def test_sperling_rational_filter_is_the_formula():
    # the rational filter 0.588 (√1.911 p + 0.25 p²) / (1 + 1.563 p + 0.277 p² + 0.0368 p³),
    # p = s/2π, evaluated from its coefficients (numpy.polyval), has the formula's magnitude
    p = 1j * F_TEST
    num = 0.588 * np.polyval([0.25, np.sqrt(1.911), 0.0], p)
    den = np.polyval([0.0368, 0.277, 1.563, 1.0], p)
    np.testing.assert_allclose(
        num / den, wt.wab_response(2j * np.pi * F_TEST, "sperling"), rtol=1e-12
    )
    np.testing.assert_allclose(np.abs(num / den), wt.wab_magnitude(F_TEST, "sperling"), rtol=1e-12)
    # stable and minimum phase: poles and zeros in the closed left half-plane
    poles, _ = wt.wab_poles_residues("sperling")
    assert np.all(poles.real < 0)
    assert np.roots([0.25, np.sqrt(1.911)]).real[0] < 0


def test_sperling_peak():
    # module docstring: the peak of |B_z| is 0.8138 near 5.17 Hz
    f = np.linspace(1.0, 20.0, 190001)
    m = wt.wab_magnitude(f, "sperling")
    assert m.max() == pytest.approx(0.8138, abs=5e-5)
    assert f[m.argmax()] == pytest.approx(5.17, abs=0.01)
