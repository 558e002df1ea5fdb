"""Equations of a rotor whose parts are tabulated over speed (journal bearings, seals).

A bearing coefficient interpolated in a table is not a polynomial in Omega, and
condensing a massless bearing node makes the equations rational in it, so no
fixed set of speed-polynomial matrices can hold them.  :class:`TabulatedSystem`
builds the equations (the same pipeline, the same parts) from the rotor with its
coefficients taken at each speed asked for, and answers the protocol of
:class:`~anisorotor.equations.LinearSystem` per speed: ``state_matrix`` over an
array of speeds is the stack of the equations at each.  What needs one set of
matrices for all speeds (a phase grid, a divergence polynomial) is taken at one
speed: :meth:`TabulatedSystem.at_speed`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["TabulatedSystem"]

_CACHE = 512  # speeds whose equations are kept (a Campbell sweep reuses none; a root search revisits)
#: and at most about this many bytes of them (a 203-element rotor's equations are 66 MB a speed)
_CACHE_BYTES = 256 * 2**20


class TabulatedSystem:
    """Equations built at each speed from a rotor with speed-tabulated coefficients.

    Parameters
    ----------
    rotor : Rotor
        With :attr:`~anisorotor.model.rotor.Rotor.is_speed_dependent` parts.
    frame : str
    build : callable
        ``build(rotor_at_a_speed) -> LinearSystem or PeriodicSystem`` (the pipeline).
    periodic : bool
        Whether the equations are periodic in ``frame`` (the same at every speed).
    """

    def __init__(self, rotor, frame: str, build, periodic: bool):
        self.rotor = rotor
        self.frame = frame
        self.is_periodic = bool(periodic)
        self._build = build
        self._cache: dict[float, object] = {}

    #: parts tabulated over speed: :meth:`at_speed` builds the equations at each speed
    speed_dependent = True

    def at_speed(self, speed: float):
        """The equations with every tabulated coefficient at ``speed`` (rad/s)."""
        w = float(speed)
        if w not in self._cache:
            eq = self._build(self.rotor.at_speed(w))
            room = max(2, min(_CACHE, _CACHE_BYTES // max(int(getattr(eq, "nbytes", 0)), 1)))
            while len(self._cache) >= room:
                self._cache.pop(next(iter(self._cache)))  # the oldest first
            self._cache[w] = eq
        return self._cache[w]

    @property
    def first_speed(self) -> float:
        """The lowest speed (rad/s) at which a coefficient table starts (0 for a journal bearing, which has
        no linearization there).
        """
        return min(b.speed_range[0] for b in self.rotor.bearings if getattr(b, "is_speed_dependent", False))

    def _any(self):
        if self._cache:
            return next(iter(self._cache.values()))
        return self.at_speed(self.first_speed)

    @property
    def dofs(self) -> list:
        return self._any().dofs

    @property
    def n(self) -> int:
        return self._any().n

    @property
    def expand(self):
        return getattr(self._any(), "expand", None)

    @property
    def all_dofs(self) -> list:
        return getattr(self._any(), "all_dofs", None) or self.dofs

    @property
    def phase_period(self) -> float:
        return self._any().phase_period

    def displacements(self, states):
        return self._any().displacements(states)

    def state_matrix(self, speed, accel=0.0, phase=0.0):
        """A at each speed (batched over ``speed``, each from the equations at that speed)."""
        w = np.asarray(speed, dtype=float)
        acc = np.broadcast_to(np.asarray(accel, dtype=float), w.shape)
        out = [self.at_speed(x).state_matrix(x, a, phase) for x, a in zip(w.ravel(), acc.ravel())]
        return np.stack(out).reshape(w.shape + out[0].shape[-2:])

    def at_phase(self, phases):
        raise ValueError("speeds: the bearing coefficients are tabulated over speed, so the equations have no "
                         "phase matrices valid at every speed; take them at one speed first (at_speed)")
