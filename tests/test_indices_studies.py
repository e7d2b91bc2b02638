"""The comfort indices in the studies, the band breakdown and the figure: sweep(index=),
railss sweep --index/--duration, band_breakdown(index=), plot_indices."""

from __future__ import annotations

import csv
import io
import json
import math

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from railss.cli.main import main
from railss.errors import InputError
from railss.ride.bands import band_breakdown
from railss.ride.comfort_index import comfort
from railss.standards.indices import INDICES
from railss.studies.sweep import sweep
from railss.vehicle.params import Vehicle

ALL = ("nmv", "sperling", "iso2631-1", "iso2631-4")
EXTRA_COLUMNS = ["Wz", "a_w_iso2631_1", "a_w_iso2631_4", "VDV"]
T = 600.0


@pytest.fixture(scope="module")
def study():
    # EI swept over two values (Table 1's 3.2e9 and a softer carbody), two speeds: at 90 km/h
    # the flexible Table 1 carbody is critical at the centre by N_MV but at the rear by Wz
    # (found with comfort(), checked in test_critical_by_index_differs_and_equals_comfort)
    return sweep({"EI": [2.5e9, 3.2e9]}, speeds_kmh=[90, 250], index=ALL, duration=T, n_profile=0)


def test_sweep_columns_equal_comfort_at_the_same_case(study):
    assert study.indices == (*ALL, "vdv")
    cols = study.columns
    assert cols[cols.index("a_w_rms") + 1 : cols.index("model_error")] == tuple(EXTRA_COLUMNS)
    crit = cols[cols.index("critical") + 1 : cols.index("x_max")]
    assert crit == tuple(f"critical_{c}" for c in EXTRA_COLUMNS)
    for EI in (2.5e9, 3.2e9):
        for v in (90.0, 250.0):
            # an independent call of the comfort API at this case's vehicle and speed
            ref = comfort(Vehicle().replace(EI=EI), v, models="both", index=ALL, duration=T)
            for r in study.select(where={"EI": EI, "speed": v}):
                (c,) = ref.select(model=r.model, point=r.point)
                assert pytest.approx(c.N_MV, rel=1e-12) == r.N_MV
                for name in (*ALL[1:], "vdv"):
                    assert r.value(name) == pytest.approx(c.value(name), rel=1e-12)


def test_sweep_wz_against_the_direct_integral():
    # the direct frequency integral of eq. (29) through B_z, a route independent of the
    # residue-form covariance, to 1e-8
    res = sweep(speeds_kmh=120, models="flexible", index="sperling", n_profile=0)
    ref = comfort(speeds_kmh=120, index="sperling", method="integral")
    for r in res.rows:
        (c,) = ref.select(point=r.point)
        assert r.value("sperling") == pytest.approx(c.value("sperling"), rel=1e-8)


def test_critical_by_index_differs_and_equals_comfort(study):
    ref = comfort(speeds_kmh=90, models="both", index=ALL, duration=T)
    by = {n: {r.model: r.point for r in ref.critical(n)} for n in ALL}
    # the case that makes the study worth having: N_MV and Wz disagree (flexible, 90 km/h)
    assert by["nmv"]["flexible"] != by["sperling"]["flexible"]
    case = [d for d in study.critical() if d["EI"] == 3.2e9 and d["speed_kmh"] == 90]
    assert {d["model"]: d["point"] for d in case} == by["nmv"]
    for name in ALL[1:]:
        rows = [d for d in study.critical(name) if d["EI"] == 3.2e9 and d["speed_kmh"] == 90]
        assert {d["model"]: d["point"] for d in rows} == by[name]
        col = INDICES[name].column
        assert all(col in d for d in rows)
    # exactly one critical point per case x model by each index
    for name in (*ALL, "vdv"):
        assert len(study.critical(name)) == len(study.cases) * len(study.models)
    # the table marks each index's column: the flexible 90 km/h Table 1 case
    lines = [ln for ln in study.table().splitlines() if ln.startswith("    2 ")]
    centre = next(ln for ln in lines if "flexible  centre" in ln)
    rear = next(ln for ln in lines if "flexible  rear" in ln)
    assert centre.split()[9].endswith("*")  # N_max column carries the N_MV mark
    assert rear.split()[10].endswith("*")  # Wz


