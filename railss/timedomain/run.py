"""Time-domain run over a random track, and comfort indices from the record (EN 12299, ISO 2631).

:func:`simulate` draws the track (:mod:`railss.track.sampled`), drives the vehicle
and Wa·Wb over it (:mod:`railss.timedomain.cascade`), discards the start-up transient and
computes ``N_MV_time = 6 Φ⁻¹(0.95) a_rms`` (eq. 29), EN 12299's
``N_MV_en12299 = 6 a_P95`` of the 5-s r.m.s. values (eq. 26), the predicted
scatter of the former (:mod:`railss.timedomain.scatter`), EN 12299's continuous comfort
``Cc_z`` (the sliding 5-s r.m.s.) and, through ISO 2631-1's Wk, the vibration
dose value ``VDV = (∫ a_wk⁴ dt)^(1/4)``.  ``docs/simulation.rst`` explains the
method and its errors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..active.schedule import controller_at
from ..errors import InputError
from ..model.eom import carbody_points, carbody_shape, check_model, model_bending
from ..progress import progress_bar
from ..ride.comfort_index import PHI_95, comfort
from ..standards.weighting import check_standard
from ..track.estimate import estimate_track
from ..track.excitation import track_A
from ..track.measured import MeasuredTrack
from ..track.sampled import TrackProfile, check_positive, check_seed, run_inputs, run_track
from ..track.spectra import check_speed
from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle
from .actuator_records import actuator_record, run_model
from .cascade import accelerations, modal_cascade, transient_time, weighted_response
from .records import (
    RMS_WINDOW,
    n_mv_en12299,
    sliding_rms,
    vibration_dose,
    window_rms,
)
from .result import SimulationResult
from .scatter import predicted_scatter

__all__ = [
    "DEFAULT_SAMPLE_RATE",
    "MAX_STEPS",
    "MIN_SAMPLE_RATE",
    "RMS_WINDOW",
    "VDV_WEIGHTING",
    "n_mv_en12299",
    "simulate",
    "sliding_rms",
    "vibration_dose",
    "window_rms",
]

DEFAULT_SAMPLE_RATE = 1000.0
"""Default sampling rate, Hz (``docs/simulation.rst`` gives the error it leaves)."""

MIN_SAMPLE_RATE = 400.0
"""Smallest sampling rate accepted, Hz: twice 200 Hz, well above Wa's f2 = 100 Hz."""

VDV_WEIGHTING = "iso2631-1"
"""Weighting of the vibration dose value: Wk of ISO 2631-1, the standard that defines VDV."""

MAX_STEPS = 10_000_000
"""Largest number of time steps of one run (``duration × sample_rate``).

A run holds about 0.5 kB per step at its peak (the track at four axles with
its sort order and Gaussian numbers, the modal filter states, the record), so
1e7 steps need about 5.5 GB and take 20-40 s; that is 2.8 h at the default
1 kHz, far beyond EN 12299's 5-minute zones.
"""

MAX_ORDER = 500
"""Largest controller order of a run: the closed loop is eigen-decomposed several times
(its cascade for each weighting, the spectral reference), at ``n³`` each; a 2500-state
controller took 47 s per decomposition (loaded machine)."""

MAX_WORK = 5e7
"""Largest work estimate of a closed-loop run, ``(order + 20) × steps`` (modes × samples
of the modal recursions, :func:`railss.timedomain.cascade.modal_response`; the vehicle
and the weightings give about 20 modes).  An LQG of 34 states may run 600 s at 1 kHz
(3.2e7); a 500-state controller at most 96 s (60 s took 51 s, loaded)."""


def _check_work(controller, n_steps: float, duration: float) -> None:
    """Refuse, before any work, a controller whose order makes the run too costly."""
    order = int(getattr(controller, "nstates", 0) or 0)
    work = (order + 20) * n_steps
    if order > MAX_ORDER:
        raise InputError(
            "controller",
            f"order {order}",
            f"is above {MAX_ORDER} for the time domain (the closed loop's eigen-decompositions "
            f"grow as order³): reduce the controller (comfort takes any order)",
        )
    if work > MAX_WORK:
        raise InputError(
            "controller",
            f"order {order}",
            f"with duration = {duration:g} s ({n_steps:.3g} steps) gives a work estimate "
            f"(order + 20) × steps = {work:.3g} > {MAX_WORK:.0e}: shorten the run to at most "
            f"{MAX_WORK / (order + 20) / (n_steps / duration):.3g} s or reduce the controller",
        )


