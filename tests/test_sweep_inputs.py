"""Bad arguments of railss.sweep (with and without a controller): an InputError naming them."""

from decimal import Decimal
from fractions import Fraction

import control as ct
import numpy as np
import pytest

import railss
from railss.active.controllers import skyhook
from railss.errors import InputError
from railss.studies.robust import _unstable_pole
from tests.conftest import refused

AXES = {"m_c": [34000.0]}


def _refused(name: str, rule: str, *args, **kwargs) -> InputError:
    """:func:`tests.conftest.refused` of ``railss.sweep(*args, **kwargs)``."""
    return refused(lambda: railss.sweep(*args, **kwargs), name, rule)


def _wrong_sign(gain: float = 2e5) -> ct.StateSpace:
    """Positive velocity feedback at the pivots: it pumps energy in, the loop is unstable."""
    return ct.ss([], [], [], np.diag([gain, gain]), inputs=["v_pivot1", "v_pivot2"],
                 outputs=["F_sec1", "F_sec2"])  # fmt: skip


# ------------------------------------------------ a controller invalid in itself
@pytest.mark.parametrize(
    ("controller", "rule"),
    [
        (0, "must be a control.StateSpace or TransferFunction"),
        ("abc", "must be a control.StateSpace or TransferFunction"),
        (_wrong_sign(np.nan), "must have finite matrices"),
        (ct.tf([1, 0, 0], [1, 1], inputs="v_pivot1", outputs="F_sec1"), "must be proper"),
    ],
)
def test_invalid_controller_is_refused_not_an_unstable_row(controller, rule):
    err = _refused("controller", rule, AXES, controller=controller)
    assert "unstable" not in str(err)


def test_invalid_controller_is_refused_before_any_case():
    # every case's vehicle is not physical: were the cases run first, they would be error rows
    _refused("controller", "must have finite matrices", {"m_c": [-1.0, -2.0]},
             controller=_wrong_sign(np.inf))  # fmt: skip


def test_unstable_controller_is_still_a_flagged_row():
    result = railss.sweep({"load": [1.0]}, controller=_wrong_sign(), models="flexible")
    (row,) = result.rows
    assert row.status == "unstable"
    assert row.message.startswith("closed-loop pole ")
    assert row.zeta_min < 0
    assert np.isnan(row.N_max)
    ok = railss.sweep({"load": [1.0]}, controller=skyhook(2e4), models="flexible").rows[0]
    assert ok.status == "ok"
    assert ok.zeta_min > 0


# ------------------------------------------------------- the pole of an unstable loop
@pytest.mark.parametrize(
    ("text", "pole"),
    [
        ("1e-12", 1e-12),
        ("-9.8e-13+6.7e-05j", complex(-9.8e-13, 6.7e-05)),
        ("1.51486e+130+6.6779e+13j", complex(1.51486e130, 6.6779e13)),
        ("inf", complex(np.inf, 0)),
        ("(1+2j)", 1 + 2j),
        ("0+0j", 0j),
    ],
)
def test_unstable_pole_reads_every_float_format(text, pole):
    exc = InputError("controller", f"closed-loop pole {text}", "must leave the loop stable")
    assert _unstable_pole(exc) == pole


def test_unstable_pole_nan_and_other_errors():
    nan = _unstable_pole(InputError("controller", "closed-loop pole nan", "r"))
    assert np.isnan(nan.real)
    assert _unstable_pole(InputError("controller", "feedthrough from acc_centre", "r")) is None
    assert _unstable_pole(InputError("controller", "int", "r")) is None
    assert _unstable_pole(InputError("m_c", "closed-loop pole 1+0j", "r")) is None


def test_unstable_pole_printed_with_an_exponent_is_flagged():
    # an unstable controller state, 1 ± 1e-05j, that the plant does not see: the loop's
    # worst pole is written 1+1e-05j
    A = [[1.0, -1e-5], [1e-5, 1.0]]
    K = ct.ss(A, np.zeros((2, 2)), np.zeros((2, 2)), -2e4 * np.eye(2),
              inputs=["v_pivot1", "v_pivot2"], outputs=["F_sec1", "F_sec2"])  # fmt: skip
    (row,) = railss.sweep({"load": [1.0]}, controller=K, models="flexible").rows
    assert row.status == "unstable"
    assert row.message == "closed-loop pole 1+1e-05j"
    assert row.zeta_min == pytest.approx(-1 / abs(1 + 1e-5j), rel=1e-12)


def test_huge_actuator_gain_is_a_flagged_row():
    # poles 1.5e+130+6.7e+132j and 3.8e+48+0j
    rows = railss.sweep(None, controller=skyhook(2e4), actuator=ct.tf([1e300], [1, 1])).rows
    assert [r.status for r in rows] == ["unstable", "unstable"]
    assert all(r.message.startswith("closed-loop pole ") and r.zeta_min < 0 for r in rows)