def test_values_and_critical_check_their_index(study):
    _v, wz = study.values("flexible", "rear", along="speed", quantity="Wz", where={"EI": 3.2e9})
    ref = comfort(speeds_kmh=[90, 250], index="sperling")
    assert np.allclose(wz, ref.values("flexible", "rear", "sperling")[1], rtol=1e-12)
    plain = sweep(speeds_kmh=250, n_profile=0)
    with pytest.raises(InputError, match="index"):
        plain.critical("sperling")
    with pytest.raises(InputError, match="quantity"):
        plain.values("flexible", "rear", quantity="Wz")
    with pytest.raises(InputError, match="duration"):
        sweep(speeds_kmh=250, index="vdv")


def test_failed_cases_have_nan_indices():
    res = sweep({"a_b": [1.28, 9.6]}, speeds_kmh=250, index="sperling", n_profile=0)
    bad = [r for r in res.rows if r.case == 1]
    assert bad
    assert all(r.error and math.isnan(r.value("sperling")) for r in bad)
    assert not any(r.critical_for for r in bad)
    good = [r for r in res.rows if r.case == 0]
    assert all(math.isfinite(r.value("sperling")) for r in good)


def test_cli_sweep_index_json_and_csv(tmp_path, capsys):
    argv = ["sweep", "--param", "EI", "--values", "3.2e9", "--speed", "90"]
    extra = ["--index", "nmv,sperling,iso2631-1,iso2631-4", "--duration", "600"]
    assert main([*argv, *extra, "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["indices"] == [*ALL, "vdv"]
    assert doc["duration"] == 600.0
    assert all(c in doc["columns"] for c in EXTRA_COLUMNS)
    ref = comfort(speeds_kmh=90, models="both", index=ALL, duration=600)
    for row in doc["results"]:
        (c,) = ref.select(model=row["model"], point=row["point"])
        assert row["Wz"] == pytest.approx(c.value("sperling"), rel=1e-12)
        assert row["VDV"] == pytest.approx(c.value("vdv"), rel=1e-12)
        assert row["critical_Wz"] == (c in ref.critical("sperling"))
    path = tmp_path / "s.csv"
    assert main([*argv, *extra, "--csv", str(path)]) == 0
    rows = list(csv.DictReader(io.StringIO(path.read_text())))
    assert list(rows[0]) == doc["columns"]
    assert [float(r["a_w_iso2631_4"]) for r in rows] == [r["a_w_iso2631_4"] for r in doc["results"]]
    # the default keeps N_MV alone, without the new keys
    capsys.readouterr()
    assert main([*argv, "--json"]) == 0
    plain = json.loads(capsys.readouterr().out)
    assert "indices" not in plain
    assert not set(EXTRA_COLUMNS) & set(plain["columns"])


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--index", "comfort"], "--index"),
        (["--index", ""], "--index"),
        (["--index", "vdv"], "--duration"),
        (["--duration", "ten"], "--duration"),
        (["--duration", "-5"], "--duration"),
    ],
)
def test_cli_sweep_bad_index_options_exit_2(extra, needle, capsys):
    assert main(["sweep", "--speed", "250", *extra]) == 2
    err = capsys.readouterr().err
    assert needle in err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("index", ["sperling", "iso2631-1", "iso2631-4", "nmv"])
