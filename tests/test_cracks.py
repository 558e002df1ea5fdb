"""Breathing cracks (issue 12): the compliance law, the cracked element, the breathing, by independent routes."""

import math

import numpy as np
import pytest

from anisorotor import Crack, load_case, simulate
from anisorotor.model.cracks import crack_compliance, open_stiffness
from anisorotor.model.elements import PLANE_V, PLANE_W, ShaftElement, Material
from anisorotor.equations import equations
from anisorotor.analysis.floquet import floquet
from anisorotor.analysis.hill import hill
from anisorotor.cases.files import CaseError
from anisorotor.analysis.modal import modal, natural_frequencies
from anisorotor.analysis.response import steady_state
from anisorotor.model.sections import Circle

CASE = "cracked-shaft"


@pytest.mark.parametrize("depth", [0.002, 0.01])
def test_compliance_of_a_shallow_crack_is_the_edge_crack_limit(depth):
    """For a << R the crack face is a thin segment (alpha = a - x^2 / 2R, h' = 2R, F = 1.122): the strip
    integrals have the closed forms c E' R^3 = (256 F^2 / 15 pi) sqrt(2) a^2.5 (opening) and
    (256 F^2 / 105 pi) 2 sqrt(2) a^3.5 (the other direction), a in units of R.  The exact integrals approach
    them as the crack gets shallower (measured: 0.9 % and 4 % off at a/D = 0.002, 2 % and 9 % at 0.01)."""
    f2 = 1.122**2
    a = 2.0 * depth  # a / R
    ref_open = 256 * f2 / (15 * math.pi) * math.sqrt(2) * a**2.5
    ref_other = 256 * f2 / (105 * math.pi) * 2 * math.sqrt(2) * a**3.5
    e, nu, d = 2.0e11, 0.3, 0.05
    c1, c2 = crack_compliance(depth, d, e, nu)
    scale = e * (d / 2) ** 3 / (1 - nu**2)
    err1, err2 = abs(c1 * scale / ref_open - 1), abs(c2 * scale / ref_other - 1)
    assert err1 < 6 * depth and err2 < 20 * depth, (err1, err2)


def test_open_crack_element_equals_two_elements_joined_by_rotational_springs():
    """The cracked element (flexibility route, Sherman-Morrison form) against an independent FE model:
    the element cut at the crack into two Euler-Bernoulli elements whose slopes are joined by rotational
    springs 1/c_open (towards the mouth) and 1/c_other, the joint condensed away."""
    el = ShaftElement(0.4, Circle(0.03), 0.0, Material(2.1e11, 7800.0, 8.1e10))
    x_c, angle = 0.3, 0.7
    comp = crack_compliance(0.35, 0.03, 2.1e11, 0.3)
    k = el.stiffness()
    got = open_stiffness(k, 0.4, x_c, angle, comp)
    # coordinates: node 1 (4), joint left (4), joint right rotations (2), node 2 (4)
    left, right = ShaftElement(0.4 * x_c, el.section, 0.0, el.material), ShaftElement(0.4 * (1 - x_c), el.section,
                                                                                          0.0, el.material)
    big = np.zeros((14, 14))
    big[np.ix_(range(8), range(8))] += left.stiffness()
    idx = [4, 5, 8, 9, 10, 11, 12, 13]  # the right element: joint translations, joint right rotations, node 2
    big[np.ix_(idx, idx)] += right.stiffness()
    c, s = math.cos(angle), math.sin(angle)
    for row, ci in ((c * PLANE_W + s * PLANE_V, comp[0]), (-s * PLANE_W + c * PLANE_V, comp[1])):
        slope = row[1, :4]  # the plane's slope in (zeta, eta, phi_zeta, phi_eta) of one node
        jump = np.zeros(14)
        jump[[8, 9]] = slope[2:]
        jump[[6, 7]] -= slope[2:]
        big += np.outer(jump, jump) / ci
    outer, inner = [0, 1, 2, 3, 10, 11, 12, 13], [4, 5, 6, 7, 8, 9]
    ref = big[np.ix_(outer, outer)] - big[np.ix_(outer, inner)] @ np.linalg.solve(big[np.ix_(inner, inner)],
                                                                                  big[np.ix_(inner, outer)])
    assert np.abs(got - ref).max() < 1e-9 * np.abs(ref).max()
    assert np.linalg.matrix_rank(k - got, tol=1e-9 * np.abs(k).max()) == 2  # one spring per bending plane


