"""Suspended equipment (railss.vehicle.equipment): against an assembly of the tests' own.

The reference model below is built in this file from the paper alone: the
free-free beam of eqs. (2)-(5) (its roots, shapes and modal integrals by
quadrature), the energy of the suspension elements of eqs. (8)-(14) as
written in the model notes (section 2: every element ``k (relative
displacement)²``, x_b positive forward), and each item's mount
``k_e/2 (z_e - w(x_e))²`` with ``k_e = m (2πf)²`` and ``c_e = 2ζm(2πf)``.  It
shares no code with railss's route (no railss function builds any of its
matrices); only coordinate-free quantities are compared: the eigenvalues and
the accelerations at carbody points per unit track displacement.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

import railss
from railss.active.controllers import skyhook
from railss.active.plant import actuated_model
from railss.cli.main import main
from railss.covariance.spectral import spectral_model
from railss.errors import InputError, ParameterError
from railss.model.assembly import geometry_units
from railss.model.eom import physical_model
from railss.model.modal import modal_analysis
from railss.model.mounts import equipment_derivatives
from railss.model.poles import split_blocks
from railss.ride.comfort_index import comfort
from railss.vehicle.carbody import carbody_shape, write_modal_file
from railss.vehicle.equipment import (
    Equipment,
    equipment_parameters,
    parameter_value,
    static_axle_loads,
)
from railss.vehicle.modaldata import read_modal_file
from railss.vehicle.paramfile import read_vehicle, write_vehicle
from railss.vehicle.params import Vehicle

CENTRE = 13.2  # L/2 at Table 1
ITEMS = (Equipment(2000.0, 8.0, 0.1, CENTRE), Equipment(600.0, 12.0, 0.05, 5.0))


# ------------------------------------------------------- the tests' own model
def _beam(v: Vehicle, n: int):
    """Free-free beam modes of eqs. (2)-(4): X_n(ξ), X_n'(ξ) (ξ from the rear end), m_n, k_n."""
    # eq. (4): the n-th root lies within 0.1 of (n + 1/2) π
    roots = [brentq(lambda b: math.cos(b) * math.cosh(b) - 1, (k + 0.5) * math.pi - 0.1,
                    (k + 0.5) * math.pi + 0.1, xtol=1e-15) for k in range(1, n + 1)]  # fmt: skip
    out = []
    for bl in roots:
        b, L = bl / v.L, v.L
        r = (math.sin(bl) - math.sinh(bl)) / (math.cos(bl) - math.cosh(bl))

        def X(xi, b=b, r=r):
            return np.sin(b * xi) + np.sinh(b * xi) - r * (np.cos(b * xi) + np.cosh(b * xi))

        def dX(xi, b=b, r=r):
            return b * (np.cos(b * xi) + np.cosh(b * xi) - r * (-np.sin(b * xi) + np.sinh(b * xi)))

        def d2X(xi, b=b, r=r):
            sx, shx, cx, chx = np.sin(b * xi), np.sinh(b * xi), np.cos(b * xi), np.cosh(b * xi)
            return b * b * (-sx + shx - r * (-cx + chx))

        m = v.m_c / L * quad(lambda t: X(t) ** 2, 0, L, epsabs=0, epsrel=1e-13, limit=200)[0]
        k = v.EI * quad(lambda t: d2X(t) ** 2, 0, L, epsabs=0, epsrel=1e-13, limit=200)[0]
        out.append((X, dX, m, k))
    return out


def reference(v: Vehicle, flexible: bool = True, actuators: bool = False):
    """M, C, K, R, P (and Bf) from the energy; coordinates of this file's own choosing.

    q = [z_c, θ_c, T..., z_b1, θ_b1, x_b1 (forward), z_b2, θ_b2, x_b2, z_e...].
    Returns the matrices and ``w(x)``: the row of the carbody deflection at x.
    """
    modes = _beam(v, 2) if flexible else []
    nc = 2 + len(modes)
    n = nc + 6 + len(v.equipment)

    def w(x):  # deflection at x from the front end: eq. (1) with xi = L - x, s = L/2 - x
        row = np.zeros(n)
        row[0], row[1] = 1.0, v.L / 2 - x
        for i, (X, _, _, _) in enumerate(modes):
            row[2 + i] = X(v.L - x)
        return row

    def slope(x):  # dw/ds, nose-up
        row = np.zeros(n)
        row[1] = 1.0
        for i, (_, dX, _, _) in enumerate(modes):
            row[2 + i] = dX(v.L - x)  # d/ds X(L/2 + s)
        return row

    M, C, K = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
    R, P = np.zeros((n, 4)), np.zeros((n, 4))
    mass = [v.m_c, v.J_c] + [m for *_, m, _ in modes] + [v.m_b, v.J_b, v.m_b] * 2
    mass += [e.mass for e in v.equipment]
    M[np.diag_indices(n)] = mass
    for i, (*_, m, k) in enumerate(modes):
        K[2 + i, 2 + i] += k
        C[2 + i, 2 + i] += 2 * v.zeta_s * math.sqrt(k * m)

    def element(kk, cc, g, axle=None):  # energy kk (g·q - eta)²: stiffness 2kk
        K[:] += 2 * kk * np.outer(g, g)
        C[:] += 2 * cc * np.outer(g, g)
        if axle is not None:
            R[:, axle] += 2 * kk * g
            P[:, axle] += 2 * cc * g

    pivots = (v.L / 2 - v.a_c, v.L / 2 + v.a_c)  # bogie 1 in front
    for i, xp in enumerate(pivots):
        zb, tb, xb = (np.eye(n)[nc + 3 * i + d] for d in range(3))
        element(v.k_zc, v.c_zc, w(xp) - zb)
        element(v.k_thc, v.c_thc, slope(xp) - tb)
        element(v.k_xc, v.c_xc, xb - v.h_b * tb - v.h_c * slope(xp))
        element(v.k_zb, v.c_zb, zb + v.a_b * tb, axle=2 * i)
        element(v.k_zb, v.c_zb, zb - v.a_b * tb, axle=2 * i + 1)
    for j, e in enumerate(v.equipment):
        g = np.eye(n)[nc + 6 + j] - w(e.x)
        om = 2 * math.pi * e.frequency_hz
        K += e.mass * om**2 * np.outer(g, g)
        C += 2 * e.zeta * e.mass * om * np.outer(g, g)
    Bf = None
    if actuators:  # F_sec1, F_sec2: up on the carbody at the pivot, down on the bogie
        Bf = np.stack([w(pivots[i]) - np.eye(n)[nc + 3 * i] for i in range(2)], axis=1)
    return M, C, K, R, P, Bf, w


def _poles(M, C, K):
    n = len(M)
    Mi = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Mi @ K, -Mi @ C]])
    return np.linalg.eigvals(A)


def _match(a, b):
    """Largest relative distance of each pole of a to its nearest one of b (and equal counts)."""
    assert len(a) == len(b)
    return max(np.min(np.abs(b - p)) / abs(p) for p in a)


def _point_response(v, M, C, K, R, P, w, xs, omega):
    """Accelerations at carbody points per unit displacement under each axle: (nω, len(xs), 4)."""
    rows = np.array([w(x) for x in xs])
    out = []
    for om in omega:
        q = np.linalg.solve(K + 1j * om * C - om**2 * M, R + 1j * om * P)
        out.append(-(om**2) * rows @ q)
    return np.array(out)


OMEGA = 2 * np.pi * np.array([0.5, 1.1, 3.0, 6.9, 8.0, 9.4, 14.0, 22.2, 40.0])
POINTS = (0.0, 3.7, 9.0, CENTRE, 22.7, 26.4)


def _railss_response(v, model, xs, omega):
    """railss's main route: poles and residues (± split where exact) through eq. (1) at x."""
    sm = spectral_model(v, model)
    H = sm.H(1j * omega)  # (nω, 4, nc) carbody-coordinate accelerations
    phi = carbody_shape(v, xs, sm.n_carbody - 2)
    return np.einsum("pc,wjc->wpj", phi, H)


@pytest.mark.parametrize(
    ("items", "split"),
    [((ITEMS[0],), 2), (ITEMS, 1), ((Equipment(900.0, 9.0, 0.0, 26.4),), 1)],
    ids=["centre", "centre+off-centre", "rear-end-undamped-mount"],
)
def test_flexible_against_own_assembly(items, split):
    v = Vehicle(equipment=items)
    # the ± split is kept for an item at the centre only (railss.model.poles)
    assert len(split_blocks(geometry_units(v, 2))) == split
    M, C, K, R, P, _, w = reference(v)
    lam = spectral_model(v).vehicle_poles[0]
    assert _match(lam, _poles(M, C, K)) < 1e-9
    ours = _point_response(v, M, C, K, R, P, w, POINTS, OMEGA)
    theirs = _railss_response(v, "flexible", POINTS, OMEGA)
    assert np.max(np.abs(theirs - ours)) < 1e-8 * np.max(np.abs(ours))
    # the item's own acceleration, from railss's physical model
    eom = physical_model(v)
    q = eom.frequency_response(OMEGA)[:, -len(items) :, :]
    ref = []
    for om in OMEGA:
        q_ref = np.linalg.solve(K + 1j * om * C - om**2 * M, R + 1j * om * P)
        ref.append(-(om**2) * q_ref[-len(items) :])
    np.testing.assert_allclose(-(OMEGA**2)[:, None, None] * q, np.array(ref), rtol=1e-8, atol=1e-14)


