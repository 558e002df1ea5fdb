"""What the two front ends, the command line and the web app, share: the checks on what a user asks for
(counts within bounds, finite speeds, a ``KEY=START:STOP:N`` range, the size of a chart), results written as
NetCDF or CSV, and results as plain JSON data.  The analyses themselves, the choice of a stability method
included, are the library's (:func:`anisorotor.analysis.stability.stability`); the front ends parse and call.

Both front ends call these, so that the same request gives the same numbers and the same refusal
(one line ``KEY: reason``; :class:`RequestError` is a ``ValueError``).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["RequestError", "finite_speed", "positive", "count", "write_dataset", "parse_vary", "check_chart_size",
           "plain", "MAX_CHART_POINTS", "MAX_SPEED", "check_table_range"]

#: the most (parameter value, speed) points of one stability chart: 1e7 eigenvalue problems already take
#: hours; a typo (an extra zero or two) must be refused, not run
MAX_CHART_POINTS = 10_000_000
#: the largest speed or frequency asked for, rad/s: far above any rotor's, and far below where the arithmetic
#: of the equations (speed squared times the largest values a case may hold) overflows
MAX_SPEED = 1e8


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
    anisorotor.cases.requests.RequestError: --speed: must be a finite number, got nan
    """
    _number(value, name)
    if not math.isfinite(value):
        raise RequestError(f"{name}: must be a finite number, got {value}")
    if value > MAX_SPEED:
        raise RequestError(f"{name}: must be at most 1e8 rad/s (far above any rotor's speed), got {value:g}")
    if value < 0 or (positive and value == 0):
        raise RequestError(f"{name}: must be {'positive' if positive else 'zero or positive'}, got {value}")
    return value


def _number(value, name: str) -> None:
    """Refuse what is not a real number (a string, a bool, None from a form): compared, it would raise
    Python's own TypeError ("'<' not supported between instances of 'str' and 'int'").
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise RequestError(f"{name}: must be a number, got {value!r}")


def positive(value, name: str) -> float:
    """``value`` when it is a finite positive number; else refused, naming ``name``."""
    if value is not None:
        _number(value, name)
    if value is None or not math.isfinite(value) or value <= 0:
        raise RequestError(f"{name}: must be a positive number, got {value}")
    return value


def count(value: int, name: str, lo: int, hi: int) -> int:
    """A count within [lo, hi] (the upper bound keeps a typo from filling the memory)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise RequestError(f"{name}: must be a whole number, got {value!r}")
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


def check_table_range(rotor, lo: float, hi: float, name: str) -> None:
    """Refuse speeds from ``lo`` to ``hi`` (rad/s) that leave a bearing's coefficient table: the tables are
    interpolated inside and never extrapolated, so such a request would fail at its first speed outside,
    perhaps after hours of work.  ``name``: the option or field refused, or ``"LO/HI"`` for a range (the one of
    the end outside is named).

    Examples
    --------
    >>> from anisorotor.cases.files import load_case
    >>> try:
    ...     check_table_range(load_case("journal-generator"), 100.0, 600.0, "--to")
    ... except RequestError as exc:
    ...     print(str(exc).split(" (")[0])
    --to: 600 rad/s is outside the coefficient table of the bearing at node 0
    """
    lo_name, _, hi_name = name.partition("/")
    for b in getattr(rotor, "bearings", ()):
        if getattr(b, "is_speed_dependent", False):
            a, z = b.speed_range
            for w, which in ((lo, lo_name), (hi, hi_name or lo_name)):
                if getattr(b, "kind", "") == "journal" and not w > 0:
                    raise RequestError(f"{which}: {w:g} rad/s: the journal bearing at node {b.node} has no oil "
                                       "film at rest, so no linearization there; start above 0 rad/s")
                if not a <= w <= z:
                    raise RequestError(f"{which}: {w:g} rad/s is outside the coefficient table of the bearing at node "
                                       f"{b.node} ({a:g} to {z:g} rad/s); the coefficients are not extrapolated")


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
