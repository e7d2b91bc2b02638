"""The CLI's output, byte for byte, for the commands whose output is kept stable.

The stored copies in tests/data/cli were written by ``railss`` before the stages
were prepared once and handed down (the prepared model of railss.model.prepared);
any change of a number, a digit or a space in these outputs fails here.  The two
JSON copies were written again when the batched residue form moved to one kernel
for the passive vehicle and the closed loop (railss.covariance.kernel): its
arithmetic moved N_MV and a_w_rms by at most 4.7e-16 relative and any number by
at most 8.9e-16 absolute (the sweep's model_error, a difference of two such
numbers, by up to 1.4e-13 relative); the text outputs, rounded, did not change.
They were written again when the kernel took A out of its shaping weights (so
that a tiny A scales exactly): N_MV, a_w_rms and N_max moved by at most 4.4e-16
relative and model_error by 3.9e-14 relative.

The only permitted differences are the provenance railss adds to every output:
the one header line that starts every text output, the top-level ``"inputs"``
object of every JSON output, and the ``"a_w_rms"`` and ``"critical"`` keys of
the comfort rows (what the table shows besides N_MV).  The test takes exactly
those away, checks them, and compares the rest byte for byte.
"""

import json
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
    stored = _stored(command).read_bytes()
    name = command.split()[0]
    if "--json" not in command:
        header, _, rest = run.stdout.partition(b"\n")
        assert header.startswith(f"# railss {name}: vehicle Table 1;".encode())
        assert rest == stored
        return
    doc = json.loads(run.stdout)
    inputs = doc.pop("inputs")
    assert inputs["vehicle"] == {}
    assert inputs["controller"] is None
    if name == "comfort":  # what the table shows: a_w_rms and the critical flag
        for row in doc["results"]:
            assert isinstance(row.pop("a_w_rms"), float)
            assert isinstance(row.pop("critical"), bool)
    assert (json.dumps(doc, indent=2) + "\n").encode() == stored
