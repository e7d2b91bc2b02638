"""A measured track: read a recorded vertical profile.

The file is a CSV of distance (m) and vertical irregularity (m), one sample a
line, an optional two-column header first, ``#`` comments and blank lines
ignored.  The distance must increase with a uniform step: every step within
:data:`SPACING_RTOL` (0.1 %) of the median step.  railss does not resample a
non-uniform record, since interpolation changes the spectrum at the short
wavelengths; resample it before, with a filter suited to the recording.

Its spectrum and the fit of eq. (23) are :mod:`railss.track.estimate`.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..io.inputfile import read_input
from ..vehicle.argument import as_vehicle
from ..vehicle.params import Vehicle

__all__ = ["SPACING_RTOL", "MeasuredTrack", "parse_track", "read_track"]

SPACING_RTOL = 1e-3
"""Largest relative departure of a step from the median step of a track file."""


OPTION = "--track-file"
"""The name every track-file error carries."""

_FIELDS = "distance [m], irregularity [m]"
_COLUMNS = f"two columns: {_FIELDS}"


@dataclass(frozen=True, eq=False)
class MeasuredTrack:
    """A recorded vertical irregularity on a uniform grid of distances.

    Parameters
    ----------
    x_m, eta_m : ndarray
        Distances, m, increasing with a uniform step, and the irregularity, m.
    dx_m : float
        The step, ``(x[-1] - x[0]) / (n - 1)``, m.
    source : str
        Where the samples come from (the file name).
    """

    x_m: np.ndarray
    eta_m: np.ndarray
    dx_m: float
    source: str = ""

    def __len__(self) -> int:
        return len(self.x_m)

    @property
    def length_m(self) -> float:
        """Length of the record, m."""
        return float(self.x_m[-1] - self.x_m[0])


def _line_error(lineno: int, rule: str, option: str) -> InputError:
    return InputError(option, f"line {lineno}", rule)


def _numbers(fields: list[str]) -> list[float] | None:
    try:
        return [float(f) for f in fields]
    except ValueError:
        return None


def parse_track(
    text: str, *, source: str = "", option: str = OPTION, vehicle: Vehicle | None = None
) -> MeasuredTrack:
    """Parse the text of a track file (see the module docstring for the format).

    Parameters
    ----------
    text, source, option : str
        The file's text, its name (kept on the result), the name errors carry.
    vehicle : Vehicle, optional
        The record must cover one vehicle, ``2 (a_c + a_b)`` from its first to
        its last axle (Table 1 when None: 21.56 m).

    Returns
    -------
    MeasuredTrack
        Or an InputError named `option` with the value ``"line N"``: a header
        that is not two columns, a line that is not two finite numbers, a
        distance that does not increase, a step off the median by more than
        :data:`SPACING_RTOL`, or a record shorter than the vehicle.
    """
    v = as_vehicle(vehicle)
    span = 2.0 * (v.a_c + v.a_b)
    xs: list[float] = []
    etas: list[float] = []
    lines: list[int] = []
    last = 0
    for lineno, raw in enumerate(text.splitlines(), start=1):
        last = lineno
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        fields = [f.strip() for f in line.split(",")]
        if len(fields) == 1 and len(line.split()) == 2 and _numbers(line.split()) is not None:
            raise _line_error(lineno, "must separate the two columns with a comma", option)
        values = _numbers(fields)
        if values is None and not xs and not lines:
            if len(fields) != 2:
                raise _line_error(lineno, f"a header must have {_COLUMNS}", option)
            lines.append(0)  # the header is taken
            continue
        if len(fields) != 2:
            raise _line_error(lineno, f"must have {_COLUMNS} (found {len(fields)})", option)
        if values is None:
            raise _line_error(lineno, f"must hold two numbers: {_FIELDS}", option)
        if not all(math.isfinite(v) for v in values):
            raise _line_error(lineno, f"must hold finite numbers (found {line!r})", option)
        if xs and not values[0] > xs[-1]:
            rule = f"distance must increase (x = {values[0]:g} m after {xs[-1]:g} m)"
            raise _line_error(lineno, rule, option)
        xs.append(values[0])
        etas.append(values[1])
        lines.append(lineno)
    data_lines = [n for n in lines if n]
    if len(xs) < 2 or xs[-1] - xs[0] < span:
        length = xs[-1] - xs[0] if len(xs) >= 2 else 0.0
        rule = f"the track is {length:g} m long, shorter than one vehicle ({span:g} m of axles)"
        raise _line_error(data_lines[-1] if data_lines else max(last, 1), rule, option)
    x = np.asarray(xs)
    steps = np.diff(x)
    ref = float(np.median(steps))
    off = np.flatnonzero(np.abs(steps - ref) > SPACING_RTOL * ref)
    if off.size:
        i = int(off[0])
        rule = f"step {steps[i]:g} m is off the median {ref:g} m by > {SPACING_RTOL:.1%}: resample"
        raise _line_error(data_lines[i + 1], rule, option)
    dx = float((x[-1] - x[0]) / (len(x) - 1))
    return MeasuredTrack(x, np.asarray(etas), dx, source)


def read_track(
    path: str | os.PathLike, *, option: str = OPTION, vehicle: Vehicle | None = None
) -> MeasuredTrack:
    """Read a track file: a CSV of distance (m) and vertical irregularity (m).

    Parameters
    ----------
    path : str or os.PathLike
        A regular file of at most :data:`railss.io.inputfile.MAX_INPUT_BYTES`.
    option : str
        The name the errors carry.
    vehicle : Vehicle, optional
        See :func:`parse_track`.

    Returns
    -------
    MeasuredTrack
        Or an InputError (:func:`~railss.io.inputfile.read_input`, :func:`parse_track`).
    """
    text = read_input(path, option=option, what="track file")
    return parse_track(text, source=os.fspath(path), option=option, vehicle=vehicle)
