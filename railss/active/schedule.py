"""Speed-scheduled controllers, controller files both ways, and the controller at a speed.

A train knows its speed, so a controller may be *scheduled* on it: a
:class:`ScheduledController` holds design speeds and one LTI controller for
each, and a rule for the speeds between them:

* ``"nearest"`` (default): the controller of the nearest design speed; a
  speed halfway between two takes the faster design (its estimator's axle
  delays are the shorter, and an estimator tuned for shorter delays degrades
  more gracefully at a lower speed than the other way round);
* ``"lower"``: the controller of the design speed at or below;
* ``"linear"``: linear interpolation of the gains, for static-gain
  controllers with the same signals only (a skyhook gain against speed).
  State-space controllers have no common coordinates to interpolate in.

Outside the scheduled range it holds the end controller (``outside="hold"``,
default) or refuses (``outside="refuse"``, an InputError naming the speed).

Files: a single controller is ``{"A", "B", "C", "D", "inputs", "outputs"}``
(:func:`railss.active.controllers.controller_from_file`); a schedule is
``{"schedule": [{"speed_kmh": V, "A", "B", "C", "D", "inputs", "outputs"}, ...],
"rule": ..., "outside": ...}`` (``rule`` and ``outside`` optional).
:func:`read_controller` reads either, :func:`write_controller` writes either.
:func:`controller_at` and :func:`controller_groups` give the LTI controller
(with the actuator model of :mod:`railss.active.actuator`) that closes the
loop at each speed.
"""

from __future__ import annotations

import itertools
import json
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from numbers import Real

import numpy as np

from ..errors import InputError
from ..io.output import write_atomic
from ..realvalue import as_real
from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle
from .actuator import actuated_realization, as_actuator
from .closedloop import controller_matrices as _realization
from .controllers import controller_from_data, read_json

__all__ = [
    "OUTSIDE",
    "RULES",
    "ScheduledController",
    "controller_at",
    "controller_groups",
    "read_controller",
    "write_controller",
]

RULES = ("nearest", "lower", "linear")
"""Rules for the speeds between design speeds."""

OUTSIDE = ("hold", "refuse")
"""What a schedule does outside its range."""


