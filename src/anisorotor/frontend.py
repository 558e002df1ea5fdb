"""What the two front ends, the command line and the web app, share: the checks on what a user asks for
(counts within bounds, finite speeds, a ``KEY=START:STOP:N`` range, the size of a chart), the choice
between eigenvalues and Floquet, the stability scan and chart behind both, and results as plain JSON data.

Both front ends call these, so that the same request gives the same numbers and the same refusal
(one line ``KEY: reason``; :class:`RequestError` is a ``ValueError``).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["RequestError", "finite_speed", "positive", "count", "write_dataset", "parse_vary", "check_chart_size",
           "wants_floquet", "stability_scan", "chart", "plain", "DEFAULT_GRID", "MAX_CHART_POINTS",
           "rest_frequencies"]

#: scan points before refinement when none are given: eigenvalues are cheap, Floquet multipliers are not
DEFAULT_GRID = {"eigen": 2001, "floquet": 401}
#: the most (parameter value, speed) points of one stability chart: 1e7 eigenvalue problems already take
#: hours; a typo (an extra zero or two) must be refused, not run
MAX_CHART_POINTS = 10_000_000


class RequestError(ValueError):
    """A request outside what the package accepts; ``str(err)`` is one line ``KEY: reason``."""


def finite_speed(value: float, name: str, positive: bool = False, allow_zero: bool = True) -> float:
    """``value`` when it is finite and not negative (and not zero with ``positive``); else refused.

    Examples
    --------
    >>> finite_speed(3.0, "--speed")
    3.0
    >>> finite_speed(float("nan"), "--speed")
    Traceback (most recent call last):
    ...
    anisorotor.frontend.RequestError: --speed: must be a finite number, got nan
    """
    if not math.isfinite(value):
        raise RequestError(f"{name}: must be a finite number, got {value}")
    if value < 0 or (positive and value == 0):
        raise RequestError(f"{name}: must be {'positive' if positive else 'zero or positive'}, got {value}")
    return value


def positive(value, name: str) -> float:
    """``value`` when it is a finite positive number; else refused, naming ``name``."""
    if value is None or not math.isfinite(value) or value <= 0:
        raise RequestError(f"{name}: must be a positive number, got {value}")
    return value


def count(value: int, name: str, lo: int, hi: int) -> int:
    """A count within [lo, hi] (the upper bound keeps a typo from filling the memory)."""
    if not lo <= value <= hi:
        raise RequestError(f"{name}: must be between {lo} and {hi}, got {value}")
    return value


def parse_vary(text: str, name: str = "--vary"):
    """``KEY=START:STOP:N`` as (key, values): N values from START to STOP.

    Examples
    --------
    >>> parse_vary("sections.flat.anisotropy=0.1:0.3:3")
    ('sections.flat.anisotropy', array([0.1, 0.2, 0.3]))
    """
    key, sep, rng = text.partition("=")
    parts = rng.split(":")
    if not sep or not key or len(parts) != 3:
        raise RequestError(f"{name}: expected KEY=START:STOP:N, got {text!r}")
    try:
        start, stop, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise RequestError(f"{name}: expected numbers in START:STOP:N, got {rng!r}") from None
    if n < 1 or not (np.isfinite(start) and np.isfinite(stop)):
        raise RequestError(f"{name}: need finite START, STOP and N >= 1, got {rng!r}")
    return key.strip(), np.linspace(start, stop, n)


def check_chart_size(n_values: int, n_speeds: int, name: str) -> None:
    """Refuse a chart of more than :data:`MAX_CHART_POINTS` points, naming ``name``."""
    if n_values * n_speeds > MAX_CHART_POINTS:
        raise RequestError(f"{name}: {n_values} values x {n_speeds} speeds = {n_values * n_speeds:.3g} points, "
                           f"more than {MAX_CHART_POINTS:.0e}; use fewer values or speeds")


def wants_floquet(rotor, method: str) -> bool:
    """Whether ``method`` ("auto", "eigen", "floquet" or "hill") means the periodic route for this rotor
    (:func:`anisorotor.floquet.needs_floquet`: "auto" picks eigenvalues wherever a frame is time-invariant).
    """
    from .floquet import needs_floquet

    return needs_floquet(rotor, method)


def stability_scan(rotor, lo: float, hi: float, method: str = "auto", grid: int | None = None,
                   frame: str | None = None, progress=None, resolution: float | None = None,
                   reduce: bool | None = None):
    """Unstable speed intervals in [lo, hi] rad/s by eigenvalues, Floquet multipliers or Hill's method
    (``method``), on ``grid`` points (default :data:`DEFAULT_GRID`), the periodic scans refined to
    ``resolution`` (omega_1; default :data:`anisorotor.tongues.RESOLUTION`): what ``anisorotor stability``
    computes.  ``reduce``: the modal reduction of the Floquet scan (:func:`anisorotor.floquet.prepare`) or of
    the eigenvalue scan (:func:`anisorotor.growth_reduction.growth_basis`).
    """
    if wants_floquet(rotor, method):
        from .floquet import floquet_unstable_intervals
        from .tongues import RESOLUTION

        return floquet_unstable_intervals(rotor, lo, hi, progress=progress, n_grid=grid or DEFAULT_GRID["floquet"],
                                          frame=frame, resolution=resolution or RESOLUTION,
                                          method="hill" if method == "hill" else "monodromy", reduce=reduce)
    from .stability import unstable_intervals  # refuses a rotor periodic in both frames

    if progress is not None:
        progress(0, 1)
    res = unstable_intervals(rotor, lo, hi, n_grid=grid or DEFAULT_GRID["eigen"], frame=frame, reduce=reduce)
    if progress is not None:
        progress(1, 1)
    return res


def chart(build, key: str, values, speeds, normalized: bool = False, method: str = "auto", progress=None,
          resolution: float | None = None, reduce: bool | None = None):
    """Stability chart of ``key`` (``build(value) -> Rotor``) against speed: the periodic route (Floquet or
    Hill, rows refined to ``resolution``) as soon as one value's rotor has no time-invariant frame (a round
    shaft at mu_W = 0 has one), else eigenvalues.  ``reduce``: the rows' modal reduction (Floquet or
    eigenvalues; default: above 100 states).
    """
    if any(wants_floquet(build(v), method) for v in values):
        from .floquet import floquet_chart
        from .tongues import RESOLUTION

        return floquet_chart(build, key, values, speeds, normalized=normalized, progress=progress,
                             resolution=resolution or RESOLUTION, method="hill" if method == "hill" else "monodromy",
                             reduce=reduce)
    from .stability import stability_chart

    return stability_chart(build, key, values, speeds, normalized=normalized, progress=progress, reduce=reduce)


def write_dataset(ds, path) -> None:
    """Write an xarray Dataset as NetCDF (.nc, h5netcdf: scipy's NetCDF3 writer cannot write our datasets'
    attributes) or CSV (.csv).
    """
    from pathlib import Path

    path = Path(path)
    if path.suffix.lower() == ".nc":
        ds.to_netcdf(path, engine="h5netcdf")
    else:
        ds.to_dataframe().to_csv(path)


def plain(obj):
    """Plain JSON data: numpy scalars and arrays as Python numbers and lists, non-finite numbers as None.

    Examples
    --------
    >>> plain({"a": np.array([1.0, np.nan]), "b": np.int64(2)})
    {'a': [1.0, None], 'b': 2}
    """
    if isinstance(obj, dict):
        return {k: plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.ndarray):
        return plain(obj.tolist())
    return obj


def rest_frequencies(rotor) -> tuple[list[float], str]:
    """The natural frequencies at rest (rad/s) for a case summary, and a note where there are none:
    a bearing table that does not reach speed 0 has no coefficients at rest.
    """
    from .modal import natural_frequencies
    from .speed_table import SpeedTableError

    try:
        return [float(w) for w in natural_frequencies(rotor)], ""
    except SpeedTableError as exc:
        return [], f"no natural frequencies at rest: {exc}"
