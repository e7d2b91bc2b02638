"""
Skyhook: comfort against actuator force
=======================================

Skyhook at the pivots: N_MV against r.m.s. actuator force, 100-300 km/h, poor track.

For each speed and skyhook gain C (``F_sec_i = -C v_pivot_i``), the exact
closed-loop N_MV at the front, centre and rear and its maximum along the whole
carbody (``comfort_profile``), against the r.m.s. force of the busier
actuator.  C = 0 is the passive vehicle.  Writes ``active_skyhook.csv`` and
``active_skyhook.png`` (the trade-off) into the output directory.

Usage: python examples/active_skyhook.py [OUTPUT_DIR]   (default: ./railss-output)
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt

import railss
from railss.active.controllers import skyhook
from railss.io.output import write_atomic

SPEEDS = (100.0, 150.0, 200.0, 250.0, 300.0)
GAINS = (0.0, 1e4, 2e4, 3e4, 5e4, 7e4, 1e5, 1.5e5, 2e5)  # N·s/m per actuator


def trade_off(vehicle=None, speeds=SPEEDS, gains=GAINS, track="poor"):
    """Rows (speed, C, N front, centre, rear, N max, x of the max, force rms max, stroke max)."""
    rows = []
    for C in gains:
        K = skyhook(C)
        result = railss.comfort(vehicle, speeds, track=track, controller=K)
        for v in speeds:
            N = {r.point: r.N_MV for r in result.rows if r.speed_kmh == v}
            act = [a for a in result.actuators if a.speed_kmh == v]
            prof = railss.comfort_profile(vehicle, v, track=track, controller=K)
            force = max(a.force_rms_N for a in act)
            stroke = max(a.stroke_rms_m for a in act)
            rows.append(
                (v, C, N["front"], N["centre"], N["rear"], prof.N_max, prof.x_max, force, stroke)
            )
    return rows


def main(out_dir: Path) -> None:
    rows = trade_off()
    header = "speed_kmh,C_Ns_per_m,N_front,N_centre,N_rear,N_max,x_max_m,force_rms_N,stroke_rms_m"
    lines = [header] + [",".join(f"{v:.6g}" for v in r) for r in rows]
    write_atomic(out_dir / "active_skyhook.csv", "\n".join(lines) + "\n")
    print("Skyhook at the pivots, Table 1, poor track (force: the busier actuator, r.m.s.)")
    print(
        f"{'V [km/h]':>8} {'C [kN s/m]':>10} {'front':>6} {'centre':>6} {'rear':>6} "
        f"{'max':>6} {'x_max':>6} {'F rms [N]':>9} {'stroke [mm]':>11}"
    )
    for v, C, nf, nc, nr, nmax, xmax, f, s in rows:
        print(
            f"{v:8.0f} {C / 1e3:10.0f} {nf:6.3f} {nc:6.3f} {nr:6.3f} {nmax:6.3f} {xmax:6.2f} "
            f"{f:9.0f} {s * 1e3:11.2f}"
        )

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    for i, v in enumerate(SPEEDS):
        sel = [r for r in rows if r[0] == v]
        ax1.plot([r[7] for r in sel], [r[5] for r in sel], "o-", color=f"C{i}", label=f"{v:g} km/h")
        ax1.plot(0, sel[0][5], "s", color=f"C{i}", ms=8, mfc="none")
    ax1.set_xlabel("r.m.s. force of the busier actuator [N]")
    ax1.set_ylabel("N_MV")
    ax1.set_title("maximum along the carbody (square: passive)")
    ax1.legend()
    sel = [r for r in rows if r[0] == 250.0]
    for k, (name, colour) in enumerate((("front", "C0"), ("centre", "C3"), ("rear", "C2"))):
        ax2.plot([r[7] for r in sel], [r[2 + k] for r in sel], "o-", color=colour, label=name)
    ax2.plot([r[7] for r in sel], [r[5] for r in sel], "k^-", label="max along the carbody")
    ax2.set_xlabel("r.m.s. force of the busier actuator [N]")
    ax2.set_title("250 km/h")
    ax2.legend()
    fig.suptitle("Skyhook F_sec_i = -C v_pivot_i, Table 1, poor track")
    fig.tight_layout()
    fig.savefig(out_dir / "active_skyhook.png", dpi=100)
    plt.close(fig)
    print(out_dir / "active_skyhook.png")


if __name__ == "__main__":
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("railss-output")
    out.mkdir(parents=True, exist_ok=True)
    main(out)
