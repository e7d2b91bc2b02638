"""Batched speeds and the profile maximum: the fast paths against the one-speed routes."""

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from railss.covariance.batched import covariance_batch, fallback_speeds
from railss.covariance.profile import _shape_rows
from railss.covariance.spectral import (
    _GAP,
    _min_gap,
    covariance_residue,
    spectral_model,
)
from railss.covariance.tables import _PAIR_J, _PAIR_K, _PAIR_LAG
from railss.model.eom import carbody_shape, model_bending
from railss.ride.comfort_index import comfort
from railss.ride.comfort_profile import profile_from_covariance, profile_max
from railss.track.excitation import axle_offsets
from railss.track.spectra import OMEGA_C, OMEGA_R
from railss.vehicle.beam import beam_modes
from railss.vehicle.params import Vehicle
from tests.conftest import perturbed_vehicle

A_GOOD = 4.032e-7


def _crossing_speeds(sm) -> np.ndarray:
    """Speeds (km/h, within 0.5-600) where a shaping pole -V Ω meets a real pole of G."""
    poles = sm.weighted_poles[0]
    real = -poles[poles.imag == 0].real
    v = np.concatenate([real / OMEGA_C, real / OMEGA_R]) * 3.6
    return v[(v > 0.6) & (v < 590)]


def _speeds(sm) -> np.ndarray:
    """200 speeds from 0.5 to 600 km/h, with any pole crossings in and near the gap."""
    extra = []
    for v in _crossing_speeds(sm):
        # on the crossing, inside the 1e-3 gap, and just outside it
        extra += [v, v * (1 + 3e-4), v * (1 - 6e-4), v * (1 + 5e-3), v * (1 - 5e-3)]
    extra = extra[:20]
    return np.sort(np.concatenate([np.geomspace(0.5, 600.0, 200 - len(extra)), extra]))


# Vehicle(c_xc=2e5): an overdamped bogie longitudinal mode with real poles near
# -0.856 and -137 rad/s (flexible), which the shaping poles -V Ω_c, -V Ω_r cross at
# about 3.7, 150 and 598 km/h; the perturbed vehicles are ±30 % on every parameter
VEHICLES = [
    pytest.param(Vehicle(c_xc=2e5), id="overdamped-x_b"),
    *(pytest.param(perturbed_vehicle(seed), id=f"random-{seed}") for seed in (21, 22, 23)),
]


@pytest.mark.parametrize("vehicle", VEHICLES)
@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_batched_covariance_agrees_with_one_speed_path(vehicle, model):
    sm = spectral_model(vehicle, model)
    kmh = _speeds(sm)
    assert len(kmh) == 200
    V = kmh / 3.6
    batch = covariance_batch(sm, V, A_GOOD)
    one = np.array([covariance_residue(sm, v, A_GOOD) for v in V])
    phi = carbody_shape(vehicle, np.linspace(0, vehicle.L, 7), model_bending(model, vehicle))
    a = np.einsum("pa,sab,pb->sp", phi, batch, phi)
    b = np.einsum("pa,sab,pb->sp", phi, one, phi)
    # relative, in N_MV ~ sqrt(variance)
    assert np.max(np.abs(np.sqrt(a / b) - 1)) < 1e-13
    if vehicle.c_xc == 2e5:
        # the test reaches the Lyapunov fallback at some speeds, and not at most
        slow = fallback_speeds(sm, V)
        assert 0 < slow.sum() < 20


def test_fallback_speeds_follow_the_one_speed_rule():
    # covariance_residue falls back when _min_gap(shaping poles, poles of G) < _GAP;
    # fallback_speeds solves that rule for the speed intervals in closed form
    sm = spectral_model(Vehicle(c_xc=2e5), "flexible")
    poles = sm.weighted_poles[0]
    centres = _crossing_speeds(sm) / 3.6
    V = np.concatenate([c * (1 + np.linspace(-3e-3, 3e-3, 601)) for c in centres])
    rule = np.array([_min_gap(np.array([-v * OMEGA_C, -v * OMEGA_R]), poles) < _GAP for v in V])
    fast = fallback_speeds(sm, V)
    # the two may differ only on the rounding boundary of the gap
    assert rule.sum() > 50
    assert np.sum(rule != fast) <= 2


