"""Tuned controller structures: exact tangents, the force channel and railss.tune.

Expected values come from other routes than the tuner's: central differences
of the structure's own realization (the gradients), the closed-loop actuator
rows of railss.comfort(..., controller=K) (railss.active.loopcov, the forces),
railss.comfort_profile on a brute-force grid of the same structure (the
optimum), and the transfer function of the band-pass written out by hand.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import railss
from railss.active.structures import (
    BandPassSkyhook,
    centre_skyhook_structure,
    modal_skyhook_structure,
)
from railss.errors import InputError
from railss.ride.comfort_gradient import design_evaluation
from railss.track.standard import track_spectrum

SPEEDS = (120.0, 300.0)
POOR = track_spectrum("poor")
X = (0.0, 13.2, 26.4)


def _evaluate(structure, theta, **kw):
    return design_evaluation(
        railss.Vehicle(), "flexible", SPEEDS, POOR, x=X, controller=structure.realize(theta),
        controller_gradient=structure.tangents(theta), forces=True, profile=True, **kw,
    )  # fmt: skip


CASES = [
    (BandPassSkyhook(), {"g1": 6e4, "g2": 4e4, "f_l": 0.3, "f_h": 6.0}),
    (modal_skyhook_structure(), {"c_bounce": 1e5, "c_pitch": 3e6, "c_bending": 4e4}),
    (centre_skyhook_structure(), {"g_sec": 5e4, "g_centre": 3e4}),
]


@pytest.mark.parametrize(("structure", "theta"), CASES, ids=["bandpass", "modal", "centre"])
def test_gradients_against_central_differences(structure, theta):
    ev = _evaluate(structure, theta)
    assert ev.names == structure.names
    for k, name in enumerate(structure.names):
        h = 1e-4 * theta[name]
        up = _evaluate(structure, {**theta, name: theta[name] + h})
        down = _evaluate(structure, {**theta, name: theta[name] - h})
        fd_N = (up.N - down.N) / (2 * h)
        fd_F = (up.force_rms - down.force_rms) / (2 * h)
        # 1e-6 of each quantity's own size per unit relative change of the parameter
        scale_N, scale_F = np.abs(ev.N).max() / theta[name], ev.force_rms.max() / theta[name]
        assert np.abs(ev.dN[k] - fd_N).max() <= 1e-6 * scale_N, name
        assert np.abs(ev.d_force_rms[k] - fd_F).max() <= 1e-6 * scale_F, name
        fd_P = [
            (a.N_max - b.N_max) / (2 * h) for a, b in zip(up.profile, down.profile, strict=True)
        ]
        for row, fd in zip(ev.profile, fd_P, strict=True):
            assert abs(row.gradient[name] - fd) <= 1e-6 * row.N_max / theta[name], name


@pytest.mark.parametrize(("structure", "theta"), CASES, ids=["bandpass", "modal", "centre"])
def test_force_channel_equals_the_closed_loop_actuator_rows(structure, theta):
    # the force channel of loop_channels against railss.active.loopcov's actuator table
    ev = _evaluate(structure, theta)
    rows = railss.comfort(None, SPEEDS, controller=structure.realize(theta)).actuators
    assert ev.force_names == tuple(structure.realize(theta).output_labels)
    got = {(r.speed_kmh, r.name): r.force_rms_N for r in rows}
    for s, v in enumerate(SPEEDS):
        for a, name in enumerate(ev.force_names):
            assert ev.force_rms[s, a] == pytest.approx(got[(v, name)], rel=1e-9)


def test_bandpass_realization_is_the_stated_transfer_function():
    # BP(s) = w_h s / ((s + w_l)(s + w_h)) times -g, evaluated by hand at a few frequencies
    theta = {"g1": 5e4, "g2": 2e4, "f_l": 0.25, "f_h": 7.0}
    K = BandPassSkyhook().realize(theta)
    wl, wh = 2 * math.pi * 0.25, 2 * math.pi * 7.0
    for f in (0.1, 1.0, 10.0):
        s = 2j * math.pi * f
        G = np.asarray(K(s))
        bp = wh * s / ((s + wl) * (s + wh))
        want = np.diag([-5e4 * bp, -2e4 * bp])
        assert np.abs(G - want).max() <= 1e-12 * np.abs(want).max()


def test_modal_structure_is_modal_skyhook():
    from railss.active.controllers import modal_skyhook

    s = modal_skyhook_structure()
    theta = {"c_bounce": 1e5, "c_pitch": 3e6, "c_bending": 4e4}
    want = modal_skyhook(1e5, 3e6, c_bending=4e4, actuator_x=railss.Vehicle().L / 2)
    assert np.asarray(s.realize(theta).D) == pytest.approx(np.asarray(want.D), rel=1e-14)


@pytest.fixture(scope="module")
def tuned():
    s = centre_skyhook_structure(bounds={"g_sec": (0.0, 2e5), "g_centre": (0.0, 6e5)})
    return s, railss.tune(s, speeds_kmh=SPEEDS, force_rms_target=1500.0)


def _worst(K):
    return max(railss.comfort_profile(None, v, controller=K).N_max for v in SPEEDS)


def test_tuned_beats_its_start_and_a_brute_force_grid(tuned):
    s, r = tuned
    assert r.converged
    assert r.objective < r.start_objective
    assert r.objective == pytest.approx(_worst(r.controller), rel=1e-6)
    best = math.inf  # a 6 x 6 grid over the same bounds, each judged by comfort_profile
    for g_sec in np.linspace(*s.bounds["g_sec"], 6):
        for g_c in np.linspace(*s.bounds["g_centre"], 6):
            K = s.realize({"g_sec": g_sec, "g_centre": g_c})
            forces = [a.force_rms_N for a in railss.comfort(None, SPEEDS, controller=K).actuators]
            if max(forces) <= 1500.0:
                best = min(best, _worst(K))
    assert r.objective <= best + 1e-9


def test_force_budget_holds_at_the_optimum(tuned):
    # the actuator rows of railss.comfort with the tuned controller, an independent route
    _, r = tuned
    rows = railss.comfort(None, SPEEDS, controller=r.controller).actuators
    assert max(a.force_rms_N for a in rows) <= 1500.0 * (1 + 1e-6)
    (c,) = r.constraints
    assert c.name == "force_rms_N"
    assert c.value == pytest.approx(max(a.force_rms_N for a in rows))
    d = r.to_dict()
    assert d["controller"]["outputs"] == list(r.controller.output_labels)
    assert "g_sec" in r.table()


def test_optimize_with_a_structure_is_tune(tuned):
    s, r = tuned
    via = railss.optimize(
        speeds_kmh=SPEEDS, controller=s, constraints={"force_rms_N": 1500.0}
    )  # fmt: skip
    assert via.parameters == pytest.approx(r.parameters, rel=1e-9)


@pytest.mark.parametrize(
    ("build", "name"),
    [
        (lambda: BandPassSkyhook(start={"g1": 1, "g2": 1, "f_l": 0.2, "f_h": 8, "g3": 1}), "start"),
        (lambda: BandPassSkyhook(start={"g1": 1, "g2": 1, "f_l": 0.2}), "start"),
        (
            lambda: BandPassSkyhook(
                bounds={"g1": (0, 1e5), "g2": (0, 1e5), "f_l": (0.1, 3), "f_h": (2, 20)}
            ),
            "f_l",
        ),
        (
            lambda: BandPassSkyhook(
                bounds={"g1": (1e5, 0), "g2": (0, 1e5), "f_l": (0.1, 1), "f_h": (2, 20)}
            ),
            "g1",
        ),
        (lambda: centre_skyhook_structure(start={"g_sec": -1.0, "g_centre": 0.0}), "g_sec"),
        (
            lambda: railss.tune(BandPassSkyhook(), speeds_kmh=[200], force_rms_target=-2e3),
            "force_rms_target",
        ),
        (lambda: railss.tune("skyhook", speeds_kmh=[200], force_rms_target=2e3), "structure"),
        (lambda: BandPassSkyhook().realize({"g1": 1, "g2": 1, "f_l": 0.2, "f_x": 8}), "theta"),
    ],
)
def test_bad_input_names_the_parameter(build, name):
    with pytest.raises(InputError) as exc:
        build()
    assert exc.value.name == name