def test_zero_depth_crack_is_the_round_shaft():
    cracked = equations(load_case(CASE, ["cracks.0.depth=0.0"]))
    raw_round = load_case(CASE)
    from dataclasses import replace

    round_eq = equations(replace(raw_round, cracks=[]))
    assert not cracked.is_periodic and not round_eq.is_periodic  # the crack's round-off phase parts are cleaned
    assert set(cracked.mats) == set(round_eq.mats)
    for key, v in round_eq.mats.items():  # the crack's loss is K - (K^-1 + 0)^-1: round-off
        np.testing.assert_allclose(cracked.mats[key], v, rtol=0, atol=1e-14 * np.abs(round_eq.mats["K0"]).max())


def test_open_crack_rotating_eigenvalues_equal_fixed_frame_floquet():
    """An always-open crack is a rotating asymmetry: time-invariant in the rotating frame (eigenvalues),
    periodic (pi / Omega) in the fixed frame, where the crack's terms are turned by the phase-part
    products: |mu| = exp(Re(lambda) T) at 1e-7."""
    rotor = load_case(CASE, ["cracks.0.breathing=open"])
    assert not equations(rotor, "rotating").is_periodic
    for w in (80.0, 0.995 * natural_frequencies(rotor)[0]):
        lam = modal(rotor, w, frame="rotating").eigenvalues
        f = floquet(rotor, w, frame="fixed", accuracy=1e-10)
        assert math.isclose(f.period, math.pi / w)
        ref = np.sort(np.exp(lam.real * f.period))
        np.testing.assert_allclose(np.sort(np.abs(f.multipliers)), ref, rtol=0, atol=1e-7)


@pytest.mark.parametrize("breathing", ["mayes", "gasch"])
def test_breathing_crack_both_frames_give_the_same_multipliers(breathing):
    """The breathing crack has period 2 pi / Omega in both frames (gate or order-1 parts in the rotating
    frame; orders 1 and 3, the gate times cos 2 phi, in the fixed one): the multipliers' moduli agree."""
    rotor = load_case(CASE, [f"cracks.0.breathing={breathing}"])
    w = 0.5 * natural_frequencies(rotor)[0]
    rot, fix = floquet(rotor, w, frame="rotating", accuracy=1e-9), floquet(rotor, w, frame="fixed", accuracy=1e-9)
    assert math.isclose(rot.period, 2 * math.pi / w) and math.isclose(fix.period, 2 * math.pi / w)
    np.testing.assert_allclose(np.sort(np.abs(rot.multipliers)), np.sort(np.abs(fix.multipliers)), atol=2e-6)


def test_mayes_crack_hill_equals_floquet_with_harmonics_of_phi():
    rotor = load_case(CASE)
    h = hill(rotor, 100.0)
    f = floquet(rotor, 100.0, accuracy=1e-10)
    assert h.period == f.period == 2 * math.pi / 100.0
    assert h.bandwidth >= 1 and h.truncation_change < 1e-8
    np.testing.assert_allclose(np.sort(np.log(np.abs(h.multipliers))) / h.period,
                               np.sort(np.log(np.abs(f.multipliers))) / f.period, atol=1e-8)


def test_gasch_crack_is_refused_by_hill_not_truncated_silently():
    with pytest.raises(ValueError, match="harmonics"):
        hill(load_case(CASE, ["cracks.0.breathing=gasch"]), 100.0)


def test_mayes_steady_state_equals_a_long_simulation():
    """Harmonic balance against the time integration (the breathing as phase parts of the condensed
    equations), after the transient, within 1e-3 of the peak."""
    rotor = load_case(CASE)
    speed = 0.5 * natural_frequencies(rotor)[0]
    ss = steady_state(rotor, [speed])
    run = simulate(rotor, speed=speed, duration=4.0, method="dopri5", rtol=1e-10, initial="rest")
    t = run.time[0]
    sel = t > t[np.isfinite(t)].max() - 2 * 2 * np.pi / speed
    x = ss.rotating[0, 0]
    h = (x.shape[-1] - 1) // 2
    e = np.exp(1j * np.outer(np.arange(-h, h + 1), run.angle[0][sel]))
    err = max(np.abs((x[0] @ e).real - run.zeta[0][sel, 0]).max(),
              np.abs((x[1] @ e).real - run.eta[0][sel, 0]).max()) / ss.peak[0, 0]
    assert err < 1e-3, err


