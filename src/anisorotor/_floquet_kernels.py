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
"""

from __future__ import annotations

import math

import numpy as np

try:
    from numba import njit, prange

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    HAVE_NUMBA = False

_C = np.array([1.0 / math.factorial(k) for k in range(13)])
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


def monodromy_numpy(g0, g1, g2, speeds, h):
    """Vectorized over speeds; loops over steps in Python."""
    speeds = np.asarray(speeds, dtype=float)
    n = g0.shape[-1]
    psi = np.broadcast_to(np.eye(n), (speeds.size, n, n)).copy()
    w = speeds[:, None, None]
    c = math.sqrt(3.0) / 12.0 * h * h
    for k in range(g0.shape[0]):
        b1 = g0[k, 0] / w + g1[k, 0] + w * g2[k, 0]
        b2 = g0[k, 1] / w + g1[k, 1] + w * g2[k, 1]
        x = 0.5 * h * (b1 + b2) + c * (b2 @ b1 - b1 @ b2)
        psi = _numpy_expm(x) @ psi
    return psi


if HAVE_NUMBA:

    @njit(cache=True, inline="always", fastmath=True)
    def _mm(a, b, out):
        n = a.shape[0]
        for i in range(n):
            for j in range(n):
                out[i, j] = 0.0
            for k in range(n):
                aik = a[i, k]
                for j in range(n):
                    out[i, j] += aik * b[k, j]

    @njit(cache=True, fastmath=True)
    def _expm_nb(x, e, x2, x3, x4, t1, t2, coef, theta):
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
        _mm(x, x, x2)
        _mm(x2, x, x3)
        _mm(x2, x2, x4)
        # e = B2 + c12 x4
        for i in range(n):
            for j in range(n):
                d = 1.0 if i == j else 0.0
                t1[i, j] = (coef[8] * d + coef[9] * x[i, j] + coef[10] * x2[i, j] + coef[11] * x3[i, j]
                            + coef[12] * x4[i, j])
        _mm(x4, t1, t2)
        for i in range(n):
            for j in range(n):
                d = 1.0 if i == j else 0.0
                t1[i, j] = coef[4] * d + coef[5] * x[i, j] + coef[6] * x2[i, j] + coef[7] * x3[i, j] + t2[i, j]
        _mm(x4, t1, t2)
        for i in range(n):
            for j in range(n):
                d = 1.0 if i == j else 0.0
                e[i, j] = coef[0] * d + coef[1] * x[i, j] + coef[2] * x2[i, j] + coef[3] * x3[i, j] + t2[i, j]
        for _ in range(s):
            _mm(e, e, t1)
            for i in range(n):
                for j in range(n):
                    e[i, j] = t1[i, j]

    @njit(parallel=True, cache=True, fastmath=True)
    def _monodromy_nb(g0, g1, g2, speeds, h, coef, theta, out):
        nsteps = g0.shape[0]
        n = g0.shape[2]
        c = math.sqrt(3.0) / 12.0 * h * h
        for p in prange(speeds.size):
            w = speeds[p]
            iw = 1.0 / w
            psi = np.eye(n)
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
                _mm(b2, b1, t1)
                _mm(b1, b2, t2)
                for i in range(n):
                    for j in range(n):
                        x[i, j] = 0.5 * h * (b1[i, j] + b2[i, j]) + c * (t1[i, j] - t2[i, j])
                _expm_nb(x, e, x2, x3, x4, t1, t2, coef, theta)
                _mm(e, psi, t1)
                for i in range(n):
                    for j in range(n):
                        psi[i, j] = t1[i, j]
            for i in range(n):
                for j in range(n):
                    out[p, i, j] = psi[i, j]


def monodromy(g0, g1, g2, speeds, h, backend: str = "auto") -> np.ndarray:
    """Psi(T) (S, n, n) for every speed in ``speeds`` (rad/s) on one shared phase grid."""
    speeds = np.ascontiguousarray(speeds, dtype=float)
    if backend == "numpy" or (backend == "auto" and not HAVE_NUMBA):
        return monodromy_numpy(g0, g1, g2, speeds, h)
    out = np.empty((speeds.size, g0.shape[-1], g0.shape[-1]))
    _monodromy_nb(np.ascontiguousarray(g0), np.ascontiguousarray(g1), np.ascontiguousarray(g2), speeds,
                  float(h), _C, _THETA, out)
    return out
