"""The execution engine (railss.engine): serial, executor and Dask runs agree, in order."""

from __future__ import annotations

import dataclasses
import io
import json
import os
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

import railss.engine as engine_module
from railss.engine import Engine, dask_executor
from railss.errors import InputError
from railss.ride.comfort_index import comfort
from railss.studies.sweep import sweep


def _squares(offset, chunk):
    # a module-level function (Dask process workers pickle it by name)
    return [offset + v * v for v in chunk]


def _late_first(chunk):
    # the first chunk finishes last, so completion order differs from chunk order
    if chunk[0] == 0:
        time.sleep(0.2)
    return [(v, threading.get_ident()) for v in chunk]


def _fails_on_three(chunk):
    if 3 in chunk:
        raise InputError("item", 3, "is refused")
    return list(chunk)


ITEMS = list(range(10))
# expected: the same arithmetic written out, not the engine's own output
EXPECTED = [[100 + v * v for v in ITEMS[i : i + 3]] for i in range(0, 10, 3)]


def test_default_engine_is_serial_without_progress_bar():
    engine = Engine()
    assert not engine.parallel
    assert engine.progress is False
    assert engine.map(_squares, ITEMS, args=(100,)) == [[100 + v * v for v in ITEMS]]


def test_chunks_join_to_the_items_in_order():
    engine = Engine(chunk_size=3)
    assert engine.chunks(ITEMS) == [[0, 1, 2], [3, 4, 5], [6, 7, 8], [9]]
    assert engine.map(_squares, ITEMS, args=(100,)) == EXPECTED
    assert Engine(chunk_size=3).map(_squares, [], args=(0,)) == []