def test_rigid_model_against_own_assembly():
    v = Vehicle(equipment=ITEMS)
    M, C, K, R, P, _, w = reference(v, flexible=False)
    assert _match(spectral_model(v, "rigid").vehicle_poles[0], _poles(M, C, K)) < 1e-9
    ours = _point_response(v, M, C, K, R, P, w, POINTS, OMEGA)
    theirs = _railss_response(v, "rigid", POINTS, OMEGA)
    assert np.max(np.abs(theirs - ours)) < 1e-8 * np.max(np.abs(ours))
    # modal_analysis: one mode per DOF, the same frequencies as the eigenvalues
    f_ref = np.sort(np.abs(_poles(M, C, K)[_poles(M, C, K).imag > 0])) / (2 * np.pi)
    f = modal_analysis(v, "rigid").frequencies_hz
    complex_ = [m for m in modal_analysis(v, "rigid").modes if m.damping_ratio < 1]
    assert len(f) == 10
    assert len(complex_) == len(f_ref)
    np.testing.assert_allclose(sorted(m.frequency_hz for m in complex_), f_ref, rtol=1e-9)


def test_modal_data_carbody_against_own_assembly(tmp_path):
    # the beam written as modal data (splines between 201 samples) and read back
    path = tmp_path / "beam.toml"
    write_modal_file(Vehicle(), path)
    v = Vehicle(carbody=read_modal_file(path), equipment=ITEMS)
    M, C, K, R, P, _, w = reference(v)
    assert _match(spectral_model(v).vehicle_poles[0], _poles(M, C, K)) < 1e-6
    ours = _point_response(v, M, C, K, R, P, w, POINTS, OMEGA)
    theirs = _railss_response(v, "flexible", POINTS, OMEGA)
    assert np.max(np.abs(theirs - ours)) < 1e-6 * np.max(np.abs(ours))


def test_actuators_with_equipment_against_own_assembly():
    v = Vehicle(equipment=ITEMS)
    M, C, K, _, _, Bf, w = reference(v, actuators=True)
    eom = actuated_model(v)
    assert eom.force_names[:2] == ("F_sec1", "F_sec2")
    q = eom.force_response(OMEGA)  # railss coordinates: map to points
    phi = carbody_shape(v, POINTS, 2)
    theirs = -(OMEGA**2)[:, None, None] * np.einsum("pc,wcf->wpf", phi, q[:, :4, :2])
    rows = np.array([w(x) for x in POINTS])
    ours = np.array(
        [-(om**2) * rows @ np.linalg.solve(K + 1j * om * C - om**2 * M, Bf) for om in OMEGA]
    )
    assert np.max(np.abs(theirs - ours)) < 1e-8 * np.max(np.abs(ours))
    # and a skyhook in the loop: comfort runs and differs from the passive vehicle
    sky = comfort(v, 200, controller=skyhook(2e4), at="centre").rows[0].N_MV
    assert sky < comfort(v, 200, at="centre").rows[0].N_MV


# ------------------------------------------------------------------ physics
def _absorber(mu: float = 0.05) -> Equipment:
    """Den Hartog's tuning for the first bending mode, seen at the centre (mass ratio mu)."""
    v = Vehicle()
    f_b = modal_analysis(v).find("first bending")[0].frequency_hz
    x2 = carbody_shape(v, [CENTRE])[0, 2]  # the mode's deflection at the centre
    mass = mu * v.modal_mass()[0] / x2**2  # mu of the mode's effective mass there
    return Equipment(mass, f_b / (1 + mu), math.sqrt(3 * mu / (8 * (1 + mu) ** 3)), CENTRE)


