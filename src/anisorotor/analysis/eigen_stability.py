"""Stability of the time-invariant (speed-dependent) rotor over speed (seed Sec. 2.9.1).

The rotor is unstable at a speed where an eigenvalue of the state matrix has a
positive real part.  :func:`unstable_intervals` scans a speed grid (batched
eigenvalues), adds the exact divergence speeds (roots of ``det C(Omega) = 0``)
to it so that no divergence interval hides between grid points, and refines
every boundary by root finding to a relative 1e-6 or better.

:func:`stability_chart` maps a case parameter against speed.  By default it
finds the chart's cells from its boundaries (:mod:`anisorotor.numerics.chart_boundaries`:
divergence speeds from ``det C(Omega) = 0``, flutter boundaries root-found on
each row's grid and followed from one parameter value to the next, eigenvalues
only where the structure below does not decide and a cell cannot be certified),
the same cells as every eigenvalue of every cell (``method="eigen"``, kept for
checks).  ``method="inertia"`` is the earlier structured path.  For undamped
systems the structure decides much: with ``M`` positive definite, ``D = Omega G``
skew and ``C = K0 + Omega^2 K2`` symmetric the system is gyroscopic, so

* ``C`` positive definite -> stable (Kelvin-Tait-Chetaev),
* an odd number of negative eigenvalues of ``C`` -> unstable (divergence),
* an even, non-zero number -> only the eigenvalues can tell (gyroscopic
  stabilisation or flutter).

The number of negative eigenvalues of ``K0 + s K2`` at every ``s = Omega^2``
follows from one symmetric-definite eigenproblem ``K2 v = mu K0 v`` per
parameter value (Sylvester's law of inertia: it is the number of ``mu < -1/s``),
so eigenvalues are computed only where the count is even and non-zero.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from anisorotor.numerics.chart_boundaries import chart_rows, divergence_speeds
from anisorotor.equations import LinearSystem, require_time_invariant
from anisorotor.reduction.ladder import REDUCED_FREQUENCY
from anisorotor.reduction.growth import growth_basis, reduces
from anisorotor.analysis.modal import natural_frequencies, rest_frequencies, time_invariant_equations
from anisorotor.analysis.stability_results import ChartResult, ReductionReport, StabilityResult, padded
from anisorotor.numerics.scanning import (GROWTH_TOL, boundary, eigen_growth, growing, intervals_from_mask)  # noqa: F401  (GROWTH_TOL: public here too)
from anisorotor.model.speed_table import SpeedTableError

__all__ = ["growth_rate", "unstable_intervals", "stability_chart", "divergence_speeds", "growth_indicator",
           "instability_boundary", "CHART_METHODS"]

#: how :func:`stability_chart` finds its cells (see there)
CHART_METHODS = ("boundaries", "inertia", "eigen")


def growth_rate(sys: LinearSystem, speeds) -> tuple[np.ndarray, np.ndarray]:
    """Max Re(lambda) at each speed (batched eigenvalues), and the scale max |lambda|."""
    return eigen_growth(require_time_invariant(sys, "growth_rate", speeds), speeds)


def _indicator(sys, speed):
    g, s = growth_rate(sys, np.array([speed]))
    return float(g[0] - GROWTH_TOL * max(s[0], 1.0))


def growth_indicator(sys: LinearSystem):
    """``Omega -> max Re(lambda) - GROWTH_TOL max(|lambda|_max, 1)``, the signed indicator of instability
    (positive: unstable) that :func:`anisorotor.numerics.scanning.boundary` refines, for time-invariant equations.
    """
    return lambda speed: _indicator(sys, speed)


def unstable_intervals(model, lo: float, hi: float, n_grid: int = 2001, rtol: float = 1e-10,
                       frame: str | None = None, reduce: bool | None = None) -> StabilityResult:
    """The speed intervals in [lo, hi] (rad/s) where the rotor is unstable.

    ``reduce``: scan the equations on a modal basis with error control
    (:func:`anisorotor.reduction.growth.growth_basis`); default: above
    :data:`~anisorotor.equations.reduction.REDUCE_ABOVE` states.  The result's ``reduction`` then
    says the basis and the estimate; its natural frequencies are then the full equations' lowest (up to
    :data:`~anisorotor.reduction.ladder.REDUCED_FREQUENCY` times ``hi``), by shift-invert.

    Examples
    --------
    Model 3 at mu_W = 0.3 (Fig. 2.13): unstable from 1.0002 to 1.3051 omega_1 in
    the seed; the upper boundary comes out at 1.30518 omega_1 here (6e-5 apart).

    >>> from anisorotor import load_case
    >>> rotor = load_case("model3")
    >>> res = unstable_intervals(rotor, 0.0, 400.0)
    >>> w1 = res.natural_frequencies[0]
    >>> [(round(float(a / w1), 4), round(float(b / w1), 4)) for a, b in res.unstable]
    [(1.0002, 1.3052)]
    """
    if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 <= lo < hi):
        raise ValueError(f"speed range: need 0 <= from < to, got [{lo}, {hi}]")
    sys = time_invariant_equations(model, hi, "unstable_intervals", frame)
    base = np.linspace(lo, hi, n_grid)
    full, red, report = sys, None, None
    if reduces(sys, reduce):
        red = growth_basis(sys, base)
        sys = red.equations
    div = divergence_speeds(sys, lo, hi)
    eps = 1e-7 * max(hi, 1.0)
    grid = np.unique(np.clip(np.concatenate([base, div - eps, div + eps]), lo, hi))
    g, scale = np.empty(grid.size), np.empty(grid.size)
    known = np.isin(grid, base) if red is not None else np.zeros(grid.size, bool)  # sized on them already
    if red is not None:
        j = np.searchsorted(base, grid[known])
        g[known], scale[known] = red.growth[j], red.scale[j]
    g[~known], scale[~known] = growth_rate(sys, grid[~known])
    bad = growing(g, scale)
    intervals = intervals_from_mask(grid, bad, lambda a, b: instability_boundary(sys, a, b, rtol))
    if red is not None:  # boundaries and a sample of the grid checked on the unreduced equations
        intervals = [(_unreduced_boundary(red, a, lo, hi, rtol), _unreduced_boundary(red, b, lo, hi, rtol))
                     for a, b in intervals]
        sample = np.unique(np.concatenate([red.check_speeds, [x for ab in intervals for x in ab]]))
        report = ReductionReport(red.basis, float(red.checked(sample)[1].max(initial=0.0)), red.full,
                                 checked_speeds=int(sample.size))
    note = ("" if isinstance(sys, LinearSystem) else "tabulated coefficients or damped massless bearings: boundaries "
            "from the grid and root finding (no divergence polynomial)")
    wn = rest_frequencies(sys)
    if full is not sys:  # the basis's lowest natural frequencies, those of the full equations exactly
        wn = rest_frequencies(full, max(1, int(np.sum(wn <= REDUCED_FREQUENCY * hi))))
    return StabilityResult(intervals, wn, grid, g, float(lo), float(hi), reduction=report, note=note)


def _unreduced_boundary(red, x: float, lo: float, hi: float, rtol: float) -> float:
    """A boundary ``x`` of a reduced scan moved onto the unreduced equations: Brent's method on the real part of
    their eigenvalue nearest the place of the reduced one that grows on the unstable side (0 for a real one,
    ``i omega`` for a pair; :meth:`anisorotor.reduction.growth.GrowthBasis.nearest`), bracketed by ``x (1 +-
    1e-5)``; ``x`` itself at the ends of the range or where the bracket shows no change.
    """
    if not lo < x < hi:
        return x
    d = 1e-5 * max(abs(x), 1.0)
    a, b = max(lo, x - d), min(hi, x + d)
    grows = max((red.dominant(a), red.dominant(b)), key=lambda lam: lam.real)
    sigma = 1j * abs(grows.imag) if abs(grows.imag) > 1e-6 * max(abs(grows), 1.0) else 0.0

    def f(w):
        return red.nearest(w, sigma).real

    # scipy.optimize (a quarter of a second to import) where it is used, not at every import of the analyses
    from scipy.optimize import brentq

    try:
        return float(brentq(f, a, b, xtol=rtol * max(abs(x), 1.0), rtol=4 * np.finfo(float).eps))
    except ValueError:  # one sign at both ends: no crossing of the full equations' mode here
        return x


def instability_boundary(sys, a, b, rtol):
    """A boundary of instability in [a, b]: Brent's method on the indicator, then the crossing itself.

    The indicator changes sign where ``max Re(lambda) = GROWTH_TOL max |lambda|``, a threshold
    set by the fastest mode; where one damped mode crosses the imaginary axis that is a
    shift of about ``GROWTH_TOL max|lambda| / (d sigma / d Omega)``.  The crossing mode is then
    followed (the eigenvalue nearest it) and the zero of its own real part found by the secant
    method.  Only a clean crossing is polished: an oscillating mode well apart from every other
    eigenvalue (not a collision, where flutter or divergence starts and the real part grows like
    a square root), and only a move below 1e-4 relative is kept; else the indicator's root stands,
    except at a divergence, whose boundary is the root of det C(Omega) = 0 next to it.
    """
    x = boundary(growth_indicator(sys), a, b, rtol)
    lo, hi = min(a, b), max(a, b)
    # a divergence starts exactly where det C(Omega) = 0; just below it two eigenvalues near zero are nearly
    # defective and their round-off real parts can trip the indicator early (seen: 7e-5 relative on model 3
    # with a 10 rad/s bracket), so a divergence speed next to the indicator's root is the boundary
    near = [d for d in divergence_speeds(sys, lo, hi) if abs(d - x) <= 1e-3 * max(abs(x), 1.0)]
    if near:
        return float(min(near, key=lambda d: abs(d - x)))
    lam_x = np.linalg.eigvals(sys.state_matrix(x))
    target = lam_x[np.argmax(lam_x.real)]
    others = np.abs(lam_x - target)
    others = others[(others > 0) & (np.abs(lam_x - target.conjugate()) > 0)]
    if target.imag == 0 or (others.size and others.min() < 1e-3 * abs(target)):
        return x

    def sigma(w):
        lam = np.linalg.eigvals(sys.state_matrix(w))
        return float(lam[np.argmin(np.abs(lam - target))].real)

    w0, w1 = x, x - 1e-3 * (hi - lo)
    f0, f1 = float(target.real), sigma(w1)
    for _ in range(30):
        if f1 == f0:
            break
        w0, w1, f0 = w1, w1 - f1 * (w1 - w0) / (f1 - f0), f1
        if not (lo <= w1 <= hi and abs(w1 - x) <= 1e-4 * max(abs(x), 1.0)):
            return x
        f1 = sigma(w1)
        if abs(w1 - w0) <= rtol * max(abs(w1), 1.0):
            return float(w1)
    return x


def _is_gyroscopic(sys: LinearSystem) -> bool:
    if not isinstance(sys, LinearSystem):
        return False
    m = sys.mats
    zero = lambda x: not np.any(x)  # noqa: E731
    return (zero(m["D0"]) and zero(m["K1"]) and np.allclose(m["D1"], -m["D1"].T)
            and np.allclose(m["K0"], m["K0"].T) and np.allclose(m["K2"], m["K2"].T) and not sys.is_periodic)


def _chart_row(sys: LinearSystem, speeds: np.ndarray, structured: bool = True, stride: int = 8):
    """Unstable mask over ``speeds`` for one system (see the module notes).

    In the structured path, points whose count of negative eigenvalues of C is
    even and non-zero need eigenvalues.  They are computed on every ``stride``-th
    such point; a cell between two stable samples is declared stable without
    computing its interior only when no eigenvalue can have met another inside
    it: the sorted imaginary parts keep their order and every one moves less than
    half the smallest gap between neighbours.  Every other cell is computed point
    by point (batched).  Flutter (two eigenvalues colliding and leaving the
    imaginary axis) cannot start without such a meeting.
    """
    if not (structured and _is_gyroscopic(sys)):
        g, scale = growth_rate(sys, speeds)
        return growing(g, scale), g
    k0, k2 = sys.mats["K0"], sys.mats["K2"]
    mu = np.sort(scipy.linalg.eigh(k2, k0, eigvals_only=True))
    s = speeds**2
    thr = -1.0 / np.where(s > 0, s, np.inf)  # -1/s, and -0 (no mu below) at rest
    nneg = np.searchsorted(mu, thr, side="left")  # number of mu < -1/s (Sylvester's law of inertia)
    unstable = (nneg % 2) == 1
    need = np.flatnonzero((nneg > 0) & ~unstable)
    if need.size == 0:
        return unstable, None
    # runs of consecutive indices that need eigenvalues
    breaks = np.flatnonzero(np.diff(need) != 1) + 1
    samples: list[np.ndarray] = []
    cells: list[tuple[int, int]] = []
    for run in np.split(need, breaks):
        idx = np.unique(np.concatenate([run[::stride], run[-1:]]))
        samples.append(idx)
        cells.extend(zip(idx[:-1], idx[1:]))
    sampled = np.concatenate(samples)
    lam = np.linalg.eigvals(sys.state_matrix(speeds[sampled]))
    scale = np.maximum(np.abs(lam).max(axis=1), 1.0)
    bad = growing(lam.real.max(axis=1), scale)
    unstable[sampled] = bad
    im = np.sort(lam.imag, axis=1)
    pos = {int(i): k for k, i in enumerate(sampled)}
    fine = []
    for a, b in cells:
        if b - a < 2:
            continue
        ka, kb = pos[int(a)], pos[int(b)]
        if not (bad[ka] or bad[kb]):
            move = np.max(np.abs(im[ka] - im[kb]))
            gap = min(np.min(np.diff(im[ka])), np.min(np.diff(im[kb])))
            if move < 0.5 * gap:
                continue  # no meeting of eigenvalues inside: stable throughout
        fine.append(np.arange(a + 1, b))
    if fine:
        inner = np.concatenate(fine)
        g, sc = growth_rate(sys, speeds[inner])
        unstable[inner] = growing(g, sc)
    return unstable, None


def _chart_rest_frequencies(sys, normalized: bool) -> np.ndarray:
    """The natural frequencies at rest of a chart row (NaN where a coefficient table does not reach speed 0,
    which a normalised chart cannot do without).
    """
    try:
        return natural_frequencies(sys)
    except SpeedTableError as exc:
        if normalized:
            raise SpeedTableError(f"normalized: speeds in units of omega_1 at rest need the bearing coefficients "
                                  f"at speed 0 ({exc})") from None
        return np.array([np.nan])


def stability_chart(build, key: str, values, speeds, normalized: bool = False, structured: bool = True,
                    progress=None, method: str = "boundaries", reduce: bool | None = None) -> ChartResult:
    """Stability chart of a case parameter against speed.

    Parameters
    ----------
    build : callable
        ``build(value) -> Rotor`` (for example :func:`anisorotor.cases.files.case_builder`).
    key : str
        The parameter's name, for labels (e.g. ``"sections.flat.anisotropy"``).
    values : array_like
        Parameter values.
    speeds : array_like
        Speeds in rad/s, or in units of each value's omega_1 at rest with ``normalized``.
    structured : bool
        ``False``: every eigenvalue of every cell (batched), whatever ``method`` says.
    method : {"boundaries", "inertia", "eigen"}
        How the cells are found.  ``"boundaries"`` (default): from the chart's boundaries
        (:mod:`anisorotor.numerics.chart_boundaries`: divergence speeds from ``det C = 0``, flutter
        boundaries root-found on the row's grid and followed from one value to the next,
        eigenvalues only where the structure does not decide and a cell cannot be certified);
        the same cells as ``"eigen"``, the brute force kept for checks; ``"inertia"``: the
        inertia count of ``C`` for undamped gyroscopic systems (module notes) and sampled
        eigenvalues elsewhere.  Equations without a speed polynomial (coefficients tabulated
        over speed) take ``"eigen"``.
    reduce : bool, optional
        Each row on a modal basis with error control for its speeds
        (:func:`anisorotor.reduction.growth.growth_basis`); default: rows above
        :data:`~anisorotor.equations.reduction.REDUCE_ABOVE` states.

    Examples
    --------
    >>> import numpy as np
    >>> from anisorotor.cases.files import case_builder
    >>> build = case_builder("model3", "sections.flat.anisotropy")
    >>> ch = stability_chart(build, "mu_W", [0.2, 0.3], np.linspace(0.5, 1.5, 11), normalized=True)
    >>> ch.unstable.astype(int)
    array([[0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0],
           [0, 0, 0, 0, 0, 0, 1, 1, 1, 0, 0]])
    >>> ch.method
    'boundaries'
    """
    if method not in CHART_METHODS:
        raise ValueError(f"method: one of {', '.join(CHART_METHODS)}, got {method!r}")
    method = method if structured else "eigen"
    values = np.asarray(values, dtype=float)
    speeds = np.asarray(speeds, dtype=float)
    systems, w1, wn, basis = [], [], [], []
    for i, v in enumerate(values):
        sys = time_invariant_equations(build(v), speeds, "stability_chart")
        w = _chart_rest_frequencies(sys, normalized)
        red = growth_basis(sys, speeds * w[0] if normalized else speeds) if reduces(sys, reduce) else None
        sys = sys if red is None else red.equations
        basis.append(0 if red is None else red.basis)
        systems.append(sys)
        w1.append(w[0])
        wn.append(w)
        if progress is not None:
            progress(i + 1, values.size)
    rows, growth, used = _chart_cells(systems, speeds, np.array(w1) if normalized else np.ones(values.size),
                                      values, method)
    keep_growth = all(g is not None for g in growth)
    return ChartResult(key, values, speeds, np.array(rows), np.array(growth) if keep_growth else None,
                       np.array(w1), padded(wn) if wn else np.zeros((0, 0)), normalized,
                       "+".join(sorted(used)) or method, np.array(basis) if any(basis) else None)


def _chart_cells(systems, speeds, scale, values, method):
    """Unstable masks (and growth rates where every cell has one) of chart rows ``systems`` at
    ``speeds * scale[i]``, by ``method`` (see :func:`stability_chart`); the set of methods used.
    """
    rows, growth, used = [None] * len(systems), [None] * len(systems), set()
    fast = [i for i, sys in enumerate(systems) if method == "boundaries" and isinstance(sys, LinearSystem)
            and speeds.size and np.all(np.isfinite(speeds * scale[i]))]
    if fast:
        u, inv = np.unique(speeds, return_inverse=True)
        for i, row in zip(fast, chart_rows([systems[i] for i in fast], [u * scale[i] for i in fast], values[fast])):
            rows[i] = row.unstable[inv.ravel()]
        used.add("boundaries")
    for i, sys in enumerate(systems):
        if rows[i] is None:
            rows[i], growth[i] = _chart_row(sys, speeds * scale[i], method == "inertia")
            used.add("eigen" if growth[i] is not None else "inertia+eigen")
    return rows, growth, used
