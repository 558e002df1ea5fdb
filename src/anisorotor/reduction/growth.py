"""The growth rates of large time-invariant equations on a modal basis with error control.

Every eigenvalue of a large model's state matrix at every speed of a scan is dense work: at 200
elements (1608 states) one speed takes about 3 s, and the 2001 speeds of
:func:`~anisorotor.analysis.eigen_stability.unstable_intervals` about 90 minutes.  Above
:data:`~anisorotor.equations.reduction.REDUCE_ABOVE` states the scans therefore take the equations on a
basis of the :class:`~anisorotor.reduction.modal_space.ModalSpace` (the lowest undamped modes at rest with
their partners, and the least damped of the others), chosen for the speeds asked for. Its bases grow
through :func:`~anisorotor.reduction.ladder.basis_ladder` until, at every speed, the largest real part
``max Re(lambda)`` changes from the next smaller basis by at most the classification's own tolerance,
``GROWTH_TOL max |lambda|`` (:func:`anisorotor.numerics.scanning.growing`). The modes left out must not be growing by
their one- or two-mode estimates, checked at about :data:`LEFT_OUT_SPEEDS` of the speeds. The scan then
runs unchanged on the reduced equations: the grid, the divergence speeds and the boundaries by root finding.

The change between nested bases misses a coupling that every basis misses alike (docs/floquet.md: a lightly
damped mode of the mesh whose decay comes out 10 to 100 times too small). :meth:`GrowthBasis.checked`
therefore compares the reduced dominant eigenvalue with the unreduced equations' eigenvalue nearest it
(:func:`nearest_eigenvalue`: shift-invert, one sparse factorisation a speed). That one is the full equations'
own, so where the basis overestimates a mode's growth the error lies within their distance.  A basis is taken
only where that eigenvalue classifies each of about :data:`CHECK_SPEEDS` of the speeds as the reduced
``max Re(lambda)`` does; else the next basis of the ladder is tried.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse

from anisorotor.equations import LinearSystem
from anisorotor.equations.reduction import REDUCE_ABOVE, project
from anisorotor.reduction.ladder import basis_ladder, climb, first_level
from anisorotor.reduction.modal_space import ModalSpace
from anisorotor.numerics.few_modes import quadratic_modes
from anisorotor.numerics.scanning import GROWTH_TOL, eigen_growth, growing

__all__ = ["GrowthBasis", "growth_basis", "reduces", "nearest_eigenvalue", "dominant_eigenvalue", "sparse_parts",
           "LEFT_OUT_SPEEDS", "CHECK_SPEEDS"]

#: about how many of the speeds the modes left out are checked at (their one- and two-mode estimates are
#: smooth in speed; at each of 2001 speeds they took half of a 200-element scan)
LEFT_OUT_SPEEDS = 100
#: about how many of the speeds a basis is checked at against the unreduced equations before it is taken
#: (:meth:`GrowthBasis.checked`: one sparse factorisation a speed)
CHECK_SPEEDS = 40


@dataclass
class GrowthBasis:
    """Reduced equations for an eigenvalue scan, and what they took.

    Attributes
    ----------
    equations : LinearSystem
        The equations on the basis (modal coordinates; ``expand`` maps them back).
    basis : int
        Coordinates of the basis (modes and static vectors); the full equations' count where every mode
        was needed.
    estimate : float
        The largest change of ``max Re(lambda)`` (1/s) from the next smaller basis over the speeds; 0 where
        every mode was taken.
    full : int
        Coordinates of the unreduced equations.
    growth, scale : ndarray
        ``max Re(lambda)`` (1/s) of the equations at the speeds the basis was sized on, and ``max |lambda|`` of
        the full equations there as estimated (the basis's, or the modes left out's estimates where larger), so
        that the reduced scan classifies against the unreduced one's threshold.
    source : LinearSystem
        The unreduced equations.
    """

    equations: LinearSystem
    basis: int
    estimate: float
    full: int
    growth: np.ndarray
    scale: np.ndarray
    source: LinearSystem
    _refined: dict = field(default_factory=dict, repr=False, compare=False)  # speed -> refined eigenvalue
    _parts: dict | None = field(default=None, repr=False, compare=False)  # the source's sparse_parts, made once

    def to_dict(self) -> dict:
        return {"basis": self.basis, "estimate": self.estimate, "full": self.full}

    @property
    def check_speeds(self) -> np.ndarray:
        """The speeds checked against the unreduced equations so far (:meth:`refined`), ascending."""
        return np.array(sorted(self._refined), dtype=float)

    def dominant(self, speed: float) -> complex:
        """The eigenvalue of the reduced equations with the largest real part at ``speed``."""
        return dominant_eigenvalue(self.equations, speed)

    def refined(self, speeds) -> np.ndarray:
        """At each speed the unreduced equations' eigenvalue nearest the reduced dominant one
        (:func:`nearest_eigenvalue`): one of the full equations' own, so its real part is a lower bound of their
        ``max Re(lambda)``, and its distance from the reduced one the error where the basis gets that mode wrong.
        """
        out = []
        for w in np.atleast_1d(np.asarray(speeds, dtype=float)):
            if float(w) not in self._refined:  # each speed once: the basis's own check and a scan's share them
                self._refined[float(w)] = self.nearest(w, self.dominant(w))
            out.append(self._refined[float(w)])
        return np.array(out, dtype=complex)

    def nearest(self, speed: float, sigma: complex) -> complex:
        """The unreduced equations' eigenvalue at ``speed`` nearest ``sigma`` (:func:`nearest_eigenvalue`)."""
        if self._parts is None:
            self._parts = sparse_parts(self.source)
        return nearest_eigenvalue(self.source, speed, sigma, self._parts)

    def checked(self, speeds, growth=None) -> tuple[np.ndarray, np.ndarray]:
        """``max Re(lambda)`` at each speed and its estimate, checked against the unreduced equations: the larger
        of the reduced value (``growth`` if given, at these speeds) and the real part of :meth:`refined`, and the
        larger of :attr:`estimate` and their distance.  The full equations' ``max Re(lambda)`` is at least the
        refined value; where the basis overestimates a mode's growth (the known limit: a lightly damped mode of
        the mesh whose coupling every basis misses alike) it lies between the two, so the estimate bounds the
        error there.  It does not see a mode the basis leaves out growing faster than its estimate says.
        """
        speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
        g = eigen_growth(self.equations, speeds)[0] if growth is None else np.asarray(growth, dtype=float)
        if self.equations is self.source:
            return g, np.zeros(speeds.size)
        ref = self.refined(speeds).real
        return np.maximum(g, ref), np.maximum(self.estimate, np.abs(g - ref))


