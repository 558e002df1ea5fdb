"""Stability over speed, one entry point for every method: :func:`stability` (the unstable speed intervals of a
rotor) and :func:`chart` (a case parameter against speed).

The method is a name or a method object carrying its own options, validated when it is made:

* :class:`EigenMethod` (``"eigen"``): eigenvalues of time-invariant equations (seed Sec. 2.9.1;
  :mod:`anisorotor.analysis.eigen_stability`);
* :class:`FloquetMethod` (``"floquet"``): Floquet multipliers from the monodromy matrix (seed Sec. 2.9.2;
  :mod:`anisorotor.analysis.floquet`);
* :class:`HillMethod` (``"hill"``): the same multipliers from Hill's infinite determinant
  (:mod:`anisorotor.analysis.hill`);
* ``"auto"``: eigenvalues wherever the rotor has a frame in which its equations are time-invariant, else
  Floquet multipliers (:func:`periodic_route`).

Both functions return the same result types for every method (:class:`StabilityResult`, :class:`ChartResult`),
so a front end parses its options into a method and calls one function.

Examples
--------
>>> from anisorotor import load_case
>>> res = stability(load_case("model3"), 0.0, 400.0)
>>> res.method, [(round(a, 2), round(b, 2)) for a, b in res.unstable]
('eigen', [(105.95, 138.25)])
>>> stability(load_case("model3"), 0.0, 400.0, method=FloquetMethod(grid=2))
Traceback (most recent call last):
...
ValueError: grid: need at least 3 speeds, got 2
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import ClassVar

from anisorotor.analysis.eigen_stability import CHART_METHODS, stability_chart, unstable_intervals
from anisorotor.analysis.floquet import (CHART_ACCURACY, INTERVAL_ACCURACY, TOL, floquet_chart,
                                         floquet_unstable_intervals, needs_floquet)
from anisorotor.analysis.stability_results import ChartResult, StabilityResult
from anisorotor.analysis.tongues import RESOLUTION

__all__ = ["stability", "chart", "EigenMethod", "FloquetMethod", "HillMethod", "METHODS", "as_method",
           "periodic_route", "StabilityResult", "ChartResult"]

#: the method names :func:`stability` and :func:`chart` take (or a method object)
METHODS = ("auto", "eigen", "floquet", "hill")


def _check_grid(grid: int) -> None:
    if isinstance(grid, bool) or not isinstance(grid, int) or grid < 3:
        raise ValueError(f"grid: need at least 3 speeds, got {grid!r}")


def _check_positive(value, name: str) -> None:
    if value is not None and (isinstance(value, bool) or not math.isfinite(value) or value <= 0):
        raise ValueError(f"{name}: must be a positive number, got {value!r}")


@dataclass(frozen=True)
class EigenMethod:
    """Stability from the eigenvalues of time-invariant equations.

    Parameters
    ----------
    grid : int
        Speeds of the scan before its boundaries are root-found (the divergence speeds are added to it).
    rtol : float
        Relative accuracy of each boundary.
    reduce : bool or None
        Scan on a modal basis with error control (:func:`anisorotor.reduction.growth.growth_basis`);
        None: above :data:`~anisorotor.equations.reduction.REDUCE_ABOVE` states.
    chart_cells : str
        How :func:`chart` finds its cells (:data:`~anisorotor.analysis.eigen_stability.CHART_METHODS`).
    """

    grid: int = 2001
    rtol: float = 1e-10
    reduce: bool | None = None
    chart_cells: str = "boundaries"
    name: ClassVar[str] = "eigen"

    def __post_init__(self):
        _check_grid(self.grid)
        _check_positive(self.rtol, "rtol")
        if self.chart_cells not in CHART_METHODS:
            raise ValueError(f"chart_cells: expected one of {', '.join(CHART_METHODS)}, got {self.chart_cells!r}")

    def intervals(self, model, lo: float, hi: float, frame: str | None, progress) -> StabilityResult:
        if progress is not None:
            progress(0, 1)
        res = unstable_intervals(model, lo, hi, n_grid=self.grid, rtol=self.rtol, frame=frame, reduce=self.reduce)
        if progress is not None:
            progress(1, 1)
        return res

    def chart(self, build, key: str, values, speeds, normalized: bool, progress) -> ChartResult:
        return stability_chart(build, key, values, speeds, normalized=normalized, method=self.chart_cells,
                               progress=progress, reduce=self.reduce)


@dataclass(frozen=True)
class FloquetMethod:
    """Stability from the Floquet multipliers of periodic equations (the monodromy matrix, batched Magnus steps).

    Parameters
    ----------
    grid : int
        Speeds of the scan before it is refined where the multiplier structure changes.
    resolution : float or None
        Width (omega_1, the first natural frequency at rest) down to which the scan is refined: no stable gap
        or unstable region wider than it is missed.  None, for a chart only: its rows are not refined (each
        reports the widest cell of its grid that may hide a change, what the grid alone guarantees).
    accuracy : float or None
        Accuracy of the multipliers (the steps per period are calibrated to it); None: the default of the
        quantity asked for, :data:`~anisorotor.analysis.floquet.INTERVAL_ACCURACY` for intervals,
        :data:`~anisorotor.analysis.floquet.CHART_ACCURACY` for a chart's cells.
    tolerance : float
        Unstable where the spectral radius exceeds ``1 + tolerance``.
    rtol : float
        Relative accuracy of each boundary (root finding on ``rho - 1 - tolerance``).
    steps : int or None
        Steps per period, fixed (None: from ``accuracy``).
    reduce : bool or None
        Floquet multipliers on a modal basis sized to the accuracy (:func:`anisorotor.analysis.floquet.prepare`);
        None: above :data:`~anisorotor.equations.reduction.REDUCE_ABOVE` states.
    """

    grid: int = 401
    resolution: float | None = RESOLUTION
    accuracy: float | None = None
    tolerance: float = TOL
    rtol: float = 1e-6
    steps: int | None = None
    reduce: bool | None = None
    name: ClassVar[str] = "floquet"
    multipliers: ClassVar[str] = "monodromy"

    def __post_init__(self):
        _check_grid(self.grid)
        for name in ("resolution", "accuracy", "tolerance", "rtol"):
            _check_positive(getattr(self, name), name)
        if self.steps is not None and (isinstance(self.steps, bool) or not isinstance(self.steps, int)
                                       or self.steps < 1):
            raise ValueError(f"steps: must be a positive whole number, got {self.steps!r}")

    def _accuracy(self, default: float) -> float:
        return default if self.accuracy is None else self.accuracy

    def intervals(self, model, lo: float, hi: float, frame: str | None, progress) -> StabilityResult:
        return floquet_unstable_intervals(model, lo, hi, progress=progress, n_grid=self.grid, frame=frame,
                                          steps=self.steps, tol=self.tolerance, rtol=self.rtol,
                                          resolution=self.resolution, method=self.multipliers, reduce=self.reduce,
                                          accuracy=self._accuracy(INTERVAL_ACCURACY))

    def chart(self, build, key: str, values, speeds, normalized: bool, progress) -> ChartResult:
        return floquet_chart(build, key, values, speeds, normalized=normalized, progress=progress,
                             steps=self.steps, tol=self.tolerance, resolution=self.resolution,
                             method=self.multipliers, reduce=self.reduce, accuracy=self._accuracy(CHART_ACCURACY))


@dataclass(frozen=True)
class HillMethod(FloquetMethod):
    """Stability from the Floquet multipliers of Hill's method (:mod:`anisorotor.analysis.hill`): the options of
    :class:`FloquetMethod`; ``reduce`` must stay None (Hill's eigenproblem is not reduced).
    """

    name: ClassVar[str] = "hill"
    multipliers: ClassVar[str] = "hill"

    def __post_init__(self):
        super().__post_init__()
        if self.reduce is not None:
            raise ValueError("reduce: Hill's method does not reduce; the Floquet and eigenvalue scans do")


_BY_NAME = {"eigen": EigenMethod, "floquet": FloquetMethod, "hill": HillMethod}
Method = EigenMethod | FloquetMethod


def periodic_route(rotors) -> bool:
    """Whether ``"auto"`` takes the periodic route for these rotors: one of them has no frame in which its
    equations are time-invariant (:func:`anisorotor.analysis.floquet.needs_floquet`).
    """
    return any(needs_floquet(r, "auto") for r in rotors)


def _options(cls) -> set[str]:
    return {f.name for f in fields(cls)}


def as_method(method, rotors=(), **options) -> Method:
    """The method object for ``method`` (a name of :data:`METHODS` or a method object), with ``options`` for a
    name; ``"auto"`` resolved for ``rotors`` (:func:`periodic_route`). An option the chosen method does not
    take is refused, naming it.

    Examples
    --------
    >>> as_method("hill", resolution=1e-3)
    HillMethod(grid=401, resolution=0.001, accuracy=None, tolerance=1e-06, rtol=1e-06, steps=None, reduce=None)
    >>> as_method("eigen", resolution=1e-3)
    Traceback (most recent call last):
    ...
    ValueError: resolution: only the Floquet and Hill methods take it, not eigen
    """
    if isinstance(method, (EigenMethod, FloquetMethod)):
        if options:
            raise ValueError(f"{next(iter(options))}: give it to the method object, not beside it")
        return method
    if method not in METHODS:
        raise ValueError(f"method: expected {', '.join(METHODS)} or a method object, got {method!r}")
    if method == "auto":
        method = "floquet" if periodic_route(rotors) else "eigen"
    cls = _BY_NAME[method]
    given = {k: v for k, v in options.items() if v is not None}
    for key in given:
        if key not in _options(cls):
            takers = [c.name for c in (FloquetMethod, HillMethod, EigenMethod) if key in _options(c)]
            who = " and ".join(n.capitalize() if n != "eigen" else "eigenvalue" for n in takers)
            raise ValueError(f"{key}: only the {who} methods take it, not {method}" if takers
                             else f"{key}: no stability method takes this option")
    return cls(**given)


#: the options each use of a method leaves unused: given, they are refused rather than ignored
_UNUSED = {"intervals": {"chart_cells": "only a chart finds cells (chart)"},
           "chart": {"grid": "a chart's speeds are given (speeds); grid is a scan's",
                     "rtol": "a chart's cells are not root-found; rtol is a scan's"}}


def _refuse_unused(m: Method, use: str) -> None:
    for name, why in _UNUSED[use].items():
        f = next((f for f in fields(m) if f.name == name), None)
        if f is not None and getattr(m, name) != f.default:
            raise ValueError(f"{name}: {why}")


def _check_range(lo: float, hi: float) -> None:
    if not (math.isfinite(lo) and math.isfinite(hi) and 0.0 <= lo < hi):
        raise ValueError(f"speed range: need 0 <= from < to, got [{lo}, {hi}]")


def stability(model, lo: float, hi: float, method="auto", *, frame: str | None = None, progress=None,
              **options) -> StabilityResult:
    """The speed intervals in [lo, hi] (rad/s) where ``model`` (a rotor or its equations) is unstable.

    Parameters
    ----------
    model : Rotor or equations
        What to scan.
    lo, hi : float
        The speed range (rad/s), ``0 <= lo < hi``.
    method : str or method object
        ``"auto"``, ``"eigen"``, ``"floquet"``, ``"hill"`` or an :class:`EigenMethod`, :class:`FloquetMethod`
        or :class:`HillMethod` with its options.
    frame : str or None
        The frame of the equations (None: the rotor's default).
    progress : callable or None
        ``progress(done, total)`` as the scan goes.
    **options
        With a method name: the method's options (``grid``, ``resolution``, ``reduce``, ...); None means the
        default. An option the method does not take is refused.

    Returns
    -------
    StabilityResult
        The intervals, their onset, the method, and the scan's and reduction's reports.

    Examples
    --------
    The periodic rotor flexible3-mu03 (seed Fig. 2.16), its first tongues by Floquet and by Hill:

    >>> from anisorotor import load_case
    >>> rotor = load_case("flexible3-mu03")
    >>> fl = stability(rotor, 85.0, 100.0, grid=21)
    >>> hl = stability(rotor, 85.0, 100.0, "hill", grid=21)
    >>> fl.method, hl.method, len(fl.unstable) == len(hl.unstable)
    ('floquet', 'hill', True)
    """
    _check_range(lo, hi)
    m = as_method(method, (model,) if method == "auto" else (), **options)
    _refuse_unused(m, "intervals")
    return m.intervals(model, float(lo), float(hi), frame, progress)


def chart(build, key: str, values, speeds, method="auto", *, normalized: bool = False, progress=None,
          **options) -> ChartResult:
    """The stability chart of a case parameter ``key`` against speed.

    Parameters
    ----------
    build : callable
        ``build(value) -> Rotor`` for each of ``values``.
    key : str
        The parameter's name (the chart's label).
    values, speeds : array_like
        The parameter values and the speeds (rad/s, or omega_1 with ``normalized``).
    method : str or method object
        As :func:`stability`; ``"auto"`` takes the periodic route as soon as one value's rotor has no
        time-invariant frame (a round shaft has one).
    normalized : bool
        Speeds in units of each value's omega_1, the first natural frequency at rest.
    progress : callable or None
        ``progress(done, total)`` as the rows go.
    **options
        The method's options with a method name, as in :func:`stability`.

    Returns
    -------
    ChartResult
        ``FloquetChartResult`` for the periodic methods.
    """
    m = as_method(method, (build(v) for v in values) if method == "auto" else (), **options)
    _refuse_unused(m, "chart")
    return m.chart(build, key, values, speeds, normalized, progress)
