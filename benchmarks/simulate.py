"""Timing of railss.timedomain.run and its stages: a 600 s run at 200 km/h (flexible, three points).

Prints the wall time of each stage and of the whole call, best of a few repeats,
the time of the predicted scatter at 200 km/h and at 0.1 km/h (its cost must not
grow as the speed falls), and the agreement of N_MV_time with the spectral N_MV
of eq. (29).
"""

from __future__ import annotations

import time

import numpy as np

from railss.covariance.spectral import spectral_model
from railss.model.eom import carbody_shape
from railss.timedomain import cascade, scatter
from railss.timedomain import run as sim
from railss.track import sampled as trackgen
from railss.vehicle.params import Vehicle

REPEATS = 3
SPEED_KMH = 200.0
DURATION = 600.0


def best(fn, repeats=REPEATS):
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    v = Vehicle()
    V = SPEED_KMH / 3.6
    dt = 1.0 / sim.DEFAULT_SAMPLE_RATE
    n = int(DURATION / dt) + 1
    t = dt * np.arange(n)
    sim.simulate(v, SPEED_KMH, duration=30.0)  # warm-up (imports, caches)

    t_track, (u, _) = best(lambda: trackgen.axle_inputs(v, V, t, rng=np.random.default_rng(0)))
    phi = carbody_shape(v, [3.7, 13.2, 22.7], 2)
    cas = cascade.modal_cascade(spectral_model(v, "flexible"), phi)
    t_resp, _ = best(lambda: cascade.weighted_response(cas, u, dt))
    t_all, res = best(lambda: sim.simulate(v, SPEED_KMH, duration=DURATION, seed=0))
    sm = spectral_model(v, "flexible")
    t_cv = {
        kmh: best(lambda kmh=kmh: scatter.predicted_scatter(sm, phi, kmh / 3.6, 1.080e-6, 585.0))[0]
        for kmh in (SPEED_KMH, 0.1)
    }
    t_slow, _ = best(lambda: sim.simulate(v, 0.1, duration=30.0, seed=0), repeats=1)

    print(
        f"railss simulate: {DURATION:g} s at {SPEED_KMH:g} km/h, flexible, "
        f"{sim.DEFAULT_SAMPLE_RATE:g} Hz ({n} steps, {4 * n} track samples)"
    )
    print(f"  track under four axles  {t_track:7.3f} s")
    print(f"  vehicle + Wa·Wb (modal) {t_resp:7.3f} s")
    print(f"  whole simulate() call   {t_all:7.3f} s   (best of {REPEATS})")
    print(f"  steps per second        {n / t_resp:9.3g}")
    for kmh, secs in t_cv.items():
        print(f"  predicted_scatter, {kmh:g} km/h {1e3 * secs:7.2f} ms")
    print(f"  simulate(), 30 s at 0.1 km/h {t_slow:6.3f} s")
    print(res.table())


if __name__ == "__main__":
    main()
