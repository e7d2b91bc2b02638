"""Modal-data inputs: the plausibility rules of railss.vehicle.modalcheck, the one rule for the
mode count, partial grids (profiles, sweeps, actuators) and the labels of unsymmetric modes."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from railss.cli.main import main
from railss.errors import InputError
from railss.model.modal import UNSYMMETRIC_SHARE, modal_analysis
from railss.ride.comfort_profile import comfort_profile
from railss.vehicle import modalcheck
from railss.vehicle.beam import beam_modes
from railss.vehicle.carbody import mode_shapes
from railss.vehicle.equipment import Equipment
from railss.vehicle.modaldata import BeamCarbody, CarbodyMode, ModalCarbody
from railss.vehicle.params import Vehicle

TABLE1 = Vehicle()
L = TABLE1.L
DOCS = Path(__file__).parent.parent / "docs"


def _beam_modes(n=2, x=None, masses=None):
    """The beam's first n bending modes sampled on x (default 0..L, 101 points)."""
    x = np.linspace(0.0, L, 101) if x is None else np.asarray(x)
    beam = Vehicle(carbody=BeamCarbody(max(n, 2)))
    phi = mode_shapes(beam.carbody, L, x, n)[0]
    masses = beam.modal_mass(n) if masses is None else masses
    freqs = beam.bending_frequencies(n)
    return [
        CarbodyMode(f"b{k + 1}", freqs[k], 0.01, tuple(x), tuple(phi[k]), None, masses[k])
        for k in range(n)
    ]


def _toml(modes, path):
    def floats(values):
        return repr([float(v) for v in values])

    lines = []
    for m in modes:
        lines += ["[[mode]]", f'label = "{m.label}"', f"f_hz = {float(m.f_hz)!r}"]
        lines += [f"zeta = {float(m.zeta)!r}", f"x = {floats(m.x)}"]
        if m.modal_mass is not None:
            lines.append(f"modal_mass = {float(m.modal_mass)!r}")
        lines.append(f"shape = {floats(m.shape)}")
        if m.slope is not None:
            lines.append(f"slope = {floats(m.slope)}")
    path.write_text("\n".join(lines) + "\n")
    return path


def _cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# ------------------------------------------------------------------ hostile files, by hand
def _case(kind):
    modes = _beam_modes()
    if kind == "repeated":  # the first mode twice, at another frequency
        return [
            modes[0],
            CarbodyMode("again", 12.0, 0.01, modes[0].x, modes[0].shape, None, modes[0].mass),
        ]
    m0 = modes[0]
    x = np.asarray(m0.x)
    change = {
        "bounce": dict(shape=tuple(np.ones_like(x))),
        "pitch": dict(shape=tuple(L / 2 - x)),
        "millimetres": dict(x=tuple(1000 * x)),
        "wide": dict(x=tuple(np.linspace(-50.0, 80.0, len(x)))),
        "not_normalised": dict(modal_mass=None),
        "f_1e200": dict(f_hz=1e200),
        "shape_1e300": dict(shape=(1e300, *m0.shape[1:])),
        "mass_1e300": dict(modal_mass=1e300),
        "mass_1e-300": dict(modal_mass=1e-300),
        "gap_1e-300": dict(x=(0.0, 1e-300, *m0.x[2:])),
        "zeta_1e300": dict(zeta=1e300),
        "f_1e-300": dict(f_hz=1e-300),
        "tiny_shape_and_mass": dict(shape=tuple(1e-150 * np.asarray(m0.shape)), modal_mass=1e-296),
        "slope_1e300": dict(slope=tuple(np.full(len(x), 1e300))),
    }[kind]
    fields = {k: getattr(m0, k) for k in ("label", "f_hz", "zeta", "x", "shape", "slope")}
    fields["modal_mass"] = m0.modal_mass
    fields.update(change)
    return [CarbodyMode(**fields), modes[1]]


KEYS = {
    "bounce": "mode 1: shape",
    "pitch": "mode 1: shape",
    "millimetres": "mode 1: x",
    "wide": "mode 1: x",
    "not_normalised": "mode 1: shape",
    "f_1e200": "mode 1: f_hz",
    "shape_1e300": "mode 1: modal_mass",
    "mass_1e300": "mode 1: modal_mass",
    "mass_1e-300": "mode 1: modal_mass",
    "gap_1e-300": "mode 1: x",
    "zeta_1e300": "mode 1: zeta",
    "f_1e-300": "mode 1: f_hz",
    "tiny_shape_and_mass": "mode 1: modal_mass",
    "slope_1e300": "mode 1: slope",
    "repeated": "mode 2: shape",
}


@pytest.mark.parametrize("kind", sorted(KEYS))
def test_hostile_modal_file_is_one_line_naming_modes_and_the_key(capsys, tmp_path, kind):
    path = _toml(_case(kind), tmp_path / "m.toml")
    code, out, err = _cli(capsys, "comfort", "--speed", "250", "--modes", str(path))
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1
    assert err.startswith(f"railss: error: --modes = '{KEYS[kind]}'")
    if kind == "repeated":
        assert "repeats the shape of mode 1" in err
    assert "overflow" not in err
    assert "Traceback" not in err


def test_the_unchanged_template_is_accepted(capsys, tmp_path):
    # so that each hostile case above fails for its own key
    path = _toml(_beam_modes(), tmp_path / "m.toml")
    code, _out, err = _cli(capsys, "comfort", "--speed", "250", "--modes", str(path))
    assert code == 0, err


# ------------------------------------------------------------------ generated cases
def test_rigid_share_against_an_independent_integral():
    # the uniform beam's bending modes are orthogonal to 1 and x - L/2 (eq. 2, free-free): a
    # mode plus a rigid part c0 + c1 (x - L/2) has the rigid share ‖r‖² / (‖r‖² + ‖phi‖²),
    # the norms integrated here by Simpson's rule on a fine grid
    from scipy.integrate import simpson

    fine = np.linspace(0.0, L, 4001)
    phi = mode_shapes(BeamCarbody(2), L, fine, 2)[0]
    rng = np.random.default_rng(19)
    for _ in range(40):
        k, c0, c1 = rng.integers(2), rng.normal(), rng.normal() / L
        rigid = c0 + c1 * (fine - L / 2)
        r2, p2 = simpson(rigid**2, x=fine), simpson(phi[k] ** 2, x=fine)
        expected = r2 / (r2 + p2)
        got = modalcheck.rigid_share(fine, phi[k] + rigid, L)
        assert got == pytest.approx(expected, abs=1e-6)


def test_generated_modes_accepted_exactly_by_the_documented_rules():
    # random rigid parts, modal-mass factors and grid stretches of the beam's first mode: each
    # accepted iff its share, its mass factor and its span obey the documented tolerances
    # (computed here from the construction, not by railss); cases within 2 % of a limit skipped
    rng = np.random.default_rng(2019)
    base = _beam_modes()
    x0 = np.asarray(base[0].x)
    tried = refused = 0
    for _ in range(60):
        a = rng.choice([0.0, rng.uniform(0, 3)])
        u = rng.choice([0.0, rng.uniform(-2.5, 2.5)])
        stretch = rng.choice([1.0, rng.uniform(0.9, 1.1)])
        x = x0 * stretch
        phi = np.asarray(base[0].shape) + a
        # bounce is orthogonal to the stretched mode over its own grid, so the share is
        # ‖a‖² / ‖phi‖² (trapezoid, scale-free)
        share = np.trapezoid(np.full_like(x, a**2), x) / np.trapezoid(phi**2, x)
        implied = TABLE1.m_c / L * np.trapezoid(phi**2, x) * L / (x[-1] - x[0])
        mass = 10**u * implied
        span_ok = x[-1] <= L * (1 + modalcheck.GRID_TOL)
        full = x[-1] >= L * (1 - modalcheck.GRID_TOL)
        limit = modalcheck.RIGID_SHARE_FULL if full else modalcheck.RIGID_SHARE_PARTIAL
        log_off = abs(u)
        near = (
            abs(share - limit) < 0.02
            or abs(log_off - 1) < 0.02
            or abs(x[-1] / L - 1 - modalcheck.GRID_TOL) < 0.002
        )
        if near:
            continue
        ok = span_ok and share <= limit and log_off <= 1
        mode = CarbodyMode("m", 8.0, 0.01, tuple(x), tuple(phi), None, float(mass))
        tried += 1
        try:
            Vehicle(carbody=ModalCarbody((mode,), name="--modes"))
            accepted, exc = True, None
        except InputError as error:
            accepted, exc = False, error
            refused += 1
        if exc is not None:
            assert exc.name == "--modes"
            assert exc.value.startswith("mode 1: ")
        assert accepted == ok, (a, u, stretch, share, log_off)
    assert tried > 40
    assert 0 < refused < tried


def test_partial_grid_orthogonality_is_looser():
    # the beam's antisymmetric mode over the pivots' span is 67 % "rigid" there: accepted;
    # a rigid bounce over the same span is refused
    x = np.linspace(L / 2 - TABLE1.a_c, L / 2 + TABLE1.a_c, 60)
    modes = _beam_modes(2, x, masses=(2e4, 2e4))
    assert 0.5 < modalcheck.rigid_share(x, modes[1].shape, L) < modalcheck.RIGID_SHARE_PARTIAL
    Vehicle(carbody=ModalCarbody(tuple(modes)))
    bounce = CarbodyMode("b", 8.0, 0.01, tuple(x), tuple(np.ones_like(x)), None, 2.2e4)
    with pytest.raises(InputError, match="rigid bounce and pitch over its samples"):
        Vehicle(carbody=ModalCarbody((bounce,)))


# ------------------------------------------------------------------ one rule for the mode count
RULE = "must be a whole number from 0 to {n}, the modes of {owner}"


def test_mode_count_rule_is_one_and_the_same(capsys, tmp_path):
    # 13 modes (more than the beam's 12): accepted, all used by default; 14 asked: refused
    modes = _beam_modes(12)
    x = np.asarray(modes[0].x)
    phi13 = beam_modes(L, 13).shapes(L - x, 0)[0][12]  # the beam's 13th bending mode
    m13 = TABLE1.m_c / L * np.trapezoid(phi13**2, x)
    extra = CarbodyMode("b13", 400.0, 0.01, tuple(x), tuple(phi13), None, float(m13))
    path = _toml([*modes, extra], tmp_path / "m13.toml")
    code, out, err = _cli(capsys, "modes", "--modes", str(path), "--json")
    assert code == 0, err
    assert "b13" in out
    code, out, err = _cli(capsys, "comfort", "--speed", "250", "--modes", str(path))
    assert code == 0, err
    code, out, err = _cli(capsys, "comfort", "--speed", "250", "--modes", str(path),
                          "--bending", "14")  # fmt: skip
    assert code == 2
    assert RULE.format(n=13, owner="--modes") in err
    code, out, err = _cli(capsys, "comfort", "--speed", "250", "--bending", "13")
    assert code == 2
    assert RULE.format(n=12, owner="the beam") in err
    # the docs state the same rule, word for word
    for page in ("cli.rst", "own_vehicle.rst"):
        text = " ".join((DOCS / page).read_text().split())
        assert "must be a whole number from 0 to <limit>, the modes of <the beam | --modes>" in text


# ------------------------------------------------------------------ partial grids
def _partial(tmp_path):
    x = np.linspace(3.0, 23.0, 81)
    return _toml(_beam_modes(2, x, masses=(2.5e4, 2.5e4)), tmp_path / "part.toml")


