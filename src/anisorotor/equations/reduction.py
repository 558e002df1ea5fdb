"""Reductors: they take equations and return smaller ones with the map back; the model never knows.

Static condensation (seed Sec. 2.8, Eqs. 2.116-2.120) removes the massless DOFs
``s`` of ``M q'' + D q' + C q = p``: their rows read ``C_sm q_m + C_ss q_s = 0``,
so ``q_s = -C_ss^-1 C_sm q_m`` (Eq. 2.118) and the retained DOFs see
``C_mm - C_ms C_ss^-1 C_sm`` (Eq. 2.120).  It is exact when the massless rows
carry only the speed-independent stiffness ``K0``.  Where that block varies
with the phase (a massless anisotropic bearing in the rotating frame, a massless
asymmetric shaft node in the fixed frame) the condensed matrices are rational,
not trigonometric, in the phase: :func:`condense` evaluates them on any grid of
phases, and :func:`static_condensation` is the same computation when one phase
serves all.  Massless DOFs with damping (a damped massless bearing, Eq. 2.111
with ``M_L = 0``) stay as first-order coordinates.

Modal reduction (:func:`modal_reduction`) projects on the lowest undamped modes
at rest of the rotor's isotropic part (the same subspace in both frames);
:func:`truncation_error` measures what it costs.  :class:`ModalSpace` is the modal
space that the Floquet analysis of a large model sizes its bases from (with error
control, :mod:`anisorotor.analysis.floquet`): modes of the phase-mean equations (:func:`phase_mean`),
static correction vectors where the phase variation acts, and estimates of the
modes a basis leaves out; :func:`project` is the Ritz projection both use.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
import scipy.sparse

from anisorotor.equations import phase
from anisorotor.equations.frames import pair_skew
from anisorotor.equations.system import COEFFICIENTS, LinearSystem, PhaseMatrices, phase_value

__all__ = ["REDUCE_ABOVE", "massless_sets", "needs_phase_condensation", "condense", "static_condensation",
           "modal_reduction", "modal_basis", "isotropic_part", "truncation_error", "projected", "project",
           "phase_mean", "ModalSpace", "basis_ladder", "first_level", "REDUCED_START", "REDUCED_FREQUENCY"]

#: state size above which the analyses of large models reduce by default (Floquet,
#: :func:`anisorotor.analysis.floquet.prepare`; time integration, :mod:`anisorotor.reduction.time_histories`)
REDUCE_ABOVE = 100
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
    and at least the second (the first is the estimate's comparison).
    """
    need = int(np.sum(frequencies <= REDUCED_FREQUENCY * top_speed))
    return max(1, next((j for j, k in enumerate(sizes) if k >= need), len(sizes) - 1))



def massless_sets(full: LinearSystem):
    """(retained, static massless, first-order massless) index arrays of full equations."""
    massless = ~np.any(full.mats["M"] != 0.0, axis=1)
    none = np.zeros(0, dtype=int)
    if not massless.any():
        return np.arange(full.n), none, none
    touched = {k: _touched(x) for k, x in full.mats.items() if phase.parse(k)[0] not in ("K0", "M") and x.any()}
    damped = np.zeros_like(massless)
    for key, t in touched.items():
        if phase.parse(key)[0] in ("D0", "D1"):
            damped |= t
    damped &= massless
    static = massless & ~damped
    for key, t in touched.items():
        if phase.parse(key)[0] not in ("D0", "D1") and np.any(t[static]):
            raise ValueError(f"static condensation: massless DOFs carry {key}; give the bearing a mass")
    return np.flatnonzero(~static), np.flatnonzero(static), np.flatnonzero(damped)


def _touched(x: np.ndarray) -> np.ndarray:
    """Which coordinates a matrix couples to anything (a nonzero in their row or column)."""
    nz = x != 0.0
    return nz.any(axis=0) | nz.any(axis=1)


def needs_phase_condensation(full: LinearSystem, sets=None) -> bool:
    """True when the massless block of ``full`` varies with the phase (Sec. 2.8's warning)
    or carries damping (first-order bearing states); ``sets``: its :func:`massless_sets`, if known.
    """
    keep, s, d = massless_sets(full) if sets is None else sets
    if d.size:
        return True
    return bool(s.size) and any(np.any(full.mats[k][s, :]) for k in phase.parts(full.mats, "K0"))


def _eliminate(k0: np.ndarray, keep: np.ndarray, s: np.ndarray):
    """``x = -C_ss^-1 C_sm`` (Eq. 2.118) and ``C_ms x`` (Eq. 2.120) on a stack of stiffnesses (..., n, n)."""
    x = -np.linalg.solve(k0[..., s[:, None], s[None, :]], k0[..., s[:, None], keep[None, :]])
    return x, k0[..., keep[:, None], s[None, :]] @ x