def dominant_eigenvalue(eq: LinearSystem, speed: float) -> complex:
    """The eigenvalue of (small, reduced) equations ``eq`` with the largest real part at ``speed``: every one,
    dense.
    """
    lam = np.linalg.eigvals(eq.state_matrix(float(speed)))
    return complex(lam[np.argmax(lam.real)])


def sparse_parts(eq: LinearSystem) -> dict:
    """The coefficients ``M, D0, D1, K0, K1, K2`` of time-invariant ``eq`` as scipy.sparse CSR matrices, made once
    for the eigenvalues nearest a shift at many speeds (:func:`nearest_eigenvalue`: converting an 804-coordinate
    model's dense matrices at every speed took half of its time).
    """
    n = eq.n
    return {k: scipy.sparse.csr_matrix(eq.mats[k]) if k in eq.mats else scipy.sparse.csr_matrix((n, n))
            for k in ("M", "D0", "D1", "K0", "K1", "K2")}


def nearest_eigenvalue(eq: LinearSystem, speed: float, sigma: complex, parts: dict | None = None) -> complex:
    """The eigenvalue of ``eq`` at ``speed`` nearest ``sigma``: shift-invert Arnoldi on the quadratic eigenproblem
    (:func:`anisorotor.numerics.few_modes.quadratic_modes`; one sparse factorisation, nothing of the state's size
    dense).
    ``parts``: ``eq``'s :func:`sparse_parts`, where they are made once for many speeds.
    """
    p = sparse_parts(eq) if parts is None else parts
    w, sigma = float(speed), complex(sigma)
    lam, _ = quadratic_modes(p["M"], p["D0"] + w * p["D1"], p["K0"] + w * p["K1"] + (w * w) * p["K2"], 2,
                             sigma=sigma if sigma.imag else sigma.real)
    return complex(lam[0])


