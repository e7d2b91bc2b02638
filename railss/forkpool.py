"""Local worker processes forked from this one: parallel chunks without a cluster to start.

A local Dask cluster starts fresh interpreters that import railss again, and
costs 0.6-0.7 s to start and close; a sweep of a few thousand cases takes
about as long.  :func:`fork_pool` instead forks the worker processes from
this process (the ``fork`` start method of :mod:`multiprocessing`): they
start in milliseconds with every module already imported and every cache
already filled (the unit matrices of a geometry, the prepared vehicles), so
that two workers pay off from a few thousand cases on (docs/studies.rst).

The workers ignore SIGINT and SIGHUP (Ctrl-C and a closed terminal reach
every process of the terminal's group; the parent alone turns them into
:class:`KeyboardInterrupt`) and die on SIGTERM; when the parent leaves the
``with`` block by an exception (an interrupt, an error in a chunk) it
terminates them, and on a normal exit it waits for them, so no worker
process outlives the block.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import pickle
import signal
import warnings
from collections.abc import Callable, Iterator, Sequence

__all__ = ["fork_available", "fork_pool", "run_forked"]


def fork_available() -> bool:
    """Whether this platform can fork worker processes (POSIX, not Windows).

    Returns
    -------
    bool
    """
    return "fork" in multiprocessing.get_all_start_methods()


def _worker_signals() -> None:
    """In a worker: SIGINT and SIGHUP are the parent's to handle; SIGTERM ends it at once."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "SIGHUP"):  # POSIX, as fork itself
        signal.signal(signal.SIGHUP, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _call(func: Callable[..., object], args: tuple, chunk: Sequence) -> object:
    """``func(*args, chunk)`` in a worker; an error that cannot travel back is described instead.

    (An exception the parent could not unpickle would stop the pool's result
    thread, and the parent would wait for ever.)
    """
    try:
        return func(*args, chunk)
    except Exception as exc:
        try:
            pickle.loads(pickle.dumps(exc))
        except Exception:
            raise RuntimeError(f"{type(exc).__name__}: {exc}") from None
        raise


@contextlib.contextmanager
def fork_pool(workers: int) -> Iterator[multiprocessing.pool.Pool]:
    """A pool of ``workers`` processes forked from this one, ended on exit.

    Parameters
    ----------
    workers : int
        Number of worker processes, >= 1.

    Yields
    ------
    multiprocessing.pool.Pool
        The pool; on a normal exit its workers finish and are joined, on an
        exception (:class:`KeyboardInterrupt` included) they are terminated.
    """
    with warnings.catch_warnings():  # BLAS threads: OpenBLAS and MKL handle a fork themselves
        warnings.filterwarnings("ignore", ".*fork", DeprecationWarning)
        pool = multiprocessing.get_context("fork").Pool(int(workers), initializer=_worker_signals)
    try:
        yield pool
    except BaseException:
        pool.terminate()
        pool.join()
        raise
    pool.close()
    pool.join()


def run_forked(
    pool: multiprocessing.pool.Pool,
    func: Callable[..., object],
    args: tuple,
    chunks: Sequence[Sequence],
    done: Callable[[int], None] = lambda n: None,
) -> list:
    """``[func(*args, chunk) for chunk in chunks]`` on the pool, in the order of the chunks.

    Parameters
    ----------
    pool : multiprocessing.pool.Pool
        From :func:`fork_pool`.
    func : callable
        A module-level function (it is sent to the workers by name).
    args : tuple
        Leading arguments of every call (picklable).
    chunks : sequence of sequence
        The work, one task per chunk.
    done : callable, optional
        Called with the length of each chunk as its result comes back (in
        order), for a progress bar.

    Returns
    -------
    list
        One result per chunk; an exception raised by ``func`` is raised here.
    """
    pending = [pool.apply_async(_call, (func, args, chunk)) for chunk in chunks]
    out = []
    for task, chunk in zip(pending, chunks, strict=True):
        out.append(task.get())
        done(len(chunk))
    return out
