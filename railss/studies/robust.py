"""Robustness of a fixed controller or a schedule over vehicle axes: comfort, force, damping.

``sweep(axes, controller=K)`` (:func:`robust_sweep`) keeps the controller (or
the schedule, which gives its controller at each speed) and changes the
vehicle: each case of the grid of ``axes`` (vehicle parameters such as
``m_c``, ``J_c``, ``EI``, ``k_zc``; ``load``, a factor on both ``m_c`` and
``J_c``, for the passengers) is run at each speed and model with the loop
closed exactly (:func:`railss.active.closedloop.closed_loop`).  Each row holds
N_MV at the points, its maximum along the carbody, the busier actuator's
r.m.s. force and the closed loop's least damping ratio
``ζ_min = min(-Re λ / |λ|)`` over its poles.  A case whose closed loop is
unstable is a row with status ``unstable`` (and the ζ_min of its worst pole,
negative) instead of an exception; a vehicle that cannot be built, or whose
loop cannot be closed (a nearly singular algebraic loop), is a row with status
``error``.  A bad argument, a controller that is not valid in itself (not an
LTI system, discrete-time, improper, with non-finite matrices) among them,
raises :class:`~railss.errors.InputError` before any case runs.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from ..active.closedloop import closed_loop, controller_matrices
from ..active.loopbatch import loop_covariance_batch
from ..active.schedule import controller_groups
from ..errors import InputError
from ..model.eom import model_bending, resolve_models
from ..ride.comfort_index import _check_method, n_mv
from ..ride.comfort_profile import profile_max
from ..track.spectra import as_speeds
from ..track.standard import track_spectrum
from ..vehicle.argument import as_vehicle
from ..vehicle.carbody import carbody_points, carbody_shape
from ..vehicle.params import Vehicle
from .cases import check_equipment_axes, normalise_axes

__all__ = ["RobustResult", "RobustRow", "robust_sweep"]

_POLE = "closed-loop pole "
"""How :func:`railss.active.closedloop.closed_loop` shows the pole of an unstable loop."""

_NOT_SWEPT = ("speed_kmh", "track_A", "skyhook")  # speeds_kmh, track and controller instead


@dataclass(frozen=True)
class RobustRow:
    """One (case, speed, model) of a robustness sweep.

    Parameters
    ----------
    case : int
        Index in the grid.
    settings : dict
        The swept names and values of the case.
    speed_kmh : float
    model : str
    N_MV : tuple of float
        At the points (NaN unless the status is ``ok``).
    N_max, x_max : float
        The maximum of N_MV along the carbody and where, m from the front end.
    force_rms_N : float
        The busier actuator's r.m.s. force, N.
    zeta_min : float
        The closed loop's least damping ratio (negative when unstable).
    status : str
        ``ok``, ``unstable`` or ``error``.
    message : str
        Why, when the status is not ``ok``.
    """

    case: int
    settings: dict
    speed_kmh: float
    model: str
    N_MV: tuple
    N_max: float
    x_max: float
    force_rms_N: float
    zeta_min: float
    status: str
    message: str = ""

    def to_dict(self, labels=()) -> dict:
        """The row as a JSON-ready dict.

        Parameters
        ----------
        labels : sequence of str
            The point labels: ``N_MV_<label>`` per point.

        Returns
        -------
        dict
        """
        out = {"case": self.case, **self.settings, "speed_kmh": self.speed_kmh}
        out["model"] = self.model
        out.update({f"N_MV_{lab}": v for lab, v in zip(labels, self.N_MV, strict=True)})
        out.update(
            N_max=self.N_max, x_max=self.x_max, force_rms_N=self.force_rms_N,
            zeta_min=self.zeta_min, status=self.status, message=self.message,
        )  # fmt: skip
        return out


@dataclass(frozen=True)
class RobustResult:
    """The rows of :func:`robust_sweep`, with the point labels.

    Parameters
    ----------
    rows : tuple of RobustRow
        Case by case (first axis outermost), then model, then speed.
    labels : tuple of str
        The points of ``RobustRow.N_MV``.
    names : tuple of str
        The swept names.
    """

    rows: tuple
    labels: tuple
    names: tuple

    def table(self) -> str:
        """The rows as text, one line each under a header.

        Returns
        -------
        str
        """
        head = "".join(f"{n:>10}" for n in self.names)
        points = "".join(f"{lab:>8}" for lab in self.labels)
        lines = [
            f"{'case':>4}{head}{'speed':>8}  {'model':<8}{points}{'N_max':>8}{'F_rms [N]':>10}"
            f"{'zeta_min':>10}  status"
        ]
        for r in self.rows:
            vals = "".join(f"{r.settings[n]:10.4g}" for n in self.names)
            pts = "".join(f"{v:8.3f}" for v in r.N_MV)
            lines.append(
                f"{r.case:4d}{vals}{r.speed_kmh:8.4g}  {r.model:<8}{pts}{r.N_max:8.3f}"
                f"{r.force_rms_N:10.1f}{r.zeta_min:10.4f}  {r.status}"
                + (f" ({r.message})" if r.message else "")
            )
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """The rows, JSON-ready.

        Returns
        -------
        dict
            ``{"results": [row, ...]}`` (:meth:`RobustRow.to_dict`).
        """
        return {"results": [r.to_dict(self.labels) for r in self.rows]}

    def to_pandas(self):
        """The rows as a table.

        Returns
        -------
        pandas.DataFrame
            One row per :class:`RobustRow`.
        """
        import pandas as pd

        return pd.DataFrame(self.to_dict()["results"])

    def plot(self, ax=None):
        """N_max against the first swept name (or the speed), one line per speed or case.

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Draw into these axes (new ones by default).

        Returns
        -------
        matplotlib.axes.Axes
        """
        from ..plots.robust import plot_robust

        return plot_robust(self, ax=ax)


def _zeta(poles: np.ndarray) -> float:
    with np.errstate(invalid="ignore"):  # a pole at infinity: NaN
        return float(np.min(-poles.real / np.maximum(np.abs(poles), 1e-300)))


def _unstable_pole(exc: InputError) -> complex | None:
    """The pole of an unstable closed loop that ``exc`` reports, or None for another error.

    Parameters
    ----------
    exc : InputError
        Raised by :func:`railss.active.closedloop.closed_loop`.

    Returns
    -------
    complex or None
        The pole, read by :class:`complex` (every float Python writes:
        ``1e-12``, ``-9.8e-13+6.7e-05j``, ``inf``, ``nan``, ``(1+2j)``);
        None when ``exc`` is not about the stability of the loop.
    """
    text = exc.value
    if exc.name != "controller" or not isinstance(text, str) or not text.startswith(_POLE):
        return None
    try:
        return complex(text[len(_POLE) :].strip())
    except ValueError:
        return None


def _vehicle_of(base: Vehicle, settings: dict) -> Vehicle:
    changes = dict(settings)
    load = changes.pop("load", None)
    if load is not None:
        if not (isinstance(load, float | int) and load > 0 and math.isfinite(load)):
            raise InputError("load", load, "must be a finite factor > 0 on m_c and J_c")
        changes.setdefault("m_c", base.m_c * load)
        changes.setdefault("J_c", base.J_c * load)
    return base.replace(**changes) if changes else base


def robust_sweep(
    axes: Mapping[str, Iterable[float]] | Iterable[tuple[str, Iterable[float]]] | None,
    vehicle: Vehicle | None = None,
    *,
    controller,
    speeds_kmh=250.0,
    models="flexible",
    at=None,
    x=None,
    track="poor",
    method: str = "covariance",
    n_profile: int = 265,
    actuator=None,
) -> RobustResult:
    """A fixed controller or schedule over a grid of vehicles (the module's rows).

    Parameters
    ----------
    axes : mapping or sequence of (name, values), optional
        Vehicle parameters (and ``load``) and their values; their Cartesian
        product, first axis outermost.
    vehicle : Vehicle, optional
        The nominal vehicle (Table 1 by default).
    controller : LTI system or ScheduledController
        Kept fixed over the cases.
    speeds_kmh : float or iterable of float
    models : str or iterable of str
    at, x, track, method
        As for :func:`railss.comfort`.
    n_profile : int
        Grid points of the maximum along the carbody.
    actuator : None, float, Actuator or LTI system, optional
        Actuator dynamics.

    Returns
    -------
    RobustResult

    Raises
    ------
    InputError
        Before any case runs: for ``axes`` that
        :func:`railss.studies.cases.normalise_axes` refuses or an axis
        ``speed_kmh``, ``track_A`` or ``skyhook``; for bad speeds (as for
        :func:`railss.comfort`), models, points, track or method; for a
        controller (or actuator) that is not valid whatever the vehicle.
    """
    base = as_vehicle(vehicle)
    if controller is None:
        raise InputError("controller", None, "is needed for a robustness sweep")
    axes = normalise_axes(axes, extra=("load",))
    names = tuple(n for n, _ in axes)
    for name in names:
        if name in _NOT_SWEPT:
            rule = "is no axis of a robustness sweep: give speeds_kmh, track or controller"
            raise InputError("param", name, rule)
    check_equipment_axes(base, names)
    grid = list(itertools.product(*[values for _, values in axes]))
    speeds = as_speeds(speeds_kmh)
    models = resolve_models(models)
    spec = track_spectrum(track)
    method = _check_method(method)
    groups = controller_groups(controller, speeds, actuator)
    for K, _ in groups:  # what does not depend on the vehicle: refused now, not per case
        controller_matrices(K)
    rows, labels = [], tuple(p[0] for p in carbody_points(base, at, x))
    for case, values in enumerate(grid):
        settings = dict(zip(names, values, strict=True))
        try:
            v = _vehicle_of(base, settings)
            points = carbody_points(v, at, x)
        except InputError as exc:
            for model, V in itertools.product(models, speeds):
                rows.append(_failed(case, settings, V, model, len(labels), "error", str(exc)))
            continue
        labels = tuple(p[0] for p in points)
        xs = np.array([p[1] for p in points])
        for model in models:
            phi = carbody_shape(v, xs, model_bending(model, v))
            found: dict[int, RobustRow] = {}
            for K, idx in groups:
                try:
                    cl = closed_loop(v, model, K)
                except InputError as exc:
                    if exc.name != "controller":
                        raise
                    pole = _unstable_pole(exc)  # else a nearly singular loop: an error
                    z = math.nan if pole is None else _zeta(np.array([pole]))
                    status = "error" if pole is None else "unstable"
                    for i in idx:
                        found[i] = _failed(
                            case, settings, speeds[i], model, len(points), status,
                            f"{exc.value}" if pole is not None else str(exc), z,
                        )  # fmt: skip
                    continue
                S, aux = loop_covariance_batch(cl, np.array(speeds)[idx] / 3.6, spec, method)
                N = n_mv(np.einsum("pi,nij,pj->np", phi, S, phi))
                x_max, N_max = profile_max(v, model, S, n_points=n_profile)
                f = len(cl.actuators)
                F = np.sqrt(np.clip(np.diagonal(aux, axis1=1, axis2=2)[:, :f], 0, None)).max(1)
                z = _zeta(cl.poles)
                for k, i in enumerate(idx):
                    found[i] = RobustRow(
                        case, settings, speeds[i], model, tuple(N[k].tolist()),
                        float(N_max[k]), float(x_max[k]), float(F[k]), z, "ok",
                    )  # fmt: skip
            rows += [found[i] for i in range(len(speeds))]
    return RobustResult(tuple(rows), labels, names)


def _failed(case, settings, V, model, n, status, message, zeta=math.nan) -> RobustRow:
    nan = math.nan
    return RobustRow(case, settings, V, model, (nan,) * n, nan, nan, nan, zeta, status, message)
