"""A few modes of a large rotor, fast: shift-invert Arnoldi on the quadratic eigenproblem.

``(lambda^2 M + lambda D + C) x = 0`` (Eq. 2.123 without its first-order form) is
linearised as ``A z = lambda B z`` with ``z = (x, lambda x)``,

``A = [[0, I], [-C, -D]]``, ``B = [[I, 0], [0, M]]``,

and the eigenvalues nearest a shift ``sigma`` are the largest of
``(A - sigma B)^-1 B``, which ARPACK (:func:`scipy.sparse.linalg.eigs`) finds from
products with it alone.  Each product is one solve with the n x n sparse
dynamic stiffness ``Q(sigma) = C + sigma D + sigma^2 M`` (factored once, banded
for a shaft): with ``(A - sigma B) w = b``, ``w1 = -Q^-1 (b2 + (D + sigma M) b1)``
and ``w2 = b1 + sigma w1``.  No state matrix, no inverse of M and nothing dense
of the model's size is formed.  A real shift keeps the arithmetic real and the
eigenvalues in conjugate pairs.

M may be singular: a massless coordinate with no damping (a massless shaft node, a massless
pedestal) makes its row of the quadratic problem the static constraint ``C_s x = 0`` that
condensation (Eq. 2.118) would solve, and one with damping a first-order row (a damped massless
bearing).  Their eigenvalues at infinity are eigenvalues 0 of the shift-invert operator, so
Arnoldi never picks them, and the finite ones are the condensed equations' eigenvalues exactly:
nothing is condensed, and the massless block is factored inside ``Q(sigma)``, as sparse as the
rest.  The start vector is first mapped through the operator (into its range, free of the
directions at infinity); the pencil has :func:`finite_count` finite eigenvalues, the most there
are to ask for.
"""

from __future__ import annotations

import numpy as np

__all__ = ["quadratic_modes", "finite_count", "static_coordinates", "DENSE_LIMIT"]

#: state size up to which the dense eigensolver is used (it is faster there, and gives every mode)
DENSE_LIMIT = 100


def static_coordinates(m, d) -> np.ndarray:
    """Which coordinates carry neither inertia nor damping (boolean, one per coordinate): the
    static constraints that condensation removes (the dense equations keep the others).
    """
    massless = _sums(m, 1) == 0.0
    damped = (_sums(d, 1) + _sums(d, 0)) > 0.0
    return massless & ~damped


def _sums(x, axis: int) -> np.ndarray:
    """The sums of ``|x|`` along ``axis`` of a dense or a scipy.sparse matrix, as a flat array."""
    return np.asarray(abs(x).sum(axis=axis)).ravel()


def finite_count(m, d) -> int:
    """How many finite eigenvalues ``lambda^2 M + lambda D + C`` has: two per coordinate with
    inertia, one per massless coordinate with damping (a first-order row), none for a massless
    one without (a static constraint).

    Examples
    --------
    >>> finite_count(np.diag([1.0, 0.0, 0.0]), np.diag([0.1, 2.0, 0.0]))
    3
    """
    massless = _sums(m, 1) == 0.0
    return int(2 * np.sum(~massless) + np.sum(massless & ~static_coordinates(m, d)))


def _shift_invert(m, d, c, sigma: complex):
    import scipy.sparse.linalg  # the sparse solvers (0.4 s to import with scipy.sparse) where the sparse work starts

    n = m.shape[0]
    q = scipy.sparse.csc_matrix(c + sigma * d + sigma * sigma * m)
    try:
        lu = scipy.sparse.linalg.splu(q)
    except RuntimeError:  # exactly singular: an eigenvalue at the shift
        raise np.linalg.LinAlgError(f"shift: the dynamic stiffness is singular at the shift {sigma}") from None
    dm = scipy.sparse.csr_matrix(d + sigma * m)

    def matvec(z):
        z = np.asarray(z).ravel()
        b1, b2 = z[:n], m @ z[n:]
        w1 = -lu.solve(b2 + dm @ b1)
        return np.concatenate([w1, b1 + sigma * w1])

    return scipy.sparse.linalg.LinearOperator((2 * n, 2 * n), matvec=matvec, dtype=np.result_type(float, sigma))


def quadratic_modes(m, d, c, k: int, sigma: complex = 0.0, v0=None, tol: float = 0.0):
    """The ``k`` eigenvalues of ``lambda^2 M + lambda D + C`` nearest ``sigma`` and their vectors.

    Parameters
    ----------
    m, d, c : sparse or dense (n, n)
        Mass, damping and stiffness at one speed (real).
    k : int
        How many eigenvalues (a conjugate pair counts two); at most ``2 n - 2`` and
        :func:`finite_count`.
    sigma : float or complex
        The shift (real: real arithmetic and conjugate pairs; ``i omega``: the modes near the
        frequency omega, in complex arithmetic).
    v0 : ndarray (2n,), optional
        ARPACK's start vector (a neighbouring speed's modes: a warm start).
    tol : float
        ARPACK's relative accuracy (0: machine precision).

    Returns
    -------
    lam : ndarray (k,) complex
        Sorted by distance from ``sigma``.
    z : ndarray (2n, k) complex
        The eigenvectors of the linearisation, ``(x, lambda x)``, unit 2-norm.

    Examples
    --------
    One mass on a spring and a dashpot: lambda = -c/2m +- i sqrt(k/m - (c/2m)^2).

    >>> lam, _ = quadratic_modes(np.eye(2), 0.2 * np.eye(2), 4.0 * np.eye(2) + np.diag([0.0, 5.0]), 2)
    >>> np.round(lam, 6).tolist()
    [(-0.1+1.997498j), (-0.1-1.997498j)]
    """
    import scipy.sparse.linalg  # the sparse solvers (0.4 s to import with scipy.sparse) where the sparse work starts

    n = m.shape[0]
    m, d, c = scipy.sparse.csr_matrix(m), scipy.sparse.csr_matrix(d), scipy.sparse.csr_matrix(c)
    finite = finite_count(m, d)
    top = min(2 * n - 2, finite)
    if not 1 <= k <= top:
        raise ValueError(f"modes: need 1 <= k <= {top} eigenvalues for {n} coordinates ({finite} finite "
                         f"eigenvalues), got {k}")
    sigma = complex(sigma) if np.iscomplexobj(sigma) and complex(sigma).imag else float(np.real(sigma))
    op = _shift_invert(m, d, c, sigma)
    # a fixed start vector where none is given: the same modes on every run (ARPACK's own is random)
    v0 = np.random.default_rng(0).standard_normal(2 * n) if v0 is None else np.asarray(v0)
    v0 = v0.astype(op.dtype)
    if finite < 2 * n:  # massless coordinates: start in the operator's range
        v0 = op.matvec(v0)
    for ncv in (max(2 * k + 1, 20), max(4 * k + 1, 60)):  # more Lanczos vectors if a cluster stalls it
        try:
            nu, z = scipy.sparse.linalg.eigs(op, k=k, which="LM", v0=v0, tol=tol, ncv=min(2 * n, ncv),
                                             maxiter=max(1000, 20 * n))
            break
        except scipy.sparse.linalg.ArpackNoConvergence:
            continue
    else:
        raise np.linalg.LinAlgError(f"modes: the Arnoldi iteration did not converge to {k} eigenvalues near {sigma}")
    lam = sigma + 1.0 / nu
    order = np.lexsort((-lam.imag, np.round(np.abs(lam - sigma), 9)))
    z = z[:, order]
    return lam[order], z / np.linalg.norm(z, axis=0)
