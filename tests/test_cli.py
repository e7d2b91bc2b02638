"""The command line: output contracts and the bad-input rule (stderr one line, exit 2)."""

import json
import subprocess
import sys

import pytest

from railss.cli.main import main
from railss.model.modal import modal_analysis
from railss.ride.comfort_index import comfort
from railss.vehicle.params import Vehicle

UNDAMPED = [f"--set={n}=0" for n in ("c_zc", "c_zb", "c_xc", "c_thc", "zeta_s")]


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_modes_json(capsys):
    code, out, err = run(capsys, "modes", "--json")
    assert code == 0
    assert err == ""
    modes = json.loads(out)["modes"]
    assert len(modes) == 10
    freqs = [m["frequency_hz"] for m in modes]
    assert freqs == sorted(freqs)
    assert {"frequency_hz", "damping_ratio", "label"} <= set(modes[0])
    ref = modal_analysis(Vehicle())
    assert freqs == pytest.approx(list(ref.frequencies_hz), rel=1e-12)


def test_modes_rigid_table_and_set(capsys):
    code, out, _ = run(capsys, "modes", "--model", "rigid", "--set", "EI=1e9")
    assert code == 0
    assert "carbody bounce" in out
    assert "first bending" not in out
    code, out, _ = run(capsys, "modes", "--json", "--set", "EI=1e9", "--set", "EI=2e9")
    ref = modal_analysis(Vehicle(EI=2e9))  # the later value wins
    assert [m["frequency_hz"] for m in json.loads(out)["modes"]] == pytest.approx(
        list(ref.frequencies_hz)
    )


def test_params(capsys, tmp_path):
    f = tmp_path / "v.toml"
    f.write_text("EI = 2e9\n")
    code, out, _ = run(capsys, "params", "--json", "--params", str(f), "--set", "zeta_c=0.2")
    data = json.loads(out)
    assert code == 0
    assert data["parameters"]["EI"] == 2e9
    assert data["derived"]["zeta_c"] == pytest.approx(0.2)
    assert data["derived"]["m_m2"] == pytest.approx(35221.8, abs=0.1)
    code, out, _ = run(capsys, "params")
    assert "k_zc" in out
    assert "Table 1" in out


def test_comfort_json_contract(capsys):
    code, out, _ = run(capsys, "comfort", "--speed", "250", "--model", "both", "--json")
    assert code == 0
    rows = json.loads(out)["results"]
    assert len(rows) == 6
    # the keys of the table: a_w_rms and the critical flag besides N_MV
    assert set(rows[0]) == {"speed_kmh", "model", "point", "x_m", "N_MV", "a_w_rms", "critical"}
    ref = comfort(speeds_kmh=250, models="both")
    for row, r in zip(rows, ref, strict=True):
        assert (row["model"], row["point"], row["x_m"]) == (r.model, r.point, r.x_m)
        assert row["N_MV"] == pytest.approx(r.N_MV, rel=1e-12)


