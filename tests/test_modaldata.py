"""Carbody modal data: the beam's own modes as a file give the beam's model back; bad files."""

import dataclasses
import json

import numpy as np
import pytest

from railss.cli.main import main
from railss.errors import InputError
from railss.model.eom import model_bending, physical_model
from railss.model.modal import modal_analysis
from railss.model.pm import antisymmetric_model, symmetric_model
from railss.ride.comfort_index import comfort
from railss.vehicle.carbody import carbody_symmetries, mode_shapes, write_modal_file
from railss.vehicle.modaldata import BeamCarbody, CarbodyMode, ModalCarbody, read_modal_file
from railss.vehicle.params import Vehicle


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def beam_as_modes(vehicle, n, x, *, slopes=True, normalised=False):
    """The beam's first n modes sampled at x (no pivots among them unless x has them)."""
    phi = mode_shapes(vehicle.carbody, vehicle.L, x, n, upto=1)
    modes = []
    for k, (m, f) in enumerate(
        zip(vehicle.modal_mass(n), vehicle.bending_frequencies(n), strict=True)
    ):
        scale = 1 / np.sqrt(m) if normalised else 1.0  # mass-normalised: ∫ rho phi² = 1 kg
        modes.append(
            CarbodyMode(
                f"mode {k + 1}",
                f,
                vehicle.zeta_s,
                tuple(x),
                tuple(scale * phi[0, k]),
                tuple(scale * phi[1, k]) if slopes else None,
                None if normalised else m,
            )
        )
    return ModalCarbody(tuple(modes))


def assert_same_vehicle(beam, modal, rtol=1e-6):
    """Modes (frequency, damping, symmetry) and N_MV at the three points, 100-400 km/h."""
    a, b = modal_analysis(beam), modal_analysis(modal)
    np.testing.assert_allclose(b.frequencies_hz, a.frequencies_hz, rtol=rtol)
    np.testing.assert_allclose(b.damping_ratios, a.damping_ratios, rtol=rtol, atol=rtol * 1e-2)
    assert [m.symmetry for m in b] == [m.symmetry for m in a]
    speeds = [100.0, 250.0, 400.0]
    ra, rb = comfort(beam, speeds).rows, comfort(modal, speeds).rows
    assert [(r.speed_kmh, r.point) for r in rb] == [(r.speed_kmh, r.point) for r in ra]
    np.testing.assert_allclose([r.N_MV for r in rb], [r.N_MV for r in ra], rtol=rtol)


@pytest.mark.parametrize("n", [2, 4])
def test_beam_modes_written_as_a_file_give_the_beam_back(tmp_path, n):
    # The beam's own first n modes, sampled on 201 points (the pivots and the centre among
    # them) with their slopes, read back as modal data: the model must be the beam's, so the
    # expected values come from the beam model itself (an independent route: eqs. 2-5).
    beam = Vehicle(carbody=BeamCarbody(n))
    path = tmp_path / "beam.toml"
    write_modal_file(beam, path, points=201)
    carbody = read_modal_file(path)
    assert carbody.n_modes == n
    modal = beam.replace(carbody=carbody)
    assert_same_vehicle(beam, modal)
    labels = [m.label for m in modal_analysis(modal) if "bending" in m.label]
    assert labels == [m.label for m in modal_analysis(beam) if "bending" in m.label]
    # the same matrices, entry by entry
    for name in ("M", "C", "K", "R", "P"):
        np.testing.assert_allclose(
            getattr(physical_model(modal), name),
            getattr(physical_model(beam), name),
            rtol=1e-9,
            atol=1e-9 * np.abs(getattr(physical_model(beam), name)).max(),
        )


def test_spline_slopes_and_mass_normalised_shapes_give_the_beam_back():
    # 201 plain grid points, the pivots not among them, slopes from the spline of the shape,
    # shapes scaled to unit modal mass: the interpolation error is ~1e-9 (h^4), well in 1e-6.
    beam = Vehicle(carbody=BeamCarbody(4))
    x = np.linspace(0.0, beam.L, 201)
    assert not np.any(np.isclose(x, beam.L / 2 - beam.a_c, atol=1e-6))
    modal = beam.replace(carbody=beam_as_modes(beam, 4, x, slopes=False, normalised=True))
    assert modal.modal_mass() == (1.0, 1.0, 1.0, 1.0)
    assert_same_vehicle(beam, modal)


