"""Bad arguments of the design stage are input errors naming them; good ones give finite results."""

import math
import warnings
from fractions import Fraction

import numpy as np
import pytest

import railss
from railss.active.structures import BandPassSkyhook, StaticStructure, centre_skyhook_structure
from tests.conftest import refused

PARAMS = {"c_zc": (1e4, 3e4)}


def _optimize(**kw):
    kw = {"params": PARAMS, "speeds_kmh": [250.0], "max_iter": 2, "progress": False, **kw}
    return railss.optimize(**kw)


def _tune(**kw):
    kw = {"speeds_kmh": [250.0], "force_rms_target": 2000.0, "max_iter": 2, "progress": False, **kw}
    return railss.tune(BandPassSkyhook(), **kw)


BAD_MAX_ITER = [math.nan, math.inf, -math.inf, 1e308, 10**400, None, [1], object(), "abc",
                -1, 0, 2.5, 2.0, "250", True, 10_001]  # fmt: skip


@pytest.mark.parametrize("max_iter", BAD_MAX_ITER, ids=repr)
def test_optimize_refuses_a_bad_max_iter(max_iter):
    refused(lambda: _optimize(max_iter=max_iter), "max_iter", "integer from 1 to 10000")


@pytest.mark.parametrize("max_iter", [math.nan, 10**400, 0, 2.5, "250", True], ids=repr)
def test_tune_refuses_a_bad_max_iter(max_iter):
    refused(lambda: _tune(max_iter=max_iter), "max_iter", "integer from 1 to 10000")


def test_optimize_with_a_structure_refuses_a_bad_max_iter():
    call = lambda: railss.optimize(  # noqa: E731
        speeds_kmh=[250.0], controller=BandPassSkyhook(), constraints={"force_rms_N": 2e3},
        max_iter=0, progress=False,
    )  # fmt: skip
    refused(call, "max_iter", "integer from 1 to 10000")


@pytest.mark.parametrize("max_iter", [1, np.int64(2)], ids=repr)
def test_an_integer_max_iter_is_accepted(max_iter):
    r = _optimize(max_iter=max_iter)
    assert math.isfinite(r.objective)


@pytest.mark.parametrize("run", [_optimize, _tune], ids=["optimize", "tune"])
@pytest.mark.parametrize(
    ("at", "fragment"),
    [(0, "list of point names"), (2.5, "list of point names"), ([], "at least one"),
     (["nowhere"], "must be one of"), ([1e9], "0 <= x <= L"), ([math.nan], "finite"),
     ([True], "real number")],
    ids=repr,
)  # fmt: skip
def test_bad_points_are_refused_naming_at(run, at, fragment):
    refused(lambda: run(region="points", at=at), "at", fragment)


def test_one_point_name_and_numpy_positions_are_accepted():
    r = _optimize(region="points", at="centre")
    assert r.final_terms[0].where == ("centre",)
    r = _optimize(region="points", at=np.array([5.0, 12.0]))
    assert np.isfinite(r.final_terms[0].objective).all()


@pytest.mark.parametrize(
    ("target", "fragment"),
    [(5e-324, "at least 0.001 N"), (1e-4, "at least 0.001 N"), (0.0, "at least"),
     (-2e3, "at least"), (10**400, "finite"), (math.inf, "finite"), (math.nan, "finite"),
     ("2000", "real number"), (True, "real number")],
    ids=repr,
)  # fmt: skip
def test_tune_refuses_a_bad_force_budget(target, fragment):
    refused(lambda: _tune(force_rms_target=target), "force_rms_target", fragment)


def test_the_smallest_force_budget_gives_finite_history():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = railss.tune(  # a static gain: no controller poles to repeat at zero gain
            centre_skyhook_structure(), speeds_kmh=[250.0], force_rms_target=1e-3, max_iter=1,
            progress=False,
        )  # fmt: skip
    for _, objective, worst in r.history:
        assert math.isfinite(objective)
        assert math.isfinite(worst)


def test_both_gains_zero_gives_finite_terms_without_warnings():
    # g1 = g2 = 0 cuts the two equal filters off the loop: its poles repeat, and the residue
    # form's tangents divided by their zero gap (warnings, then NaN blamed on the vehicle);
    # those loops take the Lyapunov tangents at every speed
    s = BandPassSkyhook(start={"g1": 0.0, "g2": 0.0, "f_l": 0.2, "f_h": 10.0})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = railss.tune(s, speeds_kmh=[250.0], force_rms_target=2e3, max_iter=1, progress=False)
    assert math.isfinite(r.objective)


@pytest.mark.parametrize("name", ["g1", "g2"])
def test_the_gradient_at_zero_gains_matches_central_differences(name):
    # the repeated poles of the loop at g1 = g2 = 0 take the Lyapunov tangents; the exact
    # gradient of N_MV against central differences of comfort() at g = ±5 (a step whose
    # truncation error is below 1e-8 here; 1e-6 at g = ±50, as O(h²) says)
    s = BandPassSkyhook()
    th = {"g1": 0.0, "g2": 0.0, "f_l": 0.2, "f_h": 10.0}
    speeds = [100.0, 250.0]
    got = railss.comfort(
        None, speeds, controller=s.realize(th), controller_gradient=s.tangents(th), at="centre"
    )
    up = railss.comfort(None, speeds, controller=s.realize({**th, name: 5.0}), at="centre")
    down = railss.comfort(None, speeds, controller=s.realize({**th, name: -5.0}), at="centre")
    for row, a, b in zip(got.rows, up.rows, down.rows, strict=True):
        assert row.gradient[name] == pytest.approx((a.N_MV - b.N_MV) / 10.0, rel=1e-7)


