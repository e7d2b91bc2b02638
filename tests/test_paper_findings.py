"""The paper's findings (Dumitriu, section 4, Figs. 2-6), through the public API.

Every expected value below is the paper's statement (quoted), with the
tolerance this implementation is held to.  Vehicle: Table 1; track:
A = 1.080e-6 rad·m (the paper's, "poor").
"""

from __future__ import annotations

import numpy as np
import pytest

from railss.studies.sweep import sweep

POINTS = ("front", "centre", "rear")
SPEEDS = np.arange(5.0, 301.0, 5.0)  # Fig. 2's range, "speeds of up to 300 km/h"


@pytest.fixture(scope="module")
def by_speed():
    return sweep(speeds_kmh=SPEEDS, n_profile=0)


def _n(result, model, point, along="speed_kmh"):
    return result.values(model, point, along=along)


def _critical(result, model, along):
    rows = [c for c in result.critical() if c["model"] == model]
    return np.array([c[along] for c in rows]), [c["point"] for c in rows]


def test_1_rigid_centre_below_both_bogies_at_every_speed(by_speed):
    # Paper: "the comfort index at the carbody centre is always smaller than the one
    # against the two bogies" (Fig. 2a).  Checked at every 5 km/h up to 300 km/h.
    _, front = _n(by_speed, "rigid", "front")
    _, centre = _n(by_speed, "rigid", "centre")
    _, rear = _n(by_speed, "rigid", "rear")
    assert np.all(centre < front)
    assert np.all(centre < rear)
    # "differences increase along the velocity": the difference rear - centre is larger
    # at 300 km/h than at 150 km/h
    i150, i300 = list(SPEEDS).index(150.0), list(SPEEDS).index(300.0)
    assert rear[i300] - centre[i300] > rear[i150] - centre[i150]


def test_2_model_error_centre_and_bogies(by_speed):
    # Paper (Fig. 3): the error "at the carbody centre ... being able to reach 57%";
    # issue: about 55-60 % at high speed.  Tolerance: the maximum over 200-300 km/h
    # lies in [0.55, 0.62].
    v, err_c = by_speed.values("flexible", "centre", quantity="model_error")
    high = v >= 200
    assert 0.55 <= err_c[high].max() <= 0.62
    # Paper: "errors smaller than 10% (diagram a) and 16% (diagram c)"; issue: above
    # the bogies below 16 % at every speed.  Tolerance: |error| < 0.16.
    for point in ("front", "rear"):
        _, err = by_speed.values("flexible", point, quantity="model_error")
        assert np.all(np.abs(err) < 0.16), point


def test_3_flexible_centre_exceeds_front_between_250_and_300(by_speed):
    # Paper: "the comfort index at the carbody centre is higher than the one above the
    # front bogie, for velocities between 250 and 300 km/h" (Fig. 2b).
    # Tolerance: the crossing lies within 250 +/- 10 km/h.
    v, front = _n(by_speed, "flexible", "front")
    _, centre = _n(by_speed, "flexible", "centre")
    above = centre > front
    assert np.all(above[(v >= 260) & (v <= 300)])
    assert not np.any(above[(v >= 150) & (v <= 240)])


def test_3_flexible_critical_point_above_a_bogie_between_100_and_300():
    # Paper: "the critical point ... remains the same in the reference point above one
    # of the bogies".  Issue: between 100 and 300 km/h.  Checked on a 1 km/h grid.
    result = sweep(speeds_kmh=np.arange(100.0, 301.0, 1.0), models="flexible", n_profile=0)
    _, points = _critical(result, "flexible", "speed_kmh")
    assert set(points) <= {"front", "rear"}


def test_4_bending_stiffness_at_250():
    # Paper (Fig. 4): the centre's differences "lower, from circa 60% (for EI = 1e9)
    # to 10% (for EI = 1e10)".  Tolerance: 0.55-0.70 at 1e9, 0.05-0.15 at 1e10.
    EI = [1e9, 4e9, 6e9, 8e9, 1e10]
    result = sweep({"EI": EI}, speeds_kmh=250.0, n_profile=0)
    _, err = result.values("flexible", "centre", along="EI", quantity="model_error")
    assert 0.55 <= err[0] <= 0.70
    assert 0.05 <= err[-1] <= 0.15
    assert np.all(np.diff(err) < 0)  # falls monotonically over 4e9..1e10
    # Paper: above the bogies the comfort index "will become equal with the comfort
    # index calculated by the application of the rigid carbody model, should the
    # carbody bending module is higher than 4e9".  Tolerance: within 3 %.
    for point in ("front", "rear"):
        _, e = result.values("flexible", point, along="EI", quantity="model_error")
        assert np.all(np.abs(e[1:]) < 0.03), point


