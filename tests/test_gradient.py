"""Exact gradients and suspension outputs against independent routes.

Expected values come from central differences of the existing value routes
(``comfort``, whose covariance is tested against the direct integral
elsewhere), from a direct frequency integral written here (solve of
``(K + iωC − ω²M) q = (R + iωP) η`` with the axle delays, and the analytic
tail of the damper term of Q_dyn), and from the closed loop's own stroke
r.m.s. (railss.active.loopbatch).
"""

import numpy as np
import pytest
from suspension_outputs import suspension_rows

from railss.active.controllers import skyhook
from railss.errors import InputError
from railss.model.eom import physical_model
from railss.ride.comfort_index import comfort
from railss.track.excitation import axle_offsets, temporal_density
from railss.vehicle.params import Vehicle

NAMES = ["k_zc", "c_zc", "k_zb", "c_zb", "m_c", "J_b", "EI", "zeta_s"]
SPEEDS = [90.0, 270.0]
X = [0.0, 26.4]  # the carbody ends (the named points are added below)


def _nmv(vehicle, **kw):
    r = comfort(vehicle, SPEEDS, at=["front", "centre", "rear"], **kw)
    r2 = comfort(vehicle, SPEEDS, x=X, **kw)
    return np.array([row.N_MV for row in (*r.rows, *r2.rows)])


@pytest.mark.parametrize("controller", [None, skyhook(2e4)], ids=["passive", "skyhook"])
def test_nmv_gradient_against_central_differences(controller):
    v = Vehicle()
    names = [*NAMES[:4], "m_c"] if controller is not None else NAMES
    r = comfort(v, SPEEDS, at=["front", "centre", "rear"], gradient=names, controller=controller)
    r2 = comfort(v, SPEEDS, x=X, gradient=names, controller=controller)
    rows = (*r.rows, *r2.rows)
    for name in names:
        h = getattr(v, name) * 1e-4
        up = _nmv(v.replace(**{name: getattr(v, name) + h}), controller=controller)
        down = _nmv(v.replace(**{name: getattr(v, name) - h}), controller=controller)
        fd = (up - down) / (2 * h)
        exact = np.array([row.gradient[name] for row in rows])
        # 1e-6 of N_MV per relative step of the parameter
        assert np.abs((exact - fd) * getattr(v, name)).max() < 1e-6 * max(row.N_MV for row in rows)


def test_controller_parameter_gradient():
    """A parametrised family: the skyhook gain C; dD_k/dC = -I on (v_pivot, F_sec)."""
    v, C = Vehicle(), 2e4
    tangent = {"C": (np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((2, 0)), -np.eye(2))}
    r = comfort(v, SPEEDS, controller=skyhook(C), controller_gradient=tangent, suspension=True)
    h = 1.0
    up = comfort(v, SPEEDS, controller=skyhook(C + h), suspension=True)
    down = comfort(v, SPEEDS, controller=skyhook(C - h), suspension=True)
    for a, b, c in zip(r.rows, up.rows, down.rows, strict=True):
        assert a.gradient["C"] * C == pytest.approx((b.N_MV - c.N_MV) / (2 * h) * C, abs=1e-6)
    for a, b, c in zip(r.suspension, up.suspension, down.suspension, strict=True):
        assert a.gradient["C"] == pytest.approx((b.rms - c.rms) / (2 * h), rel=1e-5, abs=1e-12)


def test_closed_loop_strokes_are_the_actuator_strokes():
    r = comfort(None, SPEEDS, controller=skyhook(3e4), suspension=True)
    for act in r.actuators:
        i = act.name[-1]
        (row,) = [s for s in r.suspension if s.name == f"d_sec{i}" and s.speed_kmh == act.speed_kmh]
        assert row.rms == pytest.approx(act.stroke_rms_m, rel=1e-10)