def condense(full: LinearSystem, phases) -> PhaseMatrices:
    """Static condensation of the massless elastic DOFs at every phase (Eqs. 2.117-2.120).

    Examples
    --------
    >>> from anisorotor import load_case
    >>> from anisorotor.equations import assemble
    >>> pm = condense(assemble(load_case("flexible3-mu03")), np.linspace(0, np.pi, 5))
    >>> pm.K0.shape, bool(np.allclose(pm.K0[0], pm.K0[-1]))  # period pi in phi (full.phase_period)
    ((5, 4, 4), True)
    """
    phases = np.atleast_1d(np.asarray(phases, dtype=float)).ravel()
    keep, s, d = massless_sets(full)
    vals = {k: phase_value(full.mats, k, phases) for k in COEFFICIENTS}
    nk = keep.size
    expand_local = np.zeros((phases.size, full.n, nk))
    expand_local[:, keep, np.arange(nk)] = 1.0
    out = {k: v[:, keep][:, :, keep] for k, v in vals.items()}
    if s.size:
        x, corr = _eliminate(vals["K0"], keep, s)
        out["K0"] = out["K0"] + corr
        expand_local[:, s, :] = x
    expand = expand_local if full.expand is None else full.expand @ expand_local
    first = np.searchsorted(keep, d).astype(int)
    m = out["M"] if phase.parts(full.mats, "M") else full.mats["M"][np.ix_(keep, keep)]
    return PhaseMatrices(phases, m, out["D0"], out["D1"], out["K0"], out["K1"], out["K2"], out["K3"],
                         {k: v[keep] for k, v in full.forces.items()}, [full.dofs[i] for i in keep], first,
                         expand, full.frame, full.all_dofs or full.dofs)


def static_condensation(sys: LinearSystem, sets=None) -> LinearSystem:
    """Remove massless DOFs exactly (Eqs. 2.118-2.120) where one phase serves all; a no-op if there are none
    (``sets``: the :func:`massless_sets` of ``sys``, if known).

    Examples
    --------
    >>> from anisorotor import load_case
    >>> from anisorotor.equations import assemble
    >>> full = assemble(load_case("model3"))
    >>> full.n, static_condensation(full).n
    (8, 4)
    """
    keep, s, d = sets = massless_sets(sys) if sets is None else sets
    if s.size == 0 and d.size == 0:
        return sys
    if needs_phase_condensation(sys, sets):
        raise ValueError("static condensation: the massless block is time-variant or damped "
                         "(a massless anisotropic or damped bearing); use condense() on a phase grid")
    x, corr = _eliminate(sys.mats["K0"], keep, s)
    kk = np.ix_(keep, keep)
    mats = {key: val[kk] for key, val in sys.mats.items()}
    mats["K0"] = mats["K0"] + corr  # Eq. 2.120
    expand_local = np.zeros((sys.n, keep.size))
    expand_local[keep, np.arange(keep.size)] = 1.0
    expand_local[s, :] = x
    expand = expand_local if sys.expand is None else sys.expand @ expand_local
    return LinearSystem(mats, {k: v[keep] for k, v in sys.forces.items()}, [sys.dofs[i] for i in keep],
                        expand, sys.frame, sys.all_dofs or sys.dofs)


def projected(mats: dict, basis: np.ndarray) -> dict:
    """``Phi^T X Phi`` of every matrix (phase parts and phase stacks included)."""
    return {k: basis.T @ v @ basis for k, v in mats.items()}


def isotropic_part(x: np.ndarray, dofs: list) -> np.ndarray:
    """The part of ``x`` that every rotation about the shaft axis leaves unchanged: ``(X + S^T X S) / 2``
    (``S`` = :func:`~anisorotor.equations.frames.pair_skew`); it is the same matrix in both frames.
    """
    s = pair_skew(dofs)
    return 0.5 * (x + s.T @ x @ s)


def modal_basis(mass: np.ndarray, stiffness: np.ndarray, dofs: list, n_modes: int) -> np.ndarray:
    """The ``n_modes`` lowest mass-normalised undamped modes of the isotropic parts of ``mass`` and
    ``stiffness`` (at rest, phase 0).

    The isotropic parts are frame-invariant, and their modes come in pairs that turn
    together (every eigenspace is invariant under ``S``), so the basis spans the same
    subspace in the rotating and the fixed frame: reduced equations in the two frames
    are the same reduced physics.  ``n_modes`` must therefore be even.
    """
    if n_modes % 2:
        raise ValueError(f"model.modes: must be even (modes come in pairs that turn together), got {n_modes}")
    if any(name == "mode" for _, name in dofs):
        raise ValueError("model.modes: these equations are reduced already")
    _, phi = scipy.linalg.eigh(isotropic_part(stiffness, dofs), isotropic_part(mass, dofs),
                               subset_by_index=[0, n_modes - 1])
    return phi


