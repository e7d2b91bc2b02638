"""Tests of railss.timedomain.cascade: the modal, first-order-hold cascade vehicle → Wa·Wb."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from railss.covariance.spectral import spectral_model
from railss.model.eom import carbody_shape
from railss.model.statespace import first_order
from railss.standards.weighting import wab_abcd
from railss.timedomain.cascade import (
    accelerations,
    modal_cascade,
    transient_time,
    weighted_response,
)
from railss.track.sampled import axle_inputs
from railss.vehicle.params import Vehicle

A_POOR = 1.080e-6  # paper, section 3.1


# ------------------------------------------------------- vehicle and weighting
def _cascade_reference(v, model, phi, u, dt, raw=False):
    """Dense state space of vehicle → Wa·Wb per point, first-order hold via expm, plain loop.

    With ``raw`` also the unweighted point accelerations ``phi (C x + D u)``.
    """
    sm = spectral_model(v, model)
    A, B, C, D = sm.state_space
    Aw, Bw, Cw, _ = wab_abcd()
    nv, P = A.shape[0], phi.shape[0]
    n = nv + 8 * P
    Ac, Bc, Cc = np.zeros((n, n)), np.zeros((n, 4)), np.zeros((P, n))
    Ac[:nv, :nv], Bc[:nv] = A, B
    for p in range(P):
        sl = slice(nv + 8 * p, nv + 8 * (p + 1))
        Ac[sl, sl] = Aw
        Ac[sl, :nv] = Bw @ (phi[p : p + 1] @ C)
        Bc[sl] = Bw @ (phi[p : p + 1] @ D)
        Cc[p, sl] = Cw[0]
    M = np.zeros((n + 8, n + 8))
    M[:n, :n], M[:n, n : n + 4], M[n : n + 4, n + 4 :] = Ac * dt, Bc * dt, np.eye(4)
    E = scipy.linalg.expm(M)
    Phi, G1, G2 = E[:n, :n], E[:n, n : n + 4], E[:n, n + 4 :]
    x = -np.linalg.solve(Ac, Bc @ u[0])  # static equilibrium, as in weighted_response
    y, a = np.empty((len(u), P)), np.empty((len(u), P))
    for k in range(len(u)):
        y[k] = Cc @ x
        a[k] = phi @ (C @ x[:nv] + D @ u[k])
        if k + 1 < len(u):
            x = Phi @ x + G1 @ u[k] + G2 @ (u[k + 1] - u[k])
    return (a, y) if raw else y


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_modal_recursion_equals_dense_first_order_hold(model):
    v = Vehicle()
    phi = carbody_shape(v, [3.7, 13.2, 22.7], 2 if model == "flexible" else 0)
    dt = 1e-3
    u, _ = axle_inputs(v, 200 / 3.6, dt * np.arange(1500), rng=np.random.default_rng(1))
    cascade = modal_cascade(spectral_model(v, model), phi)
    y = weighted_response(cascade, u, dt)
    ref = _cascade_reference(v, model, phi, u, dt)
    np.testing.assert_allclose(y, ref, rtol=0, atol=1e-10 * np.abs(ref).max())


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_unweighted_accelerations_equal_dense_first_order_hold(model):
    # the same dense expm reference, read before the weighting: phi (C x + D u)
    v = Vehicle()
    phi = carbody_shape(v, [3.7, 13.2, 22.7], 2 if model == "flexible" else 0)
    dt = 1e-3
    u, _ = axle_inputs(v, 200 / 3.6, dt * np.arange(1500), rng=np.random.default_rng(4))
    cas = modal_cascade(spectral_model(v, model), phi)
    a, a_w = accelerations(cas, u, dt)
    a_ref, y_ref = _cascade_reference(v, model, phi, u, dt, raw=True)
    np.testing.assert_allclose(a, a_ref, rtol=0, atol=1e-10 * np.abs(a_ref).max())
    np.testing.assert_allclose(a_w, y_ref, rtol=0, atol=1e-10 * np.abs(y_ref).max())
    # the weighted part is the very computation of weighted_response, to the bit
    np.testing.assert_array_equal(a_w, weighted_response(cas, u, dt))


def test_folded_realization_equals_physical_model_with_eta_dot():
    # first_order (inputs eta and eta_dot) driven by a piecewise-linear eta and its
    # piecewise-constant derivative, integrated exactly step by step, gives the same
    # carbody accelerations as the folded realization (eta only) used by the simulation.
    v = Vehicle()
    sm = spectral_model(v, "flexible")
    A, B = first_order(sm.eom)
    n, nc, nx = sm.eom.n_dof, sm.n_carbody, A.shape[0]
    Ae, Be, Ce, De = sm.state_space
    dt = 1e-3
    u, _ = axle_inputs(v, 200 / 3.6, dt * np.arange(400), rng=np.random.default_rng(8))

    def hold(Am, Bm):  # Φ, ∫e^{Aσ}dσ B, and the ramp term, for inputs Bm
        m = Bm.shape[1]
        M = np.zeros((nx + 2 * m, nx + 2 * m))
        M[:nx, :nx], M[:nx, nx : nx + m], M[nx : nx + m, nx + m :] = Am * dt, Bm * dt, np.eye(m)
        E = scipy.linalg.expm(M)
        return E[:nx, :nx], E[:nx, nx : nx + m], E[:nx, nx + m :]

    Phi, G1, G2 = hold(A, B)
    Phe, G1e, G2e = hold(Ae, Be)
    x = -np.linalg.solve(A, B[:, :4] @ u[0])  # at rest on eta = u[0]
    xt = x - B[:, 4:] @ u[0]  # the folded state x̃ = x − B_dot eta
    for k in range(len(u) - 1):
        du = u[k + 1] - u[k]
        x = Phi @ x + G1[:, :4] @ u[k] + G2[:, :4] @ du + G1[:, 4:] @ (du / dt)
        xt = Phe @ xt + G1e @ u[k] + G2e @ du
        a_phys = A[n : n + nc] @ x + B[n : n + nc, :4] @ u[k + 1]
        a_fold = Ce @ xt + De @ u[k + 1]
        np.testing.assert_allclose(a_fold, a_phys, rtol=0, atol=1e-9 * np.abs(a_phys).max())
    np.testing.assert_array_equal(B[n : n + nc, 4:], 0.0)  # no direct eta_dot term


def test_hold_error_is_small_on_one_profile():
    # The same profile simulated at 4 kHz and (every 4th sample) at 1 kHz:
    # the first-order hold biases the variance by about ∫(sinc⁴ − 1) G_y, i.e.
    # -8e-5 .. -3e-4 here (docs/simulation.rst), so the r.m.s. values agree to 1e-3.
    v = Vehicle()
    phi = carbody_shape(v, [3.7, 13.2, 22.7], 2)
    cascade = modal_cascade(spectral_model(v, "flexible"), phi)
    dt = 2.5e-4
    u, _ = axle_inputs(v, 200 / 3.6, dt * np.arange(int(60 / dt)), rng=np.random.default_rng(3))
    k0 = int(20 / dt)
    fine = weighted_response(cascade, u, dt)[k0::4]
    coarse = weighted_response(cascade, u[::4], 4 * dt)[k0 // 4 :]
    ratio = np.sqrt(np.mean(coarse**2, axis=0) / np.mean(fine**2, axis=0))
    np.testing.assert_allclose(ratio, 1.0, atol=1e-3)


def test_transient_time_from_slowest_pole():
    # 10 / min(-Re λ) over the vehicle (first_order) and Wa·Wb poles
    v = Vehicle()
    sm = spectral_model(v, "flexible")
    lam = np.concatenate(
        [np.linalg.eigvals(first_order(sm.eom)[0]), np.linalg.eigvals(wab_abcd()[0])]
    )
    cascade = modal_cascade(sm, carbody_shape(v, [13.2], 2))
    assert transient_time(cascade) == pytest.approx(10 / np.min(-lam.real), rel=1e-10)
    assert 10 < transient_time(cascade) < 20  # carbody bounce, ζ_c = 0.12 at 1 Hz
