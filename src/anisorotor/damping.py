"""Internal and external damping (seed Sec. 2.5.2, Eqs. 2.56-2.67).

Internal (rotating) damping acts on the shaft's deformation velocity in the
rotating frame: ``D_i = alpha_m M + alpha_c C_W`` (Rayleigh, Eq. 2.56) or, given
a modal ratio ``D_i``, the Caughey form of Eqs. 2.58-2.61

    D_i = Phi^-T diag(2 D_i omega_k) Phi^-1 = M Phi diag(2 D_i omega_k) Phi^T M

with mass-normalised modes Phi of the rotor at rest (``Phi^T M Phi = I``).

External damping is proportional to the absolute velocity of each disk's centre
of gravity (Eqs. 2.64-2.67), with one coefficient ``d_a`` (N s/m) for every disk.
Given a ratio ``D_a`` instead, ``d_a`` is chosen so that the first mode at rest
(mass-normalised phi_1) has that damping ratio:

    phi_1^T (d_a E) phi_1 = 2 D_a omega_1  ->  d_a = 2 D_a omega_1 / (phi_1^T E phi_1),

E selecting the disks' translational DOFs.  For a single disk whose first mode
is a pure translation, phi_1^T E phi_1 = 1/m and d_a = 2 D_a omega_1 m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

__all__ = ["Damping", "rest_modes", "caughey", "external_coefficient_from_ratio"]


@dataclass(frozen=True)
class Damping:
    """Damping of a rotor; every field is optional (0 or None = absent).

    ``internal_ratio`` (D_i) or ``internal_alpha_m`` / ``internal_alpha_c`` (Rayleigh,
    s^-1 and s); ``external_ratio`` (D_a) or ``external_coefficient`` (d_a, N s/m).
    """

    internal_ratio: float | None = None
    internal_alpha_m: float | None = None
    internal_alpha_c: float | None = None
    external_ratio: float | None = None
    external_coefficient: float | None = None

    @property
    def has_internal(self) -> bool:
        return bool(self.internal_ratio or self.internal_alpha_m or self.internal_alpha_c)

    @property
    def has_external(self) -> bool:
        return bool(self.external_ratio or self.external_coefficient)

    def to_dict(self) -> dict:
        return {k: v for k, v in self.__dict__.items() if v is not None}


def rest_modes(mass: np.ndarray, stiffness: np.ndarray):
    """Natural circular frequencies and mass-normalised modes of (K - w^2 M) phi = 0."""
    w2, phi = scipy.linalg.eigh(stiffness, mass)
    return np.sqrt(np.clip(w2, 0.0, None)), phi


def caughey(mass: np.ndarray, stiffness: np.ndarray, ratio: float) -> np.ndarray:
    """Caughey damping matrix with the same modal ratio in every mode (Eqs. 2.58-2.61)."""
    w, phi = rest_modes(mass, stiffness)
    mp = mass @ phi
    return (mp * (2.0 * ratio * w)) @ mp.T


def external_coefficient_from_ratio(mass, stiffness, selector, ratio) -> float:
    """d_a that gives the first mode at rest the damping ratio ``ratio`` (see module doc)."""
    w, phi = rest_modes(mass, stiffness)
    p1 = phi[:, 0]
    share = float(p1 @ (selector * p1))
    if share <= 0.0:
        raise ValueError("damping.external_ratio: the first mode does not move any disk")
    return 2.0 * ratio * w[0] / share
