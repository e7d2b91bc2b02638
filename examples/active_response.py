"""
Closed-loop frequency response and N_MV along the carbody
=========================================================

Closed-loop frequency response at the three points, and N_MV along the carbody.

At 250 km/h, Table 1: the carbody acceleration per unit track irregularity
(the four axles with their exact delays, ``exp(iω tau_j)``, eq. 6) at the
front, centre and rear, for the passive vehicle, the skyhook and the LQG
design that each use 2 kN r.m.s. on the busier actuator (poor track); then
N_MV(x) along the carbody, passive against active.  The closed-loop response
is solved frequency by frequency from the second-order model
(:func:`railss.active.closedloop.loop_response`); with C = 0 it is checked against
the passive :func:`railss.ride.frequency.acceleration_response`.  Writes
``active_response.png``.

Usage: python examples/active_response.py [OUTPUT_DIR]   (default: ./railss-output)
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
from scipy.optimize import brentq

import railss
from railss.active.closedloop import closed_loop, loop_response
from railss.active.controllers import skyhook
from railss.design.lqg import lqg_design
from railss.ride.frequency import acceleration_response, delay_factors
from railss.vehicle.carbody import carbody_points, carbody_shape

SPEED = 250.0
BUDGET = 2000.0  # N r.m.s., busier actuator, poor track
F_HZ = np.logspace(-1, np.log10(30.0), 600)


def acceleration(vehicle, K, f_hz=F_HZ, speed=SPEED):
    """|acc(x, iω)| per unit irregularity at front, centre and rear, closed loop, (3, len(f))."""
    cl = closed_loop(vehicle, "flexible", K)
    w = 2 * np.pi * f_hz
    acc, _ = loop_response(cl, w)  # (N, nc, 4): carbody coordinates per axle
    phi = carbody_shape(vehicle, [x for _, x in carbody_points(vehicle)], 2)
    return np.einsum("pc,ncj,nj->pn", phi, acc, delay_factors(vehicle, speed / 3.6, w))


def busiest(K, vehicle):
    return max(a.force_rms_N for a in railss.comfort(vehicle, SPEED, controller=K).actuators)


def main(out_dir: Path) -> None:
    v = railss.Vehicle()
    passive = acceleration(v, skyhook(0.0))
    reference = acceleration_response(v, SPEED, f_hz=F_HZ).frdata[:, 0, :]
    assert np.allclose(passive, reference, rtol=1e-9, atol=0), "closed loop with C = 0 != passive"
    C = brentq(lambda c: busiest(skyhook(c), v) - BUDGET, 1.0, 2e6, rtol=1e-6)
    designs = {
        "passive": skyhook(0.0),
        f"skyhook C = {C / 1e3:.0f} kN s/m": skyhook(C),
        "LQG": lqg_design(v, SPEED, force_rms_target=BUDGET),
    }
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    for k, (point, ax) in enumerate(zip(("front", "centre", "rear"), axes.flat, strict=False)):
        for i, (name, K) in enumerate(designs.items()):
            ax.loglog(F_HZ, np.abs(acceleration(v, K)[k]), color=f"C{i}", label=name)
        ax.set_title(f"{point}: |acceleration / irregularity|, {SPEED:g} km/h")
        ax.set_xlabel("f [Hz]")
        ax.set_ylabel("[(m/s²)/m]")
        ax.set_ylim(1e-1, None)
        ax.legend(fontsize=8)
    ax = axes.flat[3]
    print(f"N_MV along the carbody, {SPEED:g} km/h, poor track (each active design: 2 kN r.m.s.)")
    for i, (name, K) in enumerate(designs.items()):
        prof = railss.comfort_profile(v, SPEED, controller=K)
        ax.plot(prof.x_m, prof.N_MV, color=f"C{i}", label=name)
        print(f"{name:>24}: max {prof.N_max:.3f} at x = {prof.x_max:.2f} m")
    ax.set_xlabel("x from the front end [m]")
    ax.set_ylabel("N_MV")
    ax.set_title(f"N_MV along the carbody, {SPEED:g} km/h, poor track")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out_dir / "active_response.png", dpi=100)
    plt.close(fig)
    print(out_dir / "active_response.png")


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("railss-output")
    out.mkdir(parents=True, exist_ok=True)
    main(out)
