"""railss.optimize: the optimum against a brute-force grid and an independent evaluation.

Expected values come from other routes than the optimiser's: the sweep's
profile maxima on a grid of designs (railss.sweep), the profile maximum of
railss.comfort_profile at the optimum, and the suspension rows of
railss.comfort(..., suspension=True).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import railss
from railss.cli.main import main
from railss.errors import InputError

V0 = railss.Vehicle()
SPEEDS = (160.0, 220.0, 280.0)
PARAMS = {"c_zc": (V0.c_zc / 4, V0.c_zc * 4), "c_zb": (V0.c_zb / 4, V0.c_zb * 2)}


@pytest.fixture(scope="module")
def damping():
    return railss.optimize(params=PARAMS, speeds_kmh=SPEEDS)


def _worst_profile(vehicle, speeds):
    return max(railss.comfort_profile(vehicle, v).N_max for v in speeds)


def test_optimum_beats_every_point_of_a_brute_force_grid(damping):
    # 21 x 21 designs over the same bounds, each judged by the sweep's own profile maximum
    g1 = np.linspace(*PARAMS["c_zc"], 21)
    g2 = np.linspace(*PARAMS["c_zb"], 21)
    df = railss.sweep({"c_zc": g1, "c_zb": g2}, speeds_kmh=SPEEDS, at="centre").to_pandas()
    grid_best = df.groupby(["c_zc", "c_zb"])["N_max"].max().min()
    assert damping.converged
    assert damping.objective <= grid_best + 1e-6
    assert damping.objective < damping.start_objective


def test_reported_objective_is_the_exact_worst_profile_at_the_optimum(damping):
    # the optimiser's value against comfort_profile's refined maximum of the same design
    assert damping.objective == pytest.approx(_worst_profile(damping.vehicle, SPEEDS), rel=1e-7)
    assert damping.start_objective == pytest.approx(_worst_profile(V0, SPEEDS), rel=1e-7)
    for name, value in damping.parameters.items():
        assert getattr(damping.vehicle, name) == value


def test_result_views(damping):
    d = damping.to_dict()
    assert json.loads(json.dumps(d))["status"] == "converged"
    assert set(d) >= {
        "status",
        "objective",
        "start_objective",
        "parameters",
        "constraints",
        "evaluations",
        "speeds_kmh",
        "region",
    }
    assert d["evaluations"] == len(damping.history) == len(damping.to_pandas())
    assert "c_zc" in damping.table()
    fig = damping.plot()
    assert len(fig.axes) == 3


def test_stroke_limit_holds_and_is_active_at_the_optimum():
    # softer springs lower N_MV but lengthen the stroke: the limit (Table 1's own worst
    # stroke, from comfort's suspension rows) must bind
    speeds = (200.0, 300.0)
    rows = railss.comfort(V0, speeds, suspension=True).suspension
    limit = max(r.rms for r in rows if r.name.startswith("d_sec"))
    params = {"k_zc": (V0.k_zc / 2, V0.k_zc * 2), "c_zc": (V0.c_zc / 2, V0.c_zc * 2)}
    res = railss.optimize(params=params, speeds_kmh=speeds, constraints={"stroke_rms_m": limit})
    (c,) = res.constraints
    after = railss.comfort(res.vehicle, speeds, suspension=True).suspension
    stroke = max(r.rms for r in after if r.name.startswith("d_sec"))
    assert c.value == pytest.approx(stroke, rel=1e-9)
    assert stroke <= limit * (1 + 1e-6)
    assert c.active
    assert res.objective < res.start_objective


def test_infeasible_start_and_stopped_run_are_said_plainly():
    speeds = (250.0,)
    rows = railss.comfort(V0, speeds, suspension=True).suspension
    stroke = max(r.rms for r in rows if r.name.startswith("d_sec"))
    params = {"k_zc": (V0.k_zc / 2, V0.k_zc * 2)}
    res = railss.optimize(
        params=params, speeds_kmh=speeds, constraints={"stroke_rms_m": 0.9 * stroke}, max_iter=1
    )
    assert not res.start_feasible
    assert res.status in ("not converged", "infeasible")
    text = res.table()
    assert "start design is infeasible" in text
    assert res.warnings()


def test_a_bound_hit_is_reported():
    # softer secondary springs always help N_MV here: the lower bound is reached
    res = railss.optimize(params={"k_zc": (V0.k_zc / 2, V0.k_zc)}, speeds_kmh=(280.0,))
    assert res.bounds_hit == {"k_zc": "lower"}
    assert "k_zc is at its lower bound" in res.table()


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"params": {"a_c": (9.0, 10.0)}}, "params"),
        ({"params": {"nope": (1, 2)}}, "params"),
        ({"params": {"k_zc": (7e5, 6e5)}}, "k_zc"),
        ({"params": {"k_zc": (1e3, 1e6)}}, "k_zc"),
        ({"params": {"k_zc": (7e5, 8e5)}}, "k_zc"),
        ({"params": {}}, "params"),
        ({"constraints": {"stroke": 0.01}}, "constraints"),
        ({"constraints": {"stroke_rms_m": -1}}, "stroke_rms_m"),
        ({"speeds_kmh": []}, "speeds_kmh"),
        ({"region": "ends"}, "region"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, name):
    args = {"params": {"k_zc": (3e5, 1.2e6)}, "speeds_kmh": (200.0,), **kwargs}
    with pytest.raises(InputError) as err:
        railss.optimize(**args)
    assert err.value.name == name


def test_cli_json(capsys):
    status = main(
        [
            "optimize",
            "--param",
            "c_zc:8000:40000",
            "--speed",
            "200:280:3",
            "--region",
            "points",
            "--at",
            "centre",
            "--json",
        ]
    )
    out, err = capsys.readouterr()
    assert status == 0, err
    d = json.loads(out)
    assert d["region"] == "points"
    assert d["speeds_kmh"] == [200.0, 240.0, 280.0]
    assert d["objective"] <= d["start_objective"]


@pytest.mark.parametrize(
    "argv",
    [
        ["--param", "a_c:9:10", "--speed", "200"],
        ["--param", "k_zc:7e5:6e5", "--speed", "200"],
        ["--param", "k_zc:3e5:1e6", "--speed", "200", "--max-stroke", "-1"],
        ["--param", "k_zc", "--speed", "200"],
        ["--param", "k_zc:3e5:1e6", "--speed", "200", "--at", "centre"],
    ],
)
def test_cli_bad_input_is_one_line_and_status_2(argv, capsys):
    assert main(["optimize", *argv]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("\n") == 1


def test_an_equipment_item_is_tuned_as_an_absorber():
    # a 1000 kg item under the centre: its mount frequency and damping tuned for the centre's
    # worst N_MV; a 9 x 9 grid of the same two parameters, judged by railss.comfort, is the
    # independent reference
    from railss.vehicle.equipment import Equipment

    speeds = (200.0, 300.0)
    start = V0.replace(equipment=(Equipment(1000.0, 8.0, 0.1, V0.L / 2),))
    bounds = {"eq1_freq": (6.0, 10.0), "eq1_zeta": (0.03, 0.3)}
    res = railss.optimize(start, params=bounds, speeds_kmh=speeds, region="points", at=["centre"])

    def worst(f, z):
        v = V0.replace(equipment=(Equipment(1000.0, f, z, V0.L / 2),))
        return max(r.N_MV for r in railss.comfort(v, speeds, at=["centre"]))

    grid = min(worst(f, z) for f in np.linspace(6, 10, 9) for z in np.linspace(0.03, 0.3, 9))
    assert res.objective <= grid + 1e-6
    f, z = res.parameters["eq1_freq"], res.parameters["eq1_zeta"]
    assert res.objective == pytest.approx(worst(f, z), rel=1e-9)
    with pytest.raises(InputError, match="delays"):  # a_c moves the axles: no gradient
        railss.optimize(start, params={"a_c": (8.0, 10.0)}, speeds_kmh=speeds)
