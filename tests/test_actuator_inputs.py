"""Bad actuator models are refused by name: ``bandwidth_hz`` / ``system`` or ``actuator``."""

import subprocess
import sys
import textwrap
import warnings

import control as ct
import numpy as np
import pytest

import railss
from railss.active.actuator import BANDWIDTH_MAX_HZ, BANDWIDTH_MIN_HZ, Actuator, as_actuator
from railss.active.controllers import skyhook
from railss.standards.weighting import wab_abcd
from tests.conftest import refused

K = skyhook(2e4)
NAN = float("nan")


def test_nan_system_is_refused_without_hanging():
    code = textwrap.dedent(
        """
        import control as ct
        import railss
        from railss.active.controllers import skyhook
        from railss.errors import InputError
        nan = float("nan")
        for call, name in (
            (lambda: railss.Actuator(system=ct.tf([nan], [1, 1])), "system"),
            (lambda: railss.comfort(controller=skyhook(2e4), actuator=ct.tf([nan], [1, 1])),
             "actuator"),
            (lambda: railss.Actuator(system=ct.ss([[nan]], [[1]], [[1]], [[0]])), "system"),
        ):
            try:
                call()
            except InputError as exc:
                assert exc.name == name and "finite" in exc.rule, exc
            else:
                raise AssertionError("accepted")
        print("done")
        """
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "done"


def test_nan_denominator_is_an_input_error():
    refused(lambda: Actuator(system=ct.tf([1], [1, NAN])), "system", "finite")
    refused(lambda: as_actuator(ct.tf([1], [1, NAN])), "actuator", "finite")


@pytest.mark.parametrize("f", [1e308, 1e6, 1e12, -1.0, 0.0, 5e-324, 1e-4, float("inf"), NAN])
def test_bandwidth_out_of_range(f):
    exc = refused(lambda: Actuator(f), "bandwidth_hz", "0.001 to 100000 Hz")
    assert exc.value == f or f != f


def test_huge_int_bandwidth_is_an_input_error():
    refused(lambda: Actuator(bandwidth_hz=10**400), "bandwidth_hz", "100000 Hz")
    refused(lambda: Actuator(bandwidth_hz="10"), "bandwidth_hz", "real number")
    refused(lambda: Actuator(bandwidth_hz=True), "bandwidth_hz", "real number")


@pytest.mark.parametrize(
    "call",
    [
        lambda a: railss.plant(actuator=a),
        lambda a: railss.design_plant(actuator=a),
        lambda a: railss.comfort(controller=K, actuator=a),
        lambda a: railss.simulate(duration=20, controller=K, actuator=a),
    ],
)
@pytest.mark.parametrize("a", [1e308, 1e12, 5e-324, ct.tf([1], [1, 1e12])])
def test_api_blames_the_actuator(call, a):
    refused(lambda: call(a), "actuator", "")


def test_fast_and_slow_system_poles():
    refused(lambda: Actuator(system=ct.tf([1e12], [1, 1e12])), "system", "|s| <=")
    refused(lambda: Actuator(system=ct.tf([1e-300], [1, 1e-300])), "system", "Re s <=")
    lightly = ct.tf([1e4], [1, 1e-14, 1e4])  # stable, but does not decay in any ride
    refused(lambda: Actuator(system=lightly), "system", "Re s <=")
    refused(lambda: Actuator(system=ct.tf([1], [1e-300, 1, 1])), "system", "|s| <=")
    refused(lambda: Actuator(system=ct.tf([1], [1, -1])), "system", "stable")


def test_bounds_are_accepted_and_finite():
    for f in (BANDWIDTH_MIN_HZ, BANDWIDTH_MAX_HZ, np.float32(10.0)):
        act = Actuator(f)
        assert all(np.all(np.isfinite(a)) for a in act.abcd)
    w = 2 * np.pi * BANDWIDTH_MAX_HZ
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for a in (BANDWIDTH_MAX_HZ, ct.tf([w], [1, w])):
            G = railss.plant(actuator=a)
            assert np.all(np.isfinite(G.A))
            assert np.all(np.isfinite(G.B))
            res = railss.comfort(controller=K, actuator=a)
            assert all(np.isfinite(r.force_rms_N) for r in res.actuators)
            run = railss.simulate(duration=20, controller=K, actuator=a)
            assert np.all(np.isfinite(run.a_w))


def test_direct_errors_name_the_argument_and_show_the_value():
    exc = refused(lambda: Actuator(system=3), "system", "StateSpace or TransferFunction")
    assert exc.value == 3
    exc = refused(lambda: Actuator(system=ct.tf([1], [1, -1])), "system", "stable")
    assert isinstance(exc.value, ct.TransferFunction)
    exc = refused(lambda: as_actuator("fast"), "actuator", "StateSpace or TransferFunction")
    assert exc.value == "fast"
    refused(lambda: Actuator(bandwidth_hz=-1), "bandwidth_hz", "real number")
    refused(lambda: railss.comfort(None, 200.0, controller=K, actuator=-1), "actuator", "Hz")
    refused(lambda: Actuator(), "bandwidth_hz", "give one of")


def test_actuator_on_a_weighting_pole_with_no_command_runs():
    mu = np.linalg.eigvals(wab_abcd("en12299")[0])
    p = mu[np.argmin(np.abs(mu))]
    den = np.real(np.poly([p, np.conj(p)]))
    act = ct.tf([den[-1]], den)  # its poles are those of Wa·Wb
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = railss.simulate(duration=25, seed=1, controller=skyhook(0.0), actuator=act)
        ref = railss.simulate(duration=25, seed=1, controller=skyhook(0.0))
    assert np.all(np.isfinite(got.a_w))
    np.testing.assert_allclose(got.a_w, ref.a_w, rtol=1e-9, atol=1e-9 * np.abs(ref.a_w).max())