def test_vehicle_with_coinciding_poles_takes_lyapunov_at_every_speed():
    # the vehicle of tests/test_comfort.py: a rigid-carbody pole on a Wa·Wb pole
    sm = spectral_model(Vehicle(k_zb=179875.154, c_zb=16300.8248), "rigid")
    V = np.array([10.0, 70.0]) / 3.6
    assert fallback_speeds(sm, V).all()
    batch = covariance_batch(sm, V, A_GOOD)
    for v, S in zip(V, batch, strict=True):
        np.testing.assert_allclose(S, covariance_residue(sm, v, A_GOOD), rtol=1e-13, atol=0)


def test_lag_groups_are_the_axle_pair_distances():
    # five distinct lags 0, 2a_b, 2(a_c - a_b), 2a_c, 2(a_c + a_b) for the ten pairs j <= k
    for vehicle in (Vehicle(), perturbed_vehicle(3)):
        tb = spectral_model(vehicle, "rigid").batch_tables.kernel
        off = axle_offsets(vehicle)
        np.testing.assert_allclose(tb.lags[_PAIR_LAG], off[_PAIR_J] - off[_PAIR_K], rtol=1e-15)
        a_c, a_b = vehicle.a_c, vehicle.a_b
        expected = [0, 2 * a_b, 2 * (a_c - a_b), 2 * a_c, 2 * (a_c + a_b)]
        np.testing.assert_allclose(tb.lags, expected, rtol=1e-15)


def test_comfort_rows_are_the_one_speed_values():
    v = perturbed_vehicle(7)
    speeds = [0.5, 33.0, 250.0, 600.0]
    r = comfort(v, speeds, models="both", x=[0.0, 5.5, v.L])
    for model in ("flexible", "rigid"):
        sm = spectral_model(v, model)
        phi = carbody_shape(v, [0.0, 5.5, v.L], model_bending(model, v))
        for kmh in speeds:
            S = covariance_residue(sm, kmh / 3.6, 1.08e-6)
            expected = 6 * 1.6448536269514722 * np.sqrt(np.einsum("pa,ab,pb->p", phi, S, phi))
            got = [row.N_MV for row in r.rows if row.model == model and row.speed_kmh == kmh]
            np.testing.assert_allclose(got, expected, rtol=1e-13)


def test_beam_shapes_are_shape_of_every_order():
    b = beam_modes(26.4, 4)
    xi = np.linspace(0, 26.4, 11)
    S = b.shapes(xi, 3)
    for d in range(4):
        np.testing.assert_allclose(S[d], b.shape(xi, d), rtol=1e-13, atol=1e-13 * b.beta[-1] ** d)


def test_shape_rows_match_carbody_shape_and_derivatives():
    v = perturbed_vehicle(4)
    x = np.linspace(0.3, v.L - 0.3, 9)
    rows = _shape_rows(v.L, v.carbody, x, 2, 2)
    np.testing.assert_allclose(rows[0], carbody_shape(v, x, 2), rtol=1e-14, atol=1e-14)
    # carbody_shape's derivative=1 is d/ds with s = L/2 - x, i.e. -d/dx
    np.testing.assert_allclose(rows[1], -carbody_shape(v, x, 2, 1), rtol=1e-14, atol=1e-14)
    h = 1e-4  # central difference of the first derivative, error ~ h²
    d2 = (
        _shape_rows(v.L, v.carbody, x + h, 2, 1)[1] - _shape_rows(v.L, v.carbody, x - h, 2, 1)[1]
    ) / (2 * h)
    np.testing.assert_allclose(rows[2], d2, rtol=1e-6, atol=1e-8)


