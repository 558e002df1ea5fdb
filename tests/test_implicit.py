"""Newmark's average acceleration on the full sparse equations (anisorotor.timedomain.implicit,
simulate(method="newmark")):
against the package's explicit RK4 on the unreduced equations (an independent route: condensed dense
equations, packed kernels, a step of the fastest mode), at constant speed, in a run-up, on random rotors;
its estimate against its true error; the stops; the default above 100 states; the refusals."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anisorotor import load_case, simulate
from anisorotor.timedomain.implicit import FullModel


def _flatted(n, kz, ky, disk_at=(1, 2, 3), ecc=1e-5, damping=500.0):
    """A 1.5 m flatted distributed shaft on anisotropic damped bearings (benchmarks/large_periodic.py, smaller)."""
    from anisorotor import Disk, FlexibleBearing, Material, Rotor, ShaftElement
    from anisorotor.model.sections import FlattedCircle

    mat = Material(211e9, 7810.0, 81.2e9)
    els = [ShaftElement(1.5 / n, FlattedCircle(0.05, 0.04), 0.0, mat) for _ in range(n)]
    disks = [Disk(k * n // 4, 15.0, 0.25, 0.13, eccentricity=ecc) for k in disk_at]
    brg = [FlexibleBearing(node, kz, ky, damping, damping) for node in (0, n)]
    return Rotor(els, disks, brg, model={"shaft": "distributed", "shear": True, "rotary_inertia": True})


def _error(a, ref):
    """The largest deviation of ``a``'s disk histories from ``ref``'s at the sample times both hold (a stop's own
    last sample aside), relative to ``ref``'s largest amplitude."""
    s = min(a.time.shape[1], ref.time.shape[1])
    same = np.abs(a.time[0, :s] - ref.time[0, :s]) <= 1e-12
    s = int(np.argmin(same)) if not same.all() else s
    assert s > 0.9 * min(a.time.shape[1], ref.time.shape[1])
    x, y = np.concatenate([a.zeta, a.eta], -1), np.concatenate([ref.zeta, ref.eta], -1)
    return float(np.nanmax(np.abs(x[:, :s] - y[:, :s])) / np.nanmax(np.abs(y[:, :s])))


@pytest.mark.parametrize("accuracy", [1e-3, 1e-4])
def test_newmark_follows_rk4_within_its_accuracy_on_a_periodic_rotor(accuracy):
    """Anisotropic bearings (phase parts K0c2, K0s2), gravity and unbalance, the static start: the error against
    the unreduced RK4 is within the accuracy asked for, and below the estimate (about a third of it: second
    order, change ~ 3 e_fine)."""
    rotor = _flatted(8, 1e7, 2.5e7)
    kw = dict(speed=300.0, duration=2 * 2 * np.pi / 300.0, output_dt=4e-5)
    nm, rk = simulate(rotor, method="newmark", accuracy=accuracy, **kw), simulate(rotor, reduce=False, **kw)
    err, est = _error(nm, rk), float(nm.step_estimate[0])
    assert est <= accuracy and err <= accuracy and err < est
    assert nm.params["initial"] == rk.params["initial"] == "static" and nm.status == ["completed"]
    assert np.allclose(nm.peak_amplitude, rk.peak_amplitude, rtol=3 * accuracy)
    d = nm.to_dict()
    assert d["method"] == "newmark" and d["steps"] == nm.steps[0] and d["step_estimate"] == est and d["basis"] == 0
    assert int(nm.to_xarray()["steps"][0]) == nm.steps[0]


def test_newmark_run_up_and_time_invariant_rotor():
    """A run-up at constant acceleration (the speed terms D1, K1, K2 and K3, f3 changing every step) to a stop
    speed on isotropic bearings (time-invariant: the harmonic start), against the unreduced RK4."""
    rotor = _flatted(6, 2e7, 2e7)
    kw = dict(accel=4000.0, start_speed=100.0, stop_speed=400.0, output_dt=5e-5)
    nm, rk = simulate(rotor, method="newmark", accuracy=1e-4, **kw), simulate(rotor, reduce=False, **kw)
    assert nm.params["initial"] == rk.params["initial"] == "harmonic"
    assert nm.status == rk.status == ["reached stop speed"] and abs(nm.end_speed[0] - 400.0) < 1e-6
    m = nm.speed.shape[1] - 1  # RK4's last step may pass the stop speed; newmark's ends on the duration
    assert _error(nm, rk) <= 1e-4 and np.allclose(nm.speed[:, :m], rk.speed[:, :m])


