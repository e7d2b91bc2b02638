"""Execution of chunked work: serially, on local forked workers, an executor or Dask.

One immutable options object, :class:`Engine`, says where work runs.  Its
:meth:`Engine.map` splits a sequence of items into chunks, applies one
function to each chunk (serially, on worker processes forked from this one
(:mod:`railss.forkpool`), through any :class:`concurrent.futures.Executor`,
or on a Dask cluster, the optional ``railss[dask]`` extra), shows a tqdm
progress bar on request, and returns the chunk results in the order of the
items, whatever order the workers finish in.

The functions shipped to workers must be importable module-level functions,
and their arguments picklable, when the workers are processes.
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, ThreadPoolExecutor, as_completed
from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .forkpool import fork_available, fork_pool, run_forked
from .progress import progress_bar

LOCAL = ("fork", "dask")
"""How :class:`Engine` runs local workers: forked from this process, or a local Dask cluster."""

__all__ = [
    "LOCAL",
    "Engine",
    "dask_executor",
    "max_workers",
    "require_dask",
]

MIN_CHUNK = 16
"""Fewest items per chunk when the chunk size is chosen automatically."""

MAX_CHUNK = 8192
"""Most items per chunk when the chunk size is chosen automatically."""

SERIAL_CHUNK = 1024
"""Items per chunk of a serial run (the progress bar moves once per chunk)."""

TASKS_PER_WORKER = 4
"""Chunks per worker when the chunk size is chosen automatically in parallel."""

MIN_TASK_SECONDS = 0.5
"""Least estimated work per parallel task, s, given the cost per item (:meth:`Engine.size`)."""


def max_workers() -> int:
    """The most local workers an :class:`Engine` starts: four per CPU core.

    Returns
    -------
    int
    """
    return 4 * (os.cpu_count() or 1)


def require_dask(name: str, value: object) -> None:
    """Raise :class:`InputError` naming ``name`` when Dask distributed is not installed.

    Parameters
    ----------
    name : str
        The option that needs Dask (``workers``, ``--scheduler``, ...).
    value : object
        Its value, for the message.

    Raises
    ------
    InputError
        When ``distributed`` cannot be imported.
    """
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise InputError(
            name, value, "needs Dask distributed: install the extra, pip install 'railss[dask]'"
        ) from None


def _check_whole(name: str, value: object) -> None:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise InputError(name, value, "must be a whole number >= 1")


@dataclass(frozen=True)
class Engine:
    """Where and how chunks of work run; immutable, validated on construction.

    At most one of ``executor``, ``workers`` and ``scheduler`` is given; with
    none of them the work runs serially in this process.

    Parameters
    ----------
    workers : int, optional
        Run each :meth:`map` on this many local single-threaded workers:
        processes forked from this one (``local="fork"``, the default where
        the platform can fork; a run of one chunk stays in this process), or
        a local Dask cluster (``local="dask"``, ``distributed.LocalCluster``).
    scheduler : str, optional
        Connect to the Dask scheduler at this address (its workers need
        railss installed).
    processes : bool
        Local workers as processes (default) or threads.
    executor : concurrent.futures.Executor, optional
        Run the chunks on this executor (for instance a ``ProcessPoolExecutor``
        or a Dask ``client.get_executor()``); it is not shut down.
    chunk_size : int, optional
        Items per chunk.  By default a quarter of each worker's share of the
        items in parallel (within 16-8192), 1024 serially.
    progress : bool
        Show a tqdm progress bar on stderr (:func:`railss.progress.progress_bar`).
    local : {'fork', 'dask'}
        How ``workers`` run (see above); ``fork`` where the platform cannot
        fork means ``dask``.

    Raises
    ------
    InputError
        For a bad value, two of ``executor``, ``workers`` and ``scheduler``,
        or a Dask cluster (``scheduler``, ``workers`` with ``local="dask"``)
        without Dask installed.
    """

    workers: int | None = None
    scheduler: str | None = None
    processes: bool = True
    executor: Executor | None = None
    chunk_size: int | None = None
    progress: bool = False
    local: str = "fork"

    def __post_init__(self) -> None:
        given = [
            (n, v)
            for n, v in (
                ("executor", self.executor),
                ("workers", self.workers),
                ("scheduler", self.scheduler),
            )
            if v is not None
        ]
        if len(given) > 1:
            raise InputError(given[1][0], given[1][1], f"cannot be combined with {given[0][0]}")
        if self.executor is not None and not isinstance(self.executor, Executor):
            raise InputError("executor", self.executor, "must be a concurrent.futures.Executor")
        if self.workers is not None:
            _check_whole("workers", self.workers)
            limit = max_workers()
            if self.workers > limit:
                raise InputError(
                    "workers", self.workers, f"must be at most {limit} (4 per CPU core here)"
                )
            if not (self._forks or self._threads):  # a local Dask cluster
                require_dask("workers", self.workers)
        if self.scheduler is not None:
            if not isinstance(self.scheduler, str) or not self.scheduler.strip():
                raise InputError(
                    "scheduler", self.scheduler, "must be an address such as tcp://host:8786"
                )
            require_dask("scheduler", self.scheduler)
        if self.chunk_size is not None:
            _check_whole("chunk_size", self.chunk_size)
        for name in ("processes", "progress"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(name, getattr(self, name), "must be True or False")
        if self.local not in LOCAL:
            raise InputError("local", self.local, f"must be one of {', '.join(LOCAL)}")

    @property
    def _forks(self) -> bool:
        """Whether ``workers`` are processes forked from this one."""
        forks = self.local == "fork" and self.processes and fork_available()
        return self.workers is not None and forks

    @property
    def _threads(self) -> bool:
        """Whether ``workers`` are threads of this process (a thread pool, no Dask)."""
        return self.workers is not None and self.local == "fork" and not self.processes

    @property
    def parallel(self) -> bool:
        """Whether the work leaves this process's main thread (an executor or Dask)."""
        return self.executor is not None or self.workers is not None or self.scheduler is not None

    def size(self, n_items: int, align: int = 1, cost: float | None = None) -> int:
        """Items per chunk for a run of ``n_items``.

        Parameters
        ----------
        n_items : int
            How many items the run has.
        align : int
            Round the size up to a multiple of this.
        cost : float, optional
            Estimated seconds of work per item.  In parallel, a chunk then
            carries at least :data:`MIN_TASK_SECONDS` of work (so that the
            cost of shipping a task stays small beside it), but no more than
            an even share of the items per worker.

        Returns
        -------
        int
            :attr:`chunk_size` if given; else :data:`TASKS_PER_WORKER` chunks
            per worker in parallel (few tasks, each with much work, and a
            live progress bar), :data:`SERIAL_CHUNK` serially; rounded up to
            a multiple of ``align``.
        """
        if self.chunk_size is not None:
            size = int(self.chunk_size)
        elif not self.parallel:
            size = SERIAL_CHUNK
        else:
            workers = self.workers or os.cpu_count() or 2
            target = math.ceil(n_items / (TASKS_PER_WORKER * workers))
            if cost is not None and cost > 0:
                share = -(-math.ceil(n_items / workers) // align) * align
                target = min(max(target, math.ceil(MIN_TASK_SECONDS / cost)), share)
            size = max(MIN_CHUNK, min(MAX_CHUNK, target))
        return -(-size // align) * align

    def chunks(self, items: Sequence, align: int = 1, cost: float | None = None) -> list[Sequence]:
        """The items cut into consecutive chunks of :meth:`size`.

        Parameters
        ----------
        items : sequence
            The work items, in order.
        align : int
            Chunk sizes are multiples of this (see :meth:`size`).
        cost : float, optional
            Estimated seconds of work per item (see :meth:`size`).

        Returns
        -------
        list of sequence
            Slices of ``items``; joined, they give ``items`` back.
        """
        size = self.size(len(items), align, cost)
        return [items[i : i + size] for i in range(0, len(items), size)]

    def map(
        self,
        func: Callable[..., object],
        items: Sequence,
        *,
        args: tuple = (),
        desc: str = "work",
        unit: str = "case",
        align: int = 1,
        cost: float | None = None,
    ) -> list:
        """``[func(*args, chunk) for chunk in self.chunks(items)]``, in order.

        Parameters
        ----------
        func : callable
            Called once per chunk as ``func(*args, chunk)``; a module-level
            function when the workers are processes.
        items : sequence
            The work items; :meth:`chunks` cuts them.
        args : tuple
            Leading arguments of every call (shipped with each chunk).
        desc, unit : str
            Label and unit of the progress bar.
        align : int
            Chunk sizes are multiples of this (see :meth:`size`).
        cost : float, optional
            Estimated seconds of work per item (see :meth:`size`).

        Returns
        -------
        list
            One result per chunk, in the order of the chunks, whatever engine
            ran them.  An exception raised by ``func`` is raised here.
        """
        chunks = self.chunks(items, align, cost)
        if self._forks and len(chunks) > 1:  # the pool forked before a bar's thread starts
            with fork_pool(min(self.workers, len(chunks))) as pool:
                bar = progress_bar(len(items), enabled=self.progress, desc=desc, unit=unit)
                with bar:
                    return run_forked(pool, func, args, chunks, bar.update)
        bar = progress_bar(len(items), enabled=self.progress, desc=desc, unit=unit)
        with self._executor() as executor, bar:
            if executor is None:
                out = []
                for chunk in chunks:
                    out.append(func(*args, chunk))
                    bar.update(len(chunk))
                return out
            futures = [executor.submit(func, *args, chunk) for chunk in chunks]
            size_of = {id(f): len(c) for f, c in zip(futures, chunks, strict=True)}
            for f in as_completed(futures):
                bar.update(size_of[id(f)])
            return [f.result() for f in futures]

    @contextlib.contextmanager
    def _executor(self) -> Iterator[Executor | None]:
        if self._forks or (self.workers is None and self.scheduler is None):
            yield self.executor
        elif self._threads:
            with ThreadPoolExecutor(int(self.workers)) as ex:
                yield ex
        else:
            with dask_executor(self.workers, self.scheduler, processes=self.processes) as ex:
                yield ex


@contextlib.contextmanager
def dask_executor(
    workers: int | None = None, scheduler: str | None = None, *, processes: bool = True
) -> Iterator[Executor]:
    """A :class:`concurrent.futures.Executor` on a Dask cluster, closed on exit.

    Parameters
    ----------
    workers : int, optional
        Start a local cluster (``distributed.LocalCluster``) with this many
        single-threaded workers.
    scheduler : str, optional
        Connect to an existing cluster at this address instead (its workers
        need railss installed).
    processes : bool
        Local workers as processes (default) or threads.

    Yields
    ------
    concurrent.futures.Executor
        The Dask client's executor.

    Raises
    ------
    InputError
        Without Dask installed, for bad values, or when the scheduler cannot
        be reached.
    """
    if workers is None and scheduler is None:
        raise InputError("workers", workers, "give workers or scheduler")
    Engine(workers=workers, scheduler=scheduler, processes=processes)  # validates
    from distributed import Client, LocalCluster

    with contextlib.ExitStack() as stack:
        if scheduler is not None:
            try:
                client = stack.enter_context(Client(scheduler, timeout=10))
            except (OSError, TimeoutError, ValueError) as exc:  # ValueError: a bad address
                raise InputError("scheduler", scheduler, f"cannot connect: {exc}") from None
        else:
            import dask

            # Dask sets MALLOC_TRIM_THRESHOLD_ in its worker processes; a glibc tuning
            # variable turns off the adaptive mmap threshold, so that every large
            # temporary array of the numeric core is mapped afresh and page-faulted in
            # (the sweep's tasks ran about twice as slowly): leave glibc's defaults
            with dask.config.set({_TRIM: None}):
                cluster = stack.enter_context(
                    LocalCluster(
                        n_workers=int(workers),
                        threads_per_worker=1,
                        processes=processes,
                        dashboard_address=None,
                        silence_logs=logging.CRITICAL,  # shutdown chatter of workers
                    )
                )
            client = stack.enter_context(Client(cluster))
        yield client.get_executor()


_TRIM = "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_"