def modal_reduction(eq, n_modes: int):
    """Project equations on ``n_modes`` undamped modes at rest (Ritz reduction, :func:`modal_basis`).

    Every coefficient matrix (phase parts included) becomes ``Phi^T X Phi`` and
    every force ``Phi^T f``.  The coordinates are modal amplitudes labelled
    ``(k, "mode")``; ``expand`` maps them back to the node DOFs.  Periodic
    equations (phase-wise condensed) are projected at every phase on the same
    basis.  It is an approximation: how good one is for a speed range,
    :func:`truncation_error` says.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> from anisorotor.equations import equations
    >>> full = equations(load_case("friswell-5.9.1"))
    >>> red = modal_reduction(full, 12)
    >>> full.n, red.n
    (28, 12)
    >>> truncation_error(full, red, [0.0, 400.0], n_pairs=4) < 1e-3
    True
    """
    if not 1 <= n_modes <= eq.n:
        raise ValueError(f"model.modes: must lie in 1..{eq.n}, got {n_modes}")
    if not isinstance(eq, LinearSystem):
        return eq.reduced(n_modes)
    return project(eq, modal_basis(eq.mass(0.0), eq.stiffness(0.0), eq.dofs, n_modes))


def project(eq, basis: np.ndarray):
    """The equations on the columns of ``basis`` (a Ritz projection: every matrix ``Phi^T X Phi``, every force
    ``Phi^T f``; coordinates labelled ``(k, "mode")``); periodic equations keep condensing at each phase first.
    """
    if not isinstance(eq, LinearSystem):
        return eq.with_basis(basis)
    forces = {key: basis.T @ val for key, val in eq.forces.items()}
    expand = basis if eq.expand is None else eq.expand @ basis
    return LinearSystem(projected(eq.mats, basis), forces, [(k, "mode") for k in range(basis.shape[1])], expand,
                        eq.frame, eq.all_dofs or eq.dofs)


def truncation_error(full: LinearSystem, reduced: LinearSystem, speeds, n_pairs: int | None = None) -> float:
    """Largest relative eigenvalue error of reduced equations against the full ones (periodic ones at rest only).

    At every speed the ``n_pairs`` eigenvalues of smallest magnitude with
    ``Im >= 0`` (default: half of the reduced system's) are compared,
    ``max |lambda_red - lambda_full| / |lambda_full|``; the speeds should cover
    the range the reduced model is used in.
    """
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    if (full.is_periodic or reduced.is_periodic) and np.any(speeds != 0.0):
        raise ValueError("truncation_error: eigenvalues at a speed need time-invariant equations (periodic "
                         "ones are frozen at phase 0 at rest only); compare Floquet multipliers instead")
    n_pairs = n_pairs or max(1, reduced.n // 2)
    worst = 0.0
    for w in speeds:
        lf = np.linalg.eigvals(full.state_matrix(w))
        lr = np.linalg.eigvals(reduced.state_matrix(w))
        lf = lf[lf.imag >= 0]
        lf = lf[np.argsort(np.abs(lf))][:n_pairs]
        for lam in lf:
            worst = max(worst, float(np.min(np.abs(lr - lam)) / max(abs(lam), 1e-300)))
    return worst


# ------------------------------------------------- a modal space for periodic equations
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
    static correction at the interface coordinates).  Modes go in pairs where the speed terms
    couple them (:meth:`partners`: the two planes of one shape, which the gyroscopic and
    Coriolis terms mix), in the basis and out of it.  The modes left out are estimated alone or
    with their partner (:meth:`omitted_multipliers`).  Everything is computed in modal
    coordinates: the basis is ``modes @ coordinates(k)``.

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
    _KEYS = ("D0", "D1", "K0", "K1", "K2")

    def __init__(self, eq):
        self.equations = eq
        self.mean, self.varying = phase_mean(eq)
        m, k = self.mean["M"], self.mean["K0"]
        w2, self.modes = scipy.linalg.eigh(0.5 * (k + k.T), 0.5 * (m + m.T))
        self.frequencies = np.sqrt(np.clip(w2, 0.0, None))
        self.n = m.shape[0]
        self._loads = (self.modes[self.varying].T if 0 < self.varying.size <= self.STATIC_MAX
                       else np.zeros((self.n, 0)))  # Phi^T e: unit loads in modal coordinates
        self._xphi = {key: np.asarray(_sparse_if_banded(self.mean[key]) @ self.modes) for key in self._KEYS}
        #: the modal diagonals of the mean matrices (what a mode alone sees)
        self.diagonals = {key: np.einsum("ij,ij->j", self.modes, v) for key, v in self._xphi.items()}
        self.partner = self.partners()
        self._decay = self._alone(np.array([0.0]), np.arange(self.n))[0].real.max(axis=0)  # at rest

    def _entry(self, key, i, j):
        return np.einsum("ij,ij->j", self.modes[:, i], self._xphi[key][:, j])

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
        out, want = low, low.size + max(2, k // 4)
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
