"""Tests of railss.ride.frequency, railss.ride.spectrum and railss.ride.bands: FRDs, wheelbase
filtering,
weighted spectra, band shares."""

from __future__ import annotations

import itertools
import math

import control as ct
import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from railss.cli.main import main
from railss.errors import InputError
from railss.model.eom import carbody_shape, physical_model
from railss.model.modal import modal_analysis
from railss.ride import bands as bn
from railss.ride import frequency as fr
from railss.ride import spectrum as sp
from railss.ride.comfort_index import comfort
from railss.vehicle.beam import beam_modes
from railss.vehicle.params import PARAMETER_NAMES, Vehicle

# frequencies across the comfort band, with points near the Table 1 resonances
F = np.array([0.3, 0.9, 1.175, 1.47, 2.2, 3.3, 5.0, 6.7, 8.06, 9.6, 12.0, 22.2, 40.0, 80.0])


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def perturbed_vehicle(seed: int, spread: float = 0.3) -> Vehicle:
    """Every Table 1 parameter scaled by a random factor in [1 - spread, 1 + spread]."""
    rng = np.random.default_rng(seed)
    base = Vehicle()
    while True:
        values = {n: getattr(base, n) * rng.uniform(1 - spread, 1 + spread)
                  for n in PARAMETER_NAMES}  # fmt: skip
        if values["a_b"] < values["a_c"] < values["L"] / 2:
            return Vehicle(**values)


def _taus(v: Vehicle, speed_kmh: float) -> np.ndarray:
    # eq. (6): axle 1 leads, eta_j(t) = eta(t + tau_j), offsets from the carbody centre
    V = speed_kmh / 3.6
    return np.array([v.a_c + v.a_b, v.a_c - v.a_b, -(v.a_c - v.a_b), -(v.a_c + v.a_b)]) / V


def _deflection_rows(v: Vehicle, x: np.ndarray, nb: int) -> np.ndarray:
    # eq. (1) with x from the front end: w = z_c + (L/2 - x) theta_c + sum X_n(L - x) T_n
    rows = [np.ones_like(x), v.L / 2 - x]
    if nb:
        rows += list(beam_modes(v.L, nb).shape(v.L - x, 0))
    return np.column_stack(rows)


def _direct(v: Vehicle, model: str, speed_kmh: float, f_hz: np.ndarray, x: np.ndarray):
    """Independent direct solve (K + iωC − ω²M) q = (R + iωP) η with η_j = e^{iω tau_j}."""
    eom = physical_model(v, model)
    nb = 0 if model == "rigid" else 2
    phi = _deflection_rows(v, x, nb)
    tau = _taus(v, speed_kmh)
    out = np.empty((len(x), len(f_hz)), dtype=complex)
    for k, f in enumerate(f_hz):
        w = 2 * np.pi * f
        Z = eom.K + 1j * w * eom.C - w**2 * eom.M
        rhs = (eom.R + 1j * w * eom.P) @ np.exp(1j * w * tau)
        q = np.linalg.solve(Z, rhs)
        out[:, k] = -(w**2) * phi @ q[: 2 + nb]
    return out


@pytest.mark.parametrize("model", ["flexible", "rigid"])
@pytest.mark.parametrize("vehicle_seed", [None, 3])
def test_frd_equals_direct_solve_with_delays(model, vehicle_seed):
    v = Vehicle() if vehicle_seed is None else perturbed_vehicle(vehicle_seed)
    speed = 180.0
    r = fr.acceleration_response(v, speed, model=model, x=[0.0, 3.1, v.L], f_hz=F)
    assert isinstance(r, ct.FrequencyResponseData)
    assert r.input_labels == ["eta"]
    assert r.noutputs == 3
    assert r.output_labels[:2] == ["acc_x0", "acc_x3p1"]
    np.testing.assert_allclose(r.omega, 2 * np.pi * F, rtol=1e-15)
    xs = np.array([0.0, 3.1, v.L])
    expected = _direct(v, model, speed, F, xs)
    np.testing.assert_allclose(r.frdata[:, 0, :], expected, rtol=1e-9, atol=1e-12)


