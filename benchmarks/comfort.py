"""Benchmark of the comfort index: batched speeds, vehicle preparation, profile maximum, CLI.

Run: ``python benchmarks/comfort.py [--base DIR]``.  Prints its figures; nothing is asserted.
The first table puts the columnar result (arrays, rows made on demand) next to
the former row-by-row result (tests/rowwise_reference.py, a frozen copy of
that code fed by the same covariances), both timed in this run, with the
covariance alone beside them (the whole Σ, ``covariance_batch``, and the variances
at the points that ``comfort`` asks for, ``point_variance_batch``).
With ``--base DIR`` (a checkout of an earlier commit, e.g.
``git worktree add --detach /tmp/base main~3``) the next table puts
``railss.comfort`` of that checkout next to this one's, passive and with the two
controllers of ``benchmarks/closedloop.py`` (a static skyhook, a 20-state
controller), at 1 and 1000 speeds, and passive with the 1000 speeds given as a
list of floats, both timed in this run (each in a fresh subprocess, the base
with ``PYTHONPATH=DIR``, in turns).

Times are CPU seconds of this process (``time.process_time``, best of several
runs) with one BLAS thread, so that other work on a shared machine inflates
them less than wall-clock time would; the CLI figure is wall-clock time.  Each
line puts the batched path next to the one-speed path it replaces, measured in
the same run.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before numpy is imported
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import json
import subprocess
import sys
import time

import numpy as np
from scipy.optimize import minimize_scalar

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
from rowwise_reference import rowwise_comfort  # the former rows

from railss.covariance.batched import covariance_batch, point_variance_batch
from railss.covariance.integral import covariance_integral
from railss.covariance.spectral import covariance_residue, spectral_model, spectral_of
from railss.covariance.stacked import stack_prepare
from railss.model.eom import carbody_points, carbody_shape, model_bending
from railss.model.prepared import new_model
from railss.ride.comfort_index import ComfortRow, comfort, n_mv
from railss.ride.comfort_profile import profile_max
from railss.track.spectra import check_speed
from railss.vehicle.params import Vehicle

A = 1.08e-6


def cpu(fn, repeat=7):
    """Best CPU time of ``repeat`` calls, s."""
    best = float("inf")
    for _ in range(repeat):
        t = time.process_time()
        fn()
        best = min(best, time.process_time() - t)
    return best


def comfort_one_speed(vehicle, speeds, model):
    """The rows of comfort() by the one-speed path: a loop over the speeds."""
    sm = spectral_model(vehicle, model, "en12299")  # prepared once, as comfort() does
    points = carbody_points(vehicle)
    phi = carbody_shape(vehicle, [p[1] for p in points], model_bending(model, vehicle))
    rows = []
    for v in speeds:
        S = covariance_residue(sm, check_speed(v) / 3.6, A)
        var = np.einsum("pa,ab,pb->p", phi, S, phi)
        for (label, xm), s2 in zip(points, var, strict=True):
            rows.append(ComfortRow(v, model, label, xm, float(n_mv(s2)), float(np.sqrt(s2))))
    return rows


def refined_max_scalar(vehicle, S, nb, x):
    """The profile maximum by a grid and bounded scalar minimisation (one Σ)."""

    def var(xx):
        phi = carbody_shape(vehicle, xx, nb)
        return np.einsum("pa,ab,pb->p", phi, S, phi)

    v = var(x)
    i = int(np.argmax(v))
    lo, hi = x[max(i - 1, 0)], x[min(i + 1, len(x) - 1)]
    res = minimize_scalar(
        lambda t: -var(np.array([t]))[0],
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-9 * vehicle.L},
    )
    return (float(res.x), -res.fun) if -res.fun > v[i] else (float(x[i]), v[i])


# timed the same way in this process and, for --base, in a subprocess on the base checkout
_TIMING = """
import os, json, sys, time
import numpy as np
import railss
sys.path.insert(0, "benchmarks")
from closedloop import controllers  # the static skyhook and the 20-state controller
v = railss.Vehicle()
loops = {"passive": None, **controllers()}
out = {}
for model in ("flexible", "rigid"):
    for name, K in loops.items():
        for n in (1, 1000):
            speeds = np.linspace(1.0, 500.0, n) if n > 1 else np.array([250.0])
            railss.comfort(v, speeds, models=model, controller=K)
            best = float("inf")
            for _ in range(21 if n == 1 else 7):
                t = time.process_time()
                railss.comfort(v, speeds, models=model, controller=K)
                best = min(best, time.process_time() - t)
            out[f"{model}|{name}|{n}"] = best / n * 1e6
    speeds = np.linspace(1.0, 500.0, 1000).tolist()  # a list of floats, as a script may give
    railss.comfort(v, speeds, models=model)
    best = float("inf")
    for _ in range(7):
        t = time.process_time()
        railss.comfort(v, speeds, models=model)
        best = min(best, time.process_time() - t)
    out[f"{model}|passive, a list|1000"] = best / 1000 * 1e6
