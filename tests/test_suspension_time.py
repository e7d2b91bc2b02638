"""The suspension outputs' r.m.s. from a simulated run against ``comfort(suspension=True)``.

The run is written here from the paper alone: the track profile and its
slope sampled exactly on a 0.04 m grid (the shaping filter of eq. (25),
discretised exactly; 0.04 m divides the axle spacings of eq. (6), so the
four axles read the same samples, shifted); the vehicle of eqs. (8)-(14)
in physical coordinates driven through its modes by a first-order hold of
η (the track-rate input folded into the state, ``x̃ = x − B_η' η``); the
deflections and the wheel forces from their definitions: the carbody at the
pivot minus the bogie, the bogie at the axle minus the track, and
``Q_dyn = 2 k_zb d_prim + 2 c_zb d_prim'``.

The band is 4 predicted standard deviations of the r.m.s. of a T-second
record: for a Gaussian output, ``Var(mean square) = (2π/T) ∫_0^∞ s(ω)² dω``
with ``s`` its one-sided density (``σ² = ∫_0^∞ s dω``), from a direct
frequency response of the same model.
"""

import numpy as np
import scipy.linalg
import scipy.signal
from suspension_outputs import suspension_rows

from railss.model.eom import physical_model
from railss.ride.comfort_index import comfort
from railss.track.excitation import axle_offsets, shaping_matrices, temporal_density
from railss.vehicle.params import Vehicle

KMH, STEP, T, T0 = 200.0, 0.04, 200.0, 20.0  # speed, grid (m), record and run-in (s)


def _track(V, h, n, rng):
    """[η, η'] of the leading reference at times 0, h, ... (exact: the filter's own modes)."""
    Af, Bf = shaping_matrices("poor", V)
    P = scipy.linalg.solve_continuous_lyapunov(Af, -Bf @ Bf.T)
    Phi = scipy.linalg.expm(Af * h)
    Q = P - Phi @ P @ Phi.T  # covariance of one step's noise, stationary form
    noise = rng.standard_normal((n, 2)) @ np.linalg.cholesky(Q).T
    mu, W = np.linalg.eig(Phi)  # two real modes
    m = noise @ np.linalg.inv(W).T
    modal = np.column_stack(
        [scipy.signal.lfilter([1.0], [1.0, -mu[i].real], m[:, i]) for i in range(2)]
    )
    return modal @ W.T.real


def _simulate(v, rng):
    V = KMH / 3.6
    h = STEP / V
    off = axle_offsets(v)
    shift = np.round((off - off.min()) / STEP).astype(int)
    assert np.allclose(shift * STEP, off - off.min(), atol=1e-9)  # the grid fits the axles
    n = round((T + T0) / h)
    s = _track(V, h, n + shift.max(), rng)
    eta = np.column_stack([s[shift[j] : shift[j] + n, 0] for j in range(4)])
    eta_dot = np.column_stack([s[shift[j] : shift[j] + n, 1] for j in range(4)])
    eom = physical_model(v, "flexible")
    k = eom.n_dof
    Minv = np.linalg.inv(eom.M)
    A = np.block([[np.zeros((k, k)), np.eye(k)], [-Minv @ eom.K, -Minv @ eom.C]])
    Be = np.vstack([np.zeros((k, 4)), Minv @ eom.R])
    Bd = np.vstack([np.zeros((k, 4)), Minv @ eom.P])
    Bh = Be + A @ Bd  # x̃ = x − B_η' η is driven by η alone
    Cq, Cv, De, Dd = suspension_rows(v, eom)
    Cx = np.hstack([Cq, Cv])
    lam, X = np.linalg.eig(A)
    left, right = np.linalg.solve(X, Bh), Cx @ X
    y = eta @ (Cx @ Bd + De).T + eta_dot @ Dd.T
    for i, la in enumerate(lam):  # each mode: the exact response to η linear between samples
        z = la * h
        E = np.exp(z)
        b1 = (E - 1 - z) / (la * z)
        b0 = (E - 1) / la - b1
        mode = scipy.signal.lfilter([b1, b0], [1.0, -E], eta @ left[i])
        y += np.outer(mode, right[:, i]).real
    return y[round(T0 / h) :], V


def _predicted_cv(v, V, variance):
    """Relative standard deviation of the T-second r.m.s. of each output (module text)."""
    eom = physical_model(v, "flexible")
    Cq, Cv, De, Dd = suspension_rows(v, eom)
    tau = axle_offsets(v) / V
    om = np.geomspace(1e-3, 2 * np.pi * 500.0, 40000)
    q = eom.frequency_response(om)
    Y = (Cq + 1j * om[:, None, None] * Cv) @ q + De + 1j * om[:, None, None] * Dd
    y = np.sum(Y * np.exp(1j * om[:, None, None] * tau), axis=2)
    dens = np.abs(y) ** 2 * temporal_density("poor", om, V)[:, None] / np.pi  # σ² = ∫ dens dω
    assert np.allclose(np.trapezoid(dens, om, axis=0)[:6], variance[:6], rtol=1e-3)
    var_ms = 2 * np.pi / T * np.trapezoid(dens**2, om, axis=0)
    return np.sqrt(var_ms) / variance / 2


def test_suspension_rms_from_a_simulated_run():
    v = Vehicle()  # Table 1
    y, V = _simulate(v, np.random.default_rng(11))
    rms_time = np.sqrt(np.mean(y**2, axis=0))
    rows = comfort(v, [KMH], suspension=True).suspension
    rms = np.array([r.rms for r in rows[:10]])  # d_sec1-2, d_prim1-4, Q_dyn1-4
    cv = _predicted_cv(v, V, rms**2)
    assert (cv < 0.05).all()  # the band is narrow enough to catch a wrong output
    err = rms_time / rms - 1
    assert (np.abs(err) < 4 * cv).all(), (err, cv)
