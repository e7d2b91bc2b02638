"""The batched residue form's kernel: its exponential, the point variances, and bitwise batching.

Expected values come from independent routes: numpy's element-by-element
complex exponential (libm), the Lyapunov form of the covariance
(:func:`railss.covariance.spectral.covariance_lyapunov`, no residues) and the
direct frequency integral (:func:`railss.covariance.integral.covariance_integral`).
"""

import numpy as np
import pytest

from railss.covariance.batched import covariance_batch, fallback_speeds, point_variance_batch
from railss.covariance.integral import covariance_integral
from railss.covariance.kernel import (
    _BATCH,
    _BLOCK,
    complex_exp,
    kernel_values,
    residue_kernel,
    shaped_entries,
)
from railss.covariance.profile import point_variances
from railss.covariance.spectral import covariance_lyapunov, spectral_model
from railss.model.eom import carbody_shape, model_bending
from railss.track.excitation import shaping_factor
from railss.track.spectra import OMEGA_C, OMEGA_R
from railss.vehicle.params import Vehicle
from tests.conftest import perturbed_vehicle

A_GOOD = 4.032e-7


def _ulp_error(got: np.ndarray, ref: np.ndarray) -> float:
    """Largest |got - ref| in units of the last place of |ref| (the modulus, for complex)."""
    return float(np.max(np.abs(got - ref) / np.spacing(np.abs(ref))))


@pytest.mark.parametrize("scale", [1.0, 30.0, 1e3, 1e5, 8e5, 1e7])
def test_complex_exp_agrees_with_numpy_to_a_few_units_in_the_last_place(scale):
    rng = np.random.default_rng(int(scale))
    z = -rng.uniform(0, 40, 20000) + 1j * rng.uniform(-scale, scale, 20000)
    assert _ulp_error(complex_exp(z), np.exp(z)) <= 4.0


def test_complex_exp_at_the_quadrant_boundaries_and_special_points():
    k = np.arange(-400, 401)
    y = np.concatenate([k * np.pi / 2, k * np.pi / 4, [0.0, -0.0, 1e-300, 2.0**19 * np.pi / 2]])
    y = np.concatenate([y, np.nextafter(y, np.inf), np.nextafter(y, -np.inf)])
    for x in (0.0, -1.0, -700.0):
        z = x + 1j * y
        got, ref = complex_exp(z), np.exp(z)
        # absolute error against the modulus: cos or sin may be 0 at these angles
        assert np.max(np.abs(got - ref)) <= 4 * np.spacing(np.abs(ref)).max()
    assert complex_exp(np.array([-800.0 + 3j]))[0] == 0
    assert complex_exp(np.zeros((2, 3), complex)).shape == (2, 3)


@pytest.mark.parametrize("model", ["flexible", "rigid"])
@pytest.mark.parametrize("seed", [31, 32])
def test_point_variances_against_the_lyapunov_form(model, seed):
    v = perturbed_vehicle(seed)
    sm = spectral_model(v, model)
    x = np.array([0.0, 0.3 * v.L, v.L / 2, v.L])
    phi = carbody_shape(v, x, model_bending(model, v))
    V = np.geomspace(0.5, 600.0, 16) / 3.6
    got = point_variance_batch(sm, V, A_GOOD, phi)
    ref = np.array([phi @ covariance_lyapunov(sm, float(u), A_GOOD) @ phi.T for u in V])
    np.testing.assert_allclose(got, np.diagonal(ref, axis1=1, axis2=2), rtol=1e-11)
    # and the same numbers as phi Σ phiᵀ of the whole batched covariance
    whole = point_variances(covariance_batch(sm, V, A_GOOD), phi)
    np.testing.assert_allclose(got, whole, rtol=1e-13)


def test_point_variances_against_the_direct_integral():
    v = Vehicle()
    sm = spectral_model(v, "flexible")
    phi = carbody_shape(v, [0.0, v.L / 2, v.L], model_bending("flexible", v))
    for kmh in (40.0, 250.0):
        S, _ = covariance_integral(sm, kmh / 3.6, A_GOOD, rtol=1e-11)
        ref = np.einsum("pa,ab,pb->p", phi, S, phi)
        got = point_variance_batch(sm, [kmh / 3.6], A_GOOD, phi)[0]
        np.testing.assert_allclose(got, ref, rtol=1e-8)


