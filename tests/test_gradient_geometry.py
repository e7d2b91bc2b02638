"""Exact gradients with respect to an equipment item's position and the link heights.

Expected values come from central differences of the value routes
(``comfort``, whose covariance is tested against the direct integral
elsewhere) and of the assembled matrices of ``physical_model``; the
optimiser is judged against a brute-force grid of ``comfort`` values.
"""

import json

import numpy as np
import pytest

import railss
from railss.active.controllers import skyhook
from railss.errors import InputError
from railss.model.eom import physical_model
from railss.model.tangents import link_height_derivatives
from railss.ride.comfort_index import comfort
from railss.vehicle.carbody import mode_shapes
from railss.vehicle.equipment import Equipment, parameter_value
from railss.vehicle.modaldata import CarbodyMode, ModalCarbody
from railss.vehicle.params import Vehicle

SPEEDS = [120.0, 280.0]
X = [0.0, 26.4]  # the carbody ends; the named points are added below
# one item off the centre (the full form), one at L/2 (the ± split on the value route)
V = Vehicle(equipment=(Equipment(1200.0, 8.0, 0.1, 8.0), Equipment(800.0, 9.0, 0.15, 13.2)))
NAMES = ["eq1_x", "eq2_x", "h_c", "h_b"]


def _values(vehicle, controller):
    kw = dict(controller=controller, suspension=True)
    r = comfort(vehicle, SPEEDS, at=["front", "centre", "rear"], profile=True, **kw)
    r2 = comfort(vehicle, SPEEDS, x=X, controller=controller)
    n = np.array([row.N_MV for row in (*r.rows, *r2.rows)])
    return n, np.array([p.N_max for p in r.profile]), np.array([s.rms for s in r.suspension])


@pytest.mark.parametrize("controller", [None, skyhook(2e4)], ids=["passive", "skyhook"])
def test_geometric_gradients_against_central_differences(controller):
    kw = dict(controller=controller, gradient=NAMES)
    r = comfort(V, SPEEDS, at=["front", "centre", "rear"], profile=True, suspension=True, **kw)
    r2 = comfort(V, SPEEDS, x=X, **kw)
    rows = (*r.rows, *r2.rows)
    scale = max(row.N_MV for row in rows)
    for name in NAMES:
        p = parameter_value(V, name)
        h = 1e-4 * p
        up, down = (_values(V.replace(**{name: p + s * h}), controller) for s in (1, -1))
        fd = [(a - b) / (2 * h) for a, b in zip(up, down, strict=True)]
        exact = np.array([row.gradient[name] for row in rows])
        # 1e-6 of N_MV per relative step of the parameter, at the points and ends
        assert np.abs((exact - fd[0]) * p).max() < 1e-6 * scale, name
        prof = np.array([row.gradient[name] for row in r.profile])
        assert np.abs((prof - fd[1]) * p).max() < 1e-6 * scale, name  # Danskin
        susp = np.array([row.gradient[name] for row in r.suspension])
        rms = np.array([row.rms for row in r.suspension])
        # every suspension output, Q_ratio with its static share moving with x
        assert np.abs((susp - fd[2]) * p / rms).max() < 1e-6, name


def _modal_vehicle():
    """The beam's two bending modes given as modal data (sampled on 101 points)."""
    beam, x = Vehicle(), np.linspace(0.0, 26.4, 101)
    phi = mode_shapes(beam.carbody, beam.L, x, 2)[0]
    freqs, masses = beam.bending_frequencies(2), beam.modal_mass(2)
    modes = tuple(
        CarbodyMode(f"b{k + 1}", freqs[k], 0.01, tuple(x), tuple(phi[k]), None, masses[k])
        for k in range(2)
    )
    return Vehicle(carbody=ModalCarbody(modes), equipment=(Equipment(1000.0, 8.0, 0.1, 8.1),))