def test_automatic_chunk_size():
    # serial: 1024 items per chunk; parallel: 4 chunks per worker, within 16-8192
    assert Engine().size(10_000) == 1024
    assert Engine(chunk_size=100).size(10_000) == 100
    with ThreadPoolExecutor(max_workers=1) as ex:
        parallel = Engine(executor=ex)
        assert parallel.parallel
        assert parallel.size(1) == 16
        assert parallel.size(10**9) == 8192
        cpus = engine_module.os.cpu_count() or 2
        assert parallel.size(10_000) == max(16, -(-10_000 // (4 * cpus)))


def test_chunks_carry_enough_work_when_the_cost_is_known():
    # 2 workers, 10 000 items of 0.3 ms: 4 chunks per worker would be 1250 items (0.375 s);
    # MIN_TASK_SECONDS = 0.5 s asks for 1667, rounded up to 256s: 1792
    parallel = Engine(workers=2) if _has_dask() else None
    if parallel is None:
        pytest.skip("needs dask")
    assert parallel.size(10_000, align=256) == 1280
    assert parallel.size(10_000, align=256, cost=3e-4) == 1792
    # cheap items: never more than an even share per worker, so that both workers have work
    assert parallel.size(10_000, align=256, cost=1e-6) == 5120
    # costly items: the chunks of 4 per worker already carry enough
    assert parallel.size(10_000, align=256, cost=1.0) == 1280
    # serially, or with a chunk size given, the cost changes nothing
    assert Engine().size(10_000, cost=3e-4) == 1024
    assert Engine(workers=2, chunk_size=100).size(10_000, cost=3e-4) == 100


def _has_dask():
    try:
        import distributed  # noqa: F401
    except ImportError:
        return False
    return True


def test_chunks_aligned_to_a_multiple():
    # align=4: every chunk but the last has a multiple of 4 items
    assert Engine(chunk_size=3).size(100, align=4) == 4
    assert Engine(chunk_size=8).size(100, align=4) == 8
    assert Engine().size(100, align=1000) == 2000  # 1024 rounded up
    assert Engine(chunk_size=3).chunks(ITEMS, align=4) == [ITEMS[0:4], ITEMS[4:8], ITEMS[8:]]


def test_executor_keeps_chunk_order_whatever_finishes_first():
    with ThreadPoolExecutor(max_workers=2) as ex:
        out = Engine(executor=ex, chunk_size=2).map(_late_first, [0, 1, 2, 3])
    assert [v for chunk in out for v, _ in chunk] == [0, 1, 2, 3]
    assert out[0][0][1] != threading.get_ident()  # ran on a pool thread


def test_errors_in_a_chunk_are_raised():
    for engine in (Engine(chunk_size=2), Engine(executor=ThreadPoolExecutor(1), chunk_size=2)):
        with pytest.raises(InputError, match="item = 3"):
            engine.map(_fails_on_three, ITEMS)
        if engine.executor is not None:
            engine.executor.shutdown()


def test_dask_local_cluster_agrees_with_serial():
    pytest.importorskip("distributed")
    engine = Engine(workers=2, processes=False, chunk_size=3, local="dask")
    assert engine.parallel
    assert engine.map(_squares, ITEMS, args=(100,)) == EXPECTED


def _trim_threshold():
    return os.environ.get("MALLOC_TRIM_THRESHOLD_")


@pytest.mark.skipif("MALLOC_TRIM_THRESHOLD_" in os.environ, reason="set by the caller")
def test_local_workers_keep_the_default_memory_allocator():
    # Dask's MALLOC_TRIM_THRESHOLD_ makes glibc map every large temporary afresh, which
    # halved the speed of the sweep's stacked arrays in its workers; railss leaves it unset
    distributed = pytest.importorskip("distributed")
    with dask_executor(workers=1):
        found = distributed.default_client().run(_trim_threshold)
    assert list(found.values()) == [None]


def test_serial_thread_and_dask_sweeps_and_comforts_are_identical():
    pytest.importorskip("distributed")
    axes = {"EI": [2e9, 6e9]}
    speeds = [120.0, 250.0]
    serial = sweep(axes, speeds_kmh=speeds, n_profile=0)
    ref = comfort(speeds_kmh=speeds, models="both")
    with ThreadPoolExecutor(max_workers=2) as ex:
        threads = Engine(executor=ex, chunk_size=1)
        assert sweep(axes, speeds_kmh=speeds, n_profile=0, engine=threads).rows == serial.rows
        assert comfort(speeds_kmh=speeds, models="both", engine=threads).rows == ref.rows
    with dask_executor(workers=2, processes=False) as ex:
        on_dask = Engine(executor=ex, chunk_size=1)
        assert sweep(axes, speeds_kmh=speeds, n_profile=0, engine=on_dask).rows == serial.rows
        assert comfort(speeds_kmh=speeds, models="both", engine=on_dask).rows == ref.rows


def test_engine_is_immutable():
    engine = Engine(chunk_size=4)
    with pytest.raises(dataclasses.FrozenInstanceError):
        engine.chunk_size = 8
    assert dataclasses.replace(engine, progress=True).progress is True
    assert engine.progress is False


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"workers": 0}, "workers = 0"),
        ({"workers": 1.5}, "workers"),
        ({"workers": True}, "workers"),
        ({"scheduler": " "}, "scheduler"),
        ({"scheduler": 8786}, "scheduler"),
        ({"chunk_size": 0}, "chunk_size"),
        ({"chunk_size": 2.0}, "chunk_size"),
        ({"executor": "threads"}, "executor"),
        ({"progress": "yes"}, "progress"),
        ({"processes": 1}, "processes"),
        ({"workers": 2, "scheduler": "tcp://localhost:1"}, "cannot be combined with workers"),
        (
            {"executor": ThreadPoolExecutor(1), "workers": 2},
            "workers = 2: cannot be combined with executor",
        ),
    ],
)
def test_engine_options_are_validated(kwargs, needle):
    with pytest.raises(InputError, match=needle):
        Engine(**kwargs)
    if "executor" in kwargs and not isinstance(kwargs["executor"], str):
        kwargs["executor"].shutdown()


