"""N_MV (eq. 29) on a measured track: from its Welch estimate and from its eq. (23) fit.

The two routes of ``railss comfort --track-file``, side by side:

* ``N_MV_estimate``: the integral method (:func:`railss.covariance.integral.covariance_integral`)
  over the record's Welch estimate, log-interpolated between its bins, over
  the wave numbers the record has (:func:`railss.track.excitation.estimated_spectrum`);
* ``N_MV_fitted``: the covariance method (exact) with the least-squares fit of
  the eq. (23) form (:func:`railss.track.measured.estimate_track`).

Their difference is that of the two spectra over the band the vehicle
weights, not a numerical error.  With a controller in the loop both routes
run on the closed loop (the estimate by the closed-loop integral, the fit by
the closed-loop covariance, :func:`railss.track.excitation.closed_loop_track`),
each with its actuator table.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import dataclass

from ..active.loopcov import actuator_table
from ..errors import InputError
from ..track.estimate import TrackEstimate, estimate_track
from ..track.excitation import estimated_spectrum
from ..track.measured import MeasuredTrack
from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle
from .comfort_index import COMFORT_COLUMNS, ComfortResult, comfort

__all__ = ["MEASURED_COLUMNS", "MeasuredComfortResult", "measured_comfort"]

MEASURED_COLUMNS = (*COMFORT_COLUMNS[:4], "N_MV_estimate", "N_MV_fitted")
"""Columns of :meth:`MeasuredComfortResult.to_pandas` and of its JSON rows."""

_METHODS = {
    "N_MV_estimate": "integral method over the Welch estimate (log-interpolated)",
    "N_MV_fitted": "covariance method with the fitted eq. (23) spectrum",
}


@dataclass(frozen=True, eq=False)
class MeasuredComfortResult:
    """N_MV of one measured track by the two routes, row for row.

    Parameters
    ----------
    estimate : TrackEstimate
        The record's spectrum and fit (:func:`railss.track.measured.estimate_track`).
    from_estimate : ComfortResult
        N_MV by the integral method over the Welch estimate.
    from_fit : ComfortResult
        N_MV by the covariance method with the fitted spectrum; the same
        (model, speed, point) rows in the same order.
    """

    estimate: TrackEstimate
    from_estimate: ComfortResult
    from_fit: ComfortResult

    def records(self) -> list[dict[str, object]]:
        """One dict per (model, speed, point) with both values of N_MV.

        Returns
        -------
        list of dict
            Keys :data:`MEASURED_COLUMNS`.
        """
        out = []
        for a, b in zip(self.from_estimate.rows, self.from_fit.rows, strict=True):
            row = {k: getattr(a, k) for k in MEASURED_COLUMNS[:4]}
            out.append(row | {"N_MV_estimate": a.N_MV, "N_MV_fitted": b.N_MV})
        return out

    def to_dict(self) -> dict[str, object]:
        """JSON-ready: the track and its fit, the two methods, the rows.

        Returns
        -------
        dict
            ``{"track": ..., "methods": ..., "results": [...]}``; with a
            controller also ``"actuators"``: the rows of
            :meth:`railss.active.loopcov.ActuatorRow.to_dict` of both routes, each
            with ``"spectrum"``: ``"estimate"`` or ``"fitted"``.
        """
        e = self.estimate
        track = {"source": e.source, "length_m": e.length_m, "dx_m": e.dx_m}
        track |= {"fit": dict(e.fitted.parameters), "band_rad_per_m": list(e.band)}
        out = {"track": track, "methods": dict(_METHODS), "results": self.records()}
        routes = (("estimate", self.from_estimate), ("fitted", self.from_fit))
        actuators = [r.to_dict() | {"spectrum": k} for k, res in routes for r in res.actuators]
        return out | ({"actuators": actuators} if actuators else {})

    def to_pandas(self):
        """The rows as a table (needs pandas).

        Returns
        -------
        pandas.DataFrame
            Columns :data:`MEASURED_COLUMNS`.
        """
        try:
            import pandas as pd
        except ImportError:
            raise InputError("to_pandas", "pandas", "needs pandas installed") from None
        return pd.DataFrame(self.records(), columns=list(MEASURED_COLUMNS))

    def table(self) -> str:
        """Both values of N_MV side by side, with the fit they come from.

        Returns
        -------
        str
            A heading, one line per row, and the definitions of the columns.
        """
        p = self.estimate.fitted.parameters
        lines = [
            f"measured track {self.estimate.source or '(samples)'}: "
            f"{self.estimate.length_m:g} m, step {self.estimate.dx_m:g} m; fitted eq. (23): "
            f"A = {p['A']:.4e} rad·m, Omega_c = {p['Omega_c']:.4f}, Omega_r = {p['Omega_r']:.4f}"
            " rad/m" + ("; controller in the loop" if self.from_fit.actuators else ""),
            f"{'speed [km/h]':>12}  {'model':<8}  {'point':<10}  {'x [m]':>7}  "
            f"{'N_MV estimate':>13}  {'N_MV fitted':>11}  {'diff':>6}",
        ]
        for r in self.records():
            diff = r["N_MV_fitted"] / r["N_MV_estimate"] - 1
            lines.append(
                f"{r['speed_kmh']:12.6g}  {r['model']:<8}  {r['point']:<10}  {r['x_m']:7.3f}  "
                f"{r['N_MV_estimate']:13.4f}  {r['N_MV_fitted']:11.4f}  {100 * diff:+5.1f}%"
            )
        lines += [f"{k}: {v}" for k, v in _METHODS.items()]
        for label, res in (("estimate", self.from_estimate), ("fitted", self.from_fit)):
            if res.actuators:
                lines += ["", f"actuators, {label}: {_METHODS['N_MV_' + label]}"]
                lines.append(actuator_table(res.actuators))
        return "\n".join(lines)

    __str__ = table


def measured_comfort(
    track: MeasuredTrack | TrackEstimate | str | os.PathLike,
    vehicle: Vehicle | None = None,
    speeds_kmh: float | Iterable[float] = 250.0,
    *,
    models="flexible",
    at=None,
    x=None,
    standard: str = "en12299",
    segment_m: float | None = None,
    controller=None,
) -> MeasuredComfortResult:
    """N_MV on a measured track from its Welch estimate and from its eq. (23) fit.

    Parameters
    ----------
    track : MeasuredTrack, TrackEstimate or path
        The record, its estimate, or a track file (:func:`railss.track.measured.read_track`).
    vehicle : Vehicle, optional
        Defaults to Table 1.
    speeds_kmh, models, at, x, standard
        As for :func:`railss.ride.comfort_index.comfort`.
    segment_m : float, optional
        Welch segment length, m (:func:`railss.track.measured.welch_psd`).
    controller : control.StateSpace or control.TransferFunction, optional
        A controller in the loop, as for :func:`railss.ride.comfort_index.comfort`:
        both routes then run on the closed loop and hold its actuator table.

    Returns
    -------
    MeasuredComfortResult
        The integral over the estimate and the covariance with the fit.
    """
    vehicle = as_vehicle(vehicle)
    if not isinstance(track, TrackEstimate):
        track = estimate_track(track, segment_m=segment_m, vehicle=vehicle)
    kw = {"models": models, "at": at, "x": x, "standard": standard, "controller": controller}
    from_estimate = comfort(
        vehicle, speeds_kmh, track=estimated_spectrum(track), method="integral", **kw
    )
    from_fit = comfort(vehicle, speeds_kmh, track=track.fitted, method="covariance", **kw)
    return MeasuredComfortResult(track, from_estimate, from_fit)