# ------------------------------------------------------------------ driver
def simulate(
    vehicle: Vehicle | None = None,
    speed_kmh: float = 200.0,
    *,
    model: str = "flexible",
    duration: float = 600.0,
    seed: int | np.random.Generator = 0,
    at=None,
    x=None,
    track="poor",
    standard: str = "en12299",
    sample_rate: float = DEFAULT_SAMPLE_RATE,
    controller=None,
    actuator=None,
    progress: bool | None = None,
) -> SimulationResult:
    """Drive the vehicle over a random track and compute N_MV from the record.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speed_kmh : float
        Speed, km/h, 0.001 <= v <= 600.
    model : {'flexible', 'rigid'}
        Carbody model.
    duration : float
        Simulated time, s, including the start-up transient that is discarded
        (:func:`transient_time`); at least one 5-s window must remain.
    seed : int >= 0 or numpy.random.Generator
        The same seed gives the same track and the same result.
    at : sequence of str, optional
        Named points, as for :func:`railss.ride.comfort_index.comfort`.
    x : sequence of float, optional
        Positions from the front end, m, as for
        :func:`railss.ride.comfort_index.comfort` (default for both: front, centre,
        rear).
    track : str, float, TrackSpectrum or MeasuredTrack
        A spectrum of the eq. (23) form, sampled exactly (a name, A, or a
        spectrum; FRA is refused), or a measured record driven as it is
        (``seed`` unused; ``V × duration + 2 (a_c + a_b)`` of track needed;
        ``N_MV_spectral``, ``cv_time`` of its fit); see docs/tracks.rst.
    standard : {'en12299', 'iso2631-4', 'iso2631-1', 'sperling'}
        Weighting of ``a_w`` (N_MV and Cc_z); the VDV always takes the Wk of
        ISO 2631-1 (:data:`VDV_WEIGHTING`).
    sample_rate : float
        Sampling rate, Hz, >= :data:`MIN_SAMPLE_RATE`; ``duration × sample_rate``
        must not exceed :data:`MAX_STEPS`.
    controller : control.StateSpace or control.TransferFunction, optional
        A controller in the loop, as for :func:`railss.ride.comfort_index.comfort`
        (the closed loop's cascade, :func:`railss.active.loopcov.loop_spectral_model`);
        a schedule runs the controller it gives at ``speed_kmh``.
    actuator : None, float, Actuator or LTI system, optional
        Actuator dynamics, as for :func:`railss.ride.comfort_index.comfort`.

    progress : bool or None
        A progress bar on stderr over the run's stages; ``None`` (default):
        when stderr is a terminal (:func:`railss.progress.progress_enabled`).

    Returns
    -------
    SimulationResult
        The record, and N_MV from it next to eq. (29).

    Raises
    ------
    InputError
        For a bad value, naming it; before any work is done, except for a
        ``duration`` too short for the transient of this vehicle.
    """
    vehicle = as_vehicle(vehicle)
    speed_kmh = check_speed(speed_kmh)
    model = check_model(model)
    standard = check_standard(standard)
    if controller is not None:
        controller = controller_at(controller, speed_kmh, actuator)
    elif actuator is not None:
        raise InputError("actuator", actuator, "needs a controller (the passive vehicle has none)")
    track = run_track(track)  # refused before any work
    measured = track if isinstance(track, MeasuredTrack) else None
    duration = check_positive("duration", duration, "s")
    fs = check_positive("sample_rate", sample_rate, "Hz")
    if fs < MIN_SAMPLE_RATE:
        raise InputError("sample_rate", sample_rate, f"must be >= {MIN_SAMPLE_RATE:g} Hz")
    n_steps = duration * fs
    if n_steps > MAX_STEPS:
        longest = MAX_STEPS / fs
        rule = (
            f"gives {n_steps:.3g} steps at {fs:g} Hz; duration × sample_rate must be "
            f"<= {MAX_STEPS:.0e} steps (about 0.5 kB of memory each)"
        )
        if fs > DEFAULT_SAMPLE_RATE and duration * DEFAULT_SAMPLE_RATE <= MAX_STEPS:
            raise InputError(
                "sample_rate", sample_rate, f"{rule}: at most {MAX_STEPS / duration:g} Hz"
            )
        raise InputError("duration", duration, f"{rule}: at most {longest:g} s")
    if controller is not None:
        _check_work(controller, n_steps, duration)
    rng, seed_value = check_seed(seed)
    points = carbody_points(vehicle, at, x)
    if not points:
        raise InputError("points", at if x is None else x, "must name at least one point")
    V = speed_kmh / 3.6
    dt = 1.0 / fs

    sm = run_model(vehicle, model, controller, standard)
    phi = carbody_shape(vehicle, [p[1] for p in points], model_bending(model, vehicle))
    cascade = modal_cascade(sm, phi)
    cascade_k = modal_cascade(run_model(vehicle, model, controller, VDV_WEIGHTING), phi)
    t_tr = max(transient_time(cascade), transient_time(cascade_k))
    k0 = math.ceil(t_tr / dt - 1e-9)
    n_total = math.floor(duration / dt + 1e-9) + 1
    n_win = round(RMS_WINDOW / dt)
    if n_total - k0 < n_win:
        rule = (
            f"must exceed the {t_tr:.2f} s start-up transient by at least one "
            f"{RMS_WINDOW:g}-s window (>= {t_tr + RMS_WINDOW:.2f} s)"
        )
        raise InputError("duration", duration, rule)

    plan = _Plan(
        vehicle=vehicle, speed_kmh=speed_kmh, model=model, points=points,
        seed_value=seed_value, dt=dt, k0=k0, n_total=n_total, V=V, track=track,
        measured=measured, rng=rng, cascade=cascade, cascade_k=cascade_k, sm=sm, phi=phi,
        at=at, x=x, standard=standard, controller=controller,
    )  # fmt: skip
    with progress_bar(_STAGES, enabled=progress, desc="simulate", unit="stage") as bar:
        return _run(plan, bar)


