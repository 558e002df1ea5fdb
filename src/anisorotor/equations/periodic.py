"""Equations whose condensation depends on the phase (Secs. 2.6, 2.8, Table 1.1).

With anisotropic flexible bearings the rotating-frame matrices depend on time
through the phase ``phi = Omega t`` only, via ``cos 2phi`` and ``sin 2phi``
(Eqs. 2.104-2.108); an asymmetric shaft does the same in the fixed frame.  They
are periodic with ``T = pi / Omega`` (``2 pi / Omega`` with a breathing crack: :attr:`phase_period`).
Where the massless block itself varies
(``C21 q_W + C22(phi) q_L = 0``), the condensed matrices are rational in the
phase, ``C11 - C12 C22(phi)^-1 C21`` (Eqs. 2.116-2.120): :class:`PeriodicSystem`
keeps the full equations and condenses exactly at whatever phases it is asked
for (batched), which is what the Floquet analysis and the time integration need.
The damping added after condensation and a modal basis are kept beside it.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from anisorotor.equations.reduction import condense, modal_basis, projected
from anisorotor.equations import phase
from anisorotor.equations.system import COEFFICIENTS, LinearSystem, PhaseMatrices, absmax, array_bytes, phase_value

__all__ = ["PeriodicSystem"]


@dataclass
class PeriodicSystem:
    """Periodic equations condensed at each phase on demand; the sibling of :class:`LinearSystem`.

    Attributes
    ----------
    full : LinearSystem
        The uncondensed equations.
    extra : dict
        Matrices added after condensation (the rotor's internal and external
        damping), with phase parts where they vary, on the condensed coordinates.
    extra_loads : dict
        Loads added after condensation (``f1`` of external damping).
    basis : ndarray or None
        A modal basis (condensed -> modal coordinates), or None.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> from anisorotor.equations import equations
    >>> eq = equations(load_case("flexible3-mu03"))
    >>> type(eq).__name__, eq.n, eq.is_periodic
    ('PeriodicSystem', 4, True)
    >>> eq.state_matrix([100.0, 200.0], phase=0.3).shape
    (2, 8, 8)
    """

    full: LinearSystem
    extra: dict = field(default_factory=dict)
    extra_loads: dict = field(default_factory=dict)
    basis: np.ndarray | None = None

    @property
    def nbytes(self) -> int:
        """Bytes of its uncondensed equations and the matrices added after condensation."""
        return self.full.nbytes + array_bytes(self.extra) + array_bytes(self.extra_loads)

    @property
    def is_periodic(self) -> bool:
        """Whether the matrices vary with the phase.  Damped massless bearings make a PeriodicSystem
        (first-order states) of equations that may still be time-invariant (isotropic bearings in the
        rotating frame, a round rotor in the fixed one).
        """
        return self.full.is_periodic or phase.is_periodic(self.extra, absmax)

    @property
    def phase_period(self) -> float:
        """The period in phi (pi, or 2 pi with a breathing crack): :func:`~.phase.period`."""
        return phase.period({**self.full.mats, **self.extra})

    @property
    def frame(self) -> str:
        return self.full.frame

    @property
    def expand(self) -> np.ndarray:
        """The map to all unconstrained DOFs at phase 0 (the one map where the equations are time-invariant)."""
        return self.at_phase([0.0]).expand[0]

    @property
    def all_dofs(self) -> list:
        return self.at_phase([0.0]).all_dofs

    def displacements(self, states: np.ndarray) -> np.ndarray:
        """The coordinates q (n, ...) of state vectors (N, ...) ``x = (q_m, q_m', q_d)`` at phase 0."""
        return self.at_phase([0.0]).displacements(states)

    #: no part is tabulated over speed: the phase-wise condensation holds at every speed
    speed_dependent = False

    def at_speed(self, speed: float) -> "PeriodicSystem":
        """The equations valid at ``speed``: these, at every speed (the protocol's identity)."""
        return self

    def at_phase(self, phases) -> PhaseMatrices:
        """Condensed (damped, projected) coefficient matrices at each of ``phases`` (batched)."""
        phases = np.atleast_1d(np.asarray(phases, dtype=float)).ravel()
        pm = condense(self.full, phases)
        if self.extra:
            add = {k: getattr(pm, k) + phase_value(self.extra, k, phases)
                   for k in COEFFICIENTS[1:] if k in self.extra}
            forces = dict(pm.forces)
            for k, v in self.extra_loads.items():
                forces[k] = forces[k] + v
            pm = replace(pm, forces=forces, **add)
        if self.basis is not None:
            b = self.basis
            mats = projected({k: getattr(pm, k) for k in COEFFICIENTS}, b)
            pm = replace(pm, forces={k: b.T @ v for k, v in pm.forces.items()}, expand=pm.expand @ b,
                         dofs=[(k, "mode") for k in range(b.shape[1])], **mats)
        return pm

    @property
    def dofs(self) -> list:
        return self.at_phase([0.0]).dofs

    @property
    def n(self) -> int:
        return len(self.dofs)

    def rest(self) -> LinearSystem:
        """The equations frozen at phase 0 (the rotor at rest and t = 0, where the seed reads its
        natural frequencies, Sec. 2.10.2), with all massless coordinates condensed statically.
        """
        pm = self.at_phase([0.0])
        fo = pm.first_order
        m = pm.M if pm.M.ndim == 2 else pm.M[0]
        mats = {"M": m, **{k: getattr(pm, k)[0] for k in COEFFICIENTS[1:]}}
        dofs, expand, forces = pm.dofs, pm.expand[0], pm.forces
        if fo.size:  # damped massless bearings: at rest, without their damping, they are elastic
            keep = np.setdiff1d(np.arange(pm.n), fo)
            k0 = mats["K0"]
            x = -np.linalg.solve(k0[np.ix_(fo, fo)], k0[np.ix_(fo, keep)])
            mats = {k: v[np.ix_(keep, keep)] for k, v in mats.items()}
            mats["K0"] = mats["K0"] + k0[np.ix_(keep, fo)] @ x
            local = np.zeros((pm.n, keep.size))
            local[keep, np.arange(keep.size)] = 1.0
            local[fo, :] = x
            dofs, expand = [dofs[i] for i in keep], expand @ local
            forces = {k: v[keep] for k, v in forces.items()}
        return LinearSystem(mats, dict(forces), list(dofs), expand, self.frame, pm.all_dofs)

    def reduced(self, n_modes: int) -> "PeriodicSystem":
        """The same equations on ``n_modes`` undamped modes at rest (:func:`~.reduction.modal_basis`)."""
        if self.basis is not None:
            raise ValueError("model.modes: these equations are reduced already")
        pm = self.at_phase([0.0])
        if pm.first_order.size:
            raise ValueError("model.modes: modal reduction with damped massless bearings is not supported; "
                             "give the bearings a mass")
        m = pm.M if pm.M.ndim == 2 else pm.M[0]
        return replace(self, basis=modal_basis(m, pm.K0[0], pm.dofs, n_modes))

    def with_basis(self, basis: np.ndarray) -> "PeriodicSystem":
        """The same equations projected on ``basis`` (condensed coordinates -> its columns) at every phase."""
        if self.basis is not None:
            raise ValueError("reduce: these equations are reduced already")
        return replace(self, basis=np.asarray(basis, dtype=float))

    def _eval(self, speed, phase, what, accel=0.0):
        sp, ph, ac = np.broadcast_arrays(np.asarray(speed, dtype=float), np.asarray(phase, dtype=float),
                                         np.asarray(accel, dtype=float))
        uniq, inv = np.unique(ph.ravel(), return_inverse=True)
        pm = self.at_phase(uniq).select(inv)
        flat, acc = sp.ravel(), ac.ravel()
        if what == "A":
            out = pm.state_matrix(flat, acc, aligned=True)
        elif what == "D":
            out = pm.damping(flat, aligned=True)
        else:
            out = pm.stiffness(flat, acc, aligned=True)
        return out.reshape(sp.shape + out.shape[-2:])

    def damping(self, speed, phase=0.0):
        return self._eval(speed, phase, "D")

    def stiffness(self, speed, accel=0.0, phase=0.0):
        return self._eval(speed, phase, "C", accel)

    def state_matrix(self, speed, accel=0.0, phase=0.0):
        """First-order A at each speed and phase (condensed exactly at each phase)."""
        return self._eval(speed, phase, "A", accel)
