"""Where railss writes: the rules of railss.io.output, and every writer following them.

Each case builds the hostile target itself (a device, a FIFO, a symbolic link,
an over-long name, a full file system) and checks the contract: an
InputError (exit 2, one stderr line) naming the option, the target left
exactly as it was, and no other file created.
"""

from __future__ import annotations

import errno
import os
import socket
import stat
import subprocess
import sys
from pathlib import Path
from unittest import mock

import pytest

from railss.cli.main import main
from railss.errors import InputError
from railss.io.figure import save_figure
from railss.io.output import (
    OutputPathError,
    atomic_dir,
    check_dir_target,
    check_output_file,
    write_atomic,
)


def _listing(root: Path) -> dict[str, tuple[int, int]]:
    """Every entry under ``root`` (links not followed) -> (mode, size)."""
    out = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath, name)
            st = p.lstat()
            out[str(p.relative_to(root))] = (st.st_mode, st.st_size)
    return out


@pytest.fixture
def hostile(tmp_path):
    """A directory of targets that must never be replaced (name -> path)."""
    (tmp_path / "adir").mkdir()
    (tmp_path / "real.csv").write_text("precious\n")
    (tmp_path / "link.csv").symlink_to("real.csv")
    (tmp_path / "dangling.csv").symlink_to("nowhere.csv")
    os.mkfifo(tmp_path / "fifo.csv")
    sock = socket.socket(socket.AF_UNIX)
    sock.bind(str(tmp_path / "sock.csv"))
    yield tmp_path
    sock.close()


REFUSED = {
    "": "must not be empty",
    "adir": "is a directory",
    "adir/": "must name a file",
    "real.csv/": "must name a file",
    ".": "must name a file",
    "..": "must name a file",
    "link.csv": "is a symbolic link",
    "dangling.csv": "is a symbolic link",
    "fifo.csv": "is a FIFO",
    "sock.csv": "is a socket",
    "/dev/null": "is a character device",
    "missing/x.csv": "its directory 'missing': No such file or directory",
    "real.csv/x.csv": "not a directory",
    "x" * 300 + ".csv": "file name is 304 bytes long",
    "a\0b.csv": "NUL",
}


@pytest.mark.parametrize(("target", "rule"), REFUSED.items(), ids=list(range(len(REFUSED))))
def test_write_atomic_refuses_and_leaves_the_target_alone(hostile, monkeypatch, target, rule):
    monkeypatch.chdir(hostile)
    before = _listing(hostile)
    null = os.stat("/dev/null")
    with pytest.raises(OutputPathError, match=rule) as err:
        write_atomic(target, "new\n", option="--csv")
    assert err.value.name == "--csv"
    assert isinstance(err.value, InputError)
    assert isinstance(err.value, OSError)  # so output_errors renames it
    with pytest.raises(OutputPathError, match=rule):
        check_output_file(target, "--csv")
    assert _listing(hostile) == before  # nothing replaced, nothing left
    assert (hostile / "real.csv").read_text() == "precious\n"
    assert os.readlink(hostile / "link.csv") == "real.csv"
    now = os.stat("/dev/null")
    assert (now.st_mode, now.st_rdev) == (null.st_mode, null.st_rdev)


def test_write_atomic_replaces_a_regular_file_and_keeps_its_permissions(tmp_path):
    target = tmp_path / "t.csv"
    target.write_text("old")
    target.chmod(0o600)
    write_atomic(target, "new")
    assert target.read_text() == "new"
    assert stat.S_IMODE(target.stat().st_mode) == 0o600  # a private file stays private
    write_atomic(tmp_path / "fresh.csv", b"x")
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE((tmp_path / "fresh.csv").stat().st_mode) == 0o666 & ~umask
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fresh.csv", "t.csv"]


def test_a_name_at_the_limit_still_fits_its_temporary_name(tmp_path):
    # NAME_MAX is 255 bytes on Linux file systems; the temporary name must not add to it
    limit = os.pathconf(tmp_path, "PC_NAME_MAX")
    name = "n" * (limit - 4) + ".csv"
    write_atomic(tmp_path / name, "ok")
    assert [p.name for p in tmp_path.iterdir()] == [name]
    with pytest.raises(OutputPathError, match=rf"--csv.*at most {limit}"):
        write_atomic(tmp_path / ("n" + name), "ok", option="--csv")


def test_a_full_disk_names_the_option_and_leaves_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "t.csv"
    target.write_text("old")
    real = os.fsync

    def full(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(InputError, match=r"--csv = .*t\.csv.*No space left on device"):
        write_atomic(target, "new" * 1000, option="--csv")
    monkeypatch.setattr(os, "fsync", real)
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["t.csv"]


@pytest.fixture
def tiny_fs(tmp_path):
    """A 64 KiB tmpfs (needs root and mount(8)); skipped where that is not possible."""
    where = tmp_path / "tiny"
    where.mkdir()
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    done = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(where)], capture_output=True
    )
    if done.returncode != 0:
        pytest.skip("mount -t tmpfs is not permitted here")
    yield where
    subprocess.run(["umount", str(where)], check=True)


