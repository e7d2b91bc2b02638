"""Large and extreme controllers: bounded memory, refusals before the work, and agreement."""

import json
import re
import time
import tracemalloc

import control as ct
import numpy as np
import pytest

from railss.active.closedloop import closed_loop
from railss.active.controllers import skyhook, static_gain
from railss.active.kfreq import DIRECT_ORDER, controller_frequency
from railss.active.loopcov import loop_covariances
from railss.active.loopint import loop_integrals
from railss.cli.main import main
from railss.covariance.integral import BUDGET_BYTES
from railss.design.lqg import lqg_design
from railss.errors import InputError
from railss.timedomain.run import simulate


def _generated(n, seed=0):
    """A stable, diagonal-ish controller of order n with tiny dynamic gains (a generated case)."""
    rng = np.random.default_rng(seed)
    A = np.diag(-rng.uniform(1.0, 200.0, n))
    A[np.arange(n - 1), np.arange(1, n)] = 0.1 * rng.standard_normal(n - 1)
    B = 1e-2 * rng.standard_normal((n, 2))
    C = 1e-2 * rng.standard_normal((2, n))
    D = np.diag([-2e4, -2e4])
    return A, B, C, D


def _ss(A, B, C, D):
    return ct.ss(A, B, C, D, inputs=["v_pivot1", "v_pivot2"], outputs=["F_sec1", "F_sec2"])


@pytest.mark.parametrize("seed", range(3))
def test_modal_form_agrees_with_the_direct_solve(seed):
    # generated controllers above the direct order: the modal form against a direct solve
    # of (iωI - A) x = B written here, at frequencies across the band
    A, B, C, D = _generated(DIRECT_ORDER + 40, seed)
    kf = controller_frequency((A, B, C, D))
    assert kf.route == "modal"
    assert kf.chunk * 16 * (3 * A.shape[0] * 2) <= BUDGET_BYTES
    w = np.array([0.0, 0.3, 7.0, 60.0, 900.0])
    ref = [C @ np.linalg.solve(1j * x * np.eye(len(A)) - A, B) + D for x in w]
    np.testing.assert_allclose(kf(w), ref, rtol=1e-11, atol=1e-11 * np.abs(D).max())


def test_thousand_state_controller_integral_in_bounded_memory():
    # a generated 1000-state controller: the direct integral (the reference) must agree with
    # the exact covariance route to 1e-8 and keep its arrays bounded (the former solve asked
    # for 61 GiB); the budget is 256 MiB per stage, so the whole peak stays below 3 of them
    cl = closed_loop(None, "flexible", _ss(*_generated(1000)))
    acc, aux = loop_covariances(cl, 200 / 3.6, "poor")
    tracemalloc.start()
    try:
        acc_i, aux_i, _err = loop_integrals(cl, 200 / 3.6, "poor")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 3 * BUDGET_BYTES
    for X, Xi in ((acc, acc_i), (aux, aux_i)):
        d = np.sqrt(np.diag(X))
        assert np.max(np.abs(Xi - X) / np.outer(d, d)) < 1e-8


@pytest.mark.parametrize("seed", range(2))
def test_generated_controllers_integral_agrees_or_is_refused(seed):
    # generated cases: order 65-300, coupling 0.01-30, gains over five decades; the
    # integral either agrees with the exact covariance to 1e-8 or is refused in one
    # InputError, within seconds (formerly 61 GiB at order 1000)
    rng = np.random.default_rng(100 + seed)
    n = int(rng.integers(DIRECT_ORDER + 1, 300))
    A, B, C, D = _generated(n, seed)
    A[np.arange(n - 1), np.arange(1, n)] *= rng.choice([0.1, 10.0, 300.0])
    gain = 10 ** rng.uniform(-4, 1)
    start = time.perf_counter()
    refused = None
    try:
        cl = closed_loop(None, "flexible", _ss(A, gain * B, gain * C, D))
        acc, _ = loop_covariances(cl, 200 / 3.6, "poor")
        acc_i, _, _ = loop_integrals(cl, 200 / 3.6, "poor")
    except InputError as exc:
        refused = str(exc)
    if refused is None:
        d = np.sqrt(np.diag(acc))
        assert np.max(np.abs(acc_i - acc) / np.outer(d, d)) < 1e-8
    else:
        assert "order" in refused or "pole" in refused
    assert time.perf_counter() - start < 30


def test_defective_large_controller_is_refused_by_order():
    # a 100-state Jordan block: no modal form, too large for the direct solve
    n = 100
    A = -np.eye(n) + np.diag(np.ones(n - 1), 1)
    with pytest.raises(InputError, match="order 100") as exc:
        controller_frequency((A, np.ones((n, 2)), np.ones((2, n)), np.zeros((2, 2))))
    assert "covariance" in str(exc.value)


