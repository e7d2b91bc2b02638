"""comfort(index=...) and comfort_profile(index=...): every index exact, by its own weighting."""

import numpy as np
import pytest

from railss.engine import Engine
from railss.errors import InputError
from railss.model.eom import carbody_points, carbody_shape
from railss.ride.comfort_index import PHI_95, carbody_covariance, comfort
from railss.ride.comfort_profile import comfort_profile
from railss.ride.comfort_result import ComfortRow
from railss.standards.indices import INDICES
from railss.vehicle.params import Vehicle
from tests.conftest import perturbed_vehicle

ALL = ["nmv", "sperling", "iso2631-1", "iso2631-4", "vdv"]
T = 600.0


def _by_hand(vehicle, speed, model, weighting):
    """σ at the three named points from carbody_covariance and the mode shapes (phi Σ phiᵀ)."""
    x = np.array([xm for _, xm in carbody_points(vehicle)])
    phi = carbody_shape(vehicle, x, 2 if model == "flexible" else 0)
    S = carbody_covariance(vehicle, speed, model=model, standard=weighting)
    return np.sqrt(np.einsum("pa,ab,pb->p", phi, S, phi))


@pytest.mark.parametrize("vehicle", [Vehicle(), perturbed_vehicle(21)], ids=["table1", "random"])
def test_covariance_against_integral_for_every_index(vehicle):
    # the exact covariance method against the direct frequency integral (the reference of
    # eq. 29), each index through its own weighting, both models
    kw = {"models": "both", "index": ALL, "duration": T}
    cov = comfort(vehicle, [60.0, 250.0], **kw)
    ref = comfort(vehicle, [60.0, 250.0], method="integral", **kw)
    assert cov.indices == tuple(ALL)
    for a, b in zip(cov, ref, strict=True):
        assert (a.model, a.speed_kmh, a.point) == (b.model, b.speed_kmh, b.point)
        assert pytest.approx(b.N_MV, rel=1e-8) == a.N_MV
        assert set(a.indices) == set(ALL) - {"nmv"}
        for name in a.indices:
            assert a.indices[name] == pytest.approx(b.indices[name], rel=1e-8), name


def test_index_values_from_their_own_weighting():
    # formulas written out here (railss.standards.indices docstring): Wz = (2e4 σ_B²)^0.15,
    # a_w = σ (Wk, ISO Wb), VDV = (3T)^(1/4) σ_Wk; σ of each weighting by hand
    v = Vehicle()
    res = comfort(v, 200.0, index=["sperling", "iso2631-1", "iso2631-4"], duration=T)
    sB, sK, sW = (_by_hand(v, 200.0, "flexible", w) for w in ("sperling", "iso2631-1", "iso2631-4"))
    rows = res.rows
    np.testing.assert_allclose([r.indices["sperling"] for r in rows], (2e4 * sB**2) ** 0.15)
    np.testing.assert_allclose([r.indices["iso2631-1"] for r in rows], sK, rtol=1e-13)
    np.testing.assert_allclose([r.indices["iso2631-4"] for r in rows], sW, rtol=1e-13)
    np.testing.assert_allclose([r.indices["vdv"] for r in rows], (3 * T) ** 0.25 * sK)
    # the weightings differ, so the values are not one σ renamed
    assert np.all(np.abs(sK / sW - 1) > 1e-3)


def test_default_rows_are_todays_rows():
    # index="nmv": the rows N_MV = 6 Φ⁻¹(0.95) σ and a_w_rms = σ of the Wa·Wb weighting,
    # rebuilt here from carbody_covariance, with nothing else in them
    v = Vehicle()
    res = comfort(v, [120.0, 250.0], models="both")
    assert res == comfort(v, [120.0, 250.0], models="both", index="nmv")
    assert res.indices == ("nmv",)
    want = []
    for model in ("flexible", "rigid"):
        for speed in (120.0, 250.0):
            sigma = _by_hand(v, speed, model, "en12299")
            for (label, xm), s in zip(carbody_points(v), sigma, strict=True):
                want.append((speed, model, label, xm, 6 * PHI_95 * s, s))
    assert len(res.rows) == len(want)
    for r, w in zip(res.rows, want, strict=True):
        assert r.indices == {}
        assert (r.speed_kmh, r.model, r.point, r.x_m) == w[:4]
        assert pytest.approx(w[4], rel=1e-12) == r.N_MV
        assert r.a_w_rms == pytest.approx(w[5], rel=1e-12)
        assert r.to_dict() == dict(zip(res.columns, [*w[:4], r.N_MV, r.a_w_rms], strict=True))
    assert list(res.to_pandas().columns) == list(res.columns)
    assert "Wz" not in res.table()
    assert res.table().endswith("* critical point (largest N_MV) of each model and speed")


def test_rows_stay_hashable_and_comparable():
    row = comfort(index="sperling").rows[0]
    assert hash(row) == hash(ComfortRow(*[getattr(row, k) for k in ("speed_kmh", "model",
                                          "point", "x_m", "N_MV", "a_w_rms")]))  # fmt: skip
    assert row != ComfortRow(row.speed_kmh, row.model, row.point, row.x_m, row.N_MV, row.a_w_rms)


