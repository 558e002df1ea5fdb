"""Contact of the rotor with a stator at a node: a safety bearing, a seal or a casing.

A ring of radial ``clearance`` around the undeflected axis.  Where the node's radial displacement
``r = sqrt(zeta^2 + eta^2)`` (the same in either frame) exceeds the clearance, the penetration
``delta = r - clearance`` gives a normal force on the rotor, a linear spring-dashpot that only pushes,

    F_n = max(0, k delta + c delta'),      delta' = (zeta zeta' + eta eta') / r,

towards the axis, and a friction force against the sliding of the rotor's surface on the stator,

    F_t = -mu F_n v / sqrt(v^2 + v_0^2),   v = r psi' + Omega R,

along the whirl direction, with ``psi'`` the whirl rate in the fixed frame and ``R`` the radius of the
rotor's contact surface (``Omega R`` its spin).  Coulomb's law, regularized over the slip velocity ``v_0``:
with the spin, ``|v| >> v_0`` whenever the rotor turns, and the law is Coulomb's there.  The friction also
brakes the rotor with the torque ``F_t R``, which a driving-torque run feels.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["Contact", "SLIP_VELOCITY"]

#: default slip velocity v_0 (m/s) of the regularized Coulomb friction: below it the friction force falls
#: off linearly to 0 at standstill (module notes)
SLIP_VELOCITY = 1e-3


@dataclass(frozen=True)
class Contact:
    """A stator ring of radial ``clearance`` (m) around ``node``, with contact ``stiffness`` (N/m),
    ``damping`` (N s/m), Coulomb ``friction`` coefficient and the ``radius`` (m) of the rotor surface that
    slides on it (module notes).

    The law is evaluated in the time integration's compiled kernel
    (:func:`anisorotor.numerics.time_kernels._contact`); linear analyses leave contacts out (a rotor at rest
    in its equilibrium does not touch).

    Examples
    --------
    >>> c = Contact(node=2, clearance=1.5e-3, stiffness=2e6, damping=40.0, friction=0.1)
    >>> c.problem()[0]
    'radius'
    >>> Contact(node=2, clearance=1.5e-3, stiffness=2e6, friction=0.1, radius=0.049).problem() is None
    True
    """

    node: int
    clearance: float
    stiffness: float
    damping: float = 0.0
    friction: float = 0.0
    radius: float = 0.0
    slip_velocity: float = SLIP_VELOCITY

    def problem(self) -> tuple[str, str] | None:
        """The first key with a value this contact cannot have and why, or None."""
        for key, low in (("clearance", 0.0), ("stiffness", 0.0), ("slip_velocity", 0.0)):
            v = getattr(self, key)
            if not (math.isfinite(v) and v > low):
                return key, f"must be positive, got {v}"
        for key in ("damping", "friction", "radius"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v >= 0.0):
                return key, f"must be finite and not negative, got {v}"
        if self.friction > 0.0 and self.radius == 0.0:
            return "radius", ("needed with friction: the radius (m) of the rotor surface that slides on the "
                              "stator, for its sliding speed Omega R")
        return None
