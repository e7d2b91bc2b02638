"""Sweep throughput: cases per second, serial, on 2 forked workers and on a local Dask cluster.

A case is one vehicle at one speed: the three reference points and the maximum
of N_MV(x) along the carbody (265-point profile, refined).  The main grid is
the command ``railss sweep --param EI --range 1e9:1e10:N --speed 250 --model
flexible``: every case has a new vehicle (its own eigen-decomposition).  One
run prints, side by side:

* serial cases/s;
* new: 2 worker processes forked from this one (``Engine(workers=2)``, the
  default of ``--workers 2``), start-up and shut-down included;
* old: a local Dask cluster of 2 single-threaded worker processes (what
  ``--workers 2`` started before, ``Engine(workers=2, local="dask")``), start-up
  and shut-down included, and with the cluster already running;
* the speed-ups over serial and the parallel efficiency (speed-up / 2);
* whether each parallel result is identical to the serial one (every row, and
  the CSV text byte for byte);
* the crossover: serial against 2 forked workers for growing numbers of cases;
* a control: the serial sweep in two processes at once, which says how much of
  two cores the machine gives (on a shared machine, often less than two);
* for reference, a grid of 40 vehicles x 250 speeds (speeds batched per vehicle).

BLAS runs single-threaded (the workers inherit the setting).  Wall-clock times
count; the CPU time of the serial runs is printed too, a figure that other
work on a shared machine disturbs less.

Usage: python benchmarks/sweep_throughput.py [N_CASES]   (default 40000)
"""

from __future__ import annotations

import importlib
import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import sys  # noqa: E402
import time  # noqa: E402
from concurrent.futures import ProcessPoolExecutor  # noqa: E402

import distributed  # noqa: E402
import numpy as np  # noqa: E402

from railss.engine import Engine, dask_executor  # noqa: E402
from railss.studies.sweep import sweep  # noqa: E402

SPEED = 250.0
MODEL = "flexible"


def timed(label: str, n_cases: int, fn, cpu: bool = False) -> tuple[float, object]:
    """Run ``fn``; print wall-clock cases/s (and this process's CPU-time cases/s)."""
    t0, c0 = time.perf_counter(), time.process_time()
    result = fn()
    dt, dc = time.perf_counter() - t0, time.process_time() - c0
    extra = f"  (CPU time: {n_cases / dc:6.0f} cases/s)" if cpu else ""
    print(
        f"{label:<46} {n_cases:7d} cases  {dt:7.2f} s  {n_cases / dt:8.0f} cases/s{extra}",
        flush=True,
    )
    return dt, result


def run(n: int, engine: Engine | None = None):
    """The sweep of ``railss sweep --param EI --range 1e9:1e10:n --speed 250 --model flexible``."""
    axes = {"EI": np.linspace(1e9, 1e10, n)}
    return sweep(axes, speeds_kmh=SPEED, models=MODEL, engine=engine)


def _serial_seconds(n: int) -> float:
    """Wall-clock seconds of the serial sweep of n cases (after a first, untimed study)."""
    run(1)
    t0 = time.perf_counter()
    run(n)
    return time.perf_counter() - t0


def identical(a, b) -> bool:
    """The same rows, and the same CSV text."""
    return a.rows == b.rows and a.to_csv() == b.to_csv()


def crossover() -> None:
    """Serial against 2 forked workers (start-up included) for growing numbers of cases."""
    print("crossover, wall clock s (best of 3): serial | 2 forked workers | speed-up")
    for n in (256, 512, 1024, 2048, 4096, 8192):
        best = [float("inf"), float("inf")]
        for _ in range(3):
            for i, engine in enumerate((None, Engine(workers=2))):
                t0 = time.perf_counter()
                run(n, engine)
                best[i] = min(best[i], time.perf_counter() - t0)
        print(f"  {n:6d} cases  {best[0]:6.3f} | {best[1]:6.3f} | {best[0] / best[1]:5.2f}x")


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 40_000
    run(1)  # imports and first-call set-up, not timed
    t_serial, serial = timed("serial (a new vehicle every case)", n, lambda: run(n), cpu=True)
    t_fork, forked = timed(
        "new: 2 forked workers, start-up included", n, lambda: run(n, Engine(workers=2))
    )
    t0 = time.perf_counter()
    with dask_executor(workers=2) as ex:
        start = time.perf_counter() - t0
        # "running": every worker has imported railss (as after a first study)
        distributed.default_client().run(importlib.import_module, "railss.studies.sweep")
        print(f"{'(local Dask cluster start-up, 2 processes)':<46} {'':>13}  {start:7.2f} s")
        t_dask, dask = timed(
            "old: Dask, 2 workers (cluster already running)",
            n,
            lambda: run(n, Engine(executor=ex)),
        )
    total = time.perf_counter() - t0
    print(
        f"{'old: Dask, 2 workers, start-up included':<46} {n:7d} cases  {total:7.2f} s  "
        f"{n / total:8.0f} cases/s"
    )
    print(
        f"speed-up over serial, start-up included: new {t_serial / t_fork:.2f}x "
        f"(parallel efficiency {t_serial / t_fork / 2:.2f}) | old {t_serial / total:.2f}x; "
        f"Dask with its cluster running: {t_serial / t_dask:.2f}x"
    )
    with ProcessPoolExecutor(2) as pool:
        both = list(pool.map(_serial_seconds, [n, n]))
    print(
        f"control, the serial sweep in 2 processes at once: {both[0]:.2f} s and {both[1]:.2f} s "
        f"(the machine gives {2 * t_serial / max(both):.2f} of 2 cores)"
    )
    same = identical(forked, serial) and identical(dask, serial)
    print(f"forked and Dask results identical to serial (rows, CSV): {'yes' if same else 'NO'}")
    crossover()
    speeds = np.linspace(20.0, 300.0, 250)
    fixed = {"EI": np.linspace(1.5e9, 9.5e9, 40)}
    timed(
        "serial, 40 vehicles x 250 speeds, both models",
        40 * 250,
        lambda: sweep(fixed, speeds_kmh=speeds),
        cpu=True,
    )
    if not same:
        sys.exit(1)


if __name__ == "__main__":
    main()
