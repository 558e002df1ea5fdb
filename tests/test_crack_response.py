"""Gasch's crack opened by the response (issue 26, item 3): ``breathing = "response"``, the gate the sign of
the bending strain at the crack's mouth computed from the state, against today's weight-dominated gate."""

import math

import numpy as np
import pytest

from anisorotor import load_case, simulate
from anisorotor.analysis.modal import natural_frequencies
from anisorotor.cases.files import CaseError
from anisorotor.model.cracks import Crack
from anisorotor.model.elements import PLANE_V, PLANE_W, Material, ShaftElement
from anisorotor.model.sections import Circle
from anisorotor.timedomain.simulate import compile_model, initial_state, operation

CASE = "cracked-shaft"
#: the case on a distributed shaft (the crack's coordinates kept: the strain at it is read from them), a
#: shallow crack whose own 2x and 3x vibration stays small against the sag
SHALLOW = ["model.shaft=distributed", "cracks.0.depth=0.1"]
#: the run-up through the 3x and 2x peaks (rad/s^2, and fractions of the open crack's first natural frequency)
RATE, START, STOP = 5.0, 0.25, 0.62


def _hermite_curvature(xi, length):
    """Second derivatives of the cubic Hermite functions (w1, w1', w2, w2') at ``xi = x / L``."""
    L = length
    return np.array([(-6 + 12 * xi) / L**2, (-4 + 6 * xi) / L, (6 - 12 * xi) / L**2, (-2 + 6 * xi) / L])


def test_strain_row_is_the_curvature_of_the_shape_functions_at_the_mouth():
    """The strain row (from the closed element's bending moment at the crack) against the shape functions'
    curvature: ``eps_m = -R (cos theta w'' + sin theta v'')`` at the crack, for a random deflection."""
    el = ShaftElement(0.4, Circle(0.03), 0.0, Material(2.1e11, 7800.0, 8.1e10))
    rng = np.random.default_rng(3)
    u = rng.normal(size=8)
    for x_c, angle in ((0.3, 0.7), (1.0, 2.5), (0.0, -1.2)):
        crack = Crack(0, 0.2, x_c, angle, "response")
        got = crack.strain_row(el, el.stiffness(), x_c) @ u
        n2 = _hermite_curvature(x_c, 0.4)
        ref = -0.015 * (math.cos(angle) * n2 @ (PLANE_W @ u) + math.sin(angle) * n2 @ (PLANE_V @ u))
        assert abs(got - ref) < 1e-12 * np.abs(u).max(), (x_c, angle)


def _sag_strains(overrides, phases):
    """The strain at the mouth (the kernels' gate row) of the static sag at rest, in the rotating frame at each
    phase: the crack closed, and open where the weight-dominated gate says so; that gate's theta."""
    comp = compile_model(load_case(CASE, overrides + ["cracks.0.breathing=response"]))
    sys = comp.system
    (gated,) = [k for k in sys.mats if "|crack:" in k]
    theta = float(gated.split("|open:")[1].split("|")[0])
    g = comp.gates[0]
    closed, consistent = [], []
    for phi in phases:
        p = sys.forces["g_c"] * math.cos(phi) + sys.forces["g_s"] * math.sin(phi)
        q = np.linalg.solve(sys.mats["K0"], p)
        closed.append(g @ q)
        k = sys.mats["K0"] + (sys.mats[gated] if math.cos(phi + theta) > 0 else 0.0)
        consistent.append(g @ np.linalg.solve(k, p))
    return np.array(closed), np.array(consistent), theta