def test_5_secondary_damping_moves_the_flexible_critical_point_to_the_centre():
    zeta_c = [0.05, 0.08, 0.1, 0.12, 0.15, 0.2, 0.25, 0.3]
    result = sweep({"zeta_c": zeta_c}, speeds_kmh=250.0, n_profile=0)
    z, flex = _critical(result, "flexible", "zeta_c")
    # Paper (Fig. 5b): "the critical point shifts from the rear bogie towards the
    # carbody centre, should the damping degree of the secondary suspension is higher
    # than 0.2".  Tolerance: the shift happens between 0.15 and 0.2 here (rear up to
    # 0.15, centre from 0.2).
    assert [p for zz, p in zip(z, flex, strict=True) if zz <= 0.15] == ["rear"] * 5
    assert [p for zz, p in zip(z, flex, strict=True) if zz >= 0.2] == ["centre"] * 3
    # Paper (Fig. 5a): rigid, "the critical point is above the rear bogie, for a
    # secondary suspension damping lower than 0.3".
    _, rigid = _critical(result, "rigid", "zeta_c")
    assert rigid == ["rear"] * len(zeta_c)


def test_6_primary_damping_moves_the_flexible_critical_point_to_the_rear():
    zeta_b = [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4]
    result = sweep({"zeta_b": zeta_b}, speeds_kmh=250.0, n_profile=0)
    # Paper (Fig. 6b): "the critical point is at the carbody centre for low damping of
    # the primary suspension (zeta_b = 0.05), and the increase of the damping will make
    # this point move above the rear bogie".
    _, flex = _critical(result, "flexible", "zeta_b")
    assert flex[0] == "centre"
    assert flex[1:] == ["rear"] * (len(zeta_b) - 1)
    # Paper: "the comfort index at the carbody centre has a high value for the entire
    # range of damping values, close to the one calculated above the bogies".
    # Tolerance: within 20 % of the rear bogie.
    _, c = result.values("flexible", "centre")
    _, r = result.values("flexible", "rear")
    assert np.all(c > 0.8 * r)
    # Paper (Fig. 6a): rigid, the point "remain[s] above the rear bogie for all the
    # cases under study".
    _, rigid = _critical(result, "rigid", "zeta_b")
    assert rigid == ["rear"] * len(zeta_b)


@pytest.mark.parametrize(
    ("speed", "critical", "x_max"),
    [
        (91.0, "centre", None),  # inside the 89-93 km/h window where the centre is critical
        (150.0, "front", 0.0),  # a bogie point; the maximum of N_MV(x) at the front end
        (250.0, "rear", "L"),  # a bogie point; the maximum of N_MV(x) at the rear end
    ],
)
def test_fine_grid_critical_points(speed, critical, x_max):
    # docs/studies.rst, "Is the critical point always above a bogie?" (the 1 km/h grid of
    # examples/critical_point_check.py): the flexible carbody's centre is the critical
    # reference point at 89-93 km/h ("0.796 against 0.761 at 91 km/h"), a bogie between
    # 100 and 300 km/h; the maximum along the carbody is at x = 0 at 88-180 km/h and at
    # x = L at 181-396 km/h, above the largest reference point by 23-80 %
    # ("N_MV = 3.07 at the rear end against 1.93 above the rear bogie" at 250 km/h).
    result = sweep(speeds_kmh=[speed], models="flexible")
    (crit,) = result.critical()
    assert crit["point"] == critical
    others = [r.N_MV for r in result.rows if not r.critical]
    assert crit["N_MV"] > max(others)
    if speed == 91.0:
        assert crit["N_MV"] == pytest.approx(0.796, abs=5e-4)
        assert max(others) == pytest.approx(0.761, abs=5e-4)
    if x_max is not None:
        L = 26.4  # Table 1
        assert crit["x_max"] == pytest.approx(L if x_max == "L" else x_max, abs=1e-9)
        assert 1.23 <= crit["N_max"] / crit["N_MV"] <= 1.80
    if speed == 250.0:
        assert crit["N_max"] == pytest.approx(3.07, abs=5e-3)
        assert crit["N_MV"] == pytest.approx(1.93, abs=5e-3)
