"""One toolkit for stability scans over speed, and the one definition of "unstable".

Eigenvalue scans (:func:`anisorotor.unstable_intervals`, charts) and Floquet scans
(:func:`anisorotor.floquet_unstable_intervals`, Floquet charts) share it: a grid
is classified point by point, runs of unstable points become intervals, and
every inner boundary is refined by Brent's method on a signed indicator.

Unstable means:

* time-invariant equations: the largest real part of the eigenvalues exceeds
  :data:`GROWTH_TOL` times the largest modulus (at least 1), :func:`growing`;
* periodic equations: the spectral radius of the monodromy matrix exceeds
  ``1 + tol`` (:data:`RHO_TOL` by default), :func:`outside_unit_circle`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["GROWTH_TOL", "RHO_TOL", "growing", "outside_unit_circle", "intervals_from_mask", "boundary",
           "boundaries", "eigen_growth"]

#: the most memory a batch of stacked state matrices may take (:func:`eigen_growth`)
BATCH_BYTES = 2**28

#: relative threshold on max Re(lambda) / max |lambda| above which a speed counts as unstable
GROWTH_TOL = 1e-9
#: tolerance on the spectral radius rho of the monodromy matrix: unstable where rho > 1 + RHO_TOL
RHO_TOL = 1e-6


def eigen_growth(sys, speeds) -> tuple[np.ndarray, np.ndarray]:
    """``max Re(lambda)`` and ``max |lambda|`` of time-invariant equations at each of ``speeds``: every
    eigenvalue of the stacked state matrices, in batches of at most :data:`BATCH_BYTES` (2001 speeds of a
    1608-state model would stack 41 GB at once).
    """
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    g, scale = np.empty(speeds.size), np.empty(speeds.size)
    batch, i = 1, 0
    while i < speeds.size:
        a = sys.state_matrix(speeds[i:i + batch])
        lam = np.linalg.eigvals(a)
        g[i:i + batch], scale[i:i + batch] = lam.real.max(axis=-1), np.abs(lam).max(axis=-1)
        i += batch
        batch = max(1, BATCH_BYTES // (a.itemsize * a.shape[-1] ** 2))  # the first speed gives the size
    return g, scale


def growing(growth, scale) -> np.ndarray:
    """Unstable points of an eigenvalue scan: ``max Re(lambda) > GROWTH_TOL max(|lambda|_max, 1)``.

    Examples
    --------
    >>> growing([1e-12, 1e-3], [100.0, 100.0]).tolist()
    [False, True]
    """
    return np.asarray(growth) > GROWTH_TOL * np.maximum(np.asarray(scale, dtype=float), 1.0)


def outside_unit_circle(rho, tol: float = RHO_TOL) -> np.ndarray:
    """Unstable points of a Floquet scan: ``rho > 1 + tol``."""
    return np.asarray(rho) > 1.0 + tol


def intervals_from_mask(grid: np.ndarray, bad: np.ndarray, refine) -> list[tuple[float, float]]:
    """Unstable intervals from a scan: runs of ``bad`` grid points, each inner boundary
    located by ``refine(stable_side, unstable_side)`` (or the reverse), range ends kept.

    Examples
    --------
    >>> intervals_from_mask(np.arange(6.0), np.array([0, 1, 1, 0, 0, 1], bool), lambda a, b: 0.5 * (a + b))
    [(0.5, 2.5), (4.5, 5.0)]
    """
    intervals = []
    i = 0
    while i < grid.size:
        if not bad[i]:
            i += 1
            continue
        j = i
        while j + 1 < grid.size and bad[j + 1]:
            j += 1
        a = grid[i] if i == 0 else refine(grid[i - 1], grid[i])
        b = grid[j] if j == grid.size - 1 else refine(grid[j], grid[j + 1])
        intervals.append((float(a), float(b)))
        i = j + 1
    return intervals


def boundary(indicator, a: float, b: float, rtol: float) -> float:
    """Where the signed ``indicator`` (positive: unstable) changes sign in [a, b], by Brent's method to
    ``rtol`` relative; the midpoint where both ends have one sign (the scan saw a change the
    indicator does not show), ``a`` where it is exactly zero there.
    """
    fa, fb = indicator(a), indicator(b)
    if fa == 0.0:
        return a
    if np.sign(fa) == np.sign(fb):
        return 0.5 * (a + b)
    # scipy.optimize (a quarter of a second to import) where a boundary is refined, not with every analysis
    from scipy.optimize import brentq

    return brentq(indicator, a, b, xtol=rtol * max(abs(b), 1.0), rtol=4 * np.finfo(float).eps, maxiter=200)


def boundaries(indicators, cells, rtol: float, points: int = 1) -> list[float]:
    """Where the signed indicator changes sign in each of ``cells`` (``(a, b, f(a), f(b))``, the ends' values known),
    all cells at once: the batched counterpart of :func:`boundary`, to the same tolerance, for an indicator whose
    evaluations cost most one at a time (``indicators(speeds) -> values`` evaluates a batch together: a Floquet
    scan's multipliers run its speeds in parallel).

    Each round puts ``points`` equally spaced speeds in every cell still wider than ``2 xtol`` (``xtol = rtol
    max(|b|, 1)``, :func:`boundary`'s), one batch for all cells, and keeps the part where the sign changes; the
    result is that part's midpoint, within ``xtol`` of the sign change.  As :func:`boundary`: the midpoint where
    both ends have one sign, an end where the indicator is exactly zero there.

    Examples
    --------
    >>> f = lambda x: np.asarray(x) ** 2 - 2.0
    >>> [round(x, 6) for x in boundaries(f, [(1.0, 2.0, -1.0, 2.0), (-2.0, -1.0, 2.0, -1.0)], 1e-9)]
    [1.414214, -1.414214]
    """
    out: list[float] = []
    live: list[tuple[int, list[float]]] = []  # (cell, [a, b, f(a), f(b), xtol]) of each cell still to narrow
    for k, (a, b, fa, fb) in enumerate(cells):
        a, b, fa, fb = float(a), float(b), float(fa), float(fb)
        if fa == 0.0:
            out.append(a)
        elif fb == 0.0:
            out.append(b)
        elif np.sign(fa) == np.sign(fb):
            out.append(0.5 * (a + b))
        else:
            out.append(np.nan)
            live.append((k, [a, b, fa, fb, rtol * max(abs(b), 1.0)]))
    frac = np.arange(1, points + 1) / (points + 1)
    while True:
        for k, c in live:
            if abs(c[1] - c[0]) <= 2.0 * c[4]:
                out[k] = float(0.5 * (c[0] + c[1]))
        live = [(k, c) for k, c in live if abs(c[1] - c[0]) > 2.0 * c[4]]
        if not live:
            return out
        at = np.concatenate([c[0] + frac * (c[1] - c[0]) for _, c in live])
        vals = np.asarray(indicators(at), dtype=float).reshape(len(live), points)
        for (_, c), x, v in zip(live, at.reshape(len(live), points), vals):
            xs, fs = np.concatenate([[c[0]], x, [c[1]]]), np.concatenate([[c[2]], v, [c[3]]])
            if np.any(fs == 0.0):  # exactly on it
                c[0] = c[1] = float(xs[int(np.flatnonzero(fs == 0.0)[0])])
                continue
            j = int(np.flatnonzero(np.sign(fs[1:]) != np.sign(fs[:-1]))[0])
            c[:4] = [float(xs[j]), float(xs[j + 1]), float(fs[j]), float(fs[j + 1])]