@pytest.mark.parametrize("angle_deg", [0.0, 63.0, 200.0])
@pytest.mark.parametrize("layout", ["sags", "hogs"])
def test_at_the_static_sag_the_response_gate_is_the_periodic_gate(angle_deg, layout):
    """Under the weight alone the state in the rotating frame is the sag turned by -phi, and the strain gate
    opens at the phases where Gasch's periodic gate ``cos(phi + angle - tension) > 0`` does: the crack closed or
    open (the opening moment keeps its sign either way), at every phase of a fine grid.  Between the bearings
    the shaft sags (tension 0); in an overhang it hogs (tension pi): a gate of the wrong sign, or the other
    tension, would disagree at every phase."""
    if layout == "sags":
        over = SHALLOW + [f"cracks.0.angle_deg={angle_deg}"]
        tension = 0.0
    else:  # the disk on an overhang past the bearing at node 1, the crack in the overhang
        over = SHALLOW + ["bearings.1.node=1", "disks.0.node=2", "cracks.0.element=1", "cracks.0.position=0.4",
                          f"cracks.0.angle_deg={angle_deg}", "cracks.0.tension_deg=180"]
        tension = math.pi
    phases = np.linspace(0.0, 2 * np.pi, 1441)[:-1] + 1e-4  # off the switching phases of these angles
    closed, consistent, theta = _sag_strains(over, phases)
    assert math.isclose(theta, math.radians(angle_deg) - tension, abs_tol=1e-12)
    periodic = np.cos(phases + theta) > 0.0
    assert np.array_equal(closed > 0.0, periodic) and np.array_equal(consistent > 0.0, periodic)
    # and the strain is the sag's, turning with the rotor: A cos(phi + theta) with A > 0
    basis = np.column_stack([np.cos(phases), np.sin(phases)])
    amp = math.hypot(*np.linalg.lstsq(basis, closed, rcond=None)[0])
    np.testing.assert_allclose(closed, amp * np.cos(phases + theta), rtol=0, atol=1e-9 * amp)


def _track(run):
    """The fixed-frame z of the disk order-tracked over windows of four revolutions: (speed, |1x|, |2x|, |3x|)."""
    ok = np.isfinite(run.time[0])
    phi, speed = run.angle[0][ok], run.speed[0][ok]
    z = run.zeta[0][ok, 0] * np.cos(phi) - run.eta[0][ok, 0] * np.sin(phi)  # Eq. 2.4
    edges = np.arange(phi[0], phi[-1], 8 * np.pi)
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        s = (phi >= a) & (phi < b)
        basis = np.column_stack([np.ones(s.sum())] + [f(p * phi[s]) for p in (1, 2, 3) for f in (np.cos, np.sin)])
        c = np.linalg.lstsq(basis, z[s], rcond=None)[0]
        out.append((speed[s].mean(), np.hypot(c[1], c[2]), np.hypot(c[3], c[4]), np.hypot(c[5], c[6])))
    return np.array(out)


def _peak(track, order, w1):
    """The order's peak near ``w1 / order``: the parabola through the largest window and its neighbours
    (its speed, rad/s, and amplitude, m)."""
    sel = (track[:, 0] > 0.8 * w1 / order) & (track[:, 0] < 1.2 * w1 / order)
    x, y = track[sel, 0], track[sel, order]
    i = min(max(int(np.argmax(y)), 1), y.size - 2)
    p = np.polyfit(x[i - 1: i + 2], y[i - 1: i + 2], 2)
    top = -p[1] / (2 * p[0])
    assert x[i - 1] <= top <= x[i + 1]
    return top, float(np.polyval(p, top))


def _run_ups(overrides, kinds):
    """The same run-up through the 3x and 2x peaks with each breathing of ``kinds``: {kind: (run, compiled)}."""
    w1 = natural_frequencies(load_case(CASE, overrides + ["cracks.0.breathing=open"]))[:2].mean()
    out = {}
    for kind in kinds:
        rotor = load_case(CASE, overrides + [f"cracks.0.breathing={kind}"])
        run = simulate(rotor, accel=RATE, start_speed=START * w1, stop_speed=STOP * w1, output_dt=2e-4,
                       record="state")
        assert run.status == ["reached stop speed"]
        out[kind] = (run, compile_model(rotor))
    return out, w1


def _mouth_strain(run, comp):
    ok = np.isfinite(run.time[0])
    return run.state[0][ok][:, : comp.n] @ comp.gates[0], run.speed[0][ok], run.angle[0][ok]