def _reference_max(vehicle, S, nb, grid):
    """Grid maximum refined by scipy's bounded scalar minimiser, to 1e-12 L."""
    phi = carbody_shape(vehicle, grid, nb)
    v = np.einsum("pa,ab,pb->p", phi, S, phi)
    i = int(np.argmax(v))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]

    def f(t):
        p = carbody_shape(vehicle, [t], nb)[0]
        return -(p @ S @ p)

    res = minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": 1e-12})
    return (float(res.x), -res.fun) if -res.fun > v[i] else (float(grid[i]), v[i])


def test_profile_max_against_bounded_minimiser():
    v = Vehicle()
    rng = np.random.default_rng(1)
    # random covariances (many with the maximum inside the carbody) and real ones
    M = rng.normal(size=(300, 4, 4)) * np.array([1, 0.05, 1, 1])
    real = covariance_batch(spectral_model(v), [20.0, 70.0], 1e-6)
    S = np.concatenate([M @ np.swapaxes(M, 1, 2), real])
    x_max, N_max = profile_max(v, "flexible", S)
    grid = np.linspace(0, v.L, 265)
    ref = np.array([_reference_max(v, s, 2, grid) for s in S])
    interior = (x_max > 0) & (x_max < v.L)
    assert interior.sum() >= 3
    f_max = (N_max / (6 * 1.6448536269514722)) ** 2
    assert np.max(np.abs(x_max - ref[:, 0])) < 1e-6
    assert np.max(np.abs(f_max / ref[:, 1] - 1)) < 1e-13
    # never below the best grid value; the single-Σ form gives the same numbers
    # (to rounding: the grid product is one matrix product either way)
    for s, xm, nm in zip(S[:40], x_max, N_max, strict=False):
        N, x1, n1 = profile_from_covariance(v, s, 2, grid)
        assert nm >= N.max() * (1 - 1e-15)
        assert x1 == pytest.approx(xm, abs=1e-9)
        assert n1 == pytest.approx(nm, rel=1e-14)


def test_profile_max_rigid_is_at_an_end():
    # rigid carbody: phi = (1, L/2 - x), a convex quadratic in x, so the maximum is an end
    v = perturbed_vehicle(8)
    S = covariance_batch(spectral_model(v, "rigid"), np.array([30.0, 250.0]) / 3.6, 1e-6)
    x_max, N_max = profile_max(v, "rigid", S, n_points=3)
    assert set(x_max.tolist()) <= {0.0, v.L}
    for s, xm, nm in zip(S, x_max, N_max, strict=True):
        ends = carbody_shape(v, [0.0, v.L], 0)
        var = np.einsum("pa,ab,pb->p", ends, s, ends)
        assert nm == pytest.approx(6 * 1.6448536269514722 * np.sqrt(var.max()), rel=1e-14)
        assert xm == [0.0, v.L][int(np.argmax(var))]


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_a_speed_gives_the_same_bits_alone_or_in_any_batch(model):
    # chunked runs (executors, Dask) must reproduce a single call exactly
    v = perturbed_vehicle(9)
    sm = spectral_model(v, model)
    V = np.geomspace(0.5, 600.0, 300) / 3.6
    full = covariance_batch(sm, V, A_GOOD)
    x_max, N_max = profile_max(v, model, full)
    rows = comfort(v, V * 3.6, models=model, track=A_GOOD).rows
    for k in (1, 2, 3, 9, 64):
        for i in (0, 7, 150, 300 - k):
            part = slice(i, i + k)
            assert np.array_equal(covariance_batch(sm, V[part], A_GOOD), full[part])
            xm, nm = profile_max(v, model, full[part])
            assert np.array_equal(xm, x_max[part])
            assert np.array_equal(nm, N_max[part])
            got = comfort(v, V[part] * 3.6, models=model, track=A_GOOD).rows
            assert got == rows[3 * i : 3 * (i + k)]
