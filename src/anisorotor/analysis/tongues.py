"""No tongue or gap missed silently: a Floquet scan refined where the multiplier structure changes.

A periodic rotor's stability changes only where its characteristic multipliers
change structure.  For an undamped (Hamiltonian) rotor the multipliers of a stable
speed lie on the unit circle and leave it only where two of them collide (at
``+1``, at ``-1``, or a complex pair): an instability tongue opens there.  Inside
a tongue the unstable multiplier moves continuously; its argument is ``0`` in a
``+1`` tongue, ``pi`` in a ``-1`` tongue and in between in a combination tongue.
So a grid cell ``[a, b]`` (two neighbouring speeds) may hide a gap or a region only
if the multipliers at its ends show one of these (:func:`cell_flags`):
1. the classification flips (stable/unstable), or the number of multipliers
   outside the circle (``|mu| > 1 + tol``) changes;
2. both ends unstable, but the dominant multiplier changes type (real positive,
   real negative, complex) or its argument jumps by more than :data:`ARG_JUMP`;
   or the spectral radius has a local minimum inside an unstable run (two tongues
   of one type meeting at a gap);
3. both ends not unstable, and two multipliers near the circle could have met
   inside the cell: matched optimally, with moves ``d_j, d_k`` and distances
   ``g_a, g_b`` at the two ends, ``KAPPA (d_j + d_k) >= g_a + g_b`` (each path at
   most ``KAPPA`` times its chord: a multiplier's path at the scale of a cell is
   nearly straight); or one that is not on the circle at both ends could reach it
   alone (``KAPPA d >= (1 + tol - |mu_a|) + (1 + tol - |mu_b|)``); or a multiplier
   moved more than :data:`MAX_MOVE` (too far to be tracked: the cell is too coarse);
4. a multiplier's distance to its nearest neighbour on the circle has a local
   minimum at a point, smaller than ``KAPPA`` times its moves in the two cells
   beside it: the pair may have passed each other there (two endpoints cannot
   tell passing from bouncing back; the optimal matching always picks the latter).

Flagged cells are bisected (all of them in one batch per round) until they are
certified or no wider than the target ``resolution``.  The guarantee reported with
the result: a stable gap or unstable region wider than the widest cell left
flagged (at most the target) is not missed, under the smoothness assumption of
test 3.  On flexible3-mu03 over [26.13, 261.28] rad/s the stable
gap at 94.33-94.76 rad/s, missed by the plain 401-point grid, is found this way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from anisorotor.numerics.scanning import RHO_TOL, outside_unit_circle

__all__ = ["RESOLUTION", "KAPPA", "ARG_JUMP", "MAX_MOVE", "RefinedScan", "refine_scan", "cell_flags"]

#: default target resolution of a Floquet scan, in units of omega_1 (first natural frequency at rest)
RESOLUTION = 1e-3
#: a multiplier's path inside a cell is at most this many times its chord (the smoothness assumption)
KAPPA = 2.0
#: largest change (rad) of the dominant multiplier's argument between two unstable points of one tongue
ARG_JUMP = 0.3
#: largest move of a multiplier (on the unit circle: about its angle, rad) that can be tracked across a cell
MAX_MOVE = 0.5
#: multipliers this close to the unit circle take part in the collision test
_NEAR = 0.05
#: most evaluations the refinement may add, as a multiple of the grid
MAX_FACTOR = 40


def _kind(mu_dom):
    """Type of the dominant multiplier: 0 real positive, 1 real negative, 2 complex."""
    real = np.abs(mu_dom.imag) <= 1e-9 * np.abs(mu_dom)
    return np.where(real, np.where(mu_dom.real > 0, 0, 1), 2)


def _dominant(mu):
    idx = np.argmax(np.abs(mu), axis=-1)
    return np.take_along_axis(mu, idx[..., None], axis=-1)[..., 0]


def _aligned(mu):
    """The multipliers relabelled along the scan: each point's matched optimally to the previous one's."""
    # scipy.optimize (a quarter of a second to import) where it is used, not at every import of the analyses
    from scipy.optimize import linear_sum_assignment

    out = mu.copy()
    for i in range(1, mu.shape[0]):
        _, j = linear_sum_assignment(np.abs(out[i - 1][:, None] - mu[i][None, :]))
        out[i] = mu[i][j]
    return out


def _nearest(a, tol):
    """Distance of each multiplier to its nearest neighbour among those near the circle (inf: not near)."""
    near = np.abs(np.abs(a) - 1.0) <= _NEAR
    d = np.abs(a[:, :, None] - a[:, None, :])
    d[~(near[:, :, None] & near[:, None, :])] = np.inf
    idx = np.arange(a.shape[1])
    d[:, idx, idx] = np.inf
    return d.min(axis=2)


def _collision_possible(a, b, tol):
    """Test 3 of the module notes for cells with multipliers ``a``, ``b`` (C, N) at their ends, matched: (C,)."""
    move = np.abs(a - b)
    if move.shape[-1] == 0:
        return np.zeros(move.shape[0], bool)
    ra, rb = np.abs(a), np.abs(b)
    on_circle = (np.abs(ra - 1.0) <= tol) & (np.abs(rb - 1.0) <= tol)
    lone = ~on_circle & (KAPPA * move >= (1.0 + tol - ra) + (1.0 + tol - rb))
    near = (np.abs(ra - 1.0) <= _NEAR) | (np.abs(rb - 1.0) <= _NEAR)
    ga = np.abs(a[:, :, None] - a[:, None, :])
    gb = np.abs(b[:, :, None] - b[:, None, :])
    hit = KAPPA * (move[:, :, None] + move[:, None, :]) >= ga + gb  # two near the circle could have met
    hit &= near[:, :, None] & near[:, None, :]
    idx = np.arange(move.shape[1])
    hit[:, idx, idx] = False
    return (move.max(axis=1) > MAX_MOVE) | lone.any(axis=1) | hit.any(axis=(1, 2))


def cell_flags(mu, tol: float = RHO_TOL) -> np.ndarray:
    """Which cells between consecutive points may hide a change of stability (module notes).

    Parameters
    ----------
    mu : ndarray (S, N) complex
        The multipliers at ``S`` ascending speeds.
    tol : float
        Tolerance on the spectral radius (unstable: ``rho > 1 + tol``).

    Returns
    -------
    ndarray (S - 1,) of bool

    Examples
    --------
    Two multipliers on the unit circle far apart, then passing each other (they may have collided):

    >>> z = lambda a: np.exp(1j * np.array(a))
    >>> mu = np.array([z([0.5, -0.5, 1.5, -1.5]), z([0.6, -0.6, 1.4, -1.4]), z([1.1, -1.1, 0.9, -0.9])])
    >>> cell_flags(mu).tolist()
    [False, True]
    """
    mu = np.asarray(mu, dtype=complex)
    rho = np.abs(mu).max(axis=1)
    bad = outside_unit_circle(rho, tol)
    n_out = outside_unit_circle(np.abs(mu), tol).sum(axis=1)
    dom = _dominant(mu)
    kind = _kind(dom)
    arg = np.abs(np.angle(dom))
    flags = (bad[1:] != bad[:-1]) | (n_out[1:] != n_out[:-1])
    both = bad[1:] & bad[:-1]
    flags |= both & ((kind[1:] != kind[:-1]) | (np.abs(arg[1:] - arg[:-1]) > ARG_JUMP))
    # a local minimum of rho inside an unstable run: two tongues may meet at a gap there
    if mu.shape[0] >= 3:
        dip = bad[1:-1] & bad[:-2] & bad[2:] & (rho[1:-1] < rho[:-2]) & (rho[1:-1] < rho[2:])
        k = np.flatnonzero(dip) + 1
        flags[k - 1] = True
        flags[k] = True
    al = _aligned(mu)
    calm = ~bad[1:] & ~bad[:-1]
    c = np.flatnonzero(~flags & calm)
    flags[c] = _collision_possible(al[c], al[c + 1], tol)
    if mu.shape[0] >= 3:  # the endpoints of two cells cannot tell passing from bouncing: a pair's closest approach
        nn = _nearest(al, tol)
        move = np.abs(np.diff(al, axis=0))
        mid = nn[1:-1]
        closest = (mid < nn[:-2]) & (mid < nn[2:]) & (mid <= KAPPA * (move[:-1] + move[1:]))
        k = np.flatnonzero(closest.any(axis=1) & calm[:-1] & calm[1:]) + 1
        flags[k - 1] = True
        flags[k] = True
    return flags


#: a round of the refinement that reports its progress is evaluated in pieces of at least this many speeds
PIECE = 32


def _told(multipliers, speeds, tell):
    """``multipliers(speeds)`` in pieces of at least :data:`PIECE` (at most 20), ``tell(k)`` before each piece with
    the ``k`` speeds done: a long round says how far it is (a scan's grid comes in pieces too).  A monodromy's or
    Hill's multipliers at a speed are that speed's alone; a reduced analysis starts each piece's basis at the
    level the speeds before needed, as it does for the grid's pieces.
    """
    size = max(PIECE, -(-speeds.size // 20))
    out = []
    for k in range(0, speeds.size, size):
        tell(k)
        out.append(np.asarray(multipliers(speeds[k:k + size]), dtype=complex))
    return np.concatenate(out) if out else np.asarray(multipliers(speeds), dtype=complex)


@dataclass
class RefinedScan:
    """A scan refined where the multiplier structure changes.

    Attributes
    ----------
    speeds : ndarray (S,)
        All evaluated speeds, ascending (the grid and the points added).
    multipliers : ndarray (S, N)
    grid_points : int
        Points of the initial grid.
    resolution : float
        Guaranteed resolution (speed units): no gap or region wider than this is missed
        (the widest cell left flagged; 0 where every cell was certified).
    target : float
        The requested resolution.
    flagged : ndarray (F, 2)
        The cells left flagged (each no wider than ``resolution``).
    """

    speeds: np.ndarray
    multipliers: np.ndarray
    grid_points: int
    resolution: float
    target: float
    flagged: np.ndarray

    @property
    def spectral_radius(self) -> np.ndarray:
        return np.abs(self.multipliers).max(axis=1)

    def summary(self) -> dict:
        return {"grid_points": int(self.grid_points), "points": int(self.speeds.size),
                "resolution": float(self.resolution), "target_resolution": float(self.target),
                "flagged_cells": int(len(self.flagged))}


def refine_scan(multipliers, grid, target: float, tol: float = RHO_TOL, max_points: int | None = None,
                mu=None, progress=None) -> RefinedScan:
    """Evaluate ``multipliers(speeds) -> (S, N)`` on ``grid`` and bisect every flagged cell wider than
    ``target`` (all of them in one batch per round), until none is left or ``max_points`` are added.

    ``progress(evaluated, expected)`` is told before each round: the speeds evaluated so far and the count
    expected in all, each flagged cell adding one point a halving down to the target (a boundary's path; the
    count grows where both halves stay flagged), at most the grid and ``max_points``.

    Examples
    --------
    A stable gap of width 0.02 between two tongues, invisible on a grid of spacing 0.1:

    >>> def mult(w):  # one multiplier pair: a +1 tongue on [0.3, 0.55], a complex tongue on [0.57, 0.9]
    ...     w = np.asarray(w)
    ...     r = 1 + np.where((w > 0.3) & (w < 0.55), 0.1, np.where((w > 0.57) & (w < 0.9), 0.05, 0.0))
    ...     ang = np.where((w > 0.3) & (w < 0.55), 0.0, 0.2)
    ...     m = r * np.exp(1j * ang)
    ...     return np.stack([m, np.conj(m), 1 / m, 1 / np.conj(m)], axis=1)
    >>> scan = refine_scan(mult, np.linspace(0.0, 1.0, 11), 1e-3)
    >>> bad = scan.spectral_radius > 1 + 1e-6
    >>> int(np.sum(np.diff(bad.astype(int)) != 0))  # four boundaries: two regions and the gap
    4
    """
    grid = np.asarray(grid, dtype=float)
    speeds = grid.copy()
    mu = np.asarray(multipliers(speeds) if mu is None else mu, dtype=complex)
    budget = MAX_FACTOR * grid.size if max_points is None else int(max_points)
    added = 0
    while True:
        flags = cell_flags(mu, tol)
        width = np.diff(speeds)
        todo = np.flatnonzero(flags & (width > target))
        if todo.size == 0 or added >= budget:
            break
        todo = todo[: budget - added]
        mid = 0.5 * (speeds[todo] + speeds[todo + 1])
        if progress is None:
            mu_mid = np.asarray(multipliers(mid), dtype=complex)
        else:
            halvings = np.ceil(np.log2(width[todo] / target)).astype(int).sum()
            done, expected = speeds.size, min(speeds.size + int(halvings), grid.size + budget)
            mu_mid = _told(multipliers, mid, lambda k, done=done, expected=expected: progress(done + k, expected))
        speeds = np.insert(speeds, todo + 1, mid)
        mu = np.insert(mu, todo + 1, mu_mid, axis=0)
        added += mid.size
    left = np.flatnonzero(flags)
    cells = np.stack([speeds[left], speeds[left + 1]], axis=1) if left.size else np.zeros((0, 2))
    res = float(np.max(cells[:, 1] - cells[:, 0])) if left.size else 0.0
    return RefinedScan(speeds, mu, int(grid.size), res, float(target), cells)
