"""Real scalars at the boundary: any real number type to a float, finite or refused.

Every number a user gives railss (a vehicle parameter, a modal frequency, a
sample of a mode shape) passes through :func:`as_real`, so that ``np.float32``,
:class:`~fractions.Fraction` and :class:`~decimal.Decimal` are accepted and a
bool, a string or a complex number is not.
"""

from __future__ import annotations

import math
import numbers
from decimal import Decimal

import numpy as np

from .errors import InputError, ParameterError

__all__ = ["as_real", "finite_bounds", "finite_real"]


def as_real(value: object) -> float:
    """The float of a real scalar, whatever its type.

    Parameters
    ----------
    value : real scalar
        An ``int``, ``float``, :class:`~fractions.Fraction`,
        :class:`~decimal.Decimal`, numpy real scalar (``np.float32``,
        ``np.int64``, ...) or 0-d real array.

    Returns
    -------
    float
        The value; ``inf`` or ``-inf`` when it is too large for a float, ``nan``
        for a not-a-number (the caller decides whether these are allowed).

    Raises
    ------
    TypeError
        For a bool, a string, a complex number, an array with dimensions, or
        anything else that is not a real scalar.
    """
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real | Decimal):
        # an array is named by its shape: its repr costs 1-2 ms for a few hundred speeds
        shown = f"an array of shape {value.shape}" if isinstance(value, np.ndarray) else repr(value)
        raise TypeError(f"{shown} is not a real number")
    try:
        return float(value)
    except OverflowError:
        return math.inf if value > 0 else -math.inf
    except ValueError:  # a signalling Decimal NaN
        return math.nan


def finite_real(
    name: str, value: object, *, error: type[InputError] = ParameterError, shown: object = None
) -> float:
    """A finite float from any real scalar (see :func:`as_real`), else an input error.

    Parameters
    ----------
    name : str
        The parameter (or option) the value belongs to; the error names it.
    value : object
        The value as given.
    error : type of InputError
        The error class raised (:class:`~railss.errors.ParameterError` for a
        vehicle parameter).
    shown : object, optional
        What the error shows as the value (``value`` itself by default).

    Returns
    -------
    float
        The value.

    Raises
    ------
    InputError
        ``value`` is not a real number, or is not finite.
    """
    shown = value if shown is None else shown
    try:
        out = as_real(value)
    except TypeError:
        raise error(name, shown, "must be a real number") from None
    if not math.isfinite(out):
        raise error(name, shown, "must be finite")
    return out


def finite_bounds(name: str, given: object) -> tuple[float, float]:
    """``(lo, hi)`` of a parameter's range: two finite real numbers with ``lo < hi``.

    Parameters
    ----------
    name : str
        The parameter the bounds belong to; the error names it.
    given : object
        The bounds as given, a pair of real scalars (see :func:`as_real`).

    Returns
    -------
    tuple of float

    Raises
    ------
    InputError
        ``bounds must be two numbers (lo, hi)`` or ``bounds must be finite with lo < hi``.
    """
    try:
        lo, hi = (as_real(x) for x in given)
    except (TypeError, ValueError):
        raise InputError(name, given, "bounds must be two numbers (lo, hi)") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(name, given, "bounds must be finite with lo < hi")
    return lo, hi