THETA = {"g1": 3e4, "g2": 3e4, "f_l": 0.2, "f_h": 10.0}


@pytest.mark.parametrize("method", ["realize", "tangents"])
@pytest.mark.parametrize(
    ("change", "name", "fragment"),
    [({"f_l": 1e308}, "f_l", "at most 1e+06 Hz"), ({"f_h": 2e6}, "f_h", "at most"),
     ({"f_l": 0.0}, "f_l", "> 0"), ({"g1": 10**400}, "g1", "finite"),
     ({"g2": math.nan}, "g2", "finite"), ({"f_h": "10"}, "f_h", "real number")],
    ids=repr,
)  # fmt: skip
def test_bandpass_values_giving_non_finite_matrices_are_refused(method, change, name, fragment):
    s = BandPassSkyhook()
    refused(lambda: getattr(s, method)({**THETA, **change}), name, fragment)


def test_bandpass_at_its_corner_limit_and_outside_the_bounds_is_finite():
    s = BandPassSkyhook()
    theta = {**THETA, "f_l": Fraction(1, 5), "f_h": 1e6, "g1": np.float32(4e4)}
    assert np.isfinite(np.asarray(s.realize(theta).A)).all()
    assert all(np.isfinite(m).all() for t in s.tangents(theta).values() for m in t)
    assert np.isfinite(np.asarray(s.realize({**THETA, "f_h": 6.0}).A)).all()  # below its bounds


@pytest.mark.parametrize(
    ("kw", "name", "fragment"),
    [({"scales": 1}, "scales", "mapping"), ({"scales": "abc"}, "scales", "mapping"),
     ({"scales": {"f_l": ["log"]}}, "f_l", "scale must be one of"),
     ({"start": {**THETA, "g1": 10**400}}, "g1", "finite"),
     ({"start": {**THETA, "g1": "1"}}, "g1", "real number"),
     ({"bounds": {"g1": (0, 10**400), "g2": (0, 1e6), "f_l": (0.02, 8), "f_h": (8, 100)}},
      "g1", "finite"),
     ({"bounds": {"g1": "ab", "g2": (0, 1e6), "f_l": (0.02, 8), "f_h": (8, 100)}},
      "g1", "two numbers"),
     ({"bounds": {"g1": (0, 1e6), "g2": (0, 1e6), "f_l": (0.02, 8), "f_h": (8, 1e7)}},
      "f_h", "at most 1e+06 Hz")],
    ids=repr,
)  # fmt: skip
def test_bad_structure_arguments_are_refused(kw, name, fragment):
    refused(lambda: BandPassSkyhook(**kw), name, fragment)


def test_static_structure_checks_its_values_and_its_gain():
    refused(lambda: centre_skyhook_structure(start={"g_sec": 10**400, "g_centre": 0.0}),
             "g_sec", "finite")  # fmt: skip
    pivots, forces = ["v_pivot1", "v_pivot2"], ["F_sec1", "F_sec2"]
    s = StaticStructure(
        pivots, forces, {"a": -np.eye(2), "b": -np.eye(2)}, {"a": 0.0, "b": 0.0},
        {"a": (0.0, 1e5), "b": (0.0, 1e5)},
    )  # fmt: skip
    refused(lambda: s.realize({"a": 1e308, "b": 1e308}), "theta", "not finite")
    K = s.realize({"a": np.int64(5), "b": Fraction(1, 2)})
    assert np.isfinite(np.asarray(K.D)).all()


@pytest.mark.parametrize(
    ("kw", "name", "fragment"),
    [({"standard": "bogus"}, "standard", "sperling"),
     ({"pade_order": math.nan}, "pade_order", "whole number from 1 to 10"),
     ({"pade_order": math.inf}, "pade_order", "whole number"),
     ({"pade_order": -math.inf}, "pade_order", "whole number"),
     ({"pade_order": 11}, "pade_order", "whole number"),
     ({"pade_order": 2.5}, "pade_order", "whole number"),
     ({"force_weight": 10**400}, "force_weight", "finite number > 0"),
     ({"force_weight": math.nan}, "force_weight", "finite number > 0"),
     ({"force_weight": 0.0}, "force_weight", "finite number > 0"),
     ({"sensor_noise": 10**400}, "sensor_noise", "finite number > 0"),
     ({"sensor_noise": -1.0}, "sensor_noise", "finite number > 0")],
    ids=repr,
)  # fmt: skip
def test_design_plant_refuses_bad_arguments(kw, name, fragment):
    refused(lambda: railss.design_plant(**kw), name, fragment)


@pytest.mark.parametrize("standard", ["sperling", "iso2631-1", "en12299"])
def test_design_plant_takes_every_weighting(standard):
    from railss.standards.weighting import wab_abcd

    P = railss.design_plant(standard=standard, pade_order=2)
    nw = wab_abcd(standard)[0].shape[0]
    assert sum(s.startswith("wab_centre[") for s in P.state_labels) == nw
    assert np.isfinite(np.asarray(P.A)).all()
    assert np.isfinite(np.asarray(P.C)).all()


def test_design_plant_takes_whole_orders_and_numpy_weights():
    P = railss.design_plant(pade_order=np.int64(2), force_weight=np.float32(1e-4))
    Q = railss.design_plant(pade_order=2.0, sensor_noise=Fraction(1, 1000))
    assert P.nstates == Q.nstates
    assert np.isfinite(np.asarray(Q.D)).all()


def test_lqg_refuses_an_overflowing_sensor_noise():
    from railss.design.lqg import _noise

    refused(lambda: _noise(("acc_centre",), 10**400), "sensor_noise", "finite number > 0")
