"""Speed-scheduled LQG designs, and the skyhook gain of a force budget.

:func:`scheduled_lqg` makes one :func:`railss.design.lqg.lqg_design` per design
speed, each at the force budget, the force weight ρ of the previous speed as
the first guess of the next (warm start), and returns a
:class:`railss.active.schedule.ScheduledController`.  :func:`skyhook_for_force`
finds the skyhook gain ``C`` whose busier actuator uses a budget (N_MV falls
as C grows, so within a budget the largest C is the best plain skyhook).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from numbers import Real

from ..active.actuator import as_actuator
from ..active.controllers import skyhook
from ..active.schedule import ScheduledController
from ..errors import InputError
from ..ride.comfort_index import comfort
from ..track.spectra import as_speeds
from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle
from .lqg import DEFAULT_MEASURED, _design

__all__ = ["scheduled_lqg", "skyhook_for_force"]


def _budget(value) -> float:
    if isinstance(value, bool) or not isinstance(value, Real) or not 0 < value < math.inf:
        raise InputError("force_rms_target", value, "must be a finite number > 0, N")
    return float(value)


def scheduled_lqg(
    vehicle: Vehicle | None = None,
    speeds_kmh: Iterable[float] = (60.0, 120.0, 200.0, 300.0),
    *,
    force_rms_target: float = 2000.0,
    measured=DEFAULT_MEASURED,
    actuator=None,
    rule: str = "nearest",
    outside: str = "hold",
    model: str = "flexible",
    sensor_noise=None,
    at=("front", "centre", "rear"),
    x=None,
    actuators_x=(),
    pade_order: int = 8,
    track="poor",
    n_bending: int = 2,
    hsv_tol: float | None = 1e-5,
    structure: str = "lqg",
    progress: Callable[[int, float], None] | None = None,
) -> ScheduledController:
    """One LQG controller per design speed at a force budget, as a schedule.

    Parameters
    ----------
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speeds_kmh : iterable of float
        Design speeds, km/h (sorted, each once).
    force_rms_target : float
        r.m.s. force budget of the busier actuator at each design speed, N.
    measured, sensor_noise, at, x, actuators_x, pade_order, track, n_bending, hsv_tol, model
        As for :func:`railss.design.lqg.lqg_design`.
    actuator : None, float, Actuator or LTI system, optional
        Actuator dynamics the designs are made for and judged with.
    rule, outside
        The schedule's rule between design speeds and outside them
        (:class:`railss.active.schedule.ScheduledController`).
    structure : {'lqg', 'best'}
        ``lqg``: an LQG design at every speed.  ``best``: at each design
        speed the better, by the exact maximum of N_MV along the carbody, of
        the LQG design and the plain skyhook at the same budget
        (:func:`skyhook_for_force`).  At low speed the axle delays are long
        (2(a_c + a_b)/V = 1.3 s at 60 km/h), an order-8 Padé approximant
        holds only up to about ``ω d = 12`` (1.5 Hz there), and the LQG's
        estimator is wrong over most of the comfort band: the skyhook,
        which needs no model of the track, is then the better controller.
    progress : callable, optional
        Called as ``progress(i, speed_kmh)`` after each design.

    Returns
    -------
    ScheduledController

    Raises
    ------
    InputError
        For a bad speed, budget or design option (naming it).
    """
    vehicle = as_vehicle(vehicle)
    target = _budget(force_rms_target)
    speeds = sorted(as_speeds(speeds_kmh))
    if len(set(speeds)) != len(speeds):
        raise InputError("speeds_kmh", speeds, "must not repeat a design speed")
    if structure not in ("lqg", "best"):
        raise InputError("structure", structure, "must be lqg or best")
    act = as_actuator(actuator)
    controllers, rho = [], None
    for i, v in enumerate(speeds):
        K, log_rho, _ = _design(
            vehicle, v, model, None, target, measured, sensor_noise, at, x, actuators_x,
            pade_order, track, n_bending, hsv_tol, act, rho,
        )  # fmt: skip
        rho = math.exp(log_rho)  # the warm start of the next speed
        if structure == "best":
            sky = skyhook(skyhook_for_force(vehicle, v, target, model=model, track=track,
                                            actuator=act))  # fmt: skip
            if _n_max(vehicle, v, sky, model, track, act) < _n_max(
                vehicle, v, K, model, track, act
            ):
                K = sky
        controllers.append(K)
        if progress is not None:
            progress(i, v)
    return ScheduledController(speeds, controllers, rule, outside)


def _n_max(vehicle, v, K, model, track, actuator) -> float:
    from ..ride.comfort_profile import comfort_profile

    prof = comfort_profile(
        vehicle, v, model=model, track=track, controller=K, actuator=actuator
    )  # fmt: skip
    return prof.N_max


def skyhook_for_force(
    vehicle: Vehicle | None = None,
    speed_kmh: float = 250.0,
    force_rms_target: float = 2000.0,
    *,
    model: str = "flexible",
    track="poor",
    actuator=None,
    rtol: float = 1e-6,
) -> float:
    """The skyhook gain C whose busier actuator uses the budget at a speed, N·s/m.

    The force of ``skyhook(C)`` grows with C, so a bracket in log C and
    Brent's method on the exact r.m.s. force (:func:`railss.comfort`) find it.

    Parameters
    ----------
    vehicle : Vehicle, optional
    speed_kmh : float
    force_rms_target : float
        N, > 0.
    model, track, actuator
        As for :func:`railss.comfort`.
    rtol : float
        Relative tolerance on C.

    Returns
    -------
    float

    Raises
    ------
    InputError
        For a bad budget, or one that no stable skyhook up to 1e8 N·s/m meets.
    """
    from scipy.optimize import brentq

    vehicle = as_vehicle(vehicle)
    target = _budget(force_rms_target)

    def excess(log_c):
        try:
            r = comfort(
                vehicle, speed_kmh, models=model, track=track,
                controller=skyhook(math.exp(log_c)), actuator=actuator,
            )  # fmt: skip
        except InputError as exc:
            if exc.name != "controller":
                raise
            return math.inf
        return math.log(max(a.force_rms_N for a in r.actuators) / target)

    lo, hi = math.log(10.0), math.log(1e4)
    while excess(hi) < 0:
        lo, hi = hi, hi + math.log(4.0)
        if hi > math.log(1e8):
            raise InputError("force_rms_target", target, "is beyond any skyhook up to 1e8 N·s/m")
    if excess(lo) > 0:
        raise InputError("force_rms_target", target, "is below the force of a 10 N·s/m skyhook")
    return math.exp(brentq(excess, lo, hi, xtol=rtol))
