"""The paper's Figures 2-6 (railss.studies.figures), the sweep plot and ``railss figures``."""

from __future__ import annotations

import matplotlib
import matplotlib.colors
import matplotlib.pyplot

matplotlib.use("Agg")

import json

import numpy as np
import pytest

from railss.cli.main import main
from railss.errors import InputError
from railss.ride.comfort_index import comfort
from railss.studies.figures import (
    figure2,
    figure3,
    figure4,
    figure5,
    figure6,
    write_figures,
)
from railss.studies.sweep import sweep

SPEEDS = np.arange(10.0, 301.0, 10.0)


def _labels(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_figure2_panels_lines_and_critical_marks():
    fig = figure2(speeds_kmh=SPEEDS)
    axes = fig.axes
    assert len(axes) == 2
    assert "rigid" in axes[0].get_title()
    assert "flexible" in axes[1].get_title()
    for ax, model in zip(axes, ("rigid", "flexible"), strict=True):
        assert "[km/h]" in ax.get_xlabel()
        assert "critical point" in _labels(ax)
        assert {"above the front bogie", "carbody centre", "above the rear bogie"} <= set(
            _labels(ax)
        )
        # the centre line is the comfort() value (independent route) at each speed
        line = next(ln for ln in ax.get_lines() if ln.get_label() == "carbody centre")
        ref = comfort(speeds_kmh=list(SPEEDS), models=model, at=["centre"])
        assert line.get_ydata() == pytest.approx([r.N_MV for r in ref.rows], rel=1e-12)
    assert "N_{MV}" in axes[0].get_ylabel()


def test_figure3_model_error_in_percent():
    fig = figure3(speeds_kmh=SPEEDS)
    assert len(fig.axes) == 3
    centre = fig.axes[1].get_lines()[0].get_ydata()
    ref = comfort(speeds_kmh=list(SPEEDS), models="both", at=["centre"])
    nf = np.array([r.N_MV for r in ref.select(model="flexible")])
    nr = np.array([r.N_MV for r in ref.select(model="rigid")])
    assert centre == pytest.approx(100 * (nf - nr) / nf, rel=1e-10)  # Fig. 3: in %
    assert "[%]" in fig.axes[0].get_ylabel()


def test_figure4_against_EI_with_rigid_reference():
    fig = figure4(EI=[1e9, 4e9, 1e10])
    assert len(fig.axes) == 3
    ax = fig.axes[1]
    assert "EI" in ax.get_xlabel()
    assert "N·m²" in ax.get_xlabel()
    flex, rigid = ax.get_lines()[:2]
    assert flex.get_xdata() == pytest.approx([1.0, 4.0, 10.0])  # in 1e9 N·m²
    # the rigid carbody does not depend on EI (Fig. 4's horizontal reference)
    assert np.ptp(rigid.get_ydata()) < 1e-12


@pytest.mark.parametrize(("maker", "name"), [(figure5, "zeta_c"), (figure6, "zeta_b")])
def test_figures5_6_mark_the_critical_point(maker, name):
    values = [0.05, 0.15, 0.3]
    fig = maker(**{name: values})
    assert len(fig.axes) == 2
    result = sweep({name: values}, speeds_kmh=250.0, n_profile=0)
    for ax, model in zip(fig.axes, ("rigid", "flexible"), strict=True):
        assert "\\zeta" in ax.get_xlabel()
        marks = next(ln for ln in ax.get_lines() if ln.get_label() == "critical point")
        expected = [r.N_MV for r in result.select(model=model, critical=True)]
        assert marks.get_ydata() == pytest.approx(expected)


def test_sweep_result_plot():
    result = sweep({"zeta_b": [0.1, 0.2]}, speeds_kmh=250.0, n_profile=0)
    ax = result.plot()
    assert ax.get_xlabel().startswith("primary suspension damping ratio")
    assert len(ax.get_lines()) == 6 + 2  # 3 points x 2 models + 2 marker sets
    ax.figure.clf()
    import matplotlib.pyplot as plt

    plt.close("all")


def test_write_figures_all_formats(tmp_path):
    paths = write_figures(tmp_path / "png", which=[5])
    assert [p.name for p in paths] == ["fig5.png"]
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    figs = tmp_path / "figs"
    svg = write_figures(figs, fmt="svg", which=["fig6"])[0]
    assert svg.read_text().lstrip().startswith(("<?xml", "<svg"))
    pdf = write_figures(figs, fmt="pdf", which=[2])[0]
    assert pdf.read_bytes()[:5] == b"%PDF-"
    # the directory is replaced whole, keeping the earlier figures not drawn again
    assert sorted(p.name for p in figs.iterdir()) == ["fig2.pdf", "fig6.svg"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figs", "png"]
    with pytest.raises(InputError, match="not a directory of railss figures"):
        write_figures(tmp_path, which=[5])  # it holds other things: refused, not mixed
    with pytest.raises(InputError, match="format"):
        write_figures(tmp_path, fmt="gif")
    with pytest.raises(InputError, match="figure"):
        write_figures(tmp_path, which=[7])


def test_cli_figures_writes_every_figure(tmp_path, capsys):
    out = tmp_path / "figs"
    assert main(["figures", "--out", str(out), "--json"]) == 0
    files = json.loads(capsys.readouterr().out)["files"]
    assert [f.rsplit("/", 1)[1] for f in files] == [f"fig{n}.png" for n in range(2, 7)]
    assert sorted(p.name for p in out.iterdir()) == [f"fig{n}.png" for n in range(2, 7)]


def test_cli_figures_bad_input(tmp_path, capsys):
    assert main(["figures", "--out", str(tmp_path), "--only", "9"]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert "--only" in err
    target = tmp_path / "file"
    target.write_text("x")
    assert main(["figures", "--out", str(target)]) == 2
    assert "--out" in capsys.readouterr().err


# ------------------------------------------------ output locations and atomic saving
def test_save_figure_is_whole_or_nothing(tmp_path):
    from matplotlib.figure import Figure

    from railss.io.figure import save_figure

    fig = Figure()
    fig.subplots().plot([0, 1], [0, 1])
    target = tmp_path / "f.png"
    target.write_bytes(b"old")

    class Broken(Exception):
        pass

    def half_then_fail(fname, **kw):
        with open(fname, "wb") as fh:
            fh.write(b"\x89PNG half")
        raise Broken

    real = fig.savefig
    fig.savefig = half_then_fail
    with pytest.raises(Broken):
        save_figure(fig, target, dpi=50)
    assert target.read_bytes() == b"old"  # the earlier file is intact
    assert [p.name for p in tmp_path.iterdir()] == ["f.png"]  # no temporary file left
    fig.savefig = real
    save_figure(fig, target, dpi=50)
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    save_figure(fig, tmp_path / "g.svg")  # the format follows the suffix
    assert (tmp_path / "g.svg").read_text().lstrip().startswith(("<?xml", "<svg"))
    with pytest.raises(InputError, match=r"--plot.*cannot be written"):
        save_figure(fig, tmp_path / "f.png" / "x.png", option="--plot")


def test_write_figures_saves_through_the_shared_helper(tmp_path, monkeypatch):
    import railss.studies.figures as figures

    seen = []
    monkeypatch.setattr(figures, "paper_figures", lambda *a, **k: {"fig5": "F"})
    monkeypatch.setattr(
        figures, "save_figure", lambda fig, path, **kw: seen.append((fig, path, kw)) or path
    )
    assert write_figures(tmp_path, which=[5], dpi=42) == [tmp_path / "fig5.png"]
    # saved into the temporary directory that then became tmp_path
    [(fig, path, kw)] = seen
    assert (fig, path.name, kw) == ("F", "fig5.png", {"format": "png", "dpi": 42})
    assert path.parent.parent == tmp_path.parent
    assert path.parent.name.startswith(f".{tmp_path.name}.")


def test_cli_figures_unwritable_location_before_any_work(tmp_path, monkeypatch, capsys):
    import railss.studies.figures as figures

    monkeypatch.setattr(figures, "paper_figures", lambda *a, **k: pytest.fail("computed"))
    afile = tmp_path / "afile"
    afile.write_text("")
    assert main(["figures", "--out", str(afile / "figs"), "--only", "2"]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("\n") == 1
    assert "--out" in err
    assert "cannot be written" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_model_error_looks_the_same_in_fig3_and_the_report():
    # the report's model-error figure and Fig. 3 draw each point in one colour, line style
    # and width (railss.plots.style), and with the same axis label
    from railss.plots.report import plot_model_error
    from railss.plots.style import POINT_COLOUR

    speeds = [100.0, 250.0]
    fig = figure3(speeds_kmh=speeds)
    curve = comfort(speeds_kmh=speeds, models="both")
    ax = plot_model_error(curve)
    report_lines = {ln.get_label(): ln for ln in ax.get_lines() if ln.get_label() in POINT_COLOUR}
    for panel, point in zip(fig.axes, ("front", "centre", "rear"), strict=True):
        paper = panel.get_lines()[0]
        mine = report_lines[point]
        assert mine.get_color() == paper.get_color() == POINT_COLOUR[point]
        assert (mine.get_linestyle(), mine.get_linewidth()) == (
            paper.get_linestyle(),
            paper.get_linewidth(),
        )
        np.testing.assert_allclose(mine.get_ydata(), paper.get_ydata(), rtol=1e-12)
    assert ax.get_ylabel() == fig.axes[0].get_ylabel()
    matplotlib.pyplot.close("all")


def test_every_figure_colours_a_point_alike():
    # plot_sweep (studies), plot_psd (spectra) and the report take one colour per point
    from railss.plots.frequency import plot_band_shares, plot_psd
    from railss.plots.style import POINT_COLOUR
    from railss.ride.bands import band_breakdown

    bd = band_breakdown(speed_kmh=250.0)
    psd = {ln.get_label(): ln.get_color() for ln in plot_psd(bd.spectrum).get_lines()}
    sweep_ax = sweep(speeds_kmh=[100.0, 200.0], n_profile=0).plot(models=["flexible"])
    swept = {ln.get_label(): ln.get_color() for ln in sweep_ax.get_lines()}
    bars = plot_band_shares(bd)
    shares = {c.get_label(): c.patches[0].get_facecolor() for c in bars.containers}
    for point, colour in POINT_COLOUR.items():
        assert psd[point] == colour
        assert matplotlib.colors.same_color(shares[point], colour)
    assert swept["carbody centre"] == POINT_COLOUR["centre"]
    matplotlib.pyplot.close("all")


UNDAMPED = ["--set", "c_zc=0", "--set", "c_zb=0", "--set", "c_xc=0", "--set", "c_thc=0"]
UNDAMPED += ["--set", "zeta_s=0"]


def test_figures_refuse_an_undamped_vehicle_as_comfort_does(tmp_path, capsys):
    # the reference is railss comfort's own refusal of the same vehicle (railss.covariance.spectral)
    assert main(["comfort", "--speed", "250", *UNDAMPED]) == 2
    expected = capsys.readouterr().err
    assert "every mode must be damped" in expected
    out = tmp_path / "figs"
    assert main(["figures", "--out", str(out), "--only", "5", *UNDAMPED]) == 2
    stdout, err = capsys.readouterr()
    # the same line, up to the round-off of a zero damping ratio (-7.6e-17 or -3.0e-16)
    import re

    def same(line):
        return re.sub(r"damping ratio \S+'", "damping ratio 0'", line)

    assert (stdout, same(err)) == ("", same(expected))
    assert list(tmp_path.iterdir()) == []  # no directory, not even an empty one


def test_cli_figures_dpi_is_bounded_by_its_pixel_budget(tmp_path, capsys):
    # 600 dpi on the widest figure (13.2 x 4.2 in, railss.plots.paper) is 20 Mpixel
    from railss.cli.figures import MAX_DPI
    from railss.io.output import MAX_RASTER_PIXELS

    assert 13.2 * 4.2 * MAX_DPI**2 <= MAX_RASTER_PIXELS
    assert main(["figures", "--out", str(tmp_path / "f"), "--dpi", str(MAX_DPI + 1)]) == 2
    assert "--dpi" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
