"""Cost of exact gradients: value alone, value + gradient of 7 parameters, central differences.

For a new vehicle at 13 speeds (one optimiser step) and one vehicle at 1000
speeds, prints side by side in one run:

* ``value``: ``comfort`` alone;
* ``old``: the former route of ``comfort(gradient=...)``: the values by
  ``comfort``, then the whole covariance matrix and its tangents by
  :func:`railss.covariance.gradient.covariance_tangents` (complex, every pole,
  every entry), reduced to the points afterwards;
* ``new``: ``comfort(gradient=...)`` as it is: the variances at the points and
  their tangents alone (:mod:`railss.covariance.gradient_batch`), the values
  once;
* the ratios to the value alone (targets 4× and 8×) and central differences
  (15 evaluations) for reference.

Then an equipped vehicle (one item off the centre): the value alone, the value
with the gradients of the geometric parameters ``eq1_x``, ``h_c``, ``h_b``
(matrix tangents, :mod:`railss.model.tangents`) and with those of the
coefficients ``eq1_mass``, ``eq1_freq``, ``eq1_zeta``, at 13 and 1000 speeds.

Then the suspension outputs with gradients at 13 speeds (the whole 10×10
matrix before, its diagonal now).  Each figure is the best of several runs,
old and new interleaved so that they see the same load; wall-clock time,
one BLAS thread (as the other benchmarks; set OPENBLAS_NUM_THREADS to
measure with more).
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads OpenBLAS

import time

import numpy as np

from railss.covariance.gradient import (
    covariance_tangents,
    lyapunov_tangents,
    near_speeds,
    residue_form,
)
from railss.ride import comfort_gradient
from railss.ride.comfort_index import comfort
from railss.track.standard import track_spectrum
from railss.vehicle.equipment import Equipment
from railss.vehicle.params import Vehicle

NAMES = ["k_zc", "c_zc", "k_thc", "k_zb", "c_zb", "c_thc", "c_xc"]
TARGET = {13: 4.0, 1000: 8.0}


def _former_solve(ch, offsets, V, track, standard, P=None, full=False):
    """The former ``_solve``: the whole matrix, then the entries asked for."""
    f = residue_form(ch, standard)
    S, dS = covariance_tangents(f, offsets, V, track)
    for i in np.flatnonzero(near_speeds(f, V, track)):
        S[i], dS[:, i] = lyapunov_tangents(ch, offsets, float(V[i]), track, standard)
    if full:
        return S, dS
    P = np.eye(S.shape[-1]) if P is None else P
    var = np.einsum("pa,sab,pb->sp", P, S, P)
    return var, np.einsum("pa,isab,pb->isp", P, dS, P)


def former(vehicle, speeds, **kw):
    """``comfort(gradient=...)`` as it was: values, then the design route on whole matrices."""
    result = comfort(vehicle, speeds)
    new, comfort_gradient._solve = comfort_gradient._solve, _former_solve
    try:
        points = [("front", 0.0), ("centre", vehicle.L / 2), ("rear", vehicle.L)]
        design = (kw.get("suspension", False), False, NAMES, None, None)
        args = (vehicle, ("flexible",), list(speeds), points, track_spectrum("poor"), "en12299")
        return comfort_gradient.with_design(result, *args, *design)
    finally:
        comfort_gradient._solve = new


def best(fns, repeat):
    """Best time of each function, the functions interleaved."""
    times = [[] for _ in fns]
    for i in range(repeat):
        for k, fn in enumerate(fns):
            t = time.perf_counter()
            fn(i)
            times[k].append(time.perf_counter() - t)
    return [min(t) for t in times]


def main():
    comfort(None, 200.0, gradient=NAMES)  # warm-up (imports)
    former(Vehicle(), [200.0])
    print(f"{'':16s}{'value':>10s}{'old':>10s}{'new':>10s}{'old x':>8s}{'new x':>8s}"
          f"{'target':>8s}{'central differences':>22s}")  # fmt: skip
    for n, repeat in ((13, 40), (1000, 9)):
        speeds = np.linspace(60, 300, n)

        def vehicle(i, n=n):  # a new vehicle each time: nothing memoised
            return Vehicle(k_zc=6e5 * (1 + 1e-3 * (i + 1) + n * 1e-6))

        value, old, new = best(
            [
                lambda i, s=speeds: comfort(vehicle(i), s),
                lambda i, s=speeds: former(vehicle(i + 1000), s),
                lambda i, s=speeds: comfort(vehicle(i + 2000), s, gradient=NAMES),
            ],
            repeat,
        )
        fd = 2 * len(NAMES) * value + value
        print(
            f"{n:5d} speeds  {value * 1e3:8.2f}ms{old * 1e3:8.2f}ms{new * 1e3:8.2f}ms"
            f"{old / value:7.2f}x{new / value:7.2f}x{TARGET[n]:7.0f}x"
            f"{fd * 1e3:12.2f}ms ({fd / value:.0f}x)"
        )
    geometric, coefficients = ["eq1_x", "h_c", "h_b"], ["eq1_mass", "eq1_freq", "eq1_zeta"]
    print(f"{'equipped':16s}{'value':>10s}{'x, h_c, h_b':>14s}{'mass, f, zeta':>16s}")
    for n, repeat in ((13, 30), (1000, 7)):
        speeds = np.linspace(60, 300, n)

        def equipped(i, n=n):  # a new vehicle each time: nothing memoised
            return Vehicle(equipment=(Equipment(1000.0, 8.0, 0.1, 8.0 + 1e-4 * i + 1e-7 * n),))

        value, geo, coef = best(
            [
                lambda i, s=speeds: comfort(equipped(i), s),
                lambda i, s=speeds: comfort(equipped(i + 1000), s, gradient=geometric),
                lambda i, s=speeds: comfort(equipped(i + 2000), s, gradient=coefficients),
            ],
            repeat,
        )
        print(
            f"{n:5d} speeds  {value * 1e3:8.2f}ms{geo * 1e3:8.2f}ms ({geo / value:.2f}x)"
            f"{coef * 1e3:8.2f}ms ({coef / value:.2f}x)"
        )
    speeds = np.linspace(60, 300, 13)
    old, new = best(
        [
            lambda i: former(Vehicle(k_zb=1.1e6 * (1 + 1e-4 * i)), speeds, suspension=True),
            lambda i: comfort(
                Vehicle(k_zb=1.1e6 * (1 - 1e-4 * i)), speeds, gradient=NAMES, suspension=True
            ),
        ],
        20,
    )
    print(
        f"suspension outputs + gradient(7), 13 speeds: old {old * 1e3:.2f} ms | "
        f"new {new * 1e3:.2f} ms | {old / new:.1f}x faster"
    )


if __name__ == "__main__":
    main()
