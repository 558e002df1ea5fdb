"""Compiled monodromy kernels (numba; a vectorized numpy version when numba is missing).

The state equation in the rotation angle ``tau = Omega t`` (``tau`` in [0, pi]) reads
``dx/dtau = B(tau) x`` with ``B = A0(tau) / Omega + A1(tau) + Omega A2(tau)``.
Over a grid of ``N`` equal steps ``h = pi / N`` the fourth-order Magnus
integrator with two Gauss points (``tau_k + (1/2 -+ sqrt(3)/6) h``) gives

``Psi_{k+1} = exp(h/2 (B1 + B2) + sqrt(3)/12 h^2 [B2, B1]) Psi_k``

and ``Psi_N`` is the monodromy matrix ``Psi(T)`` (Eq. 2.138).  The exponential
is computed by scaling and squaring with a degree-12 Taylor polynomial
(Paterson-Stockmeyer, 6 products), scaled to a 1-norm of at most 1/2 (truncation
below 2e-14).  Every speed uses the same coefficient arrays ``g0, g1, g2``
(shape (N, 2, n, n), the two Gauss points of every step): the phase grid is shared.
The compiled kernel runs blocks of speeds in threads (:mod:`~anisorotor.numerics.threads`) and
multiplies through BLAS (``np.dot``, dgemm) from :data:`_DOT_FROM` states up: 2-3x its own loops from 24
states; at 8 states its own loops are faster (1.1-3.6x, the machine idle or loaded), and between 10 and 16
which wins depends on the load (measured).  A grid may come in pieces (``psi``: the product so far), so that
a large model's grid need not be held at once.
"""

from __future__ import annotations

import functools

import math
import time

import numpy as np

from anisorotor.numerics.threads import in_blocks
from anisorotor.numerics.warmup import first_use, may_interpret, spend

try:
    from numba import njit

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    HAVE_NUMBA = False

_C = np.array([1.0 / math.factorial(k) for k in range(13)])
BACKENDS = ("auto", "numba", "loops", "blas", "numpy")
#: products below this are flushed to zero: subnormal numbers make BLAS crawl, and they are far below
#: round-off of any entry that matters
_TINY = 1e-290
#: state size from which the compiled kernel multiplies through BLAS (``np.dot``: dgemm); below, its own
#: loops are as fast
_DOT_FROM = 10
_THETA = 0.5


def _numpy_expm(x: np.ndarray) -> np.ndarray:
    """Batched exp of (S, n, n) matrices (scaling and squaring, Taylor 12)."""
    norm = np.abs(x).sum(axis=-2).max(axis=-1)
    s = int(max(0, np.ceil(np.log2(max(float(norm.max()), 1e-300) / _THETA))))
    x = x / 2.0**s
    eye = np.broadcast_to(np.eye(x.shape[-1]), x.shape)
    x2 = x @ x
    x3 = x2 @ x
    x4 = x2 @ x2
    blk = lambda j: _C[4 * j] * eye + _C[4 * j + 1] * x + _C[4 * j + 2] * x2 + _C[4 * j + 3] * x3  # noqa: E731
    e = blk(2) + _C[12] * x4
    e = blk(1) + x4 @ e
    e = blk(0) + x4 @ e
    for _ in range(s):
        e = e @ e
    return e


def _start(psi, ns, n):
    return np.broadcast_to(np.eye(n), (ns, n, n)).copy() if psi is None else np.array(psi, dtype=float)


def monodromy_numpy(g0, g1, g2, speeds, h, psi=None):
    """Vectorized over speeds; loops over steps in Python."""
    speeds = np.asarray(speeds, dtype=float)
    n = g0.shape[-1]
    psi = _start(psi, speeds.size, n)
    w = speeds[:, None, None]
    c = math.sqrt(3.0) / 12.0 * h * h
    for k in range(g0.shape[0]):
        b1 = g0[k, 0] / w + g1[k, 0] + w * g2[k, 0]
        b2 = g0[k, 1] / w + g1[k, 1] + w * g2[k, 1]
        x = 0.5 * h * (b1 + b2) + c * (b2 @ b1 - b1 @ b2)
        psi = _numpy_expm(x) @ psi
    return psi


