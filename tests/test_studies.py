"""Sweeps, grids, exports, failed cases and parallel execution (railss.studies.sweep,
railss.studies.cases)."""

from __future__ import annotations

import csv
import io
import json
import math
import os
import re
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from railss.cli.common import parse_range, parse_values
from railss.cli.main import main
from railss.engine import Engine, require_dask
from railss.errors import InputError
from railss.io.output import write_atomic
from railss.ride.comfort_index import comfort
from railss.ride.comfort_profile import comfort_profile
from railss.studies import chunks
from railss.studies import sweep as studies
from railss.studies.cases import SWEEPABLE, CaseTable, make_cases
from railss.studies.chunks import Study
from railss.studies.sweep import sweep
from railss.vehicle.params import Vehicle

# Table-1 values at 250 km/h, poor track (A = 1.080e-6), from the comfort-index
# issue (the covariance method, checked there against the direct integral).
TABLE1_250 = {
    ("flexible", "front"): 1.6885,
    ("flexible", "centre"): 1.6809,
    ("flexible", "rear"): 1.9283,
    ("rigid", "front"): 1.5666,
    ("rigid", "centre"): 0.7652,
    ("rigid", "rear"): 1.8834,
}


def _by_key(result):
    return {(r.case, r.model, r.point): r for r in result.rows}


# ----------------------------------------------------------------- the grid
def test_parse_values_and_range():
    assert parse_values("1, 2.5,3e9") == (1.0, 2.5, 3e9)
    # linspace semantics, both ends included (the CLI contract START:STOP:COUNT)
    assert parse_range("0.1:0.3:3") == pytest.approx((0.1, 0.2, 0.3))
    assert parse_range("5:5:1") == (5.0,)
    for bad in ("1,,2", "a,b", "nan"):
        with pytest.raises(InputError, match="--values"):
            parse_values(bad)
    for bad in ("1:2", "1:2:0", "1:2:x", "1:2:1"):
        with pytest.raises(InputError, match="--range"):
            parse_range(bad)


def test_grid_is_the_cartesian_product_first_axis_outermost():
    axes, cases = make_cases({"EI": [1e9, 2e9], "zeta_c": [0.1, 0.2, 0.3]}, speeds_kmh=[100, 200])
    assert [n for n, _ in axes] == ["EI", "zeta_c", "speed_kmh", "track_A"]
    assert len(cases) == 2 * 3 * 2
    assert [c.index for c in cases] == list(range(12))
    assert cases[0].settings == (("EI", 1e9), ("zeta_c", 0.1))
    assert cases[1].speed_kmh == 200.0  # speed innermost
    assert cases[2].settings == (("EI", 1e9), ("zeta_c", 0.2))
    assert cases[-1].settings == (("EI", 2e9), ("zeta_c", 0.3))
    # speed and A as explicit axes (and their aliases)
    axes, cases = make_cases([("A", [1e-6, 2e-6]), ("speed", [50.0])])
    assert [n for n, _ in axes] == ["track_A", "speed_kmh"]
    assert [c.track_A for c in cases] == [1e-6, 2e-6]


def test_grid_rejects_bad_axes():
    with pytest.raises(InputError, match="cannot be swept"):
        make_cases({"mass": [1.0]})
    with pytest.raises(InputError, match="at least one"):
        make_cases({"EI": []})
    with pytest.raises(InputError, match="swept twice"):
        make_cases([("speed", [100]), ("speed_kmh", [200])])
    with pytest.raises(InputError, match="speed"):
        make_cases({"speed_kmh": [700.0]})
    with pytest.raises(InputError, match="track_A"):
        make_cases({"track_A": [-1.0]})
    assert {"EI", "zeta_c", "zeta_b", "speed_kmh", "track_A", "a_b"} <= set(SWEEPABLE)


