"""Benchmark of LQG design at a force budget: the old bisection against the new secant.

Run: ``python benchmarks/design.py [SPEEDS]`` (default ``60,90,120,160,250,350``).
For each speed, one ``lqg_design(force_rms_target=2000)`` of Table 1 on the
poor track both ways, side by side in one run:

* old: the route of railss up to this change, reproduced here: a full
  redesign at each step (design plant, both Riccati equations by the direct
  solver, balanced truncation at the tolerance, the exact force) and false
  position (Illinois) on (log ρ, log F) to 0.1 %;
* new: :func:`railss.design.lqg.lqg_design` (the design plant and the
  estimator once, the regulator by Newton-Kleinman from the last gain, a
  safeguarded secant on log ρ at a fixed reduced order, 1 % below the budget);

then a 12-speed schedule by :func:`railss.design.scheduled_lqg` (warm starts
across speeds).  Prints the wall time, the number of designs and the busier
actuator's exact force.  One BLAS thread; nothing is asserted.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before numpy is imported
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import math
import sys
import time

import railss
from railss.design import lqg as L
from railss.design import scheduled_lqg
from railss.vehicle.params import Vehicle

TARGET = 2000.0


def old_design(vehicle, speed):
    """The previous lqg_design(force_rms_target=...): (controller, designs made)."""
    measured = L.DEFAULT_MEASURED
    sigma = L._noise(measured, None)
    args = (vehicle, speed, "flexible", ("front", "centre", "rear"), (0.0, vehicle.L), (), 8,
            "poor", 2)  # fmt: skip
    rho = 1e-4 * (1500.0 / TARGET) ** 1.25
    P = L._plant(*args, rho)
    z, y = L._split(P, measured)
    Lk = L._estimator(P, y, sigma)
    count = [0]

    def design(log_rho):
        P = L._plant(*args, math.exp(log_rho))
        K = L._controller(P, y, L._regulator(P, z), Lk, measured, 1e-5)
        count[0] += 1
        return K, L._force_rms(K, vehicle, speed, "flexible", "poor").max()

    step = math.log(4.0)
    a = math.log(rho)
    K, f = design(a)
    ga = math.log(f / TARGET)
    b, gb = a, ga
    while ga * gb > 0:
        a, ga = b, gb
        b = b + step if gb > 0 else b - step
        K, f = design(b)
        gb = math.log(f / TARGET)
    side = 0
    for _ in range(60):
        if abs(gb) <= 1e-3:
            break
        c = b - gb * (b - a) / (gb - ga)
        K, f = design(c)
        gc = math.log(f / TARGET)
        if gc * gb < 0:
            a, ga = b, gb
            side = 0
        else:
            ga = ga / 2 if side == 1 else ga
            side = 1
        b, gb = c, gc
    return K, count[0]


def busiest(K, speed):
    return max(a.force_rms_N for a in railss.comfort(None, speed, controller=K).actuators)


def main(speeds) -> None:
    v = Vehicle()
    L.lqg_design(v, 200.0, force_weight=1e-4)  # imports and caches warm
    print(f"LQG at {TARGET:g} N r.m.s. (busier actuator), Table 1, poor track; wall time, s")
    print(f"{'speed':>6} {'old [s]':>8} {'designs':>7} {'F [N]':>7}   "
          f"{'new [s]':>8} {'designs':>7} {'F [N]':>7}   {'ratio':>6}")  # fmt: skip
    total_old = total_new = 0.0
    for speed in speeds:
        t = time.perf_counter()
        K_old, n_old = old_design(v, speed)
        t_old = time.perf_counter() - t
        t = time.perf_counter()
        K_new, _, n_new = L._design(
            v, speed, "flexible", None, TARGET, L.DEFAULT_MEASURED, None,
            ("front", "centre", "rear"), None, (), 8, "poor", 2, 1e-5, None,
        )  # fmt: skip
        t_new = time.perf_counter() - t
        total_old, total_new = total_old + t_old, total_new + t_new
        print(
            f"{speed:6g} {t_old:8.2f} {n_old:7d} {busiest(K_old, speed):7.0f}   "
            f"{t_new:8.2f} {n_new:7d} {busiest(K_new, speed):7.0f}   {t_old / t_new:6.1f}"
        )
    print(f"{'all':>6} {total_old:8.2f} {'':7} {'':7}   {total_new:8.2f} {'':7} {'':7}   "
          f"{total_old / total_new:6.1f}")  # fmt: skip
    grid = [60, 70, 80, 90, 100, 115, 130, 150, 175, 200, 260, 350]
    t = time.perf_counter()
    scheduled_lqg(v, grid, force_rms_target=TARGET)
    dt = time.perf_counter() - t
    print(f"scheduled_lqg, {len(grid)} speeds: {dt:.2f} s, {dt / len(grid):.2f} s per speed")


if __name__ == "__main__":
    main(
        [
            float(s)
            for s in (sys.argv[1] if len(sys.argv) > 1 else "60,90,120,160,250,350").split(",")
        ]
    )
