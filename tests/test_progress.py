"""Progress bars: on stderr when it is a terminal (a pseudo-terminal here), never on a pipe."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from railss import progress
from railss.errors import InputError

ROOT = Path(__file__).resolve().parents[1]

SWEEP = ["sweep", "--param", "speed_kmh", "--range", "10:300", "--step", "10", "--model",
         "rigid", "--profile-points", "0", "--json"]  # fmt: skip
SIMULATE = ["simulate", "--speed", "200", "--duration", "30", "--sample-rate", "400", "--json"]


def _run(argv: list[str], *, terminal: bool) -> tuple[int, str, str]:
    """Run the CLI in a subprocess, its stderr a pseudo-terminal or a pipe."""
    env = {**os.environ, "PYTHONPATH": str(ROOT), "COLUMNS": "100"}
    cmd = [sys.executable, "-m", "railss.cli.main", *argv]
    if not terminal:
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
        return proc.returncode, proc.stdout, proc.stderr
    master, slave = os.openpty()
    try:
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=slave, env=env)
    finally:
        os.close(slave)
    chunks = []
    try:
        while True:
            try:
                data = os.read(master, 4096)
            except OSError:  # EIO: the child closed the terminal
                break
            if not data:
                break
            chunks.append(data)
    finally:
        os.close(master)
    out = proc.stdout.read().decode()
    proc.stdout.close()
    return proc.wait(timeout=300), out, b"".join(chunks).decode(errors="replace")


@pytest.mark.parametrize(("argv", "desc"), [(SWEEP, "sweep"), (SIMULATE, "simulate")])
def test_bar_on_a_terminal_none_on_a_pipe(argv, desc):
    code, out_tty, err_tty = _run(argv, terminal=True)
    assert code == 0
    assert f"{desc}:" in err_tty
    assert "%|" in err_tty
    code, out_pipe, err_pipe = _run(argv, terminal=False)
    assert (code, err_pipe) == (0, "")
    assert out_pipe == out_tty  # the bar never reaches stdout


def test_the_rule(monkeypatch):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True, raising=False)
    assert progress.progress_enabled() is True
    assert progress.progress_enabled(False) is False
    monkeypatch.setattr(sys.stderr, "isatty", lambda: False, raising=False)
    assert progress.progress_enabled() is False
    assert progress.progress_enabled(True) is True
    assert isinstance(progress.progress_bar(3), progress.NoBar)
    with pytest.raises(InputError, match="progress"):
        progress.progress_enabled("yes")


def test_report_api_shows_the_bar_when_asked(capsys):
    from railss.report.build import compute_report

    compute_report(None, 250.0, curve_speeds_kmh=[250.0], progress=True)
    assert "report:" in capsys.readouterr().err
    compute_report(None, 250.0, curve_speeds_kmh=[250.0])  # stderr is captured: not a terminal
    assert capsys.readouterr().err == ""