@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_band_breakdown_adds_up_to_the_index(index, model):
    bd = band_breakdown(speed_kmh=250, model=model, index=index)
    ref = comfort(speeds_kmh=250, models=model, index=index)
    sigma = np.array([r.value(index) for r in ref.rows])
    # the index's a_w: r.m.s. through its weighting, from the covariance route of comfort()
    if index == "nmv":
        a_w = np.array([r.a_w_rms for r in ref.rows])
    elif index == "sperling":
        a_w = np.sqrt(sigma ** (1 / 0.15) / 2e4)  # Wz = (2e4 a_B^2)^0.15 inverted
    else:
        a_w = sigma
    assert np.allclose(bd.variance.sum(axis=0), a_w**2, rtol=1e-9, atol=0)
    assert np.allclose(bd.value, sigma, rtol=1e-9)
    assert bd.index == index
    assert INDICES[index].column in bd.table()


def test_band_breakdown_of_wz_is_not_that_of_n_mv():
    # B_z gives the 8 Hz bending mode less weight than Wa·Wb (0.64 against 1.06 at 8 Hz),
    # so the first-bending band's share at the centre falls
    nmv = band_breakdown(speed_kmh=250, index="nmv")
    wz = band_breakdown(speed_kmh=250, index="sperling")
    k = [b.label for b in nmv.bands].index("first bending")
    c = nmv.points.index("centre")
    assert wz.shares[k, c] < 0.75 * nmv.shares[k, c]
    assert wz.to_dict()["index"] == "sperling"
    assert "index" not in nmv.to_dict()
    with pytest.raises(InputError, match="index"):
        band_breakdown(speed_kmh=250, index="wz")


def test_plot_indices_lines_and_critical_marks():
    from railss.plots.comfort import plot_indices

    speeds = [60, 90, 150, 250]
    res = comfort(speeds_kmh=speeds, models="both", index="nmv,sperling")
    axes = plot_indices(res, indices=("nmv", "sperling"))
    assert axes.shape == (2, 2)
    for i, name in enumerate(("nmv", "sperling")):
        for j, model in enumerate(("flexible", "rigid")):
            ax = axes[i, j]
            lines = {ln.get_label(): ln for ln in ax.get_lines()}
            assert set(lines) == {"front", "centre", "rear"}  # one line per point
            for p, ln in lines.items():
                assert np.array_equal(ln.get_ydata(), res.values(model, p, name)[1])
            (marks,) = ax.collections
            crit = [r for r in res.critical(name) if r.model == model]
            expected = [[r.speed_kmh, r.value(name)] for r in crit]
            assert np.array_equal(marks.get_offsets(), expected)
    # 2 indices x 2 models x 3 points
    assert sum(len(ax.get_lines()) for ax in axes.ravel()) == 12
    matplotlib.pyplot.close("all")


def test_skyhook_axis_gives_the_closed_loop_indices():
    # the closed loop through every weighting: against comfort(controller=skyhook(C)), an
    # independent call; at C = 2e4 N·s/m, 250 km/h, the flexible carbody is critical at the
    # centre by N_MV but above the rear bogie by Wz
    from railss.active.controllers import skyhook

    C = 2e4
    res = sweep({"skyhook": [C]}, speeds_kmh=250, index="sperling,iso2631-1", n_profile=0)
    ref = comfort(speeds_kmh=250, models="both", index="sperling,iso2631-1", controller=skyhook(C))
    for r in res.rows:
        (c,) = ref.select(model=r.model, point=r.point)
        assert pytest.approx(c.N_MV, rel=1e-10) == r.N_MV
        assert r.value("sperling") == pytest.approx(c.value("sperling"), rel=1e-10)
        assert r.value("iso2631-1") == pytest.approx(c.value("iso2631-1"), rel=1e-10)
    by_nmv = {d["model"]: d["point"] for d in res.critical()}
    by_wz = {d["model"]: d["point"] for d in res.critical("sperling")}
    assert by_nmv["flexible"] == next(c.point for c in ref.critical() if c.model == "flexible")
    assert by_wz["flexible"] == next(
        c.point for c in ref.critical("sperling") if c.model == "flexible"
    )
    assert by_nmv["flexible"] != by_wz["flexible"]
