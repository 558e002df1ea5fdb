"""Floquet stability of the time-periodic rotor (seed Sec. 2.9.2, Eqs. 2.133-2.141).

With anisotropic flexible bearings (rotating frame) or an anisotropic shaft
(fixed frame) the state matrix ``A(t)`` of ``x' = A x`` (Eq. 2.137) is periodic
with ``T = pi / Omega`` (``2 pi / Omega`` with a breathing crack: ``phase_period / Omega``).
The monodromy matrix ``Psi(T)`` (Eq. 2.138) maps the
state over one period; its eigenvalues are the characteristic multipliers
``mu_n`` (Eq. 2.141) and ``lambda_n = ln(mu_n) / T`` the Floquet exponents
(imaginary parts defined modulo ``2 pi / T = 2 Omega``).  Classification with
tolerance ``tol`` on the spectral radius ``rho = max |mu_n|``:

* stable: ``rho < 1 - tol``;
* metastable: ``|rho - 1| <= tol`` (an undamped rotor off its unstable areas);
* unstable: ``rho > 1 + tol``.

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
:class:`FloquetResult`: that estimate (or, on the a-priori rule, the change with half the steps, over
15; the steps double until ``acc`` is met) and Liouville's formula ``det Psi(T) = exp(int_0^T tr A dt)``.

Reduction (large models, by default above :data:`REDUCE_ABOVE` states in :func:`prepare`,
:func:`floquet` and the scans; ``reduce=False`` or ``--no-reduce`` turns it off).  The equations are
projected on a basis of a :class:`~anisorotor.reduction.modal_space.ModalSpace`: the lowest undamped
modes of the phase-mean equations at rest, the least damped of the others, static correction
vectors at the coordinates the phase variation touches (the bearings), no state matrix of the full
model.  The modes left out are estimated alone, or with the mode the speed terms couple them to
(their multipliers ``exp(lambda T)`` join the reduced ones, so the count is the full state size): an
undamped high mode, which the bearings hardly move, decides the spectral radius of the full model
wherever nothing is unstable (``rho = 1 - 4e-9`` on a 50-element rotor at 60 rad/s, where
the lowest modes give ``0.99953``).  The basis grows by about 1.5 at each speed (8, 12, 18, 28, ...
modes) until the spectral radius changes by at most ``acc`` from the next smaller basis on the same
steps; that change is the reported estimate (:class:`Multipliers`, ``FloquetResult.reduction_estimate``)
and the larger basis's result is returned.  The last size is every mode (exact, estimate 0).  At one
speed (:func:`floquet`) the estimate is checked against the unreduced equations by a second route: the
distance of the reduced spectral radius from the unreduced equations' eigenvalue (time-invariant,
shift-invert) or multiplier (periodic, sparse Hill near the central exponent, :func:`central_exponent`)
nearest the reduced dominant one.  That catches a lightly damped mesh mode that every nested basis gets
wrong alike, which the change between bases misses; it cannot catch a left-out mode growing faster than
its estimate.  A scan checks its boundaries and :data:`CHECKED_SPEEDS` speeds so, and reports the largest
distance beside the nested estimate (docs/floquet.md).
Time-invariant systems are handled too (``Psi = exp(A T)``), which is how the
consistency with the eigenvalue analysis is tested: ``mu = exp(lambda T)`` in
the frame where the rotor is time-invariant, ``mu = -exp(lambda T)`` in the
other (``q_f = T(phi) q_r`` and ``T(pi) = -I``: the exponents shift by
``i Omega``, Eq. 2.145).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from anisorotor.numerics.floquet_kernels import monodromy as _monodromy_kernel
from anisorotor.equations import as_equations
from anisorotor.equations.reduction import REDUCE_ABOVE, project
from anisorotor.reduction.ladder import REDUCED_FREQUENCY, basis_ladder, climb, first_level
from anisorotor.reduction.modal_space import ModalSpace
from anisorotor.reduction.growth import dominant_eigenvalue, nearest_eigenvalue
from anisorotor.analysis.modal import rest_frequencies, natural_frequencies
from anisorotor.numerics.scanning import RHO_TOL, boundary, growing, intervals_from_mask, outside_unit_circle
from anisorotor.analysis.stability_results import ChartResult, ReductionReport, ScanReport, StabilityResult, padded
from anisorotor.analysis.tongues import RESOLUTION, refine_scan
from anisorotor.analysis.hill import HillSystem, SparseHarmonics, hill
from anisorotor.equations import equations, time_invariant_frame
from anisorotor.model.speed_table import SpeedTableError
from anisorotor.plotting.floquet import plot_floquet_chart, plot_multipliers
from anisorotor.reduction.growth import sparse_parts

__all__ = ["TabulatedFloquet", "prepare", "floquet", "FloquetResult", "floquet_unstable_intervals", "floquet_chart",
           "FloquetChartResult", "steps_per_period", "Floquet", "TOL", "ACCURACY", "INTERVAL_ACCURACY",
           "CHART_ACCURACY", "needs_floquet", "rho_indicator", "multipliers_of",
           "Multipliers", "REDUCE_ABOVE", "PRIOR_LIMIT"]

#: default tolerance on the spectral radius for the classification
TOL = RHO_TOL
#: default accuracy requested of the multipliers (absolute)
#: the accuracy of the multipliers asked for by default, one per quantity: the multipliers at one speed
#: (:func:`floquet`), the boundaries of a scan's intervals, a chart's cells (their classification only)
ACCURACY = 1e-8
INTERVAL_ACCURACY = 1e-7
CHART_ACCURACY = 1e-6
_GAUSS = 0.5 + np.array([-1.0, 1.0]) * math.sqrt(3.0) / 6.0
_MIN_STEPS = 16
#: the largest phase grid (its 3 x 2 Gauss-point matrices per step) a monodromy may allocate
MAX_GRID_BYTES = 2 * 2**30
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
    """

    values: np.ndarray
    steps: np.ndarray
    change: np.ndarray
    estimate: np.ndarray
    basis: np.ndarray
    reduction_estimate: np.ndarray
    monodromy: list
    trace: np.ndarray

    @property
    def spectral_radius(self) -> np.ndarray:
        return np.abs(self.values).max(axis=1) if self.values.size else np.zeros(0)


def _sorted(mu):
    order = np.argsort(-np.abs(mu), axis=-1, kind="stable")
    return np.take_along_axis(mu, order, axis=-1)


def _check_speeds(speeds):
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    if speeds.size and not (np.all(np.isfinite(speeds)) and np.all(speeds > 0)):
        raise ValueError(f"speed: Floquet analysis needs speeds > 0 (the period is pi/speed or 2 pi/speed), got "
                         f"{speeds[~(np.isfinite(speeds) & (speeds > 0))][0]}")
    return speeds