# ------------------------------------------------------------- the values
def test_sweep_matches_comfort_and_table1():
    result = sweep(speeds_kmh=[100.0, 250.0])
    ref = comfort(Vehicle(), [100.0, 250.0], models="both")
    ref_by = {(r.speed_kmh, r.model, r.point): r for r in ref.rows}
    assert len(result) == 2 * 2 * 3
    for r in result.rows:
        c = ref_by[(r.speed_kmh, r.model, r.point)]
        assert pytest.approx(c.N_MV, rel=1e-12) == r.N_MV
        assert r.a_w_rms == pytest.approx(c.a_w_rms, rel=1e-12)
        assert r.x_m == pytest.approx(c.x_m)
        if r.speed_kmh == 250.0:
            assert pytest.approx(TABLE1_250[(r.model, r.point)], abs=6e-5) == r.N_MV


def test_model_error_and_critical_point():
    result = sweep({"EI": [2e9, 6e9]}, speeds_kmh=[150.0, 280.0])
    rows = _by_key(result)
    for case in result.cases:
        for point in ("front", "centre", "rear"):
            nf = rows[(case.index, "flexible", point)].N_MV
            nr = rows[(case.index, "rigid", point)].N_MV
            # Fig. 3's definition, from the two rows of the table
            expected = (nf - nr) / nf
            assert rows[(case.index, "flexible", point)].model_error == pytest.approx(expected)
            assert rows[(case.index, "rigid", point)].model_error == pytest.approx(expected)
        for model in ("flexible", "rigid"):
            group = [rows[(case.index, model, p)] for p in ("front", "centre", "rear")]
            flags = [r.critical for r in group]
            assert sum(flags) == 1
            assert group[int(np.argmax([r.N_MV for r in group]))].critical
    crit = result.critical()
    assert len(crit) == len(result.cases) * 2
    assert {c["point"] for c in crit} <= {"front", "centre", "rear"}


def test_profile_maximum_matches_comfort_profile():
    vehicle = Vehicle(EI=4e9)
    result = sweep(vehicle=vehicle, speeds_kmh=[120.0, 250.0], n_profile=133)
    for r in result.select(point="centre"):
        prof = comfort_profile(vehicle, r.speed_kmh, model=r.model, n_points=133)
        assert r.x_max == pytest.approx(prof.x_max, abs=1e-6)
        assert r.N_max == pytest.approx(prof.N_max, rel=1e-12)
        # the maximum along the carbody is at least the largest reference point
        assert (
            r.N_max >= max(q.N_MV for q in result.select(model=r.model) if q.case == r.case) - 1e-12
        )
    skipped = sweep(vehicle=vehicle, speeds_kmh=[250.0], n_profile=None)
    assert all(math.isnan(r.x_max) for r in skipped.rows)


def test_only_one_model_and_custom_points():
    result = sweep(speeds_kmh=250.0, models="flexible", x=[0.0, 13.2])
    assert [r.point for r in result.rows] == ["x=0", "x=13.2"]
    assert all(math.isnan(r.model_error) for r in result.rows)
    ref = comfort(speeds_kmh=250.0, x=[0.0, 13.2])
    assert [r.N_MV for r in result.rows] == pytest.approx([r.N_MV for r in ref.rows], rel=1e-12)


def test_values_along_an_axis_and_selection():
    result = sweep({"zeta_b": [0.1, 0.2, 0.3]}, speeds_kmh=[200.0, 250.0], n_profile=0)
    with pytest.raises(InputError, match="along"):
        result.values("flexible", "rear")  # two axes vary
    z, n = result.values("flexible", "rear", along="zeta_b", where={"speed_kmh": 250.0})
    assert z.tolist() == [0.1, 0.2, 0.3]
    ref = [
        comfort(Vehicle().replace(zeta_b=zb), 250.0).select(point="rear")[0].N_MV
        for zb in (0.1, 0.2, 0.3)
    ]
    assert n == pytest.approx(ref, rel=1e-12)


