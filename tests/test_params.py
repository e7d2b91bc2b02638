"""Vehicle parameters: Table 1 defaults, validation, derived values, knobs."""

import dataclasses
import math

import numpy as np
import pytest

from railss.errors import ParameterError
from railss.vehicle.params import KNOBS, PARAMETER_NAMES, Vehicle, parameter_doc


def test_public_names_are_the_contract():
    # issue contract: the public names, exactly
    assert PARAMETER_NAMES == (
        "m_c", "m_b", "J_c", "J_b", "L", "EI", "a_c", "a_b", "h_c", "h_b",
        "k_zc", "c_zc", "k_xc", "c_xc", "k_thc", "c_thc", "k_zb", "c_zb", "zeta_s",
    )  # fmt: skip
    assert KNOBS == ("zeta_c", "zeta_b")


def test_table1_per_element_values():
    v = Vehicle()
    # Table 1 lists totals: 4k_zc = 2.4 MN/m, 2a_c = 19 m, 4c_zb = 52.21 kN s/m, 2k_thc = 256 kN m
    assert 4 * v.k_zc == pytest.approx(2.4e6)
    assert 2 * v.a_c == pytest.approx(19.0)
    assert 2 * v.a_b == pytest.approx(2.56)
    assert 4 * v.c_zc == pytest.approx(68.88e3)
    assert 2 * v.k_xc == pytest.approx(340e3)
    assert 2 * v.c_xc == pytest.approx(50e3)
    assert 2 * v.k_thc == pytest.approx(256e3)
    assert 2 * v.c_thc == pytest.approx(2e3)
    assert 4 * v.k_zb == pytest.approx(4.4e6)
    assert 4 * v.c_zb == pytest.approx(52.21e3)
    assert v.zeta_s == 0.015  # model notes, section 4


def test_damping_ratios_eq32():
    v = Vehicle()
    # model notes, section 4: zeta_c = 0.12056 and zeta_b = 0.22000 at Table 1
    assert v.zeta_c == pytest.approx(0.12056, abs=5e-6)
    assert v.zeta_b == pytest.approx(0.22000, abs=5e-6)
    # eq. (32) by hand
    assert v.zeta_c == pytest.approx(68.88e3 / (2 * math.sqrt(2.4e6 * 34000)))


def test_rho_c_and_modal_values_against_table1():
    v = Vehicle()
    assert v.rho_c == pytest.approx(34000 / 26.4)
    m2, m3 = v.modal_mass()
    k2, k3 = v.modal_stiffness()
    c2, c3 = v.modal_damping()
    # Table 1 (rounded): m_m2 = 35224 kg, m_m3 = 33950 kg, k_m2 = 90.182 MN/m,
    # k_m3 = 660.415 MN/m, c_m2 = 53.469 kN s/m, c_m3 = 142.052 kN s/m
    for got, table in ((m2, 35224), (m3, 33950), (k2, 90.182e6), (k3, 660.415e6),
                       (c2, 53.469e3), (c3, 142.052e3)):  # fmt: skip
        assert got == pytest.approx(table, rel=1e-3)
    # model notes, section 4: exact values from eq. (5)
    assert m2 == pytest.approx(35221.8, abs=0.05)
    assert k2 == pytest.approx(90.184e6, rel=1e-5)
    assert m3 == pytest.approx(33947.2, abs=0.05)
    assert k3 == pytest.approx(660.467e6, rel=1e-5)


def test_immutable():
    v = Vehicle()
    with pytest.raises(dataclasses.FrozenInstanceError):
        v.m_c = 1.0


@pytest.mark.parametrize(
    ("name", "value", "rule"),
    [
        ("m_c", 0.0, "> 0"),
        ("EI", -1.0, "> 0"),
        ("k_zb", float("nan"), "finite"),
        ("c_zc", -1.0, ">= 0"),
        ("zeta_s", -0.1, ">= 0"),
        ("h_b", 0.0, "> 0"),
        ("L", float("inf"), "finite"),
        ("m_b", "heavy", "number"),
    ],
)
def test_validation_names_value_and_rule(name, value, rule):
    with pytest.raises(ParameterError) as exc:
        Vehicle(**{name: value})
    msg = str(exc.value)
    assert name in msg
    assert rule in msg
    assert isinstance(exc.value, ValueError)


def test_geometry_rules():
    with pytest.raises(ParameterError, match="a_b"):
        Vehicle(a_b=9.5)  # a_b must be < a_c
    with pytest.raises(ParameterError, match="a_c"):
        Vehicle(a_c=13.2)  # a_c must be < L/2
    Vehicle(c_zc=0.0, c_zb=0.0, zeta_s=0.0)  # zero damping is allowed


