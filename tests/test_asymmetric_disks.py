"""Asymmetric disks (a two-bladed rotor): every analysis, both frames, and the closed-form band."""

import numpy as np
import pytest

from anisorotor import load_case
from anisorotor.equations import equations
from anisorotor.analysis.floquet import floquet
from anisorotor.analysis.modal import campbell, modal
from anisorotor.report.sec_machines import two_bladed_band
from anisorotor.timedomain.simulate import simulate
from anisorotor.analysis.eigen_stability import unstable_intervals



def _band_closed_form(disk):
    """The closed form from the overhung beam's flexibility coefficients (derived in its docstring)."""
    return two_bladed_band(disk, load_case("two-bladed").elements[0])


def test_two_bladed_band_is_the_closed_form():
    r = load_case("two-bladed")
    lo, hi = _band_closed_form(r.disks[0])
    res = unstable_intervals(r, 0.0, 2000.0)
    assert len(res.unstable) == 1
    np.testing.assert_allclose(res.unstable[0], [lo, hi], rtol=1e-8)


def test_two_bladed_time_invariant_frames():
    r = load_case("two-bladed")
    assert not equations(r, "rotating").is_periodic and equations(r, "fixed").is_periodic
    # three blades or more make the disk round again: time-invariant in both frames
    r3 = load_case("two-bladed", ["disks.0.blades.count=3"])
    assert not equations(r3, "fixed").is_periodic


@pytest.mark.parametrize("speed", [500.0, 900.0, 1600.0])
def test_rotating_eigenvalues_equal_fixed_frame_floquet(speed):
    """|mu| = exp(Re(lambda) pi / Omega) for the asymmetric disk (damped, so the moduli are distinct)."""
    r = load_case("two-bladed", ["damping.external_coefficient=20"])
    lam = modal(r, speed, frame="rotating").eigenvalues
    mu = np.sort(np.abs(floquet(r, speed, frame="fixed").multipliers))
    np.testing.assert_allclose(mu, np.sort(np.exp(lam.real * np.pi / speed)), rtol=1e-6)


def test_asymmetric_disk_on_anisotropic_bearings_both_frames_floquet():
    """Periodic in both frames: the two frames' Floquet spectral radii and moduli agree."""
    over = ["bearings.0.kind=flexible", "bearings.0.stiffness_z=3e7", "bearings.0.stiffness_y=1.5e7",
            "bearings.0.damping_z=200", "bearings.0.damping_y=100", "bearings.0.mass=1.0",
            "damping.external_coefficient=20"]
    r = load_case("two-bladed", over)
    assert equations(r, "rotating").is_periodic and equations(r, "fixed").is_periodic
    for w in (400.0, 1000.0):
        a = np.sort(np.abs(floquet(r, w, frame="rotating").multipliers))
        b = np.sort(np.abs(floquet(r, w, frame="fixed").multipliers))
        np.testing.assert_allclose(a, b, rtol=1e-6)


def test_every_analysis_accepts_the_asymmetric_disk():
    r = load_case("two-bladed", ["damping.external_coefficient=20", "disks.0.eccentricity=1e-5"])
    c = campbell(r, np.linspace(0.0, 1500.0, 16))
    assert c.eigenvalues.shape[0] == 16 and np.all(np.isfinite(c.log_decrements[1:]) | (c.whirl_speeds[1:] == 0))
    inside = 0.5 * sum(_band_closed_form(r.disks[0]))
    assert floquet(r, inside, frame="fixed").classification == "unstable"
    # the time response grows inside the band and stays bounded below it
    grow = simulate(r, speed=inside, duration=0.3, limit=1e3)
    calm = simulate(r, speed=300.0, duration=0.3, limit=1e3)
    amp = lambda res: np.abs(res.to_xarray()["zeta"]).max().item()  # noqa: E731
    assert amp(grow) > 10 * amp(calm)
