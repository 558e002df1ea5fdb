"""Internal and external damping of a rotor, as it is specified (seed Sec. 2.5.2, Eqs. 2.56-2.67).

The matrices are built by :mod:`anisorotor.equations.damping`.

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

__all__ = ["Damping"]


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
