"""What every benchmark shares: one BLAS thread for the package and its references alike, and the
minimum wall time of repeated calls. Import it before numpy (it sets the BLAS environment)."""

from __future__ import annotations

import os

# one BLAS thread: on a loaded 2-core machine two made a 488 x 488 eig 5-50 times slower; the same
# setting applies to the package and to every reference
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import time  # noqa: E402


def best_time(fn, reps: int):
    """Minimum wall time of ``reps`` calls of ``fn``, and the last result."""
    best, out = float("inf"), None
    for _ in range(reps):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out
