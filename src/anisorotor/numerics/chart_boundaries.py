"""Stability charts from their boundaries, not their cells.

A chart row (one parameter value, the rotor time-invariant) is unstable at a speed
``Omega`` where ``max Re(lambda) > GROWTH_TOL max(|lambda|_max, 1)``
(:func:`anisorotor.numerics.scanning.growing`).  Its classification changes only where

* a real eigenvalue crosses zero: ``det C(Omega) = 0`` with
  ``C = K0 + Omega K1 + Omega^2 K2``, a generalized eigenproblem in ``Omega^2``
  (``K1 = 0``) or a quadratic one in ``Omega`` (:func:`divergence_speeds`), solved
  once per row: these boundaries are exact;
* an eigenvalue pair crosses the imaginary axis (flutter; for an undamped rotor
  two eigenvalues on the axis collide and leave it).

So a row is not computed cell by cell.  Where the structure decides (an undamped
gyroscopic rotor, ``M`` and ``K0`` positive definite: ``C`` positive definite is
stable, an odd number of negative eigenvalues of ``C`` unstable; the count at
every speed from one symmetric eigenproblem, Sylvester's law of inertia), no
eigenvalue is computed.  Elsewhere eigenvalues are computed on every
``stride``-th grid point, and at 1, 3, 9, ... grid steps around every divergence
speed and around every boundary predicted from the rows classified before
(:func:`chart_rows`: every 8th row first, then the rows between, each predicting
its boundaries by interpolating its classified neighbours' in the parameter, a
curve found on one side only kept where it is; the prediction is then corrected
on the row's own grid).  Between two computed points with different classes the
grid is bisected (the root finding, to the grid's resolution: the cells are all
the chart needs).  Between two computed points of one class every grid point
takes that class only if no eigenvalue can have crossed inside
(:func:`certified`): each eigenvalue's path is the cubic Hermite interpolant of
its values and derivatives ``d lambda / d Omega = y^H A' x / y^H x`` at the two
ends, trusted to ``_TRUST`` times the larger of its cubic term and a quarter of
its distance from the chord, and

* an undamped (reversible or gyroscopic) rotor, stable at both ends (every
  eigenvalue on the imaginary axis, where a simple one stays): no two paths on
  the axis may come within their trust radii of meeting;
* any rotor, stable at both ends: no eigenvalue may come within its radius of the
  threshold line, and no two damped modes' frequencies may pass each other (their
  real parts can trade places or spike there);
* any rotor, unstable at both ends: one eigenvalue stays beyond it.

A cell that fails is bisected, so every grid point is either computed or inside a
certified cell.  Where roundoff could tip a computed point's class (its growth rate
within a factor 1000 of the threshold, or two eigenvalues nearly equal) it is
classified by the brute force's own route (its state matrix, eigenvalues alone).
So the chart is the brute-force chart, at a cost that grows with the number of
boundaries (and with the stretches the structure does not decide), not with rows x
columns.  The assumption is that of any sampled scan: an eigenvalue's path within
a certified cell stays within its trust radius of its Hermite interpolant (a cell
resolves it).  Each level of rows is one batch of eigenvalues per round.
:class:`BoundaryCurves` links a finished chart's boundaries into curves (births and
ends counted).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from anisorotor.equations import LinearSystem
from anisorotor.numerics.scanning import GROWTH_TOL, growing

__all__ = ["divergence_speeds", "structure", "classify_row", "chart_rows", "RowResult", "BoundaryCurves", "certified",
           "inertia_classes", "STRIDE"]

#: grid points between two computed points of a stretch the structure does not decide (before bisection)
STRIDE = 64
#: the Hermite interpolant is trusted to this many times its deviation from the chord
_TRUST = 2.0
#: around an anchor (a divergence speed, a predicted boundary) points are computed at _GRADE^k grid steps
_GRADE = 3.0
#: a grid point this close (relative) to a divergence speed is computed, not decided by the structure
_ON_ROOT = 1e-7
#: two eigenvalues closer than this (relative to the largest) are near-defective: roundoff decides the class
_CLOSE = 1e-3
#: where the cubic paths are sampled for their minima (t in [0, 1])
_T = np.linspace(0.0, 1.0, 17)
_H = np.stack([2 * _T**3 - 3 * _T**2 + 1, _T**3 - 2 * _T**2 + _T, -2 * _T**3 + 3 * _T**2, _T**3 - _T**2], axis=1)


def divergence_speeds(sys, lo: float = 0.0, hi: float = np.inf) -> np.ndarray:
    """Speeds in [lo, hi] where det C(Omega) = 0 (a real eigenvalue crosses zero).

    ``(K0 + Omega K1 + Omega^2 K2) v = 0``: without ``K1`` a generalized eigenproblem in ``Omega^2``
    (``K0 v = -Omega^2 K2 v``), else a quadratic eigenproblem in Omega through its companion
    linearisation.  Coefficients tabulated over speed, and damped massless bearings (first-order
    states, condensed per phase), give no such polynomial: for them there are none (empty).

    Examples
    --------
    >>> from anisorotor import load_case
    >>> from anisorotor.equations import equations
    >>> [round(float(w), 3) for w in divergence_speeds(equations(load_case("model3")), 0.0, 400.0)]
    [105.95, 138.251]
    """
    if not isinstance(sys, LinearSystem) or sys.is_periodic:
        return np.zeros(0)
    c = _at_rest_phase(sys)
    return _divergence(c["K0"], c["K1"], c["K2"], lo, hi)


def _real(w):
    w = w[np.isfinite(w)]
    return w[np.abs(w.imag) <= 1e-9 * np.maximum(1.0, np.abs(w.real))].real


def _divergence(k0, k1, k2, lo, hi, mu=None):
    """:func:`divergence_speeds` of the stiffness coefficients at one phase (``mu``: a gyroscopic rotor's, see
    :func:`structure`, whose negative values give the roots ``Omega^2 = -1/mu`` at once).
    """
    n = k0.shape[0]
    if mu is not None or not np.any(k1):
        s = -1.0 / mu[mu < 0] if mu is not None else _real(scipy.linalg.eigvals(k0, -k2))
        w = np.sqrt(s[s >= 0.0])
        w = np.concatenate([w, -w[w > 0]])
    else:
        # Fan, Lin and Van Dooren's scaling, Omega = g s, the coefficients over |K0| (1-norms): unscaled, the
        # companion form put the roots of a 124-coordinate shaft (|K0|, |K1|, |K2| = 7e9, 5e2, 15) 3.4e-8
        # relative off, the state matrix's eigenvalue nearest 0 there 2.4e-3 1/s; scaled, 1e-6 1/s
        n0, n2 = np.linalg.norm(k0, 1), np.linalg.norm(k2, 1)
        g, d = (np.sqrt(n0 / n2), n0) if n0 > 0 and n2 > 0 else (1.0, 1.0)
        a = np.block([[np.zeros((n, n)), np.eye(n)], [-k0 / d, -(g / d) * k1]])
        b = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), (g * g / d) * k2]])
        s = scipy.linalg.eigvals(a, b)
        w = _real(g * s[np.isfinite(s)])
    return np.sort(w[(w >= lo) & (w <= hi)])


#: the coefficients a chart row reads (at phase 0)
_COEFS = ("M", "D0", "D1", "K0", "K1", "K2")


def _at_rest_phase(sys) -> dict:
    """``M, D0, D1, K0, K1, K2`` (n, n) of equations at phase 0."""
    if isinstance(sys, LinearSystem):
        return {k: sys.coefficient(k, 0.0) for k in _COEFS}
    pm = sys.at_phase([0.0])
    return {"M": pm.M if pm.M.ndim == 2 else pm.M[0], **{k: getattr(pm, k)[0] for k in _COEFS[1:]}}


def structure(sys) -> tuple[str, np.ndarray | None]:
    """What the equations' structure decides: ``("gyroscopic", mu)``, ``("reversible", None)`` or
    ``("general", None)``.

    Gyroscopic: ``D0 = 0``, ``K1 = 0``, ``D1`` skew, ``M``, ``K0``, ``K2`` symmetric and ``M``, ``K0``
    positive definite; ``mu`` are then the eigenvalues of ``K2 v = mu K0 v``, ascending (``C(Omega)``
    has as many negative eigenvalues as there are ``mu < -1/Omega^2``).  Reversible: no damping at all
    (``D = 0``), or gyroscopic without definite ``K0``: the spectrum is symmetric about the imaginary
    axis, so a simple eigenvalue on it stays there.  General: anything else (damped).

    Examples
    --------
    >>> from anisorotor import load_case
    >>> from anisorotor.equations import equations
    >>> kind, mu = structure(equations(load_case("model3")))
    >>> kind, mu.size
    ('gyroscopic', 4)
    """
    kinds, mu = _structures({k: v[None] for k, v in _at_rest_phase(sys).items()})
    return kinds[0], mu[0]


def _close(x, y) -> np.ndarray:
    """Per matrix of two stacks (R, n, n): equal, or equal to 1e-12 of the largest entry of ``x``."""
    return (x == y).all(axis=(1, 2)) | (np.max(np.abs(x - y), axis=(1, 2)) <= 1e-12 * np.max(np.abs(x), axis=(1, 2)))


def _cholesky(a):
    """Cholesky factors of a stack (R, n, n) and which exist (positive definite); zeros where not."""
    try:
        return np.linalg.cholesky(a), np.ones(len(a), bool)
    except np.linalg.LinAlgError:
        out, ok = np.zeros_like(a), np.zeros(len(a), bool)
        for i, x in enumerate(a):
            try:
                out[i], ok[i] = np.linalg.cholesky(x), True
            except np.linalg.LinAlgError:
                pass
        return out, ok


def _structures(c: dict) -> tuple[list, list]:
    """:func:`structure` of a stack of equations (``c``: each coefficient (R, n, n)): kinds and ``mu`` per row."""
    m, d0, d1, k0, k1, k2 = (c[k] for k in _COEFS)
    t = lambda x: np.swapaxes(x, 1, 2)  # noqa: E731
    undamped = ~np.any(d0, axis=(1, 2))
    kinds = np.where(undamped & ~np.any(d1, axis=(1, 2)), "reversible", "general").astype(object)
    mu = [None] * len(m)
    cand = undamped & ~np.any(k1, axis=(1, 2))
    cand[cand] = _close(m[cand], t(m[cand])) & _close(d1[cand], -t(d1[cand])) & _close(k0[cand], t(k0[cand])) \
        & _close(k2[cand], t(k2[cand]))
    idx = np.flatnonzero(cand)
    if idx.size:
        kinds[idx] = "reversible"  # unless M and K0 are positive definite
        _, ok_m = _cholesky(m[idx])
        lk, ok_k = _cholesky(k0[idx])
        idx, lk = idx[ok_m & ok_k], lk[ok_m & ok_k]
        if idx.size:
            li = np.linalg.inv(lk)
            kinds[idx] = "gyroscopic"
            for i, v in zip(idx, np.linalg.eigvalsh(li @ k2[idx] @ t(li))):  # K2 v = mu K0 v, ascending
                mu[i] = v
    return [str(k) for k in kinds], mu


def inertia_classes(mu: np.ndarray, speeds: np.ndarray) -> np.ndarray:
    """Classes a gyroscopic rotor's structure decides: 0 stable (C positive definite), 1 unstable
    (an odd number of negative eigenvalues of C), -1 undecided (an even, non-zero number).

    ``mu`` (R, n) and ``speeds`` (R, S) may be stacks of rows (then the classes are (R, S)).

    Examples
    --------
    >>> inertia_classes(np.array([-1.0, -0.25, 0.5]), np.array([0.0, 0.5, 1.5, 2.5])).tolist()
    [0, 0, 1, -1]
    """
    s = np.asarray(speeds, dtype=float) ** 2
    thr = np.where(s > 0, -1.0 / np.where(s > 0, s, 1.0), -np.inf)  # at rest: C = K0, none negative
    mu = np.asarray(mu, dtype=float)
    if mu.ndim == 1:  # the number of mu < -1/s (Sylvester's law of inertia), mu ascending
        nneg = np.searchsorted(mu, thr, side="left")
    else:
        nneg = np.stack([np.searchsorted(m, t, side="left") for m, t in zip(mu, thr)])
    return np.where(nneg == 0, 0, np.where(nneg % 2 == 1, 1, -1)).astype(np.int8)


@dataclass
class _Row:
    """One row prepared: its speeds, structure, the classes the structure decides (-1: undecided), its
    divergence speeds and the coefficients ``A0, A1, A2`` of its state matrix ``A0 + Omega A1 + Omega^2 A2``.
    """

    sys: object
    speeds: np.ndarray
    kind: str
    cls: np.ndarray
    roots: np.ndarray
    coef: np.ndarray


def _prepare(systems, speeds) -> list[_Row]:
    """The rows of ``systems`` at ``speeds`` prepared, those of one size in one batch (structure, inertia
    classes and state-matrix coefficients of a stack at once: a small model's row costs microseconds).
    """
    coefs = [_at_rest_phase(sys) for sys in systems]
    out: list = [None] * len(systems)
    shapes = [(c["M"].shape[0], sp.size) for c, sp in zip(coefs, speeds)]
    for shape in dict.fromkeys(shapes):
        group = [i for i, sh in enumerate(shapes) if sh == shape]
        c = {k: np.stack([coefs[i][k] for i in group]) for k in _COEFS}
        sp = np.stack([speeds[i] for i in group])
        kinds, mu = _structures(c)
        cls = np.full(sp.shape, -1, np.int8)
        gyro = [j for j, kind in enumerate(kinds) if kind == "gyroscopic"]
        if gyro:
            cls[gyro] = inertia_classes(np.stack([mu[j] for j in gyro]), sp[gyro])
        for j, (i, a) in enumerate(zip(group, _state_coefficients(c))):
            roots = _row_roots(c["K0"][j], c["K1"][j], c["K2"][j], speeds[i], mu[j], cls[j])
            out[i] = _Row(systems[i], speeds[i], kinds[j], cls[j], roots, a)
    return out


def _row_roots(k0, k1, k2, speeds, mu, cls):
    """A row's divergence speeds on its grid; a grid point on one (to roundoff) is marked undecided in ``cls``:
    its eigenvalues decide, as in the brute force.
    """
    pad = _ON_ROOT * np.abs(speeds[[0, -1]])
    roots = _divergence(k0, k1, k2, speeds[0] - pad[0], speeds[-1] + pad[1], mu)
    if roots.size:
        j = np.clip(np.searchsorted(speeds, roots), 0, speeds.size - 1)
        near, r = np.concatenate([np.maximum(j - 1, 0), j]), np.tile(roots, 2)
        cls[near[np.abs(speeds[near] - r) <= _ON_ROOT * np.abs(r)]] = -1
    return roots


def _state_coefficients(c: dict) -> np.ndarray:
    """``A0, A1, A2`` (R, 3, 2n, 2n) of ``[[0, I], [-M^-1 C, -M^-1 D]]`` by powers of Omega, for a stack."""
    minv = np.linalg.inv(c["M"])
    r, k = minv.shape[:2]
    coef = np.zeros((r, 3, 2 * k, 2 * k))
    coef[:, 0, :k, k:] = np.eye(k)
    for p, stiff, damp in ((0, "K0", "D0"), (1, "K1", "D1"), (2, "K2", None)):
        coef[:, p, k:, :k] = -minv @ c[stiff]
        if damp is not None:
            coef[:, p, k:, k:] = -minv @ c[damp]
    return coef


class _Points:
    """Eigenvalues and their speed derivatives at points ``p = r S + j`` (row ``r``, grid index ``j``) of rows
    of one state size, computed on demand, in batches across rows.
    """

    def __init__(self, rows: list[_Row]):
        self.rows, self.S = rows, rows[0].speeds.size
        self.speeds = np.concatenate([r.speeds for r in rows])
        self.coef = np.stack([r.coef for r in rows])
        n, size = self.coef.shape[-1], self.speeds.size
        self.slot = np.full(size, -1)
        self.lam = np.zeros((64, n), complex)
        self.dlam = np.zeros((64, n), complex)
        self.thr = np.zeros(size)
        self.cls = np.full(size, -1, np.int8)
        self.done = np.zeros(size, bool)
        self.count = self.rounds = 0

    def evaluate(self, idx):
        """Compute (and classify) the points ``idx`` not computed yet."""
        idx = np.unique(np.asarray(idx, dtype=int))
        idx = idx[~self.done[idx]]
        if idx.size == 0:
            return
        sp, c = self.speeds[idx, None, None], self.coef[idx // self.S]
        w, v = np.linalg.eig(c[:, 0] + sp * c[:, 1] + (sp * sp) * c[:, 2])
        dlam = _derivatives(v, c[:, 1] + 2.0 * sp * c[:, 2])
        g, scale = w.real.max(axis=1), np.abs(w).max(axis=1)
        thr = GROWTH_TOL * np.maximum(scale, 1.0)
        # the class is the brute force's: where roundoff could tip it (near the threshold, or two eigenvalues
        # so close that roundoff splits them by more than that), from the brute force's own route (its state
        # matrix, eigenvalues alone)
        close = np.abs(w[:, :, None] - w[:, None, :]) + np.diag(np.full(w.shape[1], np.inf))
        unsure = ((g > 1e-3 * thr) & (g < 1e3 * thr)) | (close.min(axis=(1, 2)) < _CLOSE * np.maximum(scale, 1.0))
        for r in np.unique(idx[unsure] // self.S):
            sel = unsure & (idx // self.S == r)
            w2 = np.linalg.eigvals(self.rows[r].sys.state_matrix(self.speeds[idx[sel]]))
            g[sel], scale[sel] = w2.real.max(axis=1), np.abs(w2).max(axis=1)
        self.cls[idx] = growing(g, scale)
        self.thr[idx] = GROWTH_TOL * np.maximum(scale, 1.0)
        need = self.count + idx.size
        if need > self.lam.shape[0]:
            grow = max(need, 2 * self.lam.shape[0]) - self.lam.shape[0]
            self.lam = np.concatenate([self.lam, np.zeros((grow, w.shape[1]), complex)])
            self.dlam = np.concatenate([self.dlam, np.zeros((grow, w.shape[1]), complex)])
        self.slot[idx] = np.arange(self.count, need)
        self.lam[self.count:need], self.dlam[self.count:need] = w, dlam
        self.done[idx] = True
        self.count = need
        self.rounds += 1


def _derivatives(v, da):
    """``d lambda_j = (V^-1 dA V)_jj`` per matrix; infinite where ``V`` is singular (a defective eigenvalue)."""
    try:
        return np.sum((np.linalg.inv(v) @ da) * np.swapaxes(v, 1, 2), axis=2)
    except np.linalg.LinAlgError:
        out = np.full(v.shape[:2], np.inf + 0j)
        for p in range(v.shape[0]):
            try:
                out[p] = np.sum((np.linalg.inv(v[p]) @ da[p]) * v[p].T, axis=1)
            except np.linalg.LinAlgError:
                pass
        return out


def _paths(la, lb, da, db, h):
    """Cubic Hermite paths (C, T, N) of matched eigenvalues over cells, and each one's trust radius (C, N):
    ``_TRUST`` times the larger of its cubic term (its distance from the quadratic through the values and the
    first end's slope) and a quarter of its distance from the chord.
    """
    hda, hdb = h[:, None] * da, h[:, None] * db
    p = (_H[None, :, 0, None] * la[:, None] + _H[None, :, 1, None] * hda[:, None]
         + _H[None, :, 2, None] * lb[:, None] + _H[None, :, 3, None] * hdb[:, None])
    chord = (1 - _T)[None, :, None] * la[:, None] + _T[None, :, None] * lb[:, None]
    cubic = (4.0 / 27.0) * np.abs(2.0 * (la - lb) + hda + hdb)
    radius = _TRUST * np.maximum(cubic, 0.25 * np.abs(p - chord).max(axis=1))
    return p, np.where(np.isfinite(radius), radius, np.inf)


def _nearest(x, y):
    """Index of the nearest ``y`` to each ``x`` (C, N), and whether it is at most half as far as the next."""
    d = np.abs(x[:, :, None] - y[:, None, :])
    order = np.argsort(d, axis=2)
    near = np.take_along_axis(d, order[:, :, :2], axis=2) if d.shape[2] > 1 else np.concatenate([d, 2 * d + 1], 2)
    return order[:, :, 0], np.all(near[:, :, 0] <= 0.5 * near[:, :, 1], axis=1)


def _matched(la, lb, da, db, h):
    """``lb``, ``db`` reordered to match ``la`` by first-order predictions from both ends, and which cells
    matched unambiguously (each prediction's nearest point at most half as far as the next, both ways agreeing).
    """
    pa = la + h[:, None] * np.where(np.isfinite(da), da, 0.0)
    pb = lb - h[:, None] * np.where(np.isfinite(db), db, 0.0)
    fwd, clear_f = _nearest(pa, lb)
    back, clear_b = _nearest(pb, la)
    ok = clear_f & clear_b & np.all(np.take_along_axis(back, fwd, axis=1) == np.arange(la.shape[1])[None, :], axis=1)
    return np.take_along_axis(lb, fwd, axis=1), np.take_along_axis(db, fwd, axis=1), ok


def certified(la, lb, da, db, h, thr, unstable, on_axis) -> np.ndarray:
    """Which cells keep their ends' class throughout (the module notes' tests), vectorized.

    Parameters
    ----------
    la, lb : ndarray (C, N) complex
        Eigenvalues at the two ends of each cell.
    da, db : ndarray (C, N) complex
        Their derivatives with respect to speed.
    h : ndarray (C,)
        Cell widths (speed).
    thr : ndarray (C,)
        The growth threshold (the larger of the two ends').
    unstable : ndarray (C,) of bool
        The class of both ends.
    on_axis : bool
        An undamped rotor: stable eigenvalues stay on the imaginary axis unless two collide.

    Examples
    --------
    Two eigenvalue pairs on the axis that pass each other inside the cell (they may have collided: not
    certified), and two that keep apart (certified):

    >>> la = np.array([[-2j, -1j, 1j, 2j], [-2j, -1j, 1j, 2j]])
    >>> lb = np.array([[-1.6j, -1.4j, 1.4j, 1.6j], [-1.8j, -1.2j, 1.2j, 1.8j]])
    >>> d = np.array([[0.6j, -0.6j, 0.6j, -0.6j], [0.2j, -0.2j, 0.2j, -0.2j]])
    >>> certified(la, lb, d, d, np.ones(2), np.full(2, 1e-9), np.zeros(2, bool), True).tolist()
    [False, True]
    """
    h = np.asarray(h, dtype=float)
    mb, mdb, out = _matched(la, lb, da, db, h)
    p, r = _paths(la, mb, da, mdb, h)
    axis = on_axis & ~unstable
    if axis.any():  # on the axis: no two paths may meet (the upper half's; its mirror image is the same)
        half = np.argsort(-la[axis].imag, axis=1)[:, : la.shape[1] // 2]
        im = np.take_along_axis(p[axis].imag, half[:, None, :], axis=2)
        ra = np.take_along_axis(r[axis], half, axis=1)
        out[axis] &= (im.min(axis=(1, 2)) > 0) & ~_close_pairs(im, ra)
    rest = ~axis
    if rest.any():
        margin = p[rest].real - thr[rest, None, None]  # (C, T, N): beyond the threshold line
        stays_out = (_lowest(margin) > r[rest]).any(axis=1)
        stays_in = (_lowest(-margin) > r[rest]).all(axis=1) & ~_passing(p[rest], r[rest])
        out[rest] &= np.where(unstable[rest], stays_out, stays_in)
    return out


def _lowest(d):
    """A lower bound, over t, of real paths sampled on ``_T`` (axis 1): the least sample less the most a
    cubic strays from its chord over one segment (an eighth of its second difference).
    """
    return d.min(axis=1) - np.abs(d[:, 2:] - 2.0 * d[:, 1:-1] + d[:, :-2]).max(axis=1) / 8.0


def _close_pairs(im, r, valid=None):
    """Whether two of the frequency paths ``im`` (C, T, N) may come within their trust radii ``r`` (C, N) of
    each other inside a cell: a change of order between samples, or the least distance (less the most a
    cubic strays from its chord over one segment) within the sum of the radii.  Only pairs of ``valid``
    paths (C, N) count.
    """
    j, k = np.triu_indices(im.shape[2], 1)
    d = im[:, :, j] - im[:, :, k]
    crosses = (d.max(axis=1) > 0) & (d.min(axis=1) < 0)
    bend = np.abs(d[:, 2:] - 2.0 * d[:, 1:-1] + d[:, :-2]).max(axis=1) / 8.0
    close = crosses | (np.abs(d).min(axis=1) - bend <= r[:, j] + r[:, k])
    if valid is not None:
        close &= valid[:, j] & valid[:, k]
    return close.any(axis=1)


def _passing(p, r):
    """Whether two paths in the upper half plane may pass each other in frequency (cells, axis 0): where
    two damped modes' frequencies cross, their real parts can trade places or spike, faster than the ends show.
    """
    return _close_pairs(p.imag, r, (p.imag > 0).all(axis=1))


@dataclass
class RowResult:
    """One chart row: ``unstable`` at every grid speed, the ``boundaries`` (grid index ``j``: the class
    changes between ``j`` and ``j + 1``; ``directions`` +1 where it turns unstable, -1 where stable) and
    how many points had their eigenvalues computed.
    """

    unstable: np.ndarray
    boundaries: np.ndarray
    directions: np.ndarray
    evaluations: int
    kind: str = "general"
    divergence: np.ndarray = field(default_factory=lambda: np.zeros(0))
    rounds: int = 0


def _runs(undecided: np.ndarray):
    """First and last index of each run of consecutive undecided points."""
    idx = np.flatnonzero(undecided)
    if idx.size == 0:
        return idx, idx
    starts = np.flatnonzero(np.diff(np.concatenate([[-2], idx])) != 1)
    return idx[starts], np.append(idx[starts[1:] - 1], idx[-1])


def _seeds(undecided: np.ndarray, speeds: np.ndarray, roots: np.ndarray, hints, stride: int) -> np.ndarray:
    """First points to compute: each undecided stretch's ends and every ``stride``-th point between, and
    around every anchor (a stretch's end, a divergence speed, a predicted boundary) the grid points at
    1, 3, 9, ... steps up to ``stride`` (where eigenvalues move fastest, a cell resolves them only when short).
    """
    first, last = _runs(undecided)
    if first.size == 0:
        return first
    idx = np.flatnonzero(undecided)
    run_start = first[np.searchsorted(first, idx, side="right") - 1]
    j_root = np.searchsorted(speeds, roots, side="right") - 1
    hints = np.floor(np.asarray(list(hints), dtype=float)).astype(int)
    offsets = np.unique(np.round(_GRADE ** np.arange(int(np.log(max(stride, 1)) / np.log(_GRADE)) + 1)).astype(int))
    offsets = np.concatenate([-offsets + 1, [0], offsets])  # an anchor j stands for the cell (j, j + 1)
    anchors = np.concatenate([j_root, hints])
    cand = np.concatenate([first, last, idx[(idx - run_start) % stride == 0],
                           (anchors[:, None] + offsets[None, :]).ravel()])
    cand = cand[(cand >= 0) & (cand < speeds.size)]
    return np.unique(cand[undecided[cand]])


def _open_cells(done: np.ndarray, undecided: np.ndarray, closed: np.ndarray, S: int):
    """Pairs (a, b) of consecutive computed points of one undecided stretch of one row with grid points
    between them not settled yet (``closed[a]``: the cell from ``a`` to the next computed point is certified).
    """
    e = np.flatnonzero(done)
    a, b = e[:-1], e[1:]
    dec = np.concatenate([[0], np.cumsum(~undecided)])  # decided points before each index
    keep = (b - a >= 2) & ((dec[b] - dec[a + 1]) == 0) & ~closed[a] & (a // S == b // S)
    return a[keep], b[keep]


def _classify(rows: list[_Row], hints: list, stride: int) -> list[RowResult]:
    """:func:`classify_row` of several prepared rows of one state size at once (one batch per round)."""
    S = rows[0].speeds.size
    undecided = np.concatenate([r.cls < 0 for r in rows])
    pts = _Points(rows)
    pts.evaluate(np.concatenate([_seeds(r.cls < 0, r.speeds, r.roots, h, stride) + i * S
                                 for i, (r, h) in enumerate(zip(rows, hints))]))
    on_axis = np.array([r.kind != "general" for r in rows])
    closed = np.zeros(undecided.size, bool)
    while True:
        a, b = _open_cells(pts.done, undecided, closed, S)
        if a.size == 0:
            break
        s = np.flatnonzero(pts.cls[a] == pts.cls[b])
        sa, sb, ua, ub = a[s], b[s], pts.slot[a[s]], pts.slot[b[s]]
        closed[sa] = certified(pts.lam[ua], pts.lam[ub], pts.dlam[ua], pts.dlam[ub], pts.speeds[sb] - pts.speeds[sa],
                               np.maximum(pts.thr[sa], pts.thr[sb]), pts.cls[sa] == 1, on_axis[sa // S])
        split = ~closed[a]
        pts.evaluate((a[split] + b[split]) // 2)
    # every point left is inside a certified cell: it takes the class of the computed point before it
    last_done = np.maximum.accumulate(np.where(pts.done, np.arange(undecided.size), 0))
    out = []
    for i, r in enumerate(rows):
        cls = r.cls.copy()
        sl = slice(i * S, (i + 1) * S)
        cls[cls < 0] = pts.cls[last_done[sl][cls < 0]]
        step = np.diff(cls.astype(int))
        bounds = np.flatnonzero(step != 0)
        out.append(RowResult(cls == 1, bounds, step[bounds], int(pts.done[sl].sum()), r.kind, r.roots, pts.rounds))
    return out


def classify_row(sys, speeds, hints=(), stride: int = STRIDE) -> RowResult:
    """The unstable mask of one chart row (ascending ``speeds`` in rad/s) from its boundaries (module notes).

    Parameters
    ----------
    sys : LinearSystem
        Time-invariant equations of the row.
    speeds : ndarray (S,)
        Strictly ascending speeds (rad/s).
    hints : iterable of float
        Predicted boundary positions (fractional grid index: between ``floor(x)`` and ``floor(x) + 1``).
    stride : int
        Grid points between computed ones in an undecided stretch before any bisection.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> from anisorotor.equations import equations
    >>> sys = equations(load_case("model3"))
    >>> speeds = np.linspace(0.0, 300.0, 301)
    >>> row = classify_row(sys, speeds)
    >>> brute = np.linalg.eigvals(sys.state_matrix(speeds))
    >>> bool(np.array_equal(row.unstable, growing(brute.real.max(1), np.abs(brute).max(1))))
    True
    >>> row.evaluations < 100
    True
    """
    speeds = np.asarray(speeds, dtype=float)
    return _classify(_prepare([sys], [speeds]), [hints], max(int(stride), 1))[0]


def _levels(n: int, first: int) -> list[np.ndarray]:
    """Row indices in the order they are classified: every ``first``-th row and the last, then the rows
    halfway between classified ones, and so on (each level's rows interpolate their neighbours' boundaries).

    Examples
    --------
    >>> [x.tolist() for x in _levels(6, 4)]
    [[0, 4, 5], [2], [1, 3]]
    """
    done = np.unique(np.concatenate([np.arange(0, n, first), [n - 1]])) if n else np.zeros(0, int)
    out = [done]
    while done.size < n:
        gaps = np.flatnonzero(np.diff(done) > 1)
        mid = (done[gaps] + done[gaps + 1]) // 2
        out.append(mid)
        done = np.sort(np.concatenate([done, mid]))
    return out


def _between(lo, v_lo, hi, v_hi, v) -> list[float]:
    """Predicted boundary positions at parameter ``v`` from the rows classified on either side (``lo`` at
    ``v_lo``, ``hi`` at ``v_hi``, either may be None): boundaries of one direction matched nearest first are
    interpolated linearly in the parameter; one without a partner (a curve born or ending between) stays
    where it is.
    """
    sides = [x for x in (lo, hi) if x is not None]
    if len(sides) < 2:
        return [float(j) + 0.5 for x in sides for j in x.boundaries]
    pairs = sorted((abs(float(i) - float(j)), a, b) for a, (i, di) in enumerate(zip(lo.boundaries, lo.directions))
                   for b, (j, dj) in enumerate(zip(hi.boundaries, hi.directions)) if di == dj)
    used_lo, used_hi, out = set(), set(), []
    t = (v - v_lo) / (v_hi - v_lo) if v_hi != v_lo else 0.5
    for _, a, b in pairs:
        if a not in used_lo and b not in used_hi:
            used_lo.add(a)
            used_hi.add(b)
            out.append((1 - t) * lo.boundaries[a] + t * hi.boundaries[b] + 0.5)
    out += [float(j) + 0.5 for a, j in enumerate(lo.boundaries) if a not in used_lo]
    out += [float(j) + 0.5 for b, j in enumerate(hi.boundaries) if b not in used_hi]
    return out


def chart_rows(systems, speeds, values=None, stride: int | None = None, first: int = 8) -> list[RowResult]:
    """Chart rows from their boundaries: ``systems[i]`` at speeds ``speeds[i]`` (rad/s, one ascending grid
    per row, all of one length), each row's boundaries predicted from the rows classified before it.

    Rows are classified by levels (:func:`_levels`): every ``first``-th row from scratch, then the rows
    between, whose boundaries are predicted by interpolating their classified neighbours' in the parameter
    ``values`` (default: the row index) and then corrected on the row's grid.  Each level is one batch per
    round across its rows (rows of one state size together).

    Examples
    --------
    >>> from anisorotor.cases.files import case_builder
    >>> from anisorotor.equations import equations
    >>> build = case_builder("model3", "sections.flat.anisotropy")
    >>> systems = [equations(build(mu)) for mu in (0.1, 0.2, 0.3)]
    >>> speeds = np.linspace(0.0, 300.0, 61)
    >>> rows = chart_rows(systems, [speeds] * 3)
    >>> [r.boundaries.tolist() for r in rows]  # the divergence region between the two critical speeds
    [[28, 31], [24, 29], [21, 27]]
    >>> lam = np.linalg.eigvals(np.stack([s.state_matrix(speeds) for s in systems]))
    >>> bool(np.array_equal([r.unstable for r in rows], growing(lam.real.max(-1), np.abs(lam).max(-1))))
    True
    """
    values = np.arange(len(systems), dtype=float) if values is None else np.asarray(values, dtype=float)
    stride = STRIDE if stride is None else stride
    prepared = _prepare(systems, [np.asarray(sp, dtype=float) for sp in speeds])
    out: list = [None] * len(systems)
    done: list[int] = []
    for level in _levels(len(systems), max(int(first), 1)):
        hints = []
        for i in level:
            k = np.searchsorted(done, i)
            lo, hi = (done[k - 1] if k > 0 else None), (done[k] if k < len(done) else None)
            hints.append(_between(out[lo] if lo is not None else None, values[lo] if lo is not None else 0.0,
                                  out[hi] if hi is not None else None, values[hi] if hi is not None else 0.0,
                                  values[i]))
        sizes = np.array([prepared[i].coef.shape[-1] for i in level])
        for n in np.unique(sizes):
            group = [int(i) for i, sz in zip(level, sizes) if sz == n]
            rows = _classify([prepared[i] for i in group], [hints[list(level).index(i)] for i in group],
                             max(int(stride), 1))
            for i, row in zip(group, rows):
                out[i] = row
        done = sorted(done + [int(i) for i in level])
    return out


class BoundaryCurves:
    """Boundaries of a chart followed from one parameter value to the next (continuation).

    Each curve is a list of (value, position) with the position a fractional grid index (a boundary
    between ``j`` and ``j + 1`` sits at ``j + 0.5``).  :meth:`predict` extrapolates every curve linearly
    in the parameter to the next value; :meth:`update` matches a row's boundaries to the predictions
    (nearest first, same direction, within a window): matched ones extend their curve, the others
    start a curve (a birth), and curves left without a match end (a death).

    Examples
    --------
    >>> bc = BoundaryCurves()
    >>> bc.update(0.0, [10], [1]); bc.update(0.1, [12], [1])
    >>> bc.predict(0.2)
    [14.5]
    """

    def __init__(self, window: float = 3.0):
        self.curves: list[dict] = []
        self.window = window
        self.born = self.died = 0

    def predict(self, value: float) -> list[float]:
        out = []
        for c in self.curves:
            (v1, p1) = c["path"][-1]
            if len(c["path"]) >= 2 and c["path"][-2][0] != v1:
                v0, p0 = c["path"][-2]
                out.append(p1 + (p1 - p0) * (value - v1) / (v1 - v0))
            else:
                out.append(p1)
        for c, p in zip(self.curves, out):
            c["pred"] = p
        return out

    def update(self, value: float, boundaries, directions) -> None:
        pos = np.asarray(boundaries, dtype=float) + 0.5
        dirs = np.asarray(directions, dtype=int)
        if not all("pred" in c for c in self.curves):
            self.predict(value)
        pairs = sorted((abs(p - c["pred"]), i, k) for i, p in enumerate(pos) for k, c in enumerate(self.curves)
                       if dirs[i] == c["dir"] and abs(p - c["pred"]) <= self.window + 2 * c.get("step", 0.0))
        used_b, used_c = set(), set()
        for _, i, k in pairs:
            if i in used_b or k in used_c:
                continue
            used_b.add(i)
            used_c.add(k)
            c = self.curves[k]
            c["step"] = abs(pos[i] - c["path"][-1][1])
            c["path"].append((value, float(pos[i])))
        kept = [c for k, c in enumerate(self.curves) if k in used_c]
        self.died += len(self.curves) - len(kept)
        new = [{"path": [(value, float(pos[i]))], "dir": int(dirs[i])} for i in range(pos.size) if i not in used_b]
        self.born += len(new)
        self.curves = kept + new
        for c in self.curves:
            c.pop("pred", None)
