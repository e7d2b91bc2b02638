"""Interrupted runs: SIGINT, SIGTERM or SIGHUP at any moment leaves the old output or the new one.

Each case starts a real ``railss`` process over an earlier output, waits until
the command line is running (its SIGTERM handler shows in /proc/PID/status),
sends the signal after a seeded random delay or at the moment the output is
being written, and checks: status 0 (finished first) or 128 + signal; one
stderr line and no traceback when interrupted; the target exactly as before
or complete; no temporary file or directory left.
"""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(
    not Path("/proc/self/status").exists(), reason="needs /proc to see the child's handlers"
)

PNG_END = b"IEND\xaeB`\x82"  # the last chunk of every complete PNG file
SEED = 20261213


def _handles_sigterm(pid: int) -> bool:
    """Whether the process has installed a SIGTERM handler (railss.cli.signals)."""
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    caught = int(next(ln for ln in text.splitlines() if ln.startswith("SigCgt:")).split()[1], 16)
    return bool(caught & (1 << (signal.SIGTERM - 1)))


def _start(argv, cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONWARNINGS": "error", "MPLBACKEND": "Agg"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "railss.cli.main", *argv],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 120
    while not _handles_sigterm(proc.pid) and proc.poll() is None:
        if time.monotonic() > deadline:  # pragma: no cover - a hung start
            proc.kill()
            pytest.fail("railss did not start")
        time.sleep(0.005)
    return proc


def _writing(cwd: Path) -> bool:
    """A temporary output holds something: the write has begun."""
    for p in cwd.iterdir():
        hidden = p.name.startswith(".") and p.name.endswith(".tmp")
        if hidden and (p.is_file() or (p.is_dir() and any(p.iterdir()))):
            return True
    return False


def _interrupt(proc, sig, cwd: Path, delay: float | None) -> tuple[int, str, str]:
    """Send ``sig`` after ``delay`` s, or once writing has begun (``delay=None``)."""
    if delay is None:
        end = time.monotonic() + 300
        while proc.poll() is None and not _writing(cwd) and time.monotonic() < end:
            time.sleep(0.002)
    else:
        time.sleep(delay)
    if proc.poll() is None:
        proc.send_signal(sig)
    out, err = proc.communicate(timeout=300)
    return proc.returncode, out, err


def _debris(cwd: Path) -> list[str]:
    return sorted(p.name for p in cwd.iterdir() if p.name.startswith("."))


def _check_status(code: int, out: str, err: str, sig: int) -> bool:
    """Status and streams; returns whether the run was interrupted."""
    assert "Traceback" not in err
    assert "Warning" not in err
    if code == 0:
        return False
    # 128 + signal, also when the signal lands in a lazy import (railss.cli.signals defers it)
    assert code == 128 + sig, err
    said = {signal.SIGTERM: "terminated", signal.SIGHUP: "hung up"}.get(sig, "interrupted")
    assert err.splitlines() == [f"railss: {said}"]
    return True


def _is_png(path: Path) -> bool:
    data = path.read_bytes()
    return data.startswith(b"\x89PNG\r\n\x1a\n") and data.endswith(PNG_END)


# (signal, delay in s after start-up or None: while writing), seeded
_rng = random.Random(SEED)
MOMENTS = [
    (signal.SIGTERM, None),
    (signal.SIGINT, None),
    (signal.SIGHUP, None),
    (signal.SIGTERM, round(_rng.uniform(0.0, 3.0), 2)),
    (signal.SIGINT, round(_rng.uniform(0.0, 3.0), 2)),
]
IDS = [f"{signal.Signals(s).name}-{'writing' if d is None else d}" for s, d in MOMENTS]


@pytest.mark.slow
@pytest.mark.parametrize(("sig", "delay"), MOMENTS, ids=IDS)
def test_figures_interrupted(tmp_path, sig, delay):
    old = tmp_path / "figs"
    old.mkdir()
    (old / "fig5.png").write_bytes(b"old figure")  # an earlier output: replaceable
    (old / "fig2.png").write_bytes(b"kept")  # not drawn again: carried over
    proc = _start(["figures", "--out", "figs", "--only", "5,6"], tmp_path)
    code, out, err = _interrupt(proc, sig, tmp_path, delay)
    interrupted = _check_status(code, out, err, sig)
    assert _debris(tmp_path) == []
    names = sorted(p.name for p in old.iterdir())
    if interrupted and (old / "fig5.png").read_bytes() == b"old figure":
        assert names == ["fig2.png", "fig5.png"]  # the old directory, untouched
    else:
        assert names == ["fig2.png", "fig5.png", "fig6.png"]
        assert (old / "fig2.png").read_bytes() == b"kept"
        assert _is_png(old / "fig5.png")
        assert _is_png(old / "fig6.png")


@pytest.mark.slow
@pytest.mark.parametrize(("sig", "delay"), MOMENTS[:4], ids=IDS[:4])
def test_report_interrupted(tmp_path, sig, delay):
    from railss.report.html import GENERATOR

    old = tmp_path / "rep"
    old.mkdir()
    page = f'<html><head><meta name="generator" content="{GENERATOR} old"></head></html>'
    (old / "index.html").write_text(page, encoding="utf-8")
    proc = _start(["report", "--out", "rep"], tmp_path)
    code, out, err = _interrupt(proc, sig, tmp_path, delay)
    interrupted = _check_status(code, out, err, sig)
    assert _debris(tmp_path) == []
    html = (old / "index.html").read_text(encoding="utf-8")
    if interrupted and html == page:
        assert [p.name for p in old.iterdir()] == ["index.html"]
    else:
        assert html.rstrip().endswith("</html>")
        pngs = sorted(p for p in old.iterdir() if p.suffix == ".png")
        assert pngs
        assert all(_is_png(p) for p in pngs)
        assert all(f'src="{p.name}"' in html for p in pngs)


@pytest.mark.slow
@pytest.mark.parametrize(("sig", "delay"), MOMENTS, ids=IDS)
def test_simulate_plot_interrupted(tmp_path, sig, delay):
    target = tmp_path / "run.png"
    target.write_bytes(b"old plot")
    argv = ["simulate", "--speed", "200", "--duration", "30", "--plot", "run.png"]
    proc = _start(argv, tmp_path)
    code, out, err = _interrupt(proc, sig, tmp_path, delay)
    interrupted = _check_status(code, out, err, sig)
    assert _debris(tmp_path) == []
    assert [p.name for p in tmp_path.iterdir()] == ["run.png"]
    if not (interrupted and target.read_bytes() == b"old plot"):
        assert _is_png(target)


@pytest.fixture(scope="module")
def sweep_csv(tmp_path_factory):
    """The CSV of an uninterrupted run, to compare with."""
    where = tmp_path_factory.mktemp("reference")
    argv = ["sweep", "--param", "EI", "--range", "1e9:1e10:12", "--csv", "s.csv"]
    subprocess.run(
        [sys.executable, "-m", "railss.cli.main", *argv], cwd=where, check=True, capture_output=True
    )
    return argv, (where / "s.csv").read_text()


@pytest.mark.parametrize(("sig", "delay"), MOMENTS[3:], ids=IDS[3:])
def test_sweep_csv_interrupted(tmp_path, sweep_csv, sig, delay):
    argv, reference = sweep_csv
    target = tmp_path / "s.csv"
    target.write_text("old table\n")
    proc = _start(argv, tmp_path)
    code, out, err = _interrupt(proc, sig, tmp_path, delay / 3)
    interrupted = _check_status(code, out, err, sig)
    assert _debris(tmp_path) == []
    assert [p.name for p in tmp_path.iterdir()] == ["s.csv"]
    text = target.read_text()
    assert text == reference or (interrupted and text == "old table\n")


def test_a_second_signal_does_not_interrupt_the_clean_up(tmp_path):
    # SIGTERM then SIGINT at once while writing: still one line and no debris
    old = tmp_path / "figs"
    proc = _start(["figures", "--out", "figs", "--only", "5"], tmp_path)
    end = time.monotonic() + 300
    while proc.poll() is None and not _writing(tmp_path) and time.monotonic() < end:
        time.sleep(0.002)
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
        proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=300)
    assert "Traceback" not in err
    assert proc.returncode in (0, 143, 130)
    assert _debris(tmp_path) == []
    assert not old.exists() or sorted(p.name for p in old.iterdir()) == ["fig5.png"]