def test_named_points_and_signal_names():
    v = Vehicle()
    r = fr.acceleration_response(v, 250, f_hz=F)
    assert r.output_labels == ["acc_front", "acc_centre", "acc_rear"]
    # front = L/2 - a_c, centre = L/2, rear = L/2 + a_c (conventions)
    xs = np.array([v.L / 2 - v.a_c, v.L / 2, v.L / 2 + v.a_c])
    np.testing.assert_allclose(r.frdata[:, 0, :], _direct(v, "flexible", 250, F, xs), rtol=1e-9)
    a = fr.axle_response(v, at="centre", f_hz=F)
    assert a.input_labels == ["eta1", "eta2", "eta3", "eta4"]
    assert a.output_labels == ["acc_centre"]
    assert fr.axle_response(v, axle=3, f_hz=F).input_labels == ["eta3"]
    assert fr.excitation_response(v, f_hz=F).input_labels == list(fr.EXCITATION_MODES)


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_four_axles_are_the_single_axles_with_their_delays(model):
    # what is verified: H(x) = sum_j H_j(x) e^{i omega tau_j} with H_j the response to axle j
    # alone (the inputs act at different places, so the H_j differ from one another)
    v = Vehicle()
    speed = 120.0
    four = fr.acceleration_response(v, speed, model=model, f_hz=F).frdata[:, 0, :]
    w = 2 * np.pi * F
    total = np.zeros_like(four)
    singles = []
    for j, tau in enumerate(_taus(v, speed), start=1):
        single = fr.axle_response(v, model=model, axle=j, f_hz=F).frdata[:, 0, :]
        singles.append(single)
        total += single * np.exp(1j * w * tau)[None, :]
    np.testing.assert_allclose(four, total, rtol=1e-12, atol=1e-12)
    # the single-axle responses are not delayed copies of one another
    assert not np.allclose(np.abs(singles[0]), np.abs(singles[1]), rtol=1e-2)


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_four_axles_are_the_excitation_modes_times_the_wheelbase_factors(model):
    v = Vehicle()
    speed = 250.0
    w = 2 * np.pi * F
    u, b = w * v.a_c / (speed / 3.6), w * v.a_b / (speed / 3.6)
    # eqs. (17)-(18) with eta_j = e^{i omega tau_j}: the classic geometric filters
    by_hand = {
        "eta1_plus": np.cos(u) * np.cos(b),
        "eta2_plus": -np.sin(u) * np.sin(b),
        "eta1_minus": 1j * np.sin(u) * np.cos(b),
        "eta2_minus": 1j * np.cos(u) * np.sin(b),
    }
    factors = fr.wheelbase_factors(v, speed, F)
    for name, value in by_hand.items():
        np.testing.assert_allclose(factors[name], value, atol=1e-14)
    modes = fr.excitation_response(v, model=model, f_hz=F)
    four = fr.acceleration_response(v, speed, model=model, f_hz=F).frdata[:, 0, :]
    total = sum(
        modes.frdata[:, k, :] * by_hand[n][None, :] for k, n in enumerate(modes.input_labels)
    )
    np.testing.assert_allclose(four, total, rtol=1e-12, atol=1e-12)
    # symmetry: the antisymmetric excitation modes do not move the carbody centre
    centre = modes.output_labels.index("acc_centre")
    scale = np.abs(modes.frdata[centre]).max()
    assert np.abs(modes.frdata[centre, 2:, :]).max() < 1e-9 * scale


def test_frd_objects_combine_by_product():
    v = Vehicle()
    four = fr.acceleration_response(v, 200, f_hz=F)
    for basis, system in (("axles", fr.axle_response(v, f_hz=F)),
                          ("modes", fr.excitation_response(v, f_hz=F))):  # fmt: skip
        product = system * fr.track_inputs(v, 200, f_hz=F, basis=basis)
        np.testing.assert_allclose(product.frdata, four.frdata, rtol=1e-12, atol=1e-12)


def test_weighting_response_magnitudes():
    r = fr.weighting_response([4.0, 8.0, 16.0])
    assert r.input_labels == ["acc"]
    assert r.output_labels == ["acc_w"]
    # model notes, section 4: |Wa·Wb| of EN 12299 at 4, 8, 16 Hz
    np.testing.assert_allclose(np.abs(r.frdata[0, 0]), [0.822, 1.056, 0.918], atol=1.5e-3)
    # railss.standards.weighting docstring table: the ISO 2631 variant at 16 Hz is 0.8103
    iso = fr.weighting_response([16.0], "iso2631")
    assert abs(iso.frdata[0, 0, 0]) == pytest.approx(0.8103, abs=1e-4)


