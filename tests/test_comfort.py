"""N_MV: covariance method against the direct integral and the Lyapunov form."""

import numpy as np
import pytest

from railss.covariance.integral import covariance_integral
from railss.covariance.spectral import covariance_residue, spectral_model
from railss.errors import InputError
from railss.model.eom import carbody_shape
from railss.ride.comfort_index import PHI_95, carbody_covariance, comfort, n_mv
from railss.ride.comfort_profile import comfort_profile
from railss.track.spectra import irregularity_variance
from railss.vehicle.params import Vehicle
from tests.conftest import perturbed_vehicle

SPEEDS = [1.0, 7.0, 30.0, 90.0, 180.0, 250.0, 330.0, 500.0]


def _point_variances(vehicle, S, nb, xs):
    phi = carbody_shape(vehicle, xs, nb)
    return np.einsum("pa,ab,pb->p", phi, S, phi)


def test_phi_95():
    from scipy.stats import norm

    assert norm.ppf(0.95) == pytest.approx(PHI_95, rel=1e-15)
    assert n_mv(1.0) == pytest.approx(6 * 1.6448536269514722)


@pytest.mark.parametrize(("model", "nb"), [("flexible", 2), ("rigid", 0)])
def test_covariance_agrees_with_integral_on_speed_grid(model, nb):
    v = Vehicle()
    sm = spectral_model(v, model)
    xs = np.linspace(0, v.L, 7)
    for kmh in SPEEDS:
        V = kmh / 3.6
        cov = covariance_residue(sm, V, 1.08e-6)
        ref, err = covariance_integral(sm, V, 1.08e-6)
        a, b = _point_variances(v, cov, nb, xs), _point_variances(v, ref, nb, xs)
        # N_MV ~ sqrt(variance): 1e-8 on N_MV is 2e-8 on the variance
        assert np.max(np.abs(np.sqrt(a / b) - 1)) < 1e-8, kmh
        assert err < 1e-9  # the integral's own error estimate


@pytest.mark.parametrize("seed", [11, 12, 13, 14])
def test_random_vehicles_covariance_vs_integral(seed):
    v = perturbed_vehicle(seed)
    xs = np.linspace(0, v.L, 5)
    for model, nb in (("flexible", 2), ("rigid", 0)):
        sm = spectral_model(v, model)
        for kmh in (3.0, 120.0, 420.0):
            a = _point_variances(v, covariance_residue(sm, kmh / 3.6, 4.032e-7), nb, xs)
            b = _point_variances(v, covariance_integral(sm, kmh / 3.6, 4.032e-7)[0], nb, xs)
            assert np.max(np.abs(np.sqrt(a / b) - 1)) < 1e-8, (seed, model, kmh)


@pytest.mark.parametrize("kmh", [2.0, 160.0, 450.0])
def test_lyapunov_form_agrees(kmh):
    v = perturbed_vehicle(5)
    for model in ("flexible", "rigid"):
        a = carbody_covariance(v, kmh, model=model)
        b = carbody_covariance(v, kmh, model=model, method="lyapunov")
        d = np.sqrt(np.outer(np.diag(a), np.diag(a)))  # entry scale (Cauchy-Schwarz)
        assert np.max(np.abs(a - b) / d) < 1e-9


@pytest.mark.parametrize("kmh", [0.5, 2.0])
def test_lyapunov_form_against_integral_at_low_speed(kmh):
    # the reference is the direct integral (independent of both exact forms);
    # at low speed the displacement-driven chain lost seven digits to the
    # quasi-static following of the slow track (1.3e-7 at 2 km/h)
    from railss.covariance.spectral import covariance_lyapunov

    v = perturbed_vehicle(5)
    sm = spectral_model(v, "flexible")
    ref, err = covariance_integral(sm, kmh / 3.6, 1.08e-6, rtol=1e-11)
    lyap = covariance_lyapunov(sm, kmh / 3.6, 1.08e-6)
    d = np.sqrt(np.outer(np.diag(ref), np.diag(ref)))
    assert err < 1e-12
    assert np.max(np.abs(lyap - ref) / d) < 1e-9


def test_acceleration_response_has_a_double_zero_at_rest():
    # the Lyapunov chain feeds the vehicle the track's acceleration, which is
    # exact because G(0) = G'(0) = 0: a constant or ramp track displacement
    # leaves the carbody unaccelerated
    sm = spectral_model(perturbed_vehicle(3), "flexible")
    A, B, C, D = sm.state_space
    G0 = D - C @ np.linalg.solve(A, B)
    G1 = -C @ np.linalg.solve(A, np.linalg.solve(A, B))
    assert np.max(np.abs(G0)) < 1e-12 * np.max(np.abs(D))
    assert np.max(np.abs(G1)) < 1e-12 * np.max(np.abs(D))


