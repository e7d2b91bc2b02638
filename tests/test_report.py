"""Tests of railss.report.build and ``railss report``: files, numbers, all-or-nothing writing."""

from __future__ import annotations

import math
import tempfile
from html.parser import HTMLParser
from pathlib import Path

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from railss.cli.main import main
from railss.errors import InputError
from railss.model.modal import modal_analysis
from railss.report import build as rp
from railss.ride.bands import band_breakdown
from railss.ride.comfort_index import comfort, model_error
from railss.ride.comfort_profile import comfort_profile
from railss.vehicle.params import PARAMETER_NAMES, Vehicle

SPEED = 250.0
VEHICLE = Vehicle().replace(EI=2.5e9)  # not Table 1, so a mix-up with defaults shows


class _Page(HTMLParser):
    """Tables (by id) as rows of (text, data-value) cells, and every image source."""

    def __init__(self) -> None:
        super().__init__()
        self.tables: dict[str, list[list[tuple[str, str | None]]]] = {}
        self.images: list[str] = []
        self.generator = None
        self._table = None
        self._cell = None
        self._row = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "table":
            self._table = self.tables.setdefault(a["id"], [])
        elif tag == "tr" and self._table is not None:
            self._row = []
        elif tag == "td" and self._row is not None:
            self._cell = ["", a.get("data-value")]
        elif tag == "img":
            self.images.append(a["src"])
        elif tag == "meta" and a.get("name") == "generator":
            self.generator = a["content"]

    def handle_data(self, data):
        if self._cell is not None:
            self._cell[0] += data

    def handle_endtag(self, tag):
        if tag == "td" and self._cell is not None:
            self._row.append((self._cell[0], self._cell[1]))
            self._cell = None
        elif tag == "tr" and self._row is not None:
            if self._row:
                self._table.append(self._row)
            self._row = None
        elif tag == "table":
            self._table = None


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "rep"
    code = main(["report", "--out", str(out), "--speed", f"{SPEED:g}", "--set", "EI=2.5e9"])
    assert code == 0
    page = _Page()
    page.feed((out / "index.html").read_text(encoding="utf-8"))
    return out, page


def _value(cell) -> float:
    text, value = cell
    assert value is not None, f"cell {text!r} has no data-value"
    return math.inf if value == "inf" else float(value)


def test_files_exist_and_every_image_is_there(written):
    out, page = written
    assert (out / "index.html").is_file()
    assert page.generator.startswith(rp.GENERATOR)
    assert len(page.images) >= 9
    for src in page.images:
        assert not Path(src).is_absolute()
        assert (out / src).is_file(), src
        assert (out / src).read_bytes()[:4] == b"\x89PNG"
    pngs = {p.name for p in out.glob("*.png")}
    assert pngs == set(page.images)  # nothing unreferenced, nothing missing
    # no temporary directories left next to the report
    assert [p.name for p in out.parent.iterdir()] == ["rep"]


def test_parameter_tables_equal_the_vehicle(written):
    _, page = written
    rows = page.tables["parameters"]
    assert [r[0][0] for r in rows] == list(PARAMETER_NAMES)
    for r in rows:
        assert _value(r[1]) == getattr(VEHICLE, r[0][0])
    derived = VEHICLE.derived()
    assert {r[0][0]: _value(r[1]) for r in page.tables["derived"]} == derived


def test_modal_tables_equal_modal_analysis(written):
    _, page = written
    for model in ("flexible", "rigid"):
        modes = modal_analysis(VEHICLE, model).modes
        rows = page.tables[f"modes-{model}"]
        assert len(rows) == len(modes)
        for r, m in zip(rows, modes, strict=True):
            assert _value(r[1]) == m.frequency_hz
            assert _value(r[2]) == m.damping_ratio
            assert r[1][0] == f"{m.frequency_hz:.3f}"
            assert (r[3][0], r[4][0]) == (m.label, m.symmetry)