def test_figures_on_a_full_file_system_leave_nothing(tiny_fs, capsys):
    # the five PNGs (about 60-90 kB each at 110 dpi) cannot fit in 64 KiB
    out = tiny_fs / "figs"
    assert main(["figures", "--out", str(out), "--only", "5,6"]) == 2
    stdout, err = capsys.readouterr()
    assert stdout == ""
    assert err.count("\n") == 1
    assert "--out" in err
    assert "No space left on device" in err
    assert list(tiny_fs.iterdir()) == []  # no fig5.png, no temporary directory


def test_write_atomic_on_a_full_file_system(tiny_fs):
    (tiny_fs / "t.csv").write_text("old")
    with pytest.raises(InputError, match=r"--csv.*No space left on device"):
        write_atomic(tiny_fs / "t.csv", "x" * 200_000, option="--csv")
    assert [p.name for p in tiny_fs.iterdir()] == ["t.csv"]
    assert (tiny_fs / "t.csv").read_text() == "old"


def test_a_read_only_directory_is_refused_before_any_work(tmp_path, monkeypatch):
    # root may write anywhere, so the refusal of access(2) is simulated
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, mode: False if mode & os.W_OK else real(p, mode))
    with pytest.raises(InputError, match=r"--plot.*is not writable"):
        check_output_file(tmp_path / "f.png", "--plot")
    with pytest.raises(InputError, match=r"--out.*is not writable"):
        check_dir_target(tmp_path / "rep", option="--out")


def test_atomic_dir_refuses_the_current_directory_and_links(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    (tmp_path / "ln").symlink_to("sub")
    for target, rule in [
        ("", "must not be empty"),
        (".", "current directory"),
        (str(tmp_path.parent), "current directory"),
        ("/", "current directory"),
        ("ln", "exists and is not a directory"),
    ]:
        with pytest.raises(OutputPathError, match=rule), atomic_dir(target, option="--out"):
            pytest.fail("the block must not run")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ln", "sub"]


def test_save_figure_refuses_an_outsized_raster_before_drawing(tmp_path):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(100, 100))  # 10 000 in^2: 50 Mpixel at about 70 dpi
    with pytest.raises(InputError, match=r"dpi = 100: .*Mpixel"):
        save_figure(fig, tmp_path / "big.png", dpi=100)
    save_figure(fig, tmp_path / "big.svg", dpi=100)  # a vector format has no buffer
    assert [p.name for p in tmp_path.iterdir()] == ["big.svg"]


# ---------------------------------------------------------------- every writer
def _run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


WRITERS = {
    "bode": ["bode", "--out"],
    "modes --plot": ["modes", "--plot"],
    "figures": ["figures", "--only", "5", "--out"],
    "report": ["report", "--out"],
    "simulate --plot": ["simulate", "--speed", "100", "--duration", "25", "--plot"],
}
FILE_TARGETS = {
    "": "must not be empty",
    "x.png/": "must name a file",
    "link.png": "symbolic link",
    "fifo.png": "FIFO",
    "/dev/null": "character device",
    "y" * 300 + ".png": "bytes long",
}
DIR_TARGETS = {
    "": "must not be empty",
    ".": "current directory",
    "link.png": "is not a directory",
    "fifo.png": "is not a directory",
    "afile": "not a directory",
}