def test_mayes_crack_2x_and_3x_peak_at_half_and_third_of_the_critical():
    """The classic signature in the steady-state run-down: the fixed-frame 2x amplitude peaks where 2 Omega
    meets the first natural frequency, the 3x where 3 Omega does: between the open crack's (the two planes')
    and the closed crack's first natural frequencies, and at least 5 times the ends of a +-20 % window."""
    rotor = load_case(CASE)
    w_open = natural_frequencies(load_case(CASE, ["cracks.0.breathing=open"]))[:2]
    w_closed = natural_frequencies(load_case(CASE, ["cracks.0.depth=0.0"]))[0]
    assert w_open[0] < w_open[1] < w_closed
    w1 = w_open.mean()
    speeds = np.linspace(0.25, 0.62, 149) * w1
    ss = steady_state(rotor, speeds)
    amp = 2 * np.abs(ss.z[:, 0, :])
    for order in (2, 3):
        near = (speeds > 0.8 * w1 / order) & (speeds < 1.2 * w1 / order)
        i = np.argmax(amp[near, order])
        peak = speeds[near][i] * order
        assert 0.99 * w_open[0] < peak < 1.01 * w_closed, (order, peak)
        assert amp[near, order][i] > 5 * max(amp[near, order][0], amp[near, order][-1])


def test_what_a_switching_crack_cannot_do_is_refused_in_one_line(capsys):
    from anisorotor.cli import main

    gasch = ["--set", "cracks.0.breathing=gasch"]
    assert main(["response", CASE, "--speed", "106"] + gasch) == 2
    assert main(["simulate", CASE, "--speed", "106", "--duration", "0.1", "--quiet"] + gasch) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "Fourier series" in err[0] and "distributed" in err[1], err


def test_crack_keys_are_checked(tmp_path):
    with pytest.raises(CaseError, match=r"cracks\.0\.depth"):
        load_case(CASE, ["cracks.0.depth=0.7"])
    with pytest.raises(CaseError, match=r"cracks\.0\.element"):
        load_case(CASE, ["cracks.0.element=5"])
    with pytest.raises(CaseError, match=r"cracks\.0\.breathing"):
        load_case(CASE, ["cracks.0.breathing=sometimes"])
    with pytest.raises(CaseError, match=r"cracks\.0"):
        load_case("model3", ["cracks=[{element = 0, depth = 0.2}]"])  # a flatted section: no compliance law
    with pytest.raises(ValueError, match="position"):
        Crack(0, 0.2, position=1.5)


def test_mayes_crack_signature_in_a_simulated_run_down():
    """The same signature by the time integration (the breathing in the equations, not a harmonic balance):
    a run-down at 5 rad/s^2 from 0.65 to 0.25 omega_1, order-tracked over windows of four revolutions.  The
    2x and 3x amplitudes peak where 2 Omega and 3 Omega pass the first natural frequency (between the open
    crack's and the closed one's; measured: at 0.496 and 0.333 of the open mean, a little below the steady
    state's peaks as a run-down lags them)."""
    rotor = load_case(CASE)
    w_open = natural_frequencies(load_case(CASE, ["cracks.0.breathing=open"]))[:2]
    w_closed = natural_frequencies(load_case(CASE, ["cracks.0.depth=0.0"]))[0]
    w1, rate = w_open.mean(), 5.0
    run = simulate(rotor, accel=-rate, start_speed=0.65 * w1, stop_speed=0.25 * w1, output_dt=2e-4)
    ok = np.isfinite(run.time[0])
    t, phi = run.time[0][ok], run.angle[0][ok]
    z = run.zeta[0][ok, 0] * np.cos(phi) - run.eta[0][ok, 0] * np.sin(phi)  # Eq. 2.4
    speed = 0.65 * w1 - rate * t
    edges = np.arange(phi[0], phi[-1], 8 * np.pi)
    track = []
    for a, b in zip(edges[:-1], edges[1:]):
        s = (phi >= a) & (phi < b)
        basis = np.column_stack([np.ones(s.sum())] + [f(p * phi[s]) for p in (1, 2, 3) for f in (np.cos, np.sin)])
        c = np.linalg.lstsq(basis, z[s], rcond=None)[0]
        track.append((speed[s].mean(), np.hypot(c[3], c[4]), np.hypot(c[5], c[6])))
    track = np.array(track)
    for order in (2, 3):
        i = np.argmax(track[:, order - 1])
        assert 0.98 * w_open[0] < order * track[i, 0] < 1.01 * w_closed, (order, track[i, 0] / w1)
        assert track[i, order - 1] > 5 * np.median(track[:, order - 1])


