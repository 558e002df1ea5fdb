"""simulate composed of pieces (anisorotor.timedomain.pieces): each piece refuses a bad value by its field
before anything is assembled, a keyword is given once, and a composed run does what its pieces say.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from anisorotor import load_case
from anisorotor.timedomain.pieces import RK4, ConstantSpeed, Dopri5, Limit, Newmark, RunUp, SaveAt, Torque
from anisorotor.timedomain.simulate import simulate


@pytest.mark.parametrize("make, message", [
    (lambda: ConstantSpeed(float("nan"), 1.0), "^speed: must be finite"),
    (lambda: ConstantSpeed(100.0, 0.0), "^duration: must be positive"),
    (lambda: RunUp(0.0, stop_speed=10.0), "^accel: must not be zero"),
    (lambda: RunUp(10.0), "^duration: give a duration or a stop speed"),
    (lambda: RunUp(-10.0, start_speed=5.0, stop_speed=50.0), "^stop_speed: an acceleration run must move towards it"),
    (lambda: Torque(float("inf"), duration=1.0), "^torque: must be finite"),
    (lambda: RK4(dt=-1e-4), "^dt: must be positive"),
    (lambda: RK4(points_per_period=True), "^points_per_period: must be a finite number"),
    (lambda: Dopri5(rtol=0.0), "^rtol: must be positive"),
    (lambda: Newmark(accuracy=float("nan")), "^accuracy: must be a finite number"),
    (lambda: SaveAt(max_records=1), "^max_records: must be a whole number of at least 2"),
    (lambda: Limit(amplitude=-1.0), "^limit: must be positive"),
])
def test_a_piece_refuses_a_bad_value_naming_its_field(make, message):
    with pytest.raises(ValueError, match=message):
        make()


def test_refusals_come_before_the_work():
    rotor = load_case("model1")
    t0 = time.perf_counter()
    with pytest.raises(ValueError, match="^speed: set by the pieces"):
        simulate(rotor, ConstantSpeed(50.0, 0.01), speed=60.0)
    with pytest.raises(ValueError, match="^solver: expected RK4 or Dopri5 or Newmark"):
        simulate(rotor, ConstantSpeed(50.0, 0.01), solver=SaveAt())
    with pytest.raises(ValueError, match="^solver: goes with an operation"):
        simulate(rotor, solver=RK4(), speed=50.0, duration=0.01)
    assert time.perf_counter() - t0 < 5.0  # nothing assembled, nothing compiled


def test_a_composed_run_up_reaches_its_stop_speed_and_keeps_what_saveat_asks():
    """Model 1 run up at 551 rad/s^2 to 60 rad/s (Fig. 2.19's acceleration): the speed record is the
    prescribed ramp, the full state is kept, records every 1 ms."""
    res = simulate(load_case("model1"), RunUp(accel=551.0, stop_speed=60.0), solver=RK4(),
                   saveat=SaveAt(dt=1e-3, state=True))
    assert res.status == ["reached stop speed"]
    assert res.state is not None
    t, w = np.asarray(res.time).reshape(-1), np.asarray(res.speed).reshape(-1)
    np.testing.assert_allclose(np.diff(t)[:-1], 1e-3, rtol=1e-9)
    np.testing.assert_allclose(w[:-1], 551.0 * t[:-1], rtol=1e-9, atol=1e-9)