def test_point_variances_at_fallback_speeds_take_the_lyapunov_form():
    v = Vehicle(c_xc=2e5)  # real poles that the shaping poles cross (tests/test_batched.py)
    sm = spectral_model(v, "flexible")
    poles = sm.weighted_poles[0]
    real = -poles[poles.imag == 0].real
    crossing = np.concatenate([real / OMEGA_C, real / OMEGA_R])  # m/s: -V Ω on a pole
    crossing = crossing[(crossing > 0.2) & (crossing < 160)]
    V = np.sort(np.concatenate([np.geomspace(0.5, 600.0, 200) / 3.6, crossing * (1 + 2e-4)]))
    slow = fallback_speeds(sm, V, A_GOOD)
    assert slow.any()
    assert not slow.all()
    phi = carbody_shape(v, [0.0, v.L], model_bending("flexible", v))
    got = point_variance_batch(sm, V, A_GOOD, phi)
    check = np.flatnonzero(slow | (np.arange(len(V)) % 25 == 0))  # the fallback and a few others
    ref = [phi @ covariance_lyapunov(sm, float(V[i]), A_GOOD) @ phi.T for i in check]
    np.testing.assert_allclose(got[check], np.diagonal(ref, axis1=1, axis2=2), rtol=1e-10)


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_a_speed_gives_the_same_bits_in_every_place_of_a_block_and_chunk(model):
    # the shared tables' products take blocks of _BLOCK speeds padded with zeros, and
    # chunks of 500: a speed alone, at each place of a block, or across a chunk's end
    v = perturbed_vehicle(33)
    sm = spectral_model(v, model)
    phi = carbody_shape(v, [0.0, v.L / 2, v.L], model_bending(model, v))
    V = np.geomspace(0.5, 600.0, 1100) / 3.6
    full_var, full_S = point_variance_batch(sm, V, A_GOOD, phi), covariance_batch(sm, V, A_GOOD)
    for start in (0, 3, 7, 495, 499, 500, 1093):
        for k in (1, 2, _BLOCK - 1, _BLOCK, _BLOCK + 1, 2 * _BLOCK + 3):
            part = slice(start, min(start + k, len(V)))
            assert np.array_equal(point_variance_batch(sm, V[part], A_GOOD, phi), full_var[part])
            assert np.array_equal(covariance_batch(sm, V[part], A_GOOD), full_S[part])


def test_kernel_values_are_the_kernel_chunk_by_chunk():
    # kernel_values: residue_kernel and the shaping entries on chunks of _BATCH speeds,
    # joined; against those calls made here one chunk at a time, and at no speed at all
    sm = spectral_model(Vehicle(), "flexible")
    tb = sm.batch_tables
    nc = sm.n_carbody
    rows, cols = np.triu_indices(nc)
    shaping = shaping_factor(A_GOOD)
    V = np.geomspace(1.0, 500.0, 2 * _BATCH + 37) / 3.6
    got = kernel_values(tb.kernel, V, shaping, tb.T, (rows, cols))
    parts = []
    for i in range(0, len(V), _BATCH):
        fixed, left, right = residue_kernel(tb.kernel, V[i : i + _BATCH], shaping, tb.T)
        parts.append(fixed + shaped_entries(left, right, rows, cols))
    np.testing.assert_array_equal(got, np.concatenate(parts))
    assert kernel_values(tb.kernel, V[:0], shaping, tb.T, (rows, cols)).shape == (0, len(rows))
    S = covariance_batch(sm, V, A_GOOD)  # the same entries, through the public route
    np.testing.assert_array_equal(got, S[:, rows, cols])


@pytest.mark.parametrize("A", [1e-100, 1e-200, 1e-300])
def test_variances_are_proportional_to_A_down_to_the_smallest_A(A):
    # eq. (23): the track's spectrum, hence every variance, is proportional to A; the
    # kernel keeps A out of its weights κ (κ_a κ_b ∝ A² underflowed below A ~ 1e-150 and
    # gave NaN), so that a tiny A scales the variances of the paper's A exactly
    import control as ct

    from railss.ride.comfort_index import comfort
    from railss.track.standard import ore_b176

    v = Vehicle()
    skyhook = ct.ss([], [], [], -2e4 * np.eye(2), inputs=["v_pivot1", "v_pivot2"],
                    outputs=["F_sec1", "F_sec2"])  # fmt: skip
    speeds = [20.0, 120.0, 250.0, 400.0]
    for K in (None, skyhook):
        for model in ("flexible", "rigid"):
            ref = comfort(v, speeds, models=model, track=A_GOOD, controller=K).data["a_w_rms"]
            got = comfort(v, speeds, models=model, track=ore_b176(A), controller=K).data["a_w_rms"]
            np.testing.assert_allclose(got, ref * np.sqrt(A / A_GOOD), rtol=3e-15, atol=0)


def test_an_A_below_the_smallest_is_refused():
    from railss.errors import InputError
    from railss.track.spectra import MIN_TRACK_A, track_constant
    from railss.track.standard import ore_b176

    assert track_constant(MIN_TRACK_A) == MIN_TRACK_A
    for refuse, name in ((lambda: track_constant(MIN_TRACK_A / 2), "track_A"),
                         (lambda: ore_b176(5e-324), "A")):  # fmt: skip
        with pytest.raises(InputError) as exc:
            refuse()
        assert exc.value.name == name
        assert "1e-300" in str(exc.value)
