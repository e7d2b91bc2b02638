"""Tests of railss.timedomain.scatter: the predicted scatter of a finite-record mean square."""

from __future__ import annotations

import math

import numpy as np
import pytest

from railss.covariance.spectral import spectral_model
from railss.model.eom import carbody_shape
from railss.ride.comfort_index import PHI_95, comfort
from railss.timedomain.scatter import predicted_scatter
from railss.track.excitation import axle_offsets
from railss.track.spectra import temporal_psd
from railss.vehicle.params import Vehicle

A_POOR = 1.080e-6  # paper, section 3.1


# ------------------------------------------------------------ scatter of the estimate
def _weighted_density(v, phi, V, omega):
    """G_y(ω) of the weighted acceleration at the points phi, by the direct formula of eq. (29)."""
    sm = spectral_model(v, "flexible")
    tau = axle_offsets(v) / V
    G = sm.G(1j * omega)
    h = np.einsum("njc,nj,pc->np", G, np.exp(1j * omega[:, None] * tau[None, :]), phi)
    return temporal_psd(omega, V, A_POOR)[:, None] * np.abs(h) ** 2


@pytest.mark.parametrize("kmh", [200.0, 5.0])
def test_scatter_of_a_long_record_matches_frequency_integral(kmh):
    # T ≫ correlation time: Var(mean square) → (2/T) ∫ R² dτ = (2/(πT)) ∫_0^∞ G_y² dω
    # (Parseval); G_y on a grid resolving the delay ripple (period π / max τ).
    v = Vehicle()
    phi = carbody_shape(v, [3.7, 13.2, 22.7], 2)
    V, T = kmh / 3.6, 1e9
    tau_max = np.max(axle_offsets(v)) / V
    top = 2 * np.pi * (400.0 if kmh > 50 else 60.0)
    omega = np.linspace(0.0, top, int(top / min(np.pi / (16 * 2 * tau_max), 0.05)) + 1)
    Gy = _weighted_density(v, phi, V, omega)
    var_ref = np.trapezoid(Gy, omega, axis=0) / np.pi
    cv_ref = np.sqrt(2 * np.trapezoid(Gy**2, omega, axis=0) / np.pi / T) / var_ref / 2
    var, cv = predicted_scatter(spectral_model(v, "flexible"), phi, V, A_POOR, T)
    np.testing.assert_allclose(var, var_ref, rtol=1e-6)
    np.testing.assert_allclose(cv, cv_ref, rtol=1e-5)


def test_scatter_of_a_short_record_is_the_exact_finite_time_variance():
    # Var(mean square over T) = (4/T) ∫_0^T (1 − τ/T) R(τ)² dτ, with R(τ) here from
    # an FFT of G_y (R = (1/π) ∫_0^∞ G_y cos ωτ dω, trapezoid in ω, 0.5 ms in τ).
    # T = 5 s is the EN 12299 window; the long-record formula is 4-6 % high there.
    v = Vehicle()
    phi = carbody_shape(v, [3.7, 13.2, 22.7], 2)
    V, T = 200 / 3.6, 5.0
    n, dw = 2**18, 2 * np.pi / 400.0  # R repeats every 400 s, far beyond its decay
    omega = dw * np.arange(n + 1)
    Gy = _weighted_density(v, phi, V, omega)
    R = np.fft.irfft(Gy, axis=0)[: n + 1] * n * dw / np.pi
    tau = np.pi / omega[-1] * np.arange(n + 1)
    keep = tau <= T
    integral = np.trapezoid((1 - tau[keep, None] / T) * R[keep] ** 2, tau[keep], axis=0)
    cv_ref = np.sqrt(4 * integral / T) / R[0] / 2
    var, cv = predicted_scatter(spectral_model(v, "flexible"), phi, V, A_POOR, T)
    np.testing.assert_allclose(R[0], var, rtol=1e-6)
    np.testing.assert_allclose(cv, cv_ref, rtol=1e-4)
    _, cv_long = predicted_scatter(spectral_model(v, "flexible"), phi, V, A_POOR, 1e9)
    assert np.all(cv < 0.97 * cv_long * math.sqrt(1e9 / T))  # the finite-T effect is real


def test_predicted_variance_matches_comfort():
    sm = spectral_model(Vehicle(), "flexible")
    phi = carbody_shape(Vehicle(), [3.7, 13.2, 22.7], 2)
    var, _ = predicted_scatter(sm, phi, 200 / 3.6, A_POOR, 600.0)
    ref = comfort(Vehicle(), 200, models="flexible")
    np.testing.assert_allclose(6 * PHI_95 * np.sqrt(var), [r.N_MV for r in ref.rows], rtol=1e-4)
