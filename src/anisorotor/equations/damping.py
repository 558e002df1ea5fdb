"""Internal and external damping as functions of matrices (seed Sec. 2.5.2, Eqs. 2.56-2.67).

Internal (rotating) damping acts on the shaft's deformation velocity in the
rotating frame: ``D_i = alpha_m M + alpha_c C_W`` (Rayleigh, Eq. 2.56) or, given
a modal ratio ``D_i``, the Caughey form of Eqs. 2.58-2.61

    D_i = Phi^-T diag(2 D_i omega_k) Phi^-1 = M Phi diag(2 D_i omega_k) Phi^T M

with mass-normalised modes Phi of the rotor at rest (``Phi^T M Phi = I``).  In
the fixed frame the same matrix is turned like any rotating part
(:func:`~anisorotor.equations.frames.to_frame`): ``T D_i T^T`` and the
circulatory ``-Omega T D_i S T^T``.

External damping is proportional to the absolute velocity of each disk's centre
of gravity (Eqs. 2.64-2.67), with one coefficient ``d_a`` (N s/m) for every disk.
Given a ratio ``D_a`` instead, ``d_a`` is chosen so that the first mode at rest
(mass-normalised phi_1) has that damping ratio:

    phi_1^T (d_a E) phi_1 = 2 D_a omega_1  ->  d_a = 2 D_a omega_1 / (phi_1^T E phi_1),

E selecting the disks' translational DOFs.  For a single disk whose first mode
is a pure translation, phi_1^T E phi_1 = 1/m and d_a = 2 D_a omega_1 m.

The rotor at rest (phase 0) is the same in both frames, so both conversions
read the equations of whichever frame they are given at phase 0.
"""

from __future__ import annotations

import numpy as np

from anisorotor.equations.assembly import scatter
from anisorotor.equations.frames import to_frame

__all__ = ["rest_modes", "caughey", "rayleigh", "external_coefficient_from_ratio", "damping_terms"]


def rest_modes(mass: np.ndarray, stiffness: np.ndarray):
    """Natural circular frequencies and mass-normalised modes of (K - w^2 M) phi = 0, ascending.

    With ``M = L L^T`` (Cholesky) the modes are ``phi = L^-T y`` of the symmetric
    ``L^-1 K L^-T y = w^2 y``: LAPACK's sygv, in numpy (no scipy.linalg to import for a small model).

    Examples
    --------
    >>> w, phi = rest_modes(np.diag([2.0, 1.0]), np.array([[8.0, -1.0], [-1.0, 4.0]]))
    >>> np.round(w ** 2, 6).tolist(), np.allclose(phi.T @ np.diag([2.0, 1.0]) @ phi, np.eye(2))
    ([3.292893, 4.707107], True)
    """
    lower = np.linalg.cholesky(mass)
    reduced = np.linalg.solve(lower, np.linalg.solve(lower, stiffness).T)  # L^-1 K L^-T (K symmetric)
    w2, y = np.linalg.eigh(0.5 * (reduced + reduced.T))
    return np.sqrt(np.clip(w2, 0.0, None)), np.linalg.solve(lower.T, y)


def caughey(mass: np.ndarray, stiffness: np.ndarray, ratio: float) -> np.ndarray:
    """Caughey damping matrix with the same modal ratio in every mode (Eqs. 2.58-2.61)."""
    w, phi = rest_modes(mass, stiffness)
    mp = mass @ phi
    return (mp * (2.0 * ratio * w)) @ mp.T


def rayleigh(mass: np.ndarray, stiffness: np.ndarray, alpha_m: float, alpha_c: float) -> np.ndarray:
    """``alpha_m M + alpha_c C_W`` (Eq. 2.56)."""
    return (alpha_m or 0.0) * mass + (alpha_c or 0.0) * stiffness


def external_coefficient_from_ratio(mass, stiffness, selector, ratio) -> float:
    """d_a that gives the first mode at rest the damping ratio ``ratio`` (see module doc)."""
    w, phi = rest_modes(mass, stiffness)
    p1 = phi[:, 0]
    share = float(p1 @ (selector * p1))
    if share <= 0.0:
        raise ValueError("damping.external_ratio: the first mode does not move any disk")
    return 2.0 * ratio * w[0] / share


def external_coefficient(spec, mass, stiffness, unit_terms, dofs) -> float:
    """d_a in N s/m: the spec's coefficient, or converted from its ratio on the rest matrices."""
    if spec.external_coefficient:
        return float(spec.external_coefficient)
    if not spec.external_ratio:
        return 0.0
    selector = np.diag(scatter(unit_terms, dofs, "fixed")[0]["D0"])
    return external_coefficient_from_ratio(mass, stiffness, selector, spec.external_ratio)


def damping_terms(spec, mass, stiffness, dofs, frame, disk_terms) -> tuple[dict, dict]:
    """The matrices and loads that a :class:`~anisorotor.model.damping.Damping` adds, on coordinates ``dofs``.

    ``mass`` and ``stiffness`` are the (condensed) equations at rest, phase 0;
    ``disk_terms`` are the disks' external damping terms for a unit coefficient
    (:meth:`~anisorotor.model.elements.Disk.external_damping_terms`).  Returns matrices
    in ``frame`` (phase parts included) and rotating-frame loads.
    """
    mats: dict[str, np.ndarray] = {}
    loads: dict[str, np.ndarray] = {}
    if spec.has_internal:
        di = np.zeros_like(mass)
        if spec.internal_ratio:
            di = di + caughey(mass, stiffness, spec.internal_ratio)
        if spec.internal_alpha_m or spec.internal_alpha_c:
            di = di + rayleigh(mass, stiffness, spec.internal_alpha_m, spec.internal_alpha_c)
        mats = to_frame({"D0": di}, dofs, "rotating", frame)
    da = external_coefficient(spec, mass, stiffness, disk_terms, dofs) if spec.has_external else 0.0
    if da:
        ext, loads = scatter([_scaled(t, da) for t in disk_terms], dofs, frame)
        for k, v in ext.items():
            mats[k] = mats[k] + v if k in mats else v
        loads = {"f1": loads["f1"]} if frame == "rotating" else {}  # loads are carried in the rotating frame
    return mats, loads


def _scaled(terms, factor):
    from dataclasses import replace

    return replace(terms, mats={k: factor * v for k, v in terms.mats.items()},
                   loads={k: factor * v for k, v in terms.loads.items()})
