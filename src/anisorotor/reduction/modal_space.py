"""The modal space the error-controlled reductions take their bases from (:class:`ModalSpace`).

The undamped modes of the phase-mean equations at rest (:func:`phase_mean`), static correction vectors where
the phase variation acts, and estimates of the modes a basis leaves out.  The Floquet reduction
(:mod:`anisorotor.analysis.floquet`), the eigenvalue scan's (:mod:`anisorotor.reduction.growth`) and the time
integration's (:mod:`anisorotor.reduction.time_histories`) size their bases on it, up the one ladder of
:mod:`anisorotor.reduction.ladder`.
"""

from __future__ import annotations

import copy

import numpy as np
import scipy.linalg
import scipy.sparse

from anisorotor.equations.system import COEFFICIENTS, array_bytes

__all__ = ["ModalSpace", "phase_mean"]


def _stack(pm, key):
    x = np.asarray(getattr(pm, key))
    return x if x.ndim == 3 else x[None]


def phase_mean(eq, points: int = 8) -> tuple[dict, np.ndarray]:
    """The mean over one period of each coefficient matrix (``M, D0, ..., K3``, from ``at_phase`` at ``points``
    equal phases, one at a time), and the coordinates whose rows or columns vary with the phase.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> from anisorotor.equations import equations
    >>> mean, varying = phase_mean(equations(load_case("model3"), "fixed"))
    >>> mean["K0"].shape, varying.size  # an asymmetric shaft in the fixed frame: every coordinate varies
    ((4, 4), 4)
    """
    period = float(eq.phase_period)
    total: dict = {}
    first: dict = {}
    dev = np.zeros(0, dtype=bool)
    for phi in np.arange(points) * period / points:
        pm = eq.at_phase([phi])
        if pm.first_order.size:
            raise ValueError("reduce: equations with first-order (damped massless bearing) coordinates have no "
                             "modal space; give the bearings a mass or reduce=False")
        mats = {k: _stack(pm, k)[0] for k in COEFFICIENTS}
        if not total:
            total, first = {k: v.copy() for k, v in mats.items()}, mats
            dev = np.zeros(pm.n, dtype=bool)
            continue
        for k, v in mats.items():
            total[k] += v
            big = np.abs(v - first[k]) > 1e-9 * max(float(np.abs(first[k]).max(initial=0.0)), 1e-300)
            dev |= np.any(big, axis=0) | np.any(big, axis=1)
    return {k: v / points for k, v in total.items()}, np.flatnonzero(dev)


def _sparse_if_banded(x: np.ndarray):
    return scipy.sparse.csr_matrix(x) if np.count_nonzero(x) < 0.1 * x.size else x


