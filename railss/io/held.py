"""Signals held while an output is renamed into place, so that the rename runs whole.

:mod:`railss.io.output` writes every output next to its target and renames
it into place; a directory is swapped in two renames and a clean-up.  An
interruption (Ctrl-C, ``kill``, a closed terminal, a caller's ``signal.alarm``
time limit) that lands between them would leave a hidden temporary behind,
so :func:`signals_held` defers it to the end of those few steps.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator

__all__ = ["signals_held"]


_NAMES = ("SIGINT", "SIGTERM", "SIGHUP", "SIGALRM")
_HELD = tuple(getattr(signal, name) for name in _NAMES if hasattr(signal, name))
"""The signals :func:`signals_held` holds (those the platform has)."""

_RETRIES = 3
"""Attempts to put a handler back: :func:`signal.signal` first runs the handlers of signals
that came meanwhile, and one of them may raise."""


def _hold(pending: list[int]):
    """A Python-level handler that only notes the signal, for :func:`signals_held`."""

    def hold(signum, frame) -> None:
        pending.append(signum)

    return hold


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """Hold SIGINT, SIGTERM, SIGHUP and SIGALRM until the block ends: a rename runs whole.

    SIGALRM too: a caller's time limit (``signal.alarm`` and a handler that
    raises) must not land between moving an old directory aside and removing it.
    Blocking the signals in this thread is not enough: a signal sent to the
    process (``kill``) reaches any thread that does not block it (a BLAS or
    progress-bar thread), and Python then runs its handler in the main thread
    at once.  In the main thread the block therefore also puts a handler in
    place that only notes each signal.  On leaving it puts the handlers back,
    sends the noted signals again to this thread while they are still blocked,
    and then restores the mask, which delivers every pending signal, each to its
    own handler, in turn.  The mask is restored whatever happens on the way (a
    handler that raises while another is put back), and that exception comes
    out once it is.
    """
    try:
        old_mask = signal.pthread_sigmask(signal.SIG_BLOCK, _HELD)
    except (AttributeError, OSError, ValueError):  # pragma: no cover - not POSIX
        yield
        return
    pending: list[int] = []
    handlers = {}
    main = threading.current_thread() is threading.main_thread()
    try:
        if main:
            hold = _hold(pending)
            for sig in _HELD:
                if signal.getsignal(sig) not in (signal.SIG_IGN, None):
                    handlers[sig] = signal.signal(sig, hold)
        yield
    finally:
        error = _restore(handlers, pending, old_mask)
        if error is not None:
            raise error


def _restore(handlers: dict, pending: list[int], old_mask) -> BaseException | None:
    """Put the handlers back, send the noted signals again, restore the mask (always).

    Returns
    -------
    BaseException or None
        The first exception a handler raised on the way, for the caller to raise.
    """
    error = None
    try:
        for sig, handler in handlers.items():
            for _ in range(_RETRIES):
                try:
                    signal.signal(sig, handler)
                    break
                except BaseException as exc:  # a handler of a signal that came meanwhile
                    error = error or exc
        for sig in dict.fromkeys(pending):  # each once: pending in this thread until unmasked
            signal.pthread_kill(threading.get_ident(), sig)
    except BaseException as exc:  # pragma: no cover - a handler raising while they are sent
        error = error or exc
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)  # delivers them, handlers in turn
    return error
