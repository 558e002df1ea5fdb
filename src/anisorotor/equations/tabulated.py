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

Where the pipeline only adds the tabulated parts' terms to the rest (no condensation, damping or modal
reduction mixes them in), the equations change from speed to speed on the tabulated parts' coordinates alone,
by those parts' own terms (:attr:`TabulatedSystem.speed_coordinates`, :meth:`TabulatedSystem.speed_terms`): a
reduction then projects the rest once (:mod:`anisorotor.analysis.reduced_tabulated`).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from anisorotor.equations.reduction import project

__all__ = ["TabulatedSystem", "CHANGES_BEYOND"]


#: why a tabulated rotor's equations have no one basis for every speed
CHANGES_BEYOND = ("reduce: these equations change with speed beyond the tabulated bearings' own terms (a condensed "
                  "bearing node, damping built on the modes at rest, a modal reduction), so they are reduced speed "
                  "by speed")


def _difference(now: dict, base: dict) -> dict:
    return {key: np.asarray(now.get(key, 0.0)) - np.asarray(base.get(key, 0.0)) for key in set(now) | set(base)}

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
    terms : callable, optional
        ``terms(rotor_at_a_speed) -> (dofs, {key: matrix})``: the tabulated parts' own terms on their
        coordinates (:meth:`~anisorotor.equations.assembly.SpeedAssembly.tabulated`), for
        :meth:`speed_terms`.
    """

    def __init__(self, rotor, frame: str, build, periodic: bool, terms=None):
        self.rotor = rotor
        self.frame = frame
        self.is_periodic = bool(periodic)
        self._build = build
        self._terms = terms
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

    @property
    def table_range(self) -> tuple[float, float]:
        """The speeds (rad/s) every tabulated part has coefficients at: the latest start and the earliest end of
        their ranges (a journal bearing's linearization: above 0, no end).
        """
        ranges = [b.speed_range for b in self.rotor.bearings if getattr(b, "is_speed_dependent", False)]
        return max(r[0] for r in ranges), min(r[1] for r in ranges)

    @functools.cached_property
    def speed_coordinates(self) -> np.ndarray | None:
        """The coordinates (indices into :attr:`dofs`) of the tabulated parts, where the equations' whole change
        with speed is those parts' own terms (:meth:`speed_terms`); None where it is not.

        It holds where the pipeline only adds the parts' terms to the rest: no condensation of a massless
        bearing node, no damping built on the modes at rest, no modal reduction mixes them in.  It is checked
        on the equations at the two ends of :attr:`table_range`: their difference must be the difference of the
        parts' terms there, on those coordinates, to round-off.  None also where the range has no end (a journal
        bearing's linearization) or no terms were given.
        """
        lo, hi = self.table_range
        if self._terms is None or not (math.isfinite(hi) and hi > lo):
            return None
        a, b = self.at_speed(lo), self.at_speed(hi)
        labels, ta = self.speed_terms_at(lo)
        _, tb = self.speed_terms_at(hi)
        if not (hasattr(a, "mats") and hasattr(b, "mats")) or list(a.dofs) != list(b.dofs):
            return None
        index = {d: i for i, d in enumerate(a.dofs)}
        if any(d not in index for d in labels):
            return None
        idx = np.array([index[d] for d in labels], dtype=int)
        block = np.ix_(idx, idx)
        for key in set(a.mats) | set(b.mats) | set(ta) | set(tb):
            xa, xb = (np.asarray(m[key]) if key in m else 0.0 for m in (a.mats, b.mats))
            diff = np.array(np.broadcast_to(np.asarray(xa - xb, dtype=float), (a.n, a.n)))
            diff[block] -= np.asarray(ta.get(key, 0.0)) - np.asarray(tb.get(key, 0.0))
            scale = max(float(np.abs(xa).max(initial=0.0)), float(np.abs(xb).max(initial=0.0)), 1e-300)
            if float(np.abs(diff).max(initial=0.0)) > 1e-12 * scale:
                return None
        return idx

    def speed_terms_at(self, speed: float) -> tuple[list, dict]:
        """The tabulated parts' own terms at ``speed``: their coordinates' labels and matrices on those."""
        if self._terms is None:
            raise ValueError("speed: these equations were built without the tabulated parts' own terms")
        return self._terms(self.rotor.at_speed(float(speed)))

    def speed_terms(self, speed: float) -> dict:
        """The tabulated parts' coefficient matrices at ``speed`` on :attr:`speed_coordinates` (``{key: (c, c)}``):
        the equations at two speeds differ by the difference of these, there alone.
        """
        if self.speed_coordinates is None:
            raise ValueError(CHANGES_BEYOND)
        return self.speed_terms_at(speed)[1]

    def speed_change(self, speed: float, reference: float) -> dict:
        """:meth:`speed_terms` at ``speed`` less those at ``reference``: the equations' whole change between them."""
        return _difference(self.speed_terms(speed), self.speed_terms(reference))

    def projected(self, basis: np.ndarray, reference: float) -> "TabulatedSystem":
        """These equations on the columns of ``basis`` (n, r): projected once at ``reference`` (rad/s), and at each
        speed the change from there added on the basis's rows at :attr:`speed_coordinates`,
        ``V_B^T (B(Omega) - B(ref)) V_B`` (the equations there projected whole, to round-off).
        """
        if self.speed_coordinates is None:
            raise ValueError(CHANGES_BEYOND)
        ref = project(self.at_speed(reference), basis)
        rows = basis[self.speed_coordinates]
        base = self.speed_terms(reference)

        def build(rotor):
            mats = dict(ref.mats)
            for key, d in _difference(self._terms(rotor)[1], base).items():
                mats[key] = mats[key] + rows.T @ d @ rows if key in mats else rows.T @ d @ rows
            return ref.with_mats(**mats)

        return TabulatedSystem(self.rotor, self.frame, build, self.is_periodic)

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
