"""Floquet multipliers of a large rotor on speed-tabulated bearings, on one basis for every speed
(:class:`TabulatedReducedFloquet`).

A journal bearing's coefficients change with speed, and so do the equations, but only on the bearings'
coordinates and only by the bearings' own terms
(:attr:`~anisorotor.equations.tabulated.TabulatedSystem.speed_coordinates`). The modal space is therefore built
once, on the equations at a reference speed (the middle of the tables' range), and its bases hold the residual
static responses to unit loads at the bearing coordinates beside the modes (a Craig-Bampton-like basis: what a
change of a bearing's coefficients does statically, every basis holds exactly, and the bearing coordinates keep
their physical motion). Each basis's equations are projected once. At a speed, the change of the bearing terms
from the reference is added on the basis's rows at the bearing coordinates, ``V_B^T (B(Omega) - B(ref)) V_B``
(``c x c`` blocks, with ``c`` the bearing coordinates), and the left-out modes' estimates take the same change
(:meth:`~anisorotor.reduction.modal_space.ModalSpace.shifted`). Everything else is
:class:`~anisorotor.analysis.reduced_floquet.ReducedFloquet`'s: the ladder; the climb from the levels the
neighbouring speeds needed; the estimate; and the checks on the full equations, which build the equations at
each speed checked.
"""

from __future__ import annotations

import threading

import numpy as np

from anisorotor.analysis.monodromy import Floquet, Multipliers
from anisorotor.analysis.reduced_floquet import ReducedFloquet, hill_check_system
from anisorotor.equations.tabulated import CHANGES_BEYOND
from anisorotor.numerics.floquet_kernels import one_blas_thread
from anisorotor.numerics.threads import in_blocks, thread_count
from anisorotor.reduction.growth import sparse_parts
from anisorotor.reduction.modal_space import ModalSpace

__all__ = ["TabulatedReducedFloquet"]

#: the speeds whose bearing changes, analyses and full-equation checks are kept (a scan asks each speed once or
#: twice; its root finding and checks come back to a few)
KEPT = 64
_MISSING = object()


class TabulatedReducedFloquet(ReducedFloquet):
    """A :class:`~anisorotor.analysis.reduced_floquet.ReducedFloquet` of a rotor on speed-tabulated bearings: one
    modal space for every speed, built at a reference speed with static vectors at the bearing coordinates
    (module notes).

    Parameters
    ----------
    equations : TabulatedSystem
        With :attr:`~anisorotor.equations.tabulated.TabulatedSystem.speed_coordinates` (refused, with the
        reason, where the equations change beyond the bearings' own terms).
    reference : float, optional
        The speed (rad/s) whose equations the modal space is built on; default the middle of the tables' range.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> from anisorotor.equations import equations
    >>> fq = TabulatedReducedFloquet(equations(load_case("journal-generator")))
    >>> res = fq.multipliers([300.0], accuracy=1e-6)
    >>> res.values.shape[1] == fq.n_state, bool(res.reduction_estimate[0] <= 1e-6)
    (True, True)
    """

    def __init__(self, equations, reference: float | None = None):
        coords = equations.speed_coordinates
        if coords is None:
            raise ValueError(CHANGES_BEYOND)
        lo, hi = equations.table_range
        self.reference_speed = 0.5 * (lo + hi) if reference is None else float(reference)
        self.table = equations
        self.coordinates = coords
        self._setup(equations.at_speed(self.reference_speed), coords)
        self.equations = equations  # the protocol's: at_speed gives the equations at each speed
        self.first_speed = equations.first_speed
        self._kept: dict[tuple, object] = {}
        self._lock = threading.Lock()  # the speeds of a batch run in threads (_at)
        self._projected: dict[int, object] = {}

    def _keep(self, key: tuple, make):
        """A value kept per speed and kind (``key[0]``): the newest last, at most :data:`KEPT` of each kind."""
        with self._lock:
            value = self._kept.pop(key, _MISSING)
        if value is _MISSING:
            value = make()
        with self._lock:
            kind = [k for k in self._kept if k[0] == key[0]]
            for old in kind[:max(0, len(kind) + 1 - KEPT)]:
                self._kept.pop(old, None)
            self._kept[key] = value
        return value

    def changes(self, speed: float) -> dict:
        """The bearing terms at ``speed`` less those at the reference speed, on :attr:`coordinates`
        (``{key: (c, c)}``).
        """
        return self._keep(("changes", float(speed)), lambda: self.table.speed_change(speed, self.reference_speed))

    def projected(self, k: int):
        """The equations on the basis ``k`` at every speed (:meth:`TabulatedSystem.projected`)."""
        if k not in self._projected:
            self._projected[k] = self.table.projected(self.basis(k), self.reference_speed)
        return self._projected[k]

    def equations_at(self, speed: float):
        """The unreduced equations at ``speed`` (built there: for the checks)."""
        return self.table.at_speed(float(speed))

    def space_at(self, speed: float) -> ModalSpace:
        """The modal space with the bearing terms at ``speed`` (the same modes and bases)."""
        return self.space.shifted(self.coordinates, self.changes(speed))

    def engine_at(self, k: int, speed: float) -> Floquet:
        """The analysis of the basis ``k`` at ``speed``: its projected equations with ``V_B^T dB V_B`` added."""
        return self._keep(("engine", k, float(speed)), lambda: Floquet(self.projected(k).at_speed(speed)))

    def hill_at(self, speed: float):
        return self._keep(("hill", float(speed)), lambda: hill_check_system(self.equations_at(speed)))

    def sparse_parts_at(self, speed: float) -> dict:
        return self._keep(("sparse", float(speed)), lambda: sparse_parts(self.equations_at(speed)))

    @property
    def rest_speed(self) -> float:
        """0 where the tables reach it, else their first speed (where
        :class:`~anisorotor.analysis.floquet.FloquetAtSpeeds` reads the natural frequencies too).
        """
        return 0.0 if self.table.table_range[0] <= 0.0 else float(self.first_speed)

    @property
    def held_bytes(self) -> int:
        """Bytes it holds: its bases' analyses at the speeds kept, its modal space and the reference equations."""
        kept = sum(getattr(v, "held_bytes", 0) for v in self._kept.values())
        return super().held_bytes + kept

    def release(self) -> None:
        super().release()
        for v in self._kept.values():
            if isinstance(v, Floquet):
                v.release()

    def _at(self, level, speeds, steps, accuracy, check, backend, start=None, stream=False) -> Multipliers:
        """The multipliers of the basis at ``level`` at each speed, each on its own equations (several speeds at
        once in threads, one BLAS thread each), their phase grids made in pieces and not kept.
        """
        k = self.sizes[level]
        out = Multipliers.empty(speeds.size, self.n_state)
        found: list = [None] * speeds.size

        def run(lo, hi):
            for i in range(lo, hi):
                eng = self.engine_at(k, speeds[i])
                first = None if start is None else np.asarray(start)[i:i + 1]
                # streamed: one speed's grid serves no other speed, and each step count of its ladder is a new one
                res = eng.multipliers(speeds[i:i + 1], steps, accuracy, check, backend, True, start=first)
                found[i] = self._completed(res, k, speeds[i:i + 1], self.space_at(speeds[i]))

        if thread_count(speeds.size) > 1:
            with one_blas_thread():
                in_blocks(speeds.size, run, outer=True)
        else:
            run(0, speeds.size)
        for i, res in enumerate(found):
            out.assign([i], res)
        return out