def test_track_spectrum_closed_form():
    f = np.array([0.5, 2.0, 10.0])
    V = 250 / 3.6
    w = 2 * np.pi * f
    # eq. (25) with Omega_c = 0.8246, Omega_r = 0.0206 rad/m and A = 1.080e-6 rad m (Sect. 3.1)
    G = 1.080e-6 * 0.8246**2 * V**3 / ((w**2 + (V * 0.8246) ** 2) * (w**2 + (V * 0.0206) ** 2))
    np.testing.assert_allclose(fr.track_spectrum(f, 250.0), G, rtol=1e-12)


@pytest.mark.parametrize("model", ["flexible", "rigid"])
@pytest.mark.parametrize("speed", [40.0, 250.0])
def test_integral_of_weighted_psd_is_the_comfort_variance(model, speed):
    v = Vehicle()
    spec = sp.comfort_spectrum(v, speed, model=model, at=("front", "centre", "rear"), x=[2.0])
    ref = comfort(v, speed, models=model, at=("front", "centre", "rear"), x=[2.0])
    # the covariance (residue) method of railss.comfort: an independent route
    expected = np.array([r.a_w_rms**2 for r in ref.rows])
    np.testing.assert_allclose(spec.variance, expected, rtol=1e-6)
    np.testing.assert_allclose(spec.N_MV, [r.N_MV for r in ref.rows], rtol=1e-6)
    assert np.all(np.diff(spec.cumulative, axis=1) >= 0)
    assert spec.share[:, -1] == pytest.approx(1.0, abs=1e-6)


def test_weighted_psd_matches_the_spectrum_and_its_definition():
    v = Vehicle()
    f = np.linspace(0.05, 60.0, 3000)
    psd = sp.weighted_psd(v, 250.0, f_hz=f)
    # definition: 2 G |Wa·Wb|² |H|² (one-sided, per Hz)
    H = fr.acceleration_response(v, 250.0, f_hz=f).frdata[:, 0, :]
    W = fr.weighting_response(f).frdata[0, 0]
    np.testing.assert_allclose(psd, 2 * fr.track_spectrum(f, 250.0) * np.abs(W * H) ** 2,
                               rtol=1e-12)  # fmt: skip
    # a plain trapezoid rule on a fine grid lands near the variance of eq. (29)
    ref = comfort(v, 250.0)
    var = np.trapezoid(psd, f, axis=1)
    np.testing.assert_allclose(var, [r.a_w_rms**2 for r in ref.rows], rtol=2e-3)


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_band_shares_sum_to_one(model):
    v = Vehicle()
    bd = bn.band_breakdown(v, 250.0, model=model, at=("front", "centre", "rear"), x=[5.0])
    np.testing.assert_allclose(bd.shares.sum(axis=0), 1.0, rtol=1e-12)
    ref = comfort(v, 250.0, models=model, at=("front", "centre", "rear"), x=[5.0])
    # the band variances add up to the comfort variance (independent route)
    np.testing.assert_allclose(bd.variance.sum(axis=0), [r.a_w_rms**2 for r in ref.rows], rtol=1e-6)
    assert np.all(bd.variance >= 0)


def test_bands_partition_the_frequency_axis():
    modes = modal_analysis(Vehicle(), "flexible")
    bands = bn.mode_bands(modes)
    assert bands[0].f_low == 0.0
    assert math.isinf(bands[-1].f_high)
    for a, b in itertools.pairwise(bands):
        assert a.f_high == b.f_low
        # the boundary is the geometric mean of the natural frequencies either side
        assert a.f_high == pytest.approx(math.sqrt(a.frequencies_hz[-1] * b.frequencies_hz[0]))
    for b in bands:
        assert all(b.f_low < f < b.f_high for f in b.frequencies_hz)
    resonant = [m for m in modes.modes if m.damping_ratio < 1 / math.sqrt(2)]
    assert sum(len(b.frequencies_hz) for b in bands) == len(resonant)
    labels = [b.label for b in bands]
    # Table 1 (railss modes): the bogie longitudinal modes have zeta ~ 0.76 and get no band
    assert "bogie longitudinal" not in labels
    assert labels[:2] == ["carbody bounce", "carbody pitch"]
    assert bn.mode_bands(modes, merge=0.0)[2].frequencies_hz == (modes[4].frequency_hz,)