@dataclass(frozen=True, eq=False)
class ScheduledController:
    """Design speeds and one continuous-time LTI controller each, with a rule between them.

    Parameters
    ----------
    speeds_kmh : sequence of float
        Design speeds, km/h, strictly increasing, at least one.
    controllers : sequence of control.StateSpace or control.TransferFunction
        One per design speed, wired by signal names as any controller
        (:func:`railss.active.closedloop.closed_loop`).
    rule : {'nearest', 'lower', 'linear'}
        The controller between design speeds (see the module).
    outside : {'hold', 'refuse'}
        Below the first or above the last design speed: the end controller,
        or an InputError.

    Raises
    ------
    InputError
        For speeds that are not finite, positive and increasing, a count that
        differs from the controllers', an unknown rule, or ``linear`` with a
        controller that has states or other signals.
    """

    speeds_kmh: tuple
    controllers: tuple
    rule: str = "nearest"
    outside: str = "hold"

    def __post_init__(self) -> None:
        try:
            speeds = list(np.atleast_1d(self.speeds_kmh).tolist())
        except (TypeError, ValueError):  # a ragged nesting
            raise InputError("speeds_kmh", self.speeds_kmh, "must be a list of speeds") from None
        for v in speeds:
            if isinstance(v, bool) or not isinstance(v, Real) or not 0 < as_real(v) < math.inf:
                raise InputError("speeds_kmh", v, "must be finite numbers > 0, km/h")
        if not speeds or any(b <= a for a, b in itertools.pairwise(speeds)):
            raise InputError("speeds_kmh", speeds, "must be one or more increasing speeds")
        if not isinstance(self.controllers, Sequence) or isinstance(self.controllers, str):
            rule = "must be a list of controllers, one per design speed"
            raise InputError("controllers", self.controllers, rule)
        controllers = tuple(self.controllers)
        if len(controllers) != len(speeds):
            rule = f"must hold one controller per design speed ({len(speeds)})"
            raise InputError("controllers", len(controllers), rule)
        real = [_realization(K) for K in controllers]
        if not isinstance(self.rule, str) or self.rule not in RULES:
            raise InputError("rule", self.rule, f"must be one of {', '.join(RULES)}")
        if not isinstance(self.outside, str) or self.outside not in OUTSIDE:
            raise InputError("outside", self.outside, f"must be one of {', '.join(OUTSIDE)}")
        if self.rule == "linear" and any(r[0].shape[0] or r[4:] != real[0][4:] for r in real):
            rule = "needs static gains with the same signals (no states to interpolate)"
            raise InputError("rule", "linear", rule)
        object.__setattr__(self, "speeds_kmh", tuple(float(v) for v in speeds))
        object.__setattr__(self, "controllers", controllers)
        object.__setattr__(self, "_real", tuple(real))

    def __len__(self) -> int:
        return len(self.speeds_kmh)

    def _check(self, v: float) -> float:
        lo, hi = self.speeds_kmh[0], self.speeds_kmh[-1]
        if isinstance(v, bool) or not isinstance(v, Real) or not math.isfinite(as_real(v)):
            raise InputError("speed_kmh", v, "must be a finite number, km/h")
        if self.outside == "refuse" and not lo <= v <= hi:
            rule = f"must lie in the scheduled range {lo:g} to {hi:g} km/h (outside='refuse')"
            raise InputError("speed_kmh", v, rule)
        return float(v)

    def index(self, speed_kmh: float) -> int:
        """The design speed whose controller runs at ``speed_kmh`` (rules ``nearest``, ``lower``).

        Parameters
        ----------
        speed_kmh : float

        Returns
        -------
        int
        """
        v, s = self._check(speed_kmh), np.array(self.speeds_kmh)
        k = int(np.searchsorted(s, v, side="right")) - 1  # design speed at or below
        if k < 0:
            return 0
        if k == len(s) - 1 or self.rule == "lower":
            return k
        return k + 1 if v - s[k] >= s[k + 1] - v else k  # halfway: the faster design

    def at(self, speed_kmh: float):
        """The LTI controller the schedule gives at a speed.

        Parameters
        ----------
        speed_kmh : float

        Returns
        -------
        control.StateSpace or control.TransferFunction
            One of :attr:`controllers`, or (``linear``) the interpolated gain.

        Raises
        ------
        InputError
            Outside the range with ``outside="refuse"``.
        """
        if self.rule != "linear":
            return self.controllers[self.index(speed_kmh)]
        from .controllers import static_gain

        v, s = self._check(speed_kmh), self.speeds_kmh
        D = np.stack([r[3] for r in self._real])
        Dv = np.array([np.interp(v, s, D[:, i, j]) for i, j in np.ndindex(D.shape[1:])])
        _, _, _, _, inputs, outputs = self._real[0]
        return static_gain(Dv, inputs, outputs, name="scheduled")

    def to_dict(self) -> dict:
        """The schedule in the file format of :func:`write_controller`.

        Returns
        -------
        dict
        """
        entries = [
            {"speed_kmh": v, **_entry(r)} for v, r in zip(self.speeds_kmh, self._real, strict=True)
        ]
        return {"schedule": entries, "rule": self.rule, "outside": self.outside}

    def table(self) -> str:
        """One line per design speed: its controller's states and signals.

        Returns
        -------
        str
        """
        lines = [f"scheduled controller, rule {self.rule}, outside the range: {self.outside}"]
        lines.append(f"{'speed [km/h]':>12}  {'states':>6}  inputs -> outputs")
        for v, r in zip(self.speeds_kmh, self._real, strict=True):
            lines.append(f"{v:12.6g}  {r[0].shape[0]:6d}  {', '.join(r[4])} -> {', '.join(r[5])}")
        return "\n".join(lines)


def _entry(real) -> dict:
    A, B, C, D, inputs, outputs = real
    return {
        "A": A.tolist(), "B": B.tolist(), "C": C.tolist(), "D": D.tolist(),
        "inputs": list(inputs), "outputs": list(outputs),
    }  # fmt: skip