def test_interpolation_error_falls_with_the_grid():
    # a coarse grid must show the error (the check can fail), a finer one ~16x less (h^4)
    beam = Vehicle(carbody=BeamCarbody(4))
    errors = []
    for points in (26, 51):
        x = np.linspace(0.0, beam.L, points)
        modal = beam.replace(carbody=beam_as_modes(beam, 4, x, slopes=False))
        a = [r.N_MV for r in comfort(beam, 250.0).rows]
        b = [r.N_MV for r in comfort(modal, 250.0).rows]
        errors.append(np.max(np.abs(np.array(b) / a - 1)))
    assert errors[0] > 1e-8
    assert errors[1] < errors[0] / 4


def test_symmetry_is_inferred_from_the_shape():
    beam = Vehicle(carbody=BeamCarbody(4))
    x = np.linspace(0.0, beam.L, 101)
    modal = beam.replace(carbody=beam_as_modes(beam, 4, x))
    assert carbody_symmetries(modal) == carbody_symmetries(beam)
    assert carbody_symmetries(beam) == ("symmetric", "antisymmetric") * 2
    # a mix of the first two bending shapes: asymmetric, and still free of rigid motion
    # (0.1 x added would be a rigid bounce and pitch, which the modal checks refuse)
    first, second = (np.asarray(m.shape) for m in modal.carbody.modes[:2])
    lopsided = dataclasses.replace(modal.carbody.modes[0], shape=tuple(first + 0.3 * second))
    skew = beam.replace(carbody=ModalCarbody((lopsided,)))
    assert carbody_symmetries(skew) == ("asymmetric",)
    modal_analysis(skew)  # an asymmetric mode counts in neither half: still a valid table


def test_vehicle_with_modal_data_is_hashable_and_compares_by_value(tmp_path):
    path = tmp_path / "m.toml"
    write_modal_file(Vehicle(), path, points=21)
    a = Vehicle().replace(carbody=read_modal_file(path))
    b = Vehicle().replace(carbody=read_modal_file(path))
    assert a == b
    assert hash(a) == hash(b)
    assert a != Vehicle()
    assert a.replace(EI=1e9).carbody == a.carbody  # other changes keep the carbody


def test_model_bending_asks_the_vehicle():
    assert model_bending("flexible") == 2
    assert model_bending("flexible", Vehicle(carbody=BeamCarbody(6))) == 6
    assert model_bending("rigid", Vehicle(carbody=BeamCarbody(6))) == 0
    assert model_bending("flexible", Vehicle(carbody=BeamCarbody(6)), 3) == 3
    assert physical_model(Vehicle(carbody=BeamCarbody(8))).n_dof == 16
    with pytest.raises(InputError, match="n_bending"):
        model_bending("flexible", Vehicle(), 13)


def test_printed_pm_route_is_refused_for_modal_data(tmp_path):
    path = tmp_path / "m.toml"
    write_modal_file(Vehicle(), path, points=21)
    modal = Vehicle().replace(carbody=read_modal_file(path))
    for route in (symmetric_model, antisymmetric_model):
        with pytest.raises(InputError, match="physical_model"):
            route(modal)
        with pytest.raises(InputError, match="two"):
            route(Vehicle(carbody=BeamCarbody(4)))
        route(Vehicle(carbody=BeamCarbody(4)), "rigid")  # the rigid systems have no modes


# ------------------------------------------------------------------ bad files
X = [0.0, 3.0, 6.0, 9.0, 13.2, 17.4, 20.4, 23.4, 26.4]


