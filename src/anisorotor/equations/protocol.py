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

An analysis batched over speeds asks :func:`by_speed` for the groups of speeds that share one set of
equations: one group for speed-independent equations, one per speed for tabulated ones.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["Equations", "by_speed"]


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


def by_speed(eq: Equations, speeds) -> list[tuple[Equations, np.ndarray]]:
    """``speeds`` grouped by the equations valid at them: ``[(equations, indices), ...]``, one group for
    equations that do not depend on speed, one per distinct speed where parts are tabulated.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> from anisorotor.equations import equations
    >>> [(type(e).__name__, i.tolist()) for e, i in by_speed(equations(load_case("model3")), [10.0, 20.0])]
    [('LinearSystem', [0, 1])]
    """
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    if not eq.speed_dependent:
        return [(eq, np.arange(speeds.size))]
    return [(eq.at_speed(float(w)), np.flatnonzero(speeds == w)) for w in np.unique(speeds)]