def test_profile_max_gradient_danskin():
    v = Vehicle()
    r = comfort(v, [300.0], profile=True, gradient=["k_zc", "c_zc"])
    (p,) = r.profile
    for name in ("k_zc", "c_zc"):
        h = getattr(v, name) * 1e-4
        up = comfort(v.replace(**{name: getattr(v, name) + h}), [300.0], profile=True).profile
        down = comfort(v.replace(**{name: getattr(v, name) - h}), [300.0], profile=True).profile
        fd = (up[0].N_max - down[0].N_max) / (2 * h)
        assert abs(p.gradient[name] - fd) * getattr(v, name) < 1e-6 * p.N_max


def _direct_suspension_variances(v, V, track="poor"):
    """The direct integral of eq. (29)'s form for the ten suspension outputs, with the tail."""
    eom = physical_model(v, "flexible")
    Cq, Cv, De, Dd = suspension_rows(v, eom)
    tau = axle_offsets(v) / V
    # composite 16-point Gauss-Legendre on log-spaced panels up to W, then the tail
    W = 2 * np.pi * 3000.0
    edges = np.concatenate([[0.0], np.geomspace(1e-3, W, 3001)])
    gx, gw = np.polynomial.legendre.leggauss(16)
    mid, half = (edges[1:] + edges[:-1]) / 2, (edges[1:] - edges[:-1]) / 2
    om = (mid[:, None] + half[:, None] * gx).ravel()
    wt = (half[:, None] * gw).ravel()
    q = eom.frequency_response(om)  # (F, n, 4)
    Y = (Cq + 1j * om[:, None, None] * Cv) @ q + De + 1j * om[:, None, None] * Dd
    y = np.sum(Y * np.exp(1j * om[:, None, None] * tau), axis=2)
    var = (np.abs(y) ** 2 * temporal_density(track, om, V)[:, None]).T @ wt / np.pi
    # tail beyond W: the damper term 2 c_zb iω η dominates; G = c0 V³ / ((ω² + a²)(ω² + b²))
    from railss.track.excitation import shaping_factor

    c0, Oc, Or = shaping_factor(track)
    a, b = V * Oc, V * Or

    def tail(u):  # ∫_W^∞ u² / (ω² + u²) dω
        return u * (np.pi / 2 - np.arctan(W / u))

    lead = c0 * V**3 * (tail(b) - tail(a)) / (b * b - a * a) / np.pi
    var[6:10] += 4 * v.c_zb**2 * lead
    return var


def test_suspension_covariance_against_direct_integral():
    v, kmh = Vehicle(), 200.0
    r = comfort(v, [kmh], suspension=True)
    exact = np.array([s.rms for s in r.suspension[:10]]) ** 2
    direct = _direct_suspension_variances(v, kmh / 3.6)
    assert np.abs(direct / exact - 1).max() < 1e-8
    ratio = [s.rms for s in r.suspension[10:]]
    load = (v.m_c / 2 + v.m_b) * 9.81 / 2
    assert ratio == pytest.approx(np.sqrt(exact[6:10]) / load, rel=1e-12)


def test_suspension_gradient_against_central_differences():
    v = Vehicle()
    r = comfort(v, [160.0], suspension=True, gradient=["k_zb", "c_zb", "m_b", "m_c"])
    for name in ("k_zb", "c_zb", "m_b", "m_c"):
        h = getattr(v, name) * 1e-4
        up = comfort(v.replace(**{name: getattr(v, name) + h}), [160.0], suspension=True)
        down = comfort(v.replace(**{name: getattr(v, name) - h}), [160.0], suspension=True)
        for s, a, b in zip(r.suspension, up.suspension, down.suspension, strict=True):
            fd = (a.rms - b.rms) / (2 * h)
            assert s.gradient[name] == pytest.approx(
                fd, rel=1e-6, abs=1e-9 * s.rms / getattr(v, name)
            )


def test_geometry_and_unknown_parameters_are_refused():
    for name, why in (("a_c", "moves the axles"), ("L", "beam modes")):
        with pytest.raises(InputError, match=why):
            comfort(None, 200.0, gradient=[name])
    with pytest.raises(InputError, match="continuous parameter"):
        comfort(None, 200.0, gradient=["k_nope"])
    with pytest.raises(InputError, match="rational spectral factor"):
        comfort(None, 200.0, track="fra-1", suspension=True)
