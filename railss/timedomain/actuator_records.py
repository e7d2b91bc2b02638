"""The actuators in a closed-loop time-domain run: force and stroke records, exact values.

The closed loop of :func:`railss.active.closedloop.closed_loop` has, besides the
carbody accelerations, an actuator channel ``z = C_aux X + D_aux e``: each
force, the secondary deflections ``d_sec1``, ``d_sec2`` and each actuator's
relative velocity (:attr:`railss.active.closedloop.ClosedLoop.aux_names`).  After the
change of state of :func:`railss.active.loopcov.loop_spectral_model` it is driven by
the axle displacements alone, through the same modal recursions as the
accelerations (:func:`railss.timedomain.cascade.modal_response`, exact for a first-order
hold).  Its r.m.s. over the record is set next to the exact spectral value
(:func:`railss.active.loopcov.loop_covariances`, the figures of
``comfort(..., controller=K).actuators``) with the predicted scatter of a
T-second r.m.s. (:func:`railss.timedomain.scatter.residue_scatter`); see
``docs/simulation.rst``, "Actuators in the loop".
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..active.closedloop import ClosedLoop, closed_loop
from ..active.loopcov import loop_covariances, loop_residue_terms, loop_spectral_model
from ..covariance.spectral import SpectralModel, _min_gap, spectral_model
from ..errors import InputError
from ..track.excitation import axle_offsets
from .cascade import modal_response
from .scatter import grid_squared_integral, residue_scatter

__all__ = [
    "ACTUATOR_KEYS",
    "STROKES",
    "ActuatorRecord",
    "actuator_record",
    "actuator_scatter",
    "actuator_signals",
    "run_model",
]

STROKES = ("d_sec1", "d_sec2")
"""The strokes recorded: secondary deflections, carbody at the pivot minus bogie bounce, m."""

ACTUATOR_KEYS = (
    "speed_kmh", "model", "name", "force_rms_N", "force_rms_N_spectral", "force_cv",
    "stroke_rms_m", "stroke_rms_m_spectral", "stroke_cv", "power_mean_W", "power_mean_W_spectral",
)  # fmt: skip
"""Keys of each entry of the ``actuators`` list of :meth:`ActuatorRecord.rows`."""

_SHAPING_GAP = 1e-5  # relative gap below which the scatter is taken at V (1 + 1e-5)
_GRID_CHUNK = 2048  # frequencies solved at once by the grid fallback of actuator_scatter


def run_model(vehicle, model: str, controller, standard: str) -> SpectralModel:
    """The model a time-domain run's cascade is built from: the vehicle's, or the closed loop's.

    Parameters
    ----------
    vehicle : Vehicle
    model : str
        ``flexible`` or ``rigid``.
    controller : control.StateSpace, control.TransferFunction or None
        None for the passive vehicle.
    standard : str
        Weighting variant.

    Returns
    -------
    SpectralModel
        :func:`railss.covariance.spectral.spectral_model`, or
        :func:`railss.active.loopcov.loop_spectral_model` of the closed loop.
    """
    if controller is None:
        return spectral_model(vehicle, model, standard)
    return loop_spectral_model(closed_loop(vehicle, model, controller, standard=standard))


def actuator_signals(cl: ClosedLoop, eta: np.ndarray, dt: float) -> np.ndarray:
    """The actuator channel of the closed loop driven by the axle displacements.

    With ``X̃ = X − B_η' η`` the channel is ``C_aux X̃ + (D_η + C_aux B_η') η``
    (no ``η'`` term: the relative velocities are state rows, and a force fed
    straight from a track rate is refused, as by
    :func:`railss.active.loopcov.loop_spectral_model`); each pole of the closed loop is
    one recursion of :func:`railss.timedomain.cascade.modal_response`.

    Parameters
    ----------
    cl : ClosedLoop
    eta : ndarray, shape (N, 4)
        Irregularity under axles 1-4 at the sampling instants, m.
    dt : float
        Sampling interval, s.

    Returns
    -------
    ndarray, shape (N, len(cl.aux_names))
        The signals of ``cl.aux_names`` (N, m, m/s), from the static
        equilibrium of ``eta[0]``.
    """
    C, D, Bd = cl.C_aux, cl.D_aux, cl.B[:, 4:]
    if np.any(np.abs(D[:, 4:]) > 1e-12 * max(np.abs(D).max(), 1e-300)):  # pragma: no cover
        rule = "must not feed a track rate straight through to a force for a time-domain run"
        raise InputError("controller", "feedthrough from the track rates", rule)
    lam, Vv = np.linalg.eig(cl.A)
    b = np.linalg.solve(Vv, cl.B[:, :4] + cl.A @ Bd)
    (z,) = modal_response(lam, b, [C @ Vv], eta, dt)
    return z + eta @ (D[:, :4] + C @ Bd).T


def actuator_scatter(cl: ClosedLoop, V: float, track, T: float) -> tuple[np.ndarray, np.ndarray]:
    """The exact covariance of the actuator signals and the scatter of their T-second r.m.s.

    The exact integral of :func:`railss.timedomain.scatter.predicted_scatter` over the
    residue terms of :func:`railss.active.loopcov.loop_residue_terms` (at
    ``V (1 + 1e-5)`` where a shaping pole meets a closed-loop pole); where the
    residue form is ill conditioned, the direct frequency grid of
    :func:`railss.timedomain.scatter.grid_squared_integral`.

    Parameters
    ----------
    cl : ClosedLoop
    V : float
        Speed, m/s.
    track : float, str or TrackSpectrum
        A spectrum with a stable factor.
    T : float
        Length of the record, s.

    Returns
    -------
    aux : ndarray, shape (m, m)
        Covariance of the signals of ``cl.aux_names``
        (:func:`railss.active.loopcov.loop_covariances`).
    cv_rms : ndarray, shape (m,)
        Relative standard deviation of each r.m.s., half that of the mean
        square (0 where the variance is 0).
    """
    aux = loop_covariances(cl, V, track)[1]
    var, nc = np.diagonal(aux), cl.n_carbody
    if cl.residue_form_ok:
        Vr = V
        p, r, U = loop_residue_terms(cl, V, track)
        if _min_gap(p[-2:], p[:-2]) <= _SHAPING_GAP:  # a shaping pole on a fixed pole
            Vr = V * (1 + 1e-5)
            p, r, U = loop_residue_terms(cl, Vr, track)
        tau = axle_offsets(cl.vehicle) / Vr
        var_ms = residue_scatter(p, r[:, :, nc:], U[:, :, nc:], tau, T)
    else:
        tau = axle_offsets(cl.vehicle) / V
        var_ms = grid_squared_integral(lambda w: _delayed(cl, w, tau), tau, V, track) * 2 / T
    var_ms = np.clip(var_ms, 0.0, None)
    safe = np.where(var > 0, var, 1.0)
    return aux, np.where(var > 0, np.sqrt(var_ms) / safe, 0.0) / 2


def _delayed(cl: ClosedLoop, omega: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """``Σ_j H_j(iω) e^{iωτ_j}`` of the actuator channel, solved directly in chunks."""
    out = np.empty((len(omega), cl.C_aux.shape[0]), dtype=complex)
    eye = np.eye(cl.A.shape[0])
    for i in range(0, len(omega), _GRID_CHUNK):
        s = 1j * omega[i : i + _GRID_CHUNK, None, None]
        u = np.exp(s[:, :, 0] * tau[None, :])[:, :, None]  # (n, 4, 1)
        rhs = cl.B[:, :4] @ u + s * (cl.B[:, 4:] @ u)
        x = np.linalg.solve(s * eye - cl.A, rhs)
        out[i : i + _GRID_CHUNK] = (cl.C_aux @ x + (cl.D_aux[:, :4] + s * cl.D_aux[:, 4:]) @ u)[
            :, :, 0
        ]
    return out


@dataclass(frozen=True, eq=False)
class ActuatorRecord:
    """The actuators over the analysed record of a closed-loop run, and their exact values.

    Parameters
    ----------
    names : tuple of str
        Actuators the controller drives, in its output order (``F_sec1``,
        ``F_sec2``, ``F_x<pos>``).
    force : ndarray, shape (N, f)
        Force of each actuator, N.
    stroke : ndarray, shape (N, 2)
        ``d_sec1``, ``d_sec2`` (:data:`STROKES`), m.
    velocity : ndarray, shape (N, f)
        Relative velocity of each actuator: ``d_sec_i'`` for ``F_sec_i``, the
        carbody velocity at the actuator for ``F_x``, m/s.
    force_rms_spectral : ndarray, shape (f,)
        Exact r.m.s. force (:func:`railss.active.loopcov.loop_covariances`), N.
    stroke_rms_spectral : ndarray, shape (2,)
        Exact r.m.s. of ``d_sec1``, ``d_sec2``, m.
    power_mean_spectral : ndarray, shape (f,)
        Exact mean power ``E[F v]``, W.
    cv_force, cv_stroke : ndarray, shape (f,) and (2,)
        Predicted relative standard deviation of the record's r.m.s.
        (:func:`actuator_scatter`).
    """

    names: tuple[str, ...]
    force: np.ndarray = field(repr=False)
    stroke: np.ndarray = field(repr=False)
    velocity: np.ndarray = field(repr=False)
    force_rms_spectral: np.ndarray
    stroke_rms_spectral: np.ndarray
    power_mean_spectral: np.ndarray
    cv_force: np.ndarray
    cv_stroke: np.ndarray

    @property
    def force_rms(self) -> np.ndarray:
        """r.m.s. force of each actuator over the record, N."""
        return np.sqrt(np.mean(self.force**2, axis=0))

    @property
    def stroke_rms(self) -> np.ndarray:
        """r.m.s. of ``d_sec1``, ``d_sec2`` over the record, m."""
        return np.sqrt(np.mean(self.stroke**2, axis=0))

    @property
    def power_mean(self) -> np.ndarray:
        """Mean power ``F v`` of each actuator over the record, W (negative: it dissipates)."""
        return np.mean(self.force * self.velocity, axis=0)

    def _stroke_of(self, name: str) -> int | None:
        return STROKES.index("d_sec" + name[5:]) if name in ("F_sec1", "F_sec2") else None

    def rows(self, speed_kmh: float, model: str) -> list[dict[str, object]]:
        """One JSON-ready entry per actuator, the keys of :data:`ACTUATOR_KEYS`.

        Parameters
        ----------
        speed_kmh : float
            Speed of the run, km/h.
        model : str
            Carbody model of the run.

        Returns
        -------
        list of dict
            Record and exact r.m.s. force (N) and, for ``F_sec_i``, of the
            stroke ``d_sec_i`` (m; None for a carbody actuator), the predicted
            relative standard deviations ``force_cv``, ``stroke_cv`` of the
            record's values, and the mean power from the record and exact (W).
        """
        out = []
        f_rms, s_rms, power = self.force_rms, self.stroke_rms, self.power_mean
        for i, name in enumerate(self.names):
            k = self._stroke_of(name)
            values = (
                speed_kmh, model, name, f_rms[i], self.force_rms_spectral[i], self.cv_force[i],
                *((None,) * 3 if k is None else (s_rms[k], self.stroke_rms_spectral[k],
                                                 self.cv_stroke[k])),
                power[i], self.power_mean_spectral[i],
            )  # fmt: skip
            out.append(
                {
                    key: v if isinstance(v, str | type(None)) else float(v)
                    for key, v in zip(ACTUATOR_KEYS, values, strict=True)
                }
            )
        return out

    def table_lines(self) -> list[str]:
        """The forces and strokes from the record next to the exact values, as text lines.

        Returns
        -------
        list of str
            A block per kind (forces with their mean power, then strokes),
            each with its header, and a line of definitions.
        """
        lines = [
            f"{'actuator':<10}  {'force rms [N]':>13}  {'(±1 sd)':>8}  {'spectral':>9}  "
            f"{'diff':>6}  {'mean power [W]':>14}  {'spectral':>9}"
        ]
        f_rms, power = self.force_rms, self.power_mean
        for i, name in enumerate(self.names):
            diff = _diff(f_rms[i], self.force_rms_spectral[i])
            lines.append(
                f"{name:<10}  {f_rms[i]:13.2f}  {self.cv_force[i] * f_rms[i]:8.2f}  "
                f"{self.force_rms_spectral[i]:9.2f}  {diff}  {power[i]:14.3f}  "
                f"{self.power_mean_spectral[i]:9.3f}"
            )
        lines.append(
            f"{'stroke':<10}  {'rms [mm]':>13}  {'(±1 sd)':>8}  {'spectral':>9}  {'diff':>6}"
        )
        s_rms = self.stroke_rms
        for k, name in enumerate(STROKES):
            lines.append(
                f"{name:<10}  {s_rms[k] * 1e3:13.4f}  {self.cv_stroke[k] * s_rms[k] * 1e3:8.4f}  "
                f"{self.stroke_rms_spectral[k] * 1e3:9.4f}  "
                f"{_diff(s_rms[k], self.stroke_rms_spectral[k])}"
            )
        lines.append(
            "actuators from the record; spectral = exact closed-loop covariance "
            "(comfort(..., controller=K).actuators); mean power E[F v], v the relative velocity"
        )
        return lines

    def series(self) -> dict[str, np.ndarray]:
        """The force and stroke records as named columns.

        Returns
        -------
        dict of str to ndarray, each of shape (N,)
            ``F[<actuator>]`` (N) per actuator, then ``d_sec1``, ``d_sec2`` (m).
        """
        out = {f"F[{n}]": self.force[:, i] for i, n in enumerate(self.names)}
        out.update({n: self.stroke[:, k] for k, n in enumerate(STROKES)})
        return out


def _diff(value: float, reference: float) -> str:
    return f"{100 * (value / reference - 1):+5.1f}%" if reference > 0 else f"{'-':>6}"


def actuator_record(
    vehicle, model: str, controller, eta: np.ndarray, dt: float, k0: int, V: float, track,
    *, standard: str,
) -> ActuatorRecord | None:  # fmt: skip
    """The actuators of a closed-loop run over the axle inputs ``eta``.

    Parameters
    ----------
    vehicle : Vehicle
    model : str
        ``flexible`` or ``rigid``.
    controller : control.StateSpace, control.TransferFunction or None
        The controller in the loop; None gives None.
    eta : ndarray, shape (N, 4)
        The whole run's axle inputs, m (from its first sample).
    dt : float
        Sampling interval, s.
    k0 : int
        Samples of start-up transient discarded.
    V : float
        Speed, m/s.
    track : float, str or TrackSpectrum
        The spectrum of the exact values (the fit, for a measured record).
    standard : str
        Weighting of the run (selects the same closed loop).

    Returns
    -------
    ActuatorRecord or None
        None without a controller.
    """
    if controller is None:
        return None
    cl = closed_loop(vehicle, model, controller, standard=standard)
    z = actuator_signals(cl, eta, dt)[k0:]
    aux, cv = actuator_scatter(cl, V, track, len(z) * dt)
    rms = np.sqrt(np.clip(np.diagonal(aux), 0.0, None))
    f = len(cl.actuators)
    ks = slice(f, f + 2)
    return ActuatorRecord(
        names=cl.actuators,
        force=z[:, :f].copy(),
        stroke=z[:, ks].copy(),
        velocity=z[:, f + 2 :].copy(),
        force_rms_spectral=rms[:f],
        stroke_rms_spectral=rms[ks],
        power_mean_spectral=aux[np.arange(f), f + 2 + np.arange(f)],
        cv_force=cv[:f],
        cv_stroke=cv[ks],
    )
