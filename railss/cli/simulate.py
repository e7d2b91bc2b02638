"""``railss simulate``: a time-domain run over a random track, comfort indices from the record."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..io.figure import check_figure_path, save_figure
from ..io.output import atomic_path, check_output_file, output_errors
from ..timedomain.run import DEFAULT_SAMPLE_RATE, MAX_STEPS, simulate
from .common import (
    add_model_option,
    add_point_options,
    add_track_options,
    add_vehicle_options,
    option_names,
    parse_speed,
    point_arguments,
    track_argument,
    vehicle_from,
)
from .controller import (
    ACTUATOR_OPTIONS,
    actuator_argument,
    add_controller_options,
    controller_argument,
)
from .provenance import provenance

_OPTION = {
    "duration": "--duration",
    "sample_rate": "--sample-rate",
    "track_A": "--track-A",
    "track": "--track",
}

HELP = "simulate a run over a random track and compare N_MV from the record with eq. (29)"

SERIES_FORMATS = ("csv", "npz", "mat")
"""File suffixes of ``--save``: a CSV table, a NumPy ``.npz`` archive or a MATLAB MAT-file."""

_UNITS = {"t": "s", "eta": "m", "a": "m/s^2", "a_w": "m/s^2", "a_wk": "m/s^2", "F": "N",
          "d_sec1": "m", "d_sec2": "m"}  # fmt: skip


def column_unit(name: str) -> str:
    """The SI unit of a series column (``a_w[front]`` -> ``m/s^2``).

    Parameters
    ----------
    name : str
        A key of :meth:`railss.timedomain.result.SimulationResult.series`.

    Returns
    -------
    str
    """
    return _UNITS.get(name.partition("[")[0], "-")


def matlab_name(name: str) -> str:
    """A MATLAB variable name for a series column: ``a_w[front]`` -> ``a_w_front``.

    Parameters
    ----------
    name : str

    Returns
    -------
    str
    """
    return name.replace("[", "_").replace("]", "")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--speed", metavar="KMH", required=True, help="speed in km/h, 0.001 <= v <= 600"
    )
    add_model_option(parser, both=False)
    parser.add_argument(
        "--duration",
        metavar="SECONDS",
        default="600",
        help="simulated time, s, including the start-up transient that is discarded (default 600)",
    )
    parser.add_argument(
        "--seed", metavar="N", default="0", help="seed of the random track, a whole number >= 0"
    )
    add_track_options(parser, track_file=True)
    parser.add_argument(
        "--sample-rate",
        metavar="HZ",
        default=str(DEFAULT_SAMPLE_RATE),
        help=f"sampling rate, Hz (default {DEFAULT_SAMPLE_RATE:g}); "
        f"duration × sample rate <= {MAX_STEPS:.0e} steps",
    )
    add_point_options(parser)
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument(
        "--plot",
        metavar="FILE",
        help="save the track, weighted accelerations and running r.m.s. (format from the suffix)",
    )
    parser.add_argument(
        "--save",
        metavar="FILE",
        help="write the time series (t, eta under each axle, raw and weighted accelerations; "
        "in closed loop the actuator forces and strokes) as .csv (headers with units), "
        ".npz or .mat (MATLAB)",
    )
    add_controller_options(parser)
    add_vehicle_options(parser)


def _number(option: str, raw: str, unit: str) -> float:
    try:
        return float(raw)
    except ValueError:
        raise InputError(option, raw, f"must be a number of {unit}") from None


def _seed(raw: str) -> int:
    try:
        value = int(raw)
    except ValueError:
        raise InputError("--seed", raw, "must be a whole number >= 0") from None
    if value < 0:
        raise InputError("--seed", raw, "must be a whole number >= 0")
    return value


def _save_plot(result, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    axes = result.plot()
    fig = axes[0].figure
    try:
        save_figure(fig, path, format=check_figure_path(path, "--plot"), option="--plot", dpi=110)
    finally:
        plt.close(fig)


def check_series_path(path: str) -> str:
    """Check, before the run, that ``--save`` can write the series at ``path``.

    Parameters
    ----------
    path : str
        The file; its suffix gives the format.

    Returns
    -------
    str
        ``csv`` or ``npz``.

    Raises
    ------
    InputError
        Naming ``--save``: an unknown suffix, or a target that
        :func:`railss.io.output.check_output_file` refuses (empty, a directory,
        a device or link, a missing or unwritable folder).
    """
    check_output_file(path, "--save")
    fmt = Path(path).suffix[1:].lower()
    if fmt not in SERIES_FORMATS:
        raise InputError("--save", path, "must end in .csv, .npz or .mat")
    return fmt


def write_series(result, path: str) -> None:
    """Write :meth:`railss.timedomain.run.SimulationResult.series` whole or not at all.

    A ``.csv`` has one header line of column names with their units
    (``a_w[front] [m/s^2]``) and one line per sample (10 significant
    digits); a ``.npz`` holds each column as an array under its name,
    exactly, with ``points`` (labels), ``x_m`` and the run's ``speed_kmh``,
    ``dt_s`` and ``seed``; a ``.mat`` (:func:`scipy.io.savemat`) the same
    arrays under MATLAB names (:func:`matlab_name`), with ``columns`` (the
    names of the ``.npz``) and ``units``.

    Parameters
    ----------
    result : SimulationResult
        The run.
    path : str
        The file, checked by :func:`check_series_path`.
    """
    fmt = check_series_path(path)
    columns = result.series()
    extra = {
        "points": np.array(result.labels),
        "x_m": np.array([x for _, x in result.points]),
        "speed_kmh": np.array(result.speed_kmh),
        "dt_s": np.array(result.dt),
        "seed": np.array(-1 if result.seed is None else result.seed),
    }
    with output_errors("--save", path), atomic_path(path) as tmp:
        if fmt == "npz":
            with open(tmp, "wb") as fh:
                np.savez(fh, **columns, **extra)
        elif fmt == "mat":
            from scipy.io import savemat

            named = {matlab_name(k): v for k, v in columns.items()}
            meta = {"columns": np.array(list(columns), dtype=object),
                    "units": np.array([column_unit(k) for k in columns], dtype=object)}  # fmt: skip
            with open(tmp, "wb") as fh:
                savemat(fh, {**named, **extra, **meta}, do_compression=True)
        else:
            data = np.column_stack(list(columns.values()))
            with open(tmp, "w", encoding="utf-8", newline="") as fh:
                fh.write(",".join(f"{k} [{column_unit(k)}]" for k in columns) + "\n")
                np.savetxt(fh, data, fmt="%.10g", delimiter=",")


def run(args: argparse.Namespace) -> int:
    speed = parse_speed(args.speed)
    duration = _number("--duration", args.duration, "seconds")
    seed = _seed(args.seed)
    sample_rate = _number("--sample-rate", args.sample_rate, "Hz")
    at, xs = point_arguments(args)
    vehicle = vehicle_from(args)
    if args.track_file is not None:  # the run over the record, no random generation
        from ..track.measured import read_track

        track = read_track(args.track_file, vehicle=vehicle)
    else:
        track = track_argument(args)
    # before the run: a bad file name must not cost a whole simulation
    if args.plot is not None:
        check_figure_path(args.plot, "--plot")
    if args.save is not None:
        check_series_path(args.save)
    K, option = controller_argument(args, vehicle)
    options = _OPTION if K is None else {**_OPTION, "controller": option, **ACTUATOR_OPTIONS}
    with option_names(options):
        result = simulate(
            vehicle, speed, model=args.model, duration=duration, seed=seed, at=at, x=xs,
            track=track, sample_rate=sample_rate, controller=K,
            actuator=None if K is None else actuator_argument(args),
        )  # fmt: skip
    if args.plot is not None:
        _save_plot(result, args.plot)
    if args.save is not None:
        write_series(result, args.save)
    prov = provenance(args, vehicle, "simulate", models=args.model, method="time domain")
    if args.json:
        data = result.to_dict()
        worst = int(np.argmax(result.N_MV_time))
        for i, row in enumerate(data["results"]):
            row["a_w_rms"] = float(result.a_rms[i])
            row["critical"] = i == worst
        prov.emit_json(data)
    else:
        prov.print(result.table())
    if result.fit_check is not None and not result.fit_check.ok:
        _warn_fit(result)  # the spectral reference came from the fit of eq. (23)
    return 0


def _warn_fit(result) -> None:
    """One stderr line when the record's fit of eq. (23) could not be used as the reference."""
    import sys

    print(
        f"railss: warning: {result.track_file}: the fit of eq. (23) is not usable, so "
        f"N_MV_spectral, VDV_spectral and cv_time (which come from it) are left out: "
        f"{result.fit_check.reason}",
        file=sys.stderr,
    )