# --------------------------------------------------------- failed cases
def test_failed_cases_are_recorded_and_the_others_complete():
    result = sweep({"a_b": [1.28, 9.6, 10.0]}, speeds_kmh=[250.0], n_profile=0)
    assert len(result.rows) == 3 * 2 * 3  # every case x model x point has its row
    good = [r for r in result.rows if r.case == 0]
    assert all(r.error is None for r in good)
    assert pytest.approx(TABLE1_250[("flexible", "front")], abs=6e-5) == good[0].N_MV
    bad = [r for r in result.rows if r.case in (1, 2)]
    assert all(r.error and "a_b" in r.error and math.isnan(r.N_MV) for r in bad)
    assert [f.case for f in result.failures] == [1, 2]
    summary = result.failure_summary()
    assert summary.startswith("2 of 3 cases failed")
    assert "a_b=9.6" in summary
    assert "must satisfy 0 < a_b < a_c" in summary
    assert sweep(speeds_kmh=100.0, n_profile=0).failure_summary() == ""


# ------------------------------------------------------------ exports
def test_csv_and_json_exports(tmp_path):
    result = sweep({"a_b": [1.28, 9.6]}, speeds_kmh=[250.0], n_profile=0)
    path = tmp_path / "out.csv"
    text = result.to_csv(path)
    assert path.read_text(encoding="utf-8") == text
    rows = list(csv.DictReader(io.StringIO(text)))
    assert list(rows[0]) == list(result.columns)
    assert len(rows) == len(result.rows)
    for row, r in zip(rows, result.rows, strict=True):
        if r.error is None:
            assert float(row["N_MV"]) == r.N_MV  # full precision round trip
        else:
            assert row["N_MV"] == ""
            assert row["error"] == r.error
    doc = json.loads(result.to_json(tmp_path / "out.json"))
    assert doc["columns"] == list(result.columns)
    assert doc["results"][6]["N_MV"] is None  # NaN -> null: valid JSON
    assert doc["failures"][0]["case"] == 1
    assert json.loads((tmp_path / "out.json").read_text()) == doc


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    frame = sweep(speeds_kmh=[100.0, 250.0], n_profile=0).to_pandas()
    assert isinstance(frame, pd.DataFrame)
    assert len(frame) == 12


