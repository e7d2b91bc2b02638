"""Shared fixtures and helpers: the Table 1 vehicle, perturbed vehicles, a refused call."""

import numpy as np
import pytest

from railss.vehicle.params import PARAMETER_NAMES, Vehicle


def perturbed_vehicle(seed: int, spread: float = 0.3) -> Vehicle:
    """Every parameter of Table 1 scaled by a random factor in [1 - spread, 1 + spread]."""
    rng = np.random.default_rng(seed)
    base = Vehicle()
    while True:
        values = {
            n: getattr(base, n) * rng.uniform(1 - spread, 1 + spread) for n in PARAMETER_NAMES
        }
        if values["a_b"] < values["a_c"] < values["L"] / 2:
            return Vehicle(**values)


@pytest.fixture
def table1():
    return Vehicle()


@pytest.fixture(autouse=True)
def _close_figures():
    """Close every matplotlib figure a test left open (only if matplotlib was imported)."""
    yield
    import sys

    plt = sys.modules.get("matplotlib.pyplot")
    if plt is not None:
        plt.close("all")


def ss_response(sys, omega) -> np.ndarray:
    """``C (iωI - A)⁻¹ B + D`` of a state-space system, (outputs, inputs, len(omega)).

    Solved directly, as a reference that does not depend on how python-control
    evaluates a system (with slycot installed it takes another, Hessenberg, route).
    """
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    eye = np.eye(A.shape[0])
    return np.stack([C @ np.linalg.solve(1j * w * eye - A, B) + D for w in omega], axis=-1)


def refused(call, name: str, rule: str):
    """The InputError of ``call()``, which must name ``name`` and hold ``rule`` in its rule.

    Warnings are errors meanwhile: a refusal that first warns (overflow, ...) fails.
    """
    import warnings

    from railss.errors import InputError

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError) as info:
            call()
    assert info.value.name == name, str(info.value)
    assert rule in info.value.rule, str(info.value)
    return info.value