print(json.dumps(out))
"""


def comfort_timings(path: str) -> dict:
    """µs per (speed, model) of ``railss.comfort`` of the checkout at ``path``."""
    env = {**os.environ, "PYTHONPATH": path}
    run = subprocess.run(
        [sys.executable, "-c", _TIMING],
        env=env,
        cwd=path,  # "-c" puts the working directory first on sys.path: the checkout's own
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(run.stdout)


def side_by_side(base: str, rounds: int = 3) -> None:
    """``railss.comfort`` here and at ``base``, best of ``rounds`` alternating runs."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    old, new = {}, {}
    for _ in range(rounds):
        for path, into in ((base, old), (here, new)):
            for key, value in comfort_timings(path).items():
                into[key] = min(into.get(key, float("inf")), value)
    print(f"comfort(), 3 points, us per (speed, model): base {base} | this checkout | ratio")
    for key in old:
        model, loop, n = key.split("|")
        print(f"  {model:8s} {loop:20s} {int(n):5d} speeds: {old[key]:8.2f} | {new[key]:8.2f} | "
              f"{old[key] / new[key]:5.2f}x")  # fmt: skip


def in_turns(fns: dict, rounds: int = 9) -> dict[str, float]:
    """Best CPU time of each function, taken in turn in each round (load changes hit all)."""
    best = dict.fromkeys(fns, float("inf"))
    for _ in range(rounds):
        for name, fn in fns.items():
            best[name] = min(best[name], cpu(fn, repeat=1))
    return best