def test_integral_error_estimate_holds_at_low_speed():
    v = Vehicle()
    sm = spectral_model(v, "flexible")
    ref, err = covariance_integral(sm, 1 / 3.6, 1.08e-6, rtol=1e-6)
    exact = covariance_residue(sm, 1 / 3.6, 1.08e-6)
    d = np.sqrt(np.outer(np.diag(exact), np.diag(exact)))
    actual = np.max(np.abs(ref - exact) / d)
    assert actual <= max(err, 1e-12)
    assert err <= 1e-6


def test_bogie_shift_symmetry_and_track_scaling():
    # N_MV scales with sqrt(A) (linear system, eq. 25)
    r1 = comfort(speeds_kmh=200, track=1.08e-6)
    r2 = comfort(speeds_kmh=200, track=4 * 1.08e-6)
    for a, b in zip(r1, r2, strict=True):
        assert pytest.approx(2 * a.N_MV, rel=1e-12) == b.N_MV
    assert (
        pytest.approx(r1.rows[0].N_MV * np.sqrt(4.032e-7 / 1.08e-6), rel=1e-12)
        == comfort(speeds_kmh=200, track="good").rows[0].N_MV
    )


def test_covariance_against_plain_trapezoid_integral():
    # a second, deliberately plain reference: eq. (29) by the trapezoid rule on a fine
    # uniform grid with numpy only (same matrices, independent quadrature and delay
    # handling), to 1e-4
    v = Vehicle()
    sm = spectral_model(v, "rigid")
    V = 150 / 3.6
    w = np.linspace(1e-3, 2 * np.pi * 200, 400001)
    q = sm.eom.frequency_response(w)[:, :2, :]
    from railss.standards.weighting import wab_response
    from railss.track.excitation import axle_offsets
    from railss.track.spectra import temporal_psd

    tau = axle_offsets(v) / V
    h = -(w**2)[:, None] * np.einsum("ncj,nj->nc", q, np.exp(1j * w[:, None] * tau))
    dens = temporal_psd(w, V, 1.08e-6) * np.abs(wab_response(1j * w)) ** 2 * np.abs(h[:, 0]) ** 2
    var = np.trapezoid(dens, w) / np.pi
    S = covariance_residue(sm, V, 1.08e-6)
    assert S[0, 0] == pytest.approx(var, rel=1e-4)


def test_irregularity_variance_is_speed_independent():
    # notes section 4: sigma^2 = A Omega_c / (2 Omega_r (Omega_r + Omega_c)) ~ 2.56e-5 m^2
    assert irregularity_variance(1.08e-6) == pytest.approx(2.56e-5, rel=2e-3)


def test_result_object_and_table():
    r = comfort(speeds_kmh=[100, 250], models="both", at=["front", "centre"], x=[5.0])
    assert len(r) == 2 * 2 * 3
    assert [row.point for row in r.rows[:3]] == ["front", "centre", "x=5"]
    assert r.rows[2].x_m == 5.0
    crit = r.critical()
    assert len(crit) == 4
    for c in crit:
        same = [x for x in r.rows if x.model == c.model and x.speed_kmh == c.speed_kmh]
        assert max(x.N_MV for x in same) == c.N_MV
    text = r.table()
    assert text.count("*") == 4 + 1  # one mark per (model, speed) and the legend
    d = r.to_dict()["results"][0]
    assert set(d) >= {"speed_kmh", "model", "point", "x_m", "N_MV"}
    assert d["N_MV"] == pytest.approx(6 * PHI_95 * d["a_w_rms"])


def test_integral_method_through_api():
    a = comfort(speeds_kmh=250, models="both")
    b = comfort(speeds_kmh=250, models="both", method="integral")
    for x, y in zip(a, b, strict=True):
        assert pytest.approx(y.N_MV, rel=1e-9) == x.N_MV


