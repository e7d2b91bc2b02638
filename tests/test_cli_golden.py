"""The CLI's output, byte for byte, for the commands whose output is kept stable.

The stored copies in tests/data/cli were written by ``railss`` before the stages
were prepared once and handed down (the prepared model of railss.model.prepared);
any change of a number, a digit or a space in these outputs fails here.
"""

import subprocess
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).parent / "data" / "cli"
ROOT = Path(__file__).parent.parent

COMMANDS = [
    "comfort --speed 250 --json",
    "comfort --speed 250",
    "sweep --param EI --range 1e9:1e10:5 --speed 250 --json",
    "sweep --param EI --range 1e9:1e10:5 --speed 250",
    "modes --json",
    "modes",
]


def _stored(command: str) -> Path:
    return DATA / (command.replace("--", "").replace(":", "_").replace(" ", "_") + ".txt")


@pytest.mark.parametrize("command", COMMANDS)
def test_output_is_byte_for_byte_the_stored_copy(command):
    run = subprocess.run(
        [sys.executable, "-m", "railss.cli.main", *command.split()],
        capture_output=True,
        cwd=ROOT,
        check=False,
    )
    assert run.returncode == 0, run.stderr.decode()
    assert run.stderr == b""
    assert run.stdout == _stored(command).read_bytes()