@pytest.mark.parametrize("case", ["rigid", "modal data"])
def test_geometric_gradients_rigid_and_modal_carbodies(case):
    v = _modal_vehicle() if case == "modal data" else V
    models = "rigid" if case == "rigid" else "flexible"
    names = ["eq1_x", "h_c", "h_b"]
    r = comfort(v, [200.0], models=models, gradient=names)
    for name in names:
        p = parameter_value(v, name)
        h = 1e-4 * p
        up, down = (
            comfort(v.replace(**{name: p + s * h}), [200.0], models=models) for s in (1, -1)
        )
        fd = np.array(
            [(a.N_MV - b.N_MV) / (2 * h) for a, b in zip(up.rows, down.rows, strict=True)]
        )
        exact = np.array([row.gradient[name] for row in r.rows])
        # 1e-6 of N_MV per relative step of the parameter
        assert np.abs((exact - fd) * p).max() < 1e-6 * max(row.N_MV for row in r.rows), name


@pytest.mark.parametrize("name", ["h_c", "h_b"])
def test_link_height_unit_derivative_against_assembled_matrices(name):
    v, h = Vehicle(), 1e-6
    up, down = (physical_model(v.replace(**{name: getattr(v, name) + s * h})) for s in (1, -1))
    dK = link_height_derivatives(v, 2, name) * v.k_xc
    fd = (up.K - down.K) / (2 * h)  # K is quadratic in h: central differences are exact
    assert np.abs(dK - fd).max() < 1e-7 * np.abs(up.K).max()
    assert np.abs(dK).max() > 0
    np.testing.assert_array_equal(up.R, down.R)  # the track inputs do not move


def test_the_rest_of_the_geometry_is_refused_with_its_reason():
    for name, why in (("a_c", "delays of eq. \\(6\\)"), ("a_b", "delays"), ("L", "beam modes")):
        with pytest.raises(InputError, match=why):
            comfort(None, 200.0, gradient=[name])
        with pytest.raises(InputError, match=why):
            railss.optimize(None, params={name: (1.0, 30.0)}, speeds_kmh=[200.0])
    with pytest.raises(InputError, match="the vehicle has 0"):
        comfort(None, 200.0, gradient=["eq1_x"])


def test_optimising_the_position_moves_the_absorber_to_the_centre():
    # judged at the centre, the first bending mode's antinode (x = L/2 = 13.2 m)
    speeds = [150.0, 200.0, 250.0, 300.0]
    v0 = Vehicle()

    def at(x):
        return v0.replace(equipment=(Equipment(1000.0, 8.0, 0.1, x),))

    res = railss.optimize(
        at(8.0), params={"eq1_x": (4.0, 22.0)}, speeds_kmh=speeds, region="points", at=["centre"]
    )
    x = res.parameters["eq1_x"]
    assert abs(x - v0.L / 2) < abs(8.0 - v0.L / 2) / 5

    def worst(x):
        return max(r.N_MV for r in comfort(at(x), speeds, at=["centre"]))

    grid = min(worst(x) for x in np.linspace(4.0, 22.0, 10))
    assert res.objective <= grid + 1e-9
    assert res.objective == pytest.approx(worst(x), rel=1e-9)


def test_cli_gradient_of_an_item_position(capsys):
    from railss.cli.main import main

    argv = ["comfort", "--speed", "250", "--equipment", "1000:8:0.1:8", "--gradient", "eq1_x"]
    assert main([*argv, "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["results"]
    # the same derivative as the API (tested against central differences above)
    api = comfort(Vehicle(equipment=(Equipment(1000.0, 8.0, 0.1, 8.0),)), 250.0, gradient=["eq1_x"])
    assert [r["gradient"]["eq1_x"] for r in rows] == pytest.approx(
        [r.gradient["eq1_x"] for r in api.rows], rel=1e-12
    )
    assert main(["comfort", "--speed", "250", "--gradient", "a_b"]) == 2
    out = capsys.readouterr()
    assert out.out == ""
    assert out.err.count("\n") == 1
    assert "delays of eq. (6)" in out.err