def test_critical_point_by_each_index():
    # The critical point is the largest value of that index.  At 90 km/h (flexible) N_MV
    # is largest at the centre but Wz and the Wk a_w at the rear (a scan of 20-300 km/h in
    # 10 km/h steps finds this and rigid 60 km/h: Wz at the front, N_MV at the rear);
    # the weightings rank the carbody modes differently (at 8 Hz: Wa·Wb 1.06, B_z 0.64).
    res = comfort(Vehicle(), [90.0, 250.0], index="nmv,sperling,iso2631-1")
    for name in ("nmv", "sperling", "iso2631-1"):
        crit = res.critical(name)
        assert len(crit) == 2
        for c in crit:
            same = res.select(model=c.model)
            same = [r for r in same if r.speed_kmh == c.speed_kmh]
            assert c.value(name) == max(r.value(name) for r in same)
    by = {n: [r.point for r in res.critical(n)] for n in ("nmv", "sperling", "iso2631-1")}
    assert by["nmv"][0] == "centre"
    assert by["sperling"][0] == "rear"
    assert by["iso2631-1"][0] == "rear"
    table = res.table()
    assert "Wz" in table
    assert "a_w_iso2631_1" in table
    centre_90 = next(line for line in table.splitlines() if " 90 " in line and "centre" in line)
    assert centre_90.count("*") == 1  # critical by N_MV only
    speeds, wz = res.values("flexible", "rear", "sperling")
    np.testing.assert_array_equal(speeds, [90.0, 250.0])
    assert wz.tolist() == [r.indices["sperling"] for r in res.select(point="rear")]


def test_json_columns_and_pandas():
    res = comfort(Vehicle(), 250.0, index=ALL, duration=T)
    cols = ("speed_kmh", "model", "point", "x_m", "N_MV", "a_w_rms")
    assert res.columns == (*cols, *(INDICES[n].column for n in ALL[1:]))
    assert res.columns[6:] == ("Wz", "a_w_iso2631_1", "a_w_iso2631_4", "VDV")
    row = res.to_dict()["results"][0]
    assert list(row) == list(res.columns)
    df = res.to_pandas()
    np.testing.assert_array_equal(df["Wz"], [r.indices["sperling"] for r in res.rows])
    assert "VDV over T = 600 s" in res.table()


def test_engine_gives_the_same_rows():
    kw = {"models": "both", "index": "sperling,iso2631-4", "duration": 60.0}
    serial = comfort(Vehicle(), [100.0, 200.0], **kw)
    spread = comfort(Vehicle(), [100.0, 200.0], engine=Engine(), **kw)
    assert spread == serial


@pytest.mark.parametrize("model", ["flexible", "rigid"])
def test_profile_of_each_index(model):
    # the profile of an index on the grid equals comfort() at those positions, and its
    # maximum is at least every grid value and is the index at x_max
    v = Vehicle()
    p = comfort_profile(v, 160.0, model=model, n_points=23, index=["sperling", "iso2631-1"])
    at = comfort(v, 160.0, models=model, x=p.x_m.tolist(), index=["sperling", "iso2631-1"])
    for name in ("sperling", "iso2631-1"):
        np.testing.assert_allclose(p.profile(name), [r.indices[name] for r in at], rtol=1e-12)
        x_max, top = p.maximum(name)
        assert top >= p.profile(name).max()
        again = comfort(v, 160.0, models=model, x=[x_max], index=name).rows[0].indices[name]
        assert again == pytest.approx(top, rel=1e-12)
    np.testing.assert_allclose(p.N_MV, [r.N_MV for r in at], rtol=1e-12)
    assert p.maximum() == (p.x_max, p.N_max)
    d = p.to_dict()
    assert set(d["indices"]) == {"Wz", "a_w_iso2631_1"}
    assert list(p.to_pandas().columns) == ["x_m", "N_MV", "Wz", "a_w_iso2631_1"]
    assert "maximum Wz" in p.table(step=5)
    assert "indices" not in comfort_profile(v, 160.0, model=model, n_points=5).to_dict()


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"index": "wz"}, "index"),
        ({"index": ""}, "index"),
        ({"index": []}, "index"),
        ({"index": "vdv"}, "duration"),
        ({"duration": 0.0}, "duration"),
        ({"duration": float("nan")}, "duration"),
        ({"duration": "600"}, "duration"),
    ],
)
def test_bad_index_or_duration(kwargs, name):
    for call in (comfort, comfort_profile):
        with pytest.raises(InputError) as info:
            call(Vehicle(), 200.0, **kwargs)
        assert info.value.name == name


def test_asking_for_an_index_not_computed():
    res = comfort(Vehicle(), 200.0)
    with pytest.raises(InputError, match="index"):
        res.critical("sperling")
    with pytest.raises(InputError, match="index"):
        res.rows[0].value("vdv")
    with pytest.raises(InputError, match="index"):
        comfort_profile(Vehicle(), 200.0, n_points=5).maximum("sperling")
