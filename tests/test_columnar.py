"""The columnar comfort result shows exactly what the row-by-row result showed.

The reference is a frozen copy of the code before the results held arrays
(tests/rowwise_reference.py: the rows built eagerly by the former
``_index_rows`` and ``with_design`` loops, the former ``ComfortResult``
views), fed the same variances and gradients; every public view must agree
value for value, and the JSON text byte for byte.
"""

import json
import pickle

import control as ct
import numpy as np
import pandas as pd
import pytest
from rowwise_reference import rowwise_comfort

from railss.active.schedule import ScheduledController
from railss.errors import InputError
from railss.ride.comfort_index import comfort
from railss.ride.comfort_row import ComfortRow


def _sky(gain, outputs=("F_sec1", "F_sec2")):
    n = len(outputs)
    inputs = ["v_pivot1", "v_pivot2"][:n] if n <= 2 else None
    return ct.ss([], [], [], -gain * np.eye(n), inputs=inputs, outputs=list(outputs))


SKYHOOK = _sky(2e4)
# the same actuators at each design speed: one block; other actuators: a block per speed
SAME = ScheduledController((80.0, 200.0), (_sky(1e4), _sky(3e4)))
OTHER = ScheduledController(
    (80.0, 200.0),
    (_sky(1e4), ct.ss([], [], [], [[-2e4]], inputs=["v_pivot1"], outputs=["F_sec1"])),
)
GRAD = ["k_zc", "c_zb", "EI"]
CALLS = [
    dict(speeds_kmh=[20.0, 90.0, 250.0], models="both"),
    dict(speeds_kmh=[60.0, 250.0], models="rigid", index="nmv,sperling,iso2631-1"),
    dict(speeds_kmh=[120.0], x=[0.0, 5.0, 12.3, 24.5], index="sperling,iso2631-4", duration=60.0),
    dict(speeds_kmh=[90.0, 200.0], models="both", index="vdv", duration=300.0, track="good"),
    dict(speeds_kmh=[50.0, 250.0], models="both", controller=SKYHOOK),
    dict(speeds_kmh=[160.0], at=["front", "rear"], index="nmv,sperling", controller=SKYHOOK),
    dict(speeds_kmh=[250.0, 250.0, 80.0], x=[5.0, 5.0, 20.0]),  # a speed and a label twice
    dict(speeds_kmh=[60.0, 150.0, 240.0, 90.0], models="both", controller=SAME),
    dict(speeds_kmh=[60.0, 250.0, 70.0], models="both", controller=OTHER, index="nmv,sperling"),
    dict(speeds_kmh=[90.0, 250.0], models="both", gradient=GRAD, index="sperling,vdv", duration=60),
    dict(speeds_kmh=[120.0, 200.0], x=[5.0, 20.0], suspension=True, profile=True),
    dict(speeds_kmh=[100.0, 250.0], models="both", gradient=GRAD, suspension=True, profile=True),
    dict(speeds_kmh=[80.0, 220.0], controller=SKYHOOK, gradient=["k_zb"], index="iso2631-1"),
    dict(speeds_kmh=[150.0], models="rigid", controller=SKYHOOK, suspension=True, gradient=[]),
]