def test_profile_matches_points_and_max():
    v = Vehicle()
    prof = comfort_profile(v, 250, model="flexible", n_points=133)
    pts = comfort(v, 250, x=[0.0, 13.2, 26.4])
    assert prof.N_MV[0] == pytest.approx(pts.rows[0].N_MV, rel=1e-12)
    assert prof.N_MV[66] == pytest.approx(pts.rows[1].N_MV, rel=1e-12)
    assert prof.N_max >= prof.N_MV.max() - 1e-12
    # the maximum from a much finer grid is no larger
    fine = comfort_profile(v, 250, n_points=2641)
    assert fine.N_MV.max() <= prof.N_max + 1e-9
    assert prof.x_max == pytest.approx(fine.x_m[np.argmax(fine.N_MV)], abs=0.011)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"speeds_kmh": 0.0}, "speed"),
        ({"speeds_kmh": float("nan")}, "speed"),
        ({"speeds_kmh": 601.0}, "speed"),
        ({"models": "elastic"}, "model"),
        ({"x": [-0.1]}, "x"),
        ({"at": ["middle"]}, "point"),
        ({"track": "bumpy"}, "track"),
        ({"track": -1.0}, "track_A"),
        ({"method": "magic"}, "method"),
        ({"standard": "din"}, "weighting"),
    ],
)
def test_bad_inputs(kwargs, name):
    with pytest.raises(InputError) as exc:
        comfort(**kwargs)
    assert name in str(exc.value)


def test_pade_view_converges_at_high_speed_and_is_a_control_system():
    from railss.design.pade import pade_n_mv, pade_system

    sys = pade_system(speed_kmh=500, order=6, at=["centre"])
    assert sys.input_labels == ["eta1"]
    assert sys.output_labels == ["acc_centre"]
    exact = np.array([r.N_MV for r in comfort(speeds_kmh=500)])
    err = [np.max(np.abs(pade_n_mv(speed_kmh=500, order=n) / exact - 1)) for n in (2, 8)]
    # docs/comfort.rst table: order 8 is within 0.1 % at 500 km/h, order 2 is tens of %
    assert err[1] < 2e-3 < 0.05 < err[0]
    with pytest.raises(InputError, match="order"):
        pade_system(order=12)


def test_numpy_speeds_accepted():
    a = comfort(speeds_kmh=np.arange(100, 301, 100))
    b = comfort(speeds_kmh=[100.0, 200.0, 300.0])
    assert [r.N_MV for r in a] == [r.N_MV for r in b]
    with pytest.raises(InputError, match="speed"):
        comfort(speeds_kmh=np.array([True]))


def test_coinciding_poles_fall_back_to_lyapunov():
    # a primary suspension tuned so that a rigid-carbody pole sits on a Wa·Wb pole
    # (found in review): the residue form would divide by a near-zero gap
    v = Vehicle(k_zb=179875.154, c_zb=16300.8248)
    sm = spectral_model(v, "rigid")
    assert not sm.residue_form_ok
    a = comfort(v, 250, models="rigid")
    b = comfort(v, 250, models="rigid", method="integral")
    for x, y in zip(a, b, strict=True):
        assert pytest.approx(y.N_MV, rel=1e-8) == x.N_MV
    assert spectral_model(Vehicle(), "flexible").residue_form_ok


@pytest.mark.parametrize(
    ("changes", "fragment"),
    [
        ({"c_zc": 0.0, "c_zb": 0.0, "c_xc": 0.0, "c_thc": 0.0, "zeta_s": 0.0}, "damped"),
        ({"m_c": 1e-300}, "m_c = 1e-300: must lie between"),  # refused by Vehicle itself
        ({"EI": 1e300}, "EI = 1e.300: must lie between"),
    ],
)
def test_vehicles_without_finite_n_mv_are_input_errors(changes, fragment):
    with pytest.raises(InputError, match=fragment):
        comfort(Vehicle(**changes), 250)


def test_integral_refuses_speeds_it_cannot_bound():
    with pytest.raises(InputError, match="too low for the direct integral"):
        comfort(speeds_kmh=0.05, method="integral")
    # the covariance method has no such limit
    assert comfort(speeds_kmh=0.05).rows[0].N_MV > 0


@pytest.mark.parametrize(
    ("call", "name", "value"),
    [
        (lambda: comfort("x"), "vehicle", "'x'"),
        (lambda: comfort(at=5), "at", "5"),
        (lambda: comfort(at=[]), "points", "[]"),
        (lambda: comfort(x=[]), "points", "[]"),
        (lambda: comfort(speeds_kmh=[]), "speeds_kmh", "[]"),
        (lambda: comfort(speeds_kmh=10**400), "speed", "1000"),
        (lambda: comfort_profile(n_points=float("inf")), "n_points", "inf"),
        (lambda: comfort_profile(n_points=2), "n_points", "2"),
    ],
)
def test_api_errors_name_parameter_value_and_rule(call, name, value):
    with pytest.raises(InputError) as exc:
        call()
    msg = str(exc.value)
    assert msg.startswith(f"{name} = {value}")
    assert "must" in msg


def test_named_points_have_clean_positions():
    r = comfort(speeds_kmh=250)
    assert [row.x_m for row in r] == [3.7, 13.2, 22.7]