def test_to_pandas_without_pandas(monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(InputError, match="pandas"):
        sweep(speeds_kmh=100.0, n_profile=0).to_pandas()


def test_write_atomic_leaves_old_file_on_failure(tmp_path, monkeypatch):
    path = tmp_path / "table.csv"
    write_atomic(path, "old\n")

    def broken(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr("railss.io.output.os.replace", broken)
    with pytest.raises(OSError, match="disk full"):
        write_atomic(path, "new\n")
    assert path.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["table.csv"]  # no temporary left


# ------------------------------------------------------------ execution
AXES = {"EI": [2e9, 3.2e9, 5e9], "a_b": [1.28, 9.6]}
SPEEDS = [80.0, 160.0, 250.0]


@pytest.fixture(scope="module")
def serial():
    return sweep(AXES, speeds_kmh=SPEEDS, n_profile=33)


def test_executor_gives_identical_results(serial):
    with ThreadPoolExecutor(max_workers=2) as ex:
        engine = Engine(executor=ex, chunk_size=2)
        result = sweep(AXES, speeds_kmh=SPEEDS, n_profile=33, engine=engine)
    assert result.rows == serial.rows
    assert result.to_dict() == serial.to_dict()


def test_dask_local_cluster_identical_and_in_order(serial):
    pytest.importorskip("distributed")
    engine = Engine(workers=2, processes=False, chunk_size=1)
    result = sweep(AXES, speeds_kmh=SPEEDS, n_profile=33, engine=engine)
    assert result.rows == serial.rows
    assert [r.case for r in result.rows] == [r.case for r in serial.rows]


def test_dask_scheduler_address(serial):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster:
        engine = Engine(scheduler=cluster.scheduler_address, chunk_size=3)
        result = sweep(AXES, speeds_kmh=SPEEDS, n_profile=33, engine=engine)
    assert result.rows == serial.rows


def test_engine_argument_is_checked():
    with pytest.raises(InputError, match="engine"):
        sweep(speeds_kmh=100.0, engine={"workers": 2})
    with pytest.raises(InputError, match="engine"):
        comfort(speeds_kmh=100.0, engine="dask")


def test_without_dask_the_options_name_themselves(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(InputError, match=r"workers.*railss\[dask\]"):
        require_dask("workers", 2)
    with pytest.raises(InputError, match="scheduler"):
        Engine(scheduler="tcp://localhost:8786")
    assert main(["sweep", "--speed", "100", "--scheduler", "tcp://h:1"]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert "--scheduler" in err
    assert "railss[dask]" in err
    assert main(["comfort", "--speed", "100", "--scheduler", "tcp://h:1"]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert "--scheduler" in err
    # local workers are forked from this process: no Dask needed
    assert main(["sweep", "--speed", "100", "--workers", "2"]) == 0
    assert "N_MV" in capsys.readouterr().out


def test_comfort_on_an_engine_equals_comfort():
    speeds = [60.0, 100.0, 180.0, 250.0, 300.0]
    ref = comfort(Vehicle(), speeds, models="both", x=[0.0, 26.4])
    with ThreadPoolExecutor(max_workers=2) as ex:
        # chunks of 2 (model, speed) pairs: one chunk spans both models
        engine = Engine(executor=ex, chunk_size=2)
        result = comfort(Vehicle(), speeds, models="both", x=[0.0, 26.4], engine=engine)
    assert result.rows == ref.rows
    assert result.to_dict() == ref.to_dict()


# ------------------------------------------------------------------ CLI
def test_cli_sweep_json_and_csv(tmp_path, capsys):
    path = tmp_path / "s.csv"
    argv = [
        "sweep",
        "--param",
        "EI",
        "--values",
        "2e9,4e9",
        "--param",
        "zeta_c",
        "--range",
        "0.1:0.3:3",
        "--speed",
        "250",
        "--json",
        "--csv",
        str(path),
    ]
    assert main(argv) == 0
    out, err = capsys.readouterr()
    assert err == ""  # no progress bar with --json
    doc = json.loads(out)
    assert doc.pop("inputs")["models"] == ["flexible", "rigid"]
    assert len(doc["results"]) == 2 * 3 * 2 * 3
    api = sweep({"EI": [2e9, 4e9], "zeta_c": [0.1, 0.2, 0.3]}, speeds_kmh=250.0)
    assert doc == json.loads(api.to_json())
    assert path.read_text() == api.to_csv()


def test_cli_sweep_failed_cases_exit_3_with_summary(capsys):
    assert main(["sweep", "--param", "a_b", "--values", "1.28,9.6"]) == 3
    out, err = capsys.readouterr()
    assert "failed: a_b = 9.6" in out
    assert "1 of 2 cases failed" in err


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["sweep", "--values", "1,2"], "--values must follow"),
        (["sweep", "--param", "EI"], "needs --values"),
        (["sweep", "--param", "bogus", "--values", "1"], "cannot be swept"),
        (["sweep", "--param", "EI", "--range", "1:2"], "--range"),
        (["sweep", "--csv", "/nonexistent-dir/x.csv"], "--csv"),
        (["sweep", "--speed", "0"], "--speed"),
        # the library's checks, under the option's name (railss.cli.sweep._OPTION)
        (
            ["sweep", "--param", "EI", "--values", "1", "--param", "EI", "--values", "2"],
            "--param = 'EI': is swept twice",
        ),
        (["sweep", "--profile-points", "2"], "--profile-points = 2"),
        (["sweep", "--profile-points", "-1"], "--profile-points = -1"),
        (["sweep", "--x", "-1"], "--x = -1.0"),
        (["sweep", "--workers", "0"], "--workers = 0: must be a whole number >= 1"),
        (["comfort", "--speed", "100", "--workers", "0"], "--workers = 0"),
        (["sweep", "--scheduler", " "], "--scheduler = ' '"),
    ],
)
def test_cli_sweep_bad_input(argv, needle, capsys):
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert needle in err
    assert err.count("\n") == 1


def test_cli_comfort_workers_same_json(capsys):
    pytest.importorskip("distributed")
    assert main(["comfort", "--speed", "100", "--speed", "250", "--json"]) == 0
    serial, _ = capsys.readouterr()
    assert main(["comfort", "--speed", "100", "--speed", "250", "--json", "--workers", "2"]) == 0
    parallel, _ = capsys.readouterr()
    assert parallel == serial
    assert len(json.loads(serial)["results"]) == 6


@pytest.mark.parametrize(
    ("tty", "json_flag", "expected"),
    [(True, False, True), (True, True, True), (False, False, False), (False, True, False)],
)
def test_cli_progress_bar_only_on_a_terminal(  # on stderr: --json on stdout is unaffected
    monkeypatch, capsys, tty, json_flag, expected
):
    import railss.cli.sweep as cli_sweep

    seen = {}

    def recording(*args, **kwargs):
        seen["progress"] = kwargs["engine"].progress
        return sweep(*args, **{**kwargs, "engine": None})

    monkeypatch.setattr(cli_sweep, "sweep", recording)
    monkeypatch.setattr(sys.stderr, "isatty", lambda: tty)
    argv = ["sweep", "--speed", "100", "--profile-points", "0"] + (["--json"] if json_flag else [])
    assert main(argv) == 0
    capsys.readouterr()
    assert seen["progress"] is expected


# ------------------------------------------------ review fixes (inputs and outputs)
def _one_line_exit_2(capsys, *needles):
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("\n") == 1, err
    for needle in needles:
        assert needle in err, err
    return err


def test_cli_sweep_csv_unwritable_locations(tmp_path, monkeypatch, capsys):
    # a path under a regular file: refused before the sweep runs
    afile = tmp_path / "afile"
    afile.write_text("")
    assert main(["sweep", "--speed", "100", "--csv", str(afile / "x.csv")]) == 2
    _one_line_exit_2(capsys, "--csv", "cannot be written")
    # a directory that refuses the file only when it is written (as /proc does)
    import railss.io.output as output

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(output.tempfile, "mkstemp", refuse)
    argv = ["sweep", "--speed", "100", "--profile-points", "0", "--csv", str(tmp_path / "s.csv")]
    assert main(argv) == 2
    _one_line_exit_2(capsys, "--csv", "s.csv", "cannot be written: Permission denied")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_empty_point_lists_are_input_errors(capsys):
    for kw in ({"at": []}, {"x": []}, {"at": (), "x": ()}):
        with pytest.raises(InputError, match="at least one point"):
            sweep(**kw)
    assert main(["sweep", "--at", ""]) == 2
    _one_line_exit_2(capsys, "--at")


def test_cli_sweep_x_beyond_L_is_refused_before_running(monkeypatch, capsys):

    monkeypatch.setattr(studies, "_run_chunk", lambda *a, **k: pytest.fail("a case ran"))
    # Table 1: L = 26.4 m (brief), so x = 100 m is off the carbody
    assert main(["sweep", "--x", "100"]) == 2
    _one_line_exit_2(capsys, "--x", "26.4")
    with pytest.raises(InputError, match="x = 100"):
        sweep(x=[100.0])


def test_cli_sweep_x_beyond_some_swept_L_fails_those_cases_only(capsys):
    argv = ["sweep", "--param", "L", "--values", "20,26.4", "--x", "25", "--profile-points", "0"]
    assert main(argv) == 3
    _, err = capsys.readouterr()
    assert "1 of 2 cases failed" in err


def test_speed_given_twice_is_an_input_error(capsys):
    with pytest.raises(InputError, match="given twice"):
        sweep({"speed": [100.0, 200.0]}, speeds_kmh=250.0)
    with pytest.raises(InputError, match="given twice"):
        make_cases({"speed_kmh": [100.0]}, speeds_kmh=[250.0])
    assert main(["sweep", "--param", "speed", "--values", "100,200", "--speed", "250"]) == 2
    _one_line_exit_2(capsys, "--speed", "twice")


def test_cli_speed_takes_several_values_after_one_flag(capsys):
    common = ["sweep", "--model", "rigid", "--at", "centre", "--profile-points", "0", "--json"]
    assert main([*common, "--speed", "100", "200", "--speed", "250"]) == 0
    several = json.loads(capsys.readouterr().out)
    assert main([*common, "--speed", "100", "--speed", "200", "--speed", "250"]) == 0
    repeated = json.loads(capsys.readouterr().out)
    assert several == repeated
    assert [r["speed_kmh"] for r in several["results"]] == [100.0, 200.0, 250.0]


@pytest.mark.parametrize(
    ("option", "raw", "values"),
    [
        ("--values", "-0.1,0.2", [-0.1, 0.2]),
        ("--range", "-0.1:0.1:3", [-0.1, 0.0, 0.1]),
        ("--values", "-1e-2", [-0.01]),
        ("--range", "-.5:.5:2", [-0.5, 0.5]),
    ],
)
def test_cli_negative_values_and_ranges(option, raw, values, capsys):
    argv = ["sweep", "--param", "zeta_c", option, raw, "--model", "rigid", "--at", "rear"]
    argv += ["--profile-points", "0", "--json"]
    code = main(argv)
    out, err = capsys.readouterr()
    assert "expected one argument" not in err
    doc = json.loads(out)
    assert doc["axes"][0] == {"name": "zeta_c", "values": values}
    # a negative damping ratio is not physical (eq. 32): those cases fail, the others run
    assert code == (3 if any(v < 0 for v in values) else 0)
    assert ("zeta_c = -" in err) == any(v < 0 for v in values)


def test_non_finite_results_are_failed_cases_without_warnings(monkeypatch):
    import railss.covariance.stacked as stacked

    def degenerate(real):
        def patched(sm, V, *args):
            S = real(sm, V, *args)
            hit = V == 200.0 / 3.6
            S[hit] = S[hit] * np.array(0.0) / np.array(0.0)  # NaN with an 'invalid' error
            return S

        return patched

    # both routes to Σ: the vehicles of a batch prepared together, and one by one
    monkeypatch.setattr(chunks, "_covariances", degenerate(chunks._covariances))
    monkeypatch.setattr(stacked, "covariance_rows", degenerate(stacked.covariance_rows))
    # filterwarnings = error: a RuntimeWarning would raise here
    result = sweep(speeds_kmh=[100.0, 200.0])
    (failure,) = result.failures
    assert failure.case == 1
    assert "non-finite" in failure.error
    assert all(math.isnan(r.N_MV) for r in result.rows if r.case == 1)
    assert all(math.isfinite(r.N_MV) for r in result.rows if r.case == 0)


def test_failure_summary_is_capped():
    # a_b >= a_c = 9.6 m (Table 1) is not physical: 25 failed cases
    values = [9.7 + 0.01 * k for k in range(25)]
    result = sweep({"a_b": values}, models="rigid", at="centre", n_profile=0)
    lines = result.failure_summary().splitlines()
    assert lines[0] == "25 of 25 cases failed:"
    assert len(lines) == 1 + 20 + 1
    assert lines[-1].startswith("  ... and 5 more")
    assert result.table().count("failed: a_b") == 25  # the table keeps every row


def test_empty_speed_lists_are_input_errors():
    with pytest.raises(InputError, match="speeds_kmh"):
        sweep(speeds_kmh=[])
    with pytest.raises(InputError, match="speeds_kmh"):
        comfort(speeds_kmh=[], engine=Engine())


def test_comfort_and_profile_to_pandas(monkeypatch):
    pd = pytest.importorskip("pandas")
    result = comfort(speeds_kmh=[100.0, 250.0], models="both")
    frame = result.to_pandas()
    assert isinstance(frame, pd.DataFrame)
    assert list(frame.columns) == ["speed_kmh", "model", "point", "x_m", "N_MV", "a_w_rms"]
    assert len(frame) == len(result.rows) == 2 * 2 * 3
    # the frame holds the rows, in order (compared with the row objects, not the frame code)
    assert frame["N_MV"].tolist() == [r.N_MV for r in result.rows]
    assert frame["point"].tolist() == [r.point for r in result.rows]
    profile = comfort_profile(speed_kmh=250.0, n_points=11)
    pframe = profile.to_pandas()
    assert list(pframe.columns) == ["x_m", "N_MV"]
    assert pframe["x_m"].tolist() == profile.x_m.tolist()
    assert pframe["N_MV"].tolist() == profile.N_MV.tolist()
    monkeypatch.setitem(sys.modules, "pandas", None)
    for obj in (result, profile):
        with pytest.raises(InputError, match="pandas"):
            obj.to_pandas()


# ------------------------------------------------- columns, batches, vehicles
def test_case_table_builds_any_slice_of_the_grid():
    axes, cases = make_cases({"EI": [1e9, 2e9, 3e9], "m_c": [3e4, 4e4]}, speeds_kmh=[50, 90])
    table = CaseTable.from_axes(axes)
    assert table.cases() == cases  # the Case objects of make_cases, in grid order
    assert CaseTable.from_axes(axes, 3, 9).cases() == cases[3:9] == table[3:9].cases()
    assert table[5] == cases[5]
    assert len(CaseTable.from_axes(axes, 10, 99)) == len(cases) - 10


def test_fast_vehicles_equal_replace_and_fail_the_same_way():
    base = Vehicle()
    names = ("L", "a_c", "a_b", "c_zc", "EI", "zeta_s")
    rng = np.random.default_rng(7)
    rows = [
        (26.4, 9.5, 1.28, 17220.0, 3.2e9, 0.015),  # Table 1
        (26.4, 9.5, 1.28, 0.0, 3.2e9, 0.0),  # no damping is allowed (>= 0)
        (19.0, 9.5, 1.28, 1e4, 3e9, 0.01),  # a_c = L/2: not physical
        (26.4, 9.5, 9.5, 1e4, 3e9, 0.01),  # a_b = a_c: not physical
        (26.4, 9.5, 1.28, -1.0, 3e9, 0.01),  # negative damping
        (26.4, 9.5, 1.28, 1e4, 0.0, 0.01),  # EI must be > 0
        (26.4, 9.5, 1.28, 1e4, 1e12, 0.01),  # EI beyond RANGE_FACTOR times Table 1
        (-1.0, -2.0, 1.28, 1e4, 3e9, 0.01),  # two bad values: the first field's error
    ]
    rows += [tuple(rng.uniform(0.5, 1.5) * np.array(rows[0])) for _ in range(20)]
    for row, got in zip(rows, chunks._vehicles(base, names, rows), strict=True):
        changes = dict(zip(names, row, strict=True))
        if isinstance(got, ValueError):
            with pytest.raises(ValueError, match="^" + re.escape(str(got)) + "$"):
                base.replace(**changes)
        else:
            expected = base.replace(**changes)
            assert got == expected
            assert hash(got) == hash(expected)
    assert sum(isinstance(v, ValueError) for v in chunks._vehicles(base, names, rows)) == 6


def test_study_run_on_a_slice_equals_those_cases_of_the_sweep():
    axes = {"EI": [2e9, 3.2e9], "c_zc": [1e4, 2e4]}
    full = sweep(axes, speeds_kmh=[120.0, 240.0], n_profile=33)
    table = CaseTable.from_axes(full.axes)
    part = Study(n_profile=33).run(table[3:7], full.axes)
    assert part.rows == tuple(r for r in full.rows if 3 <= r.case < 7)


NEW_VEHICLES = {"EI": np.linspace(1.5e9, 9.5e9, 300)}  # a new vehicle in every case


def test_new_vehicle_per_case_dask_rows_identical_to_serial():
    pytest.importorskip("distributed")
    serial = sweep(NEW_VEHICLES, speeds_kmh=[210.0])
    # chunks of 256 cases: two tasks on two worker processes
    dask = sweep(NEW_VEHICLES, speeds_kmh=[210.0], engine=Engine(workers=2, chunk_size=200))
    assert dask.rows == serial.rows
    assert dask.to_dict() == serial.to_dict()
    # and the batched evaluation agrees with the one-vehicle public functions
    for case in (0, 137, 299):
        vehicle = Vehicle(EI=float(NEW_VEHICLES["EI"][case]))
        ref = comfort(vehicle, 210.0, models="both")
        rows = [r for r in serial.rows if r.case == case]
        assert [r.N_MV for r in rows] == pytest.approx([r.N_MV for r in ref.rows], rel=1e-12)
        prof = comfort_profile(vehicle, 210.0, model="rigid")
        assert rows[-1].N_max == pytest.approx(prof.N_max, rel=1e-9)


@pytest.mark.slow
def test_million_cases_example_survives_a_killed_worker(tmp_path):
    distributed = pytest.importorskip("distributed")
    script = Path(__file__).parent.parent / "examples" / "million_cases.py"
    n_cases, chunk = 3000, 256
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        argv = [sys.executable, str(script), str(tmp_path), "--cases", str(n_cases)]
        argv += ["--chunk", str(chunk), "--scheduler", cluster.scheduler_address]
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 120
        while not list(tmp_path.glob("part-*")) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert list(tmp_path.glob("part-*")), "no part written"
        pids = client.run(os.getpid)
        victim = sorted(pids.values())[0]
        os.kill(victim, signal.SIGKILL)  # mid-run: parts remain to be done
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err[-2000:]
        assert victim not in client.run(os.getpid).values()  # that worker did die
    parts = sorted(tmp_path.glob("part-*.csv")) or sorted(tmp_path.glob("part-*.parquet"))
    assert len(parts) == -(-n_cases // chunk)
    seen = []
    for part in parts:
        with open(part, newline="") as fh:
            rows = list(csv.DictReader(fh))
        seen += [int(r["case"]) for r in rows]
        assert all(r["error"] == "" and float(r["N_MV_flexible_rear"]) > 0 for r in rows)
    assert sorted(seen) == list(range(n_cases))  # every case once
    assert not list(tmp_path.glob(".part-*"))  # no temporary file left behind


def test_axis_order_does_not_change_a_case():
    # speed outermost: every run has one case and the vehicles alternate within a batch;
    # EI outermost: one run per (vehicle, track) holds both speeds
    inner = sweep({"EI": [2e9, 5e9], "A": [1.08e-6, 4.032e-7]}, speeds_kmh=[90.0, 270.0])
    outer = sweep([("speed", [90.0, 270.0]), ("A", [1.08e-6, 4.032e-7]), ("EI", [2e9, 5e9])])

    def values(result):
        out = {}
        for r in result.rows:
            key = (r.settings[result.names.index("EI")], r.speed_kmh, r.track_A, r.model, r.point)
            out[key] = (r.N_MV, r.a_w_rms, r.model_error, r.critical, r.x_max, r.N_max)
        return out

    assert len(values(inner)) == 2 * 2 * 2 * 2 * 3
    assert values(outer) == values(inner)  # the same bits, whatever the grid order


@pytest.mark.parametrize(("knob", "damper"), [("zeta_c", "c_zc"), ("c_zb", "zeta_b")])
def test_a_knob_and_its_damper_cannot_be_swept_together(knob, damper):
    # issue 10: sweeping zeta_c = 0.2 and c_zc = 1000 gave the zeta_c value in a row that
    # claimed c_zc = 1000; a parameter file with both is refused, and so is such a grid
    from railss.errors import InputError
    from railss.studies.sweep import sweep

    with pytest.raises(InputError, match=f"cannot be swept with {knob}"):
        sweep(
            {
                knob: [0.2 if knob.startswith("zeta") else 1000.0],
                damper: [0.2 if damper.startswith("zeta") else 1000.0],
            },
            speeds_kmh=250,
        )
