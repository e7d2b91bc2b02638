"""New vehicles prepared fast: unit-matrix assembly, the ± split eigenproblems, stacked vehicles.

Each fast route is checked against an independent one: the ± split against the
full eigenproblem of the physical model (the generic route of SpectralModel,
LAPACK on the whole first-order matrix), the stacked vehicles against each
vehicle prepared alone, and a sweep through the stacked route against the same
sweep prepared vehicle by vehicle.
"""

import numpy as np
import pytest

from railss.covariance.batched import covariance_batch
from railss.covariance.spectral import SpectralModel, spectral_model
from railss.covariance.stacked import stack_covariances, stack_prepare
from railss.errors import InputError
from railss.model.assembly import geometry_units, suspension_values
from railss.model.eom import physical_model
from railss.model.poles import split_blocks, stack_poles
from railss.studies.sweep import sweep
from railss.vehicle.carbody import mode_shapes
from railss.vehicle.modaldata import BeamCarbody, CarbodyMode, ModalCarbody
from railss.vehicle.params import Vehicle

A = 1.08e-6  # Table 1's track constant, rad·m


def random_vehicles(n, seed=12):
    """Vehicles with suspension parameters, masses and EI within ±40 % of Table 1."""
    rng = np.random.default_rng(seed)
    base = Vehicle()
    names = ("k_zc", "c_zc", "k_zb", "c_zb", "k_xc", "c_thc", "m_c", "J_c", "m_b", "EI")
    return [
        base.replace(**{k: getattr(base, k) * rng.uniform(0.6, 1.4) for k in names})
        for _ in range(n)
    ]


def asymmetric_modal_carbody(vehicle):
    """The beam's two modes as modal data, the first made unsymmetric (an FE-like carbody)."""
    x = np.linspace(0.0, vehicle.L, 41)
    phi = mode_shapes(vehicle.carbody, vehicle.L, x, 2, upto=1)
    tilt = 0.2 * (x / vehicle.L - 0.5)  # a shape that is neither symmetric nor antisymmetric
    shapes = [phi[0, 0] + tilt, phi[0, 1]]
    slopes = [phi[1, 0] + 0.2 / vehicle.L, phi[1, 1]]
    modes = [
        CarbodyMode(f"mode {k + 1}", f, vehicle.zeta_s, tuple(x), tuple(s), tuple(d), m)
        for k, (s, d, f, m) in enumerate(
            zip(shapes, slopes, vehicle.bending_frequencies(2), vehicle.modal_mass(2), strict=True)
        )
    ]
    return vehicle.replace(carbody=ModalCarbody(tuple(modes)))


CARBODIES = {
    "table1": Vehicle(),
    "three bending modes": Vehicle(carbody=BeamCarbody(3)),  # ± systems of unequal size
    "four bending modes": Vehicle(carbody=BeamCarbody(4)),
    "modal, unsymmetric": asymmetric_modal_carbody(Vehicle()),
}


def full_route(vehicle, model):
    """SpectralModel whose poles come from the whole first-order matrix (no split)."""
    return SpectralModel(vehicle, model, "en12299", physical_model(vehicle, model))


@pytest.mark.parametrize("model", ["flexible", "rigid"])
@pytest.mark.parametrize("name", list(CARBODIES))
def test_split_route_equals_the_full_eigenproblem(name, model):
    for vehicle in [CARBODIES[name], *(v.replace(carbody=CARBODIES[name].carbody)
                                       for v in random_vehicles(3))]:  # fmt: skip
        fast, full = spectral_model(vehicle, model), full_route(vehicle, model)
        lam_f, lam_r = fast.vehicle_poles[0], full.vehicle_poles[0]
        # the same poles, each set in its own order
        np.testing.assert_allclose(np.sort_complex(lam_f), np.sort_complex(lam_r), rtol=1e-12)
        # the same residues: H_j(s) = Σ rho / (s - p) + D0 on the comfort band and beyond
        s = 2j * np.pi * np.logspace(-1, 2.5, 60)
        h_f, h_r = fast.H(s), full.H(s)
        assert np.max(np.abs(h_f - h_r)) <= 1e-12 * np.max(np.abs(h_r))
        # and the same covariance at three speeds
        V = np.array([60.0, 200.0, 350.0]) / 3.6
        S_f, S_r = covariance_batch(fast, V, A), covariance_batch(full, V, A)
        assert np.max(np.abs(S_f - S_r)) <= 1e-12 * np.max(np.abs(S_r))