class Floquet:
    """A rotor (or system) prepared for monodromy matrices: phase grids cached.

    Parameters
    ----------
    model : Rotor, PeriodicSystem or LinearSystem
        A LinearSystem must be condensed already (time-invariant or with phase parts).
    frame : {"rotating", "fixed"}, optional
        For a Rotor; default: :func:`~anisorotor.equations.default_frame`.
    reduce : bool, optional
        Modal reduction with error control (module notes): True, False, or None for
        "above :data:`REDUCE_ABOVE` states" (what :func:`prepare` and :func:`floquet` use).
        The class itself defaults to False: the equations as they are.
    """

    def __init__(self, model, frame: str | None = None, reduce: bool | None = False):
        self.equations = as_equations(model, frame)
        self.frame = self.equations.frame
        #: the period in phi: pi, or 2 pi with a breathing crack (the period in time is this / Omega)
        self.phase_period = float(self.equations.phase_period)
        self._grids: dict[int, tuple] = {}
        self._traces: dict[int, np.ndarray] = {}
        pm0 = self.phase_matrices(np.array([0.0]))
        self.n_state = pm0.n_state
        self.dofs = pm0.dofs
        self.reduction = None
        if reduce or (reduce is None and self.n_state > REDUCE_ABOVE and not pm0.first_order.size):
            self.reduction = _Reduction(self.equations)
            self.w_max = float(self.reduction.space.frequencies.max(initial=0.0))
            return
        a0 = pm0.state_matrix(0.0)[0]
        self.w_max = float(np.max(np.abs(np.linalg.eigvals(a0)))) if a0.size else 0.0
        a_ref = pm0.state_matrix(max(self.w_max, 1.0) * 0.1)[0]
        _, (scale, _) = scipy.linalg.matrix_balance(a_ref, permute=False, separate=True)
        self._scale = scale  # x = S x~: the kernel works on S^-1 A S (same multipliers)

    def at_speed(self, speed: float) -> "Floquet":
        """The Floquet analysis valid at ``speed``: this one, whose equations hold at every speed (the equations'
        protocol, :class:`~anisorotor.equations.Equations`).
        """
        return self

    @property
    def cached_bytes(self) -> int:
        """Bytes of the phase grids kept (:meth:`grid`), a reduction's bases' included."""
        own = sum(a.nbytes for g, _, tr in self._grids.values() for a in (*g, tr))
        if self.reduction is not None:
            own += sum(e.cached_bytes for e in self.reduction._engines.values())
        return own

    def phase_matrices(self, phases):
        return self.equations.at_phase(np.atleast_1d(np.asarray(phases, dtype=float)))

    def _coefficients(self, n: int, k0: int, k1: int):
        """(g0, g1, g2) of steps ``k0 .. k1`` of ``n`` (scaled), and their traces (3,)."""
        h = self.phase_period / n
        tau = (np.arange(k0, k1)[:, None] + _GAUSS[None, :]) * h
        a0, a1, a2 = self.phase_matrices(tau.ravel()).state_coefficients()
        ratio = self._scale[None, :] / self._scale[:, None]  # S^-1 A S
        shape = (k1 - k0, 2, self.n_state, self.n_state)
        g = tuple(np.multiply(x, ratio, out=x).reshape(shape) for x in (a0, a1, a2))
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
        """Pieces a streamed grid of ``n`` steps comes in: each at most :data:`MAX_GRID_BYTES` / 8."""
        per_step = 3 * 2 * self.n_state**2 * 8
        return -(-n // max(1, min(n, MAX_GRID_BYTES // 8 // per_step)))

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
        :data:`MAX_GRID_BYTES` are made and used in pieces instead of refused.  Reduced (``reduce``): the
        monodromy of the reduced equations, on the basis sized for these speeds; :meth:`multipliers` adds
        the modes left out.
        """
        if steps is not None and int(steps) < 1:
            raise ValueError(f"steps: need at least 1 step per period, got {steps}")
        if self.reduction is not None:
            res = self.multipliers(speeds, steps, accuracy, backend=backend)
            return res.monodromy, res.steps
        res = self._integrate(_check_speeds(speeds), steps, accuracy, False, backend, stream)
        return (np.array(res.monodromy) if res.monodromy else np.zeros((0, self.n_state, self.n_state))), res.steps

    def multipliers(self, speeds, steps=None, accuracy: float = ACCURACY, check: bool = False,
                    backend: str = "auto", stream: bool = False, start=None) -> Multipliers:
        """The multipliers at each speed, by descending modulus, with their error estimates (:class:`Multipliers`).

        ``check``: also estimate the integration error where the a-priori step rule is used (by halving
        the steps; they double until ``accuracy`` is met).  Reduced: the basis grows at each speed until the
        spectral radius changes by at most ``accuracy`` from the next smaller basis (module notes).
        ``start`` (per speed): where the a-posteriori steps begin (the steps a nested basis needed).
        """
        speeds = _check_speeds(speeds)
        if steps is not None and int(steps) < 1:
            raise ValueError(f"steps: need at least 1 step per period, got {steps}")
        if self.reduction is not None:
            return self.reduction.multipliers(speeds, steps, accuracy, check, backend)
        return self._integrate(speeds, steps, accuracy, check, backend, stream, start)

    def _integrate(self, speeds, steps, accuracy, check, backend, stream, start=None) -> Multipliers:
        ns = speeds.size
        out = Multipliers(np.zeros((ns, self.n_state), complex), np.zeros(ns, int), np.full(ns, np.nan),
                          np.full(ns, np.nan), np.zeros(ns, int), np.zeros(ns), [None] * ns, np.zeros(ns))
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
        return out

    def _store(self, out, sel, psi, n):
        mu = _sorted(np.linalg.eigvals(psi))
        for j, i in enumerate(sel):
            out.values[i], out.monodromy[i], out.steps[i] = mu[j], psi[j], n
        return mu

    def _halving(self, out, sel, speeds, accuracy, refine, backend, stream):
        """The change with half the steps (estimate: change / 15); with ``refine`` the steps double until met."""
        n = int(out.steps[sel[0]])
        coarse = _sorted(np.linalg.eigvals(self._psi(max(1, n // 2), speeds[sel], backend, stream)))
        for j, i in enumerate(sel):
            out.change[i] = _match_change(out.values[i], coarse[j])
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
                out.change[i] = _match_change(out.values[i], p)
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
                    mu[finite] = _sorted(np.linalg.eigvals(psi[finite]))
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

    def rest_growth(self) -> float:
        """Largest real part of the eigenvalues at rest (phase 0)."""
        if self.reduction is not None:
            return self.reduction.rest_growth()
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
        d = _match_change(mu, self.prev[g])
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


def _trace_sums(fq, n: int, chunk: int = 64):
    tot = np.zeros(3)
    for k0 in range(0, n, chunk):
        tot += fq._coefficients(n, k0, min(n, k0 + chunk))[1]
    return tot


class _Reduction:
    """The reduction of a :class:`Floquet`: a :class:`~anisorotor.reduction.modal_space.ModalSpace` and a ladder
    of bases on it, each with its own (unreduced) Floquet of the projected equations.
    """

    def __init__(self, eq):
        self.space = ModalSpace(eq)
        n = self.space.n
        self.sizes = basis_ladder(self.space.size, n)  # the last: every mode, nothing left out (exact)
        self.level = 0
        self._engines: dict[int, Floquet] = {}
        self.n_state = 2 * n

    @functools.cached_property
    def hill_system(self):
        """The unreduced equations prepared for the sparse Hill check of a reduced multiplier
        (:func:`_hill_radius`); None where they have no exact sparse Fourier series (phase-wise condensed
        equations: sampling them would be dense, so they go unchecked).
        """
        try:
            SparseHarmonics(self.space.equations)
        except ValueError:
            return None
        return HillSystem(self.space.equations)

    @functools.cached_property
    def sparse_parts(self) -> dict:
        """The unreduced equations' coefficients as scipy.sparse, made once for the shift-invert check of a
        time-invariant reduction (:func:`_unreduced_radius`) at every speed it is asked at.
        """
        return sparse_parts(self.space.equations)

    def engine(self, k: int) -> Floquet:
        if k not in self._engines:
            basis = self.space.basis(k) if k < self.space.n else self.space.modes
            self._engines[k] = Floquet(project(self.space.equations, basis), reduce=False)
        return self._engines[k]

    def at(self, level, speeds, steps, accuracy, check, backend, start=None):
        k = self.sizes[level]
        res = self.engine(k).multipliers(speeds, steps, accuracy, check, backend, start=start)
        if k < self.space.n:
            res.values = _sorted(np.concatenate([res.values, self.space.omitted_multipliers(k, speeds)], axis=1))
        res.basis[:] = self.engine(k).n_state // 2
        return res

    def radius(self, level, speeds, nsteps, backend):
        """Spectral radius at ``level`` on given steps per speed (no step control: for the estimate)."""
        out = np.empty(speeds.size)
        for n in np.unique(nsteps):
            sel = np.flatnonzero(nsteps == n)
            out[sel] = self.at(level, speeds[sel], int(n), ACCURACY, False, backend).spectral_radius
        return out

    def start(self, speeds) -> int:
        """The first level: :func:`~anisorotor.reduction.ladder.first_level`, or the highest used before."""
        return max(self.level, first_level(self.sizes, self.space.frequencies, float(np.max(speeds))))

    def multipliers(self, speeds, steps, accuracy, check, backend) -> Multipliers:
        """Grow the basis at each speed until the spectral radius changes by at most ``accuracy`` (the estimate
        of the reduction: the change from the next smaller basis, on the same steps; 0 on every mode).
        """
        if not speeds.size:
            return self.at(0, speeds, steps, accuracy, check, backend)
        found: list[Multipliers] = []

        def settle(lv: int, idx: np.ndarray) -> np.ndarray:
            start = None if not found or steps is not None else found[0].steps[idx]  # a climb keeps its steps
            res = self.at(lv, speeds[idx], steps, accuracy, check, backend, start=start)
            est = np.abs(res.spectral_radius - self.radius(lv - 1, speeds[idx], res.steps, backend))
            if self.sizes[lv] == self.space.n:
                est[:] = 0.0  # every mode: the equations themselves
            if not found:
                found.append(res)
            else:
                _assign(found[0], idx, res)
            found[0].reduction_estimate[idx] = est
            return ~(est > accuracy)

        level = climb(len(self.sizes) - 1, self.start(speeds), speeds.size, settle)
        self.level = max(self.level, int(level.max()))
        return found[0]

    def rest_growth(self) -> float:
        k = self.sizes[max(self.level, 1)]
        eng = self.engine(k)
        a = eng.phase_matrices(np.array([0.0])).state_matrix(0.0)[0]
        g = float(np.max(np.linalg.eigvals(a).real))
        return max(g, self.space.rest_growth(k)) if k < self.space.n else g


def _assign(cur: Multipliers, sel, new: Multipliers):
    for name in ("values", "steps", "change", "estimate", "basis", "trace"):
        getattr(cur, name)[sel] = getattr(new, name)
    for j, i in enumerate(sel):
        cur.monodromy[i] = new.monodromy[j]


def _classify(rho, tol):
    return np.where(outside_unit_circle(rho, tol), "unstable", np.where(rho < 1.0 - tol, "stable", "metastable"))


def _match_change(a, b):
    """Largest distance between two sets of multipliers, matched optimally."""
    from scipy.optimize import linear_sum_assignment

    c = np.abs(a[:, None] - b[None, :])
    i, j = linear_sum_assignment(c)
    return float(c[i, j].max()) if c.size else 0.0


@dataclass
class FloquetResult:
    """Floquet analysis of a periodic rotor at one speed.

    Attributes
    ----------
    speed : float
        Omega (rad/s).
    period : float
        T = pi / Omega (s); 2 pi / Omega with a breathing crack.
    frame : str
        Frame of the equations.
    monodromy : ndarray (N, N)
        Psi(T), state ``(q, q')`` (Eq. 2.138).
    multipliers : ndarray (N,)
        Characteristic multipliers mu (Eq. 2.141), by descending modulus.
    exponents : ndarray (N,)
        ln(mu) / T (1/s); imaginary parts modulo 2 Omega.
    spectral_radius : float
    classification : str
        ``"stable"``, ``"metastable"`` or ``"unstable"`` (module notes).
    tolerance : float
        The tolerance on the spectral radius of the classification.
    steps : int
        Magnus steps per period.
    halving_change : float or None
        Largest change of a multiplier when the steps are halved.
    error_estimate : float or None
        ``halving_change / 15`` (fourth order): the estimated error of the multipliers.
    liouville_error : float
        ``|det Psi - exp(int tr A dt)| / exp(int tr A dt)``.
    basis_size : int or None
        Reduced: the coordinates of the reduced equations (modes and static vectors); ``monodromy`` is
        theirs, and ``multipliers`` hold those of the modes left out as one-mode estimates.
    reduction_estimate : float or None
        Reduced: the change of the spectral radius from the next smaller basis (the error estimate of
        the reduction), and at least the distance to the unreduced equations' own value nearest the
        reduced dominant multiplier: for time-invariant equations ``exp(Re(lambda) T)`` of the eigenvalue
        nearest the reduced dominant one (shift-invert), for periodic ones ``|mu|`` of the multiplier found
        by the sparse Hill solver near its central exponent (plus the change of that multiplier with the
        last doubling of the harmonics; module notes).
    """

    speed: float
    period: float
    frame: str
    monodromy: np.ndarray
    multipliers: np.ndarray
    exponents: np.ndarray
    spectral_radius: float
    classification: str
    tolerance: float
    steps: int
    halving_change: float | None
    error_estimate: float | None
    liouville_error: float
    dofs: list = field(default_factory=list)
    basis_size: int | None = None
    reduction_estimate: float | None = None

    @property
    def stable(self) -> bool:
        """Not unstable: stable or metastable (bounded motion)."""
        return self.classification != "unstable"

    def to_dict(self) -> dict:
        return {"speed": self.speed, "period": self.period, "frame": self.frame,
                "multipliers": [[float(m.real), float(m.imag)] for m in self.multipliers],
                "exponents": [[float(m.real), float(m.imag)] for m in self.exponents],
                "spectral_radius": self.spectral_radius, "stable": self.stable,
                "classification": self.classification, "tolerance": self.tolerance, "steps": self.steps,
                "halving_change": self.halving_change, "error_estimate": self.error_estimate,
                "liouville_error": self.liouville_error, "basis_size": self.basis_size,
                "reduction_estimate": self.reduction_estimate}

    def to_xarray(self):
        import xarray as xr

        k = np.arange(self.multipliers.size)
        return xr.Dataset(
            {"multiplier_real": ("multiplier", self.multipliers.real),
             "multiplier_imag": ("multiplier", self.multipliers.imag),
             "exponent_real": ("multiplier", self.exponents.real, {"units": "1/s"}),
             "exponent_imag": ("multiplier", self.exponents.imag, {"units": "rad/s"}),
             "monodromy": (("row", "col"), self.monodromy)},
            coords={"multiplier": k},
            attrs={"speed": self.speed, "speed_units": "rad/s", "period": self.period, "frame": self.frame,
                   "spectral_radius": self.spectral_radius, "classification": self.classification,
                   "tolerance": self.tolerance, "steps": self.steps,
                   "error_estimate": -1.0 if self.error_estimate is None else self.error_estimate,
                   "liouville_error": self.liouville_error,
                   "basis_size": -1 if self.basis_size is None else self.basis_size,
                   "reduction_estimate": -1.0 if self.reduction_estimate is None else self.reduction_estimate})

    def plot(self, ax=None, **kw):
        """The multipliers and the unit circle into ``ax`` or a new figure; returns the Figure, saves nothing.

        Keywords as :func:`anisorotor.plotting.floquet.plot_multipliers` (``title``).
        """
        return plot_multipliers(self, ax, **kw)


def floquet(model, speed: float, frame: str | None = None, steps: int | None = None,
            accuracy: float = ACCURACY, tol: float = TOL, check: bool = True,
            reduce: bool | None = None) -> FloquetResult:
    """Monodromy matrix, multipliers and exponents at one speed (Eqs. 2.138-2.141).

    Parameters
    ----------
    model : Rotor or LinearSystem or Floquet
    speed : float
        Omega in rad/s, > 0.
    frame : {"rotating", "fixed"}, optional
        Default: the frame in which the rotor is time-invariant, if any; else rotating.
    steps : int, optional
        Magnus steps per period (default: from ``accuracy``, module notes).
    accuracy : float
        Requested accuracy of the multipliers.
    tol : float
        Tolerance of the classification on the spectral radius.
    check : bool
        Also integrate with half the steps and report the change.
    reduce : bool, optional
        Modal reduction with error control (module notes); default: above :data:`REDUCE_ABOVE` states.

    Examples
    --------
    Fig. 2.18a, mu_W = 0.3, at the first natural frequency of the rotor at rest:

    >>> from anisorotor import load_case
    >>> rotor = load_case("flexible3-mu03")
    >>> w1 = natural_frequencies(rotor)[0]
    >>> res = floquet(rotor, 1.0 * w1)
    >>> res.classification, round(res.spectral_radius, 5)
    ('unstable', 1.10348)
    >>> res.error_estimate < 1e-8
    True
    """
    if not (np.isfinite(speed) and speed > 0):
        raise ValueError(f"speed: Floquet analysis needs a speed > 0 rad/s (the period is pi/speed or 2 pi/speed), "
                         f"got {speed}")
    if not (np.isfinite(tol) and tol >= 0):
        raise ValueError(f"tol: must be finite and not negative, got {tol}")
    if not (np.isfinite(accuracy) and accuracy > 0):
        raise ValueError(f"accuracy: must be positive, got {accuracy}")
    model = model.at_speed(speed)  # a rotor, equations or Floquet: any tabulated coefficient at this speed
    fq = model if isinstance(model, Floquet) else prepare(model, frame, reduce)
    res = fq.multipliers([speed], steps, accuracy, check=check)
    mu, psi, n = res.values[0], res.monodromy[0], int(res.steps[0])
    period = fq.phase_period / speed
    with np.errstate(divide="ignore"):
        expo = np.log(mu.astype(complex)) / period
    rho = float(np.abs(mu).max())
    change = None if np.isnan(res.change[0]) else float(res.change[0])
    est = None if np.isnan(res.estimate[0]) else float(res.estimate[0])
    # Liouville on what was integrated (the reduced equations where reduced): det Psi = exp(int tr A dt),
    # in logarithms: fast first-order bearing states put exp(tr) below 1e-300
    tr = float(res.trace[0])
    own = _sorted(np.linalg.eigvals(psi))
    sign = float(np.real(np.prod(own / np.abs(own)))) if np.all(own != 0) else 0.0
    liou = (abs(sign * math.exp(min(float(np.sum(np.log(np.abs(own)))) - tr, 700.0)) - 1.0) if sign
            else float("nan"))
    reduced = fq.reduction is not None
    red_est = None
    if reduced:
        red_est = float(res.reduction_estimate[0])
        checked = unreduced_distance(fq, int(res.basis[0]), float(speed), mu, accuracy)
        red_est = red_est if checked is None else max(red_est, checked)
    return FloquetResult(float(speed), period, fq.frame, psi, mu, expo, rho, str(_classify(rho, tol)), tol, n,
                         change, est, liou, _result_dofs(fq, psi), int(res.basis[0]) if reduced else None, red_est)


def unreduced_distance(fq, basis: int, speed: float, mu, accuracy: float) -> float | None:
    """How far a reduced spectral radius (multipliers ``mu`` at ``speed`` on ``basis`` coordinates of
    :class:`Floquet` ``fq``) lies from the unreduced equations' value nearest its dominant multiplier: the
    eigenvalue found by shift-invert for time-invariant equations (:func:`_unreduced_radius`), the multiplier
    found by the sparse Hill solver for periodic ones (:func:`_hill_radius`).  A lower bound of the error: it
    does not see a left-out mode growing faster than its estimate.  None where no check exists (periodic
    equations condensed phase by phase).
    """
    period = fq.phase_period / speed
    check = _hill_radius if fq.equations.is_periodic else _unreduced_radius
    return check(fq, basis, speed, period, mu, accuracy)


#: grid speeds of a reduced Floquet scan checked against the unreduced equations (:func:`unreduced_distance`),
#: besides every boundary: about 1 s each at 200 elements
CHECKED_SPEEDS = 5
#: rows of a reduced Floquet chart checked as a scan is (the first, the last and one between)
CHECKED_ROWS = 3


def _checked(fq, speeds, intervals, steps, accuracy) -> dict:
    """A reduced scan of ``fq`` checked on the unreduced equations at its boundaries and :data:`CHECKED_SPEEDS`
    of its ``speeds``: the largest :func:`unreduced_distance` (``checked``) and at how many speeds; empty
    where the equations have no check.
    """
    on = speeds[speeds > 0]
    pick = np.unique(np.concatenate([on[np.linspace(0, on.size - 1, min(CHECKED_SPEEDS, on.size)).astype(int)],
                                     [x for ab in intervals for x in ab if x > 0]]))
    res = fq.multipliers(pick, steps, accuracy)
    each = (unreduced_distance(fq, int(b), float(w), v, accuracy) for w, b, v in zip(pick, res.basis, res.values))
    found = [float(d) for d in each if d is not None]
    return {"checked": max(found), "checked_speeds": len(found)} if found else {}


def _unreduced_radius(fq, basis: int, speed: float, period: float, mu, accuracy: float) -> float:
    """Time-invariant equations reduced: the distance of the reduced spectral radius from ``exp(Re(lambda) T)``
    of the unreduced equations' eigenvalue nearest the reduced equations' dominant one (shift-invert,
    :func:`~anisorotor.reduction.growth.nearest_eigenvalue`).  The reduction's estimate takes it: where every
    nested basis gets a lightly damped mode of the mesh wrong alike, the nested estimate misses it and this
    does not.
    """
    r = fq.reduction
    reduced = r.engine(_basis_level(r, basis)).equations
    near = nearest_eigenvalue(r.space.equations, speed, dominant_eigenvalue(reduced, speed), r.sparse_parts)
    return abs(float(np.abs(mu).max()) - math.exp(near.real * period))


def _basis_level(r, basis: int) -> int:
    """The basis size (the ladder's ``k``) whose reduced equations have ``basis`` coordinates."""
    return next(k for k in r.sizes if r.engine(k).n_state // 2 == basis)


#: harmonics of the sparse Hill check of a reduced periodic multiplier: doubled from the first until the
#: multiplier found changes by at most the accuracy, up to the last
HILL_CHECK_TRUNCATIONS = (4, 8, 16, 32)


def central_exponent(fq, basis: int, speed: float, mu: complex) -> complex:
    """The exponent of a reduced multiplier ``mu`` at ``speed`` as Hill's method sees it, in its central copy.

    ``log(mu) / T`` holds the exponent modulo the base frequency ``2 pi / T``; Hill's truncated spectrum holds
    each exponent's copies near its own mode's frequency accurately, and the far ones not.  Where ``mu`` is a
    left-out mode's estimate (:meth:`~anisorotor.reduction.modal_space.ModalSpace.omitted_multipliers`), that
    estimate's exponent; else ``log(mu) / T`` moved by a multiple of the base frequency to the copy nearest the
    modal space's estimate of one of the basis's modes whose multiplier is nearest ``mu``.
    """
    r = fq.reduction
    period = fq.phase_period / speed
    k = _basis_level(r, basis)
    w = np.array([speed])
    if k < r.space.n:
        left = r.space.exponents(w, r.space.omitted(k))[0]
        j = np.argmin(np.abs(np.exp(left * period) - mu)) if left.size else None
        if j is not None and abs(np.exp(left[j] * period) - mu) <= 1e-12:
            return complex(left[j])
    base = 2.0 * np.pi / period
    lam = np.log(complex(mu)) / period
    est = r.space.exponents(w, r.space.selected(k) if k < r.space.n else np.arange(r.space.n))[0]
    near = est[np.argmin(np.abs(np.exp((est - lam) * period) - 1.0))]
    return complex(lam + 1j * base * np.round((near.imag - lam.imag) / base))


def _hill_radius(fq, basis: int, speed: float, period: float, mu, accuracy: float) -> float | None:
    """Periodic equations reduced: the distance of the reduced spectral radius from ``|mu|`` of the unreduced
    equations' multiplier nearest the reduced dominant one, found by the sparse Hill solver near its central
    exponent (:func:`central_exponent`) and near the principal ``log(mu) / T`` (harmonics doubled from
    :data:`HILL_CHECK_TRUNCATIONS`' first until that multiplier changes by at most ``accuracy``), plus that last
    change.  The second route of the time-invariant check (:func:`_unreduced_radius`) for periodic equations:
    it sees the lightly damped mesh mode that every nested basis gets wrong alike, and not a left-out mode
    growing faster than its estimate.  None where the equations have no exact sparse Fourier series.
    """
    hs = fq.reduction.hill_system
    if hs is None:
        return None
    dominant = complex(mu[np.argmax(np.abs(mu))])
    # two shifts: the central copy by the modes' estimates, and the principal copy of log(mu) / T.  A multiplier
    # that no single mode explains (a parametric resonance couples two) has no estimate to go by: the modes'
    # nearest one there was a mesh mode's, 0.09 off, whose copy lies beyond the truncation
    shifts = list(dict.fromkeys([central_exponent(fq, basis, speed, dominant), np.log(dominant) / period]))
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


def _result_dofs(fq, psi):
    return fq.dofs if psi.shape[0] == fq.n_state else [(k, "mode") for k in range(psi.shape[0] // 2)]


# --------------------------------------------------------------- intervals
def rho_indicator(mult, tol: float = TOL):
    """``Omega -> rho(Omega) - 1 - tol``, the signed indicator of instability (positive: unstable) that
    :func:`anisorotor.numerics.scanning.boundary` refines, from ``mult(speeds) -> (S, N)`` multipliers
    (:func:`multipliers_of`); speeds in the units ``mult`` takes.  At rest (speed <= 0) it is -1: a periodic
    rotor at rest is the time-invariant system at phase 0, whose stability its scan decides from eigenvalues.
    """
    def f(w):
        if w <= 0:
            return -1.0
        return float(np.abs(mult([w])).max()) - 1.0 - tol

    return f


def needs_floquet(rotor, method: str = "auto") -> bool:
    """Whether a stability analysis of ``rotor`` takes the periodic route: ``method`` "floquet" or "hill", or
    "auto" and the rotor has no frame in which its equations are time-invariant (eigenvalues wherever there is
    one).

    Examples
    --------
    >>> from anisorotor import load_case
    >>> needs_floquet(load_case("model3")), needs_floquet(load_case("flexible3-mu03"))
    (False, True)
    """
    if method not in ("auto", "eigen", "floquet", "hill"):
        raise ValueError(f"method: expected auto, eigen, floquet or hill, got {method!r}")
    if method != "auto":
        return method in ("floquet", "hill")

    return time_invariant_frame(rotor) is None


def _chart_frequencies(rotor, fq, normalized: bool) -> np.ndarray:
    """Natural frequencies at rest of a chart row; for a bearing table that does not reach speed 0, those at
    the table's first speed (the scale of the row's resolution), which a normalised chart cannot take.
    """
    try:
        return natural_frequencies(rotor)
    except SpeedTableError as exc:
        if normalized or not isinstance(fq, TabulatedFloquet):
            raise SpeedTableError(f"normalized: speeds in units of omega_1 at rest need the bearing coefficients "
                                  f"at speed 0 ({exc})") from None
        return natural_frequencies(rotor.at_speed(fq.reference_speed))


class TabulatedFloquet:
    """Floquet analysis of a rotor whose bearing coefficients are tabulated over speed: a :class:`Floquet`
    of the rotor at each speed asked for (the same interface: monodromy matrices batched over speeds).
    """

    def __init__(self, rotor, frame: str | None = None, reduce: bool | None = None):
        self.rotor = rotor
        self.equations = equations(rotor, frame)
        self.frame = self.equations.frame
        self.reduce = reduce
        self.reduction = None  # each speed's Floquet reduces on its own (``reduce``)
        self._at: dict[float, Floquet] = {}
        lo = min(b.table.range[0] for b in rotor.bearings if getattr(b, "is_speed_dependent", False))
        ref = self.at_speed(lo)
        self.n_state, self.dofs, self.w_max, self.reference_speed = ref.n_state, ref.dofs, ref.w_max, lo
        self.phase_period = ref.phase_period

    def at_speed(self, speed: float) -> Floquet:
        """The Floquet analysis of the rotor with its coefficients at ``speed``.

        The analyses of the speeds asked for last are kept while their phase grids together take at most
        :data:`CACHE_BYTES` (the oldest go first): a scan asks each speed once, and a root search a few times
        in a row, so memory stays bounded however many speeds a scan has.
        """
        w = float(speed)
        eng = self._at.pop(w, None)
        if eng is None:
            eng = Floquet(self.rotor.at_speed(w), self.frame, self.reduce)
        self._at[w] = eng  # the newest last
        while len(self._at) > 1 and sum(e.cached_bytes for e in self._at.values()) > CACHE_BYTES:
            self._at.pop(next(iter(self._at)))
        return eng

    def steps(self, speeds, accuracy=ACCURACY):
        return np.array([int(self.at_speed(w).steps([w], accuracy)[0]) for w in np.atleast_1d(speeds)])

    def monodromy(self, speeds, steps=None, accuracy: float = ACCURACY, backend: str = "auto"):
        out = [self.at_speed(w).monodromy([w], steps, accuracy, backend) for w in np.atleast_1d(speeds)]
        if not out:
            return np.zeros((0, self.n_state, self.n_state)), np.zeros(0, dtype=int)
        return np.concatenate([p for p, _ in out]), np.concatenate([n for _, n in out])

    def multipliers(self, speeds, steps=None, accuracy: float = ACCURACY, check: bool = False,
                    backend: str = "auto") -> Multipliers:
        out = [self.at_speed(w).multipliers([w], steps, accuracy, check, backend) for w in np.atleast_1d(speeds)]
        if not out:
            return Floquet.multipliers(self.at_speed(self.reference_speed), [])
        def cat(name):
            return np.concatenate([getattr(r, name) for r in out])

        return Multipliers(cat("values"), cat("steps"), cat("change"), cat("estimate"), cat("basis"),
                           cat("reduction_estimate"), [p for r in out for p in r.monodromy], cat("trace"))

    def trace_integral(self, speeds, nsteps):
        return np.concatenate([self.at_speed(w).trace_integral([w], [n]) for w, n in zip(speeds, nsteps)])

    def phase_matrices(self, phases):
        return self.at_speed(0.0).phase_matrices(phases)  # at rest: the table must reach speed 0

    def rest_growth(self) -> float:
        return self.at_speed(0.0).rest_growth()


def prepare(model, frame: str | None = None, reduce: bool | None = None):
    """A :class:`Floquet` of ``model``, or a :class:`TabulatedFloquet` for a rotor with speed tables; ``reduce``
    None: a modal reduction with error control above :data:`REDUCE_ABOVE` states (module notes).
    """
    if isinstance(model, (Floquet, TabulatedFloquet)):
        return model
    if getattr(model, "is_speed_dependent", False):
        return TabulatedFloquet(model, frame, reduce)
    return Floquet(model, frame, reduce)


def _rest_growth(fq):
    return fq.rest_growth()


METHODS = ("monodromy", "hill")


def multipliers_of(fq, steps=None, accuracy=ACCURACY, method="monodromy", speeds=None, log=None):
    """``speeds -> (S, N)`` multipliers of ``fq``: batched monodromy matrices, or Hill's method
    (:mod:`anisorotor.analysis.hill`) with the truncation chosen at the lowest of ``speeds`` and kept.  ``log``
    (a dict) collects a reduction's largest basis and estimate.
    """
    if method not in METHODS:
        raise ValueError(f"method: one of {', '.join(METHODS)}, got {method!r}")
    if method == "hill":
        from anisorotor.analysis.hill import HillSystem, hill

        lowest = float(np.min(speeds[speeds > 0])) if speeds is not None and np.any(speeds > 0) else 1.0
        if isinstance(fq, TabulatedFloquet):  # a Hill system per speed, the coefficients there
            def system(w):
                return HillSystem(fq.rotor.at_speed(w), fq.frame)
        else:
            shared = HillSystem(fq.equations)

            def system(w):
                return shared
        n = hill(system(lowest), lowest).truncation

        def mult_hill(sp):
            out = [hill(system(float(w)), float(w), truncation=n, check=False).multipliers for w in np.atleast_1d(sp)]
            return np.array(out).reshape(-1, fq.n_state)

        return mult_hill

    def mult(speeds):
        res = fq.multipliers(speeds, steps, accuracy)
        if log is not None and len(speeds) and res.basis.max() > 0:
            log["basis"] = max(log.get("basis", 0), int(res.basis.max()))
            log["estimate"] = max(log.get("estimate", 0.0), float(res.reduction_estimate.max()))
        return res.values if len(speeds) else np.zeros((0, fq.n_state), complex)

    return mult


def _scan_frequencies(fq, hi: float) -> np.ndarray:
    """The natural frequencies at rest a scan of ``fq`` up to ``hi`` reports.  Reduced: the lowest, by
    shift-invert, those up to the basis's reach (every one, dense, took 5 s of the state matrix at 200
    elements, against 0.06 s for the 6 up to 4 x 350 rad/s, 1e-10 apart).  A coefficient table that does
    not reach speed 0: those at its start.
    """
    reach = None if getattr(fq, "reduction", None) is None else max(1, int(np.sum(
        fq.reduction.space.frequencies <= REDUCED_FREQUENCY * hi)))
    wn = rest_frequencies(fq.equations, reach)
    if not wn.size and isinstance(fq, TabulatedFloquet):
        wn = rest_frequencies(fq.at_speed(fq.reference_speed).equations)
    return wn


def floquet_unstable_intervals(rotor, lo: float, hi: float, progress=None, n_grid: int = 401,
                               frame: str | None = None, steps: int | None = None, accuracy: float = INTERVAL_ACCURACY,
                               tol: float = TOL, rtol: float = 1e-6,
                               resolution: float = RESOLUTION, method: str = "monodromy",
                               reduce: bool | None = None) -> StabilityResult:
    """Speed intervals in [lo, hi] (rad/s) where a periodic rotor is unstable (Floquet).

    A grid of ``n_grid`` speeds is scanned (batched monodromy matrices) and refined
    wherever the multiplier structure changes between neighbouring points
    (:mod:`anisorotor.analysis.tongues`) down to ``resolution`` omega_1 (first natural frequency
    at rest); every boundary is then refined by root finding (Brent) on
    ``rho(Omega) - 1 - tol`` to ``rtol``.  ``growth`` of the result is ``ln(rho) / T``,
    the largest real part of the Floquet exponents, on all evaluated speeds.  The
    result's ``scan`` reports the guaranteed resolution (rad/s and omega_1):
    no stable gap or unstable region wider than it is missed.  At zero speed the
    rotor is a time-invariant system at phase 0 (its eigenvalues decide).
    ``method="hill"`` takes the multipliers from Hill's method instead of the
    monodromy matrix (:mod:`anisorotor.analysis.hill`; the result's method says which).
    ``reduce``: the modal reduction of :func:`prepare` (default above :data:`REDUCE_ABOVE`
    states); ``reduction`` then reports the largest basis and the nested error estimate, and the
    check on the unreduced equations (:func:`_checked`).

    Examples
    --------
    >>> from anisorotor import load_case
    >>> rotor = load_case("flexible3-mu03")
    >>> w1 = natural_frequencies(rotor)[0]
    >>> res = floquet_unstable_intervals(rotor, 0.9 * w1, 1.1 * w1, n_grid=21)
    >>> [(round(float(a / w1), 3), round(float(b / w1), 3)) for a, b in res.unstable]  # gaps of 0.008, 0.005
    [(0.94, 1.01), (1.019, 1.083), (1.088, 1.1)]
    >>> res.method, res.scan.resolution_omega1 <= 1e-3
    ('floquet', True)
    """
    if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 <= lo < hi):
        raise ValueError(f"speed range: need 0 <= from < to, got [{lo}, {hi}]")
    if n_grid < 3:
        raise ValueError(f"n_grid: need at least 3 points, got {n_grid}")
    if not (np.isfinite(resolution) and resolution > 0):
        raise ValueError(f"resolution: must be a positive number (in omega_1), got {resolution}")
    fq = prepare(rotor, frame, reduce)
    wn = _scan_frequencies(fq, hi)
    w1 = float(wn[0]) if wn.size else 1.0
    grid = np.linspace(lo, hi, n_grid)
    rest = grid[0] == 0.0
    log: dict = {}
    mult = multipliers_of(fq, steps, accuracy, method, grid, log)
    chunks = np.array_split(grid[1:] if rest else grid, max(1, min(20, n_grid)))
    mu = []
    for k, c in enumerate(chunks):
        mu.append(mult(c))
        if progress is not None:
            progress(k + 1, len(chunks))
    scan = refine_scan(mult, np.concatenate(chunks), resolution * w1, tol, mu=np.concatenate(mu))
    rho = scan.spectral_radius
    speeds, growth, bad = scan.speeds, np.log(rho) * scan.speeds / fq.phase_period, outside_unit_circle(rho, tol)
    if rest:
        g0 = _rest_growth(fq)
        speeds, growth = np.concatenate([[0.0], speeds]), np.concatenate([[g0], growth])
        bad = np.concatenate([[bool(growing(g0, fq.w_max))], bad])

    f = rho_indicator(mult, tol)
    intervals = intervals_from_mask(speeds, bad, lambda a, b: boundary(f, a, b, rtol))
    summary = scan.summary()
    report = ScanReport(**summary, resolution_omega1=summary["resolution"] / w1, target_omega1=float(resolution))
    reduced = None
    if log:
        if method == "monodromy":
            log.update(_checked(fq, speeds, intervals, steps, accuracy))
        reduced = ReductionReport(**log)
    return StabilityResult(intervals, wn, speeds, growth, float(lo), float(hi),
                           "floquet" if method == "monodromy" else "hill", frame=fq.frame, tolerance=tol,
                           scan=report, reduction=reduced)


# ------------------------------------------------------------------- charts
@dataclass
class FloquetChartResult(ChartResult):
    """A Floquet stability chart: :class:`~anisorotor.analysis.eigen_stability.ChartResult` plus
    ``spectral_radius[i, j]``, the steps per period used and refined boundaries.

    ``growth`` holds ``ln(rho) / T``; ``boundaries[i]`` lists the speeds (in the
    units of ``speeds``) where ``rho - 1 - tol`` changes sign along row ``i``,
    refined by root finding when the chart was asked to (else empty).
    ``intervals[i]`` are the unstable intervals of row ``i`` from its scan refined
    where the multiplier structure changes (:mod:`anisorotor.analysis.tongues`): they show
    gaps and regions narrower than the grid; ``resolution[i]`` is the width (speed
    units) above which none is missed, ``points[i]`` the speeds evaluated.
    Reduced rows: ``checked`` is the largest distance of a reduced spectral radius from the unreduced
    equations' (:func:`unreduced_distance`) over ``checked_speeds`` speeds of :data:`CHECKED_ROWS` rows (None:
    no row reduced, or none with a check).
    """

    spectral_radius: np.ndarray | None = None
    steps: np.ndarray | None = None
    boundaries: list = field(default_factory=list)
    tolerance: float = TOL
    frame: str = "rotating"
    intervals: list = field(default_factory=list)
    resolution: np.ndarray | None = None
    points: np.ndarray | None = None
    target_resolution: float = RESOLUTION
    checked: float | None = None
    checked_speeds: int = 0

    def to_dict(self) -> dict:
        out = super().to_dict()
        out.update({"intervals": [[[float(a), float(b)] for a, b in row] for row in self.intervals],
                    "resolution": np.asarray(self.resolution).tolist(), "points": np.asarray(self.points).tolist(),
                    "target_resolution": self.target_resolution, "tolerance": self.tolerance})
        if self.checked is not None:
            out.update(checked=self.checked, checked_speeds=self.checked_speeds)
        return out

    def to_xarray(self):
        ds = super().to_xarray()
        ds["spectral_radius"] = (("value", "speed"), self.spectral_radius,
                                 {"long_name": "max |mu| (Floquet multipliers)"})
        ds["steps"] = (("value", "speed"), self.steps, {"long_name": "Magnus steps per period"})
        if any(len(row) for row in self.boundaries):  # refined boundaries per value, NaN-padded
            ds["boundaries"] = (("value", "boundary"), padded(self.boundaries),
                                {"long_name": "refined stability boundaries along each row (speed units)"})
        if self.resolution is not None:
            ds["resolution"] = ("value", np.asarray(self.resolution, dtype=float),
                                {"long_name": "guaranteed resolution of the row's refined scan (speed units)"})
            ds["points"] = ("value", np.asarray(self.points), {"long_name": "speeds evaluated in the row"})
        if any(len(row) for row in self.intervals):
            flat = [[x for ab in row for x in ab] for row in self.intervals]
            ds["intervals"] = (("value", "interval_edge"), padded(flat),
                               {"long_name": "unstable intervals of each row (from, to, from, to, ...; speed units)"})
        ds.attrs.update({"tolerance": self.tolerance, "frame": self.frame,
                         "target_resolution": self.target_resolution})
        if self.checked is not None:
            ds.attrs.update(checked=self.checked, checked_speeds=self.checked_speeds)
        return ds

    def plot(self, ax=None, **kw):
        """The Floquet stability chart into ``ax`` or a new figure; returns the Figure, saves nothing.

        Keywords as :func:`anisorotor.plotting.floquet.plot_floquet_chart` (``title``, ``label``).
        """
        return plot_floquet_chart(self, ax, **kw)


def floquet_chart(build, key: str, values, speeds, normalized: bool = False, progress=None,
                  frame: str | None = None, steps: int | None = None, accuracy: float = CHART_ACCURACY,
                  tol: float = TOL, refine: bool = False, rtol: float = 1e-6,
                  resolution: float = RESOLUTION, method: str = "monodromy",
                  reduce: bool | None = None) -> FloquetChartResult:
    """Floquet stability chart of a case parameter against speed (Figs. 2.18a-b, 3.12a-b, 3.13a-b).

    For every parameter value the condensed matrices are evaluated once per
    phase grid and every speed of the row is integrated in one compiled,
    parallel batch.  ``normalized`` speeds are in units of omega_1 of each value,
    at rest and phase 0 (the seed's normalisation, Sec. 2.10.2).  With ``refine``
    the stability boundaries along each row are found by root finding on
    ``rho - 1 - tol``.  The default ``accuracy`` of 1e-6 on the multipliers is
    ample for the classification: the integrator keeps undamped multipliers on
    the unit circle.  Each row is also refined wherever the multiplier structure
    changes between neighbouring speeds (:mod:`anisorotor.analysis.tongues`), down to
    ``resolution`` omega_1 of its value: ``intervals[i]`` are the unstable intervals
    of row ``i`` that scan finds (boundaries to the final cell, or by root finding
    with ``refine``) and ``resolution[i]`` the width (speed units) below which a gap
    or region inside a grid cell may be missed.  ``method="hill"``: multipliers by
    Hill's method (:mod:`anisorotor.analysis.hill`) instead of the monodromy matrix.  ``reduce``: each row's
    modal reduction with error control (:func:`prepare`; default: above :data:`REDUCE_ABOVE` states).

    Examples
    --------
    >>> import numpy as np
    >>> from anisorotor.cases.files import case_builder
    >>> build = case_builder("flexible3-mu03", "sections.flat.anisotropy")
    >>> speeds = [0.5, 0.975, 1.0, 1.05, 1.08, 1.135, 1.5]  # Omega / omega_1
    >>> ch = floquet_chart(build, "mu_W", [0.2, 0.5], speeds, normalized=True)
    >>> ch.unstable.astype(int)  # three separate regions at mu_W = 0.2, one at 0.5 (Fig. 2.18a)
    array([[0, 1, 0, 1, 0, 1, 0],
           [0, 1, 1, 1, 1, 1, 0]])
    """
    values = np.asarray(values, dtype=float)
    speeds = np.asarray(speeds, dtype=float)
    if not (np.isfinite(resolution) and resolution > 0):
        raise ValueError(f"resolution: must be a positive number (in omega_1), got {resolution}")
    per_row: list[list] = [[] for _ in range(7)]  # per value: what _chart_row gives
    rows, rho_rows, n_rows, bounds, ivals, reso, npts = per_row
    w1, wn, periods, basis, checks = [], [], [], [], []
    frames = set()
    checked_rows = set(np.linspace(0, values.size - 1, min(CHECKED_ROWS, values.size)).astype(int).tolist())
    for i, v in enumerate(values):
        rotor = build(v)
        fq = prepare(rotor, frame, reduce)
        frames.add(fq.frame)
        w = _chart_frequencies(rotor, fq, normalized)
        scale = w[0] if normalized else 1.0
        row = _chart_row(fq, speeds, scale, w[0], steps, accuracy, tol, refine, rtol, resolution, method)
        for acc, x in zip(per_row, row):
            acc.append(x)
        w1.append(w[0])
        wn.append(w)
        periods.append(fq.phase_period)
        red = getattr(fq, "reduction", None) if method == "monodromy" else None
        basis.append(red.engine(red.sizes[red.level]).n_state // 2 if red is not None else 0)  # the row's largest
        if red is not None and i in checked_rows:  # a few rows checked on the unreduced equations, as a scan is
            checks.append(_checked(fq, speeds * scale, [(a * scale, b * scale) for a, b in ivals[-1]], steps, accuracy))
        if progress is not None:
            progress(i + 1, values.size)
    checks = [c for c in checks if c]
    wn_arr = padded(wn)
    rho_arr = np.array(rho_rows)
    sp_rad = speeds[None, :] * np.array(w1)[:, None] if normalized else np.broadcast_to(speeds, rho_arr.shape)
    with np.errstate(divide="ignore", invalid="ignore"):
        growth = np.log(rho_arr) * sp_rad / np.array(periods)[:, None]
    return FloquetChartResult(key, values, speeds, np.array(rows), growth, np.array(w1), wn_arr, normalized,
                              "floquet" if method == "monodromy" else "hill", spectral_radius=rho_arr,
                              steps=np.array(n_rows), boundaries=bounds, tolerance=tol, frame="/".join(sorted(frames)),
                              intervals=ivals, resolution=np.array(reso), points=np.array(npts),
                              target_resolution=float(resolution), basis=np.array(basis) if any(basis) else None,
                              checked=max(c["checked"] for c in checks) if checks else None,
                              checked_speeds=sum(c["checked_speeds"] for c in checks))


def _chart_row(fq, speeds, scale, w1, steps, accuracy, tol, refine, rtol, resolution, method):
    """One row of a Floquet chart: the grid's classification, and the row refined where the multiplier
    structure changes (:mod:`anisorotor.analysis.tongues`) for its unstable intervals and guaranteed resolution.
    """
    sp = speeds * scale
    rho = np.full(sp.size, np.nan)
    nst = np.zeros(sp.size, dtype=int)
    pos = sp > 0
    mult = multipliers_of(fq, steps, accuracy, method, sp)
    scan = None
    if pos.any():
        if method == "monodromy":  # the multipliers, not the monodromy's eigenvalues: a reduced row's hold the
            res = fq.multipliers(sp[pos], steps, accuracy)  # modes left out too, as mult's do
            mu, nst[pos] = res.values, res.steps
        else:
            mu = mult(sp[pos])
        rho[pos] = np.abs(mu).max(axis=1)
        scan = refine_scan(mult, sp[pos], resolution * w1, tol, mu=mu)
    if (~pos).any():
        rho[~pos] = 1.0 + growing(_rest_growth(fq), fq.w_max)
    bad = outside_unit_circle(rho, tol)
    intervals, row_b, reso, npts = [], [], 0.0, int(pos.sum())
    if scan is not None:
        f = rho_indicator(mult, tol)
        x = scan.speeds
        fine = outside_unit_circle(scan.spectral_radius, tol)
        edge = (lambda a, b: boundary(f, a, b, rtol * scale)) if refine else (lambda a, b: 0.5 * (a + b))
        intervals = [(a / scale, b / scale) for a, b in intervals_from_mask(x, fine, edge)]
        if refine:
            row_b = [float(edge(x[j], x[j + 1]) / scale) for j in np.flatnonzero(np.diff(fine.astype(int)))]
        reso, npts = scan.resolution / scale, int(x.size)
    return bad, rho, nst, row_b, intervals, reso, npts