def test_table1_band_breakdown_at_250_kmh():
    v = Vehicle()
    flex = bn.band_breakdown(v, 250.0)
    rigid = bn.band_breakdown(v, 250.0, model="rigid")
    # the paper (Sects. 1 and 4): the first bending mode drives the centre of the flexible
    # carbody; above the bogies the rigid modes (pitch) dominate; the rigid carbody's centre
    # sees bounce only (no pitch at the centre)
    assert flex.dominant("centre")[0].label == "first bending"
    assert flex.dominant("front")[0].label == "carbody pitch"
    assert flex.dominant("rear")[0].label == "carbody pitch"
    assert rigid.dominant("centre")[0].label == "carbody bounce"
    text = flex.table()
    assert "first bending" in text
    assert "%" in text
    d = flex.to_dict()
    assert [p["point"] for p in d["points"]] == ["front", "centre", "rear"]
    assert sum(d["points"][1]["shares"]) == pytest.approx(1.0)


def test_input_errors():
    v = Vehicle()
    with pytest.raises(InputError, match="axle"):
        fr.axle_response(v, axle=5, f_hz=F)
    with pytest.raises(InputError, match="strictly increasing"):
        fr.acceleration_response(v, 250, f_hz=[2.0, 1.0])
    with pytest.raises(InputError, match="f_hz"):
        fr.acceleration_response(v, 250, f_hz=[0.0, 1.0])
    with pytest.raises(InputError, match="speed"):
        fr.acceleration_response(v, 0.0, f_hz=F)
    with pytest.raises(InputError, match="basis"):
        fr.track_inputs(v, 250, f_hz=F, basis="wheels")
    with pytest.raises(InputError, match="model"):
        fr.axle_response(v, model="elastic", f_hz=F)
    with pytest.raises(InputError, match="point"):
        bn.band_breakdown(v, 250).dominant("roof")
    with pytest.raises(ValueError, match="zeta_max"):
        bn.mode_bands(modal_analysis(v), zeta_max=0.0)


# ---------------------------------------------------------------- figures
def test_mode_shape_plot_one_panel_per_mode():
    result = modal_analysis(Vehicle(), "flexible")
    axes = result.plot()
    assert len(axes) == len(result.modes)
    for ax, mode in zip(axes, result.modes, strict=True):
        title = ax.get_title()
        assert f"{mode.frequency_hz:.3f} Hz" in title
        assert mode.label in title
    # carbody line of the first bending mode: w(x) of eq. (1) with the mode's coordinates
    k = [m.label for m in result.modes].index("first bending")
    lines = axes[k].get_lines()
    carbody = max(lines, key=lambda ln: len(ln.get_xdata()))
    x = carbody.get_xdata()
    assert x[0] == 0.0
    assert x[-1] == pytest.approx(Vehicle().L)
    y = carbody.get_ydata() - 1.0  # drawn about the carbody level 1
    w = carbody_shape(Vehicle(), x, 2) @ result.modes[k].shape[:4]
    mid = len(x) // 2
    np.testing.assert_allclose(y / y[mid], w / w[mid], rtol=1e-9, atol=1e-12)
    assert np.sign(y[0]) != np.sign(y[mid])  # symmetric bending: ends against the centre
    single = result.plot(modes=[0], ax=plt.subplots()[1])
    assert single.get_title().startswith("1. carbody bounce")
    with pytest.raises(InputError, match="Axes"):
        result.plot(ax=plt.subplots()[1])


