"""N_MV (eq. 29) on a measured track: from its Welch estimate and from its eq. (23) fit.

The two routes of ``railss comfort --track-file``, side by side:

* ``N_MV_estimate``: the integral method (:func:`railss.covariance.integral.covariance_integral`)
  over the record's Welch estimate, log-interpolated between its bins, over
  the wave numbers the record has (:func:`railss.track.excitation.estimated_spectrum`);
* ``N_MV_fitted``: the covariance method (exact) with the least-squares fit of
  the eq. (23) form (:func:`railss.track.measured.estimate_track`).

Their difference is that of the two spectra over the band the vehicle
weights, not a numerical error.

Two things are stated beside the numbers rather than left to the reader:

* **a fit that cannot be used** (at a bound of its search, or with a large
  residual, :mod:`railss.track.fitcheck`): ``N_MV_fitted`` is then None
  (``null`` in JSON, ``-`` in the table) and :attr:`MeasuredComfortResult.warning`
  says why, in one line;
* **the band the record covers** at each speed: the estimate has wave numbers
  from its lowest bin Ω_1 to the Nyquist π/dx, which at speed V are the
  frequencies ``V Ω / 2π`` (``covered_hz`` of each row).  ``N_MV_estimate``
  integrates over that band only; the weightings act over
  :data:`WEIGHTING_BAND_HZ` (0.4-100 Hz, the band limit of every weighting of
  railss), and ``N_MV_fitted`` over all frequencies, extrapolating the fit.
  The record is not refused for a narrow band (at 250 km/h a record sampled
  every metre reaches 34.7 Hz, where little weighted vibration is left), but
  a row whose covered band misses part of the weighting band says so
  (``band_complete`` false).

With a controller in the loop both routes run on the closed loop (the
estimate by the closed-loop integral, the fit by the closed-loop covariance,
:func:`railss.track.excitation.closed_loop_track`), each with its actuator table.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable
from dataclasses import dataclass

from ..active.loopcov import actuator_table
from ..errors import InputError
from ..standards.en12299 import EN12299_F1, EN12299_F2
from ..track.estimate import TrackEstimate, estimate_track
from ..track.excitation import estimated_spectrum
from ..track.measured import MeasuredTrack
from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle
from .comfort_index import COMFORT_COLUMNS, ComfortResult, comfort

__all__ = ["MEASURED_COLUMNS", "WEIGHTING_BAND_HZ", "MeasuredComfortResult", "measured_comfort"]

MEASURED_COLUMNS = (*COMFORT_COLUMNS[:4], "N_MV_estimate", "N_MV_fitted")
"""Columns of :meth:`MeasuredComfortResult.to_pandas` and of its JSON rows."""

WEIGHTING_BAND_HZ = (EN12299_F1, EN12299_F2)
"""The band limit of the comfort weightings (Wa of eq. 28: 0.4-100 Hz), Hz."""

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
    from_fit : ComfortResult or None
        N_MV by the covariance method with the fitted spectrum; the same
        (model, speed, point) rows in the same order.  None when the fit
        cannot be used (``estimate.check.ok`` false).
    """

    estimate: TrackEstimate
    from_estimate: ComfortResult
    from_fit: ComfortResult | None

    @property
    def fit_ok(self) -> bool:
        """Whether the fit of eq. (23) can be used (:mod:`railss.track.fitcheck`)."""
        return self.estimate.check is None or self.estimate.check.ok

    @property
    def warning(self) -> str | None:
        """One line saying why ``N_MV_fitted`` is not given, or None.

        Returns
        -------
        str or None
        """
        if self.fit_ok:
            return None
        source = self.estimate.source or "track"
        return f"{source}: the fit of eq. (23) is not usable, N_MV_fitted not given: " + str(
            self.estimate.check.reason
        )

    def covered_hz(self, speed_kmh: float) -> tuple[float, float]:
        """The frequencies the record's estimate covers at a speed, Hz.

        Parameters
        ----------
        speed_kmh : float
            The speed, km/h.

        Returns
        -------
        tuple of float
            ``V Ω_1 / 2π`` and ``V (π / dx) / 2π``.
        """
        wave = self.estimate.Omega
        lo = float(wave[wave > 0][0]) if (wave > 0).any() else math.inf
        V = speed_kmh / 3.6
        return V * lo / (2 * math.pi), V * float(wave[-1]) / (2 * math.pi)

    def records(self) -> list[dict[str, object]]:
        """One dict per (model, speed, point) with both values of N_MV.

        Returns
        -------
        list of dict
            Keys :data:`MEASURED_COLUMNS` (``N_MV_fitted`` None for a fit that
            cannot be used), ``covered_hz`` (:meth:`covered_hz`) and
            ``band_complete`` (whether it holds :data:`WEIGHTING_BAND_HZ`).
        """
        out = []
        fitted = self.from_fit.rows if self.from_fit is not None else (None,) * len(self)
        for a, b in zip(self.from_estimate.rows, fitted, strict=True):
            row = {k: getattr(a, k) for k in MEASURED_COLUMNS[:4]}
            lo, hi = self.covered_hz(a.speed_kmh)
            out.append(
                row | {"N_MV_estimate": a.N_MV, "N_MV_fitted": None if b is None else b.N_MV}
                | {"covered_hz": [lo, hi], "band_complete": _complete(lo, hi)}
            )  # fmt: skip
        return out

    def __len__(self) -> int:
        return len(self.from_estimate.rows)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready: the track and its fit, the two methods, the rows.

        Returns
        -------
        dict
            ``{"track": ..., "methods": ..., "results": [...]}``, ``track.fit``
            with the fitted parameters, ``ok``, ``reason``, ``at_bound`` and
            ``scatter`` (:meth:`railss.track.fitcheck.FitCheck.to_dict`); with a
            controller also ``"actuators"``: the rows of
            :meth:`railss.active.loopcov.ActuatorRow.to_dict` of both routes, each
            with ``"spectrum"``: ``"estimate"`` or ``"fitted"``.
        """
        e = self.estimate
        track = {"source": e.source, "length_m": e.length_m, "dx_m": e.dx_m}
        check = e.check.to_dict() if e.check is not None else {"ok": True, "reason": None}
        track |= {"fit": dict(e.fitted.parameters) | check, "band_rad_per_m": list(e.band)}
        track["weighting_hz"] = list(WEIGHTING_BAND_HZ)
        out = {"track": track, "methods": dict(_METHODS), "results": self.records()}
        routes = (("estimate", self.from_estimate), ("fitted", self.from_fit))
        actuators = [
            r.to_dict() | {"spectrum": k} for k, res in routes if res is not None
            for r in res.actuators
        ]  # fmt: skip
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
        loop = self.from_estimate.actuators
        lines = [
            f"measured track {self.estimate.source or '(samples)'}: "
            f"{self.estimate.length_m:g} m, step {self.estimate.dx_m:g} m; fitted eq. (23): "
            f"A = {p['A']:.4e} rad·m, Omega_c = {p['Omega_c']:.4f}, Omega_r = {p['Omega_r']:.4f}"
            " rad/m" + ("; controller in the loop" if loop else ""),
        ]
        if self.estimate.check is not None:
            lines.append(self.estimate.check.line())
        lines.append(
            f"{'speed [km/h]':>12}  {'model':<8}  {'point':<10}  {'x [m]':>7}  "
            f"{'N_MV estimate':>13}  {'N_MV fitted':>11}  {'diff':>6}  covered [Hz]"
        )
        for r in self.records():
            est, fit = r["N_MV_estimate"], r["N_MV_fitted"]
            fit_s = f"{fit:11.4f}" if fit is not None else f"{'-':>11}"
            diff = f"{100 * (fit / est - 1):+5.1f}%" if fit is not None and est else f"{'-':>6}"
            lo, hi = r["covered_hz"]
            band = f"{lo:.3g}-{hi:.3g}" + ("" if r["band_complete"] else " *")
            est_s = f"{est:13.4f}" if est < 1e6 else f"{est:13.4e}"
            lines.append(
                f"{r['speed_kmh']:12.6g}  {r['model']:<8}  {r['point']:<10}  {r['x_m']:7.3f}  "
                f"{est_s}  {fit_s}  {diff}  {band}"
            )
        lines += [f"{k}: {v}" for k, v in _METHODS.items()]
        f1, f2 = WEIGHTING_BAND_HZ
        lines.append(
            f"covered: the frequencies V·Omega/2pi of the record's estimate (N_MV estimate "
            f"integrates over them only); * misses part of the weightings' {f1:g}-{f2:g} Hz"
        )
        for label, res in (("estimate", self.from_estimate), ("fitted", self.from_fit)):
            if res is not None and res.actuators:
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
        The integral over the estimate and the covariance with the fit (not
        computed for a fit that cannot be used: see
        :attr:`MeasuredComfortResult.warning`).
    """
    vehicle = as_vehicle(vehicle)
    if not isinstance(track, TrackEstimate):
        track = estimate_track(track, segment_m=segment_m, vehicle=vehicle)
    kw = {"models": models, "at": at, "x": x, "standard": standard, "controller": controller}
    from_estimate = comfort(
        vehicle, speeds_kmh, track=estimated_spectrum(track), method="integral", **kw
    )
    from_fit = None
    if track.check is None or track.check.ok:
        from_fit = comfort(vehicle, speeds_kmh, track=track.fitted, method="covariance", **kw)
    return MeasuredComfortResult(track, from_estimate, from_fit)


def _complete(lo: float, hi: float) -> bool:
    """Whether the covered band [lo, hi] Hz holds the weighting band."""
    return lo <= WEIGHTING_BAND_HZ[0] and hi >= WEIGHTING_BAND_HZ[1]
