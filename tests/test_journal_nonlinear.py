"""Nonlinear journal bearings (issue 26, item 2): the short-bearing film with half-Sommerfeld cavitation.

- the film's force is the theory the coefficient tables use: at the closed-form equilibrium it carries the
  load, and its finite-difference Jacobian there is the eight short-bearing coefficients (1e-6 relative);
- the linear analyses take the bearing's own linearization at each speed (loads from the rotor's weight);
- on a Jeffcott rotor on two such bearings the time integration (the film as a nonlinear force) decays below
  the eigenvalue onset of the linearized rotor, grows to a bounded whirl near half the speed above it, and
  in a slow run-up the whirl sets in at that onset (the envelope of a perturbation stops falling there).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import anisorotor as ar
from anisorotor import load_case
from anisorotor.cases.files import CaseError, rotor_to_dict, save_case
from anisorotor.equations import equations
from anisorotor.model.journal import JournalBearing, film_quadrature, short_bearing_coefficients, short_bearing_force
from anisorotor.model.rotor import RotorError
from anisorotor.model.speed_table import SpeedTableError
from anisorotor.numerics import time_kernels as K
from anisorotor.timedomain.simulate import compile_model, journal_equilibrium, simulate_keywords

#: the bearings of the Jeffcott rotor below (m, Pa s)
FILM = dict(diameter=0.03, length=0.015, clearance=5e-5, viscosity=0.02)

JEFFCOTT = """
name = "Jeffcott rotor on two short journal bearings"
gravity = 9.81
elements = [{ length = 0.25, section = "shaft" }, { length = 0.25, section = "shaft" }]
[material]
young_modulus = 2.1e11
[sections.shaft]
shape = "circle"
diameter = 0.04
[[disks]]
node = 1
mass = 10.0
polar_inertia = 0.05
axial_inertia = 0.025
[[bearings]]
node = 0
kind = "journal"
diameter = 0.03
length = 0.015
clearance = 5e-5
viscosity = 0.02
mass = 0.5
[[bearings]]
node = 2
kind = "journal"
diameter = 0.03
length = 0.015
clearance = 5e-5
viscosity = 0.02
mass = 0.5
"""


def _case(tmp_path, text=JEFFCOTT, name="jeffcott.toml"):
    p = tmp_path / name
    p.write_text(text)
    return load_case(p)


@pytest.fixture(scope="module")
def jeffcott(tmp_path_factory):
    return _case(tmp_path_factory.mktemp("journal"))


@pytest.fixture(scope="module")
def onset(jeffcott):
    """The eigenvalue onset of the rotor on its linearized bearings (anisorotor.stability)."""
    res = ar.stability(jeffcott, 800.0, 1300.0)
    assert res.method == "eigen" and len(res.unstable) == 1 and res.unstable[0][1] == 1300.0
    return float(res.onset)


@pytest.fixture(scope="module")
def packed(jeffcott):
    return compile_model(jeffcott)


def _jacobian(bearing, speed, load):
    """Central differences of the film force at the equilibrium, in (z, y, z', y'); K = -dF/dq, C = -dF/dq'."""
    z, y = bearing.equilibrium(speed, load)
    x0 = np.array([z, y, 0.0, 0.0])
    jac = np.zeros((2, 4))
    for i in range(4):
        d = 1e-5 * bearing.clearance * (1.0 if i < 2 else speed)
        e = np.zeros(4)
        e[i] = d
        fp = np.array(short_bearing_force(*(x0 + e), speed, **bearing.geometry))
        fm = np.array(short_bearing_force(*(x0 - e), speed, **bearing.geometry))
        jac[:, i] = (fp - fm) / (2.0 * d)
    return -jac[:, :2], -jac[:, 2:]


@pytest.mark.parametrize("speed", [20.0, 60.0, 200.0, 1000.0, 5000.0, 30000.0])
def test_the_jacobian_of_the_film_at_equilibrium_is_the_linear_coefficients(speed):
    """All eight coefficients, eccentricity ratios from 0.90 (20 rad/s) down to 0.02 (30000 rad/s)."""
    load = 200.0
    b = JournalBearing(0, **FILM, load=load)
    k, c = _jacobian(b, speed, load)
    ref = short_bearing_coefficients(load=load, speed=speed, **FILM)
    got = {"stiffness_z": k[0, 0], "stiffness_zy": k[0, 1], "stiffness_yz": k[1, 0], "stiffness_y": k[1, 1],
           "damping_z": c[0, 0], "damping_zy": c[0, 1], "damping_yz": c[1, 0], "damping_y": c[1, 1]}
    for name, v in ref.items():
        assert got[name] == pytest.approx(v, rel=1e-6), name


