"""A rub against ROSS's ``Rubbing`` fault: the same round rotor, the same contact, two codes.

ROSS 2.3's rubbing (``ross.Rubbing``, ROSS's own Newmark on its Timoshenko FE model, from rest) and
anisorotor's stator contact (the rotor imported by :func:`anisorotor.from_ross`, Dormand-Prince) at a
constant speed where the disk's unbalance orbit (59.5 um) is larger than the clearance (25 um): a forward
synchronous full rub.  The two contact laws are alike only with the contact's damping and friction off: ROSS
damps the node's whole velocity (a tangential drag too) and turns its friction in a fixed direction of the
fixed frame, not against the sliding (docs/contacts.md), so the comparison is of the spring alone.

ROSS computes the contact force from the previous step's state: its penetration has an error of first order
in the step (6.6e-4 relative at 2e-5 s, measured against 1e-5 and 5e-6 s).  The test runs ROSS at two steps
and compares anisorotor with their extrapolation ``2 f(h) - f(2 h)``, to 1e-4, and with each run within the
first-order error it shows.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from anisorotor import Contact, from_ross, simulate

rs = pytest.importorskip("ross")

SPEED = 250.0  # rad/s, 0.89 of the first critical speed
CLEARANCE, STIFFNESS = 2.5e-5, 5e6
UNBALANCE, MASS = 2e-4, 10.0  # kg m on the disk of 10 kg: eps = 20 um
DURATION = 1.5  # s from rest: the transient decays by e^-15 (log. decrement 0.227 at 281 rad/s)


def _ross_rotor():
    steel = rs.Material(name="steel_rub_check", rho=7810.0, E=2.11e11, G_s=8.12e10)
    shaft = [rs.ShaftElement(0.1, 0.0, 0.03, material=steel) for _ in range(6)]
    disk = rs.DiskElement(n=3, m=MASS, Id=0.025, Ip=0.05)
    bearings = [rs.BearingElement(n=n, kxx=1e6, kyy=1e6, cxx=500.0, cyy=500.0) for n in (0, 6)]
    return rs.Rotor(shaft, [disk], bearings)


def _steady_penetration(t, r):
    """Mean of ``r - clearance`` over the last 10 revolutions."""
    sel = t >= t[-1] - 10 * 2 * np.pi / SPEED
    return float(np.mean(r[sel] - CLEARANCE))


def _ross_penetration(rotor, dt):
    t = np.arange(0.0, DURATION + dt / 2, dt)
    res = rotor.run_rubbing(n=3, distance=CLEARANCE, contact_stiffness=STIFFNESS, contact_damping=0.0,
                            friction_coeff=0.0, node=[3], unbalance_magnitude=[UNBALANCE], unbalance_phase=[0.0],
                            speed=SPEED, t=t)
    x, y = res.yout[:, 6 * 3], res.yout[:, 6 * 3 + 1]
    return _steady_penetration(t, np.hypot(x, y))


def test_a_full_rub_penetrates_as_far_as_in_ross():
    ross_rotor = _ross_rotor()
    rotor = from_ross(ross_rotor)
    disk = replace(rotor.disks[0], eccentricity=UNBALANCE / MASS, eccentricity_angle=0.0)
    rotor = replace(rotor, gravity=0.0, disks=[disk],  # ROSS's run has no gravity
                    contacts=[Contact(node=3, clearance=CLEARANCE, stiffness=STIFFNESS)])
    res = simulate(rotor, speed=SPEED, duration=DURATION, initial="rest", method="dopri5")
    assert res.status == ["completed"]
    ok = np.isfinite(res.time[0])
    r = res.radial[0, ok, 0]
    ours = _steady_penetration(res.time[0, ok], r)
    sel = res.time[0, ok] >= res.time[0, ok][-1] - 10 * 2 * np.pi / SPEED
    assert np.ptp(r[sel]) < 1e-3 * ours  # a synchronous full rub: a circle in the fixed frame
    assert len(res.contacts[0]) == 1  # touching throughout, once it first touched

    coarse, fine = _ross_penetration(ross_rotor, 4e-5), _ross_penetration(ross_rotor, 2e-5)
    converged = 2.0 * fine - coarse  # ROSS's error is of first order in its step
    assert ours == pytest.approx(converged, rel=1e-4)
    assert abs(fine - ours) < 1.2 * abs(coarse - fine)  # ROSS's run as far off as its own step makes it
