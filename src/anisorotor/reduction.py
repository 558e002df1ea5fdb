"""Reductions of a :class:`~anisorotor.system.LinearSystem`, kept apart from the model.

Static condensation (seed Sec. 2.8, Eqs. 2.116-2.120) removes the massless DOFs
``s`` of ``M q'' + D q' + C q = p``: their rows read ``C_sm q_m + C_ss q_s = 0``,
so ``q_s = -C_ss^-1 C_sm q_m`` (Eq. 2.118) and the retained DOFs see
``C_mm - C_ms C_ss^-1 C_sm`` (Eq. 2.120).  It is exact when the massless rows
carry no damping and only the speed-independent stiffness ``K0``; for
anisotropic flexible bearings ``K0`` depends on the phase and the condensed
matrices become time-variant (:func:`condense_at_phase`).
"""

from __future__ import annotations

import numpy as np

from .system import COEFFICIENTS, LinearSystem

__all__ = ["massless_dofs", "static_condensation", "condensation_parts", "modal_reduction",
           "truncation_error"]


def massless_dofs(sys: LinearSystem) -> np.ndarray:
    """Indices of the DOFs with no inertia (zero rows of M)."""
    m = sys.mats["M"]
    return np.flatnonzero(~np.any(m != 0.0, axis=1))


def condensation_parts(sys: LinearSystem):
    """Retained and massless index sets, and a check that condensation is exact."""
    s = massless_dofs(sys)
    keep = np.setdiff1d(np.arange(sys.n), s)
    for key in ("D0", "D1", "K1", "K2", "K3", "D0c", "D0s", "K1c", "K1s"):
        x = sys.mats.get(key)
        if x is not None and s.size and (np.any(x[s, :]) or np.any(x[:, s])):
            raise ValueError(f"static condensation: massless DOFs carry {key}; give the bearing a mass")
    return keep, s


def static_condensation(sys: LinearSystem) -> LinearSystem:
    """Remove massless DOFs exactly (Eqs. 2.118-2.120); a no-op if there are none.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> full = load_case("model3").system(condense=False)
    >>> full.n, static_condensation(full).n
    (8, 4)
    """
    keep, s = condensation_parts(sys)
    if s.size == 0:
        return sys
    periodic_block = any(np.any(sys.mats.get(k, np.zeros((sys.n, sys.n)))[np.ix_(s, s)])
                         or np.any(sys.mats.get(k, np.zeros((sys.n, sys.n)))[np.ix_(keep, s)])
                         for k in ("K0c", "K0s"))
    if periodic_block:
        raise ValueError("static condensation: the massless block is time-variant "
                         "(anisotropic massless bearing); use condense_at_phase")
    k0 = sys.mats["K0"]
    kss = k0[np.ix_(s, s)]
    ksm = k0[np.ix_(s, keep)]
    x = -np.linalg.solve(kss, ksm)  # q_s = x q_m, Eq. 2.118
    mats = {}
    for key, val in sys.mats.items():
        mats[key] = val[np.ix_(keep, keep)]
    mats["K0"] = mats["K0"] + k0[np.ix_(keep, s)] @ x  # Eq. 2.120
    forces = {k: v[keep] for k, v in sys.forces.items()}
    expand_local = np.zeros((sys.n, keep.size))
    expand_local[keep, np.arange(keep.size)] = 1.0
    expand_local[s, :] = x
    expand = expand_local if sys.expand is None else sys.expand @ expand_local
    dofs = [sys.dofs[i] for i in keep]
    return LinearSystem(mats, forces, dofs, expand, sys.frame, sys.all_dofs or sys.dofs)


def modal_reduction(sys: LinearSystem, n_modes: int) -> LinearSystem:
    """Project a system on its ``n_modes`` lowest undamped modes at rest (Ritz reduction).

    The basis ``Phi`` (mass-normalised, ``Phi^T M Phi = I``) solves
    ``K0 phi = omega^2 M phi`` with the mean stiffness ``K0``; every coefficient
    matrix (phase parts included) becomes ``Phi^T X Phi`` and every force
    ``Phi^T f``.  The coordinates are modal amplitudes labelled ``(k, "mode")``;
    ``expand`` maps them back to the node DOFs.  It is an approximation: how good
    one is for a speed range, :func:`truncation_error` says.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> full = load_case("friswell-5.9.1").system()
    >>> red = modal_reduction(full, 12)
    >>> full.n, red.n
    (28, 12)
    >>> truncation_error(full, red, [0.0, 400.0], n_pairs=4) < 1e-3
    True
    """
    import scipy.linalg

    if not 1 <= n_modes <= sys.n:
        raise ValueError(f"model.modes: must lie in 1..{sys.n}, got {n_modes}")
    w2, phi = scipy.linalg.eigh(sys.mats["K0"], sys.mats["M"], subset_by_index=[0, n_modes - 1])
    mats = {key: phi.T @ val @ phi for key, val in sys.mats.items()}
    forces = {key: phi.T @ val for key, val in sys.forces.items()}
    expand = phi if sys.expand is None else sys.expand @ phi
    return LinearSystem(mats, forces, [(k, "mode") for k in range(n_modes)], expand, sys.frame,
                        sys.all_dofs or sys.dofs)


def truncation_error(full: LinearSystem, reduced: LinearSystem, speeds, n_pairs: int | None = None) -> float:
    """Largest relative eigenvalue error of a reduced system against the full one.

    At every speed the ``n_pairs`` eigenvalues of smallest magnitude with
    ``Im >= 0`` (default: half of the reduced system's) are compared,
    ``max |lambda_red - lambda_full| / |lambda_full|``; the speeds should cover
    the range the reduced model is used in.
    """
    n_pairs = n_pairs or max(1, reduced.n // 2)
    worst = 0.0
    for w in np.atleast_1d(np.asarray(speeds, dtype=float)):
        lf = np.linalg.eigvals(full.state_matrix(w))
        lr = np.linalg.eigvals(reduced.state_matrix(w))
        lf = lf[lf.imag >= 0]
        lf = lf[np.argsort(np.abs(lf))][:n_pairs]
        for lam in lf:
            worst = max(worst, float(np.min(np.abs(lr - lam)) / max(abs(lam), 1e-300)))
    return worst
