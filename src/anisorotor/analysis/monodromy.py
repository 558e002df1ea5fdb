"""The monodromy matrix of time-periodic equations, batched over speeds (seed Sec. 2.9.2, Eqs. 2.137-2.141).

:class:`Floquet` integrates ``x' = A(t) x`` (Eq. 2.137) of one set of equations over one period
``T = phase_period / Omega`` for many speeds at once and returns the monodromy matrix ``Psi(T)`` (Eq. 2.138)
and its eigenvalues, the characteristic multipliers (Eq. 2.141), with their error estimates
(:class:`Multipliers`).  The equations are those of a rotor, or of a rotor reduced to a modal basis
(:mod:`anisorotor.analysis.reduced_floquet`): the engine does not know which.

Integration.  ``Psi(T)`` is computed in the rotation angle ``tau = Omega t``
by a fourth-order Magnus integrator with exact matrix exponentials on ``N``
equal steps of ``pi / N`` (:mod:`anisorotor.numerics.floquet_kernels`).  Its
exponentials are symplectic for an undamped rotor, so multipliers on the unit
circle stay there.  The condensed matrices depend on the phase alone
(:meth:`~anisorotor.equations.PeriodicSystem.at_phase`); on a fixed grid of ``N``
steps they are evaluated once and serve every speed, which is what makes charts
fast.  The products go through BLAS (``np.dot`` inside the compiled, speed-parallel kernel).

Steps, from the accuracy ``acc`` asked of the multipliers.  The a-priori rule of the fastest mode:
with ``c = (w_max + Omega) / (2 Omega)`` oscillations per period of the highest frequency ``w_max``
at rest, the error measured on the seed's rotors is about ``0.5 c^3 / N^4``, so
``N = (0.5 c^3 / acc)^(1/4)`` (at least 16, rounded up to a ladder shared by nearby speeds).  It
is kept where it asks for at most :data:`PRIOR_LIMIT` steps (one pass, calibrated there).  Beyond,
the system is stiff (a large model, or a reduced one with its static vectors) and the rule is far
too pessimistic: each step's exponential is exact for the constant part, however fast, and the
error is set by how the periodic part couples the modes (200 elements, 24 modes, 140 rad/s:
``rho`` to 1e-6 with 64 steps, where the rule asks for 431).  There the steps are chosen a
posteriori: 8, 16, 32, ... per speed, each change ``d`` of the multipliers between two step counts
gives an error constant ``C`` of ``C N^-4``; once two successive ``C`` agree (fourth order seen) the
error is ``C N^-4`` (Richardson: ``d / 15`` on a doubling) and the steps jump straight to the count
that meets ``acc``; before that the error is taken as ``d`` itself and the steps double
(:class:`_LadderState`).  An interaction-picture Magnus (``exp(A_mean h)`` exactly, the periodic
part integrated by the same Gauss rule) was measured and is worse: its quadrature of the rotating
couplings ``exp((lambda_j - lambda_i) s)`` between fast and slow modes fails until the steps resolve
the fast ones (same case, 64 steps: 2.8e-4 against 1.0e-6).  Accuracy checks shown with every
:class:`~anisorotor.analysis.floquet.FloquetResult`: that estimate (or, on the a-priori rule, the change with
half the steps, over 15; the steps double until ``acc`` is met) and Liouville's formula
``det Psi(T) = exp(int_0^T tr A dt)``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from scipy.optimize import linear_sum_assignment

from anisorotor.analysis.krein import hamiltonian_parts, krein_form, signatures
from anisorotor.analysis.modal import rest_frequencies
from anisorotor.equations import as_equations
from anisorotor.equations.phase import weight
from anisorotor.numerics.floquet_kernels import monodromy as _monodromy_kernel
from anisorotor.numerics.scanning import RHO_TOL

__all__ = ["Floquet", "Multipliers", "steps_per_period", "TOL", "ACCURACY", "INTERVAL_ACCURACY", "CHART_ACCURACY",
           "PRIOR_LIMIT", "CACHE_BYTES", "MAX_GRID_BYTES", "sorted_multipliers", "descending", "match_change",
           "check_speeds", "one_speed_equations"]

#: default tolerance on the spectral radius for the classification
TOL = RHO_TOL
#: the accuracy of the multipliers asked for by default (absolute), one per quantity: the multipliers at one
#: speed (:func:`~anisorotor.analysis.floquet.floquet`), the boundaries of a scan's intervals, a chart's cells
#: (their classification only)
ACCURACY = 1e-8
INTERVAL_ACCURACY = 1e-7
CHART_ACCURACY = 1e-6
_GAUSS = 0.5 + np.array([-1.0, 1.0]) * math.sqrt(3.0) / 6.0
_MIN_STEPS = 16
#: the largest phase grid (its 3 x 2 Gauss-point matrices per step) a monodromy may allocate
MAX_GRID_BYTES = 2 * 2**30
#: the largest piece of a streamed phase grid (each speed of a tabulated rotor streams all its grids, several
#: speeds at once in threads)
PIECE_BYTES = 2**26
#: phase grids a Floquet keeps for later calls (older ones are dropped beyond this)
CACHE_BYTES = 2**29
_ERR_CONST = 0.5


def steps_per_period(w_max: float, speed, accuracy: float = ACCURACY):
    """Magnus steps per period ``T = pi / Omega`` for ``speed`` (array_like), see the module notes.

    Examples
    --------
    >>> int(steps_per_period(700.0, 100.0, 1e-8))
    256
    """
    speed = np.asarray(speed, dtype=float)
    c = (w_max + speed) / (2.0 * speed)
    n = np.ceil((_ERR_CONST * c**3 / accuracy) ** 0.25)
    n = np.maximum(n, _MIN_STEPS)
    # ladder of grid sizes 16 * 2^(k/4), so that nearby speeds share one grid
    k = np.ceil(4.0 * np.log2(n / _MIN_STEPS) - 1e-9)
    return np.ceil(_MIN_STEPS * 2.0 ** (np.maximum(k, 0) / 4.0)).astype(int)


#: the a-priori rule of the fastest mode is used where it asks for at most this many steps; beyond, the
#: steps are chosen a posteriori from the accuracy (module notes)
PRIOR_LIMIT = 128
#: the first and the last step counts of the a-posteriori ladder
LADDER_START, LADDER_END = 8, 2**15
#: where the a-priori rule asks for more steps than this, the speed is refused at once (its phase grid)
PRIOR_REFUSE = 2**22
#: two error constants of successive step counts within a factor sqrt(_ASYMPTOTIC) show fourth order
_ASYMPTOTIC = 4.0


@dataclass
class Multipliers:
    """Multipliers at a batch of speeds, with how they were obtained (:meth:`Floquet.multipliers`).

    Attributes
    ----------
    values : ndarray (S, N)
        By descending modulus; ``N`` is the state size of the full equations (a reduction's left-out modes
        are there as their one-mode estimates, see :class:`~anisorotor.reduction.modal_space.ModalSpace`).
    steps : ndarray (S,)
        Magnus steps per period.
    change, estimate : ndarray (S,)
        Largest change of a multiplier between the last two step counts, and the estimated integration
        error (``change / 15`` once the changes fall as the fourth power of the steps, else ``change``);
        NaN where it was not checked.
    basis, reduction_estimate : ndarray (S,)
        Basis size (0: not reduced) and the change of the spectral radius from the next smaller basis.
    monodromy : list
        Psi(T) at each speed (of the reduced equations where reduced), and ``trace`` the integral of tr A.
    krein : ndarray (S, N) or None
        The multipliers' normalised Krein signatures where the equations are Hamiltonian
        (:mod:`anisorotor.analysis.krein`; NaN where a speed has none), else None.
    estimated : ndarray (S, N) of bool or None
        Which values are a reduction's left-out modes' one-mode estimates (the rest the reduced equations'
        multipliers); None where none is.
    """

    values: np.ndarray
    steps: np.ndarray
    change: np.ndarray
    estimate: np.ndarray
    basis: np.ndarray
    reduction_estimate: np.ndarray
    monodromy: list
    trace: np.ndarray
    krein: np.ndarray | None = None
    estimated: np.ndarray | None = None

    @property
    def spectral_radius(self) -> np.ndarray:
        return np.abs(self.values).max(axis=1) if self.values.size else np.zeros(0)

    def assign(self, sel, new: Multipliers) -> None:
        """Put the results ``new`` of the speeds ``sel`` (indices into this batch) in place."""
        for name in ("values", "steps", "change", "estimate", "basis", "reduction_estimate", "trace"):
            getattr(self, name)[sel] = getattr(new, name)
        for j, i in enumerate(sel):
            self.monodromy[i] = new.monodromy[j]
        if new.krein is not None:
            if self.krein is None:
                self.krein = np.full(self.values.shape, np.nan)
            self.krein[sel] = new.krein
        if new.estimated is not None or self.estimated is not None:
            if self.estimated is None:
                self.estimated = np.zeros(self.values.shape, bool)
            self.estimated[sel] = False if new.estimated is None else new.estimated

    @classmethod
    def empty(cls, speeds: int, n_state: int) -> Multipliers:
        """A batch of ``speeds`` speeds to be filled (:meth:`assign`): no steps, estimates NaN."""
        return cls(np.zeros((speeds, n_state), complex), np.zeros(speeds, int), np.full(speeds, np.nan),
                   np.full(speeds, np.nan), np.zeros(speeds, int), np.zeros(speeds), [None] * speeds,
                   np.zeros(speeds))



def descending(mu) -> np.ndarray:
    """The order (..., N) that sorts ``mu`` (..., N) by descending modulus along the last axis (a stable sort)."""
    return np.argsort(-np.abs(mu), axis=-1, kind="stable")


def sorted_multipliers(mu):
    """``mu`` (..., N) by descending modulus along the last axis (:func:`descending`)."""
    return np.take_along_axis(mu, descending(mu), axis=-1)


def one_speed_equations(model, frame: str | None = None):
    """The equations of ``model`` for an analysis that holds one set of them for every speed: refused, naming
    the model, where parts are tabulated over speed (take them at one speed, ``at_speed``, or let
    :func:`~anisorotor.analysis.floquet.prepare` make one analysis per speed).
    """
    eq = as_equations(model, frame)
    if eq.speed_dependent:
        raise ValueError("model: its equations differ from speed to speed (parts tabulated over speed); a "
                         "Floquet analysis holds the equations at one speed (equations.at_speed(speed)), or use "
                         "anisorotor.analysis.floquet.prepare")
    return eq


def check_speeds(speeds):
    """``speeds`` as a 1-d float array, refused unless every one is finite and > 0."""
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    if speeds.size and not (np.all(np.isfinite(speeds)) and np.all(speeds > 0)):
        raise ValueError(f"speed: Floquet analysis needs speeds > 0 (the period is pi/speed or 2 pi/speed), got "
                         f"{speeds[~(np.isfinite(speeds) & (speeds > 0))][0]}")
    return speeds


class Floquet:
    """One set of equations prepared for monodromy matrices at many speeds: its phase grids cached.

    The equations as they are, every state integrated; on a modal basis sized to the accuracy, the reduced
    equations of each basis are a :class:`Floquet` each (:class:`~anisorotor.analysis.reduced_floquet.ReducedFloquet`).

    Parameters
    ----------
    model : Rotor, PeriodicSystem or LinearSystem
        A LinearSystem must be condensed already (time-invariant or with phase parts).  Its equations must be
        the same at every speed (no part tabulated over speed: take them at one speed, ``at_speed``).
    frame : {"rotating", "fixed"}, optional
        For a Rotor; default: :func:`~anisorotor.equations.default_frame`.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> fq = Floquet(load_case("flexible3-mu03"))
    >>> res = fq.multipliers([100.0, 150.0])  # unstable at 100 rad/s, on the unit circle at 150 (undamped)
    >>> res.values.shape, res.spectral_radius.round(5).tolist(), res.steps.tolist()
    ((2, 8), [1.14566, 1.0], [256, 256])
    """

    def __init__(self, model, frame: str | None = None):
        self.equations = one_speed_equations(model, frame)
        self.frame = self.equations.frame
        #: the period in phi: pi, or 2 pi with a breathing crack (the period in time is this / Omega)
        self.phase_period = float(self.equations.phase_period)
        self._grids: dict[int, tuple] = {}
        self._traces: dict[int, np.ndarray] = {}
        pm0 = self.phase_matrices(np.array([0.0]))
        self.n_state = pm0.n_state
        self.dofs = pm0.dofs
        a0 = pm0.state_matrix(0.0)[0]
        self.w_max = float(np.max(np.abs(np.linalg.eigvals(a0)))) if a0.size else 0.0
        a_ref = pm0.state_matrix(max(self.w_max, 1.0) * 0.1)[0]
        _, (scale, _) = scipy.linalg.matrix_balance(a_ref, permute=False, separate=True)
        self._scale = scale  # x = S x~: the kernel works on S^-1 A S (same multipliers)
        self._parts = self._scaled_parts()

    def at_speed(self, speed: float) -> "Floquet":
        """The Floquet analysis valid at ``speed``: this one, whose equations hold at every speed (the equations'
        protocol, :class:`~anisorotor.equations.Equations`).
        """
        return self

    @property
    def cached_bytes(self) -> int:
        """Bytes of the phase grids kept (:meth:`grid`)."""
        return sum(a.nbytes for g, _, tr in self._grids.values() for a in (*g, tr))

    @property
    def held_bytes(self) -> int:
        """Bytes it holds: its phase grids and its equations."""
        return self.cached_bytes + int(getattr(self.equations, "nbytes", 0))

    def release(self) -> None:
        """Drop the phase grids kept (the traces stay): no later call will use them."""
        self._grids.clear()

    def phase_matrices(self, phases):
        return self.equations.at_phase(np.atleast_1d(np.asarray(phases, dtype=float)))

    def _scaled_parts(self):
        """``(suffixes, (A0, A1, A2) stacks (parts, N, N))`` of S^-1 A S where the state coefficients are affine
        in the phase parts (:meth:`~anisorotor.equations.LinearSystem.state_parts`), else None: a grid is then
        a sum of weighted parts, not the equations evaluated at each of its phases.
        """
        parts = getattr(self.equations, "state_parts", lambda: None)()
        if parts is None:
            return None
        ratio = self._scale[None, :] / self._scale[:, None]
        suffixes = list(parts)
        return suffixes, tuple(np.stack([parts[s][i] * ratio for s in suffixes]) for i in range(3))

    def _coefficients(self, n: int, k0: int, k1: int):
        """(g0, g1, g2) of steps ``k0 .. k1`` of ``n`` (scaled), and their traces (3,)."""
        h = self.phase_period / n
        tau = ((np.arange(k0, k1)[:, None] + _GAUSS[None, :]) * h).ravel()
        shape = (k1 - k0, 2, self.n_state, self.n_state)
        if self._parts is not None:
            suffixes, stacks = self._parts
            w = np.stack([weight("K0" + s, tau) for s in suffixes], axis=1)  # (P, parts)
            a0, a1, a2 = (np.tensordot(w, x, axes=1) for x in stacks)
        else:
            a0, a1, a2 = self.phase_matrices(tau).state_coefficients()
            ratio = self._scale[None, :] / self._scale[:, None]  # S^-1 A S
            for x in (a0, a1, a2):
                np.multiply(x, ratio, out=x)
        g = tuple(x.reshape(shape) for x in (a0, a1, a2))
        return g, np.array([np.trace(x, axis1=-2, axis2=-1).sum() for x in (a0, a1, a2)])

    def grid(self, n: int):
        """(g0, g1, g2, h): state coefficients at the two Gauss points of each of ``n`` steps."""
        if n not in self._grids:
            g, tr = self._coefficients(n, 0, n)
            while self._grids and sum(x[0][0].nbytes for x in self._grids.values()) * 3 > CACHE_BYTES:
                self._grids.pop(next(iter(self._grids)))  # the oldest grid goes
            self._grids[n] = (g, self.phase_period / n, tr)
            self._traces[n] = tr
        return self._grids[n]

    def steps(self, speeds, accuracy=ACCURACY):
        """The a-priori step rule of the fastest mode at rest: :func:`steps_per_period` per ``pi`` of phase."""
        n = steps_per_period(self.w_max, speeds, accuracy)
        return n if self.phase_period == np.pi else np.ceil(n * self.phase_period / np.pi).astype(int)

    def _psi(self, n: int, speeds, backend: str = "auto", stream: bool = False):
        """Psi(T) (S, N, N) on ``n`` steps, the grid cached, or with ``stream`` made and used in pieces."""
        s = self._scale
        if not stream:
            (g0, g1, g2), h, _ = self.grid(n)
            psi = _monodromy_kernel(g0, g1, g2, speeds, h, backend)
        else:
            chunk = -(-n // self._pieces(n))
            psi = None
            for k0 in range(0, n, chunk):
                (g0, g1, g2), _ = self._coefficients(n, k0, min(n, k0 + chunk))
                psi = _monodromy_kernel(g0, g1, g2, speeds, self.phase_period / n, backend, psi)
        return s[:, None] * psi / s[None, :]

    def _pieces(self, n: int) -> int:
        """Pieces a streamed grid of ``n`` steps comes in: each at most :data:`PIECE_BYTES` (or one step)."""
        per_step = 3 * 2 * self.n_state**2 * 8
        return -(-n // max(1, min(n, PIECE_BYTES // per_step)))

    def _guard(self, nsteps, steps, speeds, stream):
        grid_bytes = 3 * 2 * self.n_state**2 * 8 * int(np.max(nsteps, initial=0))
        if grid_bytes > MAX_GRID_BYTES and not stream:
            which = "steps" if steps is not None else "speed"
            raise ValueError(f"{which}: {int(np.max(nsteps))} steps per period would need "
                             f"{grid_bytes / 2**30:.1f} GiB for the phase grid (the period holds "
                             f"{float(self.w_max * self.phase_period / (2 * np.pi * np.min(speeds))):.3g} periods "
                             "of the fastest mode); "
                             "use a higher speed or fewer steps")

    def monodromy(self, speeds, steps=None, accuracy: float = ACCURACY, backend: str = "auto",
                  stream: bool = False):
        """Psi(T) (S, N, N) at each speed (rad/s, > 0), and the steps used (S,).

        ``steps`` None: chosen for ``accuracy`` (module notes).  ``stream``: phase grids larger than
        :data:`MAX_GRID_BYTES` are made and used in pieces instead of refused.
        """
        if steps is not None and int(steps) < 1:
            raise ValueError(f"steps: need at least 1 step per period, got {steps}")
        res = self._integrate(check_speeds(speeds), steps, accuracy, False, backend, stream)
        return (np.array(res.monodromy) if res.monodromy else np.zeros((0, self.n_state, self.n_state))), res.steps

    def multipliers(self, speeds, steps=None, accuracy: float = ACCURACY, check: bool = False,
                    backend: str = "auto", stream: bool = False, start=None) -> Multipliers:
        """The multipliers at each speed, by descending modulus, with their error estimates (:class:`Multipliers`).

        ``check``: also estimate the integration error where the a-priori step rule is used (by halving
        the steps; they double until ``accuracy`` is met).  ``start`` (per speed): where the a-posteriori steps
        begin (the steps a nested basis needed).
        """
        speeds = check_speeds(speeds)
        if steps is not None and int(steps) < 1:
            raise ValueError(f"steps: need at least 1 step per period, got {steps}")
        return self._integrate(speeds, steps, accuracy, check, backend, stream, start)

    def _integrate(self, speeds, steps, accuracy, check, backend, stream, start=None) -> Multipliers:
        ns = speeds.size
        out = Multipliers.empty(ns, self.n_state)
        if not ns:
            out.monodromy = []
            return out
        if steps is not None:
            nsteps = np.full(ns, int(steps))
            fixed = np.ones(ns, bool)
        else:
            nsteps = self.steps(speeds, accuracy)
            fixed = nsteps <= PRIOR_LIMIT
            hopeless = nsteps > PRIOR_REFUSE  # a period of millions of the fastest mode's: refused at once
            self._guard(nsteps[hopeless], None, speeds[hopeless], False)
        for n in np.unique(nsteps[fixed]):
            sel = np.flatnonzero(fixed & (nsteps == n))
            self._guard([n], steps, speeds[sel], stream)
            self._store(out, sel, self._psi(int(n), speeds[sel], backend, stream), int(n))
            if check and n >= 2:
                self._halving(out, sel, speeds, accuracy, steps is None, backend, stream)
        if not fixed.all():
            todo = np.flatnonzero(~fixed)
            self._ladder(out, todo, speeds, accuracy, backend, stream,
                         None if start is None else np.asarray(start)[todo])
        out.trace = self.trace_integral(speeds, out.steps)
        out.krein = self._signatures(speeds, out)
        return out

    @functools.cached_property
    def _hamiltonian(self):
        """The parts of the Krein form where the equations are Hamiltonian
        (:func:`~anisorotor.analysis.krein.hamiltonian_parts`), else None.
        """
        return hamiltonian_parts(self.phase_matrices(np.arange(16) * (self.phase_period / 16)))

    def _signatures(self, speeds, out):
        """The Krein signatures of ``out``'s multipliers (:class:`Multipliers`), None for a non-Hamiltonian rotor."""
        parts = self._hamiltonian
        if parts is None or not speeds.size:
            return None
        return signatures(np.stack(out.monodromy), out.values, krein_form(parts, speeds), parts[0])

    def _store(self, out, sel, psi, n):
        mu = sorted_multipliers(np.linalg.eigvals(psi))
        for j, i in enumerate(sel):
            out.values[i], out.monodromy[i], out.steps[i] = mu[j], psi[j], n
        return mu

    def _halving(self, out, sel, speeds, accuracy, refine, backend, stream):
        """The change with half the steps (estimate: change / 15); with ``refine`` the steps double until met."""
        n = int(out.steps[sel[0]])
        coarse = sorted_multipliers(np.linalg.eigvals(self._psi(max(1, n // 2), speeds[sel], backend, stream)))
        for j, i in enumerate(sel):
            out.change[i] = match_change(out.values[i], coarse[j])
            out.estimate[i] = out.change[i] / 15.0
        while refine:  # the rule of the fastest mode can fall short (a periodic mass matrix): double until met
            bad = sel[out.estimate[sel] > accuracy]
            if not bad.size or 2 * n > LADDER_END:
                break
            n *= 2
            prev = out.values[bad].copy()
            try:
                self._guard([n], None, speeds[bad], stream)
            except ValueError:  # the phase grid would not fit in memory: keep what there is, estimate reported
                break
            self._store(out, bad, self._psi(n, speeds[bad], backend, stream), n)
            for i, p in zip(bad, prev):
                out.change[i] = match_change(out.values[i], p)
                out.estimate[i] = out.change[i] / 15.0

    def _ladder(self, out, sel, speeds, accuracy, backend, stream, start=None):
        """Steps chosen a posteriori (module notes) for the speeds ``sel``; ``start`` (per speed): the steps a
        nested basis needed, tried with half of them first (its fourth order taken as shown).
        """
        st = _LadderState(sel.size, start)
        while st.active.size:
            for m in np.unique(st.n[st.active]):
                grp = st.active[st.n[st.active] == m]
                self._guard([m], None, speeds[sel[grp]], stream)
                psi = self._psi(int(m), speeds[sel[grp]], backend, stream)
                finite = np.isfinite(psi).all(axis=(1, 2))  # too few steps for a stiff system can overflow
                mu = np.full(psi.shape[:2], np.nan, complex)
                if finite.any():
                    mu[finite] = sorted_multipliers(np.linalg.eigvals(psi[finite]))
                for j, g in enumerate(grp):
                    if not finite[j]:
                        st.restart(g, int(m))
                    elif st.step(g, int(m), mu[j], accuracy):
                        i = sel[g]
                        out.values[i], out.monodromy[i], out.steps[i] = mu[j], psi[j], int(m)
                        out.change[i], out.estimate[i] = st.d[g], st.est[g]
            st.active = st.active[~st.done[st.active]]

    def trace_integral(self, speeds, nsteps):
        """int_0^T tr A dt at each speed (Gauss quadrature on the step grid)."""
        speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
        out = np.empty(speeds.size)
        for n in np.unique(nsteps):
            sel = nsteps == n
            h = self.phase_period / n
            if int(n) not in self._traces:
                self._traces[int(n)] = _trace_sums(self, int(n))
            t0, t1, t2 = self._traces[int(n)]
            w = speeds[sel]
            # dt = dtau / Omega; tr A = t0 + Omega t1 + Omega^2 t2
            out[sel] = 0.5 * h * (t0 / w + t1 + w * t2)
        return out

    first_speed = 0.0  # the equations hold from rest
    basis_size = 0  # not reduced: the equations as they are

    def rest_frequencies(self, hi: float | None = None) -> np.ndarray:
        """Natural frequencies at rest (:func:`~anisorotor.analysis.modal.rest_frequencies`); ``hi``, the top of a
        scan, is not needed: every one is found.
        """
        return rest_frequencies(self.equations)

    def mean_exponents(self, speed: float, size: int | None = None) -> np.ndarray | None:
        """The eigenvalues (N,) at ``speed`` of the phase-mean equations (``A`` averaged over 16 phases of a
        period): estimates of the Floquet exponents where the periodic part is small, which tell the copy of
        ``log(mu) / T`` a multiplier's exponent is in (:func:`~anisorotor.analysis.tongues.exponents_along`).
        ``size``: the count of multipliers they are for (None: the equations' states; another count: None).
        """
        if size is not None and size != self.n_state:
            return None
        phases = np.arange(16) * (self.phase_period / 16)
        a = self.phase_matrices(phases).state_matrix(float(speed))
        return np.linalg.eigvals(a.reshape(-1, self.n_state, self.n_state).mean(axis=0))

    def rest_growth(self) -> float:
        """Largest real part of the eigenvalues at rest (phase 0)."""
        a = self.phase_matrices(np.array([0.0])).state_matrix(0.0)[0]
        return float(np.max(np.linalg.eigvals(a).real))


class _LadderState:
    """Per speed: the step counts tried, the last change and the error constant ``C`` of ``e(n) = C n^-4``.

    A change ``d`` between ``n0`` and ``n`` steps gives ``C = d / (n0^-4 - n^-4)``.  Two successive values
    of ``C`` within a factor :data:`_ASYMPTOTIC` ** 0.5 of each other show fourth order; then the error at
    ``n`` is estimated as ``C n^-4`` (Richardson; ``d / 15`` on a doubling) and, if it is too large, the
    steps jump to the count that meets the accuracy; before, the estimate is ``d`` itself and the steps
    double.
    """

    def __init__(self, size, start):
        self.n = np.full(size, LADDER_START, dtype=int)
        self.credit = np.zeros(size, bool)
        if start is not None:
            self.n = np.maximum(LADDER_START, np.asarray(start, dtype=int) // 2)
            self.credit[:] = True
        self.prev: list = [None] * size
        self.prev_n = np.zeros(size, int)
        self.c = np.full(size, np.nan)
        self.d = np.full(size, np.nan)
        self.est = np.full(size, np.nan)
        self.done = np.zeros(size, bool)
        self.active = np.arange(size)

    def restart(self, g, m):
        """No result on ``m`` steps (overflow): start again from twice as many."""
        if 2 * m > LADDER_END:
            raise ValueError(f"speed: the monodromy overflows over one period even on {m} steps; use a higher "
                             "speed")
        self.prev[g], self.n[g], self.c[g], self.credit[g] = None, 2 * m, np.nan, False

    def step(self, g, m, mu, accuracy) -> bool:
        """Take the multipliers ``mu`` on ``m`` steps for speed ``g``; True when it is done."""
        if self.prev[g] is None:
            self.prev[g], self.prev_n[g], self.n[g] = mu, m, 2 * m
            return False
        n0 = self.prev_n[g]
        d = match_change(mu, self.prev[g])
        c = d / (float(n0) ** -4 - float(m) ** -4)
        ok = self.credit[g] or (np.isfinite(self.c[g]) and abs(math.log(max(c, 1e-300) / max(self.c[g], 1e-300)))
                                <= 0.5 * math.log(_ASYMPTOTIC))
        est = c * float(m) ** -4 if ok else d
        self.c[g], self.d[g], self.est[g] = c, d, est
        self.credit[g] = False
        if est <= accuracy or 2 * m > LADDER_END:
            self.done[g] = True
            return True
        self.prev[g], self.prev_n[g] = mu, m
        jump = m * (est / accuracy) ** 0.25 * 1.1 if ok else 2 * m
        self.n[g] = min(LADDER_END, _round_steps(max(jump, 1.2 * m)))
        return False


def _round_steps(n: float) -> int:
    """The smallest count of the ladder 8 * 2^(k/2), rounded (shared by nearby speeds), not below ``n``."""
    k = max(0, math.ceil(2.0 * math.log2(max(n, 1.0) / LADDER_START) - 1e-9))
    return int(round(LADDER_START * 2.0 ** (k / 2.0)))


def _trace_sums(fq, n: int):
    """The traces of ``n`` steps' state coefficients, summed: made in the pieces a streamed grid comes in (each at
    most :data:`PIECE_BYTES`), so that a large model's trace holds no more than its streamed monodromy.
    """
    tot = np.zeros(3)
    chunk = -(-n // fq._pieces(n))
    for k0 in range(0, n, chunk):
        tot += fq._coefficients(n, k0, min(n, k0 + chunk))[1]
    return tot



def match_change(a, b):
    """Largest distance between two sets of multipliers, matched optimally."""
    c = np.abs(a[:, None] - b[None, :])
    i, j = linear_sum_assignment(c)
    return float(c[i, j].max()) if c.size else 0.0


