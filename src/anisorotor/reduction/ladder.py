"""The one ladder every error-controlled reduction climbs, and the loop that climbs it (:func:`climb`).

A reduction tries bases of growing size (:func:`basis_ladder`), from the first worth trying
(:func:`first_level`), and stops at the first whose quantity (a spectral radius, ``max Re(lambda)``, disk
histories: the analysis's own) is settled, the distance from the next smaller basis its error estimate.  The
last rung holds every mode: the equations themselves, exact.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

__all__ = ["basis_ladder", "first_level", "climb", "REDUCED_START", "REDUCED_FREQUENCY"]

#: a reduction's first basis holds at least this many modes, and every mode up to REDUCED_FREQUENCY x the
#: highest speed asked for
REDUCED_START, REDUCED_FREQUENCY = 8, 4.0


def basis_ladder(size, n: int) -> list[int]:
    """The basis sizes a reduction grows through: 8, 12, 18, 28, ... (x 1.5, even) while a basis of that
    size, ``size(k)`` coordinates, is smaller than the ``n`` modes, then ``n`` (every mode: exact).

    Examples
    --------
    >>> basis_ladder(lambda k: k, 40)
    [8, 12, 18, 28, 40]
    """
    sizes, k = [], REDUCED_START
    while size(k) < n:
        sizes.append(k)
        k = 2 * math.ceil(0.75 * k)
    return sizes + [n]


def first_level(sizes: list[int], frequencies: np.ndarray, top_speed: float) -> int:
    """The first rung of ``sizes`` worth trying: every mode up to :data:`REDUCED_FREQUENCY` times the top speed,
    and at least the second (the first is the estimate's comparison), where there is one: a ladder of one rung
    (every mode) starts there.

    Examples
    --------
    >>> first_level([8, 12, 18, 28, 40], np.arange(1.0, 41.0), 2.5), first_level([4], np.arange(1.0, 5.0), 2.5)
    (1, 0)
    """
    need = int(np.sum(frequencies <= REDUCED_FREQUENCY * top_speed))
    return min(len(sizes) - 1, max(1, next((j for j, k in enumerate(sizes) if k >= need), len(sizes) - 1)))


def climb(top: int, start: int, items: int, settle: Callable[[int, np.ndarray], np.ndarray]) -> np.ndarray:
    """Climb the ladder's levels from ``start`` to ``top``, item by item, and return each item's level.

    The items are what one basis may serve: the speeds of a batched analysis that sizes a basis per speed
    (Floquet multipliers), or a single item where one basis serves the whole job (an eigenvalue scan, a time
    integration).  ``settle(level, idx)`` computes the analysis's own quantity on the basis of ``level`` for
    the items ``idx`` (all on one level, evaluated together), keeps it, and says which of them are settled
    there (their distance from the next smaller basis within the accuracy asked for).  The others go up one
    level; at ``top`` (every mode: the equations themselves) every item stops.

    Examples
    --------
    Items that settle at levels 1, 3 and 2:

    >>> need = np.array([1, 3, 2])
    >>> climb(4, 1, 3, lambda level, idx: need[idx] <= level).tolist()
    [1, 3, 2]
    """
    level = np.full(items, start)
    todo = np.arange(items)
    while todo.size:
        lv = int(level[todo[0]])  # all items still climbing are on one level: they start together
        done = np.asarray(settle(lv, todo), dtype=bool) | (lv >= top)
        todo = todo[~done]
        level[todo] += 1
    return level
