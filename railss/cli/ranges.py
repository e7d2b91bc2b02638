"""``--range START:STOP:COUNT`` and ``--range START:STOP --step STEP``: a swept axis's values.

railss reads three numbers as START:STOP:COUNT; MATLAB's colon reads them as
START:STEP:STOP.  Where the two readings could both be meant, the range is
refused and the message shows both: a stop below the start (``50:5:300``,
300 values from 50 down to 5, or 51 values from 50 up to 300 in steps of 5),
or a count that is an exact MATLAB stop above a non-negative start
(``0:5:300``).  The step form ``--range START:STOP --step STEP`` is never
ambiguous.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError

__all__ = ["MAX_RANGE_VALUES", "parse_range"]

MAX_RANGE_VALUES = 10_000_000
"""Most values of one ``--range`` (a step too small for its span is an error, not a long run)."""

_RULE = "must be START:STOP:COUNT (COUNT values, ends included) or START:STOP with --step STEP"


def _number(name: str, text: str, item: str) -> float:
    try:
        value = float(item)
    except ValueError:
        raise InputError(name, text, _RULE) from None
    if not math.isfinite(value):
        raise InputError(name, text, f"{_RULE}; {item!r} is not a finite number")
    return value


def _matlab_reading(start: float, step: float, stop: float) -> str:
    """What MATLAB's ``START:STEP:STOP`` gives, in words."""
    if step <= 0 or stop < start:
        return "an empty range" if step > 0 or step == 0 else "a descending range"
    n = math.floor((stop - start) / step + 1e-9) + 1
    return f"{n} values from {start:g} to {start + (n - 1) * step:g} in steps of {step:g}"


def _ambiguous(text: str, start: float, stop: float, count: int, name: str) -> None:
    """Refuse a three-part range that reads as MATLAB's START:STEP:STOP (see the module)."""
    descending = stop < start
    whole = False
    if count > stop > 0 and start >= 0:
        steps = (count - start) / stop
        whole = steps >= 2 and abs(steps - round(steps)) < 1e-9
    if not (descending or whole):
        return
    ours = f"{count} values from {start:g} {'down' if descending else 'up'} to {stop:g}"
    theirs = _matlab_reading(start, stop, count)
    hint = f"--range {start:g}:{count:g} --step {stop:g}"
    if descending:
        rule = "has STOP below START"
        former = f"{stop:g}:{start:g}:{count}"
    else:
        rule = "has a COUNT that reads as a stop"
        former = f"{start:g}:{stop:g} --step {(stop - start) / (count - 1):.6g}"
    raise InputError(
        name,
        text,
        f"{rule}: railss reads START:STOP:COUNT ({ours}), MATLAB's START:STEP:STOP "
        f"gives {theirs}; write --range {former} for the first, {hint} for the second, "
        "or list the values with --values",
    )


def parse_range(text: str, *, name: str = "--range", step: str | None = None) -> tuple[float, ...]:
    """The values of ``--range START:STOP:COUNT`` or of ``--range START:STOP --step STEP``.

    Parameters
    ----------
    text : str
        The option's text.
    name : str
        The option, for errors.
    step : str, optional
        The text of ``--step``: then ``text`` is ``START:STOP`` and the values
        are ``START, START + STEP, ...`` up to STOP (STOP included when the
        steps reach it to 1e-9 of a step).

    Returns
    -------
    tuple of float
        ``numpy.linspace(START, STOP, COUNT)``, or the stepped values.

    Raises
    ------
    InputError
        Unless START and STOP are finite numbers and COUNT a whole number
        >= 1 (COUNT = 1 needs START = STOP); for a range that reads both ways
        (see the module); with ``step``, unless STEP > 0 and STOP >= START.
    """
    parts = str(text).split(":")
    if step is not None:
        return _stepped(text, parts, step, name)
    if len(parts) != 3:
        hint = "; with two numbers add --step STEP" if len(parts) == 2 else ""
        raise InputError(name, text, _RULE + hint)
    start, stop = _number(name, text, parts[0]), _number(name, text, parts[1])
    try:
        count = int(parts[2])
    except ValueError:
        raise InputError(name, text, _RULE + "; COUNT must be a whole number") from None
    if count < 1:
        raise InputError(name, text, _RULE + "; COUNT must be >= 1")
    if count == 1 and start != stop:
        raise InputError(name, text, "COUNT = 1 needs START = STOP")
    if not math.isfinite(stop - start):  # the step would overflow
        raise InputError(name, text, "STOP - START must be a finite number")
    _ambiguous(text, start, stop, count, name)
    return tuple(float(v) for v in np.linspace(start, stop, count))


def _stepped(text: str, parts: list[str], step: str, name: str) -> tuple[float, ...]:
    if len(parts) != 2:
        raise InputError(name, text, "with --step must be START:STOP")
    start, stop = _number(name, text, parts[0]), _number(name, text, parts[1])
    try:
        h = float(step)
    except ValueError:
        h = math.nan
    if not (math.isfinite(h) and h > 0):
        raise InputError("--step", step, "must be a finite number > 0")
    if stop < start:
        raise InputError(name, text, "with --step needs START <= STOP")
    if not math.isfinite(stop - start):
        raise InputError(name, text, "STOP - START must be a finite number")
    n = math.floor((stop - start) / h + 1e-9) + 1
    if n > MAX_RANGE_VALUES:
        raise InputError("--step", step, f"gives {n} values; at most {MAX_RANGE_VALUES} in a range")
    return tuple(float(v) for v in start + h * np.arange(n))
