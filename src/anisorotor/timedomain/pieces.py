"""The pieces a simulation is composed of: how the rotor is driven (the operation), how the equations are
integrated (the solver), what is kept (:class:`SaveAt`) and when a run stops early (:class:`Limit`).

``simulate(model, operation, solver=..., saveat=..., events=...)`` takes one of each (solver, saveat and events
have defaults).  Each piece checks its own values when it is made, so a bad value is refused, naming its
field, before anything is assembled or compiled:

* operations: :class:`ConstantSpeed` (one speed or a batch), :class:`RunUp` (constant angular acceleration,
  seed Eq. 2.1), :class:`Torque` (a driving torque, the speed a state of its own);
* solvers: :class:`RK4` (the seed's fixed step), :class:`Dopri5` (adaptive Dormand-Prince 5(4)),
  :class:`Newmark` (average acceleration on the full sparse equations, steps doubled until the disk histories
  settle, :mod:`anisorotor.timedomain.implicit`).

Examples
--------
>>> RunUp(accel=551.0, stop_speed=60.0)
RunUp(accel=551.0, start_speed=0.0, stop_speed=60.0, duration=None)
>>> ConstantSpeed(speed=-1.0, duration=0.1)
Traceback (most recent call last):
...
ValueError: speed: must be finite and not negative, got -1.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ConstantSpeed", "RunUp", "Torque", "RK4", "Dopri5", "Newmark", "SaveAt", "Limit", "keywords"]


def _finite(value, name: str, *, positive: bool = False, nonzero: bool = False, optional: bool = False) -> None:
    if value is None and optional:
        return
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)) \
            or not math.isfinite(value):
        raise ValueError(f"{name}: must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise ValueError(f"{name}: must be positive, got {value!r}")
    if nonzero and value == 0:
        raise ValueError(f"{name}: must not be zero, got {value!r}")


def _speeds(value, name: str) -> None:
    x = np.atleast_1d(np.asarray(value, dtype=float))
    if x.size == 0 or not np.all(np.isfinite(x)) or np.any(x < 0):
        raise ValueError(f"{name}: must be finite and not negative, got {value!r}")


def _end(start_speed, stop_speed, duration) -> None:
    _speeds(start_speed, "start_speed")
    _finite(stop_speed, "stop_speed", optional=True)
    _finite(duration, "duration", positive=True, optional=True)
    if stop_speed is None and duration is None:
        raise ValueError("duration: give a duration or a stop speed")


@dataclass(frozen=True)
class ConstantSpeed:
    """Running at constant speed (rad/s; an array: a batch of runs together) for ``duration`` seconds."""

    speed: float | tuple
    duration: float

    def __post_init__(self):
        _speeds(self.speed, "speed")
        _finite(self.duration, "duration", positive=True)

    def keywords(self) -> dict:
        return {"speed": self.speed, "duration": self.duration}


@dataclass(frozen=True)
class RunUp:
    """A run-up (or run-down) at constant angular acceleration ``accel`` (rad/s^2, seed Eq. 2.1) from
    ``start_speed``, to ``stop_speed`` or for ``duration`` seconds (the earlier, where both are given).
    """

    accel: float
    start_speed: float = 0.0
    stop_speed: float | None = None
    duration: float | None = None

    def __post_init__(self):
        _finite(self.accel, "accel", nonzero=True)
        _end(self.start_speed, self.stop_speed, self.duration)
        if self.stop_speed is not None and (self.stop_speed - float(np.min(self.start_speed))) * self.accel <= 0:
            raise ValueError("stop_speed: an acceleration run must move towards it")

    def keywords(self) -> dict:
        return {"accel": self.accel, "start_speed": self.start_speed, "stop_speed": self.stop_speed,
                "duration": self.duration}


@dataclass(frozen=True)
class Torque:
    """A constant driving torque (N m; an array: a batch) from ``start_speed``; the speed is a state, driven by
    the torque against the rotor's inertia and its losses, to ``stop_speed`` or for ``duration`` seconds.
    """

    torque: float | tuple
    start_speed: float = 0.0
    stop_speed: float | None = None
    duration: float | None = None

    def __post_init__(self):
        t = np.atleast_1d(np.asarray(self.torque, dtype=float))
        if t.size == 0 or not np.all(np.isfinite(t)):
            raise ValueError(f"torque: must be finite, got {self.torque!r}")
        _end(self.start_speed, self.stop_speed, self.duration)

    def keywords(self) -> dict:
        return {"torque": self.torque, "start_speed": self.start_speed, "stop_speed": self.stop_speed,
                "duration": self.duration}


@dataclass(frozen=True)
class RK4:
    """The classical fixed-step Runge-Kutta method (the seed's): step ``dt`` (s), or ``points_per_period`` steps
    per period of the fastest mode.
    """

    dt: float | None = None
    points_per_period: float = 40.0

    def __post_init__(self):
        _finite(self.dt, "dt", positive=True, optional=True)
        _finite(self.points_per_period, "points_per_period", positive=True)

    def keywords(self) -> dict:
        return {"method": "rk4", "dt": self.dt, "points_per_period": self.points_per_period}


@dataclass(frozen=True)
class Dopri5:
    """Adaptive Dormand-Prince 5(4) with relative and absolute tolerances (None: the integrator's defaults) and
    an initial step ``dt``.
    """

    rtol: float | None = None
    atol: float | None = None
    dt: float | None = None

    def __post_init__(self):
        _finite(self.rtol, "rtol", positive=True, optional=True)
        _finite(self.atol, "atol", positive=True, optional=True)
        _finite(self.dt, "dt", positive=True, optional=True)

    def keywords(self) -> dict:
        return {"method": "dopri5", "rtol": self.rtol, "atol": self.atol, "dt": self.dt}


@dataclass(frozen=True)
class Newmark:
    """Newmark's average acceleration on the full sparse equations, its steps doubled until the disk histories
    change by at most ``accuracy`` (relative to their largest amplitude; None: the default).
    """

    accuracy: float | None = None

    def __post_init__(self):
        _finite(self.accuracy, "accuracy", positive=True, optional=True)

    def keywords(self) -> dict:
        return {"method": "newmark", "accuracy": self.accuracy}


@dataclass(frozen=True)
class SaveAt:
    """What a run keeps: records every ``dt`` seconds (None: every step, thinned to ``max_records``), and the
    full state (q, q') beside the disks' with ``state``.
    """

    dt: float | None = None
    max_records: int = 200_000
    state: bool = False

    def __post_init__(self):
        _finite(self.dt, "saveat.dt", positive=True, optional=True)
        if isinstance(self.max_records, bool) or not isinstance(self.max_records, int) or self.max_records < 2:
            raise ValueError(f"max_records: must be a whole number of at least 2, got {self.max_records!r}")
        if not isinstance(self.state, bool):
            raise ValueError(f"state: must be true or false, got {self.state!r}")

    def keywords(self) -> dict:
        return {"output_dt": self.dt, "max_records": self.max_records, "record": "state" if self.state else "disks"}


@dataclass(frozen=True)
class Limit:
    """A run stops as diverged where a disk's radial amplitude reaches ``amplitude`` (m); None: each disk's
    clearance (its safety bearing), or the integrator's divergence bound.
    """

    amplitude: float | None = None

    def __post_init__(self):
        _finite(self.amplitude, "limit", positive=True, optional=True)

    def keywords(self) -> dict:
        return {"limit": self.amplitude}


OPERATIONS = (ConstantSpeed, RunUp, Torque)
SOLVERS = (RK4, Dopri5, Newmark)


def keywords(operation, solver=None, saveat=None, events=None) -> dict:
    """The keywords of :func:`~anisorotor.timedomain.simulate.simulate` that the pieces set, each piece checked
    to be of its kind.

    Examples
    --------
    >>> keywords(ConstantSpeed(100.0, 0.5), RK4(dt=1e-4))
    {'speed': 100.0, 'duration': 0.5, 'method': 'rk4', 'dt': 0.0001, 'points_per_period': 40.0}
    """
    out: dict = {}
    for value, kinds, name in ((operation, OPERATIONS, "operation"), (solver, SOLVERS, "solver"),
                               (saveat, (SaveAt,), "saveat"), (events, (Limit,), "events")):
        if value is None and name != "operation":
            continue
        if not isinstance(value, kinds):
            raise ValueError(f"{name}: expected {' or '.join(k.__name__ for k in kinds)}, got {value!r}")
        out.update(value.keywords())
    return out
