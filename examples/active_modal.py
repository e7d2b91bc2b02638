"""
Modal skyhook and a centre actuator for bending
===============================================

Modal skyhook (bounce and pitch gains) and what a centre carbody actuator adds for bending.

At 250 km/h on the poor track, Table 1, exact closed-loop values:

1. modal skyhook: separate gains on the carbody bounce and pitch, estimated
   from the two pivot velocities (``skyhook(C)`` is ``modal_skyhook(2C, 2C a_c²)``);
2. the same plus a bending term: the velocity at the carbody centre, less its
   rigid-body part, fed to an ideal point actuator at the centre
   (``F_x13p2``); the first bending mode's closed-loop frequency ``f_b1`` and
   damping ratio show what it does;
3. the LQG design of :func:`railss.design.lqg.lqg_design` with and without the
   centre actuator, each actuator within 2 kN r.m.s.

Writes ``active_modal.png`` (N_MV along the carbody).  The documentation's
gallery (``RAILSS_GALLERY=1``) designs the LQG with the centre actuator only.

Usage: python examples/active_modal.py [OUTPUT_DIR]   (default: ./railss-output)
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np

import railss
from railss.active.closedloop import closed_loop
from railss.active.controllers import modal_skyhook, skyhook
from railss.design.lqg import lqg_design

SPEED = 250.0


def first_bending(K, vehicle):
    """Frequency (Hz) and damping ratio of the closed-loop first bending mode."""
    passive = closed_loop(vehicle, "flexible", skyhook(0.0)).poles
    ref = passive[np.argmin(np.abs(np.abs(passive) / (2 * np.pi) - 8.05) + (passive.imag < 0))]
    poles = closed_loop(vehicle, "flexible", K).poles
    p = poles[np.argmin(np.abs(poles - ref))]
    return abs(p) / (2 * np.pi), -p.real / abs(p)


def row(name, K, vehicle):
    result = railss.comfort(vehicle, SPEED, controller=K)
    prof = railss.comfort_profile(vehicle, SPEED, controller=K)
    N = " ".join(f"{r.N_MV:6.3f}" for r in result.rows)
    F = " ".join(f"{a.name}={a.force_rms_N:.0f}" for a in result.actuators)
    if K.nstates:  # a dynamic controller adds poles of its own: no one bending pole to follow
        mode = f"{'-':>6} {'-':>6}"
    else:
        f, zeta = first_bending(K, vehicle)
        mode = f"{f:6.2f} {zeta:6.3f}"
    print(f"{name:>34} {N} {prof.N_max:6.3f} {mode}  {F}")
    return prof


def main(out_dir: Path) -> None:
    v = railss.Vehicle()
    a2 = v.a_c**2
    print(f"{SPEED:g} km/h, poor track, Table 1; forces r.m.s. in N")
    print(
        f"{'controller':>34} {'front':>6} {'centre':>6} {'rear':>6} {'max':>6} "
        f"{'f_b1':>6} {'zeta':>6}  forces"
    )
    profiles = {"passive": row("passive", skyhook(0.0), v)}
    profiles["skyhook C = 100 kN s/m"] = row("skyhook C = 100 kN s/m", skyhook(1e5), v)
    for cb, cp in ((2e5, 4e5), (2e5, 8e5), (4e5, 1e5), (4e5, 4e5)):
        K = modal_skyhook(cb, cp * a2, vehicle=v)
        row(f"modal {cb / 1e3:.0f} kN s/m, {cp / 1e3:.0f} a_c² kN s", K, v)
    for ck in (3e4, 1e5, 3e5):
        K = modal_skyhook(2e5, 2e5 * a2, c_bending=ck, vehicle=v)
        prof = row(f"skyhook + centre {ck / 1e3:.0f} kN s/m", K, v)
    profiles["skyhook 100 kN s/m + centre 300 kN s/m"] = prof
    lqgs = (("LQG 2 kN, pivots only", ()), ("LQG 2 kN, + centre actuator", (v.L / 2,)))
    if os.environ.get("RAILSS_GALLERY"):  # the documentation's gallery: one LQG design
        lqgs = lqgs[1:]
    for name, act in lqgs:
        K = lqg_design(v, SPEED, force_rms_target=2000.0, actuators_x=act)
        profiles[name] = row(name, K, v)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for name, prof in profiles.items():
        ax.plot(prof.x_m, prof.N_MV, label=name)
    ax.set_xlabel("x from the front end [m]")
    ax.set_ylabel("N_MV")
    ax.set_title(f"N_MV along the carbody, {SPEED:g} km/h, poor track")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out_dir / "active_modal.png", dpi=100)
    plt.close(fig)
    print(out_dir / "active_modal.png")


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("railss-output")
    out.mkdir(parents=True, exist_ok=True)
    main(out)
