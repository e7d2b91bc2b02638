"""The batched covariances take their temporaries from the heap, not from fresh pages.

In a fresh process (python-control not imported, so no large block freed
yet), glibc would otherwise map and trim the temporaries of every chunk
anew: about 850 minor page faults per 1000-speed comfort call (measured
before railss.covariance.heap), against none once the heap is settled.
"""

import platform
import subprocess
import sys

import pytest

_RUN = """
import resource, sys
import numpy as np
import railss
v, speeds = railss.Vehicle(), np.linspace(1.0, 500.0, 1000)
railss.comfort(v, speeds)  # the vehicle prepared, the heap settled
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
for _ in range(5):
    railss.comfort(v, speeds, models="both")
print((resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before) / 5)
assert "control" not in sys.modules  # the state of a plain script or of `railss comfort`
"""


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="glibc's malloc thresholds")
def test_comfort_at_1000_speeds_takes_no_fresh_pages():
    run = subprocess.run([sys.executable, "-c", _RUN], capture_output=True, text=True, check=True)
    assert float(run.stdout) < 50  # 850 per model without the settled heap