def test_bode_and_band_figures():
    from railss.plots.frequency import bands_figure, bode_figure, plot_weighting

    responses = {m: fr.acceleration_response(model=m) for m in ("flexible", "rigid")}
    alone = fr.axle_response(axle=1)
    modes = modal_analysis(Vehicle(), "flexible")
    ax = bode_figure(responses, 250.0, axle_alone=alone, modes=modes)
    assert ax.shape == (2, 3)
    assert [a.get_title() for a in ax[0]] == ["front", "centre", "rear"]
    # the figure draws the given responses, not recomputed ones
    centre = ax[0, 1].get_lines()  # the three curves first, then the natural frequencies
    np.testing.assert_array_equal(centre[0].get_ydata(), np.abs(responses["flexible"].frdata[1, 0]))
    np.testing.assert_array_equal(centre[2].get_ydata(), np.abs(alone.frdata[1, 0]))
    # one faint vertical line per resonant mode (ζ < 1/√2)
    resonant = [m.frequency_hz for m in modes.modes if m.damping_ratio < 1 / math.sqrt(2)]
    assert [line.get_xdata()[0] for line in centre[3:]] == resonant
    axes = bands_figure(bn.band_breakdown(Vehicle(), 250.0))
    assert len(axes) == 3
    f = fr.default_frequencies(0.1, 200.0, 50)
    weights = {w: fr.weighting_response(f, w) for w in ("en12299", "iso2631")}
    assert len(plot_weighting(weights).get_lines()) == 2
    # the FRDs plug into python-control's own plotting
    plt.figure()
    ct.bode_plot(fr.acceleration_response(at="centre", f_hz=F))
    sp.comfort_spectrum().plot(kind="psd")


def test_cli_bode_and_modes_plot(tmp_path, capsys):
    out = tmp_path / "b.png"
    assert main(["bode", "--at", "centre", "--speed", "200", "--out", str(out)]) == 0
    assert out.stat().st_size > 10_000
    assert out.read_bytes()[:4] == b"\x89PNG"
    assert "centre" in capsys.readouterr().out
    plot = tmp_path / "m.png"
    assert main(["modes", "--model", "rigid", "--plot", str(plot)]) == 0
    assert plot.read_bytes()[:4] == b"\x89PNG"
    assert "carbody bounce" in capsys.readouterr().out
    assert main(["bode", "--speed", "700", "--out", str(tmp_path / "c.png")]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert "speed" in captured.err
    assert main(["modes", "--plot", str(tmp_path / "m.txt")]) == 2
    assert not (tmp_path / "c.png").exists()


def _one_line_exit_2(capsys, *needles):
    out, err = capsys.readouterr()
    assert out == ""
    assert err.count("\n") == 1, err
    for needle in needles:
        assert needle in err, err


def _refuse_writes(monkeypatch):
    """Temporary files cannot be created, as in /proc or a read-only directory."""
    import railss.io.output as output

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(output.tempfile, "mkstemp", refuse)


def test_cli_bode_unwritable_locations(tmp_path, monkeypatch, capsys):
    afile = tmp_path / "afile"
    afile.write_text("")
    assert main(["bode", "--at", "centre", "--out", str(afile / "b.png")]) == 2
    _one_line_exit_2(capsys, "--out", "cannot be written")
    adir = tmp_path / "adir.png"
    adir.mkdir()
    assert main(["bode", "--at", "centre", "--out", str(adir)]) == 2
    _one_line_exit_2(capsys, "--out", "is a directory")
    _refuse_writes(monkeypatch)
    assert main(["bode", "--at", "centre", "--out", str(tmp_path / "b.png")]) == 2
    _one_line_exit_2(capsys, "--out", "b.png", "cannot be written: Permission denied")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adir.png", "afile"]


def test_cli_bode_and_modes_save_atomically(tmp_path, monkeypatch, capsys):
    # a failure half-way through savefig leaves the earlier file as it was
    from matplotlib.figure import Figure

    def half_then_fail(self, fname, **kw):
        with open(fname, "wb") as fh:
            fh.write(b"\x89PNG half")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", half_then_fail)
    for argv, option in (
        (["bode", "--at", "centre", "--out"], "--out"),
        (["modes", "--model", "rigid", "--plot"], "--plot"),
    ):
        target = tmp_path / f"{argv[0]}.png"
        target.write_bytes(b"old")
        assert main([*argv, str(target)]) == 2
        _one_line_exit_2(capsys, option, "No space left on device")
        assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bode.png", "modes.png"]


def test_cli_modes_plot_unwritable_location(tmp_path, monkeypatch, capsys):
    _refuse_writes(monkeypatch)
    assert main(["modes", "--model", "rigid", "--plot", str(tmp_path / "m.png")]) == 2
    _one_line_exit_2(capsys, "--plot", "cannot be written")
    assert list(tmp_path.iterdir()) == []


def test_cli_bode_empty_point_list(tmp_path, capsys):
    assert main(["bode", "--at", "", "--out", str(tmp_path / "b.png")]) == 2
    _one_line_exit_2(capsys, "--at")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("EI", [2.5e9, 5e9])
def test_band_labels_clear_of_each_other_and_of_the_curves(EI):
    # EI = 2.5e9 N·m² (the report's test vehicle) puts the first-bending band (6.9-8.3 Hz)
    # between bogie bounce and bogie pitch, where the cumulative curves rise steeply
    from railss.plots.frequency import bands_figure

    axes = bands_figure(bn.band_breakdown(Vehicle(EI=EI), 250.0, model="flexible"))
    ax = axes[1]
    fig = ax.figure
    fig.set_dpi(90)  # the report's resolution
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(renderer) for t in ax.texts]
    assert [t.get_text() for t in ax.texts] == [b.label for b in bn.band_breakdown(
        Vehicle(EI=EI), 250.0, model="flexible").bands]  # fmt: skip
    for left, right in itertools.pairwise(boxes):
        assert right.x0 > left.x1  # no two labels overlap
    inside = ax.get_window_extent(renderer)
    for box in boxes:
        assert inside.x0 <= box.x0
        assert box.x1 <= inside.x1
        assert inside.y0 <= box.y0
        assert box.y1 <= inside.y1
    for line in ax.get_lines():
        if "N_MV" not in str(line.get_label()):
            continue
        xy = ax.transData.transform(line.get_xydata())
        for box in boxes:
            hit = (xy[:, 0] > box.x0) & (xy[:, 0] < box.x1) & (xy[:, 1] > box.y0)
            assert not np.any(hit & (xy[:, 1] < box.y1)), (line.get_label(), box)
    plt.close(fig)


