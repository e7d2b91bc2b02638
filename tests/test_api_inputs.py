"""Bad arguments of the public functions: an :class:`InputError` that names the argument.

Each case was a traceback of another type (TypeError, AttributeError, OverflowError, a bare
ValueError from numpy or python-control), a NaN result or a memory error before; the
expected names and rule fragments are those of the checks the calls now make.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import railss
from railss.active.controllers import skyhook
from railss.errors import InputError
from tests.conftest import refused

V = railss.Vehicle()
K = skyhook(2e4)
HUGE = 10**400  # an int no float holds


CASES = {
    "static_axle_loads g=nan": (lambda: railss.static_axle_loads(V, g=math.nan), "g", "finite"),
    "static_axle_loads g=None": (lambda: railss.static_axle_loads(V, g=None), "g", "real"),
    "static_axle_loads g=-1": (lambda: railss.static_axle_loads(V, g=-1.0), "g", "from 0"),
    "static_axle_loads vehicle": (lambda: railss.static_axle_loads(None), "vehicle", "Vehicle"),
    "parameter_value name": (lambda: railss.parameter_value(V, 0), "name", "name of a parameter"),
    "parameter_value vehicle": (lambda: railss.parameter_value(0, "m_c"), "vehicle", "Vehicle"),
    "acceleration_response f_hz": (
        lambda: railss.acceleration_response(f_hz=[1e308]),
        "f_hz",
        "to 1e+06 Hz",
    ),
    "acceleration_response f_hz huge": (
        lambda: railss.acceleration_response(f_hz=[1.0, HUGE]),
        "f_hz",
        "frequencies",
    ),
    "comfort index=0": (lambda: railss.comfort(index=0), "index", "or a list of them"),
    "comfort_profile index=0": (lambda: railss.comfort_profile(index=0), "index", "list"),
    "comfort gradient=1.0": (lambda: railss.comfort(gradient=1.0), "gradient", "list of them"),
    "comfort gradient=[1]": (lambda: railss.comfort(gradient=[1]), "gradient", "name of a"),
    "comfort controller_gradient=1": (
        lambda: railss.comfort(controller=K, controller_gradient=1),
        "controller_gradient",
        "mapping",
    ),
    "comfort at nested": (lambda: railss.comfort(at=[["front"]]), "point", "front, centre"),
    "comfort method array": (lambda: railss.comfort(method=np.array([])), "method", "one of"),
    "comfort suspension array": (
        lambda: railss.comfort(suspension=np.array([])),
        "suspension",
        "True or False",
    ),
    "comfort profile=2": (lambda: railss.comfort(profile=2), "profile", "True or False"),
    "comfort track huge": (lambda: railss.comfort(track=HUGE), "track_A", "from 1e-300 to 1"),
    "comfort x huge": (lambda: railss.comfort(x=HUGE), "x", "0 <= x <= L"),
    "comfort x ragged": (lambda: railss.comfort(x=[1.0, [2.0, 3.0]]), "x", "number of metres"),
    "comfort duration huge": (lambda: railss.comfort(duration=HUGE), "duration", "seconds"),
    "modal_analysis n_bending=nan": (
        lambda: railss.modal_analysis(n_bending=math.nan),
        "n_bending",
        "whole number",
    ),
    "modal_analysis n_bending=inf": (
        lambda: railss.modal_analysis(n_bending=math.inf),
        "n_bending",
        "whole number",
    ),
    "plant n_bending=nan": (lambda: railss.plant(n_bending=math.nan), "n_bending", "whole"),
    "comfort index 0-d array": (lambda: railss.comfort(index=np.array(250.0)), "index", "list"),
    "comfort gradient 0-d array": (
        lambda: railss.comfort(gradient=np.array(250.0)),
        "gradient",
        "list of them",
    ),
    "comfort gradient array": (lambda: railss.comfort(gradient=np.array([])), "gradient", "one"),
    "comfort controller_gradient array": (
        lambda: railss.comfort(controller=K, controller_gradient=np.array([])),
        "controller_gradient",
        "mapping",
    ),
    "comfort_profile n_points huge": (
        lambda: railss.comfort_profile(n_points=HUGE),
        "n_points",
        "3 to 1000000",
    ),
    "simulate duration huge": (lambda: railss.simulate(duration=HUGE), "duration", "finite"),
    "simulate sample_rate huge": (
        lambda: railss.simulate(duration=20.0, sample_rate=HUGE),
        "sample_rate",
        "finite",
    ),
    "design_plant full_state array": (
        lambda: railss.design_plant(full_state=np.array([])),
        "full_state",
        "True or False",
    ),
    "optimize bounds huge": (
        lambda: railss.optimize(params={"c_zc": (1e4, HUGE)}, speeds_kmh=[250.0], max_iter=2),
        "c_zc",
        "finite",
    ),
    "optimize region array": (
        lambda: railss.optimize(
            params={"c_zc": (1e4, 3e4)}, speeds_kmh=[250.0], region=np.array([])
        ),
        "region",
        "one of",
    ),
    "optimize objective array": (
        lambda: railss.optimize(
            params={"c_zc": (1e4, 3e4)}, speeds_kmh=[250.0], objective=np.array([])
        ),
        "objective",
        "one of",
    ),
    "tune region array": (
        lambda: railss.tune(
            railss.BandPassSkyhook(),
            speeds_kmh=[250.0],
            force_rms_target=2e3,
            region=np.array([]),
        ),
        "region",
        "one of",
    ),
    "sweep axes 0-d array": (lambda: railss.sweep(np.array(250.0)), "axes", "mapping"),
    "sweep at 0-d array": (lambda: railss.sweep(None, at=np.array(250.0)), "at", "point"),
    "sweep method array": (lambda: railss.sweep(None, method=np.array([])), "method", "one of"),
    "sweep n_profile huge": (lambda: railss.sweep(None, n_profile=HUGE), "n_profile", "1000000"),
    "modal_analysis n_bending huge": (
        lambda: railss.modal_analysis(n_bending=HUGE),
        "n_bending",
        "whole number",
    ),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_bad_argument_is_an_input_error_naming_it(case):
    call, name, rule = CASES[case]
    refused(call, name, rule)


def test_numpy_integer_bending_counts_are_whole_numbers():
    # np.int64(2) was refused as "not a whole number"; it is the paper's two bending modes
    got = railss.modal_analysis(n_bending=np.int64(2)).frequencies_hz
    assert np.array_equal(got, railss.modal_analysis().frequencies_hz)


def test_write_modal_file_checks_its_vehicle_grid_and_path(tmp_path):
    target = tmp_path / "beam.toml"
    refused(lambda: railss.write_modal_file(0, target), "vehicle", "Vehicle")
    refused(lambda: railss.write_modal_file(V, target, points=HUGE), "points", "4 to 100000")
    refused(lambda: railss.write_modal_file(V, None), "path", "must be a path")
    assert list(tmp_path.iterdir()) == []


def test_write_report_checks_dpi_and_speeds_before_any_work(tmp_path):
    out = tmp_path / "rep"
    for dpi in (0, -1, 1, 2.5, True, "", 1e308):
        refused(lambda d=dpi: railss.write_report(out, dpi=d, progress=False), "dpi", "30 to 600")
    refused(lambda: railss.write_report(out, speeds_kmh=None, progress=False), "speeds_kmh", "")
    refused(lambda: railss.write_report(None, progress=False), "--out", "must be a path")
    assert list(tmp_path.iterdir()) == []


def test_the_spectrum_refuses_a_speed_whose_axle_delays_need_too_many_panels(tmp_path):
    # at 0.001 km/h the delay panels asked for work arrays of 55 GiB (a MemoryError after 16 s);
    # the bound 300 (a_c + a_b) / 100 000 m/s is 0.233 km/h for Table 1 (_MAX_DELAY_PANELS)
    from railss.ride.spectrum import comfort_spectrum

    lowest = 2 * 150.0 * 2 * (V.a_c + V.a_b) / 100_000 * 3.6
    assert lowest == pytest.approx(0.2329, abs=1e-4)
    err = refused(lambda: comfort_spectrum(V, 0.001), "speed", "at least 0.233 km/h")
    assert err.value == pytest.approx(0.001)
    out = tmp_path / "rep"
    refused(lambda: railss.write_report(out, speeds_kmh=[0.001], progress=False), "speeds_kmh", "")
    assert list(tmp_path.iterdir()) == []  # nothing left of the report begun
    spec = comfort_spectrum(V, 0.25)  # just above: computed, finite
    assert np.all(np.isfinite(spec.variance))
    assert np.all(spec.variance > 0)


def test_acceleration_response_at_the_lowest_speed_has_a_valid_system_name():
    # python-control refused the name 'railss_flexible_0.001kmh' ('.' not allowed)
    frd = railss.acceleration_response(speed_kmh=0.001, f_hz=[1.0, 2.0])
    assert frd.name == "railss_flexible_0p001kmh"
    assert railss.acceleration_response(f_hz=[1.0]).name == "railss_flexible_250kmh"


def test_scheduled_controller_arguments_are_checked():
    # a number for the controllers, arrays for the rule and the side, ints beyond a float
    S = railss.ScheduledController
    refused(lambda: S((100.0, 200.0), 0), "controllers", "list of controllers")
    refused(lambda: S((100.0, 200.0), (K, K), rule=np.array([])), "rule", "nearest")
    refused(lambda: S((100.0, 200.0), (K, K), outside=np.array([])), "outside", "hold")
    refused(lambda: S((100.0, HUGE), (K, K)), "speeds_kmh", "finite numbers > 0")
    schedule = S((100.0, 200.0), (K, K))
    refused(lambda: schedule.at(HUGE), "speed_kmh", "finite")
    refused(lambda: schedule.index(HUGE), "speed_kmh", "finite")
    assert schedule.index(160.0) == 1  # nearest: 200 km/h (an accepted call, for contrast)


def test_controller_files_name_their_arguments(tmp_path):
    good = railss.write_controller(K, tmp_path / "k.json")
    refused(lambda: railss.write_controller(K, None), "path", "must be a path")
    # a write that fails is an InputError under the path (a bare FileNotFoundError before)
    refused(lambda: railss.write_controller(K, "/proc/x.json"), "path", "cannot be written")
    refused(lambda: railss.write_controller(K, tmp_path / "c.json", option=[]), "option", "str")
    refused(lambda: railss.read_controller(good, vehicle=0), "vehicle", "Vehicle")
    # a bytes path is a path (a TypeError once the file was written)
    got = railss.write_controller(K, bytes(tmp_path / "b.json"))
    assert got == tmp_path / "b.json"
    assert railss.read_controller(got).D.tolist() == railss.read_controller(good).D.tolist()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.json", "k.json"]
    refused(lambda: railss.read_modal_file(good, option=math.nan), "option", "str")


def test_a_feedback_too_stiff_for_the_gradient_is_an_error_not_nan():
    # skyhook(1e12) at the three points: rounding leaves a variance <= 0 in the exact-gradient
    # route, whose sqrt gave NaN (a RuntimeWarning) as the optimiser's objective

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError) as info:
            railss.optimize(
                params={"c_zc": (1e4, 3e4)}, speeds_kmh=[250.0], max_iter=2, progress=False,
                controller=skyhook(1e12), region="points",
            )  # fmt: skip
    assert info.value.name == "controller"
    assert "no variance at 250 km/h" in info.value.rule


def test_values_of_other_real_and_array_types_are_taken_as_the_plain_ones():
    # comfort took x as int or float only (sweep and optimize took Fraction), gradient names
    # as a list only (index took an array), the flags as bools only (0 and 1 worked before)
    from fractions import Fraction

    plain = railss.comfort(None, 200.0, models="rigid", x=[3.7], gradient=["c_zc"])
    other = railss.comfort(
        None, 200.0, models="rigid", x=[Fraction(37, 10)], gradient=np.array(["c_zc"])
    )
    assert other.rows[0].point == plain.rows[0].point == "x=3.7"
    assert other.rows[0].gradient == plain.rows[0].gradient
    assert len(railss.comfort(None, 200.0, suspension=1, profile=0).rows) == 3


def test_the_report_refuses_a_speed_below_the_spectrum_before_any_work(tmp_path):
    import time

    start = time.process_time()
    err = refused(
        lambda: railss.write_report(tmp_path / "rep", speeds_kmh=[250.0, 0.1], progress=False),
        "speeds_kmh",
        "at least 0.233 km/h",
    )
    assert err.value == 0.1
    assert time.process_time() - start < 1.0  # the modes, tables and curves not computed


@pytest.mark.parametrize(
    ("argv", "line"),
    [
        (["report", "--speed", "0.1", "--out", "rep"], "--speed = 0.1: must be at least 0.233"),
        (
            ["optimize", "--param", "c_zc:10000:60000", "--speed", "200", "--max-iter", "20000"],
            "--max-iter = 20000: must be an integer from 1 to 10000",
        ),
    ],
)
def test_the_command_line_names_its_option_for_the_new_rules(argv, line, capsys, tmp_path):
    # the library's names (speed, max_iter) came through before
    from railss.cli.main import main

    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(tmp_path)
        assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.startswith(f"railss: error: {line}")
    assert err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []
