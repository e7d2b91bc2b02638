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


_HELD = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGALRM)
"""The signals :func:`signals_held` holds."""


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
    place that only notes each signal, and on leaving restores the handlers
    and sends the noted signals again, to this thread, so that they take
    effect then.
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
        for sig, handler in handlers.items():
            signal.signal(sig, handler)
        signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)
        for sig in dict.fromkeys(pending):  # each once, in the order they came
            signal.pthread_kill(threading.get_ident(), sig)
