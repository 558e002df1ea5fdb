"""Floquet multipliers of a large model on a modal basis sized to the accuracy (:class:`ReducedFloquet`).

Large models are reduced by default above :data:`~anisorotor.equations.reduction.REDUCE_ABOVE` states
(:func:`~anisorotor.analysis.floquet.prepare`, :func:`~anisorotor.analysis.floquet.floquet` and the scans;
``reduce=False`` or ``--no-reduce`` turns it off). The equations are projected on a basis of a
:class:`~anisorotor.reduction.modal_space.ModalSpace`: the lowest undamped modes of the phase-mean equations at
rest, the least damped of the others, static correction vectors at the coordinates the phase variation touches (the
bearings), no state matrix of the full model. The modes left out are estimated alone, or with the mode the speed
terms couple them to (their multipliers ``exp(lambda T)`` join the reduced ones, so the count is the full state
size): an undamped high mode, which the bearings hardly move, decides the spectral radius of the full model wherever
nothing is unstable (``rho = 1 - 4e-9`` on a 50-element rotor at 60 rad/s, where the lowest modes give ``0.99953``).
The basis grows by about 1.5 at each speed (8, 12, 18, 28, ... modes) until the spectral radius changes by at most
``acc`` from the next smaller basis on the same steps; that change is the reported estimate
(:class:`~anisorotor.analysis.monodromy.Multipliers`, ``FloquetResult.reduction_estimate``) and the larger basis's
result is returned. The last size is every mode (exact, estimate 0). At one speed
(:func:`~anisorotor.analysis.floquet.floquet`) the estimate is checked against the unreduced equations by a second
route: the distance of the reduced spectral radius from the unreduced equations' eigenvalue (time-invariant,
shift-invert) or multiplier (periodic, sparse Hill near the central exponent,
:meth:`ReducedFloquet.central_exponent`) nearest the reduced dominant one. That catches a lightly damped mesh mode
that every nested basis gets wrong alike, which the change between bases misses; it cannot catch a left-out mode
growing faster than its estimate. A scan checks its boundaries and a few speeds so
(:func:`~anisorotor.analysis.floquet.checked`), and reports the largest distance beside the nested estimate
(docs/floquet.md).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from anisorotor.analysis.hill import HillSystem, SparseHarmonics, hill
from anisorotor.analysis.modal import rest_frequencies
from anisorotor.analysis.monodromy import (ACCURACY, CACHE_BYTES, Floquet, Multipliers, check_speeds,
                                           descending, one_speed_equations)
from anisorotor.equations.reduction import project
from anisorotor.reduction.growth import dominant_eigenvalue, nearest_eigenvalue, sparse_parts
from anisorotor.reduction.ladder import REDUCED_FREQUENCY, basis_ladder, climb, first_level
from anisorotor.reduction.modal_space import ModalSpace

__all__ = ["ReducedFloquet", "HILL_CHECK_TRUNCATIONS", "hill_check_system"]

#: harmonics of the sparse Hill check of a reduced periodic multiplier: doubled from the first until the
#: multiplier found changes by at most the accuracy, up to the last
HILL_CHECK_TRUNCATIONS = (4, 8, 16, 32)


def hill_check_system(eq) -> HillSystem | None:
    """``eq`` prepared for the sparse Hill check of a reduced multiplier; None where the equations have no exact
    sparse Fourier series (phase-wise condensed equations: sampling them would be dense, so they go unchecked).
    """
    try:
        SparseHarmonics(eq)
    except ValueError:
        return None
    return HillSystem(eq)


class ReducedFloquet:
    """Floquet analysis of equations on a modal basis grown at each speed until the spectral radius settles.

    A :class:`~anisorotor.reduction.modal_space.ModalSpace` of the equations and a ladder of bases on it
    (:func:`~anisorotor.reduction.ladder.basis_ladder`); the equations projected on each basis are a
    :class:`~anisorotor.analysis.monodromy.Floquet` of their own, the reduced system, and the one adaptive loop
    (:func:`~anisorotor.reduction.ladder.climb`) takes the spectral radius as its error quantity.  It answers
    what a :class:`~anisorotor.analysis.monodromy.Floquet` does, with the full state's count of multipliers
    (the modes left out as their estimates) and the reduction's estimate in :class:`Multipliers`.

    Parameters
    ----------
    model : Rotor, PeriodicSystem or LinearSystem
        Equations the same at every speed (take a tabulated rotor at one speed, ``at_speed``).
    frame : {"rotating", "fixed"}, optional
        For a Rotor.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> fq = ReducedFloquet(load_case("flexible3-mu03"))
    >>> res = fq.multipliers([150.0], accuracy=1e-6)
    >>> res.values.shape[1] == fq.n_state, bool(res.reduction_estimate[0] <= 1e-6)
    (True, True)
    """

    def __init__(self, model, frame: str | None = None):
        self._setup(one_speed_equations(model, frame), None)

    def _setup(self, eq, static_at) -> None:
        """Its modal space on the equations ``eq`` (one set: those of every speed, or a reference speed's),
        with static vectors at ``static_at`` besides (:class:`~anisorotor.reduction.modal_space.ModalSpace`).
        """
        self.equations = self.reference = eq
        self.frame = eq.frame
        self.phase_period = float(eq.phase_period)
        self.space = ModalSpace(eq, static_at=static_at)
        self.sizes = basis_ladder(self.space.size, self.space.n)  # the last: every mode, nothing left out (exact)
        self.level = 0  # the highest level a call has needed (the largest basis used so far)
        #: the speeds evaluated so far (ascending), the level each settled on and the level it proved needed there
        #: (the one it settled on where that was above the level it started at: the next smaller basis did not
        #: settle; or where it is unstable, a tongue that may go on past it; else -1)
        self._seen = (np.zeros(0), np.zeros(0, dtype=int), np.zeros(0, dtype=int))
        self._engines: dict[int, Floquet] = {}
        pm0 = eq.at_phase(np.array([0.0]))
        self.n_state, self.dofs = pm0.n_state, pm0.dofs
        self.w_max = float(self.space.frequencies.max(initial=0.0))

    def at_speed(self, speed: float) -> ReducedFloquet:
        """Itself: its equations hold at every speed."""
        return self

    @property
    def cached_bytes(self) -> int:
        """Bytes of the phase grids its bases' analyses keep."""
        return sum(e.cached_bytes for e in self._engines.values())

    @property
    def held_bytes(self) -> int:
        """Bytes it holds: its bases' analyses, its modal space and its unreduced equations."""
        return (sum(e.held_bytes for e in self._engines.values()) + self.space.nbytes
                + int(getattr(self.reference, "nbytes", 0)))

    def release(self) -> None:
        """Drop the phase grids its bases' analyses keep."""
        for e in self._engines.values():
            e.release()

    @property
    def basis_size(self) -> int:
        """Coordinates of the largest basis used so far."""
        return self.engine(self.sizes[self.level]).n_state // 2

    def phase_matrices(self, phases):
        """The unreduced equations' matrices at ``phases``."""
        return self.reference.at_phase(np.atleast_1d(np.asarray(phases, dtype=float)))

    @functools.cached_property
    def hill_system(self):
        """The unreduced equations prepared for the sparse Hill check of a reduced multiplier
        (:meth:`_hill_radius`, :func:`hill_check_system`).
        """
        return hill_check_system(self.reference)

    @functools.cached_property
    def sparse_parts(self) -> dict:
        """The unreduced equations' coefficients as scipy.sparse, made once for the shift-invert check of a
        time-invariant reduction (:meth:`_unreduced_radius`) at every speed it is asked at.
        """
        return sparse_parts(self.reference)

    def basis(self, k: int) -> np.ndarray:
        """The ladder's basis ``k`` on the coordinates of the equations (every mode at the ladder's top)."""
        return self.space.basis(k) if k < self.space.n else self.space.modes

    def engine(self, k: int) -> Floquet:
        """The :class:`~anisorotor.analysis.monodromy.Floquet` of the equations on the ladder's basis ``k``."""
        if k not in self._engines:
            self._engines[k] = Floquet(project(self.reference, self.basis(k)))
        return self._engines[k]

    # the equations, the modal space and a basis's analysis at a speed: those of every speed here; a rotor with
    # tabulated parts has its own at each (:class:`~anisorotor.analysis.reduced_tabulated.TabulatedReducedFloquet`)
    def equations_at(self, speed: float):
        """The unreduced equations at ``speed``."""
        return self.equations

    def space_at(self, speed: float) -> ModalSpace:
        """The modal space of the equations at ``speed``."""
        return self.space

    def engine_at(self, k: int, speed: float) -> Floquet:
        """The analysis of the equations at ``speed`` on the ladder's basis ``k``."""
        return self.engine(k)

    def hill_at(self, speed: float):
        """:attr:`hill_system` of the equations at ``speed``."""
        return self.hill_system

    def sparse_parts_at(self, speed: float) -> dict:
        """:attr:`sparse_parts` of the equations at ``speed``."""
        return self.sparse_parts

    def _trim(self, used: int) -> None:
        """The basis ``used`` last: the others' phase grids go, least recently used first, while all the bases'
        grids together take more than :data:`~anisorotor.analysis.monodromy.CACHE_BYTES` (each basis keeps its own
        grids within that bound; a scan that climbs to large bases would otherwise keep every basis's).
        """
        self._engines[used] = self._engines.pop(used)  # the most recent last
        for k in list(self._engines)[:-1]:
            if self.cached_bytes <= CACHE_BYTES:
                break
            self._engines[k].release()

    def integrated(self, size: int, speed: float) -> Floquet | None:
        """The analysis at ``speed`` of the basis whose reduced equations have ``size`` states (that of a monodromy
        matrix :meth:`multipliers` gave), None where no basis used so far has as many.
        """
        k = next((k for k, e in self._engines.items() if e.n_state == size), None)
        return None if k is None else self.engine_at(k, speed)

    def _at(self, level, speeds, steps, accuracy, check, backend, start=None, stream=False) -> Multipliers:
        k = self.sizes[level]
        res = self.engine(k).multipliers(speeds, steps, accuracy, check, backend, stream, start=start)
        self._trim(k)
        return self._completed(res, k, speeds, self.space)

    def _completed(self, res: Multipliers, k: int, speeds, space: ModalSpace) -> Multipliers:
        """``res`` of the basis ``k`` at ``speeds`` with the left-out modes' estimates of ``space`` among its
        multipliers (the full state's count) and its basis size.
        """
        if k < space.n:
            left = space.omitted_multipliers(k, speeds)
            values = np.concatenate([res.values, left], axis=1)
            estimated = np.concatenate([np.zeros(res.values.shape, bool), np.ones(left.shape, bool)], axis=1)
            order = descending(values)
            res.values = np.take_along_axis(values, order, axis=-1)
            res.estimated = np.take_along_axis(estimated, order, axis=-1)
            res.krein = None  # the left-out modes' estimates have no eigenvectors to sign
        res.basis[:] = self.engine(k).n_state // 2
        return res

    def _radius(self, level, speeds, nsteps, backend, stream=False):
        """Spectral radius at ``level`` on given steps per speed (no step control: for the estimate)."""
        out = np.empty(speeds.size)
        for n in np.unique(nsteps):
            sel = np.flatnonzero(nsteps == n)
            out[sel] = self._at(level, speeds[sel], int(n), ACCURACY, False, backend, stream=stream).spectral_radius
        return out

    def _starts(self, speeds) -> np.ndarray:
        """Each speed's first level: :func:`~anisorotor.reduction.ladder.first_level` for the highest of ``speeds``,
        or more where the speeds evaluated before ask for it: between two evaluated speeds (a refinement's or a
        boundary's), the larger of the levels they settled on; beyond the last or before the first (the next piece
        of a scan's grid), the level proved needed at the nearest, or the one it settled on where it is unstable; at
        a speed evaluated before, its own.  The speeds
        around a tongue start on the basis the tongue needed, as they did when every call started on the highest
        level used before, and the stable speeds away from it on the first: every speed still climbs until its
        spectral radius settles.
        """
        base = first_level(self.sizes, self.space.frequencies, float(np.max(speeds)))
        w, settled, proved = self._seen
        if not w.size:
            return np.full(speeds.size, base)
        j = np.searchsorted(w, speeds)
        at, below = np.minimum(j, w.size - 1), np.maximum(j - 1, 0)
        between = np.maximum(settled[below], settled[at])
        near = np.where((j > 0) & (j < w.size), between, np.where(j == 0, proved[0], proved[-1]))
        near = np.where(w[at] == speeds, settled[at], near)
        return np.maximum(base, near)

    def _record(self, speeds, settled, proved) -> None:
        """Keep the levels ``speeds`` settled on and proved (-1: none) beside those before (a speed evaluated again:
        the larger of each, what was proved stays true).
        """
        w0, s0, p0 = self._seen
        w, st, pr = np.concatenate([w0, speeds]), np.concatenate([s0, settled]), np.concatenate([p0, proved])
        order = np.argsort(w, kind="stable")
        w, st, pr = w[order], st[order], pr[order]
        first = np.concatenate([[True], w[1:] != w[:-1]])
        group = np.cumsum(first) - 1
        top_s, top_p = np.full(int(first.sum()), -1), np.full(int(first.sum()), -1)
        np.maximum.at(top_s, group, st)
        np.maximum.at(top_p, group, pr)
        self._seen = (w[first], top_s, top_p)

    def multipliers(self, speeds, steps=None, accuracy: float = ACCURACY, check: bool = False,
                    backend: str = "auto", stream: bool = False) -> Multipliers:
        """The multipliers at each speed (:meth:`~anisorotor.analysis.monodromy.Floquet.multipliers`), the basis
        grown at each speed until the spectral radius changes by at most ``accuracy``: the reduction's estimate,
        the change from the next smaller basis on the same steps (0 on every mode).  ``stream``: a basis's phase
        grid larger than :data:`~anisorotor.analysis.monodromy.MAX_GRID_BYTES` is made and used in pieces instead of
        refused (a scan's boundaries: near a tongue's edge the estimate can ask for a large basis on many steps).

        Each speed starts at the level :meth:`_starts` gives it; the speeds that start on one level climb together
        (:func:`~anisorotor.reduction.ladder.climb`).  A speed that settled below a neighbour of the batch that
        proved a larger basis needed (a tongue's edge) is taken again from that neighbour's level: both sides of an
        edge on the basis the tongue needed.  A climb keeps its steps: the next basis starts from the steps the last
        one needed, and where it settles on the same steps the last basis's spectral radius there is the estimate's
        comparison as it is (the same integration, not repeated).
        """
        speeds = check_speeds(speeds)
        if steps is not None and int(steps) < 1:
            raise ValueError(f"steps: need at least 1 step per period, got {steps}")
        if not speeds.size:
            return self._at(0, speeds, steps, accuracy, check, backend)
        out = Multipliers.empty(speeds.size, self.n_state)
        starts = self._starts(speeds)
        levels = self._climbs(out, speeds, starts, steps, accuracy, check, backend, stream)
        proved = np.where(levels > starts, levels, -1)
        carried = np.where(out.spectral_radius > 1.0, levels, proved)  # a tongue goes on past its last speed
        order = np.argsort(speeds, kind="stable")
        nb = np.full(speeds.size, -1)
        if speeds.size > 1:
            p = proved[order]
            nb[order] = np.maximum(np.concatenate([[-1], p[:-1]]), np.concatenate([p[1:], [-1]]))
        again = np.flatnonzero(nb > levels)
        if again.size:
            part = Multipliers.empty(again.size, self.n_state)
            levels[again] = self._climbs(part, speeds[again], nb[again], steps, accuracy, check, backend, stream)
            out.assign(again, part)
            out.reduction_estimate[again] = part.reduction_estimate
        self.level = max(self.level, int(levels.max()))
        self._record(speeds, levels, carried)
        return out

    def _climbs(self, out, speeds, starts, steps, accuracy, check, backend, stream=False) -> np.ndarray:
        """Climb each speed from its level of ``starts``, those of one start together, into ``out``; the levels."""
        levels = np.empty(speeds.size, dtype=int)
        for first in np.unique(starts):
            group = np.flatnonzero(starts == first)
            below = np.full(group.size, np.nan)  # the spectral radius on the last level climbed, and its steps
            below_steps = np.zeros(group.size, dtype=int)

            def settle(lv: int, idx: np.ndarray, group=group, first=first, below=below,
                       below_steps=below_steps) -> np.ndarray:
                sel = group[idx]
                start = None if lv == first or steps is not None else out.steps[sel]
                res = self._at(lv, speeds[sel], steps, accuracy, check, backend, start=start, stream=stream)
                if self.sizes[lv] == self.space.n:
                    est = np.zeros(idx.size)  # every mode: the equations themselves
                else:
                    smaller = np.where(below_steps[idx] == res.steps, below[idx], np.nan)
                    again = np.flatnonzero(np.isnan(smaller))
                    if again.size:
                        smaller[again] = self._radius(lv - 1, speeds[sel[again]], res.steps[again], backend, stream)
                    est = np.abs(res.spectral_radius - smaller)
                out.assign(sel, res)
                out.reduction_estimate[sel] = est
                below[idx], below_steps[idx] = res.spectral_radius, res.steps
                return ~(est > accuracy)

            levels[group] = climb(len(self.sizes) - 1, int(first), group.size, settle)
        return levels

    def monodromy(self, speeds, steps=None, accuracy: float = ACCURACY, backend: str = "auto"):
        """Psi(T) of the reduced equations on the basis each speed settles on, and the steps used."""
        res = self.multipliers(speeds, steps, accuracy, backend=backend)
        return res.monodromy, res.steps

    first_speed = 0.0  # the equations hold from rest

    def rest_frequencies(self, hi: float | None = None) -> np.ndarray:
        """The lowest natural frequencies at rest, by shift-invert: those up to the basis's reach of a scan up to
        ``hi`` (:data:`~anisorotor.reduction.ladder.REDUCED_FREQUENCY` times ``hi``), every one without ``hi``.
        """
        reach = None if hi is None else max(1, int(np.sum(self.space.frequencies <= REDUCED_FREQUENCY * hi)))
        return rest_frequencies(self.equations_at(self.rest_speed), reach)

    @property
    def rest_speed(self) -> float:
        """The speed whose equations give the natural frequencies "at rest": 0 (the equations hold from rest)."""
        return 0.0

    def mean_exponents(self, speed: float, size: int | None = None) -> np.ndarray | None:
        """The modal space's estimates of every mode's exponents at ``speed`` (N,), as the multipliers of
        :meth:`multipliers` hold them (:meth:`~anisorotor.analysis.monodromy.Floquet.mean_exponents`); None where
        the space does not hold every state.  ``size``: those of the basis whose reduced equations have ``size``
        states instead, its own multipliers' (the phase-mean eigenvalues of its equations; None where no basis
        used so far has as many).
        """
        if size is not None and size != self.n_state:
            eng = self.integrated(int(size), float(speed))
            return None if eng is None else eng.mean_exponents(speed)
        lam = self.space_at(speed).exponents(np.array([float(speed)]), np.arange(self.space.n))[0]
        return lam if lam.size == self.n_state else None

    def rest_growth(self) -> float:
        """Largest real part of the eigenvalues at rest (phase 0): the basis's, and the modes left out's."""
        k = self.sizes[max(self.level, 1)]
        g = self.engine_at(k, 0.0).rest_growth()
        return max(g, self.space_at(0.0).rest_growth(k)) if k < self.space.n else g

    # ------------------------------------------------------------ the check on the unreduced equations
    def unreduced_distance(self, basis: int, speed: float, mu, accuracy: float) -> float | None:
        """How far a reduced spectral radius (multipliers ``mu`` at ``speed`` on ``basis`` coordinates) lies from
        the unreduced equations' value nearest its dominant multiplier: the eigenvalue found by shift-invert for
        time-invariant equations (:meth:`_unreduced_radius`), the multiplier found by the sparse Hill solver
        for periodic ones (:meth:`_hill_radius`).  A lower bound of the error: it does not see a left-out mode
        growing faster than its estimate.  None where no check exists (periodic equations condensed phase by
        phase).
        """
        period = self.phase_period / speed
        check = self._hill_radius if self.equations.is_periodic else self._unreduced_radius
        return check(basis, speed, period, mu, accuracy)

    def _level_of(self, basis: int) -> int:
        """The basis size (the ladder's ``k``) whose reduced equations have ``basis`` coordinates."""
        return next(k for k in self.sizes if self.engine(k).n_state // 2 == basis)

    def _unreduced_radius(self, basis: int, speed: float, period: float, mu, accuracy: float) -> float:
        """Time-invariant equations reduced: the distance of the reduced spectral radius from ``exp(Re(lambda) T)``
        of the unreduced equations' eigenvalue nearest the reduced equations' dominant one (shift-invert,
        :func:`~anisorotor.reduction.growth.nearest_eigenvalue`).  The reduction's estimate takes it: where every
        nested basis gets a lightly damped mode of the mesh wrong alike, the nested estimate misses it and this
        does not.
        """
        reduced = self.engine_at(self._level_of(basis), speed).equations
        near = nearest_eigenvalue(self.equations_at(speed), speed, dominant_eigenvalue(reduced, speed),
                                  self.sparse_parts_at(speed))
        return abs(float(np.abs(mu).max()) - math.exp(near.real * period))

    def central_exponent(self, basis: int, speed: float, mu: complex) -> complex:
        """The exponent of a reduced multiplier ``mu`` at ``speed`` as Hill's method sees it, in its central copy.

        ``log(mu) / T`` holds the exponent modulo the base frequency ``2 pi / T``; Hill's truncated spectrum
        holds each exponent's copies near its own mode's frequency accurately, and the far ones not.  Where
        ``mu`` is a left-out mode's estimate
        (:meth:`~anisorotor.reduction.modal_space.ModalSpace.omitted_multipliers`), that estimate's exponent;
        else ``log(mu) / T`` moved by a multiple of the base frequency to the copy nearest the modal space's
        estimate of one of the basis's modes whose multiplier is nearest ``mu``.
        """
        space = self.space_at(speed)
        period = self.phase_period / speed
        k = self._level_of(basis)
        w = np.array([speed])
        if k < space.n:
            left = space.exponents(w, space.omitted(k))[0]
            j = np.argmin(np.abs(np.exp(left * period) - mu)) if left.size else None
            if j is not None and abs(np.exp(left[j] * period) - mu) <= 1e-12:
                return complex(left[j])
        base = 2.0 * np.pi / period
        lam = np.log(complex(mu)) / period
        est = space.exponents(w, space.selected(k) if k < space.n else np.arange(space.n))[0]
        near = est[np.argmin(np.abs(np.exp((est - lam) * period) - 1.0))]
        return complex(lam + 1j * base * np.round((near.imag - lam.imag) / base))

    def _hill_radius(self, basis: int, speed: float, period: float, mu, accuracy: float) -> float | None:
        """Periodic equations reduced: the distance of the reduced spectral radius from ``|mu|`` of the unreduced
        equations' multiplier nearest the reduced dominant one, found by the sparse Hill solver near its central
        exponent (:meth:`central_exponent`) and near the principal ``log(mu) / T`` (harmonics doubled from
        :data:`HILL_CHECK_TRUNCATIONS`' first until that multiplier changes by at most ``accuracy``), plus that
        last change.  The second route of the time-invariant check (:meth:`_unreduced_radius`) for periodic
        equations: it sees the lightly damped mesh mode that every nested basis gets wrong alike, and not a
        left-out mode growing faster than its estimate.  None where the equations have no exact sparse Fourier
        series.
        """
        hs = self.hill_at(speed)
        if hs is None:
            return None
        dominant = complex(mu[np.argmax(np.abs(mu))])
        # two shifts: the central copy by the modes' estimates, and the principal copy of log(mu) / T.  A
        # multiplier that no single mode explains (a parametric resonance couples two) has no estimate to go
        # by: the modes' nearest one there was a mesh mode's, 0.09 off, whose copy lies beyond the truncation
        shifts = list(dict.fromkeys([self.central_exponent(basis, speed, dominant), np.log(dominant) / period]))
        found: complex = complex(np.nan)
        change = np.inf
        for n in HILL_CHECK_TRUNCATIONS:
            h = hill(hs, speed, truncation=n, solver="sparse", shifts=shifts, k=4, check=False)
            near = np.exp(h.all_eigenvalues * period)  # every copy found near the shift: one multiplier
            m = complex(near[np.argmin(np.abs(near - dominant))])
            change = abs(m - found) if np.isfinite(found) else np.inf
            found = m
            if change <= accuracy:
                break
        return abs(float(np.abs(mu).max()) - abs(found)) + (change if np.isfinite(change) else 0.0)