def test_small_vibration_against_the_sag_reproduces_the_periodic_peaks():
    """A shallow crack (a/D = 0.1) and a small unbalance (1 um): the vibration at the crack stays a few per cent
    of the sag, and the run-up with the crack opened by the response reproduces the 2x and 3x peaks of the
    weight-dominated model (Gasch's periodic gate), amplitude and speed, within 1e-3 (measured: amplitudes
    4.4e-4 and 1.3e-5 apart, speeds 2e-6).  What is left is of the order of the vibration against the sag:
    the switch moves by about (vibration / sag) rad, which moves the force of the opening plane only at second
    order (the moment that opens the crack is zero at the switch) and that of the other plane, whose moment is
    largest there, at first order times its small compliance."""
    runs, w1 = _run_ups(SHALLOW + ["disks.0.eccentricity=1e-6"], ("gasch", "response"))
    eps, speed, phi = _mouth_strain(*runs["response"])
    # the vibration against the sag at the crack: the strain less its once-per-revolution part (the sag turning
    # with the rotor), fitted over the run after the start's transient (the quasi-static start is 23 % off the
    # steady sag, and its transient has decayed to 1 % within 5 rad/s of the run-up, an e-fold in 0.25 s)
    late = speed > START * w1 + 5.0
    eps, phi = eps[late], phi[late]
    basis = np.column_stack([np.cos(phi), np.sin(phi)])
    sag = basis @ np.linalg.lstsq(basis, eps, rcond=None)[0]
    ratio = np.abs(eps - sag).max() / np.abs(sag).max()
    assert ratio < 0.05, ratio
    tracks = {k: _track(r) for k, (r, _) in runs.items()}
    for order in (2, 3):
        (wg, ag), (wr, ar) = _peak(tracks["gasch"], order, w1), _peak(tracks["response"], order, w1)
        assert abs(ar / ag - 1) < 1e-3 and abs(wr / wg - 1) < 1e-3, (order, ar / ag - 1, wr / wg - 1)


def test_an_unbalance_whirl_against_the_sag_holds_the_crack_open_and_the_peaks_part():
    """A large unbalance (2 mm, towards the mouth): below the critical speed its whirl is synchronous, a constant
    deflection in the rotating frame, so the strain at the mouth is ``U + A cos(phi + theta)`` (U the whirl's,
    A the sag's) and the crack is open the fraction ``arccos(-U / A) / pi`` of a revolution, not half.  Once
    the whirl outgrows the sag (U > A) the crack stops breathing: it is held open, a rotating asymmetry, whose
    2x from the weight is the open crack's and which has no 3x of its own.  The periodic model, which opens it
    for half of every revolution whatever the vibration, then parts from it.

    Measured: at the 2x peak (Omega ~ omega_1 / 2) the crack is open at every sample, the 2x peak is the always
    open crack's to 5e-9 and 38 % below Gasch's; at the 3x peak (omega_1 / 3, a third of the whirl) it is open
    91 % of the time, as arccos(-U / A) / pi = 0.90 of the fitted strain says, and the 3x peak is 56 % below."""
    runs, w1 = _run_ups(SHALLOW + ["disks.0.eccentricity=2e-3"], ("gasch", "response", "open"))
    eps, speed, phi = _mouth_strain(*runs["response"])
    tracks = {k: _track(r) for k, (r, _) in runs.items()}
    peaks = {k: [_peak(t, order, w1) for order in (2, 3)] for k, t in tracks.items() if k != "open"}
    near2 = np.abs(speed - peaks["response"][0][0]) < 3.0
    assert np.all(eps[near2] > 0.0)  # held open through the 2x peak
    w_open, a_open = _peak(tracks["open"], 2, w1)
    w_resp, a_resp = peaks["response"][0]
    assert abs(a_resp / a_open - 1) < 1e-6 and abs(w_resp / w_open - 1) < 1e-6
    assert a_resp < 0.7 * peaks["gasch"][0][1]
    # near the 3x peak the crack breathes, open for the fraction the whirl and the sag say
    near3 = np.abs(speed - peaks["response"][1][0]) < 0.5
    basis = np.column_stack([np.ones(near3.sum()), np.cos(phi[near3]), np.sin(phi[near3])])
    u, a, b = np.linalg.lstsq(basis, eps[near3], rcond=None)[0]
    fraction = np.mean(eps[near3] > 0.0)
    assert 0.6 < fraction < 0.95, fraction
    # to the few per cent of A that the crack's own 2x and 3x vibration adds to U + A cos (measured 0.91 and 0.90)
    assert abs(fraction - math.acos(-u / math.hypot(a, b)) / math.pi) < 0.02
    assert peaks["response"][1][1] < 0.7 * peaks["gasch"][1][1]