@pytest.mark.parametrize("writer", WRITERS)
def test_every_writer_refuses_hostile_targets(writer, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    Path("real.png").write_bytes(b"old")
    Path("link.png").symlink_to("real.png")
    os.mkfifo("fifo.png")
    Path("afile").write_text("")
    targets = DIR_TARGETS if writer in ("figures", "report") else FILE_TARGETS
    option = WRITERS[writer][-1]
    before = _listing(tmp_path)
    for target, rule in targets.items():
        if writer == "simulate --plot" and target == "":
            continue  # test_simulate_plot_empty_path, below
        code, out, err = _run([*WRITERS[writer], target], capsys)
        assert (code, out) == (2, ""), (target, err)
        assert err.count("\n") == 1, err
        assert err.startswith(f"railss: error: {option} = "), err
        assert rule in err, (target, err)
        assert _listing(tmp_path) == before, target


def test_paramfile_write_refuses_a_link(tmp_path):
    from railss.vehicle.paramfile import write_vehicle
    from railss.vehicle.params import Vehicle

    (tmp_path / "v.toml").symlink_to("elsewhere.toml")
    with pytest.raises(InputError, match=r"path = .*symbolic link"):
        write_vehicle(Vehicle(), tmp_path / "v.toml")
    assert (tmp_path / "v.toml").is_symlink()


def test_sweep_csv_onto_a_device_or_link_is_refused(tmp_path, capsys):
    # through write_atomic, whose refusal railss.cli.sweep renames to --csv
    (tmp_path / "link.csv").symlink_to("real.csv")
    for target in ("/dev/null", str(tmp_path / "link.csv")):
        argv = ["sweep", "--param", "EI", "--values", "3e9", "--profile-points", "0"]
        code, out, err = _run([*argv, "--csv", target], capsys)
        assert (code, out) == (2, "")
        assert err.startswith("railss: error: --csv = ")
        assert err.count("\n") == 1
    assert (tmp_path / "link.csv").is_symlink()
    assert [p.name for p in tmp_path.iterdir()] == ["link.csv"]


def test_sweep_csv_is_checked_before_the_sweep(tmp_path, monkeypatch, capsys):
    import railss.cli.sweep as cli_sweep

    monkeypatch.setattr(cli_sweep, "sweep", lambda *a, **k: pytest.fail("computed"))
    for target in ("", "/dev/null"):
        code, out, err = _run(
            ["sweep", "--param", "EI", "--values", "3e9", "--csv", target], capsys
        )
        assert (code, out) == (2, "")
        assert "--csv" in err


def test_simulate_plot_empty_path(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    code, out, err = _run([*WRITERS["simulate --plot"], ""], capsys)
    assert (code, out) == (2, "")
    assert "--plot = '': must not be empty" in err


@pytest.mark.parametrize("target", ["", "link.csv"], ids=["empty", "link"])
def test_simulate_save_is_checked_before_the_run(target, tmp_path, monkeypatch, capsys):
    import railss.cli.simulate as cli_simulate

    monkeypatch.chdir(tmp_path)
    Path("link.csv").symlink_to("real.csv")
    monkeypatch.setattr(cli_simulate, "simulate", lambda *a, **k: pytest.fail("simulated"))
    code, out, err = _run(
        ["simulate", "--speed", "100", "--duration", "25", "--save", target], capsys
    )
    assert (code, out) == (2, "")
    assert err.startswith("railss: error: --save = ")


def test_track_plot_empty_path(tmp_path, monkeypatch, capsys):
    import numpy as np

    monkeypatch.chdir(tmp_path)
    x = np.arange(0.0, 4000.0, 0.25)
    np.savetxt("t.csv", np.column_stack([x, 1e-3 * np.sin(x / 7.0)]), delimiter=",")
    code, out, err = _run(["track", "t.csv", "--plot", ""], capsys)
    assert (code, out) == (2, "")
    assert "--plot = '': must not be empty" in err


def test_the_cli_writes_a_clean_error_in_a_subprocess(tmp_path):
    # the real process: one line, status 2, no traceback, nothing created
    done = subprocess.run(
        [sys.executable, "-m", "railss.cli.main", "bode", "--out", "x.png/"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONWARNINGS": "error"},
        timeout=120,
    )
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr.count("\n") == 1
    assert "--out = 'x.png/': must name a file" in done.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("make", ["mkstemp", "mkdtemp"])
def test_a_signal_while_the_temporary_is_created_leaves_nothing(tmp_path, monkeypatch, make):
    # Ctrl-C landing inside tempfile.mkstemp/mkdtemp, after the file or directory exists but
    # before its name is returned: the creation runs with signals held, so the interruption
    # comes once the name is known and the clean-up removes it (before: a hidden .tmp left)
    import signal
    import tempfile
    import threading

    from railss.io.output import atomic_dir, atomic_path

    real = getattr(tempfile, make)

    def interrupted(*args, **kwargs):
        out = real(*args, **kwargs)
        signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)  # this thread only
        return out

    monkeypatch.setattr(tempfile, make, interrupted)
    target = tmp_path / ("out.csv" if make == "mkstemp" else "report")
    context = atomic_path(target) if make == "mkstemp" else atomic_dir(target, option="--out")
    with pytest.raises(KeyboardInterrupt), context as tmp:
        (tmp if make == "mkstemp" else tmp / "a.txt").write_text("new")
    assert list(tmp_path.iterdir()) == []


class _Alarm(Exception):
    """What a calling script's SIGALRM handler raises (a time limit)."""


def test_an_alarm_during_the_directory_swap_takes_effect_once_the_swap_is_done(tmp_path):
    # found by the property tests: a time limit (SIGALRM and a handler that raises) landing
    # between moving the old directory aside and removing it left the hidden .old directory;
    # the swap now holds SIGALRM as it holds SIGINT, SIGTERM and SIGHUP
    import shutil
    import signal
    import threading

    from railss.io import output

    out = tmp_path / "figs"
    out.mkdir()
    real = shutil.rmtree
    sent = []

    def rmtree(path, *args, **kwargs):
        if str(path).endswith(".old"):  # the old directory, moved aside: the alarm lands here
            sent.append(path)
            signal.pthread_kill(threading.main_thread().ident, signal.SIGALRM)
        return real(path, *args, **kwargs)

    def stop(signum, frame):
        raise _Alarm

    old = signal.signal(signal.SIGALRM, stop)
    try:
        with (
            pytest.raises(_Alarm),
            mock.patch.object(output.shutil, "rmtree", rmtree),
            output.atomic_dir(out, option="--out") as tmp,
        ):
            (tmp / "fig5.png").write_text("new")
    finally:
        signal.signal(signal.SIGALRM, old)
    assert sent  # the alarm was sent inside the swap
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figs"]  # no .old, no .tmp left
    assert (out / "fig5.png").read_text() == "new"  # the swap ran whole


def test_a_signal_to_the_process_waits_for_the_rename_whatever_thread_takes_it(tmp_path):
    # kill(1) sends a signal to the process, and the kernel hands it to any thread that does
    # not block it (a BLAS or progress-bar thread); Python then runs the handler in the main
    # thread at once.  Blocking in the main thread alone let the KeyboardInterrupt land inside
    # the held block (found by hand: 'interrupted inside the block'); now it comes after it.
    import os
    import signal
    import threading
    import time

    from railss.io.held import signals_held

    seen = []
    ready = threading.Event()

    def other():
        ready.wait()
        os.kill(os.getpid(), signal.SIGINT)  # to the process, not to a thread

    thread = threading.Thread(target=other)
    thread.start()
    try:
        with signals_held():
            ready.set()
            time.sleep(0.2)  # the signal arrives meanwhile, taken by the other thread
            seen.append("block finished")
        seen.append("no interruption")  # pragma: no cover - the signal is sent again on leaving
    except KeyboardInterrupt:
        seen.append("interrupted")
    thread.join()
    assert seen == ["block finished", "interrupted"]


def test_every_signal_noted_in_the_held_block_takes_effect_after_it():
    # SIGINT and SIGALRM both noted: the KeyboardInterrupt came and the alarm was lost, when the
    # signals were sent again after the mask was restored (the first raised inside the sending)
    import os
    import signal
    import threading
    import time

    from railss.io.held import signals_held

    rang, ready = [], threading.Event()

    def other():
        ready.wait()
        os.kill(os.getpid(), signal.SIGINT)
        os.kill(os.getpid(), signal.SIGALRM)

    old = signal.signal(signal.SIGALRM, lambda signum, frame: rang.append(signum))
    thread = threading.Thread(target=other)
    thread.start()
    try:

        def block():
            with signals_held():
                ready.set()
                time.sleep(0.2)  # both arrive meanwhile, taken by the other thread

        with pytest.raises(KeyboardInterrupt):
            block()
        for _ in range(100):  # the second one's handler runs at the next check
            if rang:
                break
            time.sleep(0.001)
    finally:
        thread.join()
        signal.signal(signal.SIGALRM, old)
    assert rang == [signal.SIGALRM]


def test_a_handler_that_raises_while_the_handlers_are_put_back_leaves_no_signal_blocked():
    # signal.signal runs the handlers of signals that came meanwhile, and one may raise: the
    # rest of the clean-up was skipped, leaving SIGINT ... SIGALRM blocked for good
    import signal
    from unittest import mock

    from railss.io import held

    class Raised(Exception):
        pass

    real, calls = signal.signal, []

    def putting_back(sig, handler):
        calls.append(sig)
        if len(calls) == len(held._HELD) + 1:  # the first handler put back
            raise Raised
        return real(sig, handler)

    before = {sig: signal.getsignal(sig) for sig in held._HELD}
    with (
        pytest.raises(Raised),
        mock.patch.object(held.signal, "signal", putting_back),
        held.signals_held(),
    ):
        pass
    assert not set(signal.pthread_sigmask(signal.SIG_BLOCK, [])) & set(held._HELD)
    assert {sig: signal.getsignal(sig) for sig in held._HELD} == before


def test_railss_imports_where_the_platform_has_no_sighup_nor_sigalrm():
    # Windows has neither: reading them at import time broke `import railss.cli.main`
    script = (
        "import signal\n"
        "del signal.SIGHUP, signal.SIGALRM\n"
        "import railss.cli.main, railss.io.held, railss.forkpool\n"
        "print(sorted(s.name for s in railss.io.held._HELD))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["['SIGINT',", "'SIGTERM']"]