def test_slow_actuator_is_refused_or_flagged():
    # a pole at -1e-12: no bare ValueError from reading the pole -9.8e-13+6.8e-05j; either
    # the actuator is refused as too slow, or the loop is flagged unstable
    error, rows = None, ()
    try:
        rows = railss.sweep(None, controller=skyhook(2e4), actuator=ct.tf([1], [1, 1e-12])).rows
    except InputError as exc:
        error = exc
    if error is not None:
        assert error.name == "actuator"
    else:
        assert [r.status for r in rows] == ["unstable", "unstable"]
        assert all(r.zeta_min <= 0 for r in rows)


# ------------------------------------------------------------------ the axes
K = skyhook(2e4)


@pytest.mark.parametrize("controller", [None, K])
@pytest.mark.parametrize(
    ("axes", "name", "rule"),
    [
        (1, "axes", "must be a mapping of names to values"),
        ("m_c", "axes", "must be a mapping of names to values"),
        ([("m_c",)], "axes", "(name, values) pair"),
        ({"m_c": "abc"}, "m_c", "must be a real number"),
        ({"m_c": None}, "m_c", "must be a real number"),
        ({"m_c": [1j]}, "m_c", "must be a real number"),
        ({"m_c": [True]}, "m_c", "must be a real number"),
        ({"m_c": [10**400]}, "m_c", "must be finite"),
        ({"m_c": []}, "m_c", "needs at least one value"),
        ({"foo": [1.0]}, "param", "cannot be swept"),
        ([(["m_c"], [1.0])], "param", "must be the name of a parameter"),
        ([("m_c", [3e4]), ("m_c", [4e4])], "param", "is swept twice"),
    ],
)
def test_bad_axes(axes, name, rule, controller):
    _refused(name, rule, axes, controller=controller)


@pytest.mark.parametrize(("axis", "value"), [("speed", 100.0), ("A", 1e-7), ("skyhook", 1e4)])
def test_robust_sweep_refuses_axes_that_are_not_the_vehicle(axis, value):
    _refused("param", "is no axis of a robustness sweep", {axis: [value]}, controller=K)


def test_equipment_axis_the_vehicle_lacks_is_refused_with_a_controller():
    _refused("param", "", {"eq1_mass": [100.0]}, controller=K)


def test_axis_values_of_any_real_type():
    plain = railss.sweep({"m_c": [34000.0]}, models="flexible")
    for value in (Fraction(34000), Decimal(34000), np.float32(34000), np.int64(34000)):
        other = railss.sweep({"m_c": [value]}, models="flexible")
        assert [r.N_MV for r in other.rows] == [r.N_MV for r in plain.rows]
        robust = railss.sweep({"m_c": [value]}, controller=K, models="flexible")
        assert robust.rows[0].status == "ok"


# ------------------------------------------------------------ other arguments
@pytest.mark.parametrize("controller", [None, K])
def test_at_of_the_wrong_kind(controller):
    _refused("at", "must be a point name", AXES, at=0, controller=controller)


@pytest.mark.parametrize("controller", [None, K])
def test_index_of_the_wrong_kind(controller):
    _refused("index", "must be an index name or a list of them", AXES, index=0,
             controller=controller)  # fmt: skip


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"index": "sperling"}, "index"),
        ({"duration": 60.0}, "duration"),
        ({"standard": "sperling"}, "standard"),
    ],
)
def test_options_a_robustness_sweep_does_not_take(kwargs, name):
    _refused(name, "is not taken with controller", AXES, controller=K, **kwargs)


def test_robust_sweep_method_and_engine_are_checked():
    _refused("method", "must be one of", AXES, controller=K, method="abc")
    _refused("engine", "must be a railss.engine.Engine", AXES, controller=K, engine=1)


# ------------------------------------------------------------------- speeds
@pytest.mark.parametrize("speed", [np.int64(250), Fraction(250), Decimal(250), np.float32(250)])
def test_scalar_speed_of_any_real_type_is_one_speed(speed):
    plain = railss.sweep(AXES, speeds_kmh=250.0)
    other = railss.sweep(AXES, speeds_kmh=speed)
    assert [(r.speed_kmh, r.N_MV) for r in other.rows] == [
        (r.speed_kmh, r.N_MV) for r in plain.rows
    ]
    ref = railss.comfort(None, speed)
    assert {r.speed_kmh for r in ref.rows} == {r.speed_kmh for r in other.rows}


@pytest.mark.parametrize(
    ("speeds", "name", "rule"),
    [
        ([], "speeds_kmh", "at least one speed"),
        ("abc", "speed", "must be a number of km/h"),
        (object(), "speeds_kmh", "must be a speed in km/h or a list of them"),
        (np.float64(1e4), "speed", "must satisfy 0 < speed"),
    ],
)
def test_bad_speeds_as_comfort_refuses_them(speeds, name, rule):
    err = _refused(name, rule, AXES, speeds_kmh=speeds)
    with pytest.raises(InputError) as ref:
        railss.comfort(None, speeds)
    assert (ref.value.name, ref.value.rule) == (err.name, err.rule)