def _text(modes, x=X):
    lines = [f"x = {json.dumps(list(x))}"]
    for mode in modes:
        lines.append("[[mode]]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in mode.items()]
    return "\n".join(lines) + "\n"


def _mode(**changes):
    # modal_mass: about the even-mass value rho ∫ phi² dx of these shapes (1.3e4 kg)
    mode = {"f_hz": 8.0, "zeta": 0.02, "modal_mass": 13000.0}
    mode["shape"] = [1.0, 0.5, 0.0, -0.5, -1.0, -0.5, 0.0, 0.5, 1.0]
    mode.update(changes)
    return {k: v for k, v in mode.items() if v is not None}


BAD = {
    "nan": (
        [_mode(), _mode(shape=[1.0, 0.5, 0.0, -0.5, "nan", -0.5, 0.0, 0.5, 1.0])],
        X,
        "mode 2: shape",
    ),
    "inf_f": ([_mode(), _mode(f_hz="inf")], X, "mode 2: f_hz"),
    "unsorted": ([_mode(x=[0.0, 3.0, 9.0, 6.0, 13.2, 17.4, 20.4, 23.4, 26.4])], X, "mode 1: x"),
    "duplicate": ([_mode(x=[0.0, 3.0, 6.0, 6.0, 13.2, 17.4, 20.4, 23.4, 26.4])], X, "mode 1: x"),
    "short_of_pivots": (
        [_mode(), _mode()],
        [4.0, 6.0, 9.0, 12.0, 13.2, 16.0, 19.0, 21.0, 26.4],
        "mode 1: x",
    ),
    "negative_f": ([_mode(f_hz=-8.0)], X, "mode 1: f_hz"),
    "negative_zeta": ([_mode(), _mode(zeta=-0.01)], X, "mode 2: zeta"),
    "lengths": ([_mode(shape=[1.0, 0.5, 0.0])], X, "mode 1: shape"),
    "slope_lengths": ([_mode(slope=[0.0, 0.1])], X, "mode 1: slope"),
    "negative_mass": ([_mode(modal_mass=-1.0)], X, "mode 1: modal_mass"),
    "missing": ([_mode(), _mode(zeta=None)], X, "mode 2: zeta"),
    "unknown": ([_mode(frequency=8.0)], X, "mode 1: frequency"),
    "symmetry": ([_mode(symmetry="even")], X, "mode 1: symmetry"),
}


def _write(tmp_path, modes, x):
    text = _text(modes, x).replace('"nan"', "nan").replace('"inf"', "inf")
    path = tmp_path / "bad.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize("kind", sorted(BAD))
def test_bad_modal_file_is_one_line_naming_the_option_mode_and_key(capsys, tmp_path, kind):
    modes, x, where = BAD[kind]
    path = _write(tmp_path, modes, x)
    code, out, err = run(capsys, "modes", "--modes", str(path))
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1
    assert err.startswith("railss: error: --modes")
    assert where in err


def test_good_small_file_is_accepted(capsys, tmp_path):
    # the template of the bad files, unchanged, is a valid file (so each bad case fails for its key)
    path = _write(
        tmp_path, [_mode(), _mode(f_hz=20.0, shape=[1.0, -0.5, 0, 0.5, 0, -0.5, 0, 0.5, -1])], X
    )
    code, out, err = run(capsys, "modes", "--modes", str(path), "--json")
    assert code == 0, err
    assert len(json.loads(out)["modes"]) == 10
    carbody = read_modal_file(path)
    assert [m.label for m in carbody.modes] == ["mode 1", "mode 2"]


def test_bad_toml_and_bending_beyond_the_file(capsys, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("x = [0.0,\n")
    code, _, err = run(capsys, "modes", "--modes", str(path))
    assert code == 2
    assert err.startswith("railss: error: --modes")
    write_modal_file(Vehicle(), path, points=21)
    code, _, err = run(capsys, "modes", "--modes", str(path), "--bending", "3")
    assert code == 2
    assert err.startswith("railss: error: --bending = 3")
    assert err.count("\n") == 1
    code, out, _ = run(capsys, "modes", "--modes", str(path), "--bending", "1", "--json")
    assert code == 0
    assert len(json.loads(out)["modes"]) == 9  # 8 rigid-body and bogie modes and one bending


# ------------------------------------------------------------------ --bending on the CLI
def _json(capsys, *argv):
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    return json.loads(out)


def _by_model(rows, key="N_MV"):
    out = {}
    for r in rows:
        out.setdefault(r["model"], []).append(r[key])
    return out


@pytest.mark.parametrize("n", ["0", "4", "8"])
def test_bending_changes_the_flexible_comfort_not_the_rigid(capsys, n):
    base = _by_model(
        _json(capsys, "comfort", "--speed", "250", "--model", "both", "--json")["results"]
    )
    more = _by_model(
        _json(capsys, "comfort", "--speed", "250", "--model", "both", "--json", "--bending", n)[
            "results"
        ]
    )
    assert more["rigid"] == base["rigid"]
    assert not np.allclose(more["flexible"], base["flexible"], rtol=1e-6)
    ref = comfort(Vehicle(carbody=BeamCarbody(int(n))), 250.0, models="flexible").rows
    assert more["flexible"] == pytest.approx([r.N_MV for r in ref], rel=1e-12)


def test_bending_on_modes_and_sweep(capsys):
    modes = _json(capsys, "modes", "--json", "--bending", "4")["modes"]
    assert len(modes) == 12
    assert [m["frequency_hz"] for m in modes] == pytest.approx(
        list(modal_analysis(Vehicle(carbody=BeamCarbody(4))).frequencies_hz), rel=1e-12
    )
    rigid = _json(capsys, "modes", "--json", "--bending", "4", "--model", "rigid")["modes"]
    assert len(rigid) == 8
    argv = ("sweep", "--param", "speed", "--values", "100,300", "--model", "both", "--json")
    base = _by_model(_json(capsys, *argv, "--profile-points", "0")["results"])
    more = _by_model(_json(capsys, *argv, "--profile-points", "0", "--bending", "6")["results"])
    assert more["rigid"] == base["rigid"]
    assert not np.allclose(more["flexible"], base["flexible"], rtol=1e-6)


def test_bending_on_simulate(capsys):
    argv = ("simulate", "--speed", "250", "--duration", "20", "--sample-rate", "400", "--json")
    out = {}
    for model in ("rigid", "flexible"):
        for n in ("2", "4"):
            rows = _json(capsys, *argv, "--model", model, "--bending", n)["results"]
            out[model, n] = [r["N_MV_spectral"] for r in rows]
    assert out["rigid", "4"] == out["rigid", "2"]
    assert not np.allclose(out["flexible", "4"], out["flexible", "2"], rtol=1e-6)


def test_params_shows_the_carbody(capsys, tmp_path):
    data = _json(capsys, "params", "--json", "--bending", "3")
    assert data["carbody"] == {"kind": "beam", "n_bending": 3}
    assert "f_m4" in data["derived"]
    assert "f_m5" not in data["derived"]
    path = tmp_path / "m.toml"
    write_modal_file(Vehicle(), path, points=21)
    code, out, _ = run(capsys, "params", "--modes", str(path))
    assert code == 0
    assert "carbody: modal data from" in out
    assert "first bending" in out


def test_studies_and_profiles_honour_the_vehicles_carbody():
    # a sweep over a vehicle with modal data gives what comfort() and comfort_profile() give
    # for that vehicle (the rule lives in model_bending and carbody_shape, not in the study)
    from railss.ride.comfort_profile import comfort_profile
    from railss.studies.sweep import sweep

    beam = Vehicle(carbody=BeamCarbody(4))
    x = np.linspace(0.0, beam.L, 201)
    modal = beam.replace(carbody=beam_as_modes(beam, 3, x))
    result = sweep(vehicle=modal, speeds_kmh=[250.0], models="flexible", n_profile=265)
    rows = [r for r in result.rows if r.model == "flexible"]
    ref = comfort(modal, 250.0).rows
    assert [r.N_MV for r in rows] == pytest.approx([r.N_MV for r in ref], rel=1e-12)
    prof = comfort_profile(modal, 250.0)
    assert rows[0].N_max == pytest.approx(prof.N_max, rel=1e-9)
    # and three modes of four are not the four-mode beam
    assert not np.allclose([r.N_MV for r in ref], [r.N_MV for r in comfort(beam, 250.0).rows])


def test_closed_loop_follows_the_vehicles_carbody(tmp_path):
    # a zero skyhook leaves the passive vehicle, whatever its carbody (4 beam modes, modal data);
    # a real one runs on the same carbody (no mismatch of the flexible coordinates)
    import control as ct

    def skyhook(C):
        return ct.ss(
            [], [], [], -C * np.eye(2),
            inputs=["v_pivot1", "v_pivot2"], outputs=["F_sec1", "F_sec2"],
        )  # fmt: skip

    path = tmp_path / "m.toml"
    write_modal_file(Vehicle(carbody=BeamCarbody(3)), path, points=51)
    for vehicle in (
        Vehicle(carbody=BeamCarbody(4)),
        Vehicle().replace(carbody=read_modal_file(path)),
    ):
        passive = [r.N_MV for r in comfort(vehicle, [80.0, 250.0]).rows]
        active = [r.N_MV for r in comfort(vehicle, [80.0, 250.0], controller=skyhook(0)).rows]
        np.testing.assert_allclose(active, passive, rtol=1e-12, atol=0)
        damped = [r.N_MV for r in comfort(vehicle, [250.0], controller=skyhook(3e4)).rows]
        assert damped[0] < passive[3]  # front pivot at 250 km/h: the skyhook helps there
