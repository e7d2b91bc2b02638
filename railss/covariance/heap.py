"""The C heap made ready, once per process, for the temporaries of the batched covariances.

A chunk of 500 speeds of :func:`railss.covariance.batched.covariance_batch` or
:func:`railss.active.loopbatch.loop_covariance_batch` allocates about 1-3 MB
of numpy temporaries and frees them again.  glibc's ``malloc`` serves a
block above its mmap threshold (128 KiB at start) by a fresh mapping and
gives free memory at the top of its heap back to the kernel above its trim
threshold (also 128 KiB), so in a process that has not yet freed a larger
block every chunk takes its memory from the kernel anew: about 850 page
faults per call at 1000 speeds, some 2 µs per speed of a passive call that
otherwise costs about 3 µs.  Both thresholds rise once a mapped block is
freed (to its size, and twice that), as happens in any process that has
used a larger array; :func:`settle_heap` frees one block of 8 MiB, once, so
that the temporaries stay in the heap from the first call on.  It changes no
number; on another C library it is one allocation more.
"""

from __future__ import annotations

import numpy as np

__all__ = ["HEAP_BLOCK_BYTES", "settle_heap"]

HEAP_BLOCK_BYTES = 8 << 20
"""Size of the block :func:`settle_heap` allocates and frees (glibc's thresholds follow it)."""

_settled = False


def settle_heap() -> None:
    """Allocate and free one block of :data:`HEAP_BLOCK_BYTES`, the first time only.

    Returns
    -------
    None
    """
    global _settled
    if not _settled:
        _settled = True
        block = np.empty(HEAP_BLOCK_BYTES // 8)
        del block