def _run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize(
    "K",
    [
        skyhook(1e12),  # the carbody clamped: a pole near 9e7 rad/s
        static_gain([[-1e12, 0.0], [0.0, -1e12]], ["v_pivot1", "v_pivot2"], ["F_sec1", "F_sec2"]),
    ],
)
def test_stiff_loop_is_refused_before_integrating(K):
    # before the rule these ran about a minute and ended in "did not converge"
    cl = closed_loop(None, "flexible", K)
    start = time.perf_counter()
    with pytest.raises(InputError, match="rad/s is above"):
        loop_integrals(cl, 200 / 3.6, "poor")
    assert time.perf_counter() - start < 10


def test_nearly_undamped_pole_is_refused_on_the_integral(capsys, tmp_path):
    # a carbody mode with zeta = 1e-7, free of the pivots (shape and slope zero there)
    x = [0.0, 3.0, 3.7, 6.0, 9.0, 13.2, 17.4, 20.4, 22.7, 23.4, 26.4]
    modes = [
        dict(
            f_hz=8.0, zeta=0.02, modal_mass=2e4,
            shape=[1, 0.6, 0.5, 0, -0.5, -1, -0.5, 0, 0.5, 0.6, 1],
        ),
        dict(
            f_hz=20.0, zeta=1e-7, modal_mass=1e4,
            shape=[1, 0.2, 0, -0.6, -0.3, 0.5, -0.3, -0.6, 0, 0.2, 1],
            slope=[0, -0.2, 0, -0.1, 0.1, 0, -0.1, 0.1, 0, 0.2, 0],
        ),
    ]  # fmt: skip
    lines = [f"x = {json.dumps(x)}"]
    for m in modes:
        lines += ["[[mode]]", *(f"{k} = {json.dumps(v)}" for k, v in m.items())]
    path = tmp_path / "m.toml"
    path.write_text("\n".join(lines) + "\n")
    start = time.perf_counter()
    argv = ["comfort", "--speed", "200", "--modes", str(path), "--method", "integral"]
    code, out, err = _run(capsys, *argv)
    assert time.perf_counter() - start < 10
    assert (code, out, err.count("\n")) == (2, "", 1)
    assert "damping ratio 1e-07 is below 1e-06" in err
    assert "--modes" in err
    code, out, err = _run(capsys, *argv[:-2], "--json")  # the covariance route takes it
    assert code == 0, err


def test_lqg_force_weight_outside_its_range_is_refused():
    # formerly ordqz's ValueError
    with pytest.raises(InputError, match="force_weight = 1e-12: must be from 1e-08 to 1"):
        lqg_design(None, 250.0, force_weight=1e-12)


@pytest.mark.parametrize("target", [1e-9, 1e9])
def test_lqg_unreachable_target_is_refused_quickly_with_the_range(target):
    # formerly a 25 s search (1e-9) and scipy's LinAlgError (1e9).  The exact forces of
    # Table 1 at 250 km/h span about 2e-4 N (rho = 1) to 3.5e5 N (rho = 1e-8), measured
    # by the exact closed-loop covariance; the stated range is the design plant's
    start = time.perf_counter()
    with pytest.raises(
        InputError, match=r"force_rms_target = (1e-09|1000000000.0): cannot be reached"
    ) as exc:
        lqg_design(None, 250.0, force_rms_target=target)
    assert time.perf_counter() - start < 10
    lo, hi = (
        float(v) for v in re.findall(r"about ([0-9.e+-]+) N to ([0-9.e+-]+) N", str(exc.value))[0]
    )
    assert 1e-4 < lo < 4e-4
    assert 2e5 < hi < 1e6


def test_simulate_refuses_a_large_controller_before_the_work(capsys, tmp_path):
    # order 300 for 600 s at 1 kHz: 320 × 6e5 = 1.9e8 > 5e7 modes × steps
    A, B, C, D = _generated(300)
    path = tmp_path / "k.json"
    data = {"A": A.tolist(), "B": B.tolist(), "C": C.tolist(), "D": D.tolist()}
    path.write_text(
        json.dumps({**data, "inputs": ["v_pivot1", "v_pivot2"], "outputs": ["F_sec1", "F_sec2"]})
    )
    start = time.perf_counter()
    code, out, err = _run(capsys, "simulate", "--speed", "200", "--controller", str(path))
    assert time.perf_counter() - start < 10
    assert (code, out, err.count("\n")) == (2, "", 1)
    assert "--controller = 'order 300'" in err
    assert "duration = 600 s" in err
    assert "5e+07" in err
    # above the order limit at any duration (the 2500-state case of 20 s went past 60 s, 7.5 GB)
    with pytest.raises(InputError, match=r"order 600.*above 500"):
        simulate(None, 200.0, duration=20.0, controller=_ss(*_generated(600)))
