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
#: a second pool, for blocks whose work calls :func:`in_blocks` itself (:func:`in_blocks` with ``outer``)
_OUTER: ThreadPoolExecutor | None = None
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


def _pool(workers: int, outer: bool = False) -> ThreadPoolExecutor:
    """The process's pool of block threads, with at least ``workers`` of them: made once (a thread's start
    is milliseconds, as long as a small batch's work), grown when more are asked for; ``outer``: the pool of
    blocks that may call :func:`in_blocks` themselves (one pool for both could wait on itself).
    """
    global _POOL, _OUTER
    with _POOL_LOCK:
        pool = _OUTER if outer else _POOL
        if pool is None or pool._max_workers < workers:
            pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="anisorotor-" + ("outer" if outer
                                                                                               else "block"))
            if outer:
                _OUTER = pool
            else:
                _POOL = pool
        return pool


def in_blocks(items: int, work, outer: bool = False) -> None:
    """Call ``work(lo, hi)`` on contiguous blocks covering ``range(items)``, one thread per block: the first
    block in the calling thread, the others in the process's pool of block threads.

    The blocks are as even as the count allows (``lo`` the block's first item, ``hi`` past its last), as
    numba's static schedule of a ``prange`` made them.  Every block has finished when this returns; an
    exception in a block is raised here.  ``outer``: the blocks run in a pool of their own, so that ``work``
    may call :func:`in_blocks` (a kernel over the item's speeds).
    """
    k = thread_count(items)
    if k == 1:
        work(0, items)
        return
    bounds = [items * j // k for j in range(k + 1)]
    pool = _pool(k - 1, outer)
    others = [pool.submit(work, bounds[j], bounds[j + 1]) for j in range(1, k)]
    try:
        work(bounds[0], bounds[1])
    finally:  # the other blocks write into the caller's arrays: wait for them whatever happened here
        for f in others:
            f.exception()
    for f in others:
        f.result()
