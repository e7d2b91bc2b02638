"""
Getting started
===============

A first tour of railss: the comfort index N_MV of the Table 1 vehicle at the
three reference points, along the carbody, over a design sweep, its frequency
response, and an active suspension (a skyhook and an LQG design) judged
exactly.  It runs in a few seconds; download it as a script or as a notebook
at the bottom of the page.

Install
-------

railss needs Python 3.11 or newer.  From a copy of the source tree::

    python -m pip install .            # railss and its dependencies
    python -m pip install ".[docs]"    # and what this documentation needs

Quantities are in SI units, except speeds, in km/h as in the paper; positions
``x`` are measured from the front end of the carbody, and bogie 1 leads.
"""

import sys
from pathlib import Path

import control as ct
import matplotlib.pyplot as plt
import numpy as np
from scipy.optimize import brentq

import railss
from railss.active.controllers import skyhook
from railss.design.lqg import lqg_design

# %%
# N_MV at the three reference points
# ----------------------------------
#
# :func:`railss.comfort` gives the mean comfort index N_MV of EN 12299
# (eq. 29 of the paper) above bogie 1 (``front``), at the centre and above
# bogie 2 (``rear``), on the poor track (A = 1.080e-6 rad·m), for the flexible
# carbody and the rigid one.  The result is an immutable table; ``*`` marks
# the critical point, the largest N_MV, of each model and speed.

vehicle = railss.Vehicle()  # Table 1
result = railss.comfort(vehicle, [120, 250], models="both")
print(result.table())

# %%
# Each row is an object with the paper's names, and the whole result converts
# to plain data (``to_dict()``) or to a pandas frame (``to_pandas()``):

row = result.critical()[0]
print(f"{row.speed_kmh:g} km/h, {row.model}: {row.point}, N_MV = {row.N_MV:.3f}")

# %%
# Along the carbody
# -----------------
#
# The three points need not be the worst: :func:`railss.comfort_profile`
# evaluates N_MV(x) along the whole carbody, here at 250 km/h.

profile = railss.comfort_profile(vehicle, 250)
print(f"largest N_MV {profile.N_max:.3f} at x = {profile.x_max:.2f} m")
ax = profile.plot()

# %%
# A sweep
# -------
#
# :func:`railss.sweep` evaluates a grid of vehicles and speeds at once; here
# the bending stiffness EI of the carbody at 250 km/h, for both carbody
# models.  The result draws itself against its axis and marks the critical
# point of each case.

study = railss.sweep({"EI": np.linspace(1.5e9, 9.5e9, 17)}, speeds_kmh=250)
print("EI [N m2]  critical  N_MV  max along  at x [m]   (flexible)")
for c in study.critical():
    if c["model"] == "flexible":
        ei, n, n_max, x_max = c["EI"], c["N_MV"], c["N_max"], c["x_max"]
        print(f"{ei:9.3g} {c['point']:>9} {n:5.3f} {n_max:10.3f} {x_max:9.2f}")
ax = study.plot()

# %%
# A Bode plot
# -----------
#
# :func:`railss.acceleration_response` is the carbody acceleration per unit
# track irregularity, with the four axles and their delays (eq. 6), as a
# python-control :class:`~control.FrequencyResponseData`; so python-control
# plots it.  :func:`railss.vehicle_system` is the vehicle itself as a
# :class:`~control.StateSpace` with one input per axle and named outputs.

G = railss.vehicle_system(vehicle, "flexible", coordinates=False)
print(f"vehicle_system: {G.nstates} states, inputs {G.input_labels[:4]} ...")
print(f"outputs {G.output_labels}")
f_hz = np.logspace(-1, np.log10(30), 400)
centre = railss.acceleration_response(vehicle, 250, at="centre", f_hz=f_hz)
plt.figure()
cplt = ct.bode_plot(centre, Hz=True, label="centre, 250 km/h")

# %%
# Active suspension: skyhook and LQG, judged exactly
# --------------------------------------------------
#
# A controller is a python-control system whose inputs and outputs are the
# signal names of the plant (see :doc:`/active`): ``skyhook(C)`` feeds each
# pivot velocity back to the secondary actuator next to it,
# ``F_sec_i = -C v_pivot_i``.  ``controller=`` puts it in the loop, and
# :func:`railss.comfort` then judges the closed loop exactly (the axle delays
# exact, not approximated), with the actuators' r.m.s. force and stroke.
#
# :func:`railss.design.lqg.lqg_design` designs an LQG controller on a Padé
# model of the delays; here with a fixed force weight ρ (``force_rms_target=``
# tunes ρ to a force budget instead, a few designs more).  The skyhook gain is
# then chosen so that its busier actuator uses the same r.m.s. force.

K_lqg = lqg_design(vehicle, 250, force_weight=6e-5)
lqg = railss.comfort(vehicle, 250, controller=K_lqg)
budget = max(a.force_rms_N for a in lqg.actuators)


def busier_force(C):
    """r.m.s. force of the busier actuator with skyhook gain C, N."""
    res = railss.comfort(vehicle, 250, controller=skyhook(C))
    return max(a.force_rms_N for a in res.actuators)


C = brentq(lambda c: busier_force(c) - budget, 1e3, 1e6, rtol=1e-4)
sky = railss.comfort(vehicle, 250, controller=skyhook(C))
passive = railss.comfort(vehicle, 250)

print(f"{'250 km/h':<24} {'front':>6} {'centre':>6} {'rear':>6}  forces [N]")
for name, res in (
    ("passive", passive),
    (f"skyhook C = {C / 1e3:.0f} kN s/m", sky),
    (f"LQG ({K_lqg.nstates} states)", lqg),
):
    N = " ".join(f"{r.N_MV:6.3f}" for r in res.rows)
    F = ", ".join(f"{a.force_rms_N:.0f}" for a in res.actuators) or "-"
    print(f"{name:<24} {N}  {F}")

# %%
# The same force buys much more comfort with the LQG design: its estimator
# knows the track model and the delays, so what the front bogie meets tells
# it what the rear bogie will meet.  Along the carbody:

fig, ax = plt.subplots()
for name, K in (("passive", None), ("skyhook", skyhook(C)), ("LQG", K_lqg)):
    prof = railss.comfort_profile(vehicle, 250, controller=K)
    ax.plot(prof.x_m, prof.N_MV, label=name)
ax.set_xlabel("x from the front end [m]")
ax.set_ylabel("N_MV")
ax.legend()

# %%
# Where to go next
# ----------------
#
# * :doc:`/model` — the model and its equations; :doc:`/own_vehicle` for your
#   own vehicle, carbody (:doc:`/auto_examples/own_carbody`) and track
#   (:doc:`/tracks`);
# * :doc:`/comfort` and :doc:`/indices` — N_MV, its methods and the other
#   comfort indices;
# * :doc:`/studies` — sweeps and large studies on a cluster;
# * :doc:`/active` — actuators, sensors, controllers and their exact judgement;
# * :doc:`/simulation` — the time domain;
# * :doc:`/cli` — the same from the command line (``railss comfort --speed 250``);
# * the other examples of this gallery, and the :doc:`/api`.

if __name__ == "__main__" and len(sys.argv) > 1 and "ipykernel" not in sys.modules:
    # run as a script with an output directory, keep the figures
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    for num in plt.get_fignums():
        plt.figure(num).savefig(out / f"getting_started_{num}.png", dpi=90)
