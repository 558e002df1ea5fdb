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
:func:`truncation_error` measures what it costs; :func:`project` is the Ritz projection it and the
error-controlled reductions of :mod:`anisorotor.reduction` use.
"""

from __future__ import annotations

import numpy as np

from anisorotor.equations import phase
from anisorotor.equations.frames import pair_skew
from anisorotor.equations.system import COEFFICIENTS, LinearSystem, PhaseMatrices, phase_value

__all__ = ["REDUCE_ABOVE", "massless_sets", "needs_phase_condensation", "condense", "static_condensation",
           "modal_reduction", "modal_basis", "isotropic_part", "truncation_error", "projected", "project"]

#: state size above which the analyses of large models reduce by default (Floquet,
#: :func:`anisorotor.analysis.floquet.prepare`; time integration, :mod:`anisorotor.reduction.time_histories`)
REDUCE_ABOVE = 100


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
    import scipy.linalg  # 0.35 s to import: for a reduced (large) model's basis, not with every analysis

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
