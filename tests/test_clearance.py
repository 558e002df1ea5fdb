"""The stop limit belongs to the machine: a disk's safety-bearing clearance, carried by its case."""

from __future__ import annotations

import json

import numpy as np
import pytest

from anisorotor import load_case, save_case, simulate
from anisorotor.cli import main
from anisorotor.timedomain.simulate import DIVERGENCE_BOUND

HZ = 2 * np.pi


def test_model1_run_up_without_a_clearance_runs_to_its_end():
    """Fig. 2.19 at mu_W = 0.5 (the seed's damping): the resonance peak is far above the rig's 1.5 mm
    (about 150 eps here), and with no safety bearing in the case nothing cuts the run short."""
    rotor = load_case("model1", ["damping.internal_ratio=0.001", "damping.external_ratio=0.02",
                                 "sections.flat.anisotropy=0.5"])
    res = simulate(rotor, accel=551.0, stop_speed=330.6)
    assert res.status == ["reached stop speed"] and res.end_speed[0] == pytest.approx(330.6, rel=1e-6)
    assert res.peak_amplitude[0, 0] / rotor.disks[0].eccentricity > 100
    assert res.limits.tolist() == [DIVERGENCE_BOUND]


def test_rig_run_up_stops_at_its_safety_bearings():
    """The test rig's case carries the 1.5 mm clearance: its run-up at 4.71 rad/s^2 stops as diverged in
    the unstable range, between 57 and 60 Hz (Sec. 4.2), with no limit given; a limit given overrides it."""
    rig = load_case("test-rig")
    assert [d.clearance for d in rig.disks] == [1.5e-3, 1.5e-3]
    res = simulate(rig, accel=4.71, start_speed=50 * HZ, stop_speed=90 * HZ)
    assert res.status == ["diverged"] and 57.0 < res.end_speed[0] / HZ < 60.0
    assert res.peak_amplitude.max() == pytest.approx(1.5e-3, rel=0.05)
    free = simulate(rig, accel=4.71, start_speed=50 * HZ, stop_speed=90 * HZ, limit=0.1)
    assert free.end_speed[0] > res.end_speed[0]  # the override lets it grow past the clearance


def test_clearance_round_trip_and_bad_values(tmp_path, capsys):
    rig = load_case("test-rig")
    save_case(rig, tmp_path / "rig.toml")
    assert load_case(tmp_path / "rig.toml") == rig
    assert main(["check", "test-rig", "--set", "disks.0.clearance=-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "disks.0.clearance" in err


def test_cli_reports_the_bound_it_used(capsys):
    assert main(["simulate", "model1", "--accelerate", "551", "--to", "60", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["limit"] == DIVERGENCE_BOUND
    assert main(["simulate", "test-rig", "--speed", "10", "--duration", "0.01", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["limit"] == 1.5e-3