_STAGES = 5  # track, responses, spectral reference, scatter, actuators


@dataclass(frozen=True)
class _Plan:
    """A run's checked inputs, its points and cascades, as :func:`simulate` prepared them."""

    vehicle: Vehicle
    speed_kmh: float
    model: str
    points: list
    seed_value: int | None
    dt: float
    k0: int
    n_total: int
    V: float
    track: object
    measured: MeasuredTrack | None
    rng: np.random.Generator
    cascade: object
    cascade_k: object
    sm: object
    phi: np.ndarray
    at: object
    x: object
    standard: str
    controller: object


def _run(plan: _Plan, bar) -> SimulationResult:
    """The run itself, once every input is checked; ``bar`` moves once per stage."""
    track, seed_value = plan.track, plan.seed_value
    t = plan.dt * np.arange(plan.n_total)
    eta, pos = run_inputs(plan.vehicle, plan.V, t, track, rng=plan.rng)
    bar.update()
    check = None  # a fit of eq. (23) that cannot be used gives no spectral reference
    if plan.measured is not None:  # the fit is the spectral reference and gives the scatter
        estimate = estimate_track(plan.measured)
        track, seed_value, check = estimate.fitted, None, estimate.check
    a, a_w = (r[plan.k0 :] for r in accelerations(plan.cascade, eta, plan.dt))
    a_wk = weighted_response(plan.cascade_k, eta, plan.dt)[plan.k0 :]
    bar.update()
    t_rec = t[plan.k0 :]
    rms_5s = window_rms(a_w, plan.dt)
    a_rms = np.sqrt(np.mean(a_w**2, axis=0))
    spectral = comfort(
        plan.vehicle, plan.speed_kmh, models=plan.model, at=plan.at, x=plan.x, track=track,
        standard=plan.standard, index="vdv", duration=len(t_rec) * plan.dt,
        controller=plan.controller,
    )  # fmt: skip
    bar.update()
    _, cv = predicted_scatter(plan.sm, plan.phi, plan.V, track, len(t_rec) * plan.dt)
    bar.update()
    actuators = actuator_record(
        plan.vehicle,
        plan.model,
        plan.controller,
        eta,
        plan.dt,
        plan.k0,
        plan.V,
        track,
        standard=plan.standard,
    )
    bar.update()
    reference = {
        "N_MV_spectral": np.array([r.N_MV for r in spectral.rows]),
        "cv_time": cv,
        "VDV_spectral": np.array([r.indices["vdv"] for r in spectral.rows]),
    }
    if check is not None and not check.ok:
        reference = {k: np.full_like(v, np.nan) for k, v in reference.items()}
    return SimulationResult(
        vehicle=plan.vehicle,
        speed_kmh=plan.speed_kmh,
        model=plan.model,
        points=tuple((label, float(xm)) for label, xm in plan.points),
        seed=seed_value,
        dt=plan.dt,
        transient=plan.k0 * plan.dt,
        t=t_rec,
        profile=TrackProfile(pos[plan.k0 :, 0].copy(), eta[plan.k0 :, 0].copy(), track_A(track)),
        eta=eta[plan.k0 :],
        a=a,
        a_w=a_w,
        a_wk=a_wk,
        rms_5s=rms_5s,
        cc_z=sliding_rms(a_w, plan.dt),
        a_rms=a_rms,
        N_MV_time=6 * PHI_95 * a_rms,
        N_MV_en12299=n_mv_en12299(a_w, plan.dt),
        VDV=vibration_dose(a_wk, plan.dt),
        track_file=None if plan.measured is None else (plan.measured.source or "(samples)"),
        actuators=actuators,
        fit_check=check,
        **reference,
    )