def test_without_dask_workers_and_scheduler_name_themselves(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    with pytest.raises(InputError, match=r"workers = 2: needs Dask.*railss\[dask\]"):
        Engine(workers=2, local="dask")
    with pytest.raises(InputError, match="scheduler"):
        Engine(scheduler="tcp://localhost:8786")
    assert Engine().map(_squares, [1, 2], args=(0,)) == [[1, 4]]  # serial needs no Dask
    # local workers forked from this process (or threads) need no Dask either
    assert Engine(workers=2, chunk_size=3).map(_squares, ITEMS, args=(100,)) == EXPECTED
    assert Engine(workers=2, processes=False, chunk_size=3).map(_squares, ITEMS, args=(100,)) == (
        EXPECTED
    )


def _pid_and_squares(chunk):
    return os.getpid(), [v * v for v in chunk]


@pytest.mark.skipif(not engine_module.fork_available(), reason="needs fork")
def test_forked_workers_run_the_chunks_and_leave_nothing_behind():
    import multiprocessing

    out = Engine(workers=2, chunk_size=2).map(_pid_and_squares, ITEMS)
    assert [v for _, chunk in out for v in chunk] == [v * v for v in ITEMS]
    pids = {pid for pid, _ in out}
    assert os.getpid() not in pids  # ran in other processes
    assert 1 <= len(pids) <= 2  # at most the two workers
    # one chunk: run here, nothing forked
    assert Engine(workers=2).map(_pid_and_squares, [1, 2]) == [(os.getpid(), [1, 4])]
    with pytest.raises(InputError, match="item = 3: is refused"):
        Engine(workers=2, chunk_size=2).map(_fails_on_three, ITEMS)
    assert multiprocessing.active_children() == []  # every worker joined
    with pytest.raises(InputError, match="local = 'threads': must be one of fork, dask"):
        Engine(workers=2, local="threads")


def test_progress_bar_writes_to_stderr_only_when_asked(monkeypatch):
    buf = io.StringIO()
    monkeypatch.setattr(sys, "stderr", buf)  # railss.progress writes to sys.stderr

    def slow(chunk):
        time.sleep(0.05)
        return list(chunk)

    Engine(progress=True).map(slow, [1, 2], desc="sweep")
    assert "sweep" in buf.getvalue()
    buf.truncate(0)
    buf.seek(0)
    Engine().map(slow, [1, 2], desc="sweep")
    assert buf.getvalue() == ""


class _Unpicklable(Exception):
    def __init__(self, a, b):
        super().__init__(f"{a} {b}")


def _fails_unpicklably(chunk):
    raise _Unpicklable("no", "way back")


@pytest.mark.skipif(not engine_module.fork_available(), reason="needs fork")
def test_an_error_that_cannot_be_pickled_still_comes_back():
    # the exception cannot be rebuilt from its args: the worker sends its description (with
    # distributed imported, tblib may teach pickle to carry it whole); either way no hang
    with pytest.raises((RuntimeError, _Unpicklable), match="no way back"):
        Engine(workers=2, chunk_size=2).map(_fails_unpicklably, ITEMS)


def test_forked_workers_give_the_serial_outputs_byte_for_byte(tmp_path):
    # the command of the throughput figures, smaller: 600 cases are two chunks (of 512 and 88)
    from railss.cli.main import main

    argv = ["sweep", "--param", "EI", "--range", "1e9:1e10:600", "--speed", "250"]
    argv += ["--model", "flexible"]
    assert main([*argv, "--csv", str(tmp_path / "serial.csv")]) == 0
    assert main([*argv, "--csv", str(tmp_path / "forked.csv"), "--workers", "2"]) == 0
    serial = (tmp_path / "serial.csv").read_bytes()
    assert serial.count(b"\n") == 1 + 600 * 3  # header, one row per case and point
    assert (tmp_path / "forked.csv").read_bytes() == serial
    # comfort: the (model, speed) pairs in chunks of 3 on the forked workers
    speeds = [20.0, 55.0, 90.0, 160.0, 250.0, 330.0, 410.0]
    serial = comfort(speeds_kmh=speeds, models="both", index="nmv,sperling")
    forked = comfort(
        speeds_kmh=speeds,
        models="both",
        index="nmv,sperling",
        engine=Engine(workers=2, chunk_size=3),
    )
    assert json.dumps(forked.to_dict()) == json.dumps(serial.to_dict())
    assert forked.rows == serial.rows
    assert forked.table() == serial.table()