if HAVE_NUMBA:
    # a plain call (LLVM inlines it), not numba's inline="always": inlining at numba's level doubled the
    # compile time of the kernel (15.4 s against 8.0 s, measured) for the same arithmetic
    @njit(cache=True, fastmath=True)
    def _mm(a, b, out, dot):
        n = a.shape[0]
        if dot:
            for i in range(n):  # subnormal entries (a stiff, damped part decayed) slow BLAS 40-fold: flushed
                for j in range(n):
                    if abs(a[i, j]) < _TINY:
                        a[i, j] = 0.0
                    if abs(b[i, j]) < _TINY:
                        b[i, j] = 0.0
            np.dot(a, b, out)  # BLAS (dgemm) from compiled code
            return
        for i in range(n):
            for j in range(n):
                out[i, j] = 0.0
            for k in range(n):
                aik = a[i, k]
                for j in range(n):
                    out[i, j] += aik * b[k, j]

    @njit(cache=True, fastmath=True)
    def _expm_nb(x, e, x2, x3, x4, t1, t2, coef, theta, dot):
        n = x.shape[0]
        norm = 0.0
        for j in range(n):
            col = 0.0
            for i in range(n):
                col += abs(x[i, j])
            if col > norm:
                norm = col
        s = 0
        while norm > theta:
            norm *= 0.5
            s += 1
        scale = 0.5**s
        for i in range(n):
            for j in range(n):
                x[i, j] *= scale
        _mm(x, x, x2, dot)
        _mm(x2, x, x3, dot)
        _mm(x2, x2, x4, dot)
        # e = B2 + c12 x4
        for i in range(n):
            for j in range(n):
                d = 1.0 if i == j else 0.0
                t1[i, j] = (coef[8] * d + coef[9] * x[i, j] + coef[10] * x2[i, j] + coef[11] * x3[i, j]
                            + coef[12] * x4[i, j])
        _mm(x4, t1, t2, dot)
        for i in range(n):
            for j in range(n):
                d = 1.0 if i == j else 0.0
                t1[i, j] = coef[4] * d + coef[5] * x[i, j] + coef[6] * x2[i, j] + coef[7] * x3[i, j] + t2[i, j]
        _mm(x4, t1, t2, dot)
        for i in range(n):
            for j in range(n):
                d = 1.0 if i == j else 0.0
                e[i, j] = coef[0] * d + coef[1] * x[i, j] + coef[2] * x2[i, j] + coef[3] * x3[i, j] + t2[i, j]
        for _ in range(s):
            _mm(e, e, t1, dot)
            for i in range(n):
                for j in range(n):
                    e[i, j] = t1[i, j]

    # serial and nogil, run on blocks of speeds in threads (numerics.threads): parallel=True compiled 1.7
    # times slower (8.0 s against 4.6 s, measured)
    @njit(cache=True, fastmath=True, nogil=True)
    def _monodromy_nb(g0, g1, g2, speeds, h, coef, theta, out, dot):
        nsteps = g0.shape[0]
        n = g0.shape[2]
        c = math.sqrt(3.0) / 12.0 * h * h
        for p in range(speeds.size):
            w = speeds[p]
            iw = 1.0 / w
            psi = out[p].copy()  # the start: the identity, or a product over earlier steps
            b1 = np.empty((n, n))
            b2 = np.empty((n, n))
            x = np.empty((n, n))
            e = np.empty((n, n))
            x2 = np.empty((n, n))
            x3 = np.empty((n, n))
            x4 = np.empty((n, n))
            t1 = np.empty((n, n))
            t2 = np.empty((n, n))
            for k in range(nsteps):
                for i in range(n):
                    for j in range(n):
                        b1[i, j] = g0[k, 0, i, j] * iw + g1[k, 0, i, j] + w * g2[k, 0, i, j]
                        b2[i, j] = g0[k, 1, i, j] * iw + g1[k, 1, i, j] + w * g2[k, 1, i, j]
                _mm(b2, b1, t1, dot)
                _mm(b1, b2, t2, dot)
                for i in range(n):
                    for j in range(n):
                        x[i, j] = 0.5 * h * (b1[i, j] + b2[i, j]) + c * (t1[i, j] - t2[i, j])
                _expm_nb(x, e, x2, x3, x4, t1, t2, coef, theta, dot)
                _mm(e, psi, t1, dot)
                for i in range(n):
                    for j in range(n):
                        psi[i, j] = t1[i, j]
            for i in range(n):
                for j in range(n):
                    out[p, i, j] = psi[i, j]


def _scalings(x: np.ndarray) -> np.ndarray:
    """Squarings s (S,) that bring each 1-norm of ``x`` (S, n, n) to at most ``_THETA``."""
    norm = np.abs(x).sum(axis=-2).max(axis=-1)
    with np.errstate(divide="ignore"):
        s = np.ceil(np.log2(np.maximum(norm, 1e-300) / _THETA))
    return np.maximum(s, 0).astype(int)


def _blas_expm(x: np.ndarray, work: tuple) -> np.ndarray:
    """Batched exp of (S, n, n), in place of ``x``'s buffers: Taylor 12 as :func:`_numpy_expm`, each matrix
    scaled by its own power of two (a batch of speeds spans norms that differ by their speeds).
    """
    x2, x3, x4, t = work
    s = _scalings(x)
    x *= (0.5 ** s)[:, None, None]
    np.matmul(x, x, out=x2)
    np.matmul(x2, x, out=x3)
    np.matmul(x2, x2, out=x4)
    n = x.shape[-1]
    diag = np.arange(n)

    def block(j, out):
        np.multiply(x, _C[4 * j + 1], out=out)
        out += _C[4 * j + 2] * x2
        out += _C[4 * j + 3] * x3
        out[:, diag, diag] += _C[4 * j]
        return out

    e = block(2, t)
    e += _C[12] * x4
    e = np.matmul(x4, e)
    e += block(1, t)
    e = np.matmul(x4, e)
    e += block(0, t)
    top = int(s.max(initial=0))
    for j in range(top):
        sel = np.flatnonzero(s > j)
        if sel.size == s.size:
            e = np.matmul(e, e)
        else:
            e[sel] = np.matmul(e[sel], e[sel])
    return e


