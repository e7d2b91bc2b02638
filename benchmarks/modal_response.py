"""The time domain's modal recursion at large orders: per-mode loop (old) against blocks (new).

Prints old and new side by side in one run, and their largest difference.  The old
route (one pass over the record per mode and output) is written out here; the new one
is :func:`railss.timedomain.cascade.modal_response`.
"""

import time

import numpy as np

from railss.timedomain.cascade import _foh_filter, modal_response


def old(poles, inputs, outputs, u, dt):
    ys = [np.zeros((u.shape[0], c.shape[0])) for c in outputs]
    for v, lam in enumerate(poles):
        if lam.imag < 0:
            continue
        m = _foh_filter(lam, u @ inputs[v], dt)
        scale = 1.0 if lam.imag == 0 else 2.0
        for y, c in zip(ys, outputs, strict=True):
            for p in range(c.shape[0]):
                y[:, p] += scale * (c[p, v] * m).real
    return ys


def main():
    rng = np.random.default_rng(0)
    dt = 1e-3
    print(
        f"{'modes':>6} {'steps':>7} {'old [s]':>8} {'new [s]':>8} {'ratio':>6} {'max |diff|':>10}"
    )
    for n, steps in ((40, 600_000), (500, 60_000), (1000, 20_000)):
        half = -rng.uniform(1, 200, n // 2) + 1j * rng.uniform(0, 300, n // 2)
        poles = np.concatenate([half, half.conj()])
        inputs = rng.standard_normal((n, 8)) + 0j
        outputs = [rng.standard_normal((3, n)) + 0j, rng.standard_normal((6, n)) + 0j]
        u = rng.standard_normal((steps, 8))
        t0 = time.perf_counter()
        a = old(poles, inputs, outputs, u, dt)
        t1 = time.perf_counter()
        b = modal_response(poles, inputs, outputs, u, dt)
        t2 = time.perf_counter()
        diff = max(float(np.max(np.abs(x - y))) for x, y in zip(a, b, strict=True))
        ratio = (t1 - t0) / (t2 - t1)
        print(f"{n:6d} {steps:7d} {t1 - t0:8.2f} {t2 - t1:8.2f} {ratio:6.1f} {diff:10.2e}")


if __name__ == "__main__":
    main()
