"""Tests of railss.track.sampled: exact samples of the random track of eq. (23)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
import scipy.signal

from railss.errors import InputError
from railss.track.excitation import axle_offsets
from railss.track.sampled import axle_inputs, random_profile, sample_profile
from railss.track.spectra import OMEGA_C, OMEGA_R, irregularity_variance, spatial_psd
from railss.vehicle.params import Vehicle

A_POOR = 1.080e-6  # paper, section 3.1
KAPPA = math.sqrt(A_POOR) * OMEGA_C / (OMEGA_C - OMEGA_R)


def autocorrelation(xi):
    """R(ξ) of eq. (23), by hand: S = κ²|1/(iΩ+Ω_r) − 1/(iΩ+Ω_c)|², two OU terms.

    ``E[z_a(ξ) z_b(0)] = e^{−Ω_a |ξ|} / (Ω_a + Ω_b)`` gives
    ``R = κ² (α e^{−Ω_r|ξ|} − β e^{−Ω_c|ξ|})`` with the α, β below.
    """
    wr, wc = OMEGA_R, OMEGA_C
    alpha = (wc - wr) / (2 * wr * (wr + wc))
    beta = (wc - wr) / (2 * wc * (wr + wc))
    xi = np.abs(xi)
    return KAPPA**2 * (alpha * np.exp(-wr * xi) - beta * np.exp(-wc * xi))


# ------------------------------------------------------------------ track
def test_autocorrelation_helper_matches_variance():
    # R(0) = σ² (eq. 25 in closed form, railss.track.spectra)
    assert autocorrelation(0.0) == pytest.approx(irregularity_variance(A_POOR), rel=1e-13)


def test_sampler_matches_van_loan_reference():
    # Independent route: the 2-state OU pair z' = −Λ z + b w advanced with
    # expm and the Van Loan integral of the noise covariance, sample by sample,
    # on uneven gaps; the same standard normals must give the same profile.
    rng = np.random.default_rng(5)
    x = np.cumsum(rng.uniform(0.0, 3.0, 400))
    x[10] = x[9]  # a repeated position
    eta = sample_profile(x, track=A_POOR, rng=np.random.default_rng(11))
    g = np.random.default_rng(11).standard_normal((2, len(x)))
    lam = np.array([OMEGA_R, OMEGA_C])
    Am = -np.diag(lam)
    b = np.ones((2, 1))
    P = scipy.linalg.solve_continuous_lyapunov(Am, -b @ b.T)
    z = np.linalg.cholesky(P) @ g[:, 0]
    ref = [KAPPA * (z[0] - z[1])]
    for k, h in enumerate(np.diff(x)):
        M = scipy.linalg.expm(np.block([[Am, b @ b.T], [np.zeros((2, 2)), -Am.T]]) * h)
        Phi = M[:2, :2]
        Q = M[:2, 2:] @ Phi.T
        L = np.zeros((2, 2))
        if h > 0:
            L = np.linalg.cholesky((Q + Q.T) / 2)
        z = Phi @ z + L @ g[:, k + 1]
        ref.append(KAPPA * (z[0] - z[1]))
    np.testing.assert_allclose(eta, ref, rtol=0, atol=1e-12 * np.abs(ref).max())
    assert eta[10] == eta[9]


def test_same_seed_same_profile():
    a = random_profile(500.0, 0.5, seed=3)
    b = random_profile(500.0, 0.5, seed=3)
    c = random_profile(500.0, 0.5, seed=4)
    np.testing.assert_array_equal(a.eta_m, b.eta_m)
    assert not np.allclose(a.eta_m, c.eta_m)
    assert len(a) == 1001
    assert a.x_m[-1] == pytest.approx(500.0)


def test_sample_variance_of_long_profile():
    # Mean square over a length Lt of a stationary Gaussian process:
    # Var = (2/Lt) ∫_{-∞}^{∞} R(ξ)² dξ (Lt ≫ 1/Ω_r = 48.5 m); the integral of
    # R² is done here by quadrature of the closed-form R.
    Lt, dx = 400_000.0, 2.0
    prof = random_profile(Lt, dx, track="poor", seed=7)
    ms = np.mean(prof.eta_m**2)
    xi = np.linspace(0, 3000, 300_001)
    int_R2 = 2 * np.trapezoid(autocorrelation(xi) ** 2, xi)
    sd = math.sqrt(2 * int_R2 / Lt)
    var = irregularity_variance(A_POOR)
    assert sd / var < 0.02  # the test is sharp enough to mean something
    assert abs(ms - var) < 3 * sd


@pytest.mark.parametrize("lag", [0.05, 5.0, 60.0])
def test_lag_correlation_is_exact_at_any_lag(lag):
    # Independent pairs (ξ, ξ + lag), 2 km apart (correlation e^{−Ω_r 2000} ~ 1e-18):
    # the sample correlation has standard error (1 − ρ²)/sqrt(N).
    n = 20_000
    start = 2000.0 * np.arange(n)
    x = np.column_stack([start, start + lag]).ravel()
    eta = sample_profile(x, track=A_POOR, rng=np.random.default_rng(21)).reshape(n, 2)
    rho = autocorrelation(lag) / autocorrelation(0.0)
    est = np.mean(eta[:, 0] * eta[:, 1]) / np.mean(eta**2)
    assert abs(est - rho) < 4 * (1 - rho**2) / math.sqrt(n) + 1e-4


def test_welch_psd_matches_eq23():
    # The samples' density is S folded about the sampling wave number:
    # one-sided density per (cycles/m) = 2 Σ_m S(2π k + m 2π/dx) (σ² = (1/π)∫_0^∞ S dΩ).
    # Welch, Hann window, 50 % overlap, K segments: relative sd per bin about
    # sqrt(1.06/K); Hann bins are correlated over about 1.5 bins, so a band of
    # M bins averages to sd sqrt(1.06 * 1.5 / (K M)).
    dx, nper = 0.25, 2048
    n = 2**18
    prof = random_profile((n - 1) * dx, dx, seed=13)
    k, Pxx = scipy.signal.welch(prof.eta_m, fs=1 / dx, nperseg=nper, detrend=False)
    m = np.arange(-200, 201)
    S_fold = spatial_psd(np.abs(2 * np.pi * k[:, None] + m[None, :] * 2 * np.pi / dx), A_POOR)
    ratio = Pxx / (2 * S_fold.sum(axis=1))
    K = 2 * n // nper - 1
    for lo, hi in [(20, 100), (100, 400), (400, len(k) - 1)]:
        band = ratio[lo:hi]
        sd = math.sqrt(1.06 * 1.5 / (K * len(band)))
        assert abs(band.mean() - 1) < 4 * sd, (lo, hi, band.mean(), sd)
    # and no single bin strays beyond 5 sd of one Welch estimate
    assert np.all(np.abs(ratio[20:-1] - 1) < 5 * math.sqrt(1.06 / K))


def test_axle_inputs_come_from_one_profile_with_geometric_delays():
    # At V = 40 m/s and dt = 1 ms the grid step is 0.04 m, which divides the axle
    # spacings of Table 1: 2 a_b = 2.56 m, 2 a_c = 19 m, 2 a_c - 2 a_b = 16.44 m and
    # 2 a_c + 2 a_b = 21.56 m (64, 475, 411 and 539 steps).
    v = Vehicle()
    V, dt = 40.0, 1e-3
    t = dt * np.arange(3000)
    eta, pos = axle_inputs(v, V, t, rng=np.random.default_rng(2))
    np.testing.assert_allclose(pos - V * t[:, None], np.broadcast_to(axle_offsets(v), pos.shape))
    sd = math.sqrt(irregularity_variance(A_POOR))
    np.testing.assert_allclose(eta[64:, 1], eta[:-64, 0], atol=1e-6 * sd)  # axle 2 trails axle 1
    np.testing.assert_allclose(eta[539:, 3], eta[:-539, 0], atol=1e-6 * sd)  # axle 4
    np.testing.assert_allclose(eta[475:, 2], eta[:-475, 0], atol=1e-6 * sd)  # 2 a_c = 19 m
    np.testing.assert_allclose(eta[411:, 2], eta[:-411, 1], atol=1e-6 * sd)  # axles 2-3


def test_bad_profile_input():
    with pytest.raises(InputError, match="non-decreasing"):
        sample_profile([0.0, 2.0, 1.0], rng=np.random.default_rng(0))
    with pytest.raises(InputError, match="dx"):
        random_profile(10.0, 0.0)
