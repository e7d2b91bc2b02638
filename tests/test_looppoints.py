"""The closed-loop residue kernel and its comfort entries against former and independent routes."""

import control as ct
import numpy as np
import pytest
from test_closedloop import A_POOR, dynamic_controller, skyhook
from test_loopbatch import _speeds

from railss.active.closedloop import closed_loop
from railss.active.loopbatch import (
    _residue_batch,
    _residue_batch_former,
    loop_covariance_batch,
    loop_fallback_speeds,
)
from railss.active.loopcov import loop_covariances
from railss.active.looppoints import actuator_entries, loop_point_batch
from railss.covariance.batched import covariance_batch
from railss.covariance.spectral import spectral_model
from railss.model.eom import carbody_shape, model_bending
from railss.vehicle.params import Vehicle


def _uneven() -> ct.StateSpace:
    """A skyhook with unequal gains at the pivots and a cross term: no mirror symmetry."""
    D = -np.array([[3e4, 4e3], [-2e3, 1.2e4]])
    return ct.ss([], [], [], D, inputs=["v_pivot1", "v_pivot2"], outputs=["F_sec1", "F_sec2"])


def _zero() -> ct.StateSpace:
    """No feedback at all: the closed loop is the passive vehicle."""
    return ct.ss(
        [], [], [], np.zeros((2, 2)), inputs=["v_pivot1", "v_pivot2"], outputs=["F_sec1", "F_sec2"]
    )


CONTROLLERS = {
    "zero": _zero,
    "skyhook": lambda: skyhook(3e4),
    "20-state": lambda: dynamic_controller(scale=0.5),
    "uneven": _uneven,
}


def _scaled_error(X, Y) -> np.ndarray:
    """|X - Y| of each entry relative to sqrt(Y_ii Y_jj) of its block, per speed (max)."""
    d = np.sqrt(np.abs(np.diagonal(Y, axis1=1, axis2=2)))
    scale = d[:, :, None] * d[:, None, :]
    zero = scale == 0  # a signal that is zero (no force without feedback): zero in both
    assert (X[zero] == 0).all()
    assert (Y[zero] == 0).all()
    return np.max(np.abs(X - Y) / np.where(zero, 1.0, scale), axis=(1, 2))


@pytest.mark.parametrize("kind", list(CONTROLLERS))
@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_kernel_equals_the_former_arrangement(kind, model):
    cl = closed_loop(Vehicle(), model, CONTROLLERS[kind]())
    V = _speeds(cl, 300) / 3.6
    V = V[~loop_fallback_speeds(cl, V)]
    # the former arrangement (coefficients concatenated, G_j and its direct part apart, κ
    # applied after): the same sums in another order, so rounding apart
    new, old = _residue_batch(cl, V, A_POOR), _residue_batch_former(cl, V, A_POOR)
    err = _scaled_error(new, old)
    assert err[V >= 3 / 3.6].max() < 1e-12  # 1.2e-13 at most, measured
    # below 3 km/h some actuator cross entries cancel to 1e-12 of their scale: at 0.5 km/h
    # the one-speed route of railss.active.loopcov differs from the former arrangement by
    # 3e-12 there (variances and N_MV are checked to 1e-12 at every speed)
    assert err.max() < 1e-11
    nc = cl.n_carbody
    d_new, d_old = np.diagonal(new, axis1=1, axis2=2), np.diagonal(old, axis1=1, axis2=2)
    live = d_old > 0
    assert np.max(np.abs(d_new[live] / d_old[live] - 1)) < 1e-12  # every variance
    assert (d_new[:, :nc] > 0).all()


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_zero_controller_gives_the_passive_covariance(model):
    v = Vehicle()
    cl = closed_loop(v, model, _zero())
    V = np.geomspace(0.5, 600.0, 200) / 3.6
    acc = loop_covariance_batch(cl, V, A_POOR)[0]
    # railss.covariance.batched: the passive vehicle's own poles, residues and tables
    passive = covariance_batch(spectral_model(v, model), V, A_POOR)
    assert _scaled_error(acc, passive).max() < 1e-12


@pytest.mark.parametrize("kind", list(CONTROLLERS))
@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_point_entries_equal_the_whole_covariance(kind, model):
    v = Vehicle()
    cl = closed_loop(v, model, CONTROLLERS[kind]())
    V = _speeds(cl, 200) / 3.6  # pole crossings included: the fallback speeds
    phi = carbody_shape(v, np.linspace(0, v.L, 5), model_bending(model, v))
    var, aux = loop_point_batch(cl, V, A_POOR, phi)
    S, X = loop_covariance_batch(cl, V, A_POOR)
    ref = np.einsum("pa,nab,pb->np", phi, S, phi)  # phi Σ phiᵀ of the whole covariance
    assert np.max(np.abs(var / ref - 1)) < 1e-12
    i, j = actuator_entries(cl)
    scale = np.sqrt(X[:, i, i] * X[:, j, j])
    live = scale > 0  # without feedback the forces (and their powers) are zero in both
    assert np.max(np.abs(aux[:, i, j] - X[:, i, j])[live] / scale[live]) < 1e-12
    assert (aux[:, i, j][~live] == 0).all()
    np.testing.assert_array_equal(aux[:, j, i], aux[:, i, j])
    others = np.ones(aux.shape[1:], dtype=bool)
    others[i, j] = others[j, i] = False
    assert np.isnan(aux[:, others]).all()  # not computed, and not passed off as a number


def test_point_entries_against_the_one_speed_route_and_the_lyapunov_form():
    v = Vehicle()
    cl = closed_loop(v, "flexible", dynamic_controller(scale=0.5))
    V = np.array([3.0, 60.0, 160.0, 300.0]) / 3.6
    phi = carbody_shape(v, [0.0, v.L / 2, v.L], model_bending("flexible", v))
    var = loop_point_batch(cl, V, A_POOR, phi)[0]
    # railss.active.loopcov: residues of every pole at one speed (no tables), and the
    # Lyapunov form (shaping filter and loop copies, expm), two independent routes
    one = np.array([np.diag(phi @ loop_covariances(cl, float(s), A_POOR)[0] @ phi.T) for s in V])
    assert np.max(np.abs(var / one - 1)) < 1e-12
    lyap = loop_point_batch(cl, V, A_POOR, phi, method="lyapunov")[0]
    assert np.max(np.abs(var / lyap - 1)) < 1e-9


def test_point_entries_of_a_speed_are_the_same_alone_as_in_any_batch():
    v = Vehicle()
    cl = closed_loop(v, "flexible", dynamic_controller(scale=0.5))
    V = _speeds(cl, 600) / 3.6  # two chunks of the kernel, fallback speeds among them
    phi = carbody_shape(v, [0.0, v.L / 2, v.L], model_bending("flexible", v))
    var, aux = loop_point_batch(cl, V, A_POOR, phi)
    assert loop_fallback_speeds(cl, V).any()
    for k in (0, 255, 256, 300, 499, 500, 599, *np.flatnonzero(loop_fallback_speeds(cl, V))[:2]):
        a, x = loop_point_batch(cl, V[k : k + 1], A_POOR, phi)
        np.testing.assert_array_equal(a[0], var[k])
        np.testing.assert_array_equal(x[0], aux[k])
    for part in (slice(3, 10), slice(5, 14), slice(495, 510)):  # other places in a block
        a, x = loop_point_batch(cl, V[part], A_POOR, phi)
        np.testing.assert_array_equal(a, var[part])
        np.testing.assert_array_equal(x, aux[part])
