"""The entries route of the covariance tangents against the whole-matrix route and Lyapunov.

Expected values come from two other routes on the same channel:
``covariance_tangents`` (the former route of the gradients: complex
arithmetic over every pole, every entry of the matrix, unchanged) and
``lyapunov_tangents`` (the Lyapunov form of the doubled tangent system,
which shares nothing with the residue form but the channel).
"""

import numpy as np
import pytest

from railss.active.closedloop import closed_loop
from railss.active.controllers import skyhook
from railss.active.loopgrad import loop_channels
from railss.covariance.gradient import covariance_tangents, lyapunov_tangents, residue_form
from railss.covariance.gradient_batch import entry_tangents, project_form
from railss.covariance.suspension import passive_channels
from railss.vehicle.carbody import carbody_shape
from railss.vehicle.equipment import Equipment
from railss.vehicle.params import Vehicle

NAMES = ["k_zc", "c_zc", "k_zb", "c_zb", "m_c", "EI"]
V = np.array([40.0, 160.0, 300.0]) / 3.6


def _channels():
    """(label, channel, weighting, offsets): accelerations, suspension outputs, closed loop."""
    v = Vehicle()
    acc, susp, off = passive_channels(v, "flexible", NAMES)
    item = Vehicle(equipment=(Equipment(1000.0, 8.0, 0.1, 9.0),))  # off the centre
    eq_acc, _, eq_off = passive_channels(item, "flexible", [*NAMES, "eq1_freq"])
    rigid, _, _ = passive_channels(v, "rigid", NAMES[:5])
    cl = closed_loop(v, "flexible", skyhook(2e4), standard="sperling")
    loop_acc, loop_susp, *_ = loop_channels(cl, NAMES[:4], None)
    return [
        ("accelerations", acc, "en12299", off),
        ("suspension", susp, None, off),  # Q_dyn reads the track velocity
        ("equipment", eq_acc, "en12299", eq_off),
        ("rigid", rigid, "iso2631-1", off),
        ("closed loop", loop_acc, "sperling", off),
        ("closed-loop suspension", loop_susp, None, off),
    ]


CASES = _channels()


def _errors(S, dS, S_ref, dS_ref, ia, ib):
    """Errors of the entries relative to sqrt(Σ_aa Σ_bb), and of each tangent to its largest."""
    d = np.sqrt(np.diagonal(S_ref, axis1=-2, axis2=-1))
    e = np.abs(S - S_ref[..., ia, ib]) / (d[..., ia] * d[..., ib])
    big = np.abs(dS_ref).max(axis=(-2, -1), keepdims=True)
    de = np.abs(dS - dS_ref[..., ia, ib]) / big[..., 0]
    return e.max(), de.max()


@pytest.mark.parametrize(("label", "ch", "w", "off"), CASES, ids=[c[0] for c in CASES])
def test_entries_equal_the_whole_matrix_route(label, ch, w, off):
    f = residue_form(ch, w)
    S_ref, dS_ref = covariance_tangents(f, off, V, "poor")  # the former route
    m = S_ref.shape[-1]
    for ia, ib in (np.triu_indices(m), (np.arange(m), np.arange(m))):
        S, dS = entry_tangents(f, off, V, "poor", ia, ib)
        e, de = _errors(S, dS, S_ref, dS_ref, ia, ib)
        assert e < 1e-12
        assert de < 1e-12


def test_points_are_the_projected_matrix():
    """The variances φ Σ φᵀ at points, with the map applied to the outputs first."""
    v = Vehicle()
    acc, _, off = passive_channels(v, "flexible", NAMES)
    f = residue_form(acc, "en12299")
    S_ref, dS_ref = covariance_tangents(f, off, V, "poor")
    phi = carbody_shape(v, np.array([0.0, 5.0, 13.2, 26.4]), 2)
    var = np.einsum("pa,sab,pb->sp", phi, S_ref, phi)
    dvar = np.einsum("pa,isab,pb->isp", phi, dS_ref, phi)
    k = np.arange(len(phi))
    S, dS = entry_tangents(project_form(f, phi), off, V, "poor", k, k)
    assert np.abs(S / var - 1).max() < 1e-12
    assert (np.abs(dS - dvar) / np.abs(dvar).max(axis=2, keepdims=True)).max() < 1e-12