def test_comfort_points_and_table(capsys):
    code, out, _ = run(capsys, "comfort", "--speed", "120", "--speed", "200",
                       "--at", "front,rear", "--x", "0", "--x", "26.4")  # fmt: skip
    assert code == 0
    assert "x=26.4" in out
    assert out.count("*") == 3  # two speeds, one model, plus the legend
    code, out, _ = run(capsys, "comfort", "--speed", "120", "--x", "5", "--json",
                       "--method", "integral", "--track", "good")  # fmt: skip
    row = json.loads(out)["results"][0]
    assert row["point"] == "x=5"
    assert row["N_MV"] == pytest.approx(
        comfort(speeds_kmh=120, x=[5.0], track="good").rows[0].N_MV, rel=1e-9
    )


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["comfort", "--speed", "0"], "--speed"),
        (["comfort", "--speed", "-5"], "--speed"),
        (["comfort", "--speed", "nan"], "--speed"),
        (["comfort", "--speed", "fast"], "--speed"),
        (["comfort", "--speed", "700"], "--speed"),
        (["comfort", "--speed", "250", "--x", "27"], "x = 27"),
        (["comfort", "--speed", "250", "--x", "abc"], "--x"),
        (["comfort", "--speed", "250", "--at", "middle"], "middle"),
        (["comfort", "--speed", "250", "--model", "elastic"], "elastic"),
        (["comfort", "--speed", "250", "--track", "bumpy"], "bumpy"),
        (["comfort", "--speed", "250", "--track-A", "0"], "--track-A"),
        (["comfort", "--speed", "250", "--track-A", "x"], "track"),
        (["comfort", "--speed", "250", "--set", "m_c=-1"], "m_c"),
        (["comfort", "--speed", "250", "--set", "foo=1"], "foo"),
        (["comfort", "--speed", "250", "--set", "EI"], "NAME=VALUE"),
        (["comfort", "--speed", "250", "--params", "/nonexistent.toml"], "nonexistent"),
        (["modes", "--set", "zeta_b=-0.2"], "zeta_b"),
        (["modes", "--set", "a_b=20"], "a_b"),
        (["comfort"], "--speed"),
        (["nosuchcommand"], "nosuchcommand"),
        (["comfort", "--speed", "250", "--at", ""], "--at"),
        (["comfort", "--speed", "250", "--at", ","], "--at"),
        (["comfort", "--speed", "250", "--track", "good", "--track-A", "1e-6"], "--track"),
        (["comfort", "--speed", "250", "--track-A", "poor"], "--track-A"),
        (["comfort", "--speed", "250", "--track", "-1e-6"], "track"),
        (["comfort", "--speed", "inf"], "--speed"),
        (["comfort", "--speed", "250", "--params", ""], "cannot read"),
        (["comfort", "--speed", "250", *UNDAMPED], "damped"),
        (["comfort", "--speed", "0.05", "--method", "integral"], "too low"),
    ],
)
def test_bad_input_one_line_exit_2(capsys, argv, fragment):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1
    assert fragment in err
    assert "Traceback" not in err


def test_speed_values_and_track_number(capsys):
    code, out, _ = run(capsys, "comfort", "--speed", "100", "200", "--speed", "250",
                       "--at", "centre", "--track", "4.032e-7", "--json")  # fmt: skip
    rows = json.loads(out)["results"]
    assert code == 0
    assert [r["speed_kmh"] for r in rows] == [100.0, 200.0, 250.0]
    ref = comfort(speeds_kmh=[100, 200, 250], at=["centre"], track="good")
    assert [r["N_MV"] for r in rows] == pytest.approx([r.N_MV for r in ref], rel=1e-12)
    assert (
        json.loads(run(capsys, "comfort", "--speed", "250", "--json")[1])["results"][0]["x_m"]
        == 3.7
    )


