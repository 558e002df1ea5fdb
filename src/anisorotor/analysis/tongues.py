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
3. both ends not unstable, and, with the multipliers followed along the scan by their Floquet exponents
   ``lambda`` (:func:`exponents_along`: ``mu = exp(lambda T)`` turns by ``Im(lambda) dT`` as the period ``T``
   changes with the speed, while ``lambda`` itself hardly moves; a fast mode's multiplier turns by radians
   between neighbouring speeds): two multipliers near the circle could have met inside the cell, their log
   multipliers' difference moving by ``r`` and the multipliers ``g_a, g_b`` apart at the two ends,
   ``KAPPA r >= g_a + g_b`` (each path at most ``KAPPA`` times its chord: at the scale of a cell a path is
   nearly straight); or an exponent not on the circle at both ends could reach it alone, moving by ``d``:
   ``KAPPA d >= (e_a - Re lambda_a) + (e_b - Re lambda_b)`` with ``e = log(1 + tol) / T``; or a near
   multiplier's exponent moved more than :data:`MAX_MOVE` ``/ T`` (too far to be followed: the cell is too
   coarse).  Without the periods (a bare :func:`cell_flags`) ``T`` is taken as 1 and ``lambda = log mu``;
4. a pair's distance, both near the circle, has a local minimum at a point, smaller than ``KAPPA`` times
   its difference's moves in the two cells beside it: the pair may have passed each other there (two
   endpoints cannot tell passing from bouncing back; the optimal matching always picks the latter).

A reduced scan's multipliers hold its left-out modes as one-mode estimates: they take part in tests 1 and 2, not in
3 and 4 (the reduced equations leave them uncoupled, so no finer cell could show their collision; the reduction's
estimate answers for them), and the reduced equations' own multipliers are followed along each stretch of one
basis, a cell where the basis changes flagged (:func:`cell_flags`).

Flagged cells are bisected (all of them in one batch per round) until they are
certified or no wider than the target ``resolution``.  The guarantee reported with
the result: a stable gap or unstable region wider than the widest cell left
flagged (at most the target) is not missed, under the smoothness assumption of
test 3.  On flexible3-mu03 over [26.13, 261.28] rad/s the stable
gap at 94.33-94.76 rad/s, missed by the plain 401-point grid, is found this way.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from anisorotor.analysis.krein import KREIN_MIN
from anisorotor.numerics.scanning import RHO_TOL, outside_unit_circle

__all__ = ["RESOLUTION", "KAPPA", "ARG_JUMP", "MAX_MOVE", "RefinedScan", "refine_scan", "cell_flags",
           "exponents_along", "spectra", "joined"]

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


def _log(mu):
    """Principal logarithms of the multipliers (a zero multiplier at a finite, very negative real part)."""
    return np.log(np.maximum(np.abs(mu), 1e-300)) + 1j * np.angle(mu)


def exponents_along(mu, periods, anchor=None):
    """The Floquet exponents along a scan, unwrapped, and the multipliers relabelled with them.

    ``mu`` (S, N) at ascending speeds whose periods (in time) are ``periods`` (S,).  A multiplier gives its
    exponent ``log(mu) / T`` only modulo the base frequency ``2 pi i / T``; each point's exponents are taken in
    the copies nearest the previous point's and matched to them optimally (the exponents move smoothly with the
    speed, while ``mu = exp(lambda T)`` turns by ``Im(lambda) dT`` as the period changes: a fast mode's
    multiplier turns by radians between neighbouring speeds).  The first point's are matched the same way to
    ``anchor`` (N,), estimates of the exponents there (the phase-mean equations' eigenvalues; they need to be
    right to within half the base frequency), and without an anchor are its principal logarithms.  The
    columns come in the anchor's order (the first point's without one).

    Returns
    -------
    lam : ndarray (S, N) complex
        The exponents (1/time), each column one multiplier followed along the scan.
    order : ndarray (S, N) int
        Where each column's multiplier is in each point's ``mu``: ``take_along_axis(mu, order, 1)`` is
        ``exp(lam T)``.

    Examples
    --------
    A mode of 100 rad/s damped at 0.1/s, seen at periods 0.30 and 0.31 s: its multiplier turns by a radian,
    its exponent stays.

    >>> lam0 = -0.1 + 100j
    >>> T = np.array([0.30, 0.31])
    >>> mu = np.exp(np.array([lam0, np.conj(lam0)])[None, :] * T[:, None])
    >>> lam, order = exponents_along(mu, T, anchor=np.array([-0.1 + 99j, -0.1 - 99j]))
    >>> np.allclose(lam, [lam0, np.conj(lam0)])
    True
    """
    # scipy.optimize (a quarter of a second to import) where it is used, not at every import of the analyses
    from scipy.optimize import linear_sum_assignment

    periods = np.asarray(periods, dtype=float)
    base = 2.0 * np.pi / periods
    logs = _log(mu) / periods[:, None]
    lam, order = np.empty_like(logs), np.empty(logs.shape, dtype=int)
    prev = logs[0] if anchor is None else np.asarray(anchor, dtype=complex)
    rows = np.arange(logs.shape[1])
    for i in range(mu.shape[0]):
        copies = logs[i] + (1j * base[i]) * np.rint((prev.imag[:, None] - logs[i].imag) / base[i])
        j = linear_sum_assignment(np.abs(prev[:, None] - copies))[1]
        prev = copies[rows, j]
        lam[i], order[i] = prev, j
    return lam, order


