"""Internal and external damping of a rotor, as it is specified (seed Sec. 2.5.2, Eqs. 2.56-2.67).

Internal damping as a modal ratio ``D_i`` (Caughey, Eqs. 2.58-2.61) or Rayleigh coefficients (Eq. 2.56);
external damping as a coefficient ``d_a`` or a ratio ``D_a`` of the first mode at rest (Eqs. 2.64-2.67).
The matrices, and the conversion of ``D_a`` into ``d_a``, are built by :mod:`anisorotor.equations.damping`.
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
