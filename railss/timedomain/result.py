"""The result of a time-domain run: its records, their EN 12299 indices and exports.

Returned by :func:`railss.simulate`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..track.fitcheck import FitCheck
from ..track.sampled import TrackProfile
from ..vehicle.params import Vehicle
from .actuator_records import ActuatorRecord

__all__ = ["SimulationResult"]


# ------------------------------------------------------------------ result


def _finite(value: float) -> float | None:
    """A JSON value: ``None`` where the reference could not be computed (NaN)."""
    return float(value) if np.isfinite(value) else None


def _cell(value: float, spec: str, unit: str = "") -> str:
    """A table cell, ``-`` where the reference could not be computed (NaN)."""
    if not np.isfinite(value):
        return "-".rjust(len(f"{0.0:{spec}}{unit}"))
    return f"{value:{spec}}{unit}"


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """A time-domain run over a random track and the comfort indices from it.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle simulated.
    speed_kmh : float
        Speed, km/h.
    model : str
        ``'flexible'`` or ``'rigid'``.
    points : tuple of (str, float)
        Labels and positions from the front end, m.
    seed : int or None
        Seed of the generator (None when a Generator was passed).
    dt : float
        Sampling interval, s.
    transient : float
        Start-up time discarded, s.
    t : ndarray
        Times of the analysed record, s (from the start of the run).
    profile : TrackProfile
        The irregularity under axle 1 (leading) over the analysed record.
    eta : ndarray, shape (len(t), 4)
        Irregularity under axles 1-4 at the times t, m (eq. 6).
    a : ndarray, shape (len(t), P)
        Vertical acceleration at each point, m/s², before the weighting.
    a_w : ndarray, shape (len(t), P)
        Wa·Wb-weighted vertical acceleration at each point, m/s².
    a_wk : ndarray, shape (len(t), P)
        Wk-weighted (ISO 2631-1) vertical acceleration at each point, m/s².
    rms_5s : ndarray, shape (n_windows, P)
        r.m.s. of each complete 5-s window of the analysed record, m/s².
    cc_z : ndarray, shape (len(t) - n + 1, P)
        EN 12299's continuous comfort Cc_z: the r.m.s. of ``a_w`` over the 5 s
        (n samples) ending at each of the times ``t[n - 1:]``, m/s².
    a_rms : ndarray, shape (P,)
        r.m.s. over the analysed record, m/s².
    N_MV_time : ndarray, shape (P,)
        ``6 Φ⁻¹(0.95) a_rms`` (the Gaussian definition of eq. 29).
    N_MV_en12299 : ndarray, shape (P,)
        ``6 ×`` the 95th percentile of ``rms_5s`` (EN 12299, eq. 26).
    N_MV_spectral : ndarray, shape (P,)
        Eq. (29) from :func:`railss.ride.comfort_index.comfort`, same vehicle and points.
    cv_time : ndarray, shape (P,)
        Predicted relative standard deviation of ``N_MV_time`` over records of
        this length (:func:`predicted_scatter`).
    VDV : ndarray, shape (P,)
        Vibration dose value ``(∫ a_wk⁴ dt)^(1/4)`` of the analysed record, m/s^1.75.
    VDV_spectral : ndarray, shape (P,)
        Its expectation for a Gaussian response, ``(3T)^(1/4) σ_wk``
        (:func:`railss.standards.indices.vdv`, σ from :func:`railss.ride.comfort_index.comfort`).
    track_file : str or None
        The measured record driven (None for a random track); ``N_MV_spectral``
        and ``cv_time`` are then those of its fitted eq. (23) spectrum, NaN
        (null in :meth:`to_dict`, ``-`` in :meth:`table`) when that fit cannot
        be used (:mod:`railss.track.fitcheck`).
    actuators : ActuatorRecord or None
        With a controller in the loop: each actuator's force and the strokes
        ``d_sec1``, ``d_sec2`` over the analysed record, their r.m.s. next to
        the exact values and scatter (:mod:`railss.timedomain.actuator_records`).
    fit_check : FitCheck or None
        For a measured record, the judgement of its eq. (23) fit
        (:class:`railss.track.fitcheck.FitCheck`); None for a random track.
    """

    vehicle: Vehicle = field(repr=False)
    speed_kmh: float
    model: str
    points: tuple[tuple[str, float], ...]
    seed: int | None
    dt: float
    transient: float
    t: np.ndarray = field(repr=False)
    profile: TrackProfile = field(repr=False)
    eta: np.ndarray = field(repr=False)
    a: np.ndarray = field(repr=False)
    a_w: np.ndarray = field(repr=False)
    a_wk: np.ndarray = field(repr=False)
    rms_5s: np.ndarray = field(repr=False)
    cc_z: np.ndarray = field(repr=False)
    a_rms: np.ndarray
    N_MV_time: np.ndarray
    N_MV_en12299: np.ndarray
    N_MV_spectral: np.ndarray
    cv_time: np.ndarray
    VDV: np.ndarray
    VDV_spectral: np.ndarray
    track_file: str | None = None
    actuators: ActuatorRecord | None = field(default=None, repr=False)
    fit_check: FitCheck | None = field(default=None, repr=False)

    @property
    def duration(self) -> float:
        """Length of the analysed record, s."""
        return len(self.t) * self.dt

    @property
    def labels(self) -> list[str]:
        """Point labels, in order."""
        return [p[0] for p in self.points]

    def cc_z_stats(self) -> dict[str, np.ndarray]:
        """The distribution of the continuous comfort Cc_z over the run, per point.

        Returns
        -------
        dict of str to ndarray, shape (P,)
            ``Cc_z_p50``, ``Cc_z_p95`` (percentiles over the sliding windows),
            ``Cc_z_max`` (m/s²).  EN 12299 gives typical values of Cc, not
            class limits, so no time above a limit is reported.
        """
        cc = self.cc_z
        p50, p95 = np.percentile(cc, [50, 95], axis=0)
        out = {"Cc_z_p50": p50, "Cc_z_p95": p95, "Cc_z_max": cc.max(axis=0)}
        return out

    def series(self) -> dict[str, np.ndarray]:
        """The analysed record as named columns (what ``railss simulate --save`` writes).

        Returns
        -------
        dict of str to ndarray, each of shape (len(t),)
            ``t`` (s); ``eta[1]`` to ``eta[4]``, the irregularity under each
            axle (m); then per point ``a[<point>]``, ``a_w[<point>]`` and
            ``a_wk[<point>]``: the unweighted, the Wa·Wb-weighted and the
            Wk-weighted vertical acceleration (m/s²); with a controller
            ``F[<actuator>]`` (N), ``d_sec1`` and ``d_sec2`` (m).
        """
        out = {"t": self.t}
        out.update({f"eta[{j + 1}]": self.eta[:, j] for j in range(self.eta.shape[1])})
        for name, rec in (("a", self.a), ("a_w", self.a_w), ("a_wk", self.a_wk)):
            out.update({f"{name}[{p}]": rec[:, i] for i, p in enumerate(self.labels)})
        return out if self.actuators is None else out | self.actuators.series()

    def to_dict(self, details: bool = False) -> dict[str, object]:
        """The comfort indices per point, JSON-ready.

        Parameters
        ----------
        details : bool
            Add ``a_w_rms`` and ``cv_time`` to each entry, and a
            ``"simulation"`` entry with speed, model, seed, sampling interval,
            transient, analysed duration and number of 5-s windows.

        Returns
        -------
        dict
            ``{"results": [{"point", "x_m", "N_MV_time", "N_MV_en12299",
            "N_MV_spectral", "VDV", "VDV_spectral", "Cc_z_p50", "Cc_z_p95",
            "Cc_z_max"}, ...]}``;
            with a controller also ``"actuators"``
            (:meth:`railss.timedomain.actuator_records.ActuatorRecord.rows`).
        """
        rows = []
        stats = self.cc_z_stats()
        for i, (label, x) in enumerate(self.points):
            row = {
                "point": label,
                "x_m": float(x),
                "N_MV_time": float(self.N_MV_time[i]),
                "N_MV_en12299": float(self.N_MV_en12299[i]),
                "N_MV_spectral": _finite(self.N_MV_spectral[i]),
                "VDV": float(self.VDV[i]),
                "VDV_spectral": _finite(self.VDV_spectral[i]),
            }
            row.update({k: float(v[i]) for k, v in stats.items()})
            if details:
                row["a_w_rms"] = float(self.a_rms[i])
                row["cv_time"] = _finite(self.cv_time[i])
            rows.append(row)
        out: dict[str, object] = {"results": rows}
        if self.actuators is not None:
            out["actuators"] = self.actuators.rows(self.speed_kmh, self.model)
        if details:
            out["simulation"] = {
                "speed_kmh": self.speed_kmh,
                "model": self.model,
                "seed": self.seed,
                "dt_s": self.dt,
                "transient_s": self.transient,
                "duration_s": self.duration,
                "n_windows": int(self.rms_5s.shape[0]),
            }
        return out

    def table(self) -> str:
        """N_MV from the time history next to the spectral value, per point.

        Returns
        -------
        str
            A heading line, one line per point and a line of definitions.
        """
        source = f"seed {self.seed}" if self.track_file is None else f"track {self.track_file}"
        head = (
            f"time-domain run: {self.model}, {self.speed_kmh:g} km/h, {source}, "
            f"{self.duration:g} s analysed after a {self.transient:.1f} s transient, "
            f"dt = {self.dt * 1e3:g} ms"
        )
        lines = [
            head,
            f"{'point':<10}  {'x [m]':>7}  {'a_w rms':>8}  {'N_MV_time':>9}  "
            f"{'(±1 sd)':>7}  {'N_MV_spectral':>13}  {'diff':>6}  {'N_MV_en12299':>12}",
        ]
        for i, (label, x) in enumerate(self.points):
            diff = 100 * (self.N_MV_time[i] / self.N_MV_spectral[i] - 1)
            lines.append(
                f"{label:<10}  {x:7.3f}  {self.a_rms[i]:8.5f}  {self.N_MV_time[i]:9.4f}  "
                f"{_cell(self.cv_time[i] * self.N_MV_time[i], '7.4f')}  "
                f"{_cell(self.N_MV_spectral[i], '13.4f')}  "
                f"{_cell(diff, '+5.1f', '%')}  {self.N_MV_en12299[i]:12.4f}"
            )
        lines.append(
            "N_MV_time = 6·Φ⁻¹(0.95)·r.m.s. (eq. 29, Gaussian); "
            "N_MV_en12299 = 6·P95 of the 5-s r.m.s. values (eq. 26)"
        )
        stats = self.cc_z_stats()
        lines.append(
            f"{'point':<10}  {'VDV':>7}  {'expected':>8}  {'Cc_z p50':>8}  {'p95':>6}  {'max':>6}"
        )
        for i, label in enumerate(self.labels):
            lines.append(
                f"{label:<10}  {self.VDV[i]:7.4f}  {_cell(self.VDV_spectral[i], '8.4f')}  "
                f"{stats['Cc_z_p50'][i]:8.4f}  {stats['Cc_z_p95'][i]:6.4f}  "
                f"{stats['Cc_z_max'][i]:6.4f}"
            )
        lines.append(
            "VDV = (∫ a_wk⁴ dt)^(1/4), Wk of ISO 2631-1, m/s^1.75; expected (3T)^(1/4)·σ_wk; "
            "Cc_z = sliding 5-s r.m.s. of a_w (EN 12299), m/s²"
        )
        return "\n".join(lines + ([] if self.actuators is None else self.actuators.table_lines()))

    __str__ = table

    def to_pandas(self):
        """The per-point table as a :class:`pandas.DataFrame` (needs pandas).

        Returns
        -------
        pandas.DataFrame
            One row per point, the columns of ``to_dict(details=True)["results"]``.
        """
        try:
            import pandas as pd
        except ImportError:
            raise InputError("to_pandas", "pandas", "needs pandas installed") from None
        return pd.DataFrame(self.to_dict(details=True)["results"])

    def to_time_response(self):
        """The analysed record as a :class:`control.TimeResponseData`.

        Returns
        -------
        control.TimeResponseData
            Time ``t``; outputs ``a[<point>]`` (unweighted) then
            ``a_w[<point>]`` (Wa·Wb-weighted), m/s²; inputs ``eta[1]`` to
            ``eta[4]``, the irregularity under each axle, m.
        """
        import control

        labels = self.labels
        return control.TimeResponseData(
            self.t,
            np.concatenate([self.a, self.a_w], axis=1).T,
            inputs=self.eta.T,
            output_labels=[f"a[{p}]" for p in labels] + [f"a_w[{p}]" for p in labels],
            input_labels=[f"eta[{j}]" for j in range(1, self.eta.shape[1] + 1)],
            title=f"railss simulate: {self.model}, {self.speed_kmh:g} km/h, seed {self.seed}",
            sysname=f"railss {self.model} vehicle",
        )

    def plot(self, ax=None):
        """Draw the track profile, weighted accelerations, running 5-s r.m.s. (and actuators).

        Parameters
        ----------
        ax : matplotlib Axes or sequence of 3 or 4 Axes, optional
            Three Axes receive the three panels, a fourth the actuators (with a
            controller); a single Axes receives the running r.m.s. only.

        Returns
        -------
        Axes or ndarray of Axes
            The Axes drawn into (an array of three, or four, for the full figure).
        """
        from ..plots.simulate import plot_simulation

        return plot_simulation(self, ax=ax)