@pytest.mark.parametrize(
    "sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP], ids=["SIGINT", "SIGTERM", "SIGHUP"]
)
def test_signal_after_the_run_changes_nothing(tmp_path, sig):
    # A signal after the command has its status (here 2, a bad speed) but before the interpreter
    # exits: Python's shutdown restores the default actions, which would kill the finished run
    # (status -sig, CI saw -2 after "72 rows ... written"); settle() leaves the status as it is.
    script = (
        "import os, sys, time\n"
        "from railss.cli.main import main\n"
        "sys.argv = ['railss', 'comfort', '--speed', '-1']\n"
        "code = main()\n"
        f"os.kill(os.getpid(), {int(sig)})\n"
        "time.sleep(0.05)\n"
        "sys.exit(code)\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", script], cwd=tmp_path, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert proc.stdout == ""
    assert len(proc.stderr.splitlines()) == 1


def _children(pid: int) -> list[int]:
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(p) for p in text.split()]


def _alive(pid: int) -> bool:
    """A process that still runs (a zombie that waits to be reaped does not count)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(
    not Path("/proc/self/task").exists(), reason="needs /proc to see the worker processes"
)
@pytest.mark.parametrize(
    "sig",
    [signal.SIGTERM, signal.SIGINT, signal.SIGHUP],
    ids=["SIGTERM", "SIGINT-group", "SIGHUP-group"],
)
def test_sweep_with_forked_workers_interrupted(tmp_path, sig):
    # SIGTERM to railss alone (a job manager), SIGINT to the whole group (Ctrl-C in a
    # terminal), SIGHUP to the whole group (the terminal closed): one stderr line, the old
    # table kept, no temporary file, no worker left
    target = tmp_path / "s.csv"
    target.write_text("old table\n")
    argv = ["sweep", "--param", "EI", "--range", "1e9:1e10:40000", "--speed", "250"]
    argv += ["--model", "flexible", "--workers", "2", "--csv", "s.csv"]
    env = {**os.environ, "PYTHONWARNINGS": "error"}
    proc = subprocess.Popen(
        [sys.executable, "-m", "railss.cli.main", *argv],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group, as a terminal's job
    )
    deadline = time.monotonic() + 120
    while len(_children(proc.pid)) < 2 and proc.poll() is None:
        assert time.monotonic() < deadline, "no workers started"
        time.sleep(0.005)
    workers = _children(proc.pid)
    time.sleep(0.2)  # the workers busy with their chunks
    if sig in (signal.SIGINT, signal.SIGHUP):
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    out, err = proc.communicate(timeout=120)
    assert _check_status(proc.returncode, out, err, sig)  # interrupted, cleanly
    assert target.read_text() == "old table\n"
    assert _debris(tmp_path) == []
    assert not [pid for pid in workers if _alive(pid)]


_CHANGED_TYPE = """
import os, signal, sys, time
from railss.cli import main as cli, modes