def test_the_split_is_taken_exactly_where_the_carbody_is_symmetric():
    cases = [("table1", 2), ("three bending modes", 2), ("four bending modes", 2)]
    for name, blocks in [*cases, ("modal, unsymmetric", 1)]:
        v = CARBODIES[name]
        for nb in (v.carbody.count(), 0):
            expect = 2 if nb == 0 else blocks  # the rigid carbody always splits
            assert len(split_blocks(geometry_units(v, nb))) == expect, (name, nb)
    # the beam's split is eqs. (21)-(22): z_c, T_2 (and T_4) symmetric, theta_c, T_3 antisymmetric
    plus, minus = split_blocks(geometry_units(CARBODIES["four bending modes"], 4))
    assert plus.carbody.tolist() == [0, 2, 4]
    assert minus.carbody.tolist() == [1, 3, 5]


@pytest.mark.parametrize("name", list(CARBODIES))
def test_modal_values_equal_the_vehicles_own(name):
    vehicles = [v.replace(carbody=CARBODIES[name].carbody) for v in random_vehicles(4)]
    nb = vehicles[0].carbody.count()
    k, c, m = suspension_values(vehicles, nb)
    for i, v in enumerate(vehicles):
        np.testing.assert_allclose(k[i, 4:], v.modal_stiffness(nb), rtol=1e-15)
        np.testing.assert_allclose(c[i, 4:], v.modal_damping(nb), rtol=1e-15)
        np.testing.assert_allclose(m[i, 2 : 2 + nb], v.modal_mass(nb), rtol=1e-15)
        assert (k[i, 0], c[i, 3], m[i, 0], m[i, -2]) == (v.k_zc, v.c_zb, v.m_c, v.J_b)


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_stacked_vehicles_equal_each_vehicle_alone(model):
    base = random_vehicles(6)
    # two geometries (a_c differs), so the stack holds two groups
    vehicles = base + [v.replace(a_c=9.0) for v in base[:3]]
    stack = stack_prepare(vehicles, model)
    assert (stack.group >= 0).all()
    assert len(stack.tables) == 2  # vehicle 3 has real poles where the others have pairs
    idx = np.repeat(np.arange(len(vehicles)), 2)
    V = np.tile([120.0, 280.0], len(vehicles)) / 3.6
    S, done = stack_covariances(stack, idx, V, A)
    assert done.all()
    for i, v in enumerate(vehicles):
        ref = covariance_batch(spectral_model(v, model), V[2 * i : 2 * i + 2], A)
        got = S[2 * i : 2 * i + 2]
        assert np.max(np.abs(got - ref)) <= 1e-13 * np.max(np.abs(ref))
    # the poles of a stack are those of each vehicle alone
    nb = 2 if model == "flexible" else 0
    k, c, m = suspension_values(base, nb)
    poles = stack_poles(geometry_units(base[0], nb), k, c, m)
    for i, v in enumerate(base):
        one = stack_poles(geometry_units(v, nb), k[i : i + 1], c[i : i + 1], m[i : i + 1])
        np.testing.assert_allclose(poles.lam[i], one.lam[0], rtol=1e-13)


def test_stacked_route_leaves_unstable_vehicles_to_the_one_vehicle_path():
    # without the secondary vertical and pitch dampers the primary dampers c_zb damp
    # the rigid carbody's modes; without them too, a suspension mode is undamped
    base = Vehicle(c_zc=0.0, c_thc=0.0, zeta_s=0.0)
    vehicles = [base, base.replace(c_zb=0.0)]
    stack = stack_prepare(vehicles, "rigid")
    assert stack.group.tolist() == [0, -1]
    _, done = stack_covariances(stack, np.array([0, 1]), np.array([50.0, 50.0]), A)
    assert done.tolist() == [True, False]
    result = sweep({"c_zb": [0.0, base.c_zb]}, base, speeds_kmh=200.0)
    (failure,) = result.failures
    assert failure.case == 0
    with pytest.raises(InputError) as error:
        spectral_model(vehicles[1], "rigid")
    assert failure.error == str(error.value)  # the one-vehicle path's own message


def test_sweep_through_the_stacked_route_equals_vehicle_by_vehicle(monkeypatch):
    import railss.covariance.stacked as stacked
    import railss.studies.chunks as studies

    axes = {"EI": np.linspace(1.5e9, 9.5e9, 7), "k_zc": [0.45e6, 0.6e6]}
    speeds = [80.0, 200.0]
    fast = sweep(axes, speeds_kmh=speeds, index=["nmv", "sperling"])
    real = stacked.fill_stacked

    def nothing_stacked(spec, vehicles, *args):
        return real(spec, [], *args)  # every vehicle prepared alone

    monkeypatch.setattr(studies, "fill_stacked", nothing_stacked)
    slow = sweep(axes, speeds_kmh=speeds, index=["nmv", "sperling"])
    assert fast.errors == slow.errors == {}
    for name in ("N_MV", "a_w_rms", "N_max", "x_max"):
        np.testing.assert_allclose(getattr(fast, name), getattr(slow, name), rtol=1e-13)
    a, b = fast.index_values["sperling"], slow.index_values["sperling"]
    np.testing.assert_allclose(a, b, rtol=1e-13)
