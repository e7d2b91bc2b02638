"""Hostile inputs: files, vehicles and command lines that must end in one clean error.

The contract (docs/cli.rst, "Exit status and errors"): a bad input exits with
status 2, prints exactly one line on stderr naming the option or parameter at
fault, nothing on stdout, no traceback and no warning, and leaves no file
behind.  Each case below is an example of issue 10 that once failed it (an
endless read, a blocked FIFO, "internal error", a LinAlgError, ``Infinity`` in
JSON, a 0 Hz mode with ζ = -inf, the wrong option blamed).

The command line runs as a separate process, as a user runs it, with warnings
turned into errors so that a numpy RuntimeWarning cannot pass unseen.
"""

import json
import os
import subprocess
import sys
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

import railss
from railss.errors import InputError
from railss.track.spectra import as_speeds, check_speed

# the railss under test, also for the child process (whatever the working directory)
_SOURCE = str(Path(railss.__file__).resolve().parent.parent)


def _railss(*argv, cwd):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, (_SOURCE, env.get("PYTHONPATH"))))
    env.pop("RAILSS_DEBUG", None)
    return subprocess.run(
        [sys.executable, "-W", "error", "-m", "railss.cli.main", *map(str, argv)],
        capture_output=True,
        text=True,
        timeout=120,  # a FIFO or /dev/zero once blocked or read forever
        cwd=cwd,
        env=env,
        check=False,
    )


def _assert_input_error(proc, *fragments):
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    lines = proc.stderr.splitlines()
    assert len(lines) == 1, proc.stderr
    assert proc.stderr == lines[0] + "\n"
    for fragment in fragments:
        assert fragment in lines[0]
    assert "Traceback" not in proc.stderr
    assert "Warning" not in proc.stderr
    assert "internal error" not in proc.stderr


@pytest.fixture
def workdir(tmp_path):
    """A working directory for the process, checked to be left as it was."""
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    yield cwd
    assert list(cwd.iterdir()) == []


# ------------------------------------------------------------- input files
def _special(kind, tmp_path):
    if kind == "device":
        if not os.path.exists("/dev/zero"):
            pytest.skip("no /dev/zero here")
        return "/dev/zero"  # read whole, it once took 24 GB before the kernel stopped it
    path = tmp_path / kind
    if kind == "fifo":
        os.mkfifo(path)  # with no writer, open() for reading once blocked forever
    elif kind == "directory":
        path.mkdir()
    elif kind == "binary":
        path.write_bytes(bytes(range(256)))
    elif kind == "long name":
        path = tmp_path / ("x" * 300 + ".toml")  # ENAMETOOLONG once came out raw
    return path


@pytest.mark.parametrize(
    ("kind", "fragment"),
    [
        ("device", "device"),
        ("fifo", "FIFO"),
        ("directory", "directory"),
        ("binary", "not UTF-8"),
        ("long name", "File name too long"),
    ],
)
def test_params_file_that_is_not_a_text_file(tmp_path, workdir, kind, fragment):
    path = _special(kind, tmp_path)
    proc = _railss("params", "--params", path, cwd=workdir)
    _assert_input_error(proc, "--params", fragment)


def test_params_file_with_a_bom_is_read(tmp_path, workdir):
    # UTF-8 with a byte-order mark (as some editors save it) was "Invalid statement"
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbfEI = 2.5e9\nzeta_b = 0.1\n")
    proc = _railss("params", "--json", "--params", path, cwd=workdir)
    assert (proc.returncode, proc.stderr) == (0, "")
    data = json.loads(proc.stdout)
    assert data["parameters"]["EI"] == 2.5e9
    assert data["derived"]["zeta_b"] == pytest.approx(0.1, rel=1e-12)


def test_params_file_entries_name_the_file_and_the_key(tmp_path, workdir):
    path = tmp_path / "heavy.toml"
    path.write_text("m_c = 1e308\n")
    proc = _railss("modes", "--params", path, cwd=workdir)
    _assert_input_error(proc, "--params", "heavy.toml", "m_c = 1e+308")


# --------------------------------------------------- non-physical vehicles
@pytest.mark.parametrize(
    ("argv", "name"),
    [
        (["params", "--set", "m_c=5e-324"], "m_c"),  # was ZeroDivisionError, "internal error"
        (["modes", "--set", "m_c=1e308"], "m_c"),  # was a LinAlgError
        (["modes", "--set", "k_zc=5e-324"], "k_zc"),  # printed f = -0.000 Hz, zeta = -inf
        (["params", "--json", "--set", "m_c=1e308"], "m_c"),  # printed Infinity
        (["modes", "--set", "zeta_c=1e6"], "zeta_c"),  # the knob, not the damper it sets
        (["params", "--set", "EI=1e300"], "EI"),
    ],
)
def test_extreme_vehicles_are_input_errors(workdir, argv, name):
    proc = _railss(*argv, cwd=workdir)
    _assert_input_error(proc, f"{name} = ")