def reduces(eq, reduce: bool | None) -> bool:
    """Whether an eigenvalue scan of ``eq`` is reduced: ``reduce`` True / False, or None: time-invariant
    :class:`~anisorotor.equations.LinearSystem` above :data:`REDUCE_ABOVE` states, not reduced already.
    """
    if reduce is not None:
        return bool(reduce)
    return (isinstance(eq, LinearSystem) and 2 * eq.n > REDUCE_ABOVE
            and not any(name == "mode" for _, name in eq.dofs))


def growth_basis(eq: LinearSystem, speeds) -> GrowthBasis:
    """The smallest basis of the ladder whose ``max Re(lambda)`` at every one of ``speeds`` is settled (module
    notes).

    Examples
    --------
    A 30-element flatted distributed shaft on isotropic bearings (248 states, time-invariant in the rotating
    frame):

    >>> from anisorotor import Disk, FlexibleBearing, Material, Rotor, ShaftElement
    >>> from anisorotor.equations import equations
    >>> from anisorotor.model.sections import FlattedCircle
    >>> steel = Material(211e9, 7810.0, 81.2e9)
    >>> els = [ShaftElement(1.5 / 30, FlattedCircle(0.05, 0.04), 0.0, steel) for _ in range(30)]
    >>> rotor = Rotor(els, [Disk(15, 15.0, 0.25, 0.13)], [FlexibleBearing(n, 1e7, 1e7, 500.0, 500.0) for n in (0, 30)],
    ...               model={"shaft": "distributed", "shear": True, "rotary_inertia": True})
    >>> red = growth_basis(equations(rotor), np.linspace(50.0, 350.0, 31))
    >>> red.basis < red.full, red.equations.n == red.basis
    (True, True)
    """
    if not isinstance(eq, LinearSystem) or eq.is_periodic:
        raise ValueError("reduce: the eigenvalue scan's reduction needs time-invariant equations")
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    sample = np.unique(np.append(speeds[:: max(1, speeds.size // LEFT_OUT_SPEEDS)], speeds[-1:]))
    checks = np.unique(np.append(np.arange(0, speeds.size, max(1, speeds.size // CHECK_SPEEDS)), speeds.size - 1))
    space = ModalSpace(eq)
    sizes = basis_ladder(space.size, space.n)
    growth: dict[int, np.ndarray] = {}
    found: list[GrowthBasis] = []

    def rates(level: int) -> np.ndarray:
        if level not in growth:
            growth[level] = eigen_growth(project(eq, space.basis(sizes[level])), speeds)[0]
        return growth[level]

    def settle(level: int, idx: np.ndarray) -> np.ndarray:
        k = sizes[level]
        if k == space.n:  # every mode: the equations themselves
            found.append(GrowthBasis(eq, eq.n, 0.0, eq.n, *eigen_growth(eq, speeds), eq))
            return np.ones(1, bool)
        red = project(eq, space.basis(k))
        g, scale = eigen_growth(red, speeds)
        growth[level] = g
        left = space.exponents(sample, space.omitted(k))  # smooth in speed: on every few speeds
        scale = np.maximum(scale, np.abs(left).max(initial=0.0))  # the full equations' max |lambda|
        tol = GROWTH_TOL * np.maximum(scale, 1.0)
        change = np.abs(g - rates(level - 1))
        if np.all(change <= tol) and left.real.max(initial=-np.inf) <= tol.min():
            basis = GrowthBasis(red, red.n, float(change.max(initial=0.0)), eq.n, g, scale, eq)
            if _confirmed(basis, speeds, checks):
                found.append(basis)
                return np.ones(1, bool)
        return np.zeros(1, bool)

    climb(len(sizes) - 1, first_level(sizes, space.frequencies, float(speeds.max(initial=0.0))), 1, settle)
    return found[-1]


def _confirmed(red: GrowthBasis, speeds: np.ndarray, checks: np.ndarray) -> bool:
    """Whether the unreduced equations' eigenvalue nearest the reduced dominant one (:meth:`GrowthBasis.refined`)
    classifies each of ``speeds[checks]`` as the reduced ``max Re(lambda)`` does.  Where both grow the full
    equations grow (that eigenvalue is theirs); where the reduced one grows and the full one does not, the basis
    overestimates a mode's growth, and where the full one grows and the reduced one does not it misses one.
    """
    ref = red.refined(speeds[checks]).real
    return bool(np.all(growing(red.growth[checks], red.scale[checks]) == growing(ref, red.scale[checks])))