@pytest.mark.parametrize("breathing", ["gasch", "mayes"])
def test_time_integration_takes_the_breathing_function_directly(breathing):
    """On a distributed shaft (the crack's coordinates carry mass: nothing condensed) the integrator's
    right-hand side evaluates the breathing itself (Gasch's gate as a switch, not a Fourier series): it
    equals the equations' own x' = A(phi) x + M^-1 p at phases either side of the switch."""
    from anisorotor.numerics import time_kernels as K
    from anisorotor.timedomain.simulate import _tables, compile_model

    rotor = load_case(CASE, ["model.shaft=distributed", f"cracks.0.breathing={breathing}", "elements.0.divisions=2"])
    eq = equations(rotor)
    comp = compile_model(rotor)
    assert comp.H >= 1
    n = comp.n
    rng = np.random.default_rng(1)
    w = 90.0
    for phi in (0.3, 0.5 * np.pi - 1e-3, 0.5 * np.pi + 1e-3, 2.0, 4.0):
        y = np.r_[rng.normal(size=2 * n) * 1e-4, phi, w]
        dy = np.zeros_like(y)
        system, _ = _tables(comp, comp.disk, None, (), 1)
        work = (np.empty(comp.harm.shape[0]), np.empty(n), np.empty(max(2 * comp.disk.shape[0], 1)), np.empty(n))
        K._rhs(y, dy, system, 0, 0.0, 0.0, work)
        a = eq.state_matrix(w, 0.0, phi)
        m = eq.mass(phi)
        ref = a @ y[:2 * n]
        ref[n:] += np.linalg.solve(m, eq.force(w, 0.0, phi))
        np.testing.assert_allclose(dy[:2 * n], ref, rtol=0, atol=1e-9 * np.abs(ref).max())


def test_undamped_breathing_crack_bands_by_floquet_are_hills():
    """Without damping the Mayes crack has its classic unstable bands near 2/3, 1 and 2 omega_1 (Floquet
    scans with the tongue refinement); Hill's method, a second route, agrees inside and just outside each
    boundary (0.3 rad/s, 1.5e-3 omega_1)."""
    from anisorotor.analysis.floquet import floquet_unstable_intervals

    rotor = load_case(CASE, ["damping.external_ratio=0.0"])
    w1 = natural_frequencies(rotor)[0]
    bands = []
    for lo, hi in ((0.64, 0.72), (0.98, 1.06), (1.98, 2.08)):
        bands += floquet_unstable_intervals(rotor, lo * w1, hi * w1, n_grid=81).unstable
    assert len(bands) == 3, bands
    for (a, b), ratio in zip(bands, (2 / 3, 1.0, 2.0)):
        assert a < ratio * w1 * 1.03 and b > ratio * w1 * 0.97, (a, b)
        assert hill(rotor, 0.5 * (a + b)).classification == "unstable"
        assert hill(rotor, a - 0.3).classification != "unstable"
        assert hill(rotor, b + 0.3).classification != "unstable"


def test_gravity_alone_on_a_breathing_crack(capsys):
    """`response --no-unbalance`: gravity alone, the crack's own harmonics (orders 1, 2, 3 from the sag
    breathing with the crack), which the unbalance does not change at orders 2 and 3 beyond its share."""
    import json

    from anisorotor.cli import main

    assert main(["response", CASE, "--speed", "106", "--no-unbalance", "--json"]) == 0
    got = json.loads(capsys.readouterr().out)
    ref = steady_state(load_case(CASE), [106.0], unbalance=False).to_dict()
    both = steady_state(load_case(CASE), [106.0]).to_dict()
    assert got == json.loads(json.dumps(ref))
    amp = [h["z"][0] for h in got["disks"][0]["harmonics"]]
    assert all(a > 0 for a in amp)
    assert both["disks"][0]["harmonics"][1]["z"][0] != amp[1]  # the unbalance adds to the 1x