def columnar_side_by_side(n: int = 1000) -> None:
    """The columnar ``comfort`` against the former rows at ``n`` speeds, us per (speed, model)."""
    v, speeds = Vehicle(), np.linspace(1.0, 500.0, n)
    print(f"comfort(), 3 points, {n} speeds, us per (speed, model), CPU time:")
    print("  model     covariance | points | former rows | columnar (ratio) | columnar + to_dict()")
    for model in ("flexible", "rigid"):
        sm = spectral_model(v, model, "en12299")
        comfort(v, speeds, models=model)
        phi = carbody_shape(v, [p[1] for p in carbody_points(v)], model_bending(model, v))
        fns = {
            "cov": lambda sm=sm: covariance_batch(sm, speeds / 3.6, A),
            "points": lambda sm=sm, phi=phi: point_variance_batch(sm, speeds / 3.6, A, phi),
            "old": lambda m=model: rowwise_comfort(speeds, models=m, track=A, vehicle=v),
            "new": lambda m=model: comfort(v, speeds, models=m, track=A),
            "dict": lambda m=model: comfort(v, speeds, models=m, track=A).to_dict(),
        }
        t = {k: x / n * 1e6 for k, x in in_turns(fns).items()}
        print(f"  {model:8s} {t['cov']:10.2f} | {t['points']:6.2f} | {t['old']:11.2f} | "
              f"{t['new']:8.2f} ({t['old'] / t['new']:4.2f}x) | {t['dict']:8.2f}")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--base", help="a checkout of the earlier code to time side by side")
    parser.add_argument("--rows", action="store_true", help="the first table only")
    args = parser.parse_args()
    columnar_side_by_side()
    if args.rows:
        return
    if args.base:
        side_by_side(args.base)
    v = Vehicle()
    print("comfort(), 3 points, us per (speed, model): batched | one-speed path | ratio")
    for model in ("flexible", "rigid"):
        for n in (1, 10, 100, 1000):
            speeds = np.linspace(1.0, 500.0, n) if n > 1 else np.array([250.0])
            comfort(v, speeds, models=model)  # prepared once per vehicle and model
            t_new = cpu(lambda s=speeds, m=model: comfort(v, s, models=m))
            rep = 3 if n == 1000 else 7
            t_old = cpu(lambda s=speeds, m=model: comfort_one_speed(v, s, m), repeat=rep)
            print(f"  {model:8s} {n:5d} speeds: {t_new / n * 1e6:8.2f} | "
                  f"{t_old / n * 1e6:8.2f} | {t_old / t_new:6.1f}x")  # fmt: skip

    print("preparing a new vehicle (physical model, ± eigenproblems, residues, tables), ms")
    vehicles = [v.replace(k_zc=0.6e6 * (1 + 1e-4 * i)) for i in range(1, 201)]
    for model in ("flexible", "rigid"):

        def prepare(m=model):
            for w in vehicles:
                spectral_of(new_model(w, m)).batch_tables  # noqa: B018

        print(f"  {model:8s} {cpu(prepare, repeat=3) / len(vehicles) * 1e3:.3f} ms")
    print("  stacked, 256 vehicles of one geometry (as in a sweep batch), ms per vehicle")
    batch = [v.replace(EI=e) for e in np.linspace(1.5e9, 9.5e9, 256)]
    for model in ("flexible", "rigid"):
        t = cpu(lambda m=model: stack_prepare(batch, m), repeat=3)
        print(f"  {model:8s} {t / len(batch) * 1e3:.3f} ms")

    print("maximum of N_MV along the carbody (265 points, refined), us per (speed, model)")
    speeds = np.linspace(1.0, 500.0, 1000)
    grid = np.linspace(0.0, v.L, 265)
    for model in ("flexible", "rigid"):
        S = covariance_batch(spectral_model(v, model), speeds / 3.6, A)
        nb = model_bending(model, v)
        t_batch = cpu(lambda S=S, m=model: profile_max(v, m, S))
        t_single = cpu(lambda S=S, m=model: [profile_max(v, m, s) for s in S[::20]]) / 50
        t_old = cpu(lambda S=S, nb=nb: [refined_max_scalar(v, s, nb, grid) for s in S[::20]]) / 50
        x_old = np.array([refined_max_scalar(v, s, nb, grid)[0] for s in S[::20]])
        x_new = profile_max(v, model, S[::20])[0]
        print(f"  {model:8s} batched (1000 speeds) {t_batch / len(S) * 1e6:6.2f}, one Σ at a "
              f"time {t_single * 1e6:6.1f}, grid + bounded scalar minimiser {t_old * 1e6:6.1f} "
              f"(largest |x difference| {np.max(np.abs(x_new - x_old)):.1e} m)")  # fmt: skip

    # side by side: covariance vs a direct integral accurate to 1e-6
    sm = spectral_model(v, "flexible")
    phi = carbody_shape(v, [p[1] for p in carbody_points(v)], 2)
    for kmh in (20.0, 250.0):
        V = kmh / 3.6
        t_int = cpu(lambda V=V: covariance_integral(sm, V, A, rtol=1e-6), repeat=3)
        t_cov = cpu(lambda V=V: covariance_batch(sm, [V], A), repeat=50)
        a = np.einsum("pa,ab,pb->p", phi, covariance_batch(sm, [V], A)[0], phi)
        b = np.einsum("pa,ab,pb->p", phi, covariance_integral(sm, V, A, rtol=1e-6)[0], phi)
        print(f"{kmh:5.0f} km/h: integral (rtol 1e-6) {t_int * 1e3:8.2f} ms, covariance "
              f"{t_cov * 1e3:.3f} ms, ratio {t_int / t_cov:8.0f}x, "
              f"max rel diff {np.max(np.abs(a / b - 1)):.1e}")  # fmt: skip

    walls = []
    for _ in range(3):
        t = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "railss.cli.main", "comfort", "--speed", "250"],
            check=True,
            capture_output=True,
        )
        walls.append(time.perf_counter() - t)
    print(f"railss comfort --speed 250 (whole process, wall clock): {min(walls):.2f} s")


if __name__ == "__main__":
    main()