def test_broken_pipe_is_quiet():
    proc = subprocess.run(
        f"{sys.executable} -m railss.cli.main comfort --speed 100 150 200 250 --model both "
        "--x 0 --x 1 --x 2 --x 3 --json | head -c 1",
        shell=True,
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.stdout == "{"
    assert proc.stderr == ""


def test_bad_param_file(capsys, tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("k_zz = 3\n")
    code, out, err = run(capsys, "comfort", "--speed", "250", "--params", str(f))
    assert (code, out) == (2, "")
    assert "bad.toml" in err
    assert "k_zz" in err


def test_console_script_process():
    proc = subprocess.run(
        [sys.executable, "-m", "railss.cli.main", "comfort", "--speed", "0"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert len(proc.stderr.splitlines()) == 1


def test_cli_start_up_imports_nothing_heavy():
    # matplotlib, python-control, Dask, tqdm and scipy.signal are imported where they are
    # used, so that `railss comfort` starts fast (issue 3: the whole process in <= 2 s)
    code = (
        "import sys, railss.cli.main as m; m.build_parser(); "
        "print(','.join(k for k in ('matplotlib', 'control', 'dask', 'distributed', 'tqdm', "
        "'pandas', 'scipy.signal') if k in sys.modules))"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert proc.stdout.strip() == ""


def test_cli_comfort_run_imports_no_scipy():
    # the whole `railss comfort --speed 250` (issue 12: under 0.5 s as a process): the passive
    # route needs numpy alone; scipy (about 0.3 s to import) comes only with a fallback or integral
    code = (
        "import contextlib, io, sys, railss.cli.main as m\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    assert m.main(['comfort', '--speed', '250']) == 0\n"
        "print(','.join(k for k in ('scipy', 'matplotlib', 'control', 'dask', 'tqdm', 'pandas')"
        " if k in sys.modules))"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert proc.stdout.strip() == ""


def test_comfort_index_columns(capsys):
    code, out, err = run(capsys, "comfort", "--speed", "90", "250", "--model", "both",
                         "--index", "nmv,sperling,iso2631-1,iso2631-4", "--duration", "600",
                         "--json")  # fmt: skip
    assert code == 0, err
    rows = json.loads(out)["results"]
    base = ["speed_kmh", "model", "point", "x_m", "N_MV"]
    cols = [*base, "Wz", "a_w_iso2631_1", "a_w_iso2631_4", "VDV", "a_w_rms", "critical"]
    assert [list(r) for r in rows] == [cols] * 12
    ref = comfort(speeds_kmh=[90, 250], models="both", index="sperling,iso2631-1,iso2631-4",
                  duration=600.0)  # fmt: skip
    for row, r in zip(rows, ref, strict=True):
        assert row["N_MV"] == pytest.approx(r.N_MV, rel=1e-12)
        for name, col in (("sperling", "Wz"), ("iso2631-1", "a_w_iso2631_1"),
                          ("iso2631-4", "a_w_iso2631_4"), ("vdv", "VDV")):  # fmt: skip
            assert row[col] == pytest.approx(r.indices[name], rel=1e-12)
    code, out, _ = run(capsys, "comfort", "--speed", "90", "--index", "sperling")
    assert code == 0
    header = out.splitlines()[1].split()  # after the provenance line
    assert header[-2:] == ["N_MV", "Wz"]
    centre = next(line for line in out.splitlines() if "centre" in line)
    rear = next(line for line in out.splitlines() if "rear" in line)
    # at 90 km/h the critical point is the centre by N_MV and the rear by Wz
    assert centre.split()[-2:] == [
        f"{ref.rows[1].N_MV:.4f}*",
        f"{ref.rows[1].indices['sperling']:.4f}",
    ]
    assert rear.split()[-2:] == [
        f"{ref.rows[2].N_MV:.4f}",
        f"{ref.rows[2].indices['sperling']:.4f}*",
    ]


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["--index", "wz"], "--index"),
        (["--index", ""], "--index"),
        (["--index", "nmv,"], "--index"),
        (["--index", "vdv"], "--duration"),
        (["--duration", "0"], "--duration"),
        (["--duration", "-60"], "--duration"),
        (["--duration", "abc"], "--duration"),
        (["--duration", "inf"], "--duration"),
    ],
)
def test_comfort_bad_index_or_duration(capsys, argv, fragment):
    code, out, err = run(capsys, "comfort", "--speed", "250", *argv)
    assert (code, out, err.count("\n")) == (2, "", 1)
    assert err.startswith(f"railss: error: {fragment} = ")


# ------------------------------------------------ active suspension: --skyhook, --controller
ACTUATOR_KEYS = {"speed_kmh", "model", "name", "force_rms_N", "stroke_rms_m"}


def test_comfort_skyhook_json(capsys):
    from railss.active.controllers import skyhook

    argv = ["comfort", "--speed", "200", "250", "--model", "both", "--json"]
    code, out, err = run(capsys, *argv, "--skyhook", "5e4")
    assert (code, err) == (0, "")
    data = json.loads(out)
    assert set(data) == {"inputs", "results", "actuators"}
    assert data["inputs"]["controller"] == {"skyhook": 5e4}
    _, passive, _ = run(capsys, *argv)
    rows, ref = data["results"], json.loads(passive)["results"]
    assert [set(r) for r in rows] == [set(r) for r in ref]  # the rows keep their shape
    # the library's closed-loop values, computed directly
    lib = comfort(speeds_kmh=[200, 250], models="both", controller=skyhook(5e4))
    assert [r["N_MV"] for r in rows] == [r.N_MV for r in lib.rows]
    acts = data["actuators"]
    assert len(acts) == 2 * 2 * 2  # speeds x models x actuators
    assert all(set(a) == ACTUATOR_KEYS for a in acts)
    assert [(a["model"], a["speed_kmh"], a["name"]) for a in acts] == [
        (m, v, n)
        for m in ("flexible", "rigid")
        for v in (200.0, 250.0)
        for n in ("F_sec1", "F_sec2")
    ]
    assert [a["force_rms_N"] for a in acts] == [a.force_rms_N for a in lib.actuators]
    assert all(a["force_rms_N"] > 0 and a["stroke_rms_m"] > 0 for a in acts)


def test_comfort_skyhook_zero_is_the_passive_vehicle(capsys):
    argv = ["comfort", "--speed", "100", "250", "--model", "both", "--json"]
    _, out, _ = run(capsys, *argv, "--skyhook", "0")
    _, passive, _ = run(capsys, *argv)
    got, ref = json.loads(out), json.loads(passive)
    for a, b in zip(got["results"], ref["results"], strict=True):
        assert a["N_MV"] == pytest.approx(b["N_MV"], rel=1e-12)
    assert all(a["force_rms_N"] == 0 for a in got["actuators"])


def test_comfort_controller_file_equals_skyhook(capsys, tmp_path):
    f = tmp_path / "k.json"
    f.write_text(
        json.dumps(
            {
                "A": [],
                "B": [],
                "C": [],
                "D": [[-3e4, 0], [0, -3e4]],
                "inputs": ["v_pivot1", "v_pivot2"],
                "outputs": ["F_sec1", "F_sec2"],
            }
        )
    )
    _, from_file, _ = run(capsys, "comfort", "--speed", "250", "--json", "--controller", str(f))
    _, sky, _ = run(capsys, "comfort", "--speed", "250", "--json", "--skyhook", "3e4")
    from_file, sky = json.loads(from_file), json.loads(sky)
    assert from_file.pop("inputs")["controller"] == {"file": str(f)}
    assert sky.pop("inputs")["controller"] == {"skyhook": 3e4}
    assert from_file == sky


def test_comfort_controller_with_a_carbody_actuator(capsys, tmp_path):
    f = tmp_path / "k.json"
    f.write_text(
        json.dumps(
            {
                "A": [[-20.0]],
                "B": [[20.0]],
                "C": [[-5e4]],
                "D": [[0.0]],
                "inputs": ["v_centre"],
                "outputs": ["F_x13p2"],
            }
        )
    )
    code, out, _ = run(capsys, "comfort", "--speed", "250", "--controller", str(f))
    assert code == 0
    assert "F_x13p2" in out  # the text table shows the actuators too
    _, out, _ = run(capsys, "comfort", "--speed", "250", "--json", "--controller", str(f))
    (act,) = json.loads(out)["actuators"]
    assert act["name"] == "F_x13p2"
    assert act["stroke_rms_m"] is None  # no secondary deflection for a carbody actuator
    assert act["force_rms_N"] > 0


@pytest.mark.parametrize(
    ("extra", "fragment"),
    [
        (["--skyhook", "-1"], "--skyhook = '-1': must be a finite number C >= 0"),
        (["--skyhook", "abc"], "--skyhook = 'abc'"),
        (["--skyhook", "nan"], "--skyhook = 'nan'"),
        (["--skyhook", "inf"], "--skyhook = 'inf'"),
        (["--skyhook", "1e4", "--controller", "k.json"], "not allowed with argument"),
        (["--controller", "missing.json"], "--controller = 'missing.json': cannot read"),
        (["--controller", "BAD"], "--controller = "),
        (["--controller", "UNSTABLE"], "--controller = "),
    ],
)
def test_comfort_active_bad_input_exit_2(capsys, tmp_path, extra, fragment):
    bad = tmp_path / "bad.json"
    bad.write_text('{"A": [], "B": [], "C": [], "D": [[1.0]], "inputs": ["v_pivot1"]}')
    unstable = tmp_path / "unstable.json"  # positive velocity feedback: negative damping
    unstable.write_text(
        '{"A": [], "B": [], "C": [], "D": [[1e7]], "inputs": ["v_pivot1"], "outputs": ["F_sec1"]}'
    )
    extra = [{"BAD": str(bad), "UNSTABLE": str(unstable)}.get(e, e) for e in extra]
    code, out, err = run(capsys, "comfort", "--speed", "250", *extra)
    assert code == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1
    assert fragment in err
    if "BAD" in extra or str(bad) in extra:
        assert "key 'outputs' is missing" in err
    if str(unstable) in extra:
        assert "closed-loop pole" in err


def test_sweep_skyhook_csv_figure_and_json(capsys, tmp_path):
    import csv

    from railss.active.controllers import skyhook

    out, fig = tmp_path / "sky.csv", tmp_path / "sky.png"
    argv = ["sweep", "--param", "skyhook", "--values", "0,5e4", "--speed", "250"]
    code, _, err = run(capsys, *argv, "--model", "flexible", "--csv", str(out), "--plot", str(fig))
    assert (code, err) == (0, "")
    assert fig.stat().st_size > 0
    with out.open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2 * 3  # two gains x three points
    assert {"skyhook", "N_MV", "N_max", "F_sec1_rms_N", "F_sec2_rms_N"} <= set(rows[0])
    ref = comfort(speeds_kmh=250, controller=skyhook(5e4))
    last = rows[-1]
    assert float(last["skyhook"]) == 5e4
    assert float(last["N_MV"]) == pytest.approx(ref.rows[-1].N_MV, rel=1e-10)
    assert float(last["F_sec2_rms_N"]) == pytest.approx(ref.actuators[1].force_rms_N, rel=1e-12)
    assert float(rows[0]["F_sec1_rms_N"]) == 0.0  # C = 0: no force
    code, text, _ = run(capsys, *argv, "--model", "flexible", "--json")
    data = json.loads(text)
    assert [(a["case"], a["name"]) for a in data["actuators"]] == [
        (0, "F_sec1"),
        (0, "F_sec2"),
        (1, "F_sec1"),
        (1, "F_sec2"),
    ]


def test_sweep_skyhook_bad_gain_exit_2(capsys):
    code, out, err = run(capsys, "sweep", "--param", "skyhook", "--values", "0,-5")
    assert (code, out) == (2, "")
    assert "skyhook = -5.0: must be a gain C >= 0" in err
    assert len(err.strip().splitlines()) == 1


def test_sweep_plot_of_another_axis_and_a_bad_suffix(capsys, tmp_path):
    fig = tmp_path / "ei.svg"
    argv = ["sweep", "--param", "EI", "--values", "2e9,3.2e9", "--model", "flexible"]
    code, _, err = run(capsys, *argv, "--plot", str(fig))
    assert (code, err) == (0, "")
    assert fig.read_text().lstrip().startswith("<?xml")
    code, out, err = run(capsys, *argv, "--plot", str(tmp_path / "ei.txt"))
    assert (code, out) == (2, "")
    assert "--plot" in err
    assert not (tmp_path / "ei.txt").exists()