def test_entries_equal_the_lyapunov_tangents():
    """An independent route, good to about 1e-12 of the matrix's largest entry."""
    pick = [NAMES.index("c_zb"), NAMES.index("EI")]  # a damper on B and D; a large unit
    speed = 160.0 / 3.6
    for _, ch, w, off in CASES[:2]:
        ch = ch._replace(dA=ch.dA[pick], dB=ch.dB[pick], dC=ch.dC[pick], dD=ch.dD[pick])
        f = residue_form(ch, w)
        ia, ib = np.triu_indices(f.r.shape[-1])
        S, dS = entry_tangents(f, off, np.array([speed]), "poor", ia, ib)
        S_ref, dS_ref = lyapunov_tangents(ch, off, speed, "poor", w)
        assert np.abs(S[0] - S_ref[ia, ib]).max() < 1e-11 * np.abs(S_ref).max()
        # EI (N·m²) has a tangent 1e-9 the size of the system's entries: before each tangent
        # was scaled to the system, the Lyapunov route lost 3e-4 of it
        big = np.abs(dS_ref).max(axis=(1, 2))
        assert (np.abs(dS[:, 0] - dS_ref[:, ia, ib]).max(axis=1) < 1e-10 * big).all()


def test_no_parameters_and_no_speeds():
    acc, _, off = passive_channels(Vehicle(), "rigid", [])
    f = residue_form(acc, "en12299")
    S, dS = entry_tangents(f, off, V, "poor", [0, 1], [0, 1])
    assert dS.shape == (0, 3, 2)
    S_ref, _ = covariance_tangents(f, off, V, "poor")
    assert np.abs(S / S_ref[:, [0, 1], [0, 1]] - 1).max() < 1e-12
    S, dS = entry_tangents(f, off, V[:0], "poor", [0], [0])
    assert S.shape == (0, 1)
    assert dS.shape == (0, 0, 1)


def test_where_a_shaping_pole_meets_a_vehicle_pole():
    """The Lyapunov fallback of the rows, mapped to the points, against the residue form.

    With c_zc = 1e5 N·s/m and c_xc = 1e4 N·s/m the vehicle has a real pole near -68.3 rad/s;
    the shaping pole -V Ω_c comes within 5e-4 of it (inside the fallback's 1e-3), where the
    residue form still holds to about 1e-9.
    """
    from railss.ride.comfort_gradient import _solve
    from railss.track.excitation import shaping_factor

    v = Vehicle(c_zc=1e5, c_xc=1e4)
    acc, _, off = passive_channels(v, "flexible", ["c_zc"])
    f = residue_form(acc, "en12299")
    pole = f.p[np.argmin(np.abs(f.p + 68.3))]
    assert abs(pole.imag) == 0.0
    speed = np.array([-pole.real / shaping_factor("poor")[1] * (1 + 5e-4)])
    phi = carbody_shape(v, np.array([0.0, 13.2, 26.4]), 2)
    var, dvar = _solve(acc, off, speed, "poor", "en12299", P=phi)  # the Lyapunov form
    k = np.arange(3)
    ref, dref = entry_tangents(project_form(f, phi), off, speed, "poor", k, k)
    assert np.abs(var / ref - 1).max() < 1e-8
    assert np.abs(dvar / dref - 1).max() < 1e-7
    plain, _, _ = passive_channels(v, "flexible", [])
    var0, _ = _solve(plain, off, speed, "poor", "en12299", P=phi)  # no parameters
    assert np.abs(var0 / ref - 1).max() < 1e-8
