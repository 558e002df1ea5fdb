"""The one protocol every set of equations of motion answers (:class:`Equations`).

The analyses take "a rotor or its equations" and never ask which kind of equations they have: time-invariant
or periodic coefficient polynomials (:class:`~anisorotor.equations.system.LinearSystem`), equations condensed
phase by phase (:class:`~anisorotor.equations.periodic.PeriodicSystem`), or equations built at each speed from
speed-tabulated parts (:class:`~anisorotor.equations.tabulated.TabulatedSystem`).  What differs between them
is answered by the equations themselves:

* ``at_speed(speed)``: the equations valid at one speed, with every tabulated coefficient taken there; the
  equations themselves where nothing depends on speed but the polynomials do;
* ``at_phase(phases)``: the matrices on a phase grid, shared by every speed;
* ``state_matrix(speed, accel, phase)``: the first-order matrix, batched over speeds.

``speed_dependent`` says whether ``at_speed`` differs from speed to speed (parts tabulated over speed).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["Equations"]


@runtime_checkable
class Equations(Protocol):
    """Equations of motion ``M q'' + D q' + C q = p`` of a rotor, in one frame."""

    frame: str

    @property
    def dofs(self) -> list:
        """The coordinates, ``(node, name)`` each."""
        ...

    @property
    def n(self) -> int:
        """The number of coordinates."""
        ...

    @property
    def is_periodic(self) -> bool:
        """Whether the coefficients vary with the phase (no time-invariant form in this frame)."""
        ...

    @property
    def phase_period(self) -> float:
        """The period of the coefficients in the phase angle (pi or 2 pi)."""
        ...

    @property
    def speed_dependent(self) -> bool:
        """Whether parts are tabulated over speed, so that :meth:`at_speed` differs from speed to speed."""
        ...

    def at_speed(self, speed: float) -> Equations:
        """The equations valid at ``speed`` (rad/s): themselves unless a part is tabulated over speed."""
        ...

    def at_phase(self, phases):
        """The coefficient matrices at each of ``phases`` (:class:`~anisorotor.equations.system.PhaseMatrices`)."""
        ...

    def state_matrix(self, speed, accel=0.0, phase=0.0) -> np.ndarray:
        """The first-order state matrix at each speed (batched over ``speed``)."""
        ...

    def displacements(self, states: np.ndarray) -> np.ndarray:
        """The physical displacements of first-order states."""
        ...
