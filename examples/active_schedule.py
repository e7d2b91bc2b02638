"""
A speed-scheduled LQG over the operating envelope
=================================================

A speed-scheduled LQG over the operating envelope, against passive and the best skyhook.

Table 1 on the poor track, 2 kN r.m.s. budget for the busier secondary
actuator, the exact closed loop (axle delays exact).  For each speed it
prints the maximum of N_MV along the whole carbody for

* the passive vehicle;
* the best plain skyhook at equal force (the gain whose busier actuator uses
  2 kN at that very speed: :func:`railss.design.schedule.skyhook_for_force`);
* the scheduled LQG (:func:`railss.design.scheduled_lqg`, rule ``nearest``),
  with the busier actuator's force,

then the largest and the median ratio to passive, and (full run) the
robustness rows at 250 km/h with m_c and J_c 25 % heavier and EI 20 % lower.

The default run is short (three design speeds, 80-100 km/h, the hard part of
the envelope).  ``--full`` designs the whole schedule, 14 speeds
60, 70, 80, 90, 100, 115, 130, 150, 175, 200, 230, 260, 300, 350 km/h, and
evaluates 60-350 km/h every 10 km/h and halfway between design speeds
(43 speeds).  Its results (docs/active.rst quotes them):

* at each design speed the better of the LQG and the plain skyhook at the
  budget (``structure="best"``): the skyhook at 60-100 km/h, the LQG from
  115 km/h;
* the largest N_max ratio to passive 0.479 (at 107.5 km/h), the median
  0.354; the force at most 2000 N at the design speeds and 2064 N between
  them (3.2 % over the budget, at 160 km/h); with LQG at every speed the
  largest ratio is 0.730 (at 90 km/h), the median 0.379;
* at 250 km/h: 0.352 × passive nominal; m_c and J_c 25 % heavier 0.301 ×;
  EI 20 % lower 0.254 × (each against the passive vehicle of the same
  variant).

Why: below about 110 km/h the axle delays are long and the LQG's estimator
(order-8 Padé delays) is wrong over most of the comfort band, while the
skyhook needs no model of the track.  Why this spacing: one design's
estimator models the axle delays and the track spectrum of its speed, and
below 100 km/h the delays are long (2(a_c +
a_b)/V is 1.3 s at 60 km/h) and N_MV changes fast with speed, so the designs
are 10 km/h apart there; above 130 km/h they are 25-50 km/h apart.  The
faster design takes the halfway point (``nearest``): an estimator tuned for
the shorter delays loses less a few km/h slower than the other way round.

Usage: python examples/active_schedule.py [OUTPUT_DIR] [--full]
(default ./railss-output; writes active_schedule.csv)
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import numpy as np

import railss
from railss.active.controllers import skyhook
from railss.design import scheduled_lqg, skyhook_for_force
from railss.io.output import write_atomic

BUDGET = 2000.0  # N r.m.s., the busier actuator
FULL = [60, 70, 80, 90, 100, 115, 130, 150, 175, 200, 230, 260, 300, 350]
SHORT = [80, 90, 100]


def evaluation_speeds(design):
    """Every 10 km/h over the schedule's range, the design speeds and the halfway points."""
    mids = [(a + b) / 2 for a, b in itertools.pairwise(design)]
    grid = np.arange(design[0], design[-1] + 1, 10.0).tolist()
    return sorted({float(v) for v in [*design, *mids, *grid]})


def main(out_dir: Path, full: bool) -> None:
    design = FULL if full else SHORT
    S = scheduled_lqg(None, design, force_rms_target=BUDGET, structure="best")
    lines = ["speed_kmh,kind,N_max_passive,N_max_skyhook,C_skyhook,N_max_lqg,F_max_lqg_N"]
    print(f"Table 1, poor track, {BUDGET:g} N r.m.s. budget; max of N_MV along the carbody")
    print(f"{'speed':>6} {'':1} {'passive':>8} {'skyhook':>8} {'ratio':>6} "
          f"{'LQG':>7} {'ratio':>6} {'F_LQG [N]':>9}")  # fmt: skip
    ratios = []
    for v in evaluation_speeds(design):
        passive = railss.comfort_profile(None, v).N_max
        C = skyhook_for_force(None, v, BUDGET)
        sky = railss.comfort_profile(None, v, controller=skyhook(C)).N_max
        lqg = railss.comfort_profile(None, v, controller=S).N_max
        F = max(a.force_rms_N for a in railss.comfort(None, v, controller=S).actuators)
        kind = ("S" if S.at(v).nstates == 0 else "L") if v in design else ""
        ratios.append(lqg / passive)
        print(f"{v:6.1f} {kind:1} {passive:8.3f} {sky:8.3f} {sky / passive:6.3f} "
              f"{lqg:7.3f} {lqg / passive:6.3f} {F:9.0f}")  # fmt: skip
        lines.append(f"{v},{kind or 'between'},{passive},{sky},{C},{lqg},{F}")
    print(f"largest ratio {max(ratios):.3f}, median {np.median(ratios):.3f} "
          "(targets 0.8 and 0.5; L, S: a design speed, LQG or skyhook)")  # fmt: skip
    if full:
        nominal = railss.Vehicle()
        print("robustness at 250 km/h, the nominal schedule:")
        for name, veh in (
            ("nominal", nominal),
            ("m_c, J_c +25 %", nominal.replace(m_c=1.25 * nominal.m_c, J_c=1.25 * nominal.J_c)),
            ("EI -20 %", nominal.replace(EI=0.8 * nominal.EI)),
        ):
            p = railss.comfort_profile(veh, 250.0).N_max
            k = railss.comfort_profile(veh, 250.0, controller=S).N_max
            print(f"  {name:<15} passive {p:.3f}  LQG {k:.3f}  ratio {k / p:.3f}")
    out_dir.mkdir(parents=True, exist_ok=True)
    write_atomic(out_dir / "active_schedule.csv", "\n".join(lines) + "\n")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--full"]
    main(Path(args[0]) if args else Path("railss-output"), "--full" in sys.argv[1:])