def test_sweep_and_profile_on_a_partial_grid(capsys, tmp_path):
    path = _partial(tmp_path)
    code, out, err = _cli(
        capsys, "sweep", "--speed", "250", "--param", "k_zc", "--values", "5e5,6e5",
        "--modes", str(path), "--json",
    )  # fmt: skip
    assert code == 0, err
    v = Vehicle(carbody=ModalCarbody(tuple(_beam_modes(2, np.linspace(3, 23, 81), (2.5e4,) * 2))))
    prof = comfort_profile(v, 250.0, n_points=41)
    # the grid covers the samples only; the maximum lies on it and is no less than the points'
    assert prof.x_m[0] == pytest.approx(3.0)
    assert prof.x_m[-1] == pytest.approx(23.0)
    assert 3.0 <= prof.x_max <= 23.0
    assert prof.N_max >= np.max(prof.N_MV) - 1e-12
    rows = json.loads(out)["results"]
    assert rows
    assert all(3.0 <= r["x_max"] <= 23.0 for r in rows if r.get("x_max") is not None)


def test_actuator_outside_the_samples_is_named(capsys, tmp_path):
    path = _partial(tmp_path)
    k = tmp_path / "k.json"
    k.write_text('{"A": [], "B": [], "C": [], "D": [[-1000.0]], "inputs": ["v_centre"], '
                 '"outputs": ["F_x0"]}')  # fmt: skip
    code, out, err = _cli(capsys, "comfort", "--speed", "250", "--modes", str(path),
                          "--controller", str(k))  # fmt: skip
    assert code == 2
    assert out == ""
    assert "output F_x0" in err
    assert "x = 0 m" in err
    assert "--x" not in err
    with pytest.raises(InputError, match="equipment item 1': at x = 1 m lies outside"):
        Vehicle(
            carbody=ModalCarbody(tuple(_beam_modes(2, np.linspace(3, 23, 81), (2.5e4,) * 2))),
            equipment=(Equipment(500.0, 8.0, 0.1, 1.0),),
        )


# ------------------------------------------------------------------ unsymmetric labels
def test_mode_mostly_on_an_asymmetric_carbody_mode_is_unsymmetric():
    # the beam's modes 3 and 4 mixed: an asymmetric shape at 40 Hz beside the two bending modes
    x = np.linspace(0.0, L, 101)
    beam = Vehicle(carbody=BeamCarbody(4))
    phi = mode_shapes(beam.carbody, L, x, 4)[0]
    m = beam.modal_mass(4)
    mixed = CarbodyMode("mixed", 40.0, 0.01, tuple(x), tuple(phi[2] + 0.8 * phi[3]), None, m[2])
    v = Vehicle(carbody=ModalCarbody((*_beam_modes(2, x), mixed)))
    result = modal_analysis(v)
    coords = result.coordinates
    for mode in result:
        q = np.asarray(mode.shape)
        odd = q[coords.index("T_4")] ** 2
        rest = np.sum(q**2) - odd
        bogie = [("z_b1", "z_b2"), ("theta_b1", "theta_b2"), ("x_b1", "x_b2")]
        # the rule's measure: bogie pairs enter as (a ± b)², i.e. twice a² + b²
        rest += sum(q[coords.index(a)] ** 2 + q[coords.index(b)] ** 2 for a, b in bogie)
        share = odd / (odd + rest)
        if abs(share - UNSYMMETRIC_SHARE) > 0.02:
            assert (mode.symmetry == "unsymmetric") == (share >= UNSYMMETRIC_SHARE), mode
    labels = {mode.label: mode.symmetry for mode in result}
    assert labels["mixed"] == "unsymmetric"
    # symmetric carbodies never give the new label (so the golden outputs stand)
    for vehicle in (TABLE1, beam):
        assert "unsymmetric" not in {mode.symmetry for mode in modal_analysis(vehicle)}


def test_docs_state_the_modal_rules():
    text = " ".join((DOCS / "own_vehicle.rst").read_text().split())
    for name in ("RIGID_SHARE_FULL", "RIGID_SHARE_PARTIAL", "MASS_FACTOR", "GRID_TOL"):
        assert name in text
    assert re.search(r"unsymmetric", text)
