"""Hill's method: Floquet exponents of the periodic rotor from its harmonics (a second route to Floquet).

The equations ``M q'' + D q' + C q = 0`` with ``D = D0 + Omega D1``,
``C = K0 + Omega K1 + Omega^2 K2`` are periodic in the phase ``phi = Omega t``
with period ``pi`` (``T = pi / Omega``, fundamental frequency ``w = 2 Omega``), or ``2 pi`` with a
breathing crack (``w = Omega``; below, read ``e^(i k phi)`` for ``e^(2 i k phi)`` there).
Each coefficient is a Fourier series ``X(phi) = sum_k X_k e^(2 i k phi)``: two
harmonics ``k = +-1`` exactly (``X_(+-1) = (Xc -+ i Xs) / 2``) where the parts
are affine in ``cos 2phi, sin 2phi`` (bearings with mass, the asymmetric shaft in
the fixed frame, a periodic mass matrix included), more where the massless
anisotropic bearings are condensed phase by phase (rational in the phase): those
are sampled on a phase grid and transformed (FFT), harmonics kept down to
:data:`COEFF_TOL` of the largest.  With Floquet's form
``q = e^(lambda t) sum_j q_j e^(i j w t)``, ``j = -N..N`` (the truncation), harmonic
balance gives the quadratic eigenproblem (Lazarus and Thomas 2010)

    sum_j [ M_(k-j) (lambda + i j w)^2 + D_(k-j) (lambda + i j w) + C_(k-j) ] q_j = 0,

block-Toeplitz in the harmonics: block-tridiagonal where the parts are affine,
banded otherwise.  It is solved in the first-order form with ``v_j = (lambda + i j w) q_j``,
``lambda q_j = -i j w q_j + v_j`` and
``lambda sum_j M_(k-j) v_j = -sum_j [(D_(k-j) + i j w M_(k-j)) v_j + C_(k-j) q_j]``, whose
entries grow like ``j w`` (the plain companion form's ``(j w)^2`` costs digits).  Massless damped
bearing coordinates give a singular ``M_H``: their ``v_j`` rows are constraints, eliminated before the
dense eigensolver (``HillSystem._deflated``), so that only the finite exponents are computed.  The dense
solver takes the pencil in the real coefficients of ``cos(j w t), sin(j w t)`` (``_RealHarmonics``, a unitary
change of the harmonics): real equations give a real pencil there, whose eigenproblem costs a third of the
complex one's.
Every exponent appears ``2N + 1`` times, shifted by ``i j w``; the one kept is
the copy whose eigenvector has the largest weight ``||q_0||^2 / ||q||^2`` in the
central harmonic (Bentvelsen and Lazarus 2018): the ``n_state`` largest weights,
each a different exponent (near ``Omega = omega_k`` an eigenvector splits about
evenly between two harmonics, and both copies of one exponent would otherwise
outweigh every copy of another; seen on Fig. 2.18a at 87.5 rad/s).  Its
multiplier is ``mu = exp(lambda T)``.

Truncation: ``N`` starts at :data:`N_START` and doubles until the selected
multipliers change by less than ``tol_truncation`` (times ``T``, so that it is
an error of the exponents) from the previous ``N``; the result reports both ``N``
and that change (``truncation_change``).  For large models
``solver="sparse"`` finds the ``k`` exponents nearest to given shifts by
shift-invert Arnoldi on the sparse Hill matrix (one LU per shift).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from anisorotor.analysis.dominant import DominantShape, from_harmonics, with_dominant
from anisorotor.equations import as_equations
from anisorotor.numerics.scanning import RHO_TOL, outside_unit_circle
from anisorotor.equations import LinearSystem, phase

__all__ = ["hill", "HillResult", "HillSystem", "SparseHarmonics", "N_START", "COEFF_TOL"]

#: first truncation tried (harmonics -N..N)
N_START = 4
#: harmonics of the coefficients smaller than this (relative to the largest coefficient) are dropped
COEFF_TOL = 1e-13
#: two Hill eigenvalues are copies of one exponent where ``|exp((l1 - l2) T) - 1|`` is below this
SAME_EXPONENT = 1e-7
#: the largest truncation the automatic choice may reach
N_MAX = 64
#: the most phase samples taken for the coefficients' Fourier series
MAX_SAMPLES = 1024
_KEYS = ("M", "D0", "D1", "K0", "K1", "K2")


class SparseHarmonics:
    """The Fourier coefficients of equations whose phase parts are exact (:class:`~anisorotor.equations.LinearSystem`:
    bearings with mass, a distributed shaft), as scipy.sparse matrices: ``X_0 = X``, ``X_(+-k) = (Xc -+ i Xs) / 2``
    for each part ``Xc cos(r k phi) + Xs sin(r k phi)``, ``r = 2 pi / period``; harmonics whose every matrix is
    below :data:`COEFF_TOL` of the largest mean coefficient are dropped.  What :class:`HillSystem` takes its
    harmonics from where the parts are exact (sampling and transforming the phase dependence is for the
    phase-wise condensed equations), and what the harmonic balance
    (:func:`anisorotor.analysis.response.harmonic_balance`) and the sparse Hill solver assemble from without a dense
    matrix.  Equations with a switching part (a Gasch crack) or a phase dependence that is not exact raise
    ValueError.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> from anisorotor.equations import as_equations
    >>> rotor = load_case("flexible3-mu03", ['model.shaft="distributed"', "material.density=7800"])
    >>> sh = SparseHarmonics(as_equations(rotor, "rotating"))
    >>> sh.n, sh.bandwidth, sh.order
    (12, 1, 2)
    """

    def __init__(self, eq):
        import scipy.sparse as sp


        if not isinstance(eq, LinearSystem):
            raise ValueError("hill: phase-wise condensed equations have no exact sparse Fourier series")
        self.order = int(round(2.0 * np.pi / float(eq.phase_period)))
        self.n, self.dofs = eq.n, eq.dofs
        self.parts = {}
        for base in _KEYS:
            d = {0: sp.csr_matrix(eq.mats[base], dtype=complex)}
            for key in phase.parts(eq.mats, base):
                _, order, kind, gate = phase.parse(key)
                if gate is not None or order % self.order:
                    raise ValueError("hill: a switching part has no finite Fourier series")
                x = sp.csr_matrix(eq.mats[key], dtype=complex)
                k, c = order // self.order, (0.5 if kind == "c" else -0.5j)
                d[k] = d.get(k, 0) + c * x
                d[-k] = d.get(-k, 0) + np.conj(c) * x
            self.parts[base] = d

        def largest(x):
            return float(abs(x).max()) if x.nnz else 0.0

        scale = max(largest(d[0]) for d in self.parts.values()) or 1.0
        for d in self.parts.values():
            for k in [k for k in d if k and largest(d[k]) <= COEFF_TOL * scale]:
                del d[k]
        self.bandwidth = max(abs(k) for d in self.parts.values() for k in d)

    def dense(self) -> dict:
        """For each coefficient: (2B + 1, n, n) complex, harmonics ``-B..B`` (:attr:`HillSystem.parts`)."""
        b = self.bandwidth
        out = {}
        for key, d in self.parts.items():
            x = np.zeros((2 * b + 1, self.n, self.n), complex)
            for k, v in d.items():
                x[k + b] = v.toarray()
            out[key] = x
        return out

    def _block(self, k: int, coefficients):
        """``sum c X_k`` over ``(key, c)`` (None where no such harmonic)."""
        a = None
        for key, c in coefficients:
            if k in self.parts[key] and c != 0:
                a = c * self.parts[key][k] if a is None else a + c * self.parts[key][k]
        return a

    def balance(self, speed: float, harmonics: int):
        """The harmonic balance matrix (sparse CSC, ``n (2H + 1)``) of :mod:`anisorotor.analysis.response`."""
        import scipy.sparse as sp

        h = int(harmonics)
        blocks: list[list] = [[None] * (2 * h + 1) for _ in range(2 * h + 1)]
        for m in range(-h, h + 1):
            for k in range(-self.bandwidth, self.bandwidth + 1):
                mp = m - self.order * k
                if -h <= mp <= h:
                    w = mp * speed
                    blocks[m + h][mp + h] = self._block(k, (("M", -w * w), ("D0", 1j * w), ("D1", 1j * w * speed),
                                                            ("K0", 1.0), ("K1", speed), ("K2", speed * speed)))
        return sp.bmat(blocks, format="csc", dtype=complex)

    def pencil(self, speed: float, truncation: int):
        """The sparse companion pencil ``(A, B)`` of the Hill eigenproblem (:meth:`HillSystem.matrices`)."""
        import scipy.sparse as sp

        n, b, big_n = self.n, self.bandwidth, int(truncation)
        size, w = 2 * big_n + 1, self.order * speed
        mh: list[list] = [[None] * size for _ in range(size)]
        dh: list[list] = [[None] * size for _ in range(size)]
        ch: list[list] = [[None] * size for _ in range(size)]
        for k in range(-big_n, big_n + 1):
            for j in range(max(-big_n, k - b), min(big_n, k + b) + 1):
                h = k - j
                mh[k + big_n][j + big_n] = self._block(h, (("M", 1.0),))
                dh[k + big_n][j + big_n] = self._block(h, (("D0", 1.0), ("D1", speed), ("M", 1j * j * w)))
                ch[k + big_n][j + big_n] = self._block(h, (("K0", 1.0), ("K1", speed), ("K2", speed * speed)))
        dim = n * size  # every diagonal block is there (the mean coefficients): bmat knows every size
        m_h, d_h, c_h = (sp.bmat(x, format="csc", dtype=complex) for x in (mh, dh, ch))
        eye = sp.identity(dim, format="csc", dtype=complex)
        shift = sp.diags(np.repeat(-1j * w * np.arange(-big_n, big_n + 1), n), format="csc")
        zero = sp.csc_matrix((dim, dim), dtype=complex)
        a = sp.bmat([[shift, eye], [-c_h, -d_h]], format="csc")
        return a, sp.bmat([[eye, zero], [zero, m_h]], format="csc")


class HillSystem:
    """A rotor (or periodic equations) prepared for Hill's method: Fourier coefficients of its parts.

    Attributes
    ----------
    parts : dict
        For each of ``M, D0, D1, K0, K1, K2``: (2B + 1, n, n) complex, harmonics ``-B..B`` of ``e^(2 i k phi)``.
    bandwidth : int
        ``B``: the highest harmonic kept (1 for parts affine in ``cos 2phi, sin 2phi``).
    sparse : SparseHarmonics or None
        The exact harmonics where the phase parts are exact (``exact=True``, the default), the sparse Hill
        solver's and the harmonic balance's; None where they are sampled on ``samples`` phases and
        transformed (the phase-wise condensed equations, or ``exact=False``).
    n_state : int
        Number of Floquet exponents (``2 n`` less the massless damped bearing coordinates).
    """

    def __init__(self, model, frame: str | None = None, samples: int = 64, exact: bool = True):
        self.equations = as_equations(model, frame)
        self.frame = self.equations.frame
        #: the period in phi (pi, or 2 pi with a breathing crack); the harmonics are of e^(i r k phi), r = 2 pi / it
        self.phase_period = float(self.equations.phase_period)
        self.order = int(round(2.0 * np.pi / self.phase_period))
        #: the exact sparse harmonics (:class:`SparseHarmonics`) where the phase parts are exact, else None
        self.sparse = None
        self._parts = None
        if exact:
            try:
                self.sparse = SparseHarmonics(self.equations)
            except ValueError:  # condensed phase by phase, or switching: sampled below
                pass
        if self.sparse is not None:
            pm = self.equations.at_phase(np.array([0.0]))
            self.dofs, self.n, self.n_state = pm.dofs, pm.n, pm.n_state
            self.bandwidth = self.sparse.bandwidth
            return
        while True:  # sample finer until the top half of the harmonics is negligible (a rational phase dependence)
            raw, scale, tail, pm = self._sampled(samples)
            if tail <= 1e-10 * scale or 2 * samples > MAX_SAMPLES:
                break
            samples *= 2
        if tail > 1e-10 * scale:
            raise ValueError(f"hill: the phase dependence needs more than {samples // 2} harmonics (those above "
                             f"{samples // 4} still reach {tail / scale:.1e} of the largest; a switching crack "
                             "has no finite Fourier series): use the monodromy (floquet)")
        self.dofs, self.n, self.n_state = pm.dofs, pm.n, pm.n_state
        mag = np.array([max(float(np.abs(raw[k][j]).max()), float(np.abs(raw[k][-j]).max()))
                        for j in range(samples // 2) for k in _KEYS]).reshape(samples // 2, len(_KEYS)).max(axis=1)
        keep = np.flatnonzero(mag > COEFF_TOL * scale)
        self.bandwidth = int(keep.max()) if keep.size else 0
        b = self.bandwidth
        order = np.r_[np.arange(-b, 0) % samples, np.arange(0, b + 1)]
        self._parts = {k: raw[k][order] for k in _KEYS}

    def at_speed(self, speed: float) -> "HillSystem":
        """The Hill system valid at ``speed``: this one, whose equations hold at every speed."""
        return self

    @property
    def parts(self) -> dict:
        """For each of ``M, D0, D1, K0, K1, K2``: (2B + 1, n, n) complex (dense; made once where exact)."""
        if self._parts is None:
            assert self.sparse is not None  # sampled harmonics are made in __init__
            self._parts = self.sparse.dense()
        return self._parts

    def _sampled(self, samples: int):
        """Fourier coefficients (wrapped, ``k = 0..samples-1``) of each coefficient on ``samples`` phases, the
        largest mean coefficient, and the largest harmonic in the top half (orders ``samples/4 .. samples/2``).
        """
        pm = self.equations.at_phase(np.arange(samples) * self.phase_period / samples)
        raw = {}
        for key in _KEYS:
            x = np.asarray(getattr(pm, key), dtype=float)
            x = np.broadcast_to(x, (samples,) + x.shape[-2:]) if x.ndim == 2 else x
            raw[key] = np.fft.fft(x, axis=0) / samples
        scale = max(float(np.abs(raw[k][0]).max()) for k in _KEYS) or 1.0
        top = np.r_[samples // 4:samples // 2 + 1, -(samples // 2) + 1:-(samples // 4) + 1]
        tail = max(float(np.abs(raw[k][top]).max()) for k in _KEYS)
        return raw, scale, tail, pm

    def blocks(self, speed: float):
        """Harmonics (2B + 1, n, n) of M, D and C at ``speed``."""
        p = self.parts
        return p["M"], p["D0"] + speed * p["D1"], p["K0"] + speed * p["K1"] + speed**2 * p["K2"]

    def matrices(self, speed: float, truncation: int, sparse: bool = False):
        """The companion pencil ``(A, B)`` of the Hill eigenproblem, size ``2 n (2N + 1)``."""
        import scipy.sparse as sp

        if sparse and self.sparse is not None:  # no dense block of a large model
            return self.sparse.pencil(speed, truncation)

        m, d, c = self.blocks(speed)
        n, b, N = self.n, self.bandwidth, int(truncation)
        w = self.order * speed
        rows, cols, mv, dv, cv = [], [], [], [], []
        for k in range(-N, N + 1):
            for j in range(max(-N, k - b), min(N, k + b) + 1):
                h = k - j + b
                rows.append(k + N)
                cols.append(j + N)
                mv.append(m[h])
                dv.append(d[h] + 1j * j * w * m[h])
                cv.append(c[h])
        size = 2 * N + 1

        def assemble(vals):
            blk = sp.bsr_matrix((np.array(vals), np.array(cols), _indptr(rows, size)), shape=(n * size, n * size))
            return blk.tocsc()

        mh, dh, ch = assemble(mv), assemble(dv), assemble(cv)
        eye = sp.identity(n * size, format="csc", dtype=complex)
        shift = sp.diags(np.repeat(-1j * w * np.arange(-N, N + 1), n), format="csc")
        zero = sp.csc_matrix((n * size, n * size), dtype=complex)
        # v_j = (lambda + i j w) q_j: entries grow like j w, not (j w)^2 (module notes)
        a = sp.bmat([[shift, eye], [-ch, -dh]], format="csc")
        bm = sp.bmat([[eye, zero], [zero, mh]], format="csc")
        return (a, bm) if sparse else (a.toarray(), bm.toarray())

    def eigen(self, speed: float, truncation: int, solver: str = "dense", shifts=None, k: int = 6,
              vectors: bool = False):
        """All (dense) or the shift-nearest (sparse) Hill eigenvalues and their central-harmonic weights; with
        ``vectors`` also the eigenvectors' harmonics ``q`` (2N + 1, n, count), ``j = -N..N``.
        """
        a, b = self.matrices(speed, truncation, sparse=(solver == "sparse"))
        real = None
        if solver == "dense":
            real = _RealHarmonics(self.n, truncation)
            ra, rb = real.of(a), real.of(b)
            if ra is None or rb is None:  # equations that are not real: the complex pencil
                real = None
            else:
                a, b = ra, rb
            a, b = self._deflated(a, b, truncation)
            lam, vec = np.linalg.eig(a) if b is None else scipy.linalg.eig(a, b)  # b None: M_H invertible
        else:
            lam, vec = _shift_invert(a, b, shifts, k)
        ok = np.isfinite(lam)
        lam, vec = lam[ok], vec[:, ok]
        q = vec[: self.n * (2 * truncation + 1)]
        q = (q if real is None else real.back(q)).reshape(2 * truncation + 1, self.n, -1)
        energy = np.sum(np.abs(q) ** 2, axis=1)
        weights = energy / np.maximum(energy.sum(axis=0), 1e-300)
        return (lam, weights, q) if vectors else (lam, weights)

    def _deflated(self, a, b, truncation: int):
        """The dense pencil as a standard eigenproblem ``(B^-1 A, None)`` where that is exact, else ``(A, B)``.

        ``B = diag(I, M_H)``; a coordinate without mass in any harmonic (a massless damped bearing) makes the
        rows of its ``v_j`` constraints, ``0 = A_EK x_K + A_EE v_E``: eliminated (``A_EE`` is its damping's
        block-Toeplitz matrix), they leave ``(A_KK - A_KE A_EE^-1 A_EK) x_K = lambda B_KK x_K`` with
        ``B_KK = diag(I, M_H)`` of the coordinates with mass, invertible: the finite eigenvalues only, and
        the ``q_j`` (all kept) unchanged; a standard eigenproblem costs a third of the QZ of the pencil.
        """
        half = a.shape[0] // 2
        if self.n_state < 2 * self.n:
            m = self.parts["M"]
            free = np.flatnonzero(np.all(m == 0, axis=(0, 2)) & np.all(m == 0, axis=(0, 1)))
            if free.size != 2 * self.n - self.n_state:  # the singular M_H is not from massless coordinates
                return a, b
            z = half + (np.arange(2 * truncation + 1)[:, None] * self.n + free[None, :]).ravel()
            keep = np.setdiff1d(np.arange(a.shape[0]), z)  # every q_j first, then the v_j with mass
            try:
                elim = np.linalg.solve(a[np.ix_(z, z)], a[np.ix_(z, keep)])
            except np.linalg.LinAlgError:
                return a, b
            a = a[np.ix_(keep, keep)] - a[np.ix_(keep, z)] @ elim
            b = b[np.ix_(keep, keep)]
        try:
            a[half:] = np.linalg.solve(b[half:, half:], a[half:])
        except np.linalg.LinAlgError:
            return a, b
        return a, None


class _RealHarmonics:
    """The unitary change ``U`` from the harmonics ``x_j`` (``j = -N..N``, each ``n`` coordinates, for ``q`` and
    for ``v``) to the real coefficients of ``1, cos(j w t), sin(j w t)``: ``a_j = (x_j + x_-j) / sqrt 2``,
    ``b_j = -i (x_j - x_-j) / sqrt 2``.  The Hill pencil of real equations (``X_-k = conj(X_k)``) is real in
    them, and LAPACK's real eigensolver takes about a third of the complex one's time
    (``benchmarks/hill_dense.py``); the eigenvalues are the same, the eigenvectors mapped back (:meth:`back`).
    """

    def __init__(self, n: int, truncation: int):
        import scipy.sparse as sp

        N = int(truncation)
        h = np.arange(1, N + 1)
        plus, minus, zero = (((j + N)[:, None] * n + np.arange(n)[None, :]).ravel() for j in (h, -h, np.zeros(1, int)))
        r = 1.0 / np.sqrt(2.0)
        rows = np.concatenate([zero, minus, minus, plus, plus])  # a_j in the slot of x_-j, b_j in that of x_j
        cols = np.concatenate([zero, plus, minus, plus, minus])
        vals = np.concatenate([np.ones(zero.size), np.full(2 * minus.size, r), np.full(plus.size, -1j * r),
                               np.full(plus.size, 1j * r)])
        self.u = sp.csr_matrix((vals, (rows, cols)), shape=(zero.size + 2 * plus.size,) * 2)
        self.uu = sp.block_diag([self.u, self.u], format="csr")  # q and v alike

    def of(self, m):
        """``U m U^H`` (both halves), real; None where it is not real to round-off (equations not real)."""
        t = np.asarray((self.uu @ (self.uu @ m).conj().T).conj().T)
        if np.abs(t.imag).max(initial=0.0) > 1e-12 * max(np.abs(t).max(initial=0.0), 1e-300):
            return None
        return np.ascontiguousarray(t.real)

    def back(self, q) -> np.ndarray:
        """The ``q`` part of eigenvectors in the harmonics ``x_j``: ``U^H`` applied to it."""
        return np.asarray(self.u.conj().T @ q)


def _indptr(rows, size):
    counts = np.bincount(np.asarray(rows), minlength=size)
    return np.r_[0, np.cumsum(counts)]


def _shift_invert(a, b, shifts, k):
    """Eigenpairs of ``a z = lambda b z`` nearest to each shift: Arnoldi on ``(a - s b)^-1 b``."""
    import scipy.sparse.linalg as sla

    if shifts is None or len(np.atleast_1d(shifts)) == 0:
        raise ValueError("shifts: the sparse Hill solver needs the exponents of interest (complex shifts)")
    lams, vecs = [], []
    for s in np.atleast_1d(np.asarray(shifts, dtype=complex)):
        lu = sla.splu((a - s * b).tocsc())
        op = sla.LinearOperator(a.shape, matvec=lambda x, lu=lu: lu.solve(b @ x), dtype=complex)
        nu, v = sla.eigs(op, k=min(k, a.shape[0] - 2), which="LM")
        lams.append(s + 1.0 / nu)
        vecs.append(v)
    return np.concatenate(lams), np.concatenate(vecs, axis=1)


def _select(lam, weights, count, period, repeats: bool = True):
    """The ``count`` eigenvalues with the largest central-harmonic weight, by descending weight, each a
    different exponent: a copy of one already taken (equal to it plus a non-zero multiple of ``2 pi i / T``) is
    passed over.  Near ``Omega = omega_k`` an eigenvector splits about evenly between two harmonics, and both
    copies of one exponent outweigh every copy of another.  An exponent equal to one taken without a shift is a
    repeated one (an isotropic rotor's forward and backward whirl of one frequency in the fixed frame): each
    counts, unless not ``repeats`` (eigenvalues that can be found twice: by several shifts).
    """
    centre = weights.shape[0] // 2
    w0 = weights[centre]
    keep = []
    taken = np.zeros(0, complex)
    for i in np.argsort(-w0, kind="stable"):
        d = lam[i] - taken
        shift = np.rint(d.imag * period / (2.0 * np.pi))
        if taken.size and np.any((_multiplier_ratio(d, period) <= SAME_EXPONENT) & ((shift != 0) | (not repeats))):
            continue
        keep.append(int(i))
        taken = np.append(taken, lam[i])
        if len(keep) == count:
            break
    return lam[keep], w0[keep]


def _multiplier_ratio(difference, period):
    """``|exp(difference T) - 1|``: how far apart two exponents' multipliers are, relative to one of them.  A
    ratio beyond the floating-point range (the far copies of a truncated Hill spectrum, ``Re`` of 1e3 / T and
    more) is infinite: as far apart as can be, which is what the comparisons need, so no overflow is reported.
    """
    with np.errstate(over="ignore", invalid="ignore"):  # inf + nan j past the range: its modulus is inf
        return np.abs(np.expm1(difference * period))


def _exponent_change(l1, l2, period):
    """Largest change of exponents between two sets, matched modulo ``2 pi i / T`` (via multipliers)."""
    if l1.size == 0 or l2.size == 0:
        return 0.0
    cost = _multiplier_ratio(l1[:, None] - l2[None, :], period) / period
    # scipy.optimize (a quarter of a second to import) where it is used, not at every import of the analyses
    from scipy.optimize import linear_sum_assignment

    # an infinite ratio (a stiff exponent's far copy) stands in as a huge finite one: the matching refuses a
    # matrix whose every assignment takes an infinite cost ("cost matrix is infeasible"); such a change is inf
    i, j = linear_sum_assignment(np.minimum(cost, _FAR))
    change = float(cost[i, j].max())
    return change if change < _FAR else float("inf")


#: a cost the exponents' matching takes for an infinite one (finite summed over any matrix a Hill system has)
_FAR = 1e250


@dataclass
class HillResult:
    """Hill's method at one speed.

    Attributes
    ----------
    speed : float
        Omega (rad/s).
    period : float
        T = pi / Omega (s).
    frame : str
    exponents : ndarray (n_state,)
        Floquet exponents lambda (1/s), the central copies, by descending real part.
    multipliers : ndarray (n_state,)
        ``exp(lambda T)``.
    central_weight : ndarray (n_state,)
        Weight of the central harmonic in each exponent's eigenvector.
    spectral_radius : float
    classification : str
        ``"stable"``, ``"metastable"`` or ``"unstable"`` (as :mod:`anisorotor.analysis.floquet`).
    tolerance : float
    truncation : int
        Harmonics ``-N..N`` used.
    truncation_change : float or None
        Largest change of an exponent (1/s, modulo ``2 Omega i``) from the previous truncation.
    bandwidth : int
        Harmonics of the coefficients (1: block-tridiagonal Hill matrix).
    solver : str
        ``"dense"`` (all exponents) or ``"sparse"`` (those nearest to the shifts).
    all_eigenvalues, all_weights : ndarray
        Every Hill eigenvalue and its central weight (for the plot).
    dominant : DominantShape or None
        The solution of the multiplier of largest modulus at ``t = 0`` from its eigenvector's harmonics, with its
        displacements at every node and its whirl (:mod:`anisorotor.analysis.dominant`); None without exponents.
    """

    speed: float
    period: float
    frame: str
    exponents: np.ndarray
    multipliers: np.ndarray
    central_weight: np.ndarray
    spectral_radius: float
    classification: str
    tolerance: float
    truncation: int
    truncation_change: float | None
    bandwidth: int
    solver: str = "dense"
    all_eigenvalues: np.ndarray = field(default_factory=lambda: np.zeros(0, complex))
    all_weights: np.ndarray = field(default_factory=lambda: np.zeros(0))
    dominant: DominantShape | None = None

    @property
    def stable(self) -> bool:
        return self.classification != "unstable"

    def to_dict(self) -> dict:
        return {"speed": self.speed, "period": self.period, "frame": self.frame, "method": "hill",
                "exponents": [[float(x.real), float(x.imag)] for x in self.exponents],
                "multipliers": [[float(x.real), float(x.imag)] for x in self.multipliers],
                "central_weight": [float(x) for x in self.central_weight],
                "spectral_radius": self.spectral_radius, "stable": self.stable,
                "classification": self.classification, "tolerance": self.tolerance,
                "truncation": self.truncation, "truncation_change": self.truncation_change,
                "bandwidth": self.bandwidth, "solver": self.solver,
                "dominant": None if self.dominant is None else self.dominant.to_dict()}

    def to_xarray(self):
        import xarray as xr

        k = np.arange(self.exponents.size)
        ds = xr.Dataset(
            {"exponent_real": ("exponent", self.exponents.real, {"units": "1/s"}),
             "exponent_imag": ("exponent", self.exponents.imag, {"units": "rad/s"}),
             "multiplier_real": ("exponent", self.multipliers.real),
             "multiplier_imag": ("exponent", self.multipliers.imag),
             "central_weight": ("exponent", self.central_weight)},
            coords={"exponent": k},
            attrs={"speed": self.speed, "speed_units": "rad/s", "period": self.period, "frame": self.frame,
                   "method": "hill", "spectral_radius": self.spectral_radius,
                   "classification": self.classification, "tolerance": self.tolerance,
                   "truncation": self.truncation, "bandwidth": self.bandwidth, "solver": self.solver,
                   "truncation_change": -1.0 if self.truncation_change is None else self.truncation_change})
        return with_dominant(ds, self.dominant)

    def plot(self, ax=None, **kw):
        """Every Hill eigenvalue in the complex plane, shaded by its central weight, the selected ones
        marked; into ``ax`` or a new figure.  Returns the Figure and saves nothing.
        """
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 5)) if ax is None else (ax.figure, ax)
        lam = self.all_eigenvalues
        sc = ax.scatter(lam.real, lam.imag, c=self.all_weights, cmap="viridis", s=10, vmin=0, vmax=1, **kw)
        ax.plot(self.exponents.real, self.exponents.imag, "o", mfc="none", mec="C3", label="central (selected)")
        fig.colorbar(sc, ax=ax, label="central-harmonic weight")
        ax.axvline(0.0, color="0.6", lw=0.8)
        ax.set_xlabel("Re(lambda) [1/s]")
        ax.set_ylabel("Im(lambda) [rad/s]")
        ax.set_title(f"Hill, Omega = {self.speed:g} rad/s, N = {self.truncation}")
        ax.legend(fontsize=8)
        return fig


def hill(model, speed: float, frame: str | None = None, truncation: int | None = None,
         tol_truncation: float = 1e-8, tol: float = RHO_TOL, solver: str = "dense", shifts=None,
         k: int = 6, check: bool = True) -> HillResult:
    """Floquet exponents at one speed by Hill's method (module notes).

    Parameters
    ----------
    model : Rotor, equations or HillSystem
    speed : float
        Omega in rad/s, > 0.
    frame : {"rotating", "fixed"}, optional
    truncation : int, optional
        Harmonics ``-N..N``; default: doubled from :data:`N_START` until the exponents change by
        less than ``tol_truncation`` (1/s).
    tol : float
        Tolerance of the classification on the spectral radius.
    solver : {"dense", "sparse"}
        ``"sparse"``: the ``k`` eigenvalues nearest to each of ``shifts`` (shift-invert), of which
        those whose central weight is the largest of their harmonics are kept.
    check : bool
        With a given ``truncation``, also solve with half of it and report the change.

    Examples
    --------
    Fig. 2.18a, mu_W = 0.3, at the first natural frequency (compare :func:`anisorotor.analysis.floquet.floquet`):

    >>> from anisorotor import load_case
    >>> from anisorotor.analysis.modal import natural_frequencies
    >>> rotor = load_case("flexible3-mu03")
    >>> res = hill(rotor, natural_frequencies(rotor)[0])
    >>> res.classification, round(res.spectral_radius, 5), res.bandwidth > 1
    ('unstable', 1.10348, True)
    >>> res.truncation, res.truncation_change < 1e-8
    (16, True)
    """
    if not (np.isfinite(speed) and speed > 0):
        raise ValueError(f"speed: Hill's method needs a speed > 0 rad/s (the period is pi/speed or 2 pi/speed), "
                         f"got {speed}")
    if solver not in ("dense", "sparse"):
        raise ValueError(f"solver: 'dense' or 'sparse', got {solver!r}")
    if truncation is not None and int(truncation) < 1:
        raise ValueError(f"truncation: need at least one harmonic, got {truncation}")
    positions = getattr(model, "node_positions", None)
    model = model.at_speed(speed)  # a rotor, equations or Hill system: any tabulated coefficient at this speed
    hs = model if isinstance(model, HillSystem) else HillSystem(model, frame)
    period = hs.phase_period / speed
    count = hs.n_state

    def solve(n):
        lam, wts, q = hs.eigen(speed, n, solver, shifts, k, vectors=True)
        if solver == "sparse":  # keep the copies whose central harmonic dominates
            centre = wts.shape[0] // 2
            own = wts[centre] >= wts.max(axis=0) - 1e-12
            sel_l, sel_w = _unique(lam[own], wts[centre][own], period)
        else:
            sel_l, sel_w = _select(lam, wts, count, period)
        return sel_l, sel_w, lam, wts[wts.shape[0] // 2], q

    n, (sel, w0, lam, wall, q), change = _truncated(solve, truncation, check, tol_truncation, period)
    order = np.argsort(-sel.real, kind="stable")
    sel, w0 = sel[order], w0[order]
    mu = np.exp(sel * period)
    rho = float(np.abs(mu).max()) if mu.size else 0.0
    cls = "unstable" if outside_unit_circle(rho, tol) else ("stable" if rho < 1.0 - tol else "metastable")
    dominant = None
    if mu.size:  # the eigenvector of the multiplier of largest modulus: a column of lam holding that exponent
        i = int(np.argmax(np.abs(mu)))
        at = int(np.flatnonzero(lam == sel[i])[0])
        dominant = from_harmonics(hs.equations, speed, sel[i], mu[i], q[:, :, at], hs.order * speed, positions)
    return HillResult(float(speed), period, hs.frame, sel, mu, w0, rho, cls, tol, n, change, hs.bandwidth,
                      solver, lam, wall, dominant)


def _truncated(solve, truncation, check: bool, tol_truncation: float, period: float):
    """``(N, solve(N), change)``: the truncation given (the change from half of it where ``check``), or doubled
    from :data:`N_START` until the selected exponents change by less than ``tol_truncation`` (module notes).
    """
    if truncation is not None:
        n = int(truncation)
        out = solve(n)
        prev = solve(max(1, n // 2))[0] if (n >= 2 and check) else None
        return n, out, (_exponent_change(out[0], prev, period) if prev is not None else None)
    n = N_START
    prev = solve(max(1, n // 2))[0]
    while True:
        out = solve(n)
        change = _exponent_change(out[0], prev, period)
        if change < tol_truncation or 2 * n > N_MAX:
            return n, out, change
        prev, n = out[0], 2 * n


def _unique(lam, w0, period):
    """Eigenvalues found from several shifts, copies of one exponent (modulo 2 pi i / T) merged."""
    return _select(lam, w0[None, :], lam.size, period, repeats=False)
