"""When a long run shows a progress bar, and the bar itself.

The rule, in one place for every long run (sweeps, time-domain runs,
reports, optimisations, designs): a tqdm bar on stderr when stderr is a
terminal, none when it is a pipe or a file (a log, a notebook, a test).
``progress=True`` or ``False`` overrides the rule; ``None`` applies it.
A disabled bar is a null object and tqdm is not imported.
"""

from __future__ import annotations

import contextlib
import os
import sys

from .errors import InputError

__all__ = ["progress_bar", "progress_enabled", "stderr_is_terminal"]


def stderr_is_terminal() -> bool:
    """Whether stderr is a terminal (the bar is shown), not a pipe or a file.

    Returns
    -------
    bool
    """
    stream = sys.stderr
    try:
        return bool(stream is not None and stream.isatty())
    except (AttributeError, ValueError, OSError):  # closed or replaced by an object
        return False


def progress_enabled(progress: bool | None = None) -> bool:
    """Resolve a ``progress`` argument: ``None`` means "when stderr is a terminal".

    Parameters
    ----------
    progress : bool or None
        ``True``/``False`` forces the bar on or off; ``None`` applies the rule
        of :func:`stderr_is_terminal`.

    Returns
    -------
    bool

    Raises
    ------
    InputError
        For anything but ``True``, ``False`` or ``None``.
    """
    if progress is None:
        return stderr_is_terminal()
    if not isinstance(progress, bool):
        raise InputError("progress", progress, "must be True, False or None (on a terminal)")
    return progress


class NoBar(contextlib.nullcontext):
    """What a disabled progress bar does: nothing (and tqdm is not imported)."""

    def __enter__(self) -> NoBar:
        return self

    def update(self, n: int = 1) -> None:
        """Count nothing."""

    def set_postfix_str(self, s: str = "", refresh: bool = True) -> None:
        """Show nothing."""


def progress_bar(
    total: int,
    *,
    enabled: bool | None = None,
    desc: str = "work",
    unit: str = "case",
    delay: float = 0.0,
):
    """A tqdm bar on stderr, or a :class:`NoBar` when the bar is off.

    Parameters
    ----------
    total : int
        Units of work in the run.
    enabled : bool or None
        As for :func:`progress_enabled` (``None``: when stderr is a terminal).
    desc, unit : str
        The bar's label and unit.
    delay : float
        Seconds before the bar first appears (0: at once).

    Returns
    -------
    tqdm.tqdm or NoBar
        A context manager with ``update(n)``; the bar is removed when it closes.
    """
    if not progress_enabled(enabled):
        return NoBar()
    from tqdm import tqdm

    sized = all(_terminal_size())
    return tqdm(
        total=total, file=sys.stderr, delay=delay, unit=unit, desc=desc, leave=False,
        ncols=None if sized else FALLBACK_SIZE[0], nrows=None if sized else FALLBACK_SIZE[1],
    )  # fmt: skip


FALLBACK_SIZE = (80, 24)
"""Columns and lines assumed on a terminal that reports no size (a bare pseudo-terminal, a
serial console): tqdm would take them as -1 and draw nothing."""


def _terminal_size() -> tuple[int, int]:
    """The columns and lines stderr's terminal reports (zeros when it reports none)."""
    try:
        size = os.get_terminal_size(sys.stderr.fileno())
    except (AttributeError, ValueError, OSError):
        return 0, 0
    return size.columns, size.lines