def test_knobs_set_dampers_through_eq32():
    v = Vehicle().with_damping_ratios(zeta_c=0.2, zeta_b=0.05)
    assert v.zeta_c == pytest.approx(0.2, rel=1e-12)
    assert v.zeta_b == pytest.approx(0.05, rel=1e-12)
    assert v.k_zc == Vehicle().k_zc
    w = Vehicle().replace(zeta_c=0.3, k_zc=1e6)  # knob applied after the stiffness change
    assert w.zeta_c == pytest.approx(0.3, rel=1e-12)
    with pytest.raises(ParameterError, match="zeta_c"):
        Vehicle().with_damping_ratios(zeta_c=-0.1)
    with pytest.raises(ParameterError, match="zeta_b"):
        Vehicle().replace(zeta_b=float("nan"))
    with pytest.raises(ParameterError, match="not a parameter"):
        Vehicle().replace(k_zz=1.0)


def test_changing_EI_keeps_zeta_s():
    v = Vehicle().replace(EI=1e9)
    k2, _ = v.modal_stiffness()
    c2, _ = v.modal_damping()
    m2, _ = v.modal_mass()
    assert k2 == pytest.approx(Vehicle().modal_stiffness()[0] / 3.2)
    assert c2 / (2 * math.sqrt(k2 * m2)) == pytest.approx(0.015)


def test_docs_have_unit_and_table_entry():
    for name in PARAMETER_NAMES:
        doc = parameter_doc(name)
        assert "[" in doc  # unit
    assert "Table 1" in parameter_doc("k_zc")
    assert "4k_zc = 2.4 MN/m" in Vehicle.__doc__


def test_numpy_scalars_and_overflow():
    import numpy as np

    assert Vehicle(m_c=np.int64(34000), J_b=np.float32(2048.0)) == Vehicle()
    with pytest.raises(ParameterError, match=r"m_c = 1000.*must be finite"):
        Vehicle(m_c=10**400)
    with pytest.raises(ParameterError, match="must be a real number"):
        Vehicle(m_c=np.bool_(True))


def test_every_entry_point_checks_its_vehicle_argument():
    from railss.errors import InputError
    from railss.model.modal import modal_analysis
    from railss.model.statespace import vehicle_system
    from railss.ride.comfort_index import comfort
    from railss.ride.frequency import acceleration_response
    from railss.timedomain.run import simulate

    for call in (comfort, modal_analysis, vehicle_system, acceleration_response, simulate):
        with pytest.raises(InputError, match=r"vehicle = 'x': must be a railss\.Vehicle"):
            call("x")


def test_model_error_of_fig3():
    from railss.ride.comfort_index import comfort, model_error

    # (N_flexible - N_rigid) / N_flexible, Fig. 3; at the centre, 250 km/h: about 55 %
    r = comfort(speeds_kmh=250, models="both", at=["centre"])
    flex, rigid = r.rows[0].N_MV, r.rows[1].N_MV
    assert model_error(flex, rigid) == pytest.approx(1 - rigid / flex)
    assert 0.5 < model_error(flex, rigid) < 0.6


# ----------------------------------------------------------- physical range
def test_range_is_a_factor_either_side_of_table1():
    from railss.vehicle.params import RANGE_FACTOR, parameter_range

    table1 = Vehicle()
    assert RANGE_FACTOR == 100.0
    assert parameter_range("m_c") == (340.0, 3.4e6)  # 34000 kg / 100, * 100
    assert parameter_range("c_zc") == (0.0, 1722000.0)  # a damper may be 0
    for name in PARAMETER_NAMES:
        low, high = parameter_range(name)
        assert high == pytest.approx(getattr(table1, name) * 100, rel=1e-15)
        if name not in {"a_c", "a_b", "L"}:  # geometry has its own ordering rule
            for ok in (low, high) if low > 0 else (high,):
                Vehicle(**{name: ok})
        with pytest.raises(ParameterError, match=rf"^{name} = .*must lie between"):
            Vehicle(**{name: high * 1.01})
        if low > 0:
            with pytest.raises(ParameterError, match=rf"^{name} = .*must lie between"):
                Vehicle(**{name: low * 0.99})
    with pytest.raises(ParameterError, match=r"m_c = 5e-324: must lie between 340 and 3\.4e\+06"):
        Vehicle(m_c=5e-324)


def test_a_knob_out_of_range_is_named():
    # eq. (32) at Table 1: zeta_c = 1 needs c_zc = sqrt(4 k_zc m_c) / 2 = 142.8 kN s/m,
    # so the highest c_zc, 100 * 17220 N s/m, is zeta_c = 12.06
    z_max = 2 * 1722000.0 / math.sqrt(4 * 0.6e6 * 34000)
    assert Vehicle().replace(zeta_c=z_max * 0.999).zeta_c == pytest.approx(z_max * 0.999)
    with pytest.raises(ParameterError, match=r"^zeta_c = 13.0: must be <= 12.0564 with this k_zc"):
        Vehicle().replace(zeta_c=13.0)


