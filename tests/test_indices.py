"""Tests of railss.standards.indices (comfort indices from a weighted r.m.s. value)."""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pytest
from scipy import stats

from railss.covariance import band as bc
from railss.errors import InputError
from railss.model.eom import carbody_points, carbody_shape
from railss.ride.comfort_index import PHI_95, carbody_covariance, n_mv
from railss.standards import indices as ix
from railss.standards import weighting as wt
from railss.vehicle.params import Vehicle
from tests.conftest import perturbed_vehicle


def _sigmas(vehicle, cov, model):
    """r.m.s. at the three named points, sqrt(phi Σ phiᵀ)."""
    x = np.array([xm for _, xm in carbody_points(vehicle)])
    phi = carbody_shape(vehicle, x, 2 if model == "flexible" else 0)
    return np.sqrt(np.einsum("pa,ab,pb->p", phi, cov, phi))


def test_registry():
    assert tuple(ix.INDICES) == ("nmv", "sperling", "iso2631-1", "iso2631-4", "vdv")
    for name, index in ix.INDICES.items():
        assert index.name == name
        assert wt.check_standard(index.weighting) == index.weighting
        assert index.source
    assert ix.INDICES["nmv"].weighting == "en12299"
    assert ix.INDICES["sperling"].weighting == "sperling"
    assert ix.INDICES["vdv"].weighting == "iso2631-1"
    # the column names of the JSON rows
    cols = [i.column for i in ix.INDICES.values()]
    assert cols == ["N_MV", "Wz", "a_w_iso2631_1", "a_w_iso2631_4", "VDV"]


def test_formulas():
    sigma = np.array([0.01, 0.1, 0.3])
    # eq. (29) as comfort_index writes it (from the variance)
    np.testing.assert_allclose(ix.index_values("nmv", sigma), n_mv(sigma**2), rtol=1e-15)
    assert pytest.approx(PHI_95, rel=1e-15) == ix.PHI_95
    assert stats.norm.cdf(ix.PHI_95) == pytest.approx(0.95, rel=1e-14)
    # (2e4)^0.15 = exp(0.15 (ln 2 + 4 ln 10)) = exp(1.4855232) = 4.41727 (the "4.42")
    np.testing.assert_allclose(ix.index_values("sperling", sigma), 4.41727 * sigma**0.3, rtol=1e-5)
    np.testing.assert_array_equal(ix.index_values("iso2631-1", sigma), sigma)
    np.testing.assert_array_equal(ix.index_values("iso2631-4", sigma), sigma)
    # VDV: E[a^4] = 3 σ^4 for a Gaussian (the 4th standardised moment of the normal law)
    assert stats.norm.moment(4) == pytest.approx(3.0, rel=1e-12)
    np.testing.assert_allclose(ix.index_values("vdv", sigma, 60.0), 180.0**0.25 * sigma)
    assert ix.vdv(0.2, 27.0) == pytest.approx(0.6, rel=1e-15)  # (3·27)^(1/4) = 81^(1/4) = 3


@pytest.mark.parametrize("bad", ["wz", "", None, 13, "nmv2"])
def test_unknown_index_raises(bad):
    with pytest.raises(InputError, match=re.escape(f"index = {bad!r}")) as info:
        ix.index_values(bad, 0.1)
    assert info.value.name == "index"
    assert "nmv, sperling, iso2631-1, iso2631-4, vdv" in str(info.value)


def test_check_indices():
    assert ix.check_indices("nmv") == ("nmv",)
    assert ix.check_indices("Sperling, nmv,sperling") == ("sperling", "nmv")
    assert ix.check_indices(["iso2631-1", "vdv"]) == ("iso2631-1", "vdv")
    with pytest.raises(InputError, match="at least one"):
        ix.check_indices([])
    with pytest.raises(InputError, match="index = 'din'"):
        ix.check_indices("nmv,din")


@pytest.mark.parametrize("bad", [None, 0.0, -5.0, np.inf, np.nan, "60", True])
def test_vdv_needs_duration(bad):
    with pytest.raises(InputError, match="duration"):
        ix.index_values("vdv", 0.1, bad)


def test_does_not_import_comfort_index():
    code = "import sys, railss.standards.indices; print('railss.ride.comfort_index' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


CASES = [
    # (vehicle, speed km/h): Table 1 at three speeds, two random vehicles at one each
    (Vehicle(), 30.0),
    (Vehicle(), 120.0),
    (Vehicle(), 250.0),
    (perturbed_vehicle(7), 80.0),
    (perturbed_vehicle(11), 200.0),
]


@pytest.mark.parametrize("model", ["flexible", "rigid"])
@pytest.mark.parametrize("case", range(len(CASES)))
@pytest.mark.parametrize("name", ["nmv", "sperling", "iso2631-1", "iso2631-4"])
def test_covariance_against_integral(name, case, model):
    vehicle, speed = CASES[case]
    weighting = ix.INDICES[name].weighting
    cov = carbody_covariance(vehicle, speed, model=model, standard=weighting)
    ref = carbody_covariance(vehicle, speed, model=model, standard=weighting, method="integral")
    d = np.sqrt(np.diag(ref))
    np.testing.assert_allclose(cov / np.outer(d, d), ref / np.outer(d, d), rtol=0, atol=1e-8)
    for index in (name, "vdv") if name == "iso2631-1" else (name,):
        got = ix.index_values(index, _sigmas(vehicle, cov, model), 600.0)
        want = ix.index_values(index, _sigmas(vehicle, ref, model), 600.0)
        np.testing.assert_allclose(got, want, rtol=1e-8)


