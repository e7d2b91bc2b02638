"""Run time of the 4-parameter, 13-speed optimisation of the Table 1 suspension.

Run: ``python benchmarks/optimize.py``.  The problem of
``examples/optimise_suspension.py``: ``k_zc``, ``c_zc``, ``k_zb`` and ``c_zb``
each within a factor of two of Table 1, the worst N_MV along the carbody over
13 speeds from 60 to 300 km/h (poor track, flexible carbody), the stroke held
at Table 1's.  Prints, side by side in one run:

* cold: a new Python process that imports railss and runs :func:`railss.optimize`
  (wall clock, import included);
* warm: the same call again in this process, memo cleared (every vehicle new),
  with ``scipy.optimize`` already imported (its import alone is most of the cold run);
* the exact evaluations it took, and what the same number of evaluations costs
  by central differences of the values alone (8 more values per evaluation:
  the route an optimiser without exact gradients would take).

Nothing is asserted.  The target is 5 s for the cold run.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import railss
from railss.model.memo import MEMO

SPEEDS = np.linspace(60.0, 300.0, 13)
NAMES = ("k_zc", "c_zc", "k_zb", "c_zb")

PROBLEM = """
import numpy as np, railss
v = railss.Vehicle()
speeds = np.linspace(60.0, 300.0, 13)
names = ("k_zc", "c_zc", "k_zb", "c_zb")
rows = railss.comfort(v, speeds, suspension=True).suspension
limit = max(r.rms for r in rows if r.name.startswith("d_sec"))
bounds = {n: (getattr(v, n) / 2, getattr(v, n) * 2) for n in names}
res = railss.optimize(v, params=bounds, speeds_kmh=speeds, constraints={"stroke_rms_m": limit})
"""


def cold() -> float:
    """Wall clock of a new process: import, the stroke limit and the optimisation."""
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", PROBLEM], check=True)
    return time.perf_counter() - t0


def warm() -> tuple[float, int, float]:
    """The optimisation in this process with the memo cleared: seconds, evaluations, objective."""
    import scipy.optimize  # noqa: F401 - imported once, outside the timing

    namespace: dict[str, object] = {}
    MEMO.clear()
    t0 = time.perf_counter()
    exec(PROBLEM, namespace)  # the benchmark's own problem text
    took = time.perf_counter() - t0
    res = namespace["res"]
    return took, res.evaluations, res.objective


def value_cost() -> float:
    """Seconds of one value of the objective (profile maximum at 13 speeds, new vehicle)."""
    v = railss.Vehicle()
    best = np.inf
    for k in range(5):
        MEMO.clear()
        design = v.replace(k_zc=v.k_zc * (1 + 1e-3 * k))
        t0 = time.perf_counter()
        railss.comfort(design, SPEEDS, profile=True, suspension=True)
        best = min(best, time.perf_counter() - t0)
    return best


def main() -> None:
    print(f"load average {os.getloadavg()[0]:.2f}")
    t_cold = min(cold() for _ in range(2))
    t_warm, n_eval, objective = warm()
    t_value = value_cost()
    t_fd = n_eval * (1 + 2 * len(NAMES)) * t_value
    print(f"{'':<44}{'seconds':>10}")
    print(f"{'cold: new process, import included':<44}{t_cold:10.2f}   (target 5 s)")
    print(f"{'warm: memo cleared':<44}{t_warm:10.2f}")
    print(f"{'evaluations':<44}{n_eval:10d}   objective {objective:.4f}")
    print(f"{'one value (profile + suspension, 13 speeds)':<44}{t_value:10.3f}")
    print(f"{'same evaluations by central differences':<44}{t_fd:10.2f}   ({t_fd / t_warm:.1f}x)")


if __name__ == "__main__":
    main()
