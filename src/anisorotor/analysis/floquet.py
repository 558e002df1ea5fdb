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

The monodromy matrix of one set of equations, batched over speeds, is :mod:`anisorotor.analysis.monodromy`'s
:class:`~anisorotor.analysis.monodromy.Floquet` (the integrator and its step control); that of a large model on a
modal basis sized to the accuracy, :mod:`anisorotor.analysis.reduced_floquet`.  :func:`prepare` chooses between
them. A rotor whose parts are tabulated over speed gets one reduced analysis on one basis for every speed where
it is reduced and its equations change on the bearing coordinates alone
(:mod:`anisorotor.analysis.reduced_tabulated`), else one analysis per speed asked (:class:`FloquetAtSpeeds`).
Everything here asks the analysis of each speed through ``at_speed``, the
equations' protocol (:class:`~anisorotor.equations.Equations`), and never which kind it has.

Time-invariant systems are handled too (``Psi = exp(A T)``), which is how the consistency with the eigenvalue
analysis is tested: ``mu = exp(lambda T)`` in the frame where the rotor is time-invariant, ``mu = -exp(lambda T)``
in the other (``q_f = T(phi) q_r`` and ``T(pi) = -I``: the exponents shift by ``i Omega``, Eq. 2.145).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from anisorotor.analysis.dominant import DominantShape, from_monodromy, with_dominant
from anisorotor.analysis.hill import HillSystem, hill
from anisorotor.analysis.modal import natural_frequencies, rest_frequencies
from anisorotor.analysis.monodromy import (ACCURACY, CACHE_BYTES, CHART_ACCURACY, INTERVAL_ACCURACY, PRIOR_LIMIT, TOL,
                                           Floquet, Multipliers, check_speeds, sorted_multipliers, steps_per_period)
from anisorotor.analysis.reduced_floquet import ReducedFloquet
from anisorotor.analysis.reduced_tabulated import TabulatedReducedFloquet
from anisorotor.analysis.stability_results import ChartResult, ReductionReport, ScanReport, StabilityResult, padded
from anisorotor.analysis.tongues import RESOLUTION, joined, refine_scan, spectra
from anisorotor.equations import as_equations, time_invariant_frame
from anisorotor.equations.reduction import REDUCE_ABOVE
from anisorotor.model.speed_table import SpeedTableError
from anisorotor.numerics.floquet_kernels import one_blas_thread
from anisorotor.numerics.scanning import boundaries, boundary, growing, intervals_from_mask, outside_unit_circle
from anisorotor.numerics.threads import in_blocks, thread_count
from anisorotor.plotting.floquet import plot_floquet_chart, plot_multipliers

__all__ = ["prepare", "floquet", "FloquetResult", "floquet_unstable_intervals", "floquet_chart", "FloquetChartResult",
           "Floquet", "ReducedFloquet", "FloquetAtSpeeds", "steps_per_period", "TOL",
           "ACCURACY", "INTERVAL_ACCURACY", "CHART_ACCURACY", "needs_floquet", "rho_indicator", "multipliers_of",
           "Multipliers", "REDUCE_ABOVE", "PRIOR_LIMIT"]

#: grid speeds of a reduced Floquet scan checked against the unreduced equations, besides every boundary
#: (:meth:`~anisorotor.analysis.reduced_floquet.ReducedFloquet.unreduced_distance`: a sparse solve each)
CHECKED_SPEEDS = 5
#: rows of a reduced Floquet chart checked as a scan is (the first, the last and one between)
CHECKED_ROWS = 3


