"""Benchmark of closed-loop comfort: passive, static skyhook, a 20-state controller, the integral.

Run: ``python benchmarks/closedloop.py [--rows | --route | --split] [--former]``.
``--split`` prints only where a call's time goes at 1000 speeds (:func:`split`).  First, at 1000
speeds, the former closed-loop route against the present one, side by side in one run
(``--route``: this table alone): the covariance alone (the former residue kernel
``_residue_batch_former`` in ``loop_covariance_batch``; the present kernel with the whole
covariance; the present kernel with the comfort entries only, ``loop_point_batch``) and
``railss.comfort`` end to end (the former: the whole covariance by the former kernel and
``phi Σ phiᵀ`` after it, as ``comfort`` did; the present: ``loop_point_batch``).
``--former`` runs every later table on the former route.  Then, per (speed, model), the cost
of ``railss.comfort`` (three points, 200 speeds from 1 to 500 km/h) for the
passive vehicle and with two controllers in the loop, side by side in one run
and with the ratios to the passive cost, on two footings:

(a) prepared once: the passive vehicle's decomposition cached by ``comfort``
    (as in any second call), the closed loop cached by ``closed_loop`` (the
    same controller passed again) with its tables;
(b) preparation in every call: the passive cache cleared before each call,
    the closed loop built in the call (its cache cleared: wiring, plant,
    eigen-decomposition, residues and tables).

Then, at 1000 speeds, the columnar result (arrays, rows made on demand)
against the former row-by-row result (tests/rowwise_reference.py, a frozen
copy of that code fed by the same covariances), both timed in this run.
Then the covariance alone (``covariance_batch`` against ``loop_covariance_batch``,
footing a, no rows), and the direct frequency integral at two speeds against
the one-speed covariance.  Nothing is asserted.  Times are CPU seconds of this
process (``time.process_time``, best of several runs) with one BLAS thread.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")  # before numpy is imported
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import contextlib
import sys
import time
from unittest import mock

import control as ct
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
from rowwise_reference import rowwise_comfort  # the former rows

from railss.active import loopbatch, looppoints
from railss.active.closedloop import closed_loop
from railss.active.loopbatch import loop_covariance_batch
from railss.active.loopcov import loop_covariances, loop_integral
from railss.active.looppoints import loop_point_batch
from railss.covariance.batched import covariance_batch, rowwise_product
from railss.covariance.kernel import _BATCH
from railss.covariance.spectral import spectral_model
from railss.model.eom import carbody_points, carbody_shape
from railss.model.memo import MEMO
from railss.model.prepared import prepare
from railss.ride import comfort_index
from railss.ride.comfort_index import comfort
from railss.vehicle.params import Vehicle

A = 1.08e-6


def cpu(fn, repeat=9):
    """Best CPU time of ``repeat`` calls, s."""
    best = float("inf")
    for _ in range(repeat):
        t = time.process_time()
        fn()
        best = min(best, time.process_time() - t)
    return best


def dynamic_controller(n: int, seed: int = 1) -> ct.StateSpace:
    """A stable dynamic controller of ``n`` states, six measurements and three actuators.

    Random (``seed``) but fixed: ``n = 20`` is the "20-state controller" of
    :func:`controllers`; ``n = 0`` is a static gain of the same form.
    """
    rng = np.random.default_rng(seed)
    ins = ["v_pivot1", "v_pivot2", "acc_bogie1", "acc_centre", "d_sec2", "w_x3p7"]
    A = -np.diag(rng.uniform(5, 200, n)) + rng.normal(0, 3, (n, n))
    B = rng.normal(0, 1, (n, 6)) * np.array([1e2, 1e2, 5, 5, 5e2, 5e2])
    C = rng.normal(0, 1, (3, n)) * 10
    D = rng.normal(0, 1, (3, 6)) * np.array([1.5e3, 1.5e3, 5, 25, 5e3, 5e3])
    if not n:
        A, B, C = [], np.zeros((0, 6)), np.zeros((3, 0))
    return ct.ss(A, B, C, D, inputs=ins, outputs=["F_sec1", "F_sec2", "F_x13p2"])


def point_shapes(v, model: str) -> np.ndarray:
    """The carbody shapes at the three reference points (``PreparedModel.shapes``)."""
    return prepare(v, model).shapes(np.array([p[1] for p in carbody_points(v)]))


def controllers() -> dict[str, ct.StateSpace]:
    skyhook = ct.ss(
        [], [], [], -2e4 * np.eye(2), inputs=["v_pivot1", "v_pivot2"], outputs=["F_sec1", "F_sec2"]
    )
    return {"static skyhook": skyhook, "20-state controller": dynamic_controller(20)}


def _former_point_batch(cl, V, spec, phi, method="covariance"):
    """What ``comfort`` did before ``loop_point_batch``: the whole covariance, then phi Σ phiᵀ."""
    S, aux = loop_covariance_batch(cl, V, spec, method)
    form = (phi[:, :, None] * phi[:, None, :]).reshape(len(phi), -1)
    return rowwise_product(S.reshape(len(S), -1), form.T), aux


@contextlib.contextmanager
def former_route():
    """The former residue kernel and the former comfort assembly, for this block only."""
    with (
        mock.patch.object(loopbatch, "_residue_batch", loopbatch._residue_batch_former),
        mock.patch.object(comfort_index, "loop_point_batch", _former_point_batch),
    ):
        yield


def _on_former(fn):
    def run():
        with former_route():
            fn()

    return run


def route_side_by_side(v, ks, n: int = 1000) -> None:
    """The former closed-loop route against the present one at ``n`` speeds, footing (a)."""
    speeds = np.linspace(1, 500, n)
    V = speeds / 3.6
    print(f"closed-loop route at {n} speeds, footing (a), CPU us per (speed, model):")
    print("  model     controller          | covariance: former  whole  points (ratio)"
          " | comfort: former    new (ratio)")  # fmt: skip
    for model in ("flexible", "rigid"):
        phi = point_shapes(v, model)
        for name, K in ks.items():
            comfort(v, speeds, models=model, controller=K, track=A)
            cl = closed_loop(v, model, K)
            fns = {
                "cov_old": _on_former(lambda cl=cl: loop_covariance_batch(cl, V, A)),
                "cov_new": lambda cl=cl: loop_covariance_batch(cl, V, A),
                "pts_new": lambda cl=cl, phi=phi: loop_point_batch(cl, V, A, phi),
                "old": _on_former(
                    lambda m=model, K=K: comfort(v, speeds, models=m, controller=K, track=A)
                ),
                "new": lambda m=model, K=K: comfort(v, speeds, models=m, controller=K, track=A),
            }
            t = {k: x * 1e6 for k, x in side_by_side(fns, n, rounds=9).items()}
            print(f"  {model:8s}  {name:20s}|          {t['cov_old']:6.2f} {t['cov_new']:6.2f} "
                  f"{t['pts_new']:6.2f} ({t['cov_old'] / t['pts_new']:4.2f}x) |        "
                  f"{t['old']:6.2f} {t['new']:6.2f} ({t['old'] / t['new']:4.2f}x)")  # fmt: skip


def passive_fresh(v, speeds, model):
    MEMO.clear()  # the vehicle's prepared model, decomposition and tables made again
    comfort(v, speeds, models=model)


def loop_fresh(v, speeds, model, K):
    prepare(v, model).__dict__.pop("_derived", None)  # the closed loops kept on it: built again
    comfort(v, speeds, models=model, controller=K)


def line(model: str, t0: float, times: dict[str, float]) -> str:
    out = f"  {model:8s} passive {t0 * 1e6:5.1f} µs"
    for name, t in times.items():
        out += f" | {name} {t * 1e6:5.1f} µs ({t / t0:.2f}x)"
    return out


def side_by_side(fns: dict, n: int, rounds: int = 15) -> dict[str, float]:
    """Best CPU time per speed of each function, the functions taken in turn in each round.

    Taking them in turn keeps a change of the machine's load from favouring one.
    """
    best = dict.fromkeys(fns, float("inf"))
    for _ in range(rounds):
        for name, fn in fns.items():
            best[name] = min(best[name], cpu(fn, repeat=1))
    return {name: t / n for name, t in best.items()}


def columnar_side_by_side(v, ks, n: int = 1000) -> None:
    """The columnar ``comfort`` against the former rows at ``n`` speeds, footing (a)."""
    speeds = np.linspace(1, 500, n)
    print(f"result rows at {n} speeds, footing (a), CPU us per (speed, model):")
    print("  model     controller            covariance | former rows | columnar (ratio)")
    for model in ("flexible", "rigid"):
        for name, K in ks.items():
            comfort(v, speeds, models=model, controller=K)
            cl = closed_loop(v, model, K)
            fns = {
                "cov": lambda cl=cl: loop_covariance_batch(cl, speeds / 3.6, A),
                "old": lambda m=model, K=K: rowwise_comfort(
                    speeds, models=m, controller=K, track=A, vehicle=v
                ),
                "new": lambda m=model, K=K: comfort(v, speeds, models=m, controller=K, track=A),
            }
            t = {k: x * 1e6 for k, x in side_by_side(fns, n, rounds=7).items()}
            print(f"  {model:8s}  {name:20s} {t['cov']:10.2f} | {t['old']:11.2f} | "
                  f"{t['new']:8.2f} ({t['old'] / t['new']:4.2f}x)")  # fmt: skip


def split(v, ks, n: int = 1000) -> None:
    """Where the time of ``comfort()`` goes at ``n`` speeds, each part timed alone, in turns.

    The parts, in µs per speed: the kernel's elementwise work (``_products``: the
    reciprocals at the four shaping points, ``F(p) F(-p)``, the lag factors and the
    copy into the speed-major rows), and of it the lag factors alone (``complex_exp``
    and ``np.exp`` on the same arguments); the two products with the shared tables;
    the pair weights and the shaping poles' entries; the kernel and entries in all; then
    ``loop_point_batch`` (with the fallback test and the actuator entries) and ``comfort()``.
    """
    from railss.covariance import kernel as kn
    from railss.track.excitation import shaping_factor

    V = np.linspace(1, 500, n) / 3.6
    chunks = [V[i : i + _BATCH] for i in range(0, n, _BATCH)]
    sh = shaping_factor(A)  # the same track for every loop
    print(f"where the time goes at {n} speeds, footing (a), CPU us per (speed, model):")
    print("  model     controller           poles (complex, real) outputs | products (lag "
          "factors) tables  shaping | kernel | points  comfort")  # fmt: skip
    for model in ("flexible", "rigid"):
        phi = point_shapes(v, model)
        for name, K in ks.items():
            cl = closed_loop(v, model, K)
            pt = looppoints._point_tables(cl, phi)
            kt = pt.kernel
            x = [(kt.lags[1:3] / c[:, None]).T[:, None] for c in chunks]
            nC = kt.n_complex
            m = [-(-len(c) // kn._BLOCK) * kn._BLOCK for c in chunks]
            CL = [kn._products(kt, c, sh, mm) for c, mm in zip(chunks, m, strict=True)]
            G = [kn.residue_kernel(kt, c, sh, pt.T)[1:] for c in chunks]
            mo = kt.R.shape[1] // 4

            def tables(CL=CL, m=m, kt=kt, pt=pt):
                for (C, L), mm in zip(CL, m, strict=True):
                    np.matmul(C.reshape(mm // kn._BLOCK, kn._BLOCK, -1), pt.T)
                    np.matmul(L.reshape(mm // kn._BLOCK, 4 * kn._BLOCK, -1), kt.R)

            def shaping(G=G, kt=kt, pt=pt, mo=mo):
                for left, right in G:
                    W = kn._pair_weights(kt.dist, sh[1], sh[2])
                    np.matmul(W, right.reshape(len(right), 8, mo))
                    kn.shaped_entries(left, right, pt.u, pt.w)

            def kernel(kt=kt, pt=pt):
                for c in chunks:
                    _, left, right = kn.residue_kernel(kt, c, sh, pt.T)
                    kn.shaped_entries(left, right, pt.u, pt.w)

            q = kt.half
            fns = {
                "products": lambda kt=kt, m=m: [kn._products(kt, c, sh, mm)
                                                for c, mm in zip(chunks, m, strict=True)],
                "lags": lambda q=q, x=x, nC=nC: [(kn.complex_exp(q[:nC, None] * y),
                                                  np.exp(q[nC:, None].real * y)) for y in x],
                "tables": tables,
                "shaping": shaping,
                "kernel": kernel,
                "points": lambda cl=cl, phi=phi: loop_point_batch(cl, V, A, phi),
                "comfort": lambda m_=model, K=K: comfort(v, V * 3.6, models=m_, controller=K,
                                                         track=A),
            }  # fmt: skip
            t = {k: x * 1e6 for k, x in side_by_side(fns, n, rounds=9).items()}
            print(f"  {model:8s}  {name:20s} {len(q):3d} ({nC:2d}, {len(q) - nC:2d})"
                  f"{mo:14d}     | {t['products']:8.2f} ({t['lags']:4.2f})  {t['tables']:6.2f} "
                  f"{t['shaping']:8.2f} | {t['kernel']:6.2f} | {t['points']:6.2f} "
                  f"{t['comfort']:8.2f}")  # fmt: skip


def main() -> None:
    v = Vehicle()
    speeds = np.linspace(1, 500, 200)
    n = len(speeds)
    ks = controllers()
    for model in ("flexible", "rigid"):  # the caches filled once
        comfort(v, speeds, models=model)
        for K in ks.values():
            comfort(v, speeds, models=model, controller=K)

    if "--split" in sys.argv:  # this table alone
        split(v, ks)
        return
    route_side_by_side(v, ks)
    if "--route" in sys.argv:  # this table alone
        return
    if "--former" in sys.argv:  # every later table on the former route
        stack = contextlib.ExitStack()
        stack.enter_context(former_route())
        print("(the tables below on the former route)")
    columnar_side_by_side(v, ks)
    if "--rows" in sys.argv:  # this table alone
        return
    print(f"railss.comfort, 3 points, {n} speeds 1-500 km/h, CPU time per (speed, model):")
    print("(a) prepared once (passive decomposition cached, closed loop cached):")
    for model in ("flexible", "rigid"):
        fns = {"passive": lambda m=model: comfort(v, speeds, models=m)}
        for name, K in ks.items():
            fns[name] = lambda m=model, K=K: comfort(v, speeds, models=m, controller=K)
        t = side_by_side(fns, n)
        print(line(model, t.pop("passive"), t))
    print("(b) preparation in every call (passive cache cleared, closed loop built in the call):")
    for model in ("flexible", "rigid"):
        fns = {"passive": lambda m=model: passive_fresh(v, speeds, m)}
        for name, K in ks.items():
            fns[name] = lambda m=model, K=K: loop_fresh(v, speeds, m, K)
        t = side_by_side(fns, n)
        print(line(model, t.pop("passive"), t))
    for model in ("flexible", "rigid"):  # the caches filled again for what follows
        comfort(v, speeds, models=model)
        for K in ks.values():
            comfort(v, speeds, models=model, controller=K)

    print("the covariance alone, footing (a): covariance_batch | loop_covariance_batch:")
    V = speeds / 3.6
    for model in ("flexible", "rigid"):
        sm = spectral_model(v, model, "en12299")
        fns = {"passive": lambda sm=sm: covariance_batch(sm, V, A)}
        for name, K in ks.items():
            cl = closed_loop(v, model, K)
            fns[name] = lambda cl=cl: loop_covariance_batch(cl, V, A)
        t = side_by_side(fns, n, rounds=31)
        print(line(model, t.pop("passive"), t))

    print("direct integral (reference, rtol 1e-10) against the one-speed covariance, flexible:")
    phi = carbody_shape(v, [p[1] for p in carbody_points(v)], 2)
    for name, K in ks.items():
        cl = closed_loop(v, "flexible", K)
        for kmh in (20.0, 250.0):
            V = kmh / 3.6
            t_int = cpu(lambda V=V, cl=cl: loop_integral(cl, V, A), repeat=2)
            t_cov = cpu(lambda V=V, cl=cl: loop_covariances(cl, V, A), repeat=20)
            a = np.einsum("pa,ab,pb->p", phi, loop_covariances(cl, V, A)[0], phi)
            b = np.einsum("pa,ab,pb->p", phi, loop_integral(cl, V, A)[0], phi)
            print(
                f"  {name:20s} {kmh:5.0f} km/h: integral {t_int * 1e3:8.1f} ms, covariance "
                f"{t_cov * 1e3:.3f} ms, ratio {t_int / t_cov:6.0f}x, "
                f"max rel diff in N_MV {np.max(np.abs(np.sqrt(a / b) - 1)):.1e}"
            )


if __name__ == "__main__":
    main()