def test_comfort_table_equals_comfort(written):
    _, page = written
    res = comfort(VEHICLE, SPEED, models="both")
    rows = page.tables["comfort"]
    assert [r[1][0] for r in rows] == ["front", "centre", "rear"]
    for r in rows:
        point = r[1][0]
        (flex,) = res.select(model="flexible", point=point)
        (rigid,) = res.select(model="rigid", point=point)
        assert _value(r[0]) == SPEED
        assert _value(r[2]) == flex.x_m
        assert _value(r[3]) == flex.a_w_rms
        assert _value(r[4]) == flex.N_MV
        assert r[4][0] == f"{flex.N_MV:.4f}"
        assert _value(r[6]) == rigid.N_MV
        # Fig. 3's model error, (N_flexible - N_rigid) / N_flexible, in percent
        assert _value(r[7]) == pytest.approx(100 * (flex.N_MV - rigid.N_MV) / flex.N_MV, rel=1e-12)


def test_critical_points_equal_the_api(written):
    _, page = written
    crit = {r.model: r for r in comfort(VEHICLE, SPEED, models="both").critical()}
    rows = page.tables["critical"]
    assert {r[1][0] for r in rows} == {"flexible", "rigid"}
    for r in rows:
        model = r[1][0]
        prof = comfort_profile(VEHICLE, SPEED, model=model)
        assert r[2][0] == crit[model].point
        assert _value(r[3]) == crit[model].N_MV
        assert _value(r[4]) == prof.x_max
        assert _value(r[5]) == prof.N_max


def test_band_tables_equal_band_breakdown(written):
    _, page = written
    for model in ("flexible", "rigid"):
        bd = band_breakdown(VEHICLE, SPEED, model=model)
        rows = page.tables[f"bands-{model}-1_{SPEED:g}kmh"]
        assert [r[0][0] for r in rows] == [b.label for b in bd.bands]
        shares = np.array([[_value(c) for c in r[4:7]] for r in rows]) / 100
        np.testing.assert_allclose(shares, bd.shares, rtol=1e-12)
        np.testing.assert_allclose(shares.sum(axis=0), 1.0, rtol=1e-12)
        variance = np.array([[_value(c) for c in r[7:10]] for r in rows])
        np.testing.assert_allclose(variance, bd.variance, rtol=1e-12)
        assert [_value(r[1]) for r in rows] == [b.f_low for b in bd.bands]
        assert math.isinf(_value(rows[-1][2]))


def test_failed_build_leaves_nothing(tmp_path, monkeypatch):
    def broken(data, where, dpi):
        (where / "half.png").write_bytes(b"\x89PNG")
        raise RuntimeError("disk full")

    monkeypatch.setattr(rp, "_render", broken)
    with pytest.raises(RuntimeError, match="disk full"):
        rp.write_report(tmp_path / "new", speeds_kmh=[200])
    assert list(tmp_path.iterdir()) == []
    # an earlier report stays as it was
    old = tmp_path / "old"
    old.mkdir()
    index = f'<html><head><meta name="generator" content="{rp.GENERATOR} 0"></head></html>'
    (old / "index.html").write_text(index)
    with pytest.raises(RuntimeError):
        rp.write_report(old, speeds_kmh=[200])
    assert [p.name for p in tmp_path.iterdir()] == ["old"]
    assert (old / "index.html").read_text() == index


