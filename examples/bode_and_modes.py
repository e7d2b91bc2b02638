"""
Modes, Bode plots and the band breakdown
========================================

Modes, Bode plots and the frequency-band breakdown of the comfort index.

Usage: python examples/bode_and_modes.py [OUTPUT_DIR]   (default ./railss-output)

Writes the mode shapes of the flexible carbody, a Bode figure at the three
reference points (four axles with their delays, and axle 1 alone), the band
breakdown at 250 km/h and a full HTML report, and prints the tables.  The
documentation's gallery (``RAILSS_GALLERY=1``) leaves the report out (see
:doc:`/reports`).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import control as ct
import matplotlib.pyplot as plt
import numpy as np

from railss.io.figure import save_figure
from railss.model.modal import modal_analysis
from railss.plots.frequency import bands_figure, bode_figure
from railss.report.build import write_report
from railss.ride.bands import band_breakdown
from railss.ride.frequency import acceleration_response, axle_response
from railss.vehicle.params import Vehicle


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    vehicle = Vehicle()  # Table 1

    modes = modal_analysis(vehicle, "flexible")
    print(modes.table())
    fig = np.atleast_1d(modes.plot())[0].figure
    save_figure(fig, out / "modes_flexible.png", dpi=90)
    plt.close(fig)

    # compute the responses once; the figure only draws them
    responses = {m: acceleration_response(vehicle, 250.0, model=m) for m in ("flexible", "rigid")}
    alone = axle_response(vehicle, model="flexible", axle=1)
    ax = bode_figure(responses, 250.0, axle_alone=alone, modes=modes)
    save_figure(ax[0, 0].figure, out / "bode_250kmh.png", dpi=90)
    plt.close(ax[0, 0].figure)

    # the responses are python-control FRD objects: combine and plot them as usual
    four = acceleration_response(vehicle, 250.0, at="centre")
    single = axle_response(vehicle, at="centre", axle=1)
    plt.figure()
    ct.bode_plot([four, single], Hz=True, label=["four axles, 250 km/h", "axle 1 alone"])
    plt.savefig(out / "bode_centre_python_control.png", dpi=80)
    plt.close("all")

    for model in ("flexible", "rigid"):
        bd = band_breakdown(vehicle, 250.0, model=model)
        print()
        print(bd.table())
        ax = bands_figure(bd)
        save_figure(ax[0].figure, out / f"bands_{model}_250kmh.png", dpi=90)
        plt.close(ax[0].figure)

    if os.environ.get("RAILSS_GALLERY"):  # the documentation's gallery: no report
        return
    report = write_report(out / "report", vehicle, [250.0])
    print(f"\nwrote {report / 'index.html'}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("railss-output"))
