"""Modal analysis: frequencies, labels, ordering."""

import numpy as np
import pytest

from railss.model.modal import modal_analysis
from railss.vehicle.params import Vehicle


def test_flexible_table1_frequencies_and_labels():
    res = modal_analysis(Vehicle(), "flexible")
    assert len(res) == 10
    assert np.all(np.diff(res.frequencies_hz) >= 0)
    by = {lab: [m.frequency_hz for m in res.find(lab)] for lab in
          ("carbody bounce", "carbody pitch", "first bending", "second bending")}  # fmt: skip
    # issue 2, section 6 (approximate values): 1.18, 1.47, 8.06, 22.2 Hz
    assert by["carbody bounce"] == [pytest.approx(1.18, abs=0.01)]
    assert by["carbody pitch"] == [pytest.approx(1.47, abs=0.01)]
    assert by["first bending"] == [pytest.approx(8.06, abs=0.02)]
    assert by["second bending"] == [pytest.approx(22.2, abs=0.05)]
    labels = [m.label for m in res.modes]
    for lab in ("bogie bounce", "bogie pitch", "bogie longitudinal"):
        assert labels.count(lab) == 2
    assert res.find("first bending")[0].symmetry == "symmetric"
    assert res.find("second bending")[0].symmetry == "antisymmetric"
    assert np.all(res.damping_ratios > 0)


def test_first_bending_against_free_beam_formula():
    v = Vehicle()
    res = modal_analysis(v, "flexible")
    f_beam = 4.730041**2 * np.sqrt(v.EI / (v.rho_c * v.L**4)) / (2 * np.pi)
    f = res.find("first bending")[0].frequency_hz
    # the suspension adds a little stiffness and mass: a small coupling shift, < 1 %
    assert f_beam == pytest.approx(8.053, abs=1e-3)
    assert 0 < abs(f / f_beam - 1) < 0.01


def test_rigid_model():
    res = modal_analysis(Vehicle(), "rigid")
    assert len(res) == 8
    assert [m.label for m in res.modes[:2]] == ["carbody bounce", "carbody pitch"]
    # with the carbody rigid, bounce is sqrt(4 k_zc k_zb... ) near the two-mass estimate
    v = Vehicle()
    k_series = 1 / (1 / (4 * v.k_zc) + 1 / (8 * v.k_zb))
    f_est = np.sqrt(k_series / v.m_c) / (2 * np.pi)
    assert res.modes[0].frequency_hz == pytest.approx(f_est, rel=0.03)


def test_overdamped_dof_is_paired():
    from railss.model.pm import antisymmetric_model, symmetric_model
    from railss.model.statespace import first_order

    v = Vehicle().replace(c_xc=2e5)
    res = modal_analysis(v, "flexible")
    assert len(res) == 10
    lon = res.find("bogie longitudinal")
    assert len(lon) == 2
    # independent route: the real roots of each ± subsystem (eqs. 21-22) belong to one
    # overdamped mode, so omega_n^2 is their product and 2 zeta omega_n minus their sum
    for sub in (symmetric_model(v), antisymmetric_model(v)):
        lam = np.linalg.eigvals(first_order(sub)[0])
        real = lam[np.abs(lam.imag) < 1e-9].real
        assert len(real) == 2
        wn = np.sqrt(real.prod())
        symmetry = "symmetric" if sub.coordinates[0].endswith("plus") else "antisymmetric"
        (mode,) = [m for m in lon if m.symmetry == symmetry]
        assert mode.frequency_hz == pytest.approx(wn / (2 * np.pi), rel=1e-9)
        assert mode.damping_ratio == pytest.approx(-real.sum() / (2 * wn), rel=1e-9)


def test_to_pandas_has_one_row_per_mode():
    pytest.importorskip("pandas")
    res = modal_analysis(Vehicle(), "flexible")
    df = res.to_pandas()
    assert list(df.index) == list(range(1, 11))
    assert df.index.name == "mode"
    assert list(df.columns[:4]) == ["frequency_hz", "damping_ratio", "label", "symmetry"]
    # the same values as the JSON view, row by row
    assert df[df.columns[:4]].to_dict("records") == res.to_dict()["modes"]
    shares = df[[c for c in df.columns if c.startswith("share_")]]
    assert {c.removeprefix("share_") for c in shares.columns} == {
        "carbody bounce", "carbody pitch", "first bending", "second bending",
        "bogie bounce", "bogie pitch", "bogie longitudinal",
    }  # fmt: skip
    # kinetic-energy shares add up to one, and the label is the largest share
    np.testing.assert_allclose(shares.sum(axis=1), 1.0, rtol=1e-12)
    assert list(shares.idxmax(axis=1).str.removeprefix("share_")) == list(df["label"])


def test_unresolvable_eigenvalues_are_an_input_error():
    from railss.errors import InputError

    # inside the range of every parameter, but with motions 1e20 apart in |λ|²: eig
    # returns a root of +1e-12 1/s (the true one is stable), whose pairing with
    # another real root took the square root of a negative number before
    v = Vehicle(
        m_c=3.4e5, m_b=32.0, J_c=19638.4, J_b=20.48, L=2640.0, EI=3.2e7, a_c=0.095,
        a_b=0.0128, h_c=0.1, h_b=20.0, k_zc=6e7, c_zc=172.2, k_xc=1700.0, c_xc=2.5e6,
        k_thc=1280.0, c_thc=0.0, k_zb=1.1e8, c_zb=130.525, zeta_s=1.5,
    )  # fmt: skip
    with pytest.raises(InputError, match=r"^vehicle = .*too far apart to resolve"):
        modal_analysis(v, "flexible")


def test_undamped_vehicle_has_zero_damping_and_the_undamped_frequencies():
    import scipy.linalg

    from railss.model.eom import physical_model

    v = Vehicle(c_zc=0.0, c_zb=0.0, c_xc=0.0, c_thc=0.0, zeta_s=0.0)
    res = modal_analysis(v, "flexible")
    # Re λ is rounding here (about 1e-16 |λ|): reported as exactly 0, never -0.0000
    assert all(m.damping_ratio == 0.0 for m in res.modes)
    assert "-0.0000" not in res.table()
    # independent route: the generalised symmetric eigenproblem K φ = ω² M φ of the
    # physical model (the energy form of the model notes, section 2)
    eom = physical_model(v, "flexible")
    np.testing.assert_allclose(eom.K, eom.K.T, rtol=0, atol=1e-9 * np.abs(eom.K).max())
    w2 = scipy.linalg.eigh(eom.K, eom.M, eigvals_only=True)
    np.testing.assert_allclose(res.frequencies_hz, np.sqrt(w2) / (2 * np.pi), rtol=1e-9)
