"""Benchmark of the closed loop's joint-state form, taken at the speeds of the fallback.

Run: ``python benchmarks/fallback.py``.  Where a shaping-filter pole ``-V Ω``
comes within the relative gap 1e-5 of a real closed-loop pole
(:func:`railss.active.loopbatch.loop_fallback_speeds`), ``comfort()`` takes the
joint-state form (``railss.active.loopcov._modal_covariance``) at that speed.
Prints, side by side in one run, its former arrangement (one pass per axle
pair, written out below as ``former``) and the present one (every pair at once),
per speed and for the controllers of ``benchmarks/closedloop.py``, with their
largest difference; then ``railss.comfort`` at 1000 speeds from 250 to 500 km/h
with the 20-state controller (two fallback speeds among them) on both, and at 1000
speeds from 1 to 250 km/h (none).  CPU time, one BLAS thread, best of several
runs taken in turns.  Nothing is asserted.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before numpy is imported
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from unittest import mock

import numpy as np
from closedloop import controllers, side_by_side

from railss.active import loopbatch, loopcov
from railss.active.closedloop import closed_loop
from railss.active.loopbatch import loop_fallback_speeds
from railss.ride.comfort_index import comfort
from railss.vehicle.params import Vehicle

A = 1.08e-6


def _phi_former(p, s, dt):
    z = (p - s) * dt
    near = np.abs(z) < 0.1
    with np.errstate(divide="ignore", invalid="ignore"):
        far = (np.exp(p * dt) - np.exp(s * dt)) / (p - s)
    zn = np.where(near, z, 0.0)
    series = 1 + zn / 2 + zn**2 / 6 + zn**3 / 24 + zn**4 / 120 + zn**5 / 720 + zn**6 / 5040
    return np.where(near, np.exp(s * dt) * dt * series, far)


def former(cl, V, track):
    """The joint-state form as it was: the same P, one pass per axle pair."""
    md = loopcov._modal(cl)
    p = md.poles
    P, Wf, s0 = loopcov._joint_state(md, V, track)
    Wi = np.linalg.inv(Wf)
    tau = md.offsets / V
    lag = tau[md.j] - tau[md.k]
    Cf = np.stack([md.De, md.Dd], axis=2)
    X = np.zeros((md.r.shape[2],) * 2, dtype=complex)
    for jj, kk_, dt, w in zip(md.j, md.k, lag, md.weight, strict=True):
        Ef = (Wf * np.exp(s0 * dt)) @ Wi
        Q = sum(np.outer(_phi_former(p, s0[i], dt), Wi[i]) for i in range(2))
        rj = md.r[jj]
        T = np.concatenate([Cf[jj] @ Ef + rj.T @ Q, rj.T * np.exp(p * dt)[None, :]], axis=1)
        Ck = np.concatenate([Cf[kk_], md.r[kk_].T], axis=1)
        X += w * (T @ P) @ Ck.conj().T
    X = X.real
    return X + X.T


def _on_former(fn):
    def run():
        with (
            mock.patch.object(loopcov, "_modal_covariance", former),
            mock.patch.object(loopbatch, "_modal_covariance", former),
        ):
            fn()

    return run


def main() -> None:
    v = Vehicle()
    ks = controllers()
    print("joint-state form at one speed (100 km/h), CPU ms: former | present (ratio) | max diff")
    for model in ("flexible", "rigid"):
        for name, K in ks.items():
            cl = closed_loop(v, model, K)
            V = 100 / 3.6
            a, b = former(cl, V, A), loopcov._modal_covariance(cl, V, A)
            diff = np.max(np.abs(a - b) / np.sqrt(np.outer(np.diag(a), np.diag(a))))
            fns = {
                "old": lambda cl=cl, V=V: [former(cl, V, A) for _ in range(20)],
                "new": lambda cl=cl, V=V: [loopcov._modal_covariance(cl, V, A) for _ in range(20)],
            }
            t = {k: x * 1e3 for k, x in side_by_side(fns, 20, rounds=9).items()}
            print(f"  {model:8s} {name:20s} {t['old']:6.3f} | {t['new']:6.3f} "
                  f"({t['old'] / t['new']:4.2f}x) | {diff:.1e}")  # fmt: skip
    K = ks["20-state controller"]
    print("comfort(), 20-state controller, 1000 speeds, CPU µs per (speed, model):")
    for lo, hi in ((250, 500), (1, 250)):
        speeds = np.linspace(lo, hi, 1000)
        for model in ("flexible", "rigid"):
            n_slow = int(loop_fallback_speeds(closed_loop(v, model, K), speeds / 3.6, A).sum())

            def call(m=model, speeds=speeds):
                comfort(v, speeds, models=m, controller=K, track=A)

            call()
            t = side_by_side({"old": _on_former(call), "new": call}, 1000, rounds=9)
            print(f"  {model:8s} {lo:3d}-{hi} km/h, {n_slow} fallback speeds: "
                  f"{t['old'] * 1e6:5.2f} | {t['new'] * 1e6:5.2f} "
                  f"({t['old'] / t['new']:4.2f}x)")  # fmt: skip


if __name__ == "__main__":
    main()