@pytest.mark.parametrize("speed", [20.0, 300.0, 30000.0])
def test_the_film_carries_its_load_at_the_closed_form_equilibrium(speed):
    """At e c and the attitude angle tan(psi) = pi sqrt(1 - e^2) / (4 e) the force is -load along z."""
    b = JournalBearing(0, **FILM, load=150.0)
    z, y = b.equilibrium(speed)
    fz, fy = b.force(z, y, 0.0, 0.0, speed)
    assert fz == pytest.approx(-150.0, rel=1e-10) and abs(fy) < 1e-10 * 150.0
    assert 0.0 < math.hypot(z, y) < FILM["clearance"] and z > 0.0 and y > 0.0  # ahead of the load, turning z->y


def test_the_kernel_film_is_the_model_film():
    """The integrator's compiled film force (the model's law, compiled) gives the model's numbers, at states away
    from equilibrium too: numba compiles the same arithmetic.  The law itself is checked against the closed-form
    coefficients (the Jacobian test) and the load (the equilibrium test)."""
    rng = np.random.default_rng(3)
    q = JournalBearing(0, **FILM).geometry
    for _ in range(20):
        z, y = rng.uniform(-0.6, 0.6, 2) * FILM["clearance"]
        zd, yd = rng.normal(size=2) * 1e-2
        w = rng.uniform(10.0, 2000.0)
        ref = short_bearing_force(z, y, zd, yd, w, **q)
        got = K._film(z, y, zd, yd, w, 0.5 * q["diameter"], q["length"], q["clearance"], q["viscosity"],
                      film_quadrature())
        np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-12 * max(abs(ref[0]), abs(ref[1])))


def test_the_loads_are_the_weight_on_two_bearings(tmp_path):
    """Statically determinate: a disk off centre loads its nearer bearing more; the loads sum to the weight."""
    text = JEFFCOTT.replace("elements = [{ length = 0.25", "elements = [{ length = 0.15").replace(
        '{ length = 0.25, section = "shaft" }]', '{ length = 0.35, section = "shaft" }]')
    r = _case(tmp_path, text)
    loads = r.journal_loads()
    g, total = 9.81, 11.0
    assert loads[0] + loads[1] == pytest.approx(total * g, rel=1e-12)
    assert loads[0] == pytest.approx(g * (10.0 * 0.35 / 0.5 + 0.5), rel=1e-12)  # moments about the other end
    # a distributed shaft's own weight, from its consistent loads: half on each bearing of a symmetric rotor
    dist = JEFFCOTT.replace("young_modulus = 2.1e11\n", "young_modulus = 2.1e11\ndensity = 7850.0\n")
    d = _case(tmp_path, dist + '[model]\nshaft = "distributed"\n', "d.toml")
    rho = 7850.0
    shaft = rho * math.pi * 0.02**2 * 0.5
    assert d.journal_loads()[0] == pytest.approx(g * (shaft / 2 + 5.0 + 0.5), rel=1e-9)


def test_linear_analyses_take_the_bearing_linearized_at_each_speed(jeffcott):
    """Rotor.at_speed: each journal bearing becomes the short-bearing coefficients under its load."""
    load = jeffcott.journal_loads()[0]
    for w in (300.0, 1200.0):
        lin = jeffcott.at_speed(w).bearings[0]
        ref = short_bearing_coefficients(load=load, speed=w, **FILM)
        assert {k: getattr(lin, k) for k in ref} == ref and lin.mass == 0.5
    assert jeffcott.is_speed_dependent
    eq, at = equations(jeffcott, "fixed"), equations(jeffcott.at_speed(700.0), "fixed")
    np.testing.assert_array_equal(eq.at_speed(700.0).mats["K0"], at.mats["K0"])


