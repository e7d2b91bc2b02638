"""Benchmark of how the cost of ``railss.comfort`` grows with the model's order.

Run: ``python benchmarks/order.py``.  Per (speed, model), at 1000 speeds from 1
to 500 km/h and three points, CPU µs with one BLAS thread (best of several
calls, the cases taken in turn in each round), prepared once:

* the passive path: the Table 1 vehicle, rigid, then flexible with 2 to 12
  bending modes of the uniform beam (:class:`railss.vehicle.modaldata.BeamCarbody`);
* the closed-loop path: the flexible Table 1 vehicle with the static skyhook
  and with dynamic controllers of 0 to 40 states from the generator of
  ``benchmarks/closedloop.py`` (three actuators; 20 states is its
  "20-state controller").

Each line gives the fixed poles of the residue kernel (one of each conjugate
pair: complex, real) and the outputs of ``G_j`` (the points, then the
actuator signals the actuator table reads).  Last, a least-squares line
``a + b · poles`` per path, fitted over its cases with as many outputs.
Nothing is asserted.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before numpy is imported
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np
from closedloop import controllers, dynamic_controller, point_shapes, side_by_side

from railss.active import looppoints
from railss.active.closedloop import closed_loop
from railss.covariance import batched
from railss.covariance.spectral import spectral_model
from railss.ride.comfort_index import comfort
from railss.vehicle.modaldata import BeamCarbody
from railss.vehicle.params import Vehicle

N = 1000
SPEEDS = np.linspace(1, 500, N)


def passive_cases() -> dict:
    """{label: (kernel tables, call)} of the passive vehicle, rigid, then 2-12 bending modes."""
    cases = {}
    for nb in (0, 2, 4, 6, 8, 10, 12):
        v = Vehicle(carbody=BeamCarbody(n_bending=nb))
        model = "flexible" if nb else "rigid"
        comfort(v, SPEEDS, models=model)  # prepared once
        kt, _ = batched._point_tables(spectral_model(v, model, "en12299"), point_shapes(v, model))
        label = "rigid, Table 1" if not nb else f"flexible, {nb:2d} bending modes"
        cases[label] = (kt, lambda v=v, m=model: comfort(v, SPEEDS, models=m))
    return cases


def loop_cases() -> dict:
    """{label: (kernel tables, call)} of the flexible Table 1 vehicle with a controller."""
    v = Vehicle()
    ks = {"static skyhook": controllers()["static skyhook"]}
    ks |= {f"{n:2d}-state controller": dynamic_controller(n) for n in (0, 5, 10, 20, 30, 40)}
    cases = {}
    for name, K in ks.items():
        comfort(v, SPEEDS, models="flexible", controller=K)
        cl = closed_loop(v, "flexible", K)
        kt = looppoints._point_tables(cl, point_shapes(v, "flexible")).kernel
        cases[name] = (kt, lambda K=K: comfort(v, SPEEDS, models="flexible", controller=K))
    return cases


def main() -> None:
    print(f"railss.comfort at {N} speeds, 3 points, prepared once, CPU µs per (speed, model):")
    print("  path         case                          poles (complex, real)  outputs     µs")
    for path, cases in (("passive", passive_cases()), ("closed loop", loop_cases())):
        t = side_by_side({k: c[1] for k, c in cases.items()}, N, rounds=9)
        fit: dict[int, list] = {}
        for name, (kt, _) in cases.items():
            nh, nC, mo = len(kt.half), kt.n_complex, kt.R.shape[1] // 4
            fit.setdefault(mo, []).append((nh, t[name] * 1e6))
            print(f"  {path:12s} {name:29s} {nh:5d} ({nC:2d}, {nh - nC:2d})  {mo:12d} "
                  f"{t[name] * 1e6:6.2f}")  # fmt: skip
        for mo, pts in fit.items():
            if len(pts) > 2:
                b, a = np.polyfit(*np.array(pts).T, 1)
                print(f"  {path:12s} fit over the {len(pts)} cases with {mo} outputs: "
                      f"{a:.2f} µs + {b:.3f} µs per pole")  # fmt: skip


if __name__ == "__main__":
    main()
