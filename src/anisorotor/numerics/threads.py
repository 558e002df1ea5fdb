"""Independent items of a batch run in blocks, one thread per block, by a compiled kernel that releases the GIL.

The kernels of :mod:`~anisorotor.numerics.floquet_kernels` and :mod:`~anisorotor.numerics.time_kernels` are
compiled serial (``nogil``) and given a contiguous block of the batch (views along its first axis) in each
thread, in place of numba's ``parallel=True`` and ``prange``, whose transform makes the first compile after
an install much longer.  The number of blocks follows numba's thread count (:func:`numba.get_num_threads`,
so that ``numba.set_num_threads`` still applies).
"""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor

_POOL: ThreadPoolExecutor | None = None
_POOL_LOCK = threading.Lock()


def thread_count(items: int) -> int:
    """Threads for a batch of ``items``: numba's thread count, at most one per item (1 without numba)."""
    if items <= 1:
        return 1
    try:
        import numba
    except ImportError:  # pragma: no cover
        return 1
    return max(1, min(items, numba.get_num_threads()))


def _pool(workers: int) -> ThreadPoolExecutor:
    """The process's pool of block threads, with at least ``workers`` of them: made once (a thread's start
    is milliseconds, as long as a small batch's work), grown when more are asked for.
    """
    global _POOL
    with _POOL_LOCK:
        if _POOL is None or _POOL._max_workers < workers:
            _POOL = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="anisorotor-block")
        return _POOL


def in_blocks(items: int, work) -> None:
    """Call ``work(lo, hi)`` on contiguous blocks covering ``range(items)``, one thread per block: the first
    block in the calling thread, the others in the process's pool of block threads.

    The blocks are as even as the count allows (``lo`` the block's first item, ``hi`` past its last), as
    numba's static schedule of a ``prange`` made them.  Every block has finished when this returns; an
    exception in a block is raised here.
    """
    k = thread_count(items)
    if k == 1:
        work(0, items)
        return
    bounds = [items * j // k for j in range(k + 1)]
    pool = _pool(k - 1)
    others = [pool.submit(work, bounds[j], bounds[j + 1]) for j in range(1, k)]
    try:
        work(bounds[0], bounds[1])
    finally:  # the other blocks write into the caller's arrays: wait for them whatever happened here
        for f in others:
            f.exception()
    for f in others:
        f.result()