def run(args):
    try:
        os.kill(os.getpid(), {sig})
        time.sleep(30)  # the handler raises its KeyboardInterrupt here
    except KeyboardInterrupt:
        # what matplotlib's compiled transforms make of it during their argument conversion
        raise {kind}("incompatible function arguments") from None

modes.run = run
sys.argv = ["railss", "modes"]
sys.exit(cli.main())
"""


@pytest.mark.parametrize("kind", ["TypeError", "OSError"])
@pytest.mark.parametrize(
    "sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP], ids=["SIGINT", "SIGTERM", "SIGHUP"]
)
def test_interruption_turned_into_another_exception_is_still_an_interruption(sig, kind):
    # seen in test_report_interrupted: a SIGINT landing inside matplotlib's affine_transform
    # came out as TypeError, and the run ended as an internal error (status 1); the
    # handler's interruption is kept, so the run ends as interrupted, 128 + signal
    run = subprocess.run(
        [sys.executable, "-c", _CHANGED_TYPE.format(sig=int(sig), kind=kind)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert _check_status(run.returncode, run.stdout, run.stderr, sig)
    assert run.stdout == ""


def test_an_internal_error_without_a_signal_stays_an_internal_error():
    # the other side of the rule: no signal, a TypeError is an internal error (status 1)
    script = _CHANGED_TYPE.replace("os.kill(os.getpid(), {sig})", "raise KeyboardInterrupt")
    script = script.replace("{kind}", "TypeError")
    script = script.replace("sys.exit(cli.main())", "cli.signals.install(); sys.exit(cli.main())")
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert run.returncode == 1
    assert run.stderr.startswith("railss: internal error: TypeError: incompatible function")
