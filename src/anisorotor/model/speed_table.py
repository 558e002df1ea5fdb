"""Coefficients tabulated over speed: oil-film bearings and seals.

A journal bearing's stiffness and damping change with speed (the Sommerfeld
number changes); bearing codes and ROSS give them as a table over speed.  A
:class:`SpeedTable` holds such a table and interpolates it **linearly in speed**
between its points (piecewise linear: monotone, no overshoot between points, and
exact at the points).  Outside the table it does not extrapolate: asking for a
speed below the first or above the last point is an error that names the table's
range, never a silent clamp.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["SpeedTable", "SpeedTableError"]


class SpeedTableError(ValueError):
    """A speed outside a coefficient table, or a table that cannot be built."""


@dataclass(frozen=True)
class SpeedTable:
    """Named coefficients tabulated at ascending speeds (rad/s), interpolated linearly.

    Parameters
    ----------
    speeds : tuple of float
        At least two, strictly ascending, finite, not negative.
    values : tuple of (name, tuple of float)
        Each coefficient's values at ``speeds`` (the same length).
    owner : str
        What the table belongs to, for messages (e.g. ``"the bearing at node 3"``).

    Examples
    --------
    >>> t = SpeedTable((100.0, 200.0), (("stiffness_zy", (1e5, 3e5)),))
    >>> t.at(150.0)
    {'stiffness_zy': 200000.0}
    >>> try:
    ...     t.at(250.0)
    ... except SpeedTableError as exc:
    ...     print(str(exc).split(";")[0])
    speed: 250 rad/s is outside the coefficient table of the part (100 to 200 rad/s)
    """

    speeds: tuple
    values: tuple
    owner: str = "the part"

    def __post_init__(self):
        sp = np.asarray(self.speeds, dtype=float)
        if sp.ndim != 1 or sp.size < 2:
            raise SpeedTableError(f"speeds: a coefficient table needs at least two speeds, got {list(self.speeds)}")
        if not np.all(np.isfinite(sp)) or np.any(sp < 0) or np.any(np.diff(sp) <= 0):
            raise SpeedTableError(f"speeds: must be finite, not negative and strictly ascending, got {sp.tolist()}")
        for name, vals in self.values:
            if len(vals) != sp.size:
                raise SpeedTableError(f"{name}: the table has {len(vals)} values but 'speeds' has {sp.size}; "
                                      "every tabulated coefficient needs one value per speed")
            if not all(math.isfinite(v) for v in vals):
                raise SpeedTableError(f"{name}: every tabulated value must be finite, got {list(vals)}")

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(name for name, _ in self.values)

    @property
    def range(self) -> tuple[float, float]:
        return float(self.speeds[0]), float(self.speeds[-1])

    def column(self, name: str) -> np.ndarray:
        """The tabulated values of one coefficient."""
        return np.asarray(dict(self.values)[name], dtype=float)

    def check(self, speed: float) -> float:
        """``speed`` as a float, or a :class:`SpeedTableError` if it is outside the table."""
        w = float(speed)
        lo, hi = self.range
        if not (math.isfinite(w) and lo <= w <= hi):
            raise SpeedTableError(f"speed: {w:g} rad/s is outside the coefficient table of {self.owner} "
                                  f"({lo:g} to {hi:g} rad/s); the coefficients are interpolated linearly inside "
                                  "the table and not extrapolated")
        return w

    def at(self, speed: float) -> dict[str, float]:
        """Every coefficient at ``speed`` (linear interpolation between the two neighbouring points)."""
        w = self.check(speed)
        sp = np.asarray(self.speeds, dtype=float)
        return {name: float(np.interp(w, sp, np.asarray(vals, dtype=float))) for name, vals in self.values}