def _pair_gaps(mu):
    """Distances (S, N, N) between the multipliers of each point that are near the unit circle (inf otherwise)."""
    near = np.abs(np.abs(mu) - 1.0) <= _NEAR
    d = np.abs(mu[:, :, None] - mu[:, None, :])
    d[~(near[:, :, None] & near[:, None, :])] = np.inf
    idx = np.arange(mu.shape[1])
    d[:, idx, idx] = np.inf
    return d


def _definite(kappa, mu, tol):
    """The Krein signature (S, N) as +-1 where it is definite on the unit circle, 0 where not."""
    on = np.abs(np.abs(mu) - 1.0) <= tol
    return np.where(on & (np.abs(np.nan_to_num(kappa)) >= KREIN_MIN), np.sign(np.nan_to_num(kappa)), 0.0)


def _same_sign(sign):
    """(S, N, N): pairs of the same definite signature at each point."""
    return (sign[:, :, None] == sign[:, None, :]) & (sign[:, :, None] != 0)


def _collision_possible(lam, periods, mu, tol, sign=None):
    """Test 3 of the module notes for the cells between consecutive points of ``lam, mu`` (S, N), followed
    along the scan (:func:`exponents_along`), at ``periods`` (S,): (S - 1,).  ``sign`` (S, N): definite Krein
    signatures (:func:`_definite`), whose equal pairs at both ends are left out.
    """
    if mu.shape[-1] == 0:
        return np.zeros(mu.shape[0] - 1, bool)
    move = np.abs(np.diff(lam, axis=0))  # of each exponent (1/time)
    edge = np.log1p(tol) / periods  # Re(lambda) of a multiplier of modulus 1 + tol
    ra, rb = np.abs(mu[:-1]), np.abs(mu[1:])
    on_circle = (np.abs(ra - 1.0) <= tol) & (np.abs(rb - 1.0) <= tol)
    lone = ~on_circle & (KAPPA * move >= (edge[:-1, None] - lam[:-1].real) + (edge[1:, None] - lam[1:].real))
    near = (np.abs(ra - 1.0) <= _NEAR) | (np.abs(rb - 1.0) <= _NEAR)
    # tracked in exponent space: a move of a near multiplier's exponent of more than MAX_MOVE / T is too far
    far = (near & (move * np.maximum(periods[:-1], periods[1:])[:, None] > MAX_MOVE)).any(axis=1)
    # two near the circle meet where their log multipliers differ by 2 pi i k: the difference moves with the
    # exponents and with the period (a combination resonance is crossed as the speed changes)
    # pairs of the multipliers near the circle somewhere only, a block of cells at a time (a reduced 200-element
    # rotor has 848 near the circle: its (S, N, N) pairs would be gigabytes)
    c = np.flatnonzero(near.any(axis=0))
    hit = np.zeros(mu.shape[0] - 1, bool)
    idx = np.arange(c.size)
    for s0, s1 in _blocks(mu.shape[0] - 1, c.size):
        rel = _pair_moves(lam[s0:s1 + 1, c], periods[s0:s1 + 1])
        gaps = np.abs(mu[s0:s1 + 1, c, None] - mu[s0:s1 + 1, None, c])
        met = KAPPA * rel >= gaps[:-1] + gaps[1:]
        met &= near[s0:s1, c, None] & near[s0:s1, None, c]
        if sign is not None:
            same = _same_sign(sign[s0:s1 + 1, c])
            met &= ~(same[:-1] & same[1:])
        met[:, idx, idx] = False
        hit[s0:s1] = met.any(axis=(1, 2))
    return far | lone.any(axis=1) | hit