@pytest.mark.parametrize("call", CALLS)
def test_every_view_as_before(call):
    new, old = comfort(**call), rowwise_comfort(**call)
    fresh = comfort(**call)  # rows taken one at a time, before .rows was ever built
    assert [fresh[i] for i in range(len(old.rows))] == list(old.rows)
    assert fresh[-1] == old.rows[-1]
    again = comfort(**call)
    assert again.critical() == old.critical()  # critical rows before .rows
    assert all(any(r is q for q in again.rows) for r in again.critical())  # rows themselves
    assert new[1:3] == old.rows[1:3]
    assert new.rows == old.rows
    assert list(new) == list(old)
    assert len(new) == len(old)
    assert all(type(r) is ComfortRow for r in new.rows)
    assert [r.to_dict() for r in new.rows] == [r.to_dict() for r in old.rows]
    assert new.table() == old.table()
    assert str(new) == str(old)
    assert new.to_dict() == old.to_dict()
    assert json.dumps(new.to_dict()) == json.dumps(old.to_dict())  # key order, float text
    for table in ("comfort", "suspension", "profile"):
        a, b = new.to_pandas(table), old.to_pandas(table)
        pd.testing.assert_frame_equal(a, b, check_exact=True)
        assert list(a.dtypes) == list(b.dtypes)
    assert new.columns == old.columns
    assert new.actuators == old.actuators
    assert (new.suspension, new.profile) == (old.suspension, old.profile)
    for index in ["nmv", *old.indices]:
        assert new.critical(index) == old.critical(index)
        for model in ("flexible", "rigid"):
            for point in ("front", "centre", "rear", "x=5", "x=20", "nowhere"):
                v_new, n_new = new.values(model, point, index)
                v_old, n_old = old.values(model, point, index)
                assert (v_new.dtype, n_new.dtype) == (v_old.dtype, n_old.dtype)
                assert v_new.tolist() == v_old.tolist()
                assert n_new.tolist() == n_old.tolist()
    for model in (None, "flexible", "rigid"):
        for point in (None, "front", "x=5"):
            assert new.select(model=model, point=point) == old.select(model=model, point=point)
    assert (new.method, new.track_A, new.indices, new.duration) == (
        old.method, old.track_A, old.indices, old.duration,
    )  # fmt: skip
    assert pickle.loads(pickle.dumps(new)) == new
    assert hash(new) == hash(fresh)
    with pytest.raises(InputError, match="was not computed"):
        new.critical(next(n for n in ("vdv", "iso2631-1") if n not in new.indices))


def test_schedules_exercise_both_actuator_layouts():
    # the OTHER schedule drives one actuator at 250 km/h and two at 60 and 70 (nearest design)
    res = comfort(speeds_kmh=[60.0, 250.0, 70.0], controller=OTHER)
    assert [(r.speed_kmh, r.name) for r in res.actuators] == [
        (60.0, "F_sec1"), (60.0, "F_sec2"), (250.0, "F_sec1"), (70.0, "F_sec1"), (70.0, "F_sec2"),
    ]  # fmt: skip
    assert len(res.actuator_columns) == 5
    with pytest.raises(ValueError, match="read-only"):
        res.actuator_columns.force_rms_N[0] = 1.0


def test_arrays_are_the_rows():
    res = comfort(speeds_kmh=[90.0, 250.0], models="both", index="nmv,sperling", gradient=GRAD)
    assert res.shape == (2, 2, 3)
    assert len(res) == 12
    # row i is the entry unravel_index(i, shape) of the arrays
    for i, r in enumerate(res.rows):
        m, s, p = np.unravel_index(i, res.shape)
        assert (r.N_MV, r.indices["sperling"], r.a_w_rms) == (
            res.array()[m, s, p],
            res.array("sperling")[m, s, p],
            res.array("a_w_rms")[m, s, p],
        )
        assert list(r.gradient.values()) == res.gradients["N_MV"][:, m, s, p].tolist()
        assert list(r.index_gradient["sperling"]) == GRAD
    with pytest.raises(ValueError, match="read-only"):
        res.data["N_MV"][0, 0, 0] = 1.0
    with pytest.raises(TypeError):
        res.data["N_MV"] = res.data["a_w_rms"]  # the mapping is read-only too
    with pytest.raises(ValueError, match="read-only"):
        res.gradients["Wz"][0, 0, 0, 0] = 1.0
    with pytest.raises(InputError, match="was not computed"):
        res.array("vdv")
    with pytest.raises(IndexError):
        res[12]
    assert res[-12] == res.rows[0]


def test_bad_construction_is_refused():
    ok = comfort(speeds_kmh=[90.0, 250.0])
    fields = (ok.speeds_kmh, ok.models, ok.points)
    with pytest.raises(InputError, match="shape"):
        type(ok)(*fields, {"N_MV": np.zeros((1, 2, 2)), "a_w_rms": np.zeros((1, 2, 3))}, "x", 1.0)
    with pytest.raises(InputError, match="columns"):
        type(ok)(*fields, {"N_MV": np.zeros((1, 2, 3))}, "covariance", 1.0)