def test_refuses_to_overwrite_other_directories(tmp_path, monkeypatch, capsys):
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("keep me")
    with pytest.raises(InputError, match="not a railss report"):
        rp.write_report(other)
    assert main(["report", "--out", str(tmp_path / "r"), "--speed", "0"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert "speed" in captured.err
    assert main(["report", "--out", str(tmp_path / "missing" / "r")]) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["other"]
    assert (other / "notes.txt").read_text() == "keep me"


def test_replaces_an_earlier_report(tmp_path, monkeypatch):
    def tiny(data, where, dpi):
        return {}

    monkeypatch.setattr(rp, "_render", tiny)
    monkeypatch.setattr(rp, "report_html", lambda data, figures, version: f"{rp.GENERATOR}")
    target = tmp_path / "rep"
    target.mkdir()
    (target / "index.html").write_text(f'<meta name="generator" content="{rp.GENERATOR} x">')
    (target / "stale.png").write_bytes(b"")
    rp.write_report(target, speeds_kmh=[100])
    assert sorted(p.name for p in target.iterdir()) == ["index.html"]
    assert [p.name for p in tmp_path.iterdir()] == ["rep"]


def test_model_error_definition():
    # Fig. 3: (N_flexible - N_rigid) / N_flexible; Table 1 centre at 250 km/h (brief values)
    assert model_error(1.6809, 0.7652) == pytest.approx((1.6809 - 0.7652) / 1.6809)


# ------------------------------------------------ output locations and file names
def test_cli_report_unwritable_locations(tmp_path, monkeypatch, capsys):
    afile = tmp_path / "afile"
    afile.write_text("")
    assert main(["report", "--out", str(afile / "rep")]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("\n") == 1
    assert "--out" in err

    # a parent that refuses new entries (as /proc does): one line, before any work
    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkdtemp", refuse)
    monkeypatch.setattr(rp, "compute_report", lambda *a, **k: pytest.fail("computed"))
    assert main(["report", "--out", str(tmp_path / "rep")]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("\n") == 1
    assert "--out" in err
    assert "rep" in err
    assert "cannot be written: Permission denied" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_write_errors_while_rendering_name_the_option(tmp_path, monkeypatch):
    def full(data, where, dpi):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(rp, "_render", full)
    with pytest.raises(InputError, match=r"--out.*No space left on device"):
        rp.write_report(tmp_path / "rep", speeds_kmh=[100], curve_speeds_kmh=[100])
    assert list(tmp_path.iterdir()) == []


def test_speeds_equal_to_six_digits_get_their_own_figures(tmp_path, monkeypatch):
    # 250 and 250.0001 km/h print alike with {:g}; each needs its own Bode, profile and
    # band figures (the files themselves are not drawn here, to keep the test fast)
    import matplotlib.pyplot as plt

    saved = []

    def record(fig, path, **kw):
        assert not path.exists(), f"{path.name} written twice"
        path.write_bytes(b"")
        saved.append(path.name)
        return path

    monkeypatch.setattr(rp, "save_figure", record)
    speeds = [250.0, 250.0001]
    out = rp.write_report(tmp_path / "rep", speeds_kmh=speeds, curve_speeds_kmh=[100, 250])
    plt.close("all")
    page = _Page()
    page.feed((out / "index.html").read_text(encoding="utf-8"))
    assert sorted(page.images) == sorted(saved)
    assert len(set(saved)) == len(saved)
    for kind in ("bode", "profile", "bands_flexible", "bands_rigid"):
        assert len([n for n in saved if n.startswith(f"{kind}_")]) == len(speeds), kind
    assert len([t for t in page.tables if t.startswith("bands-flexible-")]) == len(speeds)


def test_atomic_dir_names_its_option_and_replaces_only_what_it_may(tmp_path):
    from railss.io.output import atomic_dir

    target = tmp_path / "out"
    with atomic_dir(target, option="--dir") as tmp:
        (tmp / "a.txt").write_text("one")
    assert [p.name for p in target.iterdir()] == ["a.txt"]
    # a non-empty directory that is not replaceable is refused, naming the option
    with (
        pytest.raises(InputError, match=r"--dir.*not a bundle"),
        atomic_dir(target, option="--dir", kind="a bundle"),
    ):
        pytest.fail("entered the block")

    # a replaceable one is swapped whole; a failure inside the block leaves it as it was
    def ours(p):
        return (p / "a.txt").exists()

    def fail_inside():
        with atomic_dir(target, replaceable=ours) as tmp:
            (tmp / "b.txt").write_text("two")
            raise RuntimeError("stop")

    with pytest.raises(RuntimeError, match="stop"):
        fail_inside()
    assert [p.name for p in target.iterdir()] == ["a.txt"]
    with atomic_dir(target, replaceable=ours) as tmp:
        (tmp / "b.txt").write_text("two")
    assert [p.name for p in target.iterdir()] == ["b.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]  # no temporary left
    with (
        pytest.raises(InputError, match=r"--dir.*parent directory must exist"),
        atomic_dir(tmp_path / "missing" / "x", option="--dir"),
    ):
        pytest.fail("entered the block")


def test_indices_table_equals_comfort_with_index(written):
    _, page = written
    names = ("nmv", "sperling", "iso2631-1", "iso2631-4")
    # an independent call at the report's one speed (the report evaluates a batch of speeds)
    res = comfort(VEHICLE, SPEED, models="both", index=names)
    rows = page.tables["indices"]
    assert len(rows) == 6  # two models x three points
    for r in rows:
        assert _value(r[0]) == SPEED
        (ref,) = res.select(model=r[1][0], point=r[2][0])
        assert _value(r[3]) == ref.x_m
        for cell, name in zip(r[4:], names, strict=True):
            assert _value(cell) == pytest.approx(ref.value(name), rel=1e-12)
    crit = page.tables["indices-critical"]
    assert {r[1][0] for r in crit} == {"flexible", "rigid"}
    for r in crit:
        by = [next(c.point for c in res.critical(n) if c.model == r[1][0]) for n in names]
        assert [c[0] for c in r[2:]] == by
    assert any("indices_speed" in src for src in page.images)


# ------------------------------------------------ the summary that opens the report
def test_summary_opens_the_report_and_equals_comfort_and_the_profiles(written):
    out, page = written
    text = (out / "index.html").read_text(encoding="utf-8")
    # the summary comes before every other section (it used to start about 5000 px down)
    assert text.index('id="summary"') < text.index('id="parameters"') < text.index('id="comfort"')
    res = comfort(VEHICLE, SPEED, models="both")
    rows = page.tables["summary"]
    assert [(r[0][0], r[1][0]) for r in rows] == [("250", "flexible"), ("250", "rigid")]
    for r in rows:
        model = r[1][0]
        at = {row.point: row.N_MV for row in res.select(model=model)}
        assert [_value(c) for c in r[2:5]] == [at["front"], at["centre"], at["rear"]]
        prof = comfort_profile(VEHICLE, SPEED, model=model)  # the maximum by its own route
        assert _value(r[5]) == pytest.approx(prof.N_max, rel=1e-12)
        assert _value(r[6]) == pytest.approx(prof.x_max, abs=1e-12)
        worst = max(at, key=at.get)
        assert r[7][0] == worst
        # the EN 12299 / UIC 513 scale, written out here from the standard's table
        n = at[worst]
        expected = (
            "very comfortable" if n < 1 else "comfortable" if n < 2 else "medium" if n < 4
            else "uncomfortable" if n < 5 else "very uncomfortable"
        )  # fmt: skip
        assert r[8][0] == expected


def test_comfort_class_bounds():
    from railss.standards.en12299 import comfort_class

    cases = {0.0: "very comfortable", 0.999: "very comfortable", 1.0: "comfortable",
             1.99: "comfortable", 2.0: "medium", 3.99: "medium", 4.0: "uncomfortable",
             4.99: "uncomfortable", 5.0: "very uncomfortable", 12.0: "very uncomfortable",
             math.nan: "undefined"}  # fmt: skip
    assert {n: comfort_class(n) for n in cases} == cases


def test_report_summary_in_closed_loop(monkeypatch):
    from railss.active.controllers import skyhook
    from railss.report.html import _summary

    C = 3e4
    data = rp.compute_report(None, 200.0, curve_speeds_kmh=[200.0], controller=skyhook(C),
                             controller_name="skyhook", progress=False)  # fmt: skip
    page = _Page()
    page.feed("\n".join(_summary(data)))
    closed = comfort(Vehicle(), 200.0, models="both", controller=skyhook(C))
    passive = comfort(Vehicle(), 200.0, models="both")
    for r in page.tables["summary"]:
        model = r[1][0]
        at = [row.N_MV for row in closed.select(model=model)]
        assert [_value(c) for c in r[2:5]] == pytest.approx(at, rel=1e-12)
        before = [row.N_MV for row in passive.select(model=model)]
        assert [_value(c) for c in r[2:5]] != pytest.approx(before, rel=1e-3)  # it acts
        prof = comfort_profile(Vehicle(), 200.0, model=model, controller=skyhook(C))
        assert _value(r[5]) == pytest.approx(prof.N_max, rel=1e-12)


def test_cli_report_takes_skyhook_and_names_it(monkeypatch, capsys, tmp_path):
    import control as ct

    seen = {}

    def recording(out, vehicle, speeds, **kwargs):
        seen.update(kwargs)
        return Path(out)

    monkeypatch.setattr(rp, "write_report", recording)
    assert main(["report", "--out", str(tmp_path / "r"), "--speed", "200", "--skyhook", "3e4"]) == 0
    header = capsys.readouterr().out.splitlines()[0]
    assert header == (
        "# railss report: vehicle Table 1; track poor; models flexible+rigid; "
        "method covariance; controller skyhook C=30000 N s/m"
    )
    assert isinstance(seen["controller"], ct.StateSpace)
    assert seen["controller_name"] == "skyhook C=30000 N s/m"
    assert seen["track"] == "poor"
