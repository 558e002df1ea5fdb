"""Nonlinear periodic orbits (anisorotor.analysis.periodic_orbits) against independent routes.

- without contact, the harmonic balance is the linear harmonic response of the time integration's start;
- an intermittent rub under gravity: the orbit is the one a long time integration settles into;
- a rub response curve (the Jeffcott rotor of model 1, round shaft, no gravity) folds twice; Floquet says its
  middle branch is unstable, and time integrations started beside each of the three orbits at one speed
  stay on the outer two and leave the middle one, each way to the orbit on its side: the jump.
"""

from __future__ import annotations

import numpy as np
import pytest

from anisorotor import load_case, natural_frequencies, simulate
from anisorotor.analysis.periodic_orbits import _dbasis, orbit_branch, periodic_orbit
from anisorotor.timedomain.simulate import compile_model, harmonic_response


def _jeffcott(gravity: bool):
    """The built-in jeffcott-rub (model 1 with a round shaft, D_a = 0.05, a contact at the disk: clearance
    3 eps, twice the shaft's stiffness, friction 0.05 on a 10 mm journal), with or without gravity.
    """
    rotor = load_case("jeffcott-rub", ["gravity=9.81"] if gravity else [])
    w1 = float(natural_frequencies(rotor)[0])
    return rotor, w1, rotor.disks[0].eccentricity


def _start(orbit, phase=0.0, scale=1.0):
    """The state (q, q') on ``orbit`` at ``phase``, its displacement scaled by ``scale``."""
    q = orbit.at([phase])[0] * scale
    v = orbit.speed * (_dbasis(np.array([phase]), orbit.harmonics) @ orbit.coefficients)[0] * scale
    return np.r_[q, v]


def test_without_contact_the_orbit_is_the_linear_harmonic_response():
    rig = load_case("test-rig-contact")
    orbit = periodic_orbit(rig, 150.0, harmonics=3)  # far below the unstable band: 0.3 mm off the stator
    assert orbit.residual < 1e-12 and orbit.stable
    lin = harmonic_response(compile_model(rig), 150.0)
    n = len(orbit.dofs)
    for phase in np.linspace(0.0, 2 * np.pi, 7):
        np.testing.assert_allclose(orbit.at([phase])[0], lin.state(phase)[:n], rtol=1e-10, atol=1e-16)


def test_an_intermittent_rub_orbit_is_where_a_long_integration_settles():
    """At the first critical speed the orbit around the static sag (2.5 eps) touches the stator (3 eps) at its
    bottom once a revolution: a non-smooth force, its harmonics converging slowly.
    """
    rotor, w1, e = _jeffcott(gravity=True)
    orbit = periodic_orbit(rotor, w1, harmonics=24)
    assert orbit.stable
    radial = orbit.radial(1)
    assert radial.max() > 3 * e > radial.min()  # in contact over part of the revolution only
    res = simulate(rotor, speed=w1, duration=1.5, method="dopri5")  # from the linear orbit, 12 decay times
    assert res.contacts[0]
    ok = np.isfinite(res.time[0])
    last = res.time[0, ok] >= res.time[0, ok][-1] - 2 * np.pi / w1
    phases = res.angle[0, ok][last]
    sim = np.column_stack([res.zeta[0, ok, 0][last], res.eta[0, ok, 0][last]])
    q = orbit.at(phases)
    hb = q[:, [orbit.dofs.index((1, "zeta")), orbit.dofs.index((1, "eta"))]]
    assert np.max(np.abs(sim - hb)) < 2e-4 * np.max(np.abs(hb))


@pytest.fixture(scope="module")
def rub_curve():
    rotor, w1, e = _jeffcott(gravity=False)
    return rotor, w1, e, orbit_branch(rotor, 0.5 * w1, 2.0 * w1, harmonics=1, step=0.1, max_step=0.2)


def test_a_rub_response_curve_folds_and_its_middle_branch_is_unstable(rub_curve):
    rotor, w1, e, branch = rub_curve
    assert len(branch.folds) == 2
    top, bottom = branch.folds
    w = branch.speeds
    assert w[top] > w[bottom] > w1  # the curve leans to higher speeds: the contact stiffens the rotor
    peak = branch.peak[:, 0]
    assert peak[top] > 3 * e and peak[bottom] == pytest.approx(3 * e, rel=1e-3)  # the lower fold: grazing
    stable = branch.stable
    assert stable[:top].all() and not stable[top + 1:bottom].any() and stable[bottom + 2:].all()
    # a real multiplier crosses +1 at each fold (a saddle-node): the largest one is real past the upper fold
    mu = branch.orbits[top + 2].multipliers
    big = mu[np.argmax(np.abs(mu))]
    assert abs(big.imag) < 1e-9 and big.real > 1


def test_time_integrations_stay_on_the_stable_orbits_and_leave_the_unstable_one(rub_curve):
    """Floquet against time integration at a speed between the folds, where three orbits coexist."""
    rotor, w1, e, branch = rub_curve
    w = 0.5 * (branch.speeds[branch.folds[0]] + branch.speeds[branch.folds[1]])
    orbits = []
    for part in (slice(0, branch.folds[0] + 1), slice(branch.folds[0], branch.folds[1] + 1),
                 slice(branch.folds[1], None)):
        sub = branch.orbits[part]
        k = int(np.argmin([abs(o.speed - w) for o in sub]))
        orbits.append(periodic_orbit(rotor, w, harmonics=1, start=sub[k]))
    upper, middle, lower = orbits
    assert upper.stable and not middle.stable and lower.stable
    amp = [o.radial(1).max() for o in orbits]
    assert amp[0] > amp[1] > amp[2]

    def settles(start):
        res = simulate(rotor, speed=w, duration=1.5, initial=start, gravity=False, method="dopri5")
        ok = np.isfinite(res.time[0])
        return float(res.radial[0, ok, 0][-1])

    for orbit, a in ((upper, amp[0]), (lower, amp[2])):
        for scale in (0.99, 1.01):
            assert settles(_start(orbit, scale=scale)) == pytest.approx(a, rel=1e-4)
    assert settles(_start(middle, scale=1.01)) == pytest.approx(amp[0], rel=1e-4)  # outwards: the rub
    assert settles(_start(middle, scale=0.99)) == pytest.approx(amp[2], rel=1e-4)  # inwards: free again


def test_a_rotor_on_journal_bearings_is_refused_not_balanced_without_its_films():
    """The packed equations of a rotor on journal bearings hold no film (the time integration adds it): the
    balance refuses such a rotor, naming the bearings, instead of finding orbits of the shaft without them."""
    from dataclasses import replace

    from anisorotor import Contact
    from anisorotor.model.journal import JournalBearing

    rotor = load_case("journal-generator")
    films = [JournalBearing(b.node, diameter=0.25, length=0.15, clearance=2e-4, viscosity=0.03, load=16000.0)
             for b in rotor.bearings]
    rotor = replace(rotor, bearings=films, contacts=[Contact(node=3, clearance=1e-3, stiffness=1e8)])
    with pytest.raises(ValueError, match="^bearings: the harmonic balance"):
        periodic_orbit(rotor, 300.0, harmonics=2)