def test_the_simulation_starts_and_stays_at_the_static_equilibrium(jeffcott, packed):
    """No linear film terms are packed (the nonlinear force replaces them); the solved equilibrium holds."""
    assert packed.jour.shape == (2, 6) and not packed.system.is_periodic
    k0 = packed.system.mats["K0"]  # without the films the shaft is free: its stiffness has the rigid motions
    assert np.linalg.matrix_rank(k0) == k0.shape[0] - 4
    y0 = journal_equilibrium(packed, 700.0)
    n = packed.n
    for b, row in zip(packed.journals, packed.jour):
        assert (y0[int(row[0])], y0[int(row[1])]) == pytest.approx(b.equilibrium(700.0), rel=1e-9)
    res = simulate_keywords(jeffcott, speed=700.0, duration=0.02, record="state", compiled=packed)
    z, y = _fixed(res, 2)
    assert np.ptp(z) < 1e-9 * abs(z[0]) and np.ptp(y) < 1e-9 * abs(z[0])
    assert res.state[0, 0, :n] == pytest.approx(y0[:n], rel=1e-12)


def _fixed(res, i):
    """Fixed-frame (z, y) of state coordinates i, i + 1 (Eq. 2.4)."""
    s, ph = res.state[0], res.angle[0]
    ok = np.isfinite(res.time[0])
    s, ph = s[ok], ph[ok]
    return s[:, i] * np.cos(ph) - s[:, i + 1] * np.sin(ph), s[:, i] * np.sin(ph) + s[:, i + 1] * np.cos(ph)


def _perturbed_run(rotor, packed, speed, duration):
    """A run from the equilibrium with the disk 2 um off it along z: time, the disk's distance from its
    equilibrium, its fixed-frame z, and the journal's eccentricity ratio (fixed frame).
    """
    y0 = journal_equilibrium(packed, speed)
    eq = y0.copy()
    y0[2] += 2e-6
    res = simulate_keywords(rotor, speed=speed, duration=duration, initial=y0, record="state", compiled=packed)
    assert res.status == ["completed"]
    z, y = _fixed(res, 2)  # the state at phase 0 is the fixed frame's
    jz, jy = _fixed(res, 0)
    return (res.time[0][np.isfinite(res.time[0])], np.hypot(z - eq[2], y - eq[3]), z,
            np.hypot(jz, jy) / FILM["clearance"])


def test_below_the_onset_a_perturbation_decays(jeffcott, packed, onset):
    w = 0.95 * onset
    t, d, _, _ = _perturbed_run(jeffcott, packed, w, 1.0)
    late = d[t > 0.9]
    assert d[0] == pytest.approx(2e-6) and late.max() < 1e-4 * d[0]
    assert late.max() < d[(t > 0.4) & (t < 0.5)].max()  # still falling


def test_above_the_onset_the_run_grows_to_a_bounded_half_speed_whirl(jeffcott, packed, onset):
    w = 1.1 * onset
    t, d, z, ecc = _perturbed_run(jeffcott, packed, w, 1.5)
    q1, q2 = d[(t > 0.9) & (t < 1.2)], d[t > 1.2]
    assert q2.max() > 10.0 * d[0]  # grew
    assert abs(q2.max() / q1.max() - 1.0) < 0.05  # and stays: a limit cycle
    late = t > 0.9
    zc = z[late] - z[late].mean()
    up = np.flatnonzero((zc[:-1] < 0.0) & (zc[1:] >= 0.0))
    tu = t[late][up] - zc[up] * (t[1] - t[0]) / (zc[up + 1] - zc[up])  # interpolated upward zero crossings
    ratio = 2.0 * np.pi / np.mean(np.diff(tu)) / w
    assert abs(ratio - 0.5) < 0.02  # oil whirl: at half the running speed (the film's mean velocity)
    assert ecc.max() < 0.95  # the journal's orbit stays inside its clearance
    print(f"whirl/speed = {ratio:.4f} at {w:.1f} rad/s; journal eccentricity up to {ecc.max():.3f}")