def _classify(rho, tol):
    return np.where(outside_unit_circle(rho, tol), "unstable", np.where(rho < 1.0 - tol, "stable", "metastable"))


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
    dominant : DominantShape or None
        The solution of the first multiplier (largest modulus): the eigenvector of ``monodromy`` with its
        displacements at every node and its whirl (:mod:`anisorotor.analysis.dominant`); None where that
        multiplier is a reduction's left-out mode (an estimate, no eigenvalue of ``monodromy``).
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
    dominant: DominantShape | None = None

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
                "reduction_estimate": self.reduction_estimate,
                "dominant": None if self.dominant is None else self.dominant.to_dict()}

    def to_xarray(self):
        import xarray as xr

        k = np.arange(self.multipliers.size)
        ds = xr.Dataset(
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
        return with_dominant(ds, self.dominant)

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
    fq = prepare(model.at_speed(speed), frame, reduce)  # a rotor, equations or analysis, taken at this speed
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
    own = sorted_multipliers(np.linalg.eigvals(psi))
    sign = float(np.real(np.prod(own / np.abs(own)))) if np.all(own != 0) else 0.0
    liou = (abs(sign * math.exp(min(float(np.sum(np.log(np.abs(own)))) - tr, 700.0)) - 1.0) if sign
            else float("nan"))
    reduced = bool(res.basis[0])  # the coordinates of a reduced basis; 0 on the equations as they are
    red_est = None
    if reduced:
        red_est = float(res.reduction_estimate[0])
        checked = fq.unreduced_distance(int(res.basis[0]), float(speed), mu, accuracy)
        red_est = red_est if checked is None else max(red_est, checked)
    dominant = _dominant(fq, float(speed), psi, mu[0], getattr(model, "node_positions", None))
    return FloquetResult(float(speed), period, fq.frame, psi, mu, expo, rho, str(_classify(rho, tol)), tol, n,
                         change, est, liou, _result_dofs(fq, psi), int(res.basis[0]) if reduced else None, red_est,
                         dominant)


def _result_dofs(fq, psi):
    return fq.dofs if psi.shape[0] == fq.n_state else [(k, "mode") for k in range(psi.shape[0] // 2)]


def _dominant(fq, speed: float, psi, mu, positions) -> DominantShape | None:
    """The shape of the multiplier ``mu`` of the monodromy matrix ``psi`` that ``fq`` integrated at ``speed``
    (on the reduced basis it settled on, where reduced).
    """
    eng = fq.at_speed(speed)
    if isinstance(eng, ReducedFloquet):
        eng = eng.integrated(psi.shape[0], speed)
    return None if eng is None else from_monodromy(eng.equations, speed, psi, mu, positions)


# --------------------------------------------------------------- intervals
def rho_indicator(mult, tol: float = TOL, batch: bool = False):
    """``Omega -> rho(Omega) - 1 - tol``, the signed indicator of instability (positive: unstable) that
    :func:`anisorotor.numerics.scanning.boundary` refines, from ``mult(speeds) -> (S, N)`` multipliers
    (:func:`multipliers_of`); speeds in the units ``mult`` takes.  At rest (speed <= 0) it is -1: a periodic
    rotor at rest is the time-invariant system at phase 0, whose stability its scan decides from eigenvalues.
    ``batch``: ``speeds -> (S,)`` of positive speeds instead.
    """
    def f(w):
        if w <= 0:
            return -1.0
        return float(np.abs(spectra(mult([w]))[0]).max()) - 1.0 - tol

    def batched(w):  # (speeds > 0)
        return np.abs(spectra(mult(w))[0]).max(axis=1) - 1.0 - tol

    return batched if batch else f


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
        if normalized or not fq.first_speed:  # a normalised chart, or no table start to take instead
            raise SpeedTableError(f"normalized: speeds in units of omega_1 at rest need the bearing coefficients "
                                  f"at speed 0 ({exc})") from None
        return natural_frequencies(rotor.at_speed(fq.first_speed))


#: analyses of a speed-tabulated rotor's speeds kept for a later call at the same speed (a root search's)
KEPT_SPEEDS = 64


class FloquetAtSpeeds:
    """Floquet analyses of equations that differ from speed to speed (parts tabulated over speed): at each speed
    asked, the analysis :func:`prepare` makes of the equations there (``equations.at_speed``).

    It answers ``at_speed``, what describes the analyses (state size, frame, period) and the multipliers of a
    batch of speeds, several speeds at once in threads; nothing else of the analyses is repeated here.
    The analyses of the last :data:`KEPT_SPEEDS` speeds asked for are kept while together they hold (phase grids,
    equations, modal spaces) at most :data:`~anisorotor.analysis.monodromy.CACHE_BYTES` (the oldest go first),
    and a speed's phase grids are streamed, made in pieces of at most
    :data:`~anisorotor.analysis.monodromy.PIECE_BYTES` and never kept (no other speed can use them): memory stays
    bounded however many speeds a scan has and however many steps a speed needs.
    """

    def __init__(self, eq, reduce: bool | None = None):
        self.equations = eq
        self.frame = eq.frame
        self.reduce = reduce
        self._at: dict[float, Floquet | ReducedFloquet] = {}
        #: the lowest speed the tables reach: the scale of a scan whose tables do not reach speed 0
        self.first_speed = eq.first_speed
        ref = self.at_speed(self.first_speed)
        self.n_state, self.dofs, self.w_max = ref.n_state, ref.dofs, ref.w_max
        self.phase_period = ref.phase_period

    def at_speed(self, speed: float) -> Floquet | ReducedFloquet:
        """The Floquet analysis of the equations at ``speed``."""
        w = float(speed)
        eng = self._at.pop(w, None)
        if eng is None:
            eng = prepare(self.equations.at_speed(w), reduce=self.reduce)
        self._at[w] = eng  # the newest last
        while len(self._at) > 1 and (len(self._at) > KEPT_SPEEDS
                                     or sum(e.held_bytes for e in self._at.values()) > CACHE_BYTES):
            self._at.pop(next(iter(self._at)))
        return eng

    @property
    def basis_size(self) -> int:
        """Coordinates of the largest reduced basis of the analyses kept (0: none reduced)."""
        return max((e.basis_size for e in self._at.values()), default=0)

    def multipliers(self, speeds, steps=None, accuracy: float = ACCURACY, check: bool = False,
                    backend: str = "auto") -> Multipliers:
        """The multipliers at each of ``speeds``, as :meth:`~anisorotor.analysis.monodromy.Floquet.multipliers`
        gives them: each distinct speed by the analysis :meth:`at_speed` gives, several speeds at once in
        threads (:func:`~anisorotor.numerics.threads.in_blocks`, one BLAS thread each), the first alone (it
        compiles the kernel where that is still to come), each with its phase grids streamed.
        """
        speeds = check_speeds(speeds)
        if not speeds.size:
            return self.at_speed(self.first_speed).multipliers(speeds, steps, accuracy, check, backend)
        distinct, where = np.unique(speeds, return_inverse=True)
        found: list[Multipliers | None] = [None] * distinct.size

        def run(engines, lo, hi):
            for j in range(lo, hi):
                eng, k = engines[j]
                # streamed: a speed's grid serves no other speed, and each step count of its ladder is a new one
                found[k] = eng.multipliers(distinct[k:k + 1], steps, accuracy, check, backend, stream=True)

        run([(self.at_speed(float(distinct[0])), 0)], 0, 1)
        wave = thread_count(distinct.size)
        with one_blas_thread():
            for k0 in range(1, distinct.size, wave):
                engines = [(self.at_speed(float(distinct[k])), k) for k in range(k0, min(distinct.size, k0 + wave))]
                in_blocks(len(engines), functools.partial(run, engines), outer=True)
        out = Multipliers.empty(speeds.size, self.n_state)
        for i, k in enumerate(where):
            res = found[k]
            assert res is not None
            out.assign([i], res)
        return out

    def mean_exponents(self, speed: float, size: int | None = None) -> np.ndarray | None:
        """The estimates of the exponents at ``speed`` by the analysis there
        (:meth:`~anisorotor.analysis.monodromy.Floquet.mean_exponents`).
        """
        return self.at_speed(float(speed)).mean_exponents(speed, size)

    def rest_growth(self) -> float:
        """Largest real part of the eigenvalues at rest (the tables at speed 0)."""
        return self.at_speed(0.0).rest_growth()

    def rest_frequencies(self, hi: float | None = None) -> np.ndarray:
        """Natural frequencies at rest (:func:`~anisorotor.analysis.modal.rest_frequencies`), or at the tables'
        first speed where they do not reach speed 0.
        """
        wn = rest_frequencies(self.equations)
        return wn if wn.size else self.at_speed(self.first_speed).rest_frequencies(hi)


def prepare(model, frame: str | None = None, reduce: bool | None = None):
    """The Floquet analysis of ``model``: a :class:`~anisorotor.analysis.monodromy.Floquet` of its equations, a
    :class:`~anisorotor.analysis.reduced_floquet.ReducedFloquet` where they are reduced (``reduce`` True, or None
    and above :data:`REDUCE_ABOVE` states with no first-order states).  Where they differ from speed to speed:
    a :class:`~anisorotor.analysis.reduced_tabulated.TabulatedReducedFloquet` where they are reduced and change
    on the tabulated bearings' coordinates alone (one basis for every speed), else a :class:`FloquetAtSpeeds`.
    An analysis is returned as it is.
    """
    if isinstance(model, (Floquet, ReducedFloquet, FloquetAtSpeeds)):
        return model
    eq = as_equations(model, frame)
    if eq.speed_dependent:
        if (reduce or (reduce is None and 2 * eq.n > REDUCE_ABOVE)) and eq.speed_coordinates is not None:
            return TabulatedReducedFloquet(eq)  # one basis for every speed
        return FloquetAtSpeeds(eq, reduce)
    if reduce or (reduce is None and 2 * eq.n > REDUCE_ABOVE and not eq.at_phase(np.array([0.0])).first_order.size):
        return ReducedFloquet(eq)
    return Floquet(eq)


METHODS = ("monodromy", "hill")


def multipliers_of(fq, steps=None, accuracy=ACCURACY, method="monodromy", speeds=None, log=None, memo=None,
                   stream=False):
    """``speeds ->`` the multipliers of the analysis ``fq`` (:func:`prepare`): batched monodromy matrices (a
    :class:`~anisorotor.analysis.monodromy.Multipliers`, with their Krein signatures where the rotor has them), or
    Hill's method (:mod:`anisorotor.analysis.hill`; an (S, N) array) with the truncation chosen at the lowest of
    ``speeds`` and kept; :func:`~anisorotor.analysis.tongues.spectra` reads either.
    ``log`` (a dict) collects a reduction's largest basis and estimate.  ``memo`` (a dict, monodromy only) keeps
    ``speed -> (basis, multipliers, signatures, estimated)`` of every speed evaluated, and a speed asked again is
    answered from it (as a ``(values, signatures, estimated)`` triple, :func:`~anisorotor.analysis.tongues.spectra`'s):
    a scan's root finding starts from the two speeds of its cell the scan evaluated, and its check on the unreduced
    equations (:func:`checked`) takes the multipliers the scan found.  ``stream``: phase grids beyond
    :data:`~anisorotor.analysis.monodromy.MAX_GRID_BYTES` made in pieces, not refused (an analysis of one set of
    equations; those of a speed-tabulated rotor refuse them as before).
    """
    if method not in METHODS:
        raise ValueError(f"method: one of {', '.join(METHODS)}, got {method!r}")
    if method == "hill":
        lowest = float(np.min(speeds[speeds > 0])) if speeds is not None and np.any(speeds > 0) else 1.0
        made: dict = {}

        def system(w):  # a Hill system of the equations at each speed: one, where they hold at every speed
            eq = fq.equations.at_speed(w)
            if made.get("equations") is not eq:
                made.update(equations=eq, system=HillSystem(eq))
            return made["system"]

        n = hill(system(lowest), lowest).truncation

        def mult_hill(sp):
            out = [hill(system(float(w)), float(w), truncation=n, check=False).multipliers for w in np.atleast_1d(sp)]
            return np.array(out).reshape(-1, fq.n_state)

        return mult_hill

    streams = {"stream": True} if stream and isinstance(fq, (Floquet, ReducedFloquet)) else {}

    def evaluate(speeds):
        res = fq.multipliers(speeds, steps, accuracy, **streams)
        if log is not None and len(speeds) and res.basis.max() > 0:
            log["basis"] = max(log.get("basis", 0), int(res.basis.max()))
            log["estimate"] = max(log.get("estimate", 0.0), float(res.reduction_estimate.max()))
        if memo is not None:
            kr = [None] * len(speeds) if res.krein is None else list(res.krein)
            es = [None] * len(speeds) if res.estimated is None else list(res.estimated)
            memo.update((float(w), (int(b), v, k, e))
                        for w, b, v, k, e in zip(speeds, res.basis, res.values, kr, es))
        return res if len(speeds) else np.zeros((0, fq.n_state), complex)

    def mult(speeds):
        if memo is None:
            return evaluate(speeds)
        speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
        new = np.array(list(dict.fromkeys(float(w) for w in speeds if float(w) not in memo)))
        if new.size:
            evaluate(new)
        if not speeds.size:
            return np.zeros((0, fq.n_state), complex)
        rows = [memo[float(w)] for w in speeds]
        signs = None if any(r[2] is None for r in rows) else np.array([r[2] for r in rows])
        left = None if all(r[3] is None for r in rows) else np.array(
            [np.zeros(r[1].shape, bool) if r[3] is None else r[3] for r in rows])
        return np.array([r[1] for r in rows]), signs, left

    return mult


def checked(fq, speeds, intervals, steps, accuracy, known=None) -> dict:
    """A reduced scan of ``fq`` checked on the unreduced equations at its boundaries and :data:`CHECKED_SPEEDS` of
    its ``speeds``: the largest distance of a reduced spectral radius from the unreduced equations' value
    (:meth:`~anisorotor.analysis.reduced_floquet.ReducedFloquet.unreduced_distance`, ``checked``) and at how many
    speeds; empty where no speed was reduced or the equations have no check.  ``known`` (``speed -> (basis,
    multipliers)``, :func:`multipliers_of`'s ``memo``): the scan's own results, checked as they are; the speeds
    not in it are evaluated.
    """
    on = speeds[speeds > 0]
    pick = np.unique(np.concatenate([on[np.linspace(0, on.size - 1, min(CHECKED_SPEEDS, on.size)).astype(int)],
                                     [x for ab in intervals for x in ab if x > 0]]))
    known = {} if known is None else known
    todo = np.array([w for w in pick if float(w) not in known])
    res = fq.multipliers(todo, steps, accuracy) if todo.size else None
    found_now = {} if res is None else {float(w): (int(b), v) for w, b, v in zip(todo, res.basis, res.values)}
    basis_values = [known[float(w)] if float(w) in known else found_now[float(w)] for w in pick]
    each = (fq.at_speed(float(w)).unreduced_distance(b, float(w), v, accuracy)
            for w, (b, v, *_) in zip(pick, basis_values) if b)  # a basis: the speed's analysis is reduced
    found = [float(d) for d in each if d is not None]
    return {"checked": max(found), "checked_speeds": len(found)} if found else {}


def _batched_intervals(speeds, bad, indicator, indicators, rtol: float) -> list[tuple[float, float]]:
    """:func:`~anisorotor.numerics.scanning.intervals_from_mask` of a scan with every boundary found together by
    :func:`~anisorotor.numerics.scanning.boundaries` (``indicators`` evaluates a batch of speeds, ``indicator`` one
    speed, here the ends of each cell, which the scan evaluated), as many speeds a cell per round as the kernel
    runs speeds at once shared among the cells.
    """
    cells: list[tuple[float, float]] = []

    def note(a, b) -> float:  # the cells first: their boundaries come together
        cells.append((float(a), float(b)))
        return 0.0

    intervals_from_mask(speeds, bad, note)
    if not cells:
        return intervals_from_mask(speeds, bad, lambda a, b: 0.5 * (a + b))
    points = max(1, thread_count(64) // len(cells))
    found = boundaries(indicators, [(a, b, indicator(a), indicator(b)) for a, b in cells], rtol, points)
    edge = dict(zip(cells, found))
    return intervals_from_mask(speeds, bad, lambda a, b: edge[(float(a), float(b))])


def _refined_grid(fq, mult, grid, count: int, target: float, tol: float, progress):
    """A scan's grid of positive speeds evaluated in up to 20 pieces, then refined (:func:`refine_scan`).
    ``progress`` is told the speeds evaluated: the grid's (of ``count``), then the refinement's as it finds them,
    one more for the boundaries' root finding, so that no stage runs without a word.
    """
    chunks = np.array_split(grid, max(1, min(20, grid.size)))
    mu = []
    tell = (lambda done, total: progress(done, total + 1)) if progress is not None else None
    for c in chunks:
        mu.append(spectra(mult(c)))
        if tell is not None:
            tell(sum(len(v) for v, _, _ in mu), count)
    return refine_scan(mult, grid, target, tol, mu=joined(mu), progress=tell, phase_period=fq.phase_period,
                       anchor=fq.mean_exponents)


def floquet_unstable_intervals(rotor, lo: float, hi: float, progress=None, n_grid: int = 401,
                               frame: str | None = None, steps: int | None = None, accuracy: float = INTERVAL_ACCURACY,
                               tol: float = TOL, rtol: float = 1e-6,
                               resolution: float | None = RESOLUTION, method: str = "monodromy",
                               reduce: bool | None = None) -> StabilityResult:
    """Speed intervals in [lo, hi] (rad/s) where a periodic rotor is unstable (Floquet).

    A grid of ``n_grid`` speeds is scanned (batched monodromy matrices) and refined
    wherever the multiplier structure changes between neighbouring points
    (:mod:`anisorotor.analysis.tongues`) down to ``resolution`` omega_1 (first natural frequency
    at rest); every boundary is then refined by root finding on ``rho(Omega) - 1 - tol`` to
    ``rtol`` (monodromy: all boundaries at once, each round's speeds in one batch,
    :func:`~anisorotor.numerics.scanning.boundaries`, from the scan's own values at the cells'
    ends; Hill: Brent).  ``growth`` of the result is ``ln(rho) / T``,
    the largest real part of the Floquet exponents, on all evaluated speeds.  The
    result's ``scan`` reports the guaranteed resolution (rad/s and omega_1):
    no stable gap or unstable region wider than it is missed.  At zero speed the
    rotor is a time-invariant system at phase 0 (its eigenvalues decide).
    ``method="hill"`` takes the multipliers from Hill's method instead of the
    monodromy matrix (:mod:`anisorotor.analysis.hill`; the result's method says which).
    ``reduce``: the modal reduction of :func:`prepare` (default above :data:`REDUCE_ABOVE`
    states); ``reduction`` then reports the largest basis and the nested error estimate, and the
    check on the unreduced equations (:func:`checked`).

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
    if resolution is None or not (np.isfinite(resolution) and resolution > 0):  # None: for a chart's rows only
        raise ValueError(f"resolution: a scan is refined to a positive number (in omega_1), got {resolution}")
    fq = prepare(rotor, frame, reduce)
    wn = fq.rest_frequencies(hi)
    w1 = float(wn[0]) if wn.size else 1.0
    grid = np.linspace(lo, hi, n_grid)
    rest = grid[0] == 0.0
    log: dict = {}
    memo: dict | None = {} if method == "monodromy" else None  # every speed's multipliers, for the boundaries
    mult = multipliers_of(fq, steps, accuracy, method, grid, log, memo)
    scan = _refined_grid(fq, mult, grid[1:] if rest else grid, grid.size, resolution * w1, tol, progress)
    rho = scan.spectral_radius
    speeds, growth, bad = scan.speeds, np.log(rho) * scan.speeds / fq.phase_period, outside_unit_circle(rho, tol)
    if rest:
        g0 = fq.rest_growth()
        speeds, growth = np.concatenate([[0.0], speeds]), np.concatenate([[g0], growth])
        bad = np.concatenate([[bool(growing(g0, fq.w_max))], bad])

    if progress is not None:
        progress(scan.speeds.size, scan.speeds.size + 1)  # the refinement done: the boundaries' root finding left
    if memo is None:
        f = rho_indicator(mult, tol)
        intervals = intervals_from_mask(speeds, bad, lambda a, b: boundary(f, a, b, rtol))
    else:  # every boundary at once, each round's speeds in one batch (its ends' values from the scan)
        near = multipliers_of(fq, steps, accuracy, method, grid, log, memo, stream=True)  # a grid too large streamed
        intervals = _batched_intervals(speeds, bad, rho_indicator(mult, tol), rho_indicator(near, tol, batch=True),
                                       rtol)
    summary = scan.summary()
    report = ScanReport(**summary, resolution_omega1=summary["resolution"] / w1, target_omega1=float(resolution))
    reduced = None
    if log:
        if method == "monodromy":
            log.update(checked(fq, speeds, intervals, steps, accuracy, memo))
        reduced = ReductionReport(**log)
    if progress is not None:
        progress(scan.speeds.size + 1, scan.speeds.size + 1)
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
    equations' (:func:`checked`) over ``checked_speeds`` speeds of :data:`CHECKED_ROWS` rows (None:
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
    target_resolution: float | None = RESOLUTION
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
                  resolution: float | None = RESOLUTION, method: str = "monodromy",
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
    or region inside a grid cell may be missed.  ``resolution=None``: the rows are not refined, and
    ``resolution[i]`` is then the widest cell of the grid whose multipliers change structure (what the grid alone
    guarantees; a sweep's rows, which keep the grid's values only).  ``method="hill"``: multipliers by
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
    if resolution is not None and not (np.isfinite(resolution) and resolution > 0):
        raise ValueError(f"resolution: must be a positive number (in omega_1) or None, got {resolution}")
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
        reduced = fq.basis_size if method == "monodromy" else 0  # the row's largest basis
        basis.append(reduced)
        if reduced and i in checked_rows:  # a few rows checked on the unreduced equations, as a scan is
            checks.append(checked(fq, speeds * scale, [(a * scale, b * scale) for a, b in ivals[-1]], steps, accuracy))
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
                              target_resolution=None if resolution is None else float(resolution),
                              basis=np.array(basis) if any(basis) else None,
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
            mu = fq.multipliers(sp[pos], steps, accuracy)  # modes left out too, as mult's do
            nst[pos] = mu.steps
        else:
            mu = mult(sp[pos])
        rho[pos] = np.abs(spectra(mu)[0]).max(axis=1)
        scan = refine_scan(mult, sp[pos], np.inf if resolution is None else resolution * w1, tol, mu=mu,
                           phase_period=fq.phase_period, anchor=fq.mean_exponents)
    if (~pos).any():
        rho[~pos] = 1.0 + growing(fq.rest_growth(), fq.w_max)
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