def test_tuned_absorber_at_centre_reduces_centre_nmv():
    item = _absorber()
    speeds = [270.0, 300.0]  # the centre is dominated by first bending here
    bare = np.array([r.N_MV for r in comfort(Vehicle(), speeds, at="centre").rows])
    tuned = np.array(
        [r.N_MV for r in comfort(Vehicle(equipment=(item,)), speeds, at="centre").rows]
    )
    # the same mass fixed rigidly (100 Hz mounts) does not help: the tuning does
    rigid = dataclasses.replace(item, frequency_hz=100.0)
    fixed = np.array(
        [r.N_MV for r in comfort(Vehicle(equipment=(rigid,)), speeds, at="centre").rows]
    )
    assert np.all(tuned < 0.8 * bare), (tuned, bare)
    assert np.all(tuned < 0.8 * fixed), (tuned, fixed)
    # the first-bending peak of the centre's response falls by more than half
    f = np.linspace(6.0, 10.0, 401)
    peak = [
        np.abs(_railss_response(u, "flexible", [CENTRE], 2 * np.pi * f)).max()
        for u in (Vehicle(), Vehicle(equipment=(item,)))
    ]
    assert peak[1] < 0.5 * peak[0]


def test_vanishing_mass_recovers_the_bare_vehicle():
    # 1e-7 kg: a relative change of order 1e-7 / 34000 amplified by the mount's resonance
    v = Vehicle(equipment=(Equipment(1e-7, 8.0, 0.1, 7.0), Equipment(1e-7, 5.0, 0.2, CENTRE)))
    speeds = [80.0, 200.0, 300.0]
    for model in ("flexible", "rigid"):
        a = comfort(Vehicle(), speeds, models=model, x=list(POINTS)).rows
        b = comfort(v, speeds, models=model, x=list(POINTS)).rows
        np.testing.assert_allclose([r.N_MV for r in b], [r.N_MV for r in a], rtol=1e-10)
    # the modes: the bare vehicle's, and one per item at its own mount frequency
    bare, loaded = modal_analysis(Vehicle()), modal_analysis(v)
    own = [m for m in loaded.modes if m.label.startswith("equipment")]
    assert sorted(m.label for m in own) == ["equipment 1", "equipment 2"]
    np.testing.assert_allclose(sorted(m.frequency_hz for m in own), [5.0, 8.0], rtol=1e-9)
    rest = [m.frequency_hz for m in loaded.modes if not m.label.startswith("equipment")]
    np.testing.assert_allclose(rest, bare.frequencies_hz, rtol=1e-9)


def test_time_domain_agrees_with_spectral_with_an_item():
    v = Vehicle(equipment=ITEMS)
    run = railss.simulate(v, 200, duration=300.0, seed=7)
    ref = comfort(v, 200).rows
    np.testing.assert_allclose(run.N_MV_spectral, [r.N_MV for r in ref], rtol=1e-12)
    # within 4 predicted standard deviations of the estimate (railss.timedomain.scatter)
    err = run.N_MV_time / run.N_MV_spectral - 1
    assert np.all(np.abs(err) < 4 * run.cv_time), (err, run.cv_time)


def test_methods_and_sweep_agree():
    v = Vehicle(equipment=ITEMS)
    rows = {m: [r.N_MV for r in comfort(v, [120, 280], method=m).rows]
            for m in ("covariance", "lyapunov", "integral")}  # fmt: skip
    np.testing.assert_allclose(rows["lyapunov"], rows["covariance"], rtol=1e-8)
    np.testing.assert_allclose(rows["integral"], rows["covariance"], rtol=1e-6)
    # a sweep of the mounts (stacked preparation) against one vehicle at a time
    freqs, xs = [6.0, 9.0], [CENTRE, 20.0]
    sw = railss.sweep({"eq1_freq": freqs, "eq2_x": xs}, v, speeds_kmh=[250], models="flexible")
    got = [r.N_MV for r in sw.rows]
    want = [r.N_MV for f in freqs for x in xs
            for r in comfort(v.replace(eq1_freq=f, eq2_x=x), 250).rows]  # fmt: skip
    np.testing.assert_allclose(got, want, rtol=1e-10)