# ----------------------------------------------------------- CLI conventions
def test_version(workdir):
    proc = _railss("--version", cwd=workdir)
    assert (proc.returncode, proc.stdout, proc.stderr) == (0, f"railss {railss.__version__}\n", "")


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["comfort", "--bogus"], "unrecognized arguments: --bogus"),  # not "--speed"
        (["comfort", "--speed", "250", "--bogus"], "unrecognized arguments: --bogus"),
        (["comfort"], "required: --speed"),
        (["comfort", "--speed"], "--speed"),
        (["nosuchcommand"], "nosuchcommand"),
        ([], "COMMAND"),
    ],
)
def test_usage_errors(workdir, argv, fragment):
    proc = _railss(*argv, cwd=workdir)
    _assert_input_error(proc, fragment)
    assert proc.stderr.startswith("railss: error: ")
    assert proc.stderr.count("railss") == 1  # "railss: error: railss comfort: ..." before
    assert "usage:" not in proc.stderr


# ------------------------------------------------------------------ the API
@pytest.mark.parametrize(
    "speed",
    [
        np.float32(250),
        np.float64(250),
        np.int64(250),
        np.array(250.0),
        np.array(250),
        Decimal("250"),
        Fraction(500, 2),
        250,
        250.0,
    ],
    ids=repr,
)
def test_a_numpy_scalar_is_a_scalar(speed):
    # railss.comfort(None, np.float32(250)) raised "not iterable"; a numpy scalar,
    # a 0-d array, a Decimal or a Fraction is one speed
    assert check_speed(speed) == 250.0
    assert as_speeds(speed) == [250.0]
    assert type(as_speeds(speed)[0]) is float
    # and comfort() takes it as the one speed 250 km/h (same rows as a float)
    import railss

    rows = railss.comfort(None, speed).rows
    assert [r.speed_kmh for r in rows] == [250.0] * 3
    assert [r.N_MV for r in rows] == [r.N_MV for r in railss.comfort(None, 250.0).rows]


def test_as_speeds_takes_iterables_and_refuses_the_rest():
    speeds = np.array([100.0, 200.0])
    assert as_speeds(speeds) == [100.0, 200.0]
    np.testing.assert_array_equal(speeds, [100.0, 200.0])  # not mutated
    assert as_speeds([np.float32(100), Decimal(200), 250]) == [100.0, 200.0, 250.0]
    assert as_speeds(v for v in (100, 200)) == [100.0, 200.0]
    for bad, name, fragment in (
        ([], "speeds_kmh", "at least one"),
        (None, "speeds_kmh", "list of them"),
        ("250", "speed", "number of km/h"),  # a text is not three speeds
        (np.array([[250.0]]), "speed", "number of km/h"),
        (np.float32(700), "speed", "0 < speed <= 600"),
        (Decimal("NaN"), "speed", "0 < speed <= 600"),
        ([100, True], "speed", "number of km/h"),
    ):
        with pytest.raises(InputError) as exc:
            as_speeds(bad)
        assert exc.value.name == name
        assert fragment in str(exc.value)


def test_a_list_of_plain_numbers_gives_check_speed_s_values_and_errors():
    # lists and tuples of floats and ints are checked as one array: the same floats as one
    # check_speed call per speed, and the same first error (its name, value and rule)
    rng = np.random.default_rng(7)
    speeds = [*rng.uniform(0.001, 600, 500).tolist(), 0.001, 600, 1, 250, 3]
    ref = [check_speed(v) for v in speeds]
    for given in (speeds, tuple(speeds), [np.float64(v) for v in speeds]):
        got = as_speeds(given)
        assert got == ref
        assert all(type(v) is float for v in got)
    for bad in (float("nan"), float("inf"), 0.0, -1.0, 600.5, 1e-4, 10**400, True, "3", None):
        given = [250.0, 120, bad, 700.0]
        with pytest.raises(InputError) as fast:
            as_speeds(given)
        with pytest.raises(InputError) as slow:
            [check_speed(v) for v in given]
        assert (fast.value.name, str(fast.value)) == (slow.value.name, str(slow.value))