def test_to_pandas_rows_match_the_arrays_and_sum_to_the_comfort_variance():
    pd = pytest.importorskip("pandas")
    v = Vehicle()
    breakdown = bn.band_breakdown(v, 250.0, model="flexible")
    spec = breakdown.spectrum
    frame = spec.to_pandas()
    assert isinstance(frame, pd.DataFrame)
    assert len(frame) == len(spec.points) * len(spec.f_hz)
    centre = frame[frame.point == "centre"]
    k = spec.points.index("centre")
    np.testing.assert_array_equal(centre.f_hz, spec.f_hz)
    np.testing.assert_array_equal(centre.psd, spec.psd[k])
    np.testing.assert_array_equal(centre.cumulative, spec.cumulative[k])
    bands = breakdown.to_pandas()
    assert len(bands) == len(breakdown.bands) * len(spec.points)
    assert list(bands.band.unique()) == [b.label for b in breakdown.bands]
    per_point = bands.groupby("point", sort=False)
    np.testing.assert_allclose(per_point.share.sum(), 1.0, rtol=1e-12)
    # independent route: the band variances add up to a_w_rms² of comfort() (eq. 29)
    ref = comfort(v, 250.0, models="flexible")
    expected = {r.point: r.a_w_rms**2 for r in ref.rows}
    for point, total in per_point.variance.sum().items():
        assert total == pytest.approx(expected[point], rel=1e-9)


def test_cli_bode_computes_each_response_once(tmp_path, monkeypatch, capsys):
    calls = []
    real = fr.acceleration_response

    def counted(*args, **kwargs):
        calls.append(kwargs.get("model"))
        return real(*args, **kwargs)

    monkeypatch.setattr(fr, "acceleration_response", counted)
    out = tmp_path / "b.png"
    assert main(["bode", "--model", "both", "--at", "centre", "--out", str(out)]) == 0
    assert sorted(calls) == ["flexible", "rigid"]  # one per model, shared by table and figure
    assert out.exists()
    assert "rigid" in capsys.readouterr().out