# ----------------------------------------------------- parameters and matrices
@pytest.mark.parametrize("name", ["eq1_mass", "eq1_freq", "eq1_zeta", "eq2_x", "eq2_mass"])
@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_matrix_derivatives_against_central_differences(name, model):
    v = Vehicle(equipment=ITEMS)
    d = equipment_derivatives(v, name, model)
    p = parameter_value(v, name)
    h = 1e-5 * max(abs(p), 1.0)
    up = physical_model(v.replace(**{name: p + h}), model)
    dn = physical_model(v.replace(**{name: p - h}), model)
    for key, dX in (("M", d.dM), ("C", d.dC), ("K", d.dK), ("R", d.dR), ("P", d.dP)):
        fd = (getattr(up, key) - getattr(dn, key)) / (2 * h)
        scale = max(np.abs(fd).max(), np.abs(dX).max(), 1e-300)
        assert np.abs(fd - dX).max() <= 1e-6 * scale, key


def test_parameters_by_name():
    v = Vehicle(equipment=ITEMS)
    assert parameter_value(v, "eq2_freq") == 12.0
    assert parameter_value(v, "k_zc") == 0.6e6
    assert v.replace(eq1_freq=7.5).equipment[0].frequency_hz == 7.5
    assert v.replace(eq1_freq=7.5).equipment[1] == ITEMS[1]
    assert list(equipment_parameters(v)) == [f"eq{i}_{f}" for i in (1, 2)
                                             for f in ("mass", "freq", "zeta", "x")]  # fmt: skip
    assert hash(v) == hash(Vehicle(equipment=list(ITEMS)))  # a list becomes a tuple
    with pytest.raises(dataclasses.FrozenInstanceError):
        v.equipment[0].mass = 1.0  # type: ignore[misc]
    for bad, pattern in [
        (dict(eq3_mass=1.0), r"eq3_mass = 1.0: names equipment item 3: the vehicle has 2"),
        (dict(eq1_mass=0.0), r"eq1_mass = 0.0: must be > 0"),
        (dict(eq1_mass=40000.0), r"eq1_mass = 40000.0: must be <= the carbody mass"),
        (dict(eq1_freq=0.0), r"eq1_freq = 0.0: must lie between 0.1 and 100 Hz"),
        (dict(eq2_zeta=-0.1), r"eq2_zeta = -0.1: must satisfy 0 <= zeta"),
        (dict(eq2_x=26.5), r"eq2_x = 26.5: must satisfy 0 <= x <= L"),
        (dict(eq1_x=math.nan), r"eq1_x"),
        (dict(eq1_foo=1.0), r"eq1_foo = 1.0: is not a parameter"),
    ]:
        with pytest.raises(ParameterError, match=pattern):
            v.replace(**bad)
    with pytest.raises(ParameterError, match=r"eq2_mass.*in all"):
        Vehicle(equipment=(Equipment(20000, 8, 0.1, 3), Equipment(20000, 8, 0.1, 5)))
    with pytest.raises(ParameterError, match="equipment"):
        Vehicle(equipment=Equipment(1, 8, 0.1, 3))
    with pytest.raises(InputError, match="equipment"):
        railss.model.pm.symmetric_model(v)


def test_static_axle_loads_by_statics():
    g = 9.81
    v = Vehicle(equipment=(Equipment(3000.0, 8, 0.1, 2.0), Equipment(1000.0, 8, 0.1, 20.0)))
    Q = np.array(static_axle_loads(v))
    # the paper's (m_c/2 + m_b) g/2 without equipment
    np.testing.assert_allclose(static_axle_loads(Vehicle()), [(34000 / 2 + 3200) * g / 2] * 4)
    # vertical balance and moments about the carbody centre (s ahead of it)
    assert Q.sum() == pytest.approx((v.m_c + 2 * v.m_b + 4000.0) * g, rel=1e-14)
    s_axle = np.array([v.a_c + v.a_b, v.a_c - v.a_b, -v.a_c + v.a_b, -v.a_c - v.a_b])
    moment = 3000.0 * g * (v.L / 2 - 2.0) + 1000.0 * g * (v.L / 2 - 20.0)
    assert Q @ s_axle == pytest.approx(moment, rel=1e-12)
    assert Q[0] == Q[1]  # the pivot is at the bogie's centre
    assert Q[2] == Q[3]


# ------------------------------------------------------------ files and CLI
def test_parameter_file_round_trip(tmp_path):
    v = Vehicle(EI=2.5e9, equipment=ITEMS)
    path = tmp_path / "v.toml"
    write_vehicle(v, path)
    assert "[[equipment]]" in path.read_text()
    assert read_vehicle(path) == v
    bad = tmp_path / "bad.toml"
    bad.write_text("[[equipment]]\nmass = 100.0\nfrequency_hz = 8.0\nzeta = 0.1\nx = 40.0\n")
    with pytest.raises(InputError, match=r"equipment\[1\]\.x = 40.0: must satisfy 0 <= x <= L"):
        read_vehicle(bad)
    bad.write_text("[[equipment]]\nmass = 100.0\nfrequency_hz = 8.0\nx = 4.0\n")
    with pytest.raises(InputError, match=r"equipment\[1\]\.zeta = None: missing"):
        read_vehicle(bad)