class ModalSpace:
    """The undamped modes of the phase-mean equations at rest, and the bases a Floquet reduction takes from them.

    A basis of size ``k`` holds the ``k`` lowest mass-normalised modes of ``(K0, M)`` (their
    symmetric parts, mean over the period), at least ``max(2, k // 4)`` of the least damped other
    modes (a mode that the bearings do not damp decides the spectral radius wherever nothing is
    unstable) and, where the phase variation touches at most :data:`STATIC_MAX` coordinates
    (anisotropic bearings in the rotating frame), the residual static responses to unit loads
    there, ``sum_j phi_j phi_j^T e / omega_j^2`` over the modes not taken, orthonormalised (a
    static correction at the interface coordinates), and those to the ``loads`` given, whatever their
    count.  Modes go in pairs where the speed terms couple them (:meth:`partners`: the two planes
    of one shape, which the gyroscopic and Coriolis terms mix), in the basis and out of it.  The
    modes left out are estimated alone or with their partner (:meth:`omitted_multipliers`).
    Everything is computed in modal coordinates: the basis is ``modes @ coordinates(k)``.

    Parameters
    ----------
    eq : LinearSystem or PeriodicSystem
        The equations (no first-order coordinates).
    loads : array_like (n,) or (n, L), optional
        Load vectors whose residual static responses join the static vectors of every basis (the
        unbalance and gravity of a periodic steady state, :mod:`anisorotor.analysis.response`: the part of
        ``K^-1 f`` on the modes a basis leaves out, which the loads excite quasi-statically).
    least_damped : bool
        Whether each basis holds the least damped of the other modes (above; False: the lowest modes and the static
        vectors only, for a forced response, which the weakly damped high modes hardly enter).
    static_at : array_like of int, optional
        Coordinates that get the residual static responses to unit loads whatever the phase variation touches
        (a tabulated bearing's, whose terms change with speed: :meth:`shifted`).
    moments : int
        Static vectors of the ``loads`` to each order ``p = 1..moments``: the parts of ``(K^-1 M)^(p-1) K^-1 f``
        on the modes left out, ``sum_j phi_j phi_j^T f / omega_j^(2p)`` (a load at frequency ``w`` moves an omitted
        mode by ``phi_j^T f / (omega_j^2 - w^2)``, the series in ``(w / omega_j)^2`` of which these are the first
        terms).

    Examples
    --------
    >>> from anisorotor import load_case
    >>> from anisorotor.equations import equations
    >>> space = ModalSpace(equations(load_case("flexible3-mu03")))
    >>> space.n, space.basis(2).shape  # 2 modes and the 2 least damped others: all 4
    (4, (4, 4))
    """

    #: the most varying coordinates that get static correction vectors
    STATIC_MAX = 24
    #: whether a basis holds the least damped of the higher modes (what decides a spectral radius where nothing is
    #: unstable; a forced response does not need them)
    least_damped = True
    _KEYS = ("D0", "D1", "K0", "K1", "K2")

    def __init__(self, eq, loads=None, moments: int = 1, least_damped: bool = True, static_at=None):
        self.equations = eq
        self.least_damped = bool(least_damped)
        self.mean, self.varying = phase_mean(eq)
        m, k = self.mean["M"], self.mean["K0"]
        w2, self.modes = scipy.linalg.eigh(0.5 * (k + k.T), 0.5 * (m + m.T))
        self.frequencies = np.sqrt(np.clip(w2, 0.0, None))
        self.n = m.shape[0]
        at = self.varying if 0 < self.varying.size <= self.STATIC_MAX else np.zeros(0, dtype=int)
        at = np.union1d(at, np.zeros(0, dtype=int) if static_at is None else np.asarray(static_at, dtype=int))
        self._loads = self.modes[at].T  # Phi^T e: unit loads in modal coordinates
        self._shift: tuple | None = None  # (Phi rows, changes) of shifted(): the equations differ there
        if loads is not None:
            self._loads = self._with(loads, moments)
        self._xphi = {key: np.asarray(_sparse_if_banded(self.mean[key]) @ self.modes) for key in self._KEYS}
        #: the modal diagonals of the mean matrices (what a mode alone sees)
        self.diagonals = {key: np.einsum("ij,ij->j", self.modes, v) for key, v in self._xphi.items()}
        self.partner = self.partners()
        self._decay = self._alone(np.array([0.0]), np.arange(self.n))[0].real.max(axis=0)  # at rest

    def _with(self, loads, moments: int) -> np.ndarray:
        """The unit loads in modal coordinates with ``Phi^T f`` of ``loads`` (n, L) and ``Lambda^-(p-1) Phi^T f`` for
        their moments ``p = 2..moments``.
        """
        f = self.modes.T @ np.asarray(loads, dtype=float).reshape(self.n, -1)
        w2 = self.frequencies ** 2
        inv = np.where(w2 > 0, 1.0 / np.where(w2 > 0, w2, 1.0), 0.0)[:, None]
        return np.hstack([self._loads] + [f * inv ** p for p in range(max(1, int(moments)))])

    def with_loads(self, loads, moments: int = 1, least_damped: bool = True) -> "ModalSpace":
        """A copy of the space with the static vectors of ``loads`` (and their ``moments``, and ``least_damped``, as
        the constructor's) added: its modes as they are (no second eigensolution; the modes are the equations'
        alone, the loads only add static vectors).
        """
        out = copy.copy(self)
        out._loads, out.least_damped = self._with(loads, moments), bool(least_damped)
        return out

    def shifted(self, coords, changes: dict) -> "ModalSpace":
        """The space of equations that differ from its own by ``changes`` (``{key: (c, c)}``) on the coordinates
        ``coords`` alone (a tabulated bearing at another speed): the same modes, bases and static vectors (a
        basis serves both: its static vectors at ``coords`` take what the change does there statically), and the
        modal entries of the changed equations, which the left-out modes' estimates are made of.  The partners
        and the damping order of the modes stay its own.
        """
        out = copy.copy(self)
        phi = self.modes[np.asarray(coords, dtype=int)]
        kept = {key: np.asarray(v) for key, v in changes.items() if key in self._KEYS}
        out._shift = (phi, kept)
        out.diagonals = {key: v + (np.einsum("ij,ij->j", phi, kept[key] @ phi) if key in kept else 0.0)
                         for key, v in self.diagonals.items()}
        return out

    def _entry(self, key, i, j):
        out = np.einsum("ij,ij->j", self.modes[:, i], self._xphi[key][:, j])
        if self._shift is not None and key in self._shift[1]:
            phi, changes = self._shift
            out = out + np.einsum("ij,ij->j", phi[:, i], changes[key] @ phi[:, j])
        return out

    def partners(self, near: int = 3) -> np.ndarray:
        """Each mode's partner (-1: none): of its ``near`` neighbours in frequency on either side, the one that
        couples most through the speed terms relative to their frequency gap,
        ``|phi_i^T (D1 + K1 / omega_j) phi_j| / |omega_i - omega_j|``, where each is the other's.
        """
        n = self.n
        best = np.full(n, -1)
        top = np.zeros(n)
        scale = 1e-12 * max(float(self.frequencies.max(initial=0.0)), 1.0)
        for off in [o for o in range(-near, near + 1) if o]:
            i = np.arange(max(0, -off), min(n, n - off))
            j = i + off
            g = np.abs(self._entry("D1", i, j)) + np.abs(self._entry("K1", i, j)) / np.maximum(
                self.frequencies[j], 1e-300)
            strength = g / np.maximum(np.abs(self.frequencies[i] - self.frequencies[j]), scale)
            better = strength > top[i]
            best[i[better]], top[i[better]] = j[better], strength[better]
        ok = best >= 0
        mutual = ok & (best[np.where(ok, best, 0)] == np.arange(n))
        return np.where(mutual, best, -1)

    @property
    def nbytes(self) -> int:
        """Bytes of its mean matrices, modes and modal products."""
        return array_bytes(self.mean) + array_bytes(self._xphi) + self.modes.nbytes + self._loads.nbytes

    @property
    def static_size(self) -> int:
        return self._loads.shape[1]

    def _close(self, idx) -> np.ndarray:
        p = self.partner[idx]
        return np.union1d(idx, p[p >= 0])

    def selected(self, k: int) -> np.ndarray:
        """The modes of the basis of size ``k``: the lowest ``k`` and the least damped of the others, partners
        with them.
        """
        low = self._close(np.arange(min(k, self.n)))
        rest = np.setdiff1d(np.arange(self.n), low)
        out, want = low, low.size + (max(2, k // 4) if self.least_damped else 0)
        for j in rest[np.argsort(-self._decay[rest], kind="stable")]:
            if out.size >= want:
                break
            out = self._close(np.append(out, j))
        return out

    def size(self, k: int) -> int:
        """Coordinates of the basis of size ``k`` (modes and static vectors)."""
        chosen = self.selected(k)
        return chosen.size + self._static(chosen).shape[1]

    def _static(self, chosen) -> np.ndarray:
        """Orthonormal modal coordinates (n, s) of the residual static responses over the modes not chosen."""
        rest = np.setdiff1d(np.arange(self.n), chosen)
        w2 = self.frequencies[rest] ** 2
        if not self._loads.shape[1] or not rest.size or not np.all(w2 > 0):
            return np.zeros((self.n, 0))
        u, sv, _ = np.linalg.svd(self._loads[rest] / w2[:, None], full_matrices=False)
        u = u[:, sv > 1e-10 * sv.max(initial=0.0)]
        out = np.zeros((self.n, u.shape[1]))
        out[rest] = u
        return out

    def coordinates(self, k: int) -> np.ndarray:
        """Modal coordinates (n, size) of the basis of size ``k``: its modes, then the static vectors."""
        chosen = self.selected(k)
        pick = np.zeros((self.n, chosen.size))
        pick[chosen, np.arange(chosen.size)] = 1.0
        return np.hstack([pick, self._static(chosen)])

    def basis(self, k: int) -> np.ndarray:
        """The basis of size ``k`` on the coordinates of the equations (mass-orthonormal columns)."""
        return self.modes @ self.coordinates(k)

    def omitted(self, k: int) -> np.ndarray:
        """The modes a basis of size ``k`` leaves out: those not chosen, less as many as there are static
        vectors, those most of whose shape they hold (which keeps the count of multipliers that of the full
        equations).
        """
        chosen = self.selected(k)
        c = self._static(chosen)
        rest = np.setdiff1d(np.arange(self.n), chosen)
        share = np.sum(c[rest] ** 2, axis=1)
        return np.sort(rest[np.argsort(-share, kind="stable")[c.shape[1]:]])

    def _alone(self, speeds, idx) -> np.ndarray:
        """``lambda`` (2, S, m) of modes ``idx`` alone: ``lambda^2 + d lambda + c = 0`` with their modal diagonals
        ``d = d0 + Omega d1``, ``c = k0 + Omega k1 + Omega^2 k2`` of the mean equations.
        """
        w = np.atleast_1d(np.asarray(speeds, dtype=float))[:, None]
        g = {key: v[idx][None, :] for key, v in self.diagonals.items()}
        c = g["K0"] + w * g["K1"] + w * w * g["K2"]
        d = g["D0"] + w * g["D1"]
        root = np.sqrt(0.25 * d * d - c + 0j)
        return np.stack([-0.5 * d + root, -0.5 * d - root])

    def _pairs(self, speeds, i, j) -> np.ndarray:
        """``lambda`` (S, 4 m) of the mode pairs ``(i, j)`` alone: their 2 x 2 blocks of the mean equations."""
        blk = {key: np.stack([np.stack([self._entry(key, i, i), self._entry(key, i, j)], -1),
                              np.stack([self._entry(key, j, i), self._entry(key, j, j)], -1)], -2)
               for key in self._KEYS}  # (m, 2, 2)
        w = np.atleast_1d(np.asarray(speeds, dtype=float))[:, None, None, None]
        c = blk["K0"] + w * blk["K1"] + w * w * blk["K2"]
        d = blk["D0"] + w * blk["D1"]
        a = np.zeros(c.shape[:2] + (4, 4))
        a[..., :2, 2:] = np.eye(2)
        a[..., 2:, :2], a[..., 2:, 2:] = -c, -d
        return np.linalg.eigvals(a).reshape(w.shape[0], -1) if i.size else np.zeros((w.shape[0], 0), complex)

    def exponents(self, speeds, idx) -> np.ndarray:
        """``lambda`` (S, 2 m) of the modes ``idx``, each alone or with its partner where that is among them."""
        idx = np.asarray(idx, dtype=int)
        p = self.partner[idx]
        paired = (p >= 0) & np.isin(p, idx)
        first = idx[paired & (idx < p)]
        single = idx[~paired]
        lam = self._alone(speeds, single)
        return np.concatenate([lam[0], lam[1], self._pairs(speeds, first, self.partner[first])], axis=1)

    def omitted_multipliers(self, k: int, speeds) -> np.ndarray:
        """``exp(lambda T)`` (S, 2 m) of the ``m`` omitted modes (:meth:`exponents`)."""
        w = np.atleast_1d(np.asarray(speeds, dtype=float))
        lam = self.exponents(w, self.omitted(k))
        with np.errstate(divide="ignore"):
            return np.exp(lam * (float(self.equations.phase_period) / w)[:, None])

    def rest_growth(self, k: int) -> float:
        """The largest real part at rest of the omitted modes."""
        idx = self.omitted(k)
        return float(self.exponents(np.array([0.0]), idx).real.max(initial=-np.inf)) if idx.size else -np.inf