def test_weightings_give_different_sigma():
    # the weightings differ (by up to 13 % between 4 and 16 Hz), so must the r.m.s. values
    v = Vehicle()
    s = {w: _sigmas(v, carbody_covariance(v, 160.0, standard=w), "flexible") for w in wt.STANDARDS}
    for a in wt.STANDARDS:
        for b in wt.STANDARDS:
            if a < b:
                assert np.all(np.abs(s[a] / s[b] - 1) > 1e-3)


@pytest.mark.parametrize("model", ["flexible", "rigid"])
@pytest.mark.parametrize("speed", [40.0, 250.0])
def test_band_widens_to_full(model, speed):
    v = Vehicle()
    full = carbody_covariance(v, speed, model=model, standard="sperling")
    d = np.sqrt(np.diag(full))
    whole = bc.band_covariance(v, speed, (0.0, np.inf), model=model)
    np.testing.assert_allclose(whole / np.outer(d, d), full / np.outer(d, d), atol=1e-9, rtol=0)
    # widening bands: the variances grow towards the full value
    last = np.zeros(len(d))
    for band in [(2.0, 10.0), (1.0, 20.0), (0.5, 40.0), (0.2, 100.0), (0.05, 1000.0)]:
        var = np.diag(bc.band_covariance(v, speed, band, model=model))
        assert np.all(var > last)
        assert np.all(var < np.diag(full))
        last = var
    assert np.all(np.abs(last / np.diag(full) - 1) < 1e-4)


def test_bands_add_up():
    # [0.5, 3] + [3, 40] = [0.5, 40], with a split on no panel edge
    v = Vehicle()
    a = bc.band_covariance(v, 100.0, (0.5, 3.0))
    b = bc.band_covariance(v, 100.0, (3.0, 40.0))
    c = bc.band_covariance(v, 100.0, ix.GBT5599_BAND)
    d = np.sqrt(np.diag(c))
    np.testing.assert_allclose((a + b) / np.outer(d, d), c / np.outer(d, d), atol=1e-9, rtol=0)


@pytest.mark.parametrize("bad", [(1.0,), (5.0, 2.0), (-1.0, 10.0), (np.nan, 3.0), "0.5-40"])
def test_bad_band_raises(bad):
    with pytest.raises(InputError, match="band"):
        bc.band_covariance(Vehicle(), 100.0, bad)


def test_expected_vdv_against_monte_carlo():
    # an Ornstein-Uhlenbeck process of r.m.s. sigma, exactly discretised (AR(1) with
    # rho = exp(-dt/tc)), is stationary Gaussian: its mean fourth-power dose over T
    # must be 3 T sigma^4, i.e. VDV = (3T)^(1/4) sigma (railss.standards.indices docstring)
    rng = np.random.default_rng(2631)
    sigma, tc, dt, T, runs = 0.15, 0.05, 0.005, 20.0, 400
    n = round(T / dt)
    rho = np.exp(-dt / tc)
    a = np.empty((runs, n))
    a[:, 0] = sigma * rng.standard_normal(runs)
    kick = sigma * np.sqrt(1 - rho**2) * rng.standard_normal((runs, n))
    for i in range(1, n):
        a[:, i] = rho * a[:, i - 1] + kick[:, i]
    dose = np.sum(a**4, axis=1) * dt  # ∫ a^4 dt per run
    mean, sem = dose.mean(), dose.std(ddof=1) / np.sqrt(runs)
    expected = ix.vdv(sigma, T) ** 4
    assert abs(mean - expected) < 4 * sem
    assert sem < 0.05 * expected  # the check has teeth: a 10 % error would fail


def test_phi_95_is_the_normal_quantile():
    # railss writes the constant out (no scipy.special at import); scipy's ndtri is the reference
    from scipy.special import ndtri

    from railss.standards.indices import PHI_95

    assert float(ndtri(0.95)) == PHI_95


def test_rows_of_comfort_and_of_a_sweep_look_up_an_index_alike():
    # ComfortRow.value and StudyRow.value share railss.standards.indices.row_value: N_MV for
    # "nmv", the row's own indices entry otherwise, and an input error naming what the row has
    import pytest

    from railss.errors import InputError
    from railss.ride.comfort_index import comfort
    from railss.studies.sweep import sweep

    crow = comfort(speeds_kmh=200, index="sperling").rows[0]
    srow = sweep({"EI": [3e9]}, speeds_kmh=200, index="sperling").rows[0]
    for row in (crow, srow):
        assert row.value() == row.N_MV
        assert row.value("sperling") == row.indices["sperling"]
        with pytest.raises(InputError, match=r"vdv.*this row has nmv, sperling"):
            row.value("vdv")
