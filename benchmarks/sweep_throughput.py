"""Sweep throughput: cases per second, serial and on a local Dask cluster of 2 workers.

A case is one vehicle at one speed: both models, the three reference points and
the maximum of N_MV(x) along the carbody (265-point profile, refined).  The
main grid sweeps EI over N_CASES values at 200 km/h, so every case has a new
vehicle (its own eigen-decomposition).  One run prints, side by side:

* serial cases/s;
* Dask, 2 single-threaded worker processes, with the cluster already running;
* Dask including the cluster's start-up (and shut-down);
* the speed-up over serial and the parallel efficiency (speed-up / 2);
* a control: the serial sweep in two processes at once, which says how much of
  two cores the machine gives (on a shared machine, often less than two);
* for reference, a grid of 40 vehicles x 250 speeds (speeds batched per vehicle).

BLAS runs single-threaded (the workers inherit the setting).  Wall-clock times
count; the CPU time of the serial runs is printed too, a figure that other
work on a shared machine disturbs less.

Usage: python benchmarks/sweep_throughput.py [N_CASES]   (default 10000)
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

SPEED = 200.0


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


def _serial_seconds(n: int) -> float:
    """Wall-clock seconds of the serial sweep of n cases (after a first, untimed study)."""
    sweep(axes={"EI": [3e9]}, speeds_kmh=SPEED)
    t0 = time.perf_counter()
    sweep({"EI": np.linspace(1.5e9, 9.5e9, n)}, speeds_kmh=SPEED)
    return time.perf_counter() - t0


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 10_000
    axes = {"EI": np.linspace(1.5e9, 9.5e9, n)}
    sweep(axes={"EI": [3e9]}, speeds_kmh=SPEED)  # imports and first-call set-up, not timed

    t_serial, serial = timed(
        "serial (a new vehicle every case)", n, lambda: sweep(axes, speeds_kmh=SPEED), cpu=True
    )
    t0 = time.perf_counter()
    with dask_executor(workers=2) as ex:
        start = time.perf_counter() - t0
        # "running": every worker has imported railss (as after a first study)
        distributed.default_client().run(importlib.import_module, "railss.studies.sweep")
        print(f"{'(local Dask cluster start-up, 2 processes)':<46} {'':>13}  {start:7.2f} s")
        t_dask, dask = timed(
            "Dask, 2 workers (cluster already running)",
            n,
            lambda: sweep(axes, speeds_kmh=SPEED, engine=Engine(executor=ex)),
        )
    total = time.perf_counter() - t0
    print(
        f"{'Dask, 2 workers, start-up included':<46} {n:7d} cases  {total:7.2f} s  "
        f"{n / total:8.0f} cases/s"
    )
    print(
        f"speed-up over serial, cluster running: {t_serial / t_dask:.2f}x "
        f"(parallel efficiency {t_serial / t_dask / 2:.2f}); "
        f"start-up included: {t_serial / total:.2f}x"
    )
    with ProcessPoolExecutor(2) as pool:
        both = list(pool.map(_serial_seconds, [n, n]))
    print(
        f"control, the serial sweep in 2 processes at once: {both[0]:.2f} s and {both[1]:.2f} s "
        f"(the machine gives {2 * t_serial / max(both):.2f} of 2 cores)"
    )
    same = dask.rows == serial.rows and dask.to_dict() == serial.to_dict()
    print(f"Dask results identical to serial: {'yes' if same else 'NO'}")

    speeds = np.linspace(20.0, 300.0, 250)
    fixed = {"EI": np.linspace(1.5e9, 9.5e9, 40)}
    timed(
        "serial, 40 vehicles x 250 speeds",
        40 * 250,
        lambda: sweep(fixed, speeds_kmh=speeds),
        cpu=True,
    )
    if not same:
        sys.exit(1)


if __name__ == "__main__":
    main()