def monodromy_blas(g0, g1, g2, speeds, h, psi=None):
    """Batched over speeds, every product a BLAS call (numpy ``matmul`` on stacks); loops over steps in
    Python (the route without numba).
    """
    speeds = np.asarray(speeds, dtype=float)
    n = g0.shape[-1]
    ns = speeds.size
    psi = _start(psi, ns, n)
    w = speeds[:, None, None]
    iw = 1.0 / w
    c = math.sqrt(3.0) / 12.0 * h * h
    b1, b2, x, t = (np.empty((ns, n, n)) for _ in range(4))
    work = tuple(np.empty((ns, n, n)) for _ in range(4))
    for k in range(g0.shape[0]):
        np.multiply(g0[k, 0], iw, out=b1)
        b1 += g1[k, 0]
        b1 += w * g2[k, 0]
        np.multiply(g0[k, 1], iw, out=b2)
        b2 += g1[k, 1]
        b2 += w * g2[k, 1]
        np.matmul(b2, b1, out=x)
        np.matmul(b1, b2, out=t)
        x -= t
        x *= c
        b1 += b2
        b1 *= 0.5 * h
        x += b1
        e = _blas_expm(x, work)
        psi = np.matmul(e, psi)
    return psi


def monodromy(g0, g1, g2, speeds, h, backend: str = "auto", psi=None) -> np.ndarray:
    """Psi(T) (S, n, n) for every speed in ``speeds`` (rad/s) on one shared phase grid.

    ``psi`` (S, n, n): the product so far, for a grid given in consecutive pieces (default: the identity).
    ``backend``: ``"numba"`` (compiled, parallel over speeds, the products through BLAS), ``"loops"`` (the
    same with its own product loops), ``"blas"`` (numpy products on stacks of matrices, steps looped in
    Python), ``"numpy"`` (the plain vectorised reference) or ``"auto"``: numba where it is installed, else
    BLAS.
    """
    speeds = np.ascontiguousarray(speeds, dtype=float)
    if backend not in BACKENDS:
        raise ValueError(f"backend: one of {', '.join(BACKENDS)}, got {backend!r}")
    if backend == "numpy":
        return monodromy_numpy(g0, g1, g2, speeds, h, psi)
    if backend == "blas" or (backend in ("auto", "numba", "loops") and not HAVE_NUMBA):
        return monodromy_blas(g0, g1, g2, speeds, h, psi)
    out = _start(psi, speeds.size, g0.shape[-1])
    if backend == "auto":  # before the kernel is compiled, small work goes through BLAS (warmup)
        out, g0, g1, g2 = _while_uncompiled(g0, g1, g2, speeds, h, out)
        if not g0.shape[0]:
            return out
    dot = backend != "loops" and g0.shape[-1] >= _DOT_FROM
    g0, g1, g2 = np.ascontiguousarray(g0), np.ascontiguousarray(g1), np.ascontiguousarray(g2)
    first_use("floquet", _monodromy_nb)

    def block(lo, hi):
        _monodromy_nb(g0, g1, g2, speeds[lo:hi], float(h), _C, _THETA, out[lo:hi], dot)

    with one_blas_thread(dot):
        in_blocks(speeds.size, block)
    return out


#: steps of a piece of the BLAS route before the compiled kernel exists, between which its pace is measured
PIECE = 64


def _while_uncompiled(g0, g1, g2, speeds, h, psi):
    """The steps that :func:`~anisorotor.numerics.warmup.may_interpret` lets the BLAS route take while the
    compiled kernel is neither compiled nor cached, in pieces of :data:`PIECE`; returns the product so far and
    the grid left for the kernel.
    """
    k, pace = 0, 0.0
    while k < g0.shape[0] and may_interpret("floquet", (_monodromy_nb,), pace * (g0.shape[0] - k), same=False):
        t = time.perf_counter()
        end = min(k + PIECE, g0.shape[0])
        psi = monodromy_blas(g0[k:end], g1[k:end], g2[k:end], speeds, h, psi)
        took = time.perf_counter() - t
        spend("floquet", took)
        pace, k = took / (end - k), end
    return psi, g0[k:], g1[k:], g2[k:]


def one_blas_thread(active: bool = True):
    """One BLAS thread while the compiled kernel runs its speeds in parallel threads of its own: threads of
    both kinds on a busy machine made the products 40 times slower (threadpoolctl, where installed).
    """
    import contextlib

    ctl = _blas_controller() if active else None
    return ctl.limit(limits=1, user_api="blas") if ctl is not None else contextlib.nullcontext()


@functools.lru_cache(maxsize=1)
def _blas_controller():
    """The BLAS thread-pool controller (threadpoolctl), made once.

    Making it scans the process's libraries (4 ms, as much as a 16-state monodromy), which
    ``threadpool_limits`` did at every call.
    """
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:  # pragma: no cover
        return None
    return ThreadpoolController()