def _box_vehicles(n, seed):
    """Vehicles with every parameter at a corner of its range (or inside it)."""
    from railss.vehicle.params import RANGE_FACTOR, parameter_range

    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        values = {}
        for name in PARAMETER_NAMES:
            low, high = parameter_range(name)
            default = getattr(Vehicle(), name)
            values[name] = rng.choice(
                [low, high, default * RANGE_FACTOR ** rng.uniform(-1, 1)], p=[0.4, 0.4, 0.2]
            )
        try:
            out.append(Vehicle(**values))
        except ParameterError:  # a_b < a_c < L/2 broken
            continue
    return out


def test_every_vehicle_in_range_has_finite_derived_values_and_modes():
    # the promise of the range rule: at its corners every derived quantity is finite,
    # and the eigenproblem either gives finite modes or an InputError naming the
    # vehicle, never a warning (pytest turns warnings into errors) or a nan
    from railss.errors import InputError
    from railss.model.modal import modal_analysis

    refused = []
    for v in _box_vehicles(150, seed=10):
        assert all(math.isfinite(x) and x >= 0 for x in v.derived().values())
        for model in ("flexible", "rigid"):
            try:
                res = modal_analysis(v, model)
            except InputError as exc:
                refused.append(exc.name)
                continue
            assert np.all(np.isfinite(res.frequencies_hz))
            assert np.all(res.frequencies_hz > 0)
            assert np.all(np.isfinite(res.damping_ratios))
            assert np.all(res.damping_ratios > -1e-6)  # >= 0 up to rounding
    assert set(refused) <= {"vehicle"}
    assert len(refused) < 30  # the corners are extreme; most are still resolved


def test_as_real_takes_every_real_scalar():
    from decimal import Decimal
    from fractions import Fraction

    from railss.vehicle.params import as_real

    for value in (250, 250.0, np.float32(250), np.int64(250), np.array(250.0),
                  np.array(250, dtype=np.int16), Decimal("250"), Fraction(500, 2)):  # fmt: skip
        got = as_real(value)
        assert type(got) is float
        assert got == 250.0
    assert as_real(10**400) == math.inf
    assert as_real(-(10**400)) == -math.inf
    assert math.isnan(as_real(Decimal("sNaN")))
    for bad in (True, np.bool_(False), "250", 1j, np.array([250.0]), None, np.array(True)):
        with pytest.raises(TypeError):
            as_real(bad)
    assert Vehicle(m_c=Decimal("34000"), L=Fraction(132, 5)) == Vehicle()


def test_the_carbody_travels_with_the_vehicle():
    from railss.errors import InputError
    from railss.vehicle.modaldata import BeamCarbody, CarbodyMode, ModalCarbody
    from railss.vehicle.params import PARAMETER_NAMES

    assert "carbody" not in PARAMETER_NAMES
    v = Vehicle()
    assert v.carbody == BeamCarbody(n_bending=2)
    assert set(v.to_dict()) == set(PARAMETER_NAMES)
    four = v.replace(carbody=BeamCarbody(4))
    assert four.replace(EI=1e9).carbody == BeamCarbody(4)
    assert len(four.modal_mass()) == 4
    assert four.modal_mass(2) == v.modal_mass()
    assert hash(four) != hash(v)
    with pytest.raises(InputError, match="n_bending"):
        BeamCarbody(13)
    with pytest.raises(InputError, match="carbody"):
        Vehicle(carbody="beam")
    # modal data: k = m (2 pi f)^2 and c = 2 zeta m (2 pi f), by hand
    x = (0.0, 5.0, 13.2, 21.0, 26.4)
    mode = CarbodyMode("b", 10.0, 0.02, x, (1.0, 0.0, -1.0, 0.0, 1.0), modal_mass=2000.0)
    m = v.replace(carbody=ModalCarbody((mode,), name="--modes"))
    w = 2 * math.pi * 10.0
    assert m.modal_stiffness() == pytest.approx((2000.0 * w**2,), rel=1e-15)
    assert m.modal_damping() == pytest.approx((2 * 0.02 * 2000.0 * w,), rel=1e-15)
    assert m.bending_frequencies() == (10.0,)
    assert m.derived()["f_m2"] == 10.0
    # a change of geometry that leaves a pivot outside the samples is refused, naming the source
    with pytest.raises(InputError, match=r"--modes.*mode 1: x.*pivots"):
        m.replace(a_c=12.0, L=30.0)