# ----------------------------------------------- numeric options of issue 10
@pytest.mark.parametrize(
    ("argv", "fragments"),
    [
        # a grid with a knob and its damper gave the knob's value in a row claiming the damper's
        (
            ["sweep", "--param", "zeta_c", "--values", "0.2", "--param", "c_zc", "--values",
             "1000", "--at", "front", "--model", "flexible", "--json"],
            ("--param", "c_zc", "zeta_c"),
        ),
        (["sweep", "--param", "EI", "--values", "3e9", "--scheduler", "nonsense"],
         ("--scheduler", "nonsense")),
        (["sweep", "--param", "EI", "--values", "3e9", "--workers", "100000"], ("--workers",)),
        (["comfort", "--speed", "250", "--track-A", "1e308"], ("--track-A", "1e308")),
        (["sweep", "--param", "EI", "--range", "1e308:-1e308:3"], ("--range",)),
        (["comfort", "--speed", "5e-324"], ("--speed", "5e-324")),
        (["comfort", "--speed", "1e-5", "--method", "integral"], ("--speed",)),
        (["comfort", "--speed", "0", "-1e308"], ("--speed",)),
    ],
    ids=["knob-and-damper", "scheduler", "workers", "track-A", "range", "tiny-speed",
         "integral-crawl", "negative"],
)  # fmt: skip
def test_numeric_options_are_input_errors(argv, fragments, workdir):
    _assert_input_error(_railss(*argv, cwd=workdir), *fragments)


# ------------------------------------------------ controller, track and index inputs (round 3)
def _controller_text(d_entry: str) -> str:
    # a static gain, v_pivot1 -> F_sec1, with the given JSON text as its only entry
    return (
        '{"A": [], "B": [], "C": [], "D": [[' + d_entry + "]], "
        '"inputs": ["v_pivot1"], "outputs": ["F_sec1"]}'
    )


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        (_controller_text("9" * 400), "finite"),  # once OverflowError, exit 1
        (_controller_text("9" * 5000), "finite"),  # once the int-string limit, exit 1
        (_controller_text("1e400"), "finite"),
        ('{"A": ' + "[" * 100000 + "]" * 100000 + "}", "too deeply"),  # once RecursionError
    ],
    ids=["int400", "int5000", "exp400", "nested"],
)
@pytest.mark.parametrize("command", ["comfort", "simulate"])
def test_controller_file_numbers_and_nesting(tmp_path, workdir, text, fragment, command):
    path = tmp_path / "k.json"
    path.write_text(text)
    proc = _railss(command, "--speed", "100", "--controller", path, cwd=workdir)
    _assert_input_error(proc, "--controller", fragment)


def test_vdv_duration_is_bounded_so_the_result_is_finite(workdir):
    # (3T)^(1/4) overflowed at T = 1e308 and "VDV": Infinity was written as JSON
    proc = _railss("comfort", "--speed", "100", "--index", "vdv", "--duration", "1e308",
                   "--json", cwd=workdir)  # fmt: skip
    _assert_input_error(proc, "--duration", "1e+09")
    ok = _railss("comfort", "--speed", "100", "--index", "vdv", "--duration", "1e9", "--json",
                 cwd=workdir)  # fmt: skip
    assert ok.returncode == 0, ok.stderr
    json.loads(ok.stdout, parse_constant=lambda c: pytest.fail(f"non-standard JSON {c}"))


def test_json_output_is_strict():
    from railss.io.output import json_text

    assert json.loads(json_text({"a": 1.5})) == {"a": 1.5}
    for bad in (float("inf"), float("nan")):
        with pytest.raises(ValueError, match="not JSON compliant"):
            json_text({"VDV": bad})


@pytest.mark.parametrize("value", ["0.001", "0"])
def test_constant_track_record_is_refused_naming_the_file(tmp_path, workdir, value):
    # once "Omega = 0: the fit needs at least 6 positive bins" and a RuntimeWarning
    path = tmp_path / "flat.csv"
    path.write_text("x,eta\n" + "".join(f"{i * 0.25},{value}\n" for i in range(20000)))
    for argv, name in (
        (("track", path), "FILE"),
        (("comfort", "--speed", "100", "--track-file", path), "--track-file"),
    ):
        proc = _railss(*argv, cwd=workdir)
        _assert_input_error(proc, name, str(path), "no usable spectrum")


def test_railss_track_blames_its_argument(tmp_path, workdir):
    # a record too short for a spectrum once blamed --track-file under `railss track FILE`
    path = tmp_path / "short.csv"
    rng = np.random.default_rng(1)
    path.write_text(
        "x,eta\n"
        + "".join(f"{i * 0.25},{e}\n" for i, e in enumerate(1e-3 * rng.standard_normal(120)))
    )
    proc = _railss("track", path, cwd=workdir)
    _assert_input_error(proc, "FILE")
    assert "--track-file" not in proc.stderr
