"""The batched closed-loop covariance against the one-speed path, fallback speeds included."""

import numpy as np
import pytest
from conftest import perturbed_vehicle
from test_closedloop import A_POOR, dynamic_controller, skyhook

from railss.active.closedloop import closed_loop
from railss.active.loopbatch import (
    _within,
    loop_batch_tables,
    loop_covariance_batch,
    loop_fallback_speeds,
)
from railss.active.loopcov import _SHAPING_GAP, _min_gap, _modal, loop_covariances
from railss.model.eom import carbody_shape, model_bending
from railss.track.excitation import shaping_factor
from railss.track.spectra import OMEGA_C, OMEGA_R
from railss.vehicle.params import Vehicle


def _crossing_speeds(cl) -> np.ndarray:
    """Speeds (km/h, within 0.6-590) where a shaping pole -V Ω meets a real closed-loop pole."""
    lam = cl.poles[cl.poles.imag == 0].real  # the closed loop's own poles, not Wa·Wb's
    v = np.concatenate([-lam / OMEGA_C, -lam / OMEGA_R]) * 3.6
    return np.sort(v[(v > 0.6) & (v < 590)])


def _speeds(cl, n: int = 240) -> np.ndarray:
    """n speeds from 0.5 to 600 km/h, with pole crossings on, inside and outside the gap."""
    extra = []
    for v in _crossing_speeds(cl)[:8]:
        # on the crossing, inside the 1e-5 gap, and outside it (1e-2: the residue form)
        extra += [v, v * (1 + 4e-6), v * (1 - 7e-6), v * (1 + 1e-2), v * (1 - 1e-2)]
    return np.sort(np.concatenate([np.geomspace(0.5, 600.0, n - len(extra)), extra]))


CASES = [
    pytest.param(Vehicle(), "dynamic", "flexible", id="table1-dynamic-flexible"),
    pytest.param(Vehicle(), "dynamic", "rigid", id="table1-dynamic-rigid"),
    pytest.param(Vehicle(), "skyhook", "flexible", id="table1-skyhook-flexible"),
    pytest.param(perturbed_vehicle(31), "dynamic", "flexible", id="random-dynamic-flexible"),
    pytest.param(perturbed_vehicle(32), "skyhook", "rigid", id="random-skyhook-rigid"),
]


@pytest.mark.parametrize(("vehicle", "kind", "model"), CASES)
def test_batched_loop_covariance_agrees_with_one_speed_path(vehicle, kind, model):
    K = dynamic_controller(scale=0.5) if kind == "dynamic" else skyhook(3e4)
    cl = closed_loop(vehicle, model, K)
    V = _speeds(cl) / 3.6
    acc, aux = loop_covariance_batch(cl, V, A_POOR)
    # the one-speed route (railss.active.loopcov): residues of every pole, the shaping filter's
    # included, summed pair by pair; no speed-independent table, no real arithmetic
    one = [loop_covariances(cl, float(v), A_POOR) for v in V]
    phi = carbody_shape(vehicle, np.linspace(0, vehicle.L, 7), model_bending(model, vehicle))
    a = np.einsum("pa,sab,pb->sp", phi, acc, phi)
    b = np.einsum("pa,sab,pb->sp", phi, np.array([o[0] for o in one]), phi)
    assert np.max(np.abs(np.sqrt(a / b) - 1)) < 1e-13  # relative, in N_MV ~ sqrt(variance)
    # the actuator signals' r.m.s.: forces, strokes, relative velocities; at the lowest
    # speeds the residue sums cancel to 1e-12 of the entry for some (both routes alike)
    ra = np.sqrt(np.diagonal(aux, axis1=1, axis2=2))
    rb = np.sqrt(np.array([np.diag(o[1]) for o in one]))
    assert np.max(np.abs(ra / rb - 1)) < 1e-11
    slow = loop_fallback_speeds(cl, V)
    if kind == "dynamic":
        # the controller's real poles are crossed: the fallback is really taken, at
        # those speeds only, and gives there what the one-speed path gives
        on = np.isin(V, _crossing_speeds(cl)[:8] / 3.6)
        assert on.sum() == 8
        assert slow[on].all()
        assert slow.sum() < len(V) // 4
        np.testing.assert_array_equal(acc[slow], np.array([o[0] for o in one])[slow])
        np.testing.assert_array_equal(aux[slow], np.array([o[1] for o in one])[slow])


def test_loop_fallback_speeds_follow_the_one_speed_rule():
    # loop_covariances takes the joint-state form where _min_gap(shaping poles, fixed
    # poles) <= _SHAPING_GAP; loop_fallback_speeds solves that rule for the intervals
    cl = closed_loop(Vehicle(), "flexible", dynamic_controller(scale=0.5))
    poles = _modal(cl).poles
    V = np.concatenate(
        [c * (1 + np.linspace(-3e-5, 3e-5, 301)) for c in _crossing_speeds(cl)[:6] / 3.6]
    )
    rule = np.array(
        [_min_gap(np.array([-v * OMEGA_C, -v * OMEGA_R]), poles) <= _SHAPING_GAP for v in V]
    )
    fast = loop_fallback_speeds(cl, V)
    assert rule.sum() > 100
    assert np.sum(rule != fast) <= 2  # only on the rounding boundary of the gap


def test_loop_fallback_speeds_are_the_union_of_the_closed_intervals():
    # loop_fallback_speeds finds the interval below u = V Ω by a sorted search; against
    # the plain test of every interval [lo, hi] of the tables, at and next to each end
    cl = closed_loop(Vehicle(), "flexible", dynamic_controller(scale=0.5))
    near = loop_batch_tables(cl).near
    assert len(near) > 4
    ends = near.ravel()
    u = np.concatenate([ends, np.nextafter(ends, 0), np.nextafter(ends, np.inf),
                        np.geomspace(ends.min() / 2, ends.max() * 2, 4001)])  # fmt: skip
    V = np.concatenate([u / OMEGA_C, u / OMEGA_R])
    uu = V[:, None] * np.array(shaping_factor(A_POOR)[1:])  # the shaping poles' V Ω_c, V Ω_r
    inside = (uu[:, :, None] >= near[:, 0]) & (uu[:, :, None] <= near[:, 1])
    expected = inside.any(axis=(1, 2))
    assert 0 < expected.sum() < len(V)
    np.testing.assert_array_equal(loop_fallback_speeds(cl, V, A_POOR), expected)


def test_interval_search_is_the_plain_test_with_overlapping_intervals():
    # 40 random closed intervals, many overlapping or nested, sorted as the tables keep them
    rng = np.random.default_rng(5)
    lo = rng.uniform(0, 100, 40)
    near = np.array(sorted(zip(lo, lo + rng.exponential(4, 40), strict=True)))
    reach = np.maximum.accumulate(near[:, 1])
    assert np.any(near[1:, 0] <= reach[:-1])  # overlaps, and some nested: reach matters
    assert np.any(near[1:, 1] < reach[:-1])
    ends = near.ravel()
    u = np.concatenate([ends, np.nextafter(ends, 0), np.nextafter(ends, np.inf)])
    u = np.concatenate([u, rng.uniform(-5, 130, 5000)])
    plain = ((u[:, None] >= near[:, 0]) & (u[:, None] <= near[:, 1])).any(axis=1)
    assert 0 < plain.sum() < len(u)
    np.testing.assert_array_equal(_within(u, near, reach), plain)
    np.testing.assert_array_equal(_within(u, near[:0], reach[:0]), np.zeros(len(u), bool))


def test_a_speed_gives_the_same_alone_as_in_any_batch():
    # 600 speeds: two chunks of the batched product, fallback speeds among them
    cl = closed_loop(Vehicle(), "flexible", dynamic_controller(scale=0.5))
    V = np.sort(np.concatenate([np.geomspace(0.5, 600.0, 600 - 3), _crossing_speeds(cl)[:3]]))
    V = V / 3.6
    acc, aux = loop_covariance_batch(cl, V, A_POOR)
    assert loop_fallback_speeds(cl, V).any()
    for i in (0, 255, 256, 300, 499, 500, 599, *np.flatnonzero(loop_fallback_speeds(cl, V))):
        a, x = loop_covariance_batch(cl, V[i : i + 1], A_POOR)
        np.testing.assert_array_equal(a[0], acc[i])
        np.testing.assert_array_equal(x[0], aux[i])
