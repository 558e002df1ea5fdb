"""The time integration's modal reduction with error control (large models,
:func:`anisorotor.timedomain.simulate.simulate`).

A rotor's equations are projected on a ladder of bases: the lowest modes of the phase-mean equations
at rest (:class:`~anisorotor.reduction.modal_space.ModalSpace`) with their partners, and the residual static
responses to the loads (unbalance, gravity, unit loads at the disks and where the phase variation acts),
kept as Ritz vectors only up to twice the highest Rayleigh frequency of one of them: an explicit
integrator's step is set by the fastest coordinate, and the near-dependent differences of static vectors
are the mesh's high modes again.  The least damped high modes a Floquet basis adds are left out for the
same reason.  Each basis is turned so that its first coordinates are the disks' ``zeta, eta``: the
integrator's records, clearances and peaks work unchanged.  How the basis is sized (its histories
against the next smaller basis's on the same steps) is :func:`anisorotor.timedomain.simulate.simulate`'s.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from anisorotor.equations import LinearSystem, as_equations, is_equations
from anisorotor.equations.reduction import REDUCE_ABOVE, project
from anisorotor.reduction.ladder import basis_ladder, first_level
from anisorotor.reduction.modal_space import ModalSpace

__all__ = ["Reduction", "reduce_choice", "REDUCE_ABOVE", "REDUCE_ACCURACY"]

#: default accuracy of a reduced run: the change of the disk histories from the next smaller basis, relative
#: to their largest amplitude
REDUCE_ACCURACY = 1e-3


class Reduction:
    """A rotor's equations on a ladder of modal bases (:class:`~anisorotor.reduction.modal_space.ModalSpace`):
    the lowest modes of the phase-mean equations at rest with their partners (not the least damped high ones
    a Floquet basis adds: they would set the step), and the residual static responses to the unbalance,
    gravity, unit loads at the disks and at the coordinates the phase variation touches (the bearings).  Each
    basis is turned so that its first coordinates are the disks' ``zeta, eta`` themselves (the rest vanish
    there): the integrator's records, clearances and peaks work unchanged.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> rotor = load_case("friswell-5.9.1")
    >>> red = Reduction(rotor)
    >>> eq = red.equations(red.sizes[0])
    >>> eq.dofs[:2], eq.n < red.space.n
    ([(2, 'zeta'), (2, 'eta')], True)
    """

    def __init__(self, rotor, eq=None):
        eq = as_equations(rotor, "rotating") if eq is None else eq  # ``eq``: the rotor's, assembled already
        if not isinstance(eq, LinearSystem):
            raise ValueError("reduce: phase-wise condensed equations (massless anisotropic bearings) are not "
                             "reduced for the time integration; reduce=False")
        self.full = eq
        self.disks = [(d.node, name) for d in rotor.disks for name in ("zeta", "eta")]
        self.index = [eq.dofs.index(x) for x in self.disks]
        unit = np.zeros((eq.n, len(self.index)))
        unit[self.index, np.arange(len(self.index))] = 1.0
        loads = np.column_stack([eq.forces[k] for k in ("f2", "f1", "g_c", "g_s")] + [unit])
        self.space = ModalSpace(eq)
        self._loads = self.space.modes.T @ np.hstack([loads, np.eye(eq.n)[:, self.space.varying]])
        self.sizes = basis_ladder(lambda k: self._chosen(k).size + self._static(self._chosen(k)).shape[1],
                                  self.space.n)  # the last: every mode (exact)
        self._eqs: dict = {}

    def start(self, top_speed: float) -> int:
        """The first level (:func:`~anisorotor.reduction.ladder.first_level`)."""
        return first_level(self.sizes, self.space.frequencies, top_speed)

    def _chosen(self, k: int) -> np.ndarray:
        """The lowest ``k`` modes and their partners (:meth:`~anisorotor.reduction.modal_space.ModalSpace.partners`;
        not the least damped high ones a Floquet basis adds: they would set the step).
        """
        low = np.arange(min(k, self.space.n))
        p = self.space.partner[low]
        return np.union1d(low, p[p >= 0])

    def _static(self, chosen) -> np.ndarray:
        """Modal coordinates (n, s) of the residual static responses to the loads over the modes not chosen, as
        the Ritz vectors of their span up to twice the highest Rayleigh frequency of one of them (their
        near-dependent differences are the high modes again, and would set the step).
        """
        rest = np.setdiff1d(np.arange(self.space.n), chosen)
        w2 = self.space.frequencies[rest] ** 2
        if not rest.size or not np.all(w2 > 0):
            return np.zeros((self.space.n, 0))
        c = self._loads[rest] / w2[:, None]
        c = c[:, np.linalg.norm(c, axis=0) > 0]
        if not c.shape[1]:
            return np.zeros((self.space.n, 0))
        cap = 4.0 * float(np.max(np.sum(c * c * w2[:, None], axis=0) / np.sum(c * c, axis=0)))
        u, sv, _ = np.linalg.svd(c, full_matrices=False)
        u = u[:, sv > 1e-8 * sv.max()]
        theta, y = np.linalg.eigh(u.T @ (w2[:, None] * u))
        out = np.zeros((self.space.n, int(np.sum(theta <= cap))))
        out[rest] = u @ y[:, theta <= cap]
        return out

    def basis(self, k: int) -> np.ndarray:
        """The basis of size ``k`` on the full coordinates, its first columns unit at one disk coordinate each."""
        chosen = self._chosen(k)
        v = (self.space.modes @ np.hstack([np.eye(self.space.n)[:, chosen], self._static(chosen)])
             if k < self.space.n else self.space.modes)
        b = v[self.index]
        u, sv, vt = np.linalg.svd(b)
        if sv.min(initial=1.0) < 1e-10 * sv.max(initial=1.0):
            raise ValueError("reduce: the basis does not move every disk on its own")
        null = vt[b.shape[0]:].T  # zero at the disks
        return np.hstack([v @ np.linalg.pinv(b), v @ null])

    def project_state(self, k: int, state) -> np.ndarray:
        """A full start state ``(q, q')`` ((runs,) 2 n) on the basis of size ``k`` (mass-orthogonal projection)."""
        t = self.basis(k)
        mt = self.full.mats["M"] @ t
        x = np.atleast_2d(np.asarray(state, dtype=float))
        n = t.shape[0]
        if x.shape[-1] != 2 * n:
            raise ValueError(f"initial: a start state needs 2 x {n} values (q, q'), got {x.shape[-1]}")
        a = t.T @ mt
        return np.hstack([np.linalg.solve(a, mt.T @ x[:, :n].T).T, np.linalg.solve(a, mt.T @ x[:, n:].T).T])

    def equations(self, k: int) -> LinearSystem:
        """The equations on the basis of size ``k`` (its first coordinates the disks' ``zeta, eta``)."""
        if k not in self._eqs:
            t = self.basis(k)
            red = project(self.full, t)
            dofs = self.disks + [(j, "mode") for j in range(t.shape[1] - len(self.disks))]
            self._eqs[k] = replace(red, dofs=dofs)
        return self._eqs[k]


def reduce_choice(model, reduce, compiled, torque):
    """Whether :func:`simulate` reduces: ``reduce`` True / False, or None: above :data:`REDUCE_ABOVE` states
    for a rotor with disks, not packed already, not under a driving torque.  Returns ``(reduce, eq)``, ``eq``
    the rotor's rotating-frame equations where deciding assembled them (else None), for the run to reuse.
    """
    if reduce is not None and not isinstance(reduce, (bool, np.bool_)):
        raise ValueError(f"reduce: True, False or None (by size), got {reduce!r}")
    if reduce is False or (reduce is None and (compiled is not None or torque is not None or is_equations(model)
                                               or not getattr(model, "disks", None))):
        return False, None
    why = ("a packed model (compiled=) is integrated as packed" if compiled is not None else
           "a driving torque takes the shaft forces at the disks, which a reduced model does not keep"
           if torque is not None else "it needs a rotor with disks (their response is what is controlled)"
           if is_equations(model) or not getattr(model, "disks", None) else None)
    if why is not None:
        raise ValueError(f"reduce: {why}; reduce=False")
    eq = as_equations(model, "rotating")
    return bool(reduce) or (isinstance(eq, LinearSystem) and 2 * eq.n > REDUCE_ABOVE), eq