def _closest_approach(lam, periods, mu, sign=None):
    """Test 4 of the module notes at the inner points of ``lam, mu`` (S, N), followed along the scan: (S - 2,).
    ``sign`` as for :func:`_collision_possible` (a pair of one definite signature at the three points cannot
    have collided).
    """
    c = np.flatnonzero((np.abs(np.abs(mu) - 1.0) <= _NEAR).any(axis=0))  # only these have a pair near
    out = np.zeros(mu.shape[0] - 2, bool)
    for s0, s1 in _blocks(mu.shape[0] - 2, c.size):  # inner points s0 + 1 .. s1, with a neighbour each side
        gaps = _pair_gaps(mu[s0:s1 + 2, c])
        rel = _pair_moves(lam[s0:s1 + 2, c], periods[s0:s1 + 2])
        if sign is not None:
            same = _same_sign(sign[s0:s1 + 2, c])
            rel = np.where(same[:-1] & same[1:], 0.0, rel)
        mid = gaps[1:-1]
        out[s0:s1] = ((mid < gaps[:-2]) & (mid < gaps[2:]) & (mid <= KAPPA * (rel[:-1] + rel[1:]))).any(axis=(1, 2))
    return out


#: pairs (cells x multipliers^2) the pair tests hold at once
_PAIR_BLOCK = 1 << 22


