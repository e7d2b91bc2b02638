"""The command line for a new user: silent traps refused or noted, provenance, getting results out.

Every expected value comes from the library by another route (the API call the
command wraps, Table 1's printed totals, numpy's eigenvalues of the written A),
never from the command's own output.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from railss import __version__
from railss.cli.main import main
from railss.cli.ranges import parse_range
from railss.errors import InputError
from railss.model.eom import physical_model
from railss.model.modal import modal_analysis
from railss.ride.comfort_index import comfort
from railss.studies.sweep import sweep
from railss.vehicle.params import Vehicle


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _refused(capsys, argv, *needles):
    code, out, err = run(capsys, *argv)
    assert (code, out) == (2, "")
    assert err.count("\n") == 1
    assert "Traceback" not in err
    for n in needles:
        assert n in err, err
    return err


# ------------------------------------------------------------------ silent traps
@pytest.mark.parametrize(
    "argv",
    [
        ["comfort", "--speed", "160", "--track", "poor", "--track", "good"],
        ["comfort", "--speed", "160", "--method", "integral", "--method", "covariance"],
        ["simulate", "--speed", "100", "--speed", "200"],
        ["sweep", "--param", "EI", "--values", "1e9", "--model", "rigid", "--model", "flexible"],
        ["modes", "--params", "a.toml", "--params", "b.toml"],
        ["bode", "--out", "a.png", "--out", "b.png"],
    ],
)
def test_a_repeated_single_valued_option_is_refused(capsys, argv):
    option = next(a for a in argv if argv.count(a) == 2 and a.startswith("--"))
    _refused(capsys, argv, option, "given twice")


def test_repeatable_options_still_repeat(capsys):
    code, out, _ = run(capsys, "comfort", "--speed", "100", "--speed", "200", "--model", "rigid",
                       "--set", "EI=1e9", "--set", "EI=2e9", "--json")  # fmt: skip
    assert code == 0
    assert [r["speed_kmh"] for r in json.loads(out)["results"]] == [100.0] * 3 + [200.0] * 3


@pytest.mark.parametrize(
    ("text", "ours", "theirs"),
    [  # START:STOP:COUNT against MATLAB's START:STEP:STOP, counted by hand
        ("50:5:300", "300 values from 50 down to 5", "51 values from 50 to 300 in steps of 5"),
        ("0:5:300", "300 values from 0 up to 5", "61 values from 0 to 300 in steps of 5"),
        ("10:1:20", "20 values from 10 down to 1", "11 values from 10 to 20 in steps of 1"),
    ],
)
def test_a_range_that_reads_both_ways_is_refused_with_both_readings(capsys, text, ours, theirs):
    err = _refused(capsys, ["sweep", "--param", "speed_kmh", "--range", text], "--range")
    assert ours in err
    assert theirs in err


@pytest.mark.parametrize("text", ["0.1:0.3:3", "1e9:1e10:5", "-0.1:0.1:3", "1:300:300", "1:2:10"])
def test_unambiguous_ranges_are_linspace(text):
    start, stop, count = (float(t) for t in text.split(":"))
    assert parse_range(text) == pytest.approx(tuple(np.linspace(start, stop, int(count))))


def test_step_form(capsys):
    assert parse_range("50:300", step="5") == tuple(float(v) for v in range(50, 301, 5))
    assert parse_range("0:1", step="0.25") == (0.0, 0.25, 0.5, 0.75, 1.0)
    assert parse_range("0:1", step="0.3") == pytest.approx((0.0, 0.3, 0.6, 0.9))  # STOP not hit
    for text, step, name in [("0:1", "0", "--step"), ("0:1", "-1", "--step"),
                             ("1:0", "0.5", "--range"), ("0:1:3", "0.5", "--range"),
                             ("0:1", "1e-12", "--step")]:  # fmt: skip
        with pytest.raises(InputError, match=name):
            parse_range(text, step=step)
    code, out, _ = run(capsys, "sweep", "--param", "speed_kmh", "--range", "50:300", "--step",
                       "50", "--model", "rigid", "--profile-points", "0", "--json")  # fmt: skip
    assert code == 0
    assert json.loads(out)["axes"][0]["values"] == [50.0, 100.0, 150.0, 200.0, 250.0, 300.0]
    _refused(capsys, ["sweep", "--param", "EI", "--values", "1e9", "--step", "1"], "--step")
    _refused(capsys, ["sweep", "--param", "EI", "--range", "1e9:2e9"], "--step")


def test_a_table1_total_and_a_lone_mass_are_noted_on_stderr(capsys):
    # Table 1 prints 4k_zc = 2.4 MN/m and 2k_xc = 340 kN/m; the symbols are per element
    code, out, err = run(capsys, "comfort", "--speed", "250", "--set", "k_zc=2.4e6",
                         "--set", "k_xc=340e3", "--set", "m_c=40000")  # fmt: skip
    assert code == 0
    notes = err.splitlines()
    assert len(notes) == 3
    assert all(n.startswith("railss: note: ") for n in notes)
    assert "4k_zc" in notes[0]
    assert "2k_xc" in notes[1]
    assert "m_c changed without J_c" in notes[2]
    assert "--scale-inertia" in notes[2]
    v = Vehicle(k_zc=2.4e6, k_xc=340e3, m_c=40000)
    assert out.splitlines()[1:] == comfort(v, 250.0).table().splitlines()  # stdout unchanged
    code, _, err = run(capsys, "comfort", "--speed", "250", "--set", "k_zc=6e5")
    assert (code, err) == (0, "")


def test_a_refused_command_prints_its_error_line_alone(capsys, tmp_path, monkeypatch):
    # the notes wait for the command's end: a later refusal (here an --out that is a file
    # where figures needs a directory) prints its one line, without the note before it
    monkeypatch.chdir(tmp_path)
    (tmp_path / "real.png").write_bytes(b"")
    code, out, err = run(capsys, "figures", "--out", "real.png", "--set", "m_c=1_000")
    assert (code, out) == (2, "")
    assert err.splitlines() == [err.strip()]
    assert err.startswith("railss: error: --out = ")
    code, _, err = run(capsys, "params", "--set", "m_c=40000", "--set", "c_zc=-1")
    assert code == 2
    assert len(err.splitlines()) == 1
    assert "note" not in err


def test_scale_inertia(capsys):
    code, out, err = run(capsys, "params", "--json", "--set", "m_c=40000", "--set", "m_b=1600",
                         "--scale-inertia")  # fmt: skip
    assert (code, err) == (0, "")
    p = json.loads(out)["parameters"]
    # the same radii of gyration as Table 1: J = J_1 m / m_1
    assert p["J_c"] == pytest.approx(1963840.0 * 40000 / 34000, rel=1e-15)
    assert p["J_b"] == pytest.approx(2048.0 * 1600 / 3200, rel=1e-15)
    code, out, _ = run(capsys, "params", "--json", "--set", "m_c=40000", "--set", "J_c=2e6",
                       "--scale-inertia")  # fmt: skip
    assert json.loads(out)["parameters"]["J_c"] == 2e6  # a given inertia is kept


# ------------------------------------------------------------------ provenance
def test_text_outputs_start_with_one_header_line(capsys, tmp_path):
    f = tmp_path / "v.toml"
    f.write_text("EI = 2e9\n")
    code, out, _ = run(capsys, "comfort", "--speed", "250", "--params", str(f), "--set",
                       "c_zc=2e4", "--track", "good", "--skyhook", "1e4")  # fmt: skip
    assert code == 0
    assert out.splitlines()[0] == (
        f"# railss comfort: vehicle {f} (EI=2e+09, c_zc=20000); track good; model flexible; "
        "method covariance; controller skyhook C=10000 N s/m"
    )
    _, out, _ = run(capsys, "modes", "--model", "rigid")
    assert out.splitlines()[0] == "# railss modes: vehicle Table 1; model rigid; method eigenvalues"
    assert out.splitlines()[1:] == modal_analysis(Vehicle(), "rigid").table().splitlines()
    _, out, _ = run(capsys, "sweep", "--param", "EI", "--values", "1e9", "--track-A", "2e-7")
    assert out.splitlines()[0] == (
        "# railss sweep: vehicle Table 1; track A=2e-07 rad m; models flexible+rigid; "
        "method covariance"
    )


def test_json_inputs(capsys):
    code, out, _ = run(capsys, "comfort", "--speed", "250", "--set", "EI=2e9", "--json",
                       "--track", "1e-6", "--method", "integral", "--bending", "3")  # fmt: skip
    assert code == 0
    assert json.loads(out)["inputs"] == {
        "vehicle": {"EI": 2e9, "n_bending": 3},
        "vehicle_file": None,
        "track": 1e-6,
        "models": ["flexible"],
        "method": "integral",
        "controller": None,
        "railss_version": __version__,
    }


def test_json_rows_carry_a_w_rms_and_critical(capsys):
    _, out, _ = run(capsys, "comfort", "--speed", "200", "300", "--model", "both", "--json")
    rows = json.loads(out)["results"]
    ref = comfort(Vehicle(), [200.0, 300.0], models="both")
    assert [r["a_w_rms"] for r in rows] == [r.a_w_rms for r in ref.rows]
    for k in range(0, len(rows), 3):  # the largest N_MV of each (model, speed), and only it
        group = rows[k : k + 3]
        worst = max(range(3), key=lambda i: group[i]["N_MV"])
        assert [r["critical"] for r in group] == [i == worst for i in range(3)]


def _without_inputs(text: str) -> dict:
    data = json.loads(text)
    assert set(data.pop("inputs")) >= {"vehicle", "track", "method", "controller"}
    return data


def test_architecture_outputs_change_only_by_inputs_and_row_keys(capsys):
    # railss comfort --speed 250 --json, railss sweep --param EI --range 1e9:1e10:5 --speed
    # 250 --json and railss modes --json keep their output: the "inputs" object and the
    # comfort rows' a_w_rms and critical are the only differences (the architecture work
    # compares these documents before and after)
    _, out, _ = run(capsys, "comfort", "--speed", "250", "--json")
    data = _without_inputs(out)
    keys = ("speed_kmh", "model", "point", "x_m", "N_MV")
    before = [{k: r[k] for k in keys} for r in comfort(Vehicle(), 250.0).to_dict()["results"]]
    assert [{k: r[k] for k in keys} for r in data["results"]] == before
    assert all(set(r) == {*keys, "a_w_rms", "critical"} for r in data["results"])
    _, out, _ = run(capsys, "sweep", "--param", "EI", "--range", "1e9:1e10:5", "--speed",
                    "250", "--json")  # fmt: skip
    ref = sweep([("EI", np.linspace(1e9, 1e10, 5))], Vehicle(), speeds_kmh=[250.0])
    assert _without_inputs(out) == json.loads(json.dumps(ref.to_dict()))
    _, out, _ = run(capsys, "modes", "--json")
    assert _without_inputs(out) == json.loads(json.dumps(modal_analysis(Vehicle()).to_dict()))


# ------------------------------------------------------------------ results out
def test_simulate_save_mat_holds_the_npz_arrays_and_csv_units(capsys, tmp_path):
    from scipy.io import loadmat

    base = ["simulate", "--speed", "200", "--duration", "30", "--sample-rate", "400", "--at",
            "front"]  # fmt: skip
    for suffix in ("mat", "npz", "csv"):
        assert run(capsys, *base, "--save", str(tmp_path / f"run.{suffix}"))[0] == 0
    mat, npz = loadmat(tmp_path / "run.mat"), np.load(tmp_path / "run.npz")
    columns = [str(c[0]) for c in mat["columns"].ravel()]
    assert columns == [k for k in npz.files if k not in ("points", "x_m", "speed_kmh",
                                                          "dt_s", "seed")]  # fmt: skip
    for name in columns:
        matlab = name.replace("[", "_").replace("]", "")
        assert np.array_equal(mat[matlab].ravel(), npz[name]), name
    for meta in ("x_m", "speed_kmh", "dt_s", "seed"):
        assert np.array_equal(mat[meta].ravel(), np.atleast_1d(npz[meta]))
    units = dict(zip(columns, (str(u[0]) for u in mat["units"].ravel()), strict=True))
    assert units["t"] == "s"
    assert units["eta[1]"] == "m"
    assert units["a_w[front]"] == "m/s^2"
    header = (tmp_path / "run.csv").read_text().splitlines()[0].split(",")
    assert header[:2] == ["t [s]", "eta[1] [m]"]
    assert "a_w[front] [m/s^2]" in header
    _refused(capsys, [*base, "--save", str(tmp_path / "run.xlsx")], "--save", ".mat")


def _eigs_from_modes(modes: list[dict]) -> np.ndarray:
    """λ = ω (-ζ ± i sqrt(1 - ζ²)) of each (underdamped) mode, upper half-plane."""
    w = np.array([2 * math.pi * m["frequency_hz"] for m in modes])
    z = np.array([m["damping_ratio"] for m in modes])
    assert np.all(z < 1)
    return w * (-z + 1j * np.sqrt(1 - z**2))


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_matrices_mat_file_has_the_eigenvalues_of_modes(capsys, tmp_path, model):
    from scipy.io import loadmat

    path = tmp_path / "m.mat"
    code, out, _ = run(capsys, "matrices", "--model", model, "--set", "EI=2e9", "--out", str(path))
    assert code == 0
    assert out.startswith("# railss matrices: vehicle Table 1 with EI=2e+09;")
    mat = loadmat(path)
    _, out, _ = run(capsys, "modes", "--model", model, "--set", "EI=2e9", "--json")
    expected = _eigs_from_modes(json.loads(out)["modes"])
    lam = np.linalg.eigvals(mat["A"])
    lam = lam[lam.imag > 0]
    key = np.argsort(np.abs(lam))
    np.testing.assert_allclose(lam[key], expected[np.argsort(np.abs(expected))], rtol=1e-9)
    # the second-order matrices are the physical assembly's, and A is their first-order form
    eom = physical_model(Vehicle(EI=2e9), model)
    for name, m in {"Mq": eom.M, "Cq": eom.C, "Kq": eom.K, "Rq": eom.R, "Pq": eom.P}.items():
        assert np.array_equal(mat[name], m), name
    n = eom.n_dof
    Minv = np.linalg.inv(mat["Mq"])
    first = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ mat["Kq"], -Minv @ mat["Cq"]]])
    np.testing.assert_allclose(mat["A"], first, rtol=1e-12, atol=1e-9)
    names = {k: [str(s[0]) for s in mat[k].ravel()] for k in ("state_names", "input_names")}
    assert names["state_names"][:n] == list(eom.coordinates)
    assert names["input_names"] == ["eta1", "eta2", "eta3", "eta4", "eta1_dot", "eta2_dot",
                                    "eta3_dot", "eta4_dot"]  # fmt: skip
    assert mat["C"].shape[0] == len(mat["output_names"].ravel()) == mat["D"].shape[0]


def test_matrices_npz_json_and_actuators(capsys, tmp_path):
    import control as ct

    from railss.active.plant import plant

    for suffix in ("npz", "json"):
        assert (
            run(capsys, "matrices", "--actuators", "--out", str(tmp_path / f"m.{suffix}"))[0] == 0
        )
    npz = np.load(tmp_path / "m.npz")
    doc = json.loads((tmp_path / "m.json").read_text())
    ref = plant(Vehicle())
    assert isinstance(ref, ct.StateSpace)
    for k in "ABCD":
        assert np.array_equal(npz[k], np.asarray(getattr(ref, k)))
        assert np.array_equal(np.array(doc[k]), np.asarray(getattr(ref, k)))
    assert list(npz["input_names"])[-2:] == ["F_sec1", "F_sec2"] == doc["input_names"][-2:]
    assert doc["Bfq"]
    assert np.array(doc["Bfq"]).shape == (10, 2)
    assert doc["inputs"]["vehicle"] == {}
    _refused(capsys, ["matrices", "--out", str(tmp_path / "m.txt")], "--out", ".mat")


def test_bode_csv(capsys, tmp_path):
    from railss.ride.frequency import acceleration_response

    path = tmp_path / "b.csv"
    code, out, _ = run(capsys, "bode", "--out", str(tmp_path / "b.png"), "--csv", str(path),
                       "--at", "front,rear", "--speed", "200")  # fmt: skip
    assert code == 0
    assert out.startswith("# railss bode: vehicle Table 1; model flexible")
    lines = path.read_text().splitlines()
    assert lines[0] == "model,point,f [Hz],magnitude [(m/s^2)/m],phase [deg]"
    r = acceleration_response(Vehicle(), 200.0, model="flexible", at=["front", "rear"])
    f = r.omega / (2 * np.pi)
    for j, point in enumerate(["front", "rear"]):
        rows = [ln.split(",") for ln in lines[1:] if ln.split(",")[1] == point]
        data = np.array([[float(c) for c in row[2:]] for row in rows])
        h = r.frdata[j, 0]
        np.testing.assert_allclose(data[:, 0], f, rtol=1e-11)
        np.testing.assert_allclose(data[:, 1], np.abs(h), rtol=1e-11)
        phase = np.radians(data[:, 2])
        np.testing.assert_allclose(np.exp(1j * phase), h / np.abs(h), atol=1e-9)  # same angle
        assert np.all(np.abs(np.diff(data[:, 2])) < 180)  # unwrapped: no ±360° jumps
        assert np.ptp(data[:, 2]) > 360  # the axles' delays: more than one turn


def test_sweep_plot_shows_the_maximum_along_the_carbody():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    res = sweep([("speed_kmh", [100.0, 200.0, 300.0])], Vehicle(), models="flexible")
    ax = res.plot()
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    top = lines["maximum along the carbody"]
    N_max = [r.N_max for r in res.select(model="flexible") if r.point == "front"]
    assert list(top.get_ydata()) == N_max
    assert ax.get_ylim()[1] >= max(N_max)
    plt.close(ax.figure)