def test_the_static_start_agrees_with_its_gate():
    """The quasi-static start of a run with the crack opened by the response has the crack open exactly where
    the strain of the start is tensile: at a start angle where the sag opens it, the open stiffness; where it
    closes it, the closed one."""
    comp = compile_model(load_case(CASE, SHALLOW + ["disks.0.eccentricity=0.0", "cracks.0.breathing=response"]))
    sys = comp.system
    (gated,) = [k for k in sys.mats if "|crack:" in k]
    for angle in (0.2, math.pi - 0.2):
        y, init = initial_state(comp, operation(comp, speed=50.0, duration=0.1), "static", angle)
        q = y[0, : comp.n]
        assert init == "static"
        strain = comp.gates[0] @ q
        k = comp.mean.stiffness(50.0, 0.0) + (sys.mats[gated] if strain > 0 else 0.0)
        p = math.cos(angle) * sys.forces["g_c"] + math.sin(angle) * sys.forces["g_s"]
        np.testing.assert_allclose(k @ q, p, rtol=0, atol=1e-9 * np.abs(p).max())
        assert (strain > 0) == (math.cos(angle) > 0)  # mouth at 0, the sag's tension side at 0


def test_what_a_response_crack_does_not_take_is_refused_in_one_line():
    over = SHALLOW + ["cracks.0.breathing=response"]
    rotor = load_case(CASE, over)
    with pytest.raises(ValueError, match=r"^method: .*response"):
        simulate(rotor, speed=50.0, duration=0.01, method="newmark")
    with pytest.raises(ValueError, match=r"^reduce: "):
        simulate(rotor, speed=50.0, duration=0.01, reduce=True)
    with pytest.raises(ValueError, match=r"distributed"):  # a massless shaft condenses the crack's coordinates
        simulate(load_case(CASE, ["cracks.0.breathing=response"]), speed=50.0, duration=0.01)
    with pytest.raises(CaseError, match=r"cracks\.0\.breathing"):
        load_case(CASE, ["cracks.0.breathing=responsive"])


def test_a_tension_that_is_not_the_sags_is_named():
    """The time integration finds the tension side from the strain; the linear analyses take ``tension``.  Where
    the two differ (an overhang hogs: its tension side is at 180 deg, not the default 0) packing the rotor warns,
    naming the key; given right, it does not."""
    import warnings

    hog = SHALLOW + ["bearings.1.node=1", "disks.0.node=2", "cracks.0.element=1", "cracks.0.position=0.4",
                     "cracks.0.breathing=response"]
    with pytest.warns(RuntimeWarning, match=r"^cracks\.0\.tension: .* [+-]180\.0 deg from"):
        compile_model(load_case(CASE, hog))
    with pytest.warns(RuntimeWarning, match=r"^cracks\.0\.tension: .* -30\.0 deg from"):  # sags: at 0, not 30
        compile_model(load_case(CASE, SHALLOW + ["cracks.0.breathing=response", "cracks.0.tension_deg=30"]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        compile_model(load_case(CASE, hog + ["cracks.0.tension_deg=180"]))
        compile_model(load_case(CASE, SHALLOW + ["cracks.0.breathing=response", "cracks.0.angle_deg=40"]))