def _blocks(cells: int, n: int):
    """``(s0, s1)`` ranges of cells whose pair arrays hold about :data:`_PAIR_BLOCK` elements."""
    step = max(1, _PAIR_BLOCK // max(n * n, 1))
    return [(s0, min(cells, s0 + step)) for s0 in range(0, cells, step)]


def _pair_moves(lam, periods):
    """How far each pair's difference of log multipliers ``lam T`` moves across each cell: (S - 1, N, N)."""
    x = np.diff(lam * periods[:, None], axis=0)
    return np.abs(x[:, :, None] - x[:, None, :])


def cell_flags(mu, tol: float = RHO_TOL, periods=None, anchor=None, krein=None, estimated=None) -> np.ndarray:
    """Which cells between consecutive points may hide a change of stability (module notes).

    Parameters
    ----------
    mu : ndarray (S, N) complex
        The multipliers at ``S`` ascending speeds.
    tol : float
        Tolerance on the spectral radius (unstable: ``rho > 1 + tol``).
    periods : ndarray (S,), optional
        The periods (in time) at the speeds: tests 3 and 4 then follow the Floquet exponents
        (:func:`exponents_along`), in which a multiplier that only turns as the period changes does not move.
        Without them the period is taken as constant (the exponents are the logarithms of the multipliers).
    anchor : ndarray (N,) complex or callable, optional
        Estimates of the exponents at the first speed (:func:`exponents_along`), or ``anchor(i, count)`` giving the
        estimates of the ``count`` multipliers followed at point ``i`` (``estimated`` needs it: each stretch of one
        basis is followed from its first point, on the estimates of that basis's own exponents).
    krein : ndarray (S, N), optional
        The multipliers' normalised Krein signatures (:mod:`anisorotor.analysis.krein`; NaN: none): two of the
        same definite signature at both ends of a cell cannot collide into instability, and tests 3 and 4
        leave such pairs out.
    estimated : ndarray (S, N) of bool, optional
        Which multipliers are a reduction's left-out modes' one-mode estimates
        (:class:`~anisorotor.analysis.monodromy.Multipliers`).  They take part in tests 1 and 2 (the spectral
        radius, the count outside the circle), not in tests 3 and 4: the reduced equations leave them uncoupled,
        so a collision of theirs is nothing a finer cell could show (the reduction's estimate answers for them,
        :mod:`anisorotor.analysis.reduced_floquet`), and a fine mesh's fast modes fold onto the circle by the
        hundred, too many to follow.  The rest are followed along each stretch of points with as many of them
        (one basis), from ``anchor`` at its first point; a cell between two stretches (the basis changed) is
        flagged.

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
    periods = np.ones(mu.shape[0]) if periods is None else np.asarray(periods, dtype=float)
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
    calm = ~bad[1:] & ~bad[:-1]
    if mu.shape[0] < 2 or not calm.any():
        return flags
    if estimated is None or not np.any(estimated):
        first = anchor(0, mu.shape[1]) if callable(anchor) else anchor
        return flags | _followed(mu, periods, first, tol, calm, krein)
    return flags | _stretches(mu, periods, anchor, tol, calm, krein, ~np.asarray(estimated, dtype=bool))


def _stretches(mu, periods, anchor, tol, calm, krein, computed) -> np.ndarray:
    """Tests 3 and 4 on the ``computed`` multipliers (S, N) of ``mu``, along each stretch of points with as many of
    them (one basis), each followed from its own first point (:func:`cell_flags`); a cell between two stretches is
    flagged: (S - 1,).
    """
    count = computed.sum(axis=1)
    flags = calm & (count[1:] != count[:-1])  # the basis changed
    edges = np.flatnonzero(np.diff(count)) + 1
    for r0, r1 in zip(np.concatenate([[0], edges]), np.concatenate([edges, [mu.shape[0]]])):
        if r1 - r0 < 2 or count[r0] == 0:
            continue
        shape, sel = (r1 - r0, count[r0]), computed[r0:r1]
        part = mu[r0:r1][sel].reshape(shape)  # by descending modulus, as ``mu``
        signs = None if krein is None else np.asarray(krein)[r0:r1][sel].reshape(shape)
        est = anchor(r0, count[r0]) if callable(anchor) else (anchor if r0 == 0 else None)
        first = None if est is None else _anchored(part[0], periods[r0], est)
        flags[r0:r1 - 1] |= _followed(part, periods[r0:r1], first, tol, calm[r0:r1 - 1], signs)
    return flags


def _anchored(mu0, period, est) -> np.ndarray:
    """The exponents (M,) of the multipliers ``mu0`` (M,) at one point of ``period``, each in the copy (modulo
    ``2 pi i / period``) that the optimal matching to the estimates ``est`` (M,) puts it nearest.
    """
    from scipy.optimize import linear_sum_assignment

    base = 2.0 * np.pi / period
    logs = _log(mu0) / period
    est = np.asarray(est, dtype=complex)
    copies = logs[None, :] + (1j * base) * np.rint((est.imag[:, None] - logs.imag[None, :]) / base)
    r, c = linear_sum_assignment(np.abs(est[:, None] - copies))
    out = np.empty(mu0.size, complex)
    out[c] = copies[r, c]
    return out


def _followed(mu, periods, anchor, tol, calm, krein=None) -> np.ndarray:
    """Tests 3 and 4 of the module notes on the multipliers ``mu`` (S, N) followed along the scan from ``anchor``
    (:func:`exponents_along`), for the cells ``calm`` (S - 1,) (neither end unstable): (S - 1,).
    """
    lam, order = exponents_along(mu, periods, anchor)
    al = np.take_along_axis(mu, order, axis=1)
    sign = None
    if krein is not None:
        sign = _definite(np.take_along_axis(np.asarray(krein, dtype=float), order, axis=1), al, tol)
    flags = calm & _collision_possible(lam, periods, al, tol, sign)
    if mu.shape[0] >= 3:  # the endpoints of two cells cannot tell passing from bouncing: a pair's closest approach
        k = np.flatnonzero(_closest_approach(lam, periods, al, sign) & calm[:-1] & calm[1:]) + 1
        flags[k - 1] = True
        flags[k] = True
    return flags


#: a round of the refinement that reports its progress is evaluated in pieces of at least this many speeds
PIECE = 32


def spectra(found):
    """``(values (S, N), krein (S, N) or None, estimated (S, N) or None)`` of what a scan's ``multipliers`` gives: an
    array of multipliers, an object with ``values``, ``krein`` and ``estimated`` (a
    :class:`~anisorotor.analysis.monodromy.Multipliers`), or such a triple itself.
    """
    if hasattr(found, "values"):
        return (np.asarray(found.values, dtype=complex), getattr(found, "krein", None),
                getattr(found, "estimated", None))
    if isinstance(found, tuple):  # already read (:func:`joined`)
        return found
    return np.asarray(found, dtype=complex), None, None


def _told_at(progress, done, expected, k):
    """``progress`` told ``k`` speeds into a round that started at ``done`` of ``expected``."""
    progress(done + k, expected)


def joined(parts):
    """The spectra of consecutive batches of speeds, as one (:func:`spectra`)."""
    values = np.concatenate([v for v, _, _ in parts])
    krein = None if any(k is None for _, k, _ in parts) else np.concatenate([k for _, k, _ in parts])
    if all(e is None for _, _, e in parts):
        return values, krein, None
    return values, krein, np.concatenate([np.zeros(v.shape, bool) if e is None else e for v, _, e in parts])


def _told(multipliers, speeds, tell):
    """``multipliers(speeds)`` in pieces of at least :data:`PIECE` (at most 20), ``tell(k)`` before each piece with
    the ``k`` speeds done: a long round says how far it is (a scan's grid comes in pieces too).  A monodromy's or
    Hill's multipliers at a speed are that speed's alone; a reduced analysis starts each speed's basis at the
    level the speeds near it needed, as it does for the grid's pieces.  Returns :func:`spectra`.
    """
    size = max(PIECE, -(-speeds.size // 20))
    out = []
    for k in range(0, speeds.size, size):
        tell(k)
        out.append(spectra(multipliers(speeds[k:k + size])))
    return joined(out) if out else spectra(multipliers(speeds))


def _estimates_at(estimates, speeds, i: int, count: int):
    """``estimates(speed, count)`` at point ``i`` of ``speeds`` (what :func:`cell_flags` asks of a callable anchor)."""
    return estimates(float(speeds[i]), int(count))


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
                mu=None, progress=None, phase_period: float | None = None, anchor=None) -> RefinedScan:
    """Evaluate ``multipliers(speeds) -> (S, N)`` on ``grid`` and bisect every flagged cell wider than
    ``target`` (all of them in one batch per round), until none is left or ``max_points`` are added.
    ``multipliers`` (and ``mu``, the grid's where known) may give objects with ``values``, ``krein`` and
    ``estimated`` instead (:func:`spectra`): the Krein signatures then take part in the tests, and a reduction's
    left-out modes' estimates are not followed (:func:`cell_flags`).

    ``phase_period`` (the equations' period in the phase ``phi = Omega t``: the period in time is
    ``phase_period / speed``) and ``anchor``, estimates of the exponents at the grid's first speed, or a function
    of the speed and, optionally, the count of multipliers they are for, giving them there (a reduced scan's
    basis can change along it: each stretch is followed on its own basis's estimates): the cells are
    tested on the Floquet exponents (:func:`cell_flags`); without them on the multipliers' logarithms.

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
    mu, krein, estimated = spectra(multipliers(speeds) if mu is None else mu)
    budget = MAX_FACTOR * grid.size if max_points is None else int(max_points)
    estimates = functools.lru_cache(maxsize=None)(anchor) if callable(anchor) else None  # a stretch's first speed
    added = 0
    while True:
        periods = None if phase_period is None else phase_period / speeds
        at = anchor if estimates is None else functools.partial(_estimates_at, estimates, speeds)
        flags = cell_flags(mu, tol, periods, at, krein, estimated)
        width = np.diff(speeds)
        todo = np.flatnonzero(flags & (width > target))
        if todo.size == 0 or added >= budget:
            break
        todo = todo[: budget - added]
        mid = 0.5 * (speeds[todo] + speeds[todo + 1])
        if progress is None:
            mu_mid, k_mid, e_mid = spectra(multipliers(mid))
        else:
            halvings = np.ceil(np.log2(width[todo] / target)).astype(int).sum()
            done, expected = speeds.size, min(speeds.size + int(halvings), grid.size + budget)
            told = functools.partial(_told_at, progress, done, expected)
            mu_mid, k_mid, e_mid = _told(multipliers, mid, told)
        if estimated is not None or e_mid is not None:  # before ``mu`` grows: a grid without estimates is all False
            estimated = np.insert(np.zeros(mu.shape, bool) if estimated is None else estimated, todo + 1,
                                  False if e_mid is None else e_mid, axis=0)
        speeds = np.insert(speeds, todo + 1, mid)
        mu = np.insert(mu, todo + 1, mu_mid, axis=0)
        krein = None if krein is None or k_mid is None else np.insert(krein, todo + 1, k_mid, axis=0)
        added += mid.size
    left = np.flatnonzero(flags)
    cells = np.stack([speeds[left], speeds[left + 1]], axis=1) if left.size else np.zeros((0, 2))
    res = float(np.max(cells[:, 1] - cells[:, 0])) if left.size else 0.0
    return RefinedScan(speeds, mu, int(grid.size), res, float(target), cells)
