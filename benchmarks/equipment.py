"""Benchmark of suspended equipment: the cost of its degrees of freedom and of losing the ± split.

Run: ``python benchmarks/equipment.py``.  Prints, side by side in one run, the
CPU time of preparing a new vehicle (``spectral_model``: matrices, poles and
residues) and of ``railss.comfort`` at 13 speeds (a new vehicle each call), and
of a sweep of 200 new vehicles, for the Table 1 vehicle without equipment,
with one item at the centre (the ± split kept) and with one off the centre
(the full eigenproblem), with the ratios to the bare vehicle.  Nothing is
asserted.  Times are CPU seconds of this process (``time.process_time``, best
of several runs) with one BLAS thread.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before numpy is imported
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import time

import numpy as np

from railss.covariance.spectral import spectral_model
from railss.ride.comfort_index import comfort
from railss.studies.sweep import sweep
from railss.vehicle.equipment import Equipment
from railss.vehicle.params import Vehicle

SPEEDS = np.linspace(60.0, 300.0, 13)
K_ZC = 0.6e6 * np.linspace(0.8, 1.2, 200)  # 200 new vehicles


def _best(fn, repeat: int = 5) -> float:
    best = np.inf
    for _ in range(repeat):
        t = time.process_time()
        fn()
        best = min(best, time.process_time() - t)
    return best


def main() -> None:
    cases = {
        "no equipment": Vehicle(),
        "item at the centre": Vehicle(equipment=(Equipment(1150.0, 7.7, 0.13, 13.2),)),
        "item off the centre": Vehicle(equipment=(Equipment(1150.0, 7.7, 0.13, 9.0),)),
    }
    counter = iter(range(10**9))

    def fresh(v: Vehicle) -> Vehicle:  # a new vehicle: nothing cached for it
        return v.replace(k_zc=0.6e6 * (1 + 1e-9 * next(counter)))

    print(f"{'case':<22} {'prepare [ms]':>12} {'ratio':>6} {'comfort 13 [ms]':>15} {'ratio':>6} "
          f"{'sweep 200 [s]':>13} {'ratio':>6}")  # fmt: skip
    base = None
    for name, v in cases.items():
        prep = _best(lambda v=v: spectral_model(fresh(v)), 20)
        cft = _best(lambda v=v: comfort(fresh(v), SPEEDS), 10)
        swt = _best(lambda v=v: sweep({"k_zc": K_ZC}, v, speeds_kmh=[250.0], models="flexible"), 3)
        row = (prep, cft, swt)
        base = base or row
        print(f"{name:<22} {1e3 * prep:12.3f} {prep / base[0]:6.2f} {1e3 * cft:15.3f} "
              f"{cft / base[1]:6.2f} {swt:13.3f} {swt / base[2]:6.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
