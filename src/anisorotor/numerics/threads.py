"""Independent items of a batch run in blocks, one thread per block, by a compiled kernel that releases the GIL.

The kernels of :mod:`~anisorotor.numerics.floquet_kernels` and :mod:`~anisorotor.numerics.time_kernels` are
compiled serial (``nogil``) and given a contiguous block of the batch (views along its first axis) in each
thread, in place of numba's ``parallel=True`` and ``prange``, whose transform makes the first compile after
an install much longer.  The number of blocks follows numba's thread count (:func:`numba.get_num_threads`,
so that ``numba.set_num_threads`` still applies).
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor


def thread_count(items: int) -> int:
    """Threads for a batch of ``items``: numba's thread count, at most one per item (1 without numba)."""
    if items <= 1:
        return 1
    try:
        import numba
    except ImportError:  # pragma: no cover
        return 1
    return max(1, min(items, numba.get_num_threads()))


def in_blocks(items: int, work) -> None:
    """Call ``work(lo, hi)`` on contiguous blocks covering ``range(items)``, each in a thread of its own.

    The blocks are as even as the count allows (``lo`` the block's first item, ``hi`` past its last), as
    numba's static schedule of a ``prange`` made them.  An exception in a block is raised here.
    """
    k = thread_count(items)
    if k == 1:
        work(0, items)
        return
    bounds = [items * j // k for j in range(k + 1)]
    with ThreadPoolExecutor(max_workers=k) as pool:
        for f in [pool.submit(work, bounds[j], bounds[j + 1]) for j in range(k)]:
            f.result()