def test_cli_equipment(capsys, tmp_path):
    args = ["--speed", "250", "--at", "centre", "--json"]
    assert main(["comfort", *args]) == 0
    bare = json.loads(capsys.readouterr().out)
    item = _absorber()
    text = f"{item.mass!r}:{item.frequency_hz!r}:{item.zeta!r}:{item.x!r}"
    assert main(["comfort", *args, "--equipment", text]) == 0
    tuned = json.loads(capsys.readouterr().out)
    want = comfort(Vehicle(equipment=(item,)), 250, at="centre").rows[0].N_MV
    key = next(k for k in ("rows", "results") if k in tuned)
    assert tuned[key][0]["N_MV"] == pytest.approx(want, rel=1e-12)
    assert tuned[key][0]["N_MV"] < bare[key][0]["N_MV"]
    # railss params writes the items back; --params reads them
    out = tmp_path / "v.toml"
    assert main(["params", "--equipment", text, "--equipment", "500:12:0.05:5", "--write",
                 str(out), "--json"]) == 0  # fmt: skip
    doc = json.loads(capsys.readouterr().out)
    assert [e["x"] for e in doc["equipment"]] == [item.x, 5.0]
    assert read_vehicle(out).equipment == (item, Equipment(500, 12, 0.05, 5))
    assert main(["modes", "--params", str(out), "--set", "eq2_freq=14"]) == 0
    assert "equipment 2" in capsys.readouterr().out
    for bad, message in [
        ("3000:8:0.1", "--equipment = '3000:8:0.1': must be MASS:FREQ_HZ:ZETA:X"),
        ("3000:8:0.1:30", "--equipment = '3000:8:0.1:30': must satisfy 0 <= x <= L"),
        ("3000:0:0.1:3", "--equipment = '3000:0:0.1:3': frequency_hz must lie between"),
    ]:
        assert main(["comfort", "--speed", "200", "--equipment", bad]) == 2
        captured = capsys.readouterr()
        assert captured.out == ""
        assert message in captured.err
        assert len(captured.err.strip().splitlines()) == 1


def test_sweep_of_length_or_mass_checks_the_items():
    # an item beyond a shortened carbody, or heavier than a lightened one, fails its case
    v = Vehicle(equipment=(Equipment(2000.0, 8.0, 0.1, 25.0),))
    sw = railss.sweep({"L": [24.0, 26.4], "m_c": [1500.0, 34000.0]}, v, models="flexible")
    assert [f.case for f in sw.failures] == [0, 1, 2]
    assert "eq1_x = 25.0: must satisfy 0 <= x <= L = 24 m" in sw.failures[1].error
    assert "eq1_mass = 2000.0: must be <= the carbody mass" in sw.failures[0].error


def test_gradients_with_equipment_against_central_differences():
    # railss.comfort(gradient=...) on an equipped vehicle, N_MV and Q_ratio (the static
    # load with the items' share), against central differences of the values themselves
    v = Vehicle(equipment=(_absorber(), ITEMS[1]))
    names = ["eq1_mass", "eq1_freq", "eq2_zeta", "eq2_x", "k_zc", "m_c"]
    res = comfort(v, 250, gradient=names, suspension=True, at="rear")
    q1 = next(s for s in res.suspension if s.name == "Q_ratio1")
    for name in names:
        p = parameter_value(v, name)
        h = 1e-4 * abs(p)
        up = comfort(v.replace(**{name: p + h}), 250, suspension=True, at="rear")
        dn = comfort(v.replace(**{name: p - h}), 250, suspension=True, at="rear")
        fd = (up.rows[0].N_MV - dn.rows[0].N_MV) / (2 * h)
        assert res.rows[0].gradient[name] == pytest.approx(fd, rel=1e-6, abs=1e-6 * h), name
        qu, qd = (next(s.rms for s in r.suspension if s.name == "Q_ratio1") for r in (up, dn))
        assert q1.gradient[name] == pytest.approx((qu - qd) / (2 * h), rel=1e-5), name