def write_controller(controller, path: str | os.PathLike, *, option: str | None = None):
    """Write a controller, single or scheduled, in the format ``--controller`` reads.

    Parameters
    ----------
    controller : control.StateSpace, control.TransferFunction or ScheduledController
        Continuous time; a transfer function is written as a realization.
    path : str or os.PathLike
        The JSON file, written whole or not at all.
    option : str, optional
        The name errors about ``path`` give (``--out`` on the command line);
        ``path`` by default.  A file that cannot be written (an
        :class:`OSError`) is an :class:`~railss.errors.InputError` under it.

    Returns
    -------
    pathlib.Path
    """
    if option is not None and not isinstance(option, str):
        raise InputError("option", option, "must be the name errors about path give (a str)")
    if isinstance(controller, ScheduledController):
        data = controller.to_dict()
    else:
        data = _entry(_realization(controller))
    return write_atomic(path, json.dumps(data, indent=1) + "\n", option=option or "path")


def read_controller(
    path: str | os.PathLike, *, vehicle: Vehicle | None = None, option: str = "path"
):
    """A single controller or a schedule from a JSON file.

    Parameters
    ----------
    path : str or os.PathLike
    vehicle : Vehicle, optional
        Signal names are checked against its plant.
    option : str
        What the errors name (``--controller``).

    Returns
    -------
    control.StateSpace or ScheduledController

    Raises
    ------
    InputError
        For a file of neither format, naming the option, the file and the
        entry.
    """
    if vehicle is not None:  # None: no signal check, not Table 1's
        vehicle = as_vehicle(vehicle)
    data = read_json(path, option)
    where = os.fsdecode(path)
    if not (isinstance(data, dict) and "schedule" in data):
        return controller_from_data(data, vehicle=vehicle, option=option, where=where)
    extra = sorted(set(data) - {"schedule", "rule", "outside"})
    if extra:
        raise InputError(option, where, f"key {extra[0]!r} is not one of schedule, rule, outside")
    entries = data["schedule"]
    if not isinstance(entries, list) or not entries:
        raise InputError(option, where, "key 'schedule' must be a non-empty list of controllers")
    speeds, controllers = [], []
    for i, entry in enumerate(entries):
        here = f"{where} (schedule entry {i})"
        if not isinstance(entry, dict) or "speed_kmh" not in entry:
            raise InputError(option, here, "must be an object with 'speed_kmh'")
        body = {k: v for k, v in entry.items() if k != "speed_kmh"}
        speeds.append(entry["speed_kmh"])
        controllers.append(controller_from_data(body, vehicle=vehicle, option=option, where=here))
    try:
        return ScheduledController(
            speeds, controllers, data.get("rule", "nearest"), data.get("outside", "hold")
        )
    except InputError as exc:
        raise InputError(option, where, f"{exc.name} {exc.value!r} {exc.rule}") from None


def controller_at(controller, speed_kmh: float, actuator=None):
    """The LTI controller that closes the loop at a speed, with the actuator model.

    Parameters
    ----------
    controller : LTI system or ScheduledController
    speed_kmh : float
    actuator : None, float, Actuator or LTI system
        As :func:`railss.active.actuator.as_actuator`.

    Returns
    -------
    control.StateSpace or control.TransferFunction
        The controller itself when it is LTI and the actuators ideal.
    """
    K = controller.at(speed_kmh) if isinstance(controller, ScheduledController) else controller
    act = as_actuator(actuator)
    if act is None:
        return K
    import control as ct

    A, B, C, D, inputs, outputs = _realization(K)
    A, B, C, D = actuated_realization((A, B, C, D), act)
    return ct.ss(A, B, C, D, inputs=list(inputs), outputs=list(outputs), name="actuated", dt=0)


def controller_groups(controller, speeds_kmh: Sequence[float], actuator=None) -> list:
    """The speeds that share a controller: ``[(K, indices), ...]`` in order of first use.

    Parameters
    ----------
    controller : LTI system or ScheduledController
    speeds_kmh : sequence of float
    actuator : None, float, Actuator or LTI system

    Returns
    -------
    list of (LTI system, list of int)
    """
    speeds = list(speeds_kmh)
    if not isinstance(controller, ScheduledController) or controller.rule == "linear":
        if not isinstance(controller, ScheduledController):
            return [(controller_at(controller, None, actuator), list(range(len(speeds))))]
        return [(controller_at(controller, v, actuator), [i]) for i, v in enumerate(speeds)]
    groups: dict[int, list[int]] = {}
    for i, v in enumerate(speeds):
        groups.setdefault(controller.index(v), []).append(i)
    return [
        (controller_at(controller.controllers[k], None, actuator), idx) for k, idx in groups.items()
    ]
