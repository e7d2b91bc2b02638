"""
LQG against skyhook at the same actuator force
==============================================

An LQG design on the Padé design plant against the best skyhook of the same force.

At 250 km/h on the poor track, for force budgets of 1, 2 and 4 kN r.m.s. per
actuator:

* the skyhook ``F_sec_i = -C v_pivot_i`` whose busier actuator uses the
  budget (N_MV falls steadily with C, so it is the best skyhook within it);
* the LQG controller of :func:`railss.design.lqg.lqg_design` (pivot velocities and
  three accelerometers measured; weighted accelerations at the front, centre,
  rear and both ends penalised; order-8 Padé delays), its force weight tuned
  so that its busier actuator uses the budget exactly.

Both are judged exactly (``railss.comfort`` and ``comfort_profile`` with
``controller=``: axle delays exact); the LQG is also judged on its own design
plant (:func:`railss.design.lqg.design_comfort`), to show the Padé error.  Writes
``active_lqg.csv``.  The documentation's gallery (``RAILSS_GALLERY=1``) runs
the 2 kN budget only; the script runs all three.

Usage: python examples/active_lqg.py [OUTPUT_DIR]   (default: ./railss-output)
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

import railss
from railss.active.controllers import skyhook
from railss.design.lqg import design_comfort, lqg_design
from railss.io.output import write_atomic

SPEED = 250.0
BUDGETS = (1000.0, 2000.0, 4000.0)  # N r.m.s. per actuator
if os.environ.get("RAILSS_GALLERY"):  # the documentation's gallery: the middle budget only
    BUDGETS = (2000.0,)


def busiest(K, vehicle=None, speed=SPEED):
    """r.m.s. force of the busier actuator, exactly, N."""
    result = railss.comfort(vehicle, speed, controller=K)
    return max(a.force_rms_N for a in result.actuators)


def skyhook_for(budget, vehicle=None, speed=SPEED):
    """The skyhook gain whose busier actuator uses the budget, N·s/m."""
    return brentq(lambda C: busiest(skyhook(C), vehicle, speed) - budget, 1.0, 2e6, rtol=1e-6)


def judge(K, vehicle=None, speed=SPEED):
    """Exact N_MV at front, centre, rear, the maximum along the carbody and where, forces."""
    result = railss.comfort(vehicle, speed, controller=K)
    prof = railss.comfort_profile(vehicle, speed, controller=K)
    N = [r.N_MV for r in result.rows]
    return (*N, prof.N_max, prof.x_max, *(a.force_rms_N for a in result.actuators))


def main(out_dir: Path) -> None:
    v = railss.Vehicle()
    ends = [0.0, v.L]
    lines = ["budget_N,design,C_or_states,N_front,N_centre,N_rear,N_max,x_max_m,F_sec1_N,F_sec2_N"]
    passive = judge(skyhook(0.0))
    print(f"{SPEED:g} km/h, poor track, Table 1; exact closed-loop values")
    print(
        f"{'budget':>7} {'design':>22} {'front':>6} {'centre':>6} {'rear':>6} {'max':>6} "
        f"{'x_max':>6} {'F_sec1':>7} {'F_sec2':>7}"
    )

    def show(budget, name, values):
        nf, nc, nr, nmax, xmax, f1, f2 = values
        print(
            f"{budget:7.0f} {name:>22} {nf:6.3f} {nc:6.3f} {nr:6.3f} {nmax:6.3f} {xmax:6.2f} "
            f"{f1:7.0f} {f2:7.0f}"
        )

    show(0, "passive", passive)
    gaps = []
    for budget in BUDGETS:
        C = skyhook_for(budget)
        sky = judge(skyhook(C))
        K = lqg_design(v, SPEED, force_rms_target=budget)
        lqg = judge(K)
        show(budget, f"skyhook C={C / 1e3:.0f} kN s/m", sky)
        show(budget, f"LQG ({K.nstates} states)", lqg)
        assert lqg[3] < sky[3], "the LQG design must beat the skyhook at the worst point"
        lines.append(f"{budget:g},skyhook,{C:.6g}," + ",".join(f"{x:.6g}" for x in sky))
        lines.append(f"{budget:g},lqg,{K.nstates}," + ",".join(f"{x:.6g}" for x in lqg))
        # the Padé design plant's own prediction, at the three points and both ends
        N_pade, F_pade = design_comfort(K, v, SPEED, x=ends)
        exact = railss.comfort(v, SPEED, at=["front", "centre", "rear"], x=ends, controller=K)
        N_exact = np.array([r.N_MV for r in exact.rows])
        F_exact = np.array([a.force_rms_N for a in exact.actuators])
        gaps.append((budget, (N_pade - N_exact) / N_exact, (F_pade - F_exact) / F_exact))
    write_atomic(out_dir / "active_lqg.csv", "\n".join(lines) + "\n")
    print("\nPadé design plant (order 8) against the exact closed loop, (design - exact)/exact:")
    print(
        f"{'budget':>7} {'front':>7} {'centre':>7} {'rear':>7} {'x=0':>7} {'x=L':>7} {'forces':>15}"
    )
    for budget, dN, dF in gaps:
        print(
            f"{budget:7.0f} "
            + " ".join(f"{100 * d:+6.2f}%" for d in dN)
            + "  "
            + " ".join(f"{100 * d:+6.2f}%" for d in dF)
        )
    print(out_dir / "active_lqg.csv")


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("railss-output")
    out.mkdir(parents=True, exist_ok=True)
    main(out)
