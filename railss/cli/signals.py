"""SIGTERM, SIGHUP and SIGINT end a ``railss`` run through the same clean-up as Ctrl-C.

Python turns SIGINT into :class:`KeyboardInterrupt`, which unwinds the stack
so that every ``with`` block of :mod:`railss.io.output` removes its temporary
file or directory; SIGTERM, or SIGHUP when the terminal of a run closes, would
kill the process on the spot and leave them.  :func:`install` makes SIGTERM
raise :class:`Terminated` and SIGHUP :class:`HungUp`, both
:class:`KeyboardInterrupt`, so all three take the same path and the command
line ends with one stderr line and status ``128 + signal`` (130, 143 or 129).  A second
signal during the clean-up is ignored so that the clean-up runs whole, and
once the command has its exit status, :func:`settle` ignores any later
signal: the interpreter's shutdown would otherwise restore the default
action, and a signal landing there would kill a run that has already
finished and written its output.

A signal that arrives while a module is being imported (matplotlib and scipy
are imported on first use) is delivered again 10 ms later: an exception
raised inside an extension module's initialisation would come out as an
:class:`ImportError` ("initialization failed"), an internal error.  An
extension may also turn the :class:`KeyboardInterrupt` raised in its call
into an exception of its own (matplotlib's compiled transforms report
"incompatible function arguments", a :class:`TypeError`, when the signal
lands while they convert their arguments); :func:`raised` then still gives
the interruption, so that the run ends as interrupted, not as an internal error.
"""

from __future__ import annotations

import os
import signal
import threading

__all__ = ["HungUp", "Terminated", "exit_status", "install", "raised", "settle"]


class Terminated(KeyboardInterrupt):
    """Raised in the main thread when the process receives SIGTERM."""

    signum = signal.SIGTERM


class HungUp(KeyboardInterrupt):
    """Raised in the main thread when the process receives SIGHUP (its terminal closed)."""

    signum = getattr(signal, "SIGHUP", 1)


_SIGNALS = tuple(
    getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, name)
)
"""The signals that end a run through the clean-up (those the platform has)."""

_RAISED: list[KeyboardInterrupt] = []  # the interruption once the handler has raised it


def _ignore(signum: int, frame) -> None:
    """A later signal, during the clean-up: nothing to do (SIG_IGN would race with it)."""


def _importing(frame) -> bool:
    """Whether the interrupted frame runs inside the import system."""
    while frame is not None:
        if frame.f_code.co_filename.startswith("<frozen importlib"):
            return True
        frame = frame.f_back
    return False


def _handler(signum: int, frame) -> None:
    if _importing(frame):
        timer = threading.Timer(0.01, os.kill, (os.getpid(), signum))
        timer.daemon = True
        timer.start()
        return
    # the first signal unwinds the stack; later ones must not interrupt its clean-up
    for sig in _SIGNALS:
        signal.signal(sig, _ignore)
    if signum == signal.SIGTERM:
        exc: KeyboardInterrupt = Terminated("terminated")
    elif signum == HungUp.signum:
        exc = HungUp("hung up")
    else:
        exc = KeyboardInterrupt()
    _RAISED.append(exc)
    raise exc


def raised() -> KeyboardInterrupt | None:
    """The interruption the handler raised in this run, if it raised one.

    Returns
    -------
    KeyboardInterrupt or None
        The :class:`KeyboardInterrupt` (or :class:`Terminated`) of the first
        signal, whatever exception it became on its way up the stack.
    """
    return _RAISED[0] if _RAISED else None


def install() -> bool:
    """Route SIGINT, SIGTERM and SIGHUP through :class:`KeyboardInterrupt` (main thread only).

    A signal the parent process ignores (``nohup``, ``&`` in a non-interactive
    shell) stays ignored.

    Returns
    -------
    bool
        Whether the handlers were installed.
    """
    if threading.current_thread() is not threading.main_thread():
        return False
    _RAISED.clear()
    for sig in _SIGNALS:
        if signal.getsignal(sig) is not signal.SIG_IGN:
            signal.signal(sig, _handler)
    return True


def settle() -> None:
    """Ignore SIGINT, SIGTERM and SIGHUP from now on: the run has ended and its status stands.

    Called by the entry point once the command has returned (or failed): a
    signal that arrives during the interpreter's shutdown then leaves the
    exit status as it is instead of killing the process.
    """
    if threading.current_thread() is not threading.main_thread():
        return
    for sig in _SIGNALS:
        signal.signal(sig, signal.SIG_IGN)


def exit_status(exc: KeyboardInterrupt) -> int:
    """The exit status of an interrupted run: 143 after SIGTERM, 129 after SIGHUP, 130 after SIGINT.

    Parameters
    ----------
    exc : KeyboardInterrupt
        The interruption caught by the entry point.

    Returns
    -------
    int
        ``128 + signal number``.
    """
    return 128 + int(getattr(exc, "signum", signal.SIGINT))
