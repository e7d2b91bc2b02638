"""Tests of railss.active.closedloop: exact closed-loop comfort against independent routes."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest
from conftest import perturbed_vehicle

import railss
from railss.active.closedloop import closed_loop
from railss.active.loopcov import actuator_rows, loop_covariances, loop_integral, loop_response
from railss.errors import InputError
from railss.model.eom import carbody_shape
from railss.ride.comfort_index import comfort, n_mv
from railss.ride.comfort_profile import comfort_profile
from railss.track.excitation import axle_offsets
from railss.track.spectra import temporal_psd
from railss.vehicle.params import Vehicle

A_POOR = 1.080e-6  # paper, section 3.1


def skyhook(C: float) -> ct.StateSpace:
    """The textbook skyhook F_sec_i = -C v_pivot_i as a static gain."""
    return ct.ss(
        [], [], [], -C * np.eye(2),
        inputs=["v_pivot1", "v_pivot2"], outputs=["F_sec1", "F_sec2"],
    )  # fmt: skip


def dynamic_controller(n: int = 20, seed: int = 1, scale: float = 1.0) -> ct.StateSpace:
    """A stable random controller with feedthrough, reading signals of every kind.

    acc_bogie1 has eta' feedthrough (primary dampers) and acc_centre force
    feedthrough (the algebraic loop); F_x13p2 is a carbody actuator.
    """
    rng = np.random.default_rng(seed)
    ins = ["v_pivot1", "v_pivot2", "acc_bogie1", "acc_centre", "d_sec2", "w_x3p7"]
    outs = ["F_sec1", "F_sec2", "F_x13p2"]
    Ak = -np.diag(rng.uniform(5, 200, n)) + rng.normal(0, 3, (n, n))
    gain = np.array([2e2, 2e2, 10, 10, 1e3, 1e3]) * scale
    Bk = rng.normal(0, 1, (n, 6)) * gain
    Ck = rng.normal(0, 1, (3, n)) * 10
    Dk = rng.normal(0, 1, (3, 6)) * np.array([3e3, 3e3, 10, 50, 1e4, 1e4]) * scale
    return ct.ss(Ak, Bk, Ck, Dk, inputs=ins, outputs=outs)


def nmv_at(vehicle, model, S, xs):
    phi = carbody_shape(vehicle, xs, 2 if model == "flexible" else 0)
    return n_mv(np.einsum("pa,ab,pb->p", phi, S, phi))


# ------------------------------------------------------------ covariance = integral
CASES = [
    # (vehicle seed or None for Table 1, controller, model, speeds km/h)
    (None, "dynamic", "flexible", (2.0, 20.0, 250.0, 500.0)),  # 1 km/h: 26 s of integral
    (None, "dynamic", "rigid", (20.0, 500.0)),
    (None, "skyhook", "flexible", (5.0, 250.0)),
    (None, "skyhook", "rigid", (120.0,)),
    (11, "dynamic", "flexible", (3.0, 420.0)),
    (12, "dynamic", "rigid", (160.0,)),
    (13, "skyhook", "flexible", (60.0, 300.0)),
]


@pytest.mark.parametrize(("seed", "kind", "model", "speeds"), CASES)
def test_covariance_equals_direct_integral(seed, kind, model, speeds):
    v = Vehicle() if seed is None else perturbed_vehicle(seed)
    K = dynamic_controller(scale=0.5) if kind == "dynamic" else skyhook(3e4)
    cl = closed_loop(v, model, K)
    xs = np.linspace(0, v.L, 7)
    for kmh in speeds:
        V = kmh / 3.6
        S, _ = loop_covariances(cl, V, A_POOR)
        ref, err = loop_integral(cl, V, A_POOR)
        # the reference solves the loop at each frequency from M, C, K, the sensor
        # rows and K(iω): no closed-loop state space; delays exact
        assert np.max(np.abs(nmv_at(v, model, S, xs) / nmv_at(v, model, ref, xs) - 1)) < 1e-8
        assert err < 1e-9, (kmh, err)


def test_closed_loop_pole_on_a_track_filter_pole():
    # at V = -λ/Ω_c the shaping filter's pole -V Ω_c sits on a closed-loop pole λ: the
    # residue form's simple-pole sums break there, the joint-state form must not
    from railss.active.loopcov import _SHAPING_GAP, _min_gap, _modal
    from railss.track.spectra import OMEGA_C

    v = Vehicle()
    cl = closed_loop(v, "flexible", dynamic_controller(scale=0.5))
    lam = cl.poles[(np.abs(cl.poles.imag) < 1e-9) & (-cl.poles.real * 3.6 / OMEGA_C < 500)]
    V = -lam.real.max() / OMEGA_C
    assert _min_gap(np.array([-V * OMEGA_C]), _modal(cl).poles) < _SHAPING_GAP
    S, _ = loop_covariances(cl, V, A_POOR)
    ref, _ = loop_integral(cl, V, A_POOR)
    xs = np.linspace(0, v.L, 7)
    assert np.max(np.abs(nmv_at(v, "flexible", S, xs) / nmv_at(v, "flexible", ref, xs) - 1)) < 1e-8


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_joint_state_form_on_a_pole_against_the_lyapunov_form(model):
    # the joint-state form takes every axle pair at once; at the coincidences of the
    # test above (the slowest and the fastest real pole below 500 km/h) both of its
    # covariances against the Lyapunov chain, which has no residues and no pair sums
    from railss.active.loopcov import _modal_covariance
    from railss.track.spectra import OMEGA_C

    cl = closed_loop(Vehicle(), model, dynamic_controller(scale=0.5))
    lam = cl.poles[(np.abs(cl.poles.imag) < 1e-9) & (-cl.poles.real * 3.6 / OMEGA_C < 500)]
    nc = cl.n_carbody
    for V in (-lam.real.max() / OMEGA_C, -lam.real.min() / OMEGA_C):
        X = _modal_covariance(cl, V, A_POOR)
        acc, aux = loop_covariances(cl, V, A_POOR, method="lyapunov")
        for x, y in ((X[:nc, :nc], acc), (X[nc:, nc:], aux)):
            d = np.sqrt(np.outer(np.diag(y), np.diag(y)))  # entry scale (Cauchy-Schwarz)
            assert np.max(np.abs(x - y) / d) < 1e-10  # 9e-12 seen (flexible, 50 km/h)


def _phi_by_quadrature(q: complex, s: float, d: float) -> complex:
    """∫_0^d e^{q(d-u)} e^{s u} du by adaptive quadrature, real and imaginary parts."""
    from scipy.integrate import quad

    def part(u, which):
        return getattr(np.exp(q * (d - u) + s * u), which)

    re = quad(part, 0, d, args=("real",), epsabs=0, epsrel=1e-13)[0]
    return re + 1j * quad(part, 0, d, args=("imag",), epsabs=0, epsrel=1e-13)[0]


def test_phi_of_arrays_is_phi_of_each_pair():
    # _phi of the joint-state form at all (shaping pole, lag) pairs at once, against one
    # call per pair, on both of its branches: the series where |(p - s) Δ| < 0.1
    from railss.active.loopcov import _phi

    p = np.array([-0.5 + 2j, -3.0 + 0j, -40.0 + 150j, -7.0 + 1e-9j])
    s, dt = np.array([-3.0 + 1e-4, -11.0]), np.array([0.0, 1e-3, 0.03, 0.4, 2.5])
    got = _phi(p, s, dt[:, None])
    assert got.shape == (5, 2, 4)
    near = np.abs((p - s[:, None]) * dt[:, None, None]) < 0.1
    assert near.any()
    assert not near.all()
    for i, d in enumerate(dt):
        for j, sj in enumerate(s):
            assert np.array_equal(got[i, j], _phi(p, sj, d))
            with np.errstate(divide="ignore", invalid="ignore"):
                closed = (np.exp(p * d) - np.exp(sj * d)) / (p - sj)
            far = ~near[i, j]
            np.testing.assert_allclose(got[i, j][far], closed[far], rtol=1e-13)
            for n in np.flatnonzero(near[i, j]):  # the series against the integral itself
                ref = _phi_by_quadrature(p[n], sj, d)
                assert abs(got[i, j, n] - ref) <= 3e-13 * abs(ref)


@pytest.mark.parametrize("kmh", [2.0, 250.0])
def test_lyapunov_form_agrees(kmh):
    cl = closed_loop(perturbed_vehicle(5), "flexible", dynamic_controller(seed=3, scale=0.5))
    a, aux_a = loop_covariances(cl, kmh / 3.6, A_POOR)
    b, aux_b = loop_covariances(cl, kmh / 3.6, A_POOR, method="lyapunov")
    for x, y in ((a, b), (aux_a, aux_b)):
        d = np.sqrt(np.outer(np.diag(x), np.diag(x)))  # entry scale (Cauchy-Schwarz)
        # the Lyapunov chain (170 states, lags up to 39 s at 2 km/h) keeps about 2e-9
        assert np.max(np.abs(x - y) / d) < 1e-8


# ------------------------------------------------------------ physics
@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_zero_skyhook_is_the_passive_vehicle(model):
    speeds = [1.0, 80.0, 250.0, 500.0]
    passive = comfort(Vehicle(), speeds, models=model, x=np.linspace(0, 26.4, 9))
    active = comfort(
        Vehicle(), speeds, models=model, x=np.linspace(0, 26.4, 9), controller=skyhook(0)
    )
    a = np.array([r.N_MV for r in active.rows])
    p = np.array([r.N_MV for r in passive.rows])
    np.testing.assert_allclose(a, p, rtol=1e-12, atol=0)
    assert all(r.force_rms_N == 0 and r.power_mean_W == 0 for r in active.actuators)


def test_skyhook_reduces_n_mv_at_the_pivots():
    passive = comfort(Vehicle(), 250, at=["front", "rear"])
    active = comfort(Vehicle(), 250, at=["front", "rear"], controller=skyhook(2e4))
    for p, a in zip(passive.rows, active.rows, strict=True):
        assert a.N_MV < 0.9 * p.N_MV, (p, a)
    # the skyhook force opposes the absolute velocity, so it mostly dissipates
    assert all(r.power_mean_W < 0 for r in active.actuators)


def test_transfer_function_controller_and_result_table():
    # a first-order roll-off skyhook, given as a transfer-function matrix
    K = ct.tf(
        [[[-2e4], [0]], [[0], [-2e4]]], [[[0.01, 1], [1]], [[1], [0.01, 1]]],
        inputs=["v_pivot1", "v_pivot2"], outputs=["F_sec1", "F_sec2"],
    )  # fmt: skip
    res = comfort(Vehicle(), [200, 250], models="both", controller=K)
    assert len(res.actuators) == 2 * 2 * 2
    d = res.to_dict()
    assert set(d) == {"results", "actuators"}
    assert set(d["actuators"][0]) >= {"speed_kmh", "model", "name", "force_rms_N", "stroke_rms_m"}
    assert "F_sec2" in res.table()
    assert "stroke rms" in res.table()
    assert "actuators" not in comfort(Vehicle(), 250).to_dict()
    prof = comfort_profile(Vehicle(), 250, controller=K, n_points=11)
    cl = closed_loop(Vehicle(), "flexible", K)
    S, _ = loop_covariances(cl, 250 / 3.6, A_POOR)
    np.testing.assert_allclose(prof.N_MV, nmv_at(Vehicle(), "flexible", S, prof.x_m), rtol=1e-13)


def _spectral_integral(h, omega, V):
    """(1/π) ∫ G(ω) h(ω) dω on a fine grid (trapezoid), h already combined over the axles."""
    return np.trapezoid(temporal_psd(omega, V, A_POOR) * h, omega) / np.pi


def _evaluate(A, B, C, D, omega):
    """C (iωI - A)⁻¹ B + D by the eigenvectors of A: shape (outputs, inputs, len(omega))."""
    lam, W = np.linalg.eig(A)
    CW, WB = C @ W, np.linalg.solve(W, B)
    return (
        np.einsum("ov,vn,vi->oin", CW, 1.0 / (1j * omega[None, :] - lam[:, None]), WB)
        + D[:, :, None]
    )


def test_actuator_table_against_the_interconnected_plant():
    # independent route: python-control's own interconnection of railss.plant and K,
    # its frequency response from (eta_j, eta_j'), the exact delays, and a dense
    # trapezoid integral of G(ω) |K y|², |d_sec|² and Re(F conj(iω d_sec))
    v = Vehicle()
    K = dynamic_controller(scale=0.5)
    D = K.D.copy()
    D[:, 2] = 0.0  # no direct acc_bogie1 term: forces then decay fast enough for a finite grid
    K = ct.ss(K.A, K.B, K.C, D, inputs=K.input_labels, outputs=K.output_labels)
    P = railss.plant(v, "flexible", at=["centre"], x=[3.7], actuators_x=[13.2])
    # K as a system from every plant output to every plant input (zero elsewhere)
    i_in = [P.output_labels.index(n) for n in K.input_labels]
    i_out = [P.input_labels.index(n) for n in K.output_labels]
    Sy, Su = np.eye(P.noutputs)[i_in], np.eye(P.ninputs)[i_out].T
    Kfull = ct.ss(K.A, K.B @ Sy, Su @ K.C, Su @ K.D @ Sy)
    loop = ct.feedback(P, Kfull, sign=1)  # external inputs add to P's inputs
    kmh = 250.0
    V = kmh / 3.6
    omega = np.linspace(1e-4, 4000.0, 200_001)
    # the loop python-control closed, evaluated as C (iωI - A)⁻¹ B + D
    G = _evaluate(loop.A, loop.B[:, :8], loop.C, loop.D[:, :8], omega)
    Y = G[:, :4] + 1j * omega * G[:, 4:]  # per axle, eta' = iω eta
    Kw = _evaluate(K.A, K.B, K.C, K.D, omega)
    F = np.einsum("oin,ijn->ojn", Kw, Y[i_in])  # the forces K·y
    rows_d = [P.output_labels.index(n) for n in ("d_sec1", "d_sec2")]
    H = np.concatenate([F, Y[rows_d]])
    h = np.einsum("ojn,jn->on", H, np.exp(1j * omega[None, :] * (axle_offsets(v) / V)[:, None]))
    cl = closed_loop(v, "flexible", K)
    _, aux = loop_covariances(cl, V, A_POOR)
    rows = actuator_rows(cl, kmh, aux)
    for i, row in enumerate(rows):
        ref = np.sqrt(_spectral_integral(np.abs(h[i]) ** 2, omega, V))
        assert row.force_rms_N == pytest.approx(ref, rel=2e-5), row.name
    for i, name in enumerate(("F_sec1", "F_sec2")):
        ref = np.sqrt(_spectral_integral(np.abs(h[3 + i]) ** 2, omega, V))
        assert rows[i].stroke_rms_m == pytest.approx(ref, rel=2e-5), name
        power = _spectral_integral(np.real(h[i] * np.conj(1j * omega * h[3 + i])), omega, V)
        assert rows[i].power_mean_W == pytest.approx(power, rel=1e-4, abs=1e-6 * abs(power))
    assert rows[2].stroke_rms_m is None
    # the direct closed-loop solve gives the same forces as python-control's loop
    _, force = loop_response(cl, omega[::1000])
    np.testing.assert_allclose(force, F[:, :, ::1000].transpose(2, 0, 1), rtol=1e-8)


# ------------------------------------------------------------ bad controllers
def test_unstable_closed_loop_names_the_pole():
    # positive velocity feedback far above the secondary damping: negative damping
    with pytest.raises(InputError, match="closed-loop pole") as exc:
        comfort(Vehicle(), 250, controller=skyhook(-5e5))
    assert exc.value.name == "controller"


def test_singular_algebraic_loop():
    P = railss.plant(Vehicle(), at=["centre"], actuators_x=[13.2])
    d = P.D[P.output_labels.index("acc_centre"), P.input_labels.index("F_x13p2")]
    # u = y / d: then I - D_K D_F = 0, no unique force
    K = ct.ss([], [], [], [[1.0 / d]], inputs=["acc_centre"], outputs=["F_x13p2"])
    with pytest.raises(InputError, match="algebraic loop") as exc:
        closed_loop(Vehicle(), "flexible", K)
    assert "acc_centre" in str(exc.value)


@pytest.mark.parametrize(
    ("K", "name", "fragment"),
    [
        (ct.tf([1, 0, 0], [1, 1], inputs="v_pivot1", outputs="F_sec1"), "controller", "proper"),
        (ct.ss(-1, 1, 1, 0, dt=0.01, inputs="v_pivot1", outputs="F_sec1"), "controller", "contin"),
        (
            ct.ss([], [], [], [[1.0]], inputs="v_roof", outputs="F_sec1"),
            "controller input",
            "v_roof",
        ),
        (ct.ss([], [], [], [[1.0]], inputs="v_x99", outputs="F_sec1"), "controller input", "v_x99"),
        (
            ct.ss([], [], [], [[1.0]], inputs="v_pivot1", outputs="F_roof"),
            "controller output",
            "F_roof",
        ),
        (
            ct.ss([], [], [], [[1.0]], inputs="v_pivot1", outputs="F_x3p70"),
            "controller output",
            "x3p7",
        ),
        (ct.ss([], [], [], [[1.0]]), "controller input", r"u\[0\]"),
        (np.eye(2), "controller", "StateSpace"),
    ],
)
def test_bad_controllers_are_input_errors(K, name, fragment):
    with pytest.raises(InputError, match=fragment) as exc:
        comfort(Vehicle(), 250, controller=K)
    assert exc.value.name == name


# ------------------------------------------------------------ time domain
def test_simulation_in_closed_loop_agrees_with_spectral():
    # the closed loop's modal cascade driven over a random track: as the passive test
    # of tests/test_simulate.py, a 600-s record is within 6 % (> 3 predicted sd)
    from railss.timedomain.run import simulate

    K = dynamic_controller(scale=0.5)
    D = K.D.copy()
    D[:, 2] = 0.0  # no straight acc_bogie1 -> force term (the run's inputs are displacements)
    K = ct.ss(K.A, K.B, K.C, D, inputs=K.input_labels, outputs=K.output_labels)
    for controller in (skyhook(2e4), K):
        run = simulate(Vehicle(), 200, duration=600.0, seed=2024, controller=controller)
        ref = comfort(Vehicle(), 200, controller=controller)
        np.testing.assert_allclose(run.N_MV_spectral, [r.N_MV for r in ref.rows], rtol=1e-12)
        err = run.N_MV_time / run.N_MV_spectral - 1
        assert np.all(np.abs(err) < 0.06), err
        assert np.all(run.cv_time < 0.02)
        # the actuators over the same record (railss.timedomain.actuator_records): the exact values
        # are comfort(..., controller=K).actuators; each record r.m.s. (force, stroke)
        # lies within 4 of its predicted standard deviations of them (railss.timedomain.scatter's
        # exact integral, 1.6-2.1 % of the value here; measured at most 1.2 sd)
        acts = run.actuators
        assert acts.names == tuple(r.name for r in ref.actuators)
        exact = [(r.force_rms_N, r.power_mean_W) for r in ref.actuators]
        np.testing.assert_allclose(acts.force_rms_spectral, [f for f, _ in exact], rtol=1e-10)
        np.testing.assert_allclose(acts.power_mean_spectral, [w for _, w in exact], rtol=1e-10)
        for r in ref.actuators[:2]:  # F_sec1, F_sec2 and their strokes d_sec1, d_sec2
            k = int(r.name[-1]) - 1
            assert acts.stroke_rms_spectral[k] == pytest.approx(r.stroke_rms_m, rel=1e-10)
        for rms, exact_rms, cv in (
            (acts.force_rms, acts.force_rms_spectral, acts.cv_force),
            (acts.stroke_rms, acts.stroke_rms_spectral, acts.cv_stroke),
        ):
            sd = (rms / exact_rms - 1) / cv
            assert np.all(np.abs(sd) < 4), sd
            assert np.all((cv > 0.005) & (cv < 0.03)), cv
    passive = comfort(Vehicle(), 200)
    assert run.N_MV_spectral[0] != pytest.approx(passive.rows[0].N_MV, rel=1e-3)
    with pytest.raises(InputError, match="feedthrough"):
        simulate(Vehicle(), 200, duration=60.0, controller=dynamic_controller(scale=0.5))


# ------------------------------------------------------- nearly singular loops
def _self_cancelling_gain(eps):
    # a static gain acc_x13p2 -> F_x13p2 with 1 - D_K D_F = eps; D_F, the
    # plant's feedthrough from the force to the acceleration at its own point
    from railss.active.plant import plant_matrices

    pm = plant_matrices(None, "flexible", x=[13.2], actuators_x=[13.2], n_bending=2)
    DF = pm.select(outputs=["acc_x13p2"]).D[0, 8 + pm.inputs[8:].index("F_x13p2")]
    return ct.ss([], [], [], [[(1 - eps) / DF]], inputs=["acc_x13p2"], outputs=["F_x13p2"])


@pytest.mark.parametrize("eps", [1e-3, 2e-5])
def test_nearly_singular_loop_accepted_within_the_threshold_is_exact(eps):
    # condition numbers 1e3 and 5e4 (<= LOOP_COND_MAX): the covariance against
    # the direct integral, the independent route, to 1e-8
    K = _self_cancelling_gain(eps)
    a = comfort(None, 250, at="centre", controller=K, models="flexible")
    b = comfort(None, 250, at="centre", controller=K, models="flexible", method="integral")
    assert pytest.approx(b.rows[0].N_MV, rel=1e-8) == a.rows[0].N_MV


@pytest.mark.parametrize("eps", [1e-6, 1e-8, 1e-11])
def test_nearly_singular_loop_is_refused(eps):
    # at 1e-11 the covariance once gave N_MV = 10.13 against 1.0006 by the integral
    with pytest.raises(InputError, match=r"nearly singular \(condition number"):
        closed_loop(None, "flexible", _self_cancelling_gain(eps))


def test_integrator_refusal_states_the_tolerance():
    K = ct.ss([[0.0]], [[1.0]], [[-1e3]], [[0.0]], inputs=["v_pivot1"], outputs=["F_sec1"])
    with pytest.raises(InputError, match=r"Re s < -1e-12·max\(\|s\|, 1 rad/s\)"):
        closed_loop(None, "flexible", K)