@settings(max_examples=3, deadline=None, derandomize=True)
@given(st.floats(5e6, 5e7), st.floats(1.1, 3.0), st.floats(200.0, 400.0), st.floats(50.0, 2000.0))
def test_random_newmark_runs_meet_the_accuracy_asked_for(kz, ratio, speed, damping):
    rotor = _flatted(6, kz, kz * ratio, disk_at=(2,), damping=damping)
    kw = dict(speed=speed, duration=2 * np.pi / speed, output_dt=2e-5)
    nm = simulate(rotor, method="newmark", accuracy=1e-3, **kw)
    assert _error(nm, simulate(rotor, reduce=False, **kw)) <= 1e-3


def test_newmark_stops_where_a_disk_passes_the_limit():
    """A small limit: both integrators stop as diverged at about the same time (within two of newmark's steps
    and RK4's sampling)."""
    rotor = _flatted(6, 1e7, 2e7)
    kw = dict(speed=300.0, duration=0.05, limit=1e-3)  # the static start at 2.7e-4, the peak 1.4e-3
    nm, rk = simulate(rotor, method="newmark", **kw), simulate(rotor, reduce=False, **kw)
    assert nm.status == rk.status == ["diverged"]
    assert abs(nm.end_time[0] - rk.end_time[0]) <= 2 * nm.params["step"] + rk.params["step"]
    assert np.nanmax(nm.radial) > 1e-3 and 0.002 < nm.end_time[0] < 0.05


def test_newmark_is_the_default_above_100_states_and_rk4_reduced_stays_available():
    rotor = _flatted(14, 1e7, 2e7)
    assert 2 * FullModel(rotor).n > 100
    kw = dict(speed=300.0, duration=2 * np.pi / 300.0)
    auto, red = simulate(rotor, **kw), simulate(rotor, method="rk4", **kw)
    assert auto.params["method"] == "newmark" and auto.steps is not None and auto.basis == 0
    assert red.params["method"] == "rk4" and red.basis > 0 and red.steps is None
    assert simulate(rotor, reduce=False, duration=2e-4, speed=300.0).params["method"] == "rk4"
    small = simulate(load_case("model1"), speed=50.0, duration=0.01)
    assert small.params["method"] == "rk4" and small.steps is None


def test_newmark_refuses_what_it_does_not_integrate():
    rotor = _flatted(6, 1e7, 2e7)
    kw = dict(speed=300.0, duration=0.01, method="newmark")
    cases = [(dict(kw, speed=None, torque=1.0), "^torque: a driving torque"),
             (dict(kw, reduce=True), "^reduce: newmark"), (dict(kw, dt=1e-4), "^dt: "),
             (dict(kw, rtol=1e-6), "^rtol: "),
             (dict(kw, accuracy=0.0), "^accuracy: must be a positive"), (dict(kw, record="all"), "^record: ")]
    for extra, match in cases:
        with pytest.raises(ValueError, match=match):
            simulate(rotor, **extra)
    with pytest.raises(ValueError, match="^method: newmark integrates the full equations and needs mass"):
        simulate(load_case("model1"), **kw)  # a massless shaft
    with pytest.raises(ValueError, match=r"^method: newmark integrates the full equations, and the case asks"):
        simulate(load_case("model1", ['model.shaft="distributed"', "material.density=7800", "model.modes=4"]), **kw)
    with pytest.raises(ValueError, match="^method: newmark needs a rotor with disks"):
        from anisorotor.equations import as_equations

        simulate(as_equations(rotor, "rotating"), **kw)
    with pytest.raises(ValueError, match="^method: unknown integrator"):
        simulate(rotor, speed=300.0, duration=0.01, method="euler")