def test_in_a_slow_run_up_the_whirl_sets_in_at_the_eigenvalue_onset(jeffcott, packed, onset):
    """Run up through the onset at 40 rad/s^2 from a perturbed equilibrium: the whirl's envelope (the journal's
    distance from its equilibrium at the current speed, detrended over 50 ms windows, about four whirl
    periods) falls while the linearized rotor is stable and grows past its onset, so its minimum is where the
    whirl sets in."""
    w0, w1, accel = 0.965 * onset, 1.04 * onset, 40.0
    y0 = journal_equilibrium(packed, w0, accel)
    y0[0] += 1e-6
    res = simulate_keywords(jeffcott, accel=accel, start_speed=w0, stop_speed=w1, initial=y0, record="state",
                            compiled=packed)
    assert res.status == ["reached stop speed"]
    ok = np.isfinite(res.time[0])
    t, speed = res.time[0][ok], res.speed[0][ok]
    z, y = _fixed(res, 0)
    eq = np.array([packed.journals[0].equilibrium(w) for w in speed])
    dz, dy = z - eq[:, 0], y - eq[:, 1]
    n = int(0.05 / (t[1] - t[0]))
    env, at = [], []
    for k in range(0, t.size - n, n):
        s = slice(k, k + n)
        x = t[s] - t[s].mean()
        res_z = dz[s] - np.polyval(np.polyfit(x, dz[s], 1), x)
        res_y = dy[s] - np.polyval(np.polyfit(x, dy[s], 1), x)
        env.append(np.sqrt(np.mean(res_z**2 + res_y**2)))
        at.append(speed[s].mean())
    env, at = np.array(env), np.array(at)
    k = int(np.argmin(env))
    assert 2 < k < env.size - 3 and env[0] > 10 * env[k] and env[-1] > 10 * env[k]  # fell, then grew
    print(f"whirl sets in at {at[k]:.2f} rad/s; eigenvalue onset {onset:.2f} rad/s ({at[k] / onset - 1:+.2%})")
    assert at[k] == pytest.approx(onset, rel=0.02)


def test_what_the_nonlinear_bearing_refuses(jeffcott, tmp_path):
    with pytest.raises(ValueError, match="^method: newmark"):
        simulate_keywords(jeffcott, speed=500.0, duration=0.01, method="newmark")
    with pytest.raises(ValueError, match="^reduce:"):
        simulate_keywords(jeffcott, speed=500.0, duration=0.01, reduce=True)
    with pytest.raises(ValueError, match="^initial: the harmonic start"):
        simulate_keywords(jeffcott, speed=500.0, duration=0.01, initial="harmonic")
    with pytest.raises(ValueError, match="^start_speed:"):
        simulate_keywords(jeffcott, accel=100.0, start_speed=0.0, stop_speed=50.0)
    massless = _case(tmp_path, JEFFCOTT.replace("mass = 0.5\n", ""), "massless.toml")
    with pytest.raises(ValueError, match=r"^bearings\.0\.mass:"):
        simulate_keywords(massless, speed=500.0, duration=0.01)
    with pytest.raises(SpeedTableError, match="^speed:"):
        jeffcott.at_speed(0.0)


@pytest.mark.parametrize("edit, key", [
    (("viscosity = 0.02\n", "", 1), "bearings.0.viscosity"),
    (("viscosity = 0.02\n", "viscosity = 0.02\nstiffness_z = 1e6\n", 1), "bearings.0.stiffness_z"),
    (("clearance = 5e-5\n", "clearance = -5e-5\n", 1), "bearings.0.clearance"),
    (("clearance = 5e-5\n", "clearance = 0.02\n", 1), "bearings.0.clearance"),
    (("mass = 0.5\n", "mass = 0.5\nload = -3.0\n", 1), "bearings.0.load"),
    (('kind = "journal"\n', 'kind = "flexible"\nstiffness_z = 1e6\nstiffness_y = 1e6\n', 1), "bearings.0.diameter"),
])
def test_bad_journal_input_is_one_line_naming_the_key(tmp_path, edit, key):
    old, new, count = edit
    with pytest.raises((CaseError, RotorError, ValueError)) as err:
        _case(tmp_path, JEFFCOTT.replace(old, new, count))
    msg = str(err.value)
    assert key in msg and "\n" not in msg.strip(), msg


def test_three_bearings_need_their_loads(tmp_path):
    text = JEFFCOTT.replace('{ length = 0.25, section = "shaft" }]',
                            '{ length = 0.25, section = "shaft" }, { length = 0.2, section = "shaft" }]')
    text += "[[bearings]]\nnode = 3\nkind = \"rigid\"\n"
    with pytest.raises((CaseError, RotorError)) as err:
        _case(tmp_path, text)
    assert "bearings.0.load" in str(err.value) and "3 bearings" in str(err.value)
    given = text.replace("mass = 0.5\n", "mass = 0.5\nload = 40.0\n")
    assert _case(tmp_path, given, "given.toml").journal_loads() == {0: 40.0, 1: 40.0}


def test_a_journal_case_round_trips(jeffcott, tmp_path):
    save_case(jeffcott, tmp_path / "again.toml")
    again = load_case(tmp_path / "again.toml")
    assert again.bearings == jeffcott.bearings and rotor_to_dict(again)["bearings"][0]["kind"] == "journal"
