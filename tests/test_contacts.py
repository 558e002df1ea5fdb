"""Stator contacts (safety bearings) in the time simulation: the contact law against independent routes.

- energy: with no damping anywhere and no friction, the mechanical energy (kinetic, shaft, contact spring)
  after a series of impacts is the energy before, to the integrator's accuracy, which improves with the step;
- restitution: one impact's coefficient of restitution against the closed form of a linear spring-dashpot
  that only pushes (it lets go where ``k delta + c delta'`` reaches 0, before ``delta`` does);
- the test rig runs through its unstable band in its safety bearings (issue 26's run-up).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from anisorotor import Contact, Damping, load_case, simulate
from anisorotor.cli import main
from anisorotor.timedomain.simulate import compile_model


def _free_rotor(contact: Contact):
    """Model 1 of the seed without any damping, a stator contact at its disk."""
    rotor = load_case("model1")
    return replace(rotor, damping=Damping(), contacts=[contact])


def _energy(rotor, res):
    """Kinetic + shaft strain + contact spring energy of each recorded state (at rest speed: the rotating
    frame is the fixed one).
    """
    comp = compile_model(rotor, gravity=False, unbalance=False)
    m, k = comp.system.mats["M"], comp.system.mats["K0"]
    n = comp.n
    x = res.state[0]
    q, v = x[:, :n], x[:, n:]
    e = 0.5 * np.einsum("si,ij,sj->s", v, m, v) + 0.5 * np.einsum("si,ij,sj->s", q, k, q)
    c = rotor.contacts[0]
    delta = np.maximum(np.hypot(res.zeta[0, :, 0], res.eta[0, :, 0]) - c.clearance, 0.0)
    return e + 0.5 * c.stiffness * delta**2, comp


def test_contact_energy_is_conserved_across_impacts_without_damping_or_friction():
    contact = Contact(node=1, clearance=2e-4, stiffness=2e6)
    rotor = _free_rotor(contact)
    comp = compile_model(rotor, gravity=False, unbalance=False)
    n = comp.n
    start = np.zeros(2 * n)
    iz, ie = int(comp.cont[0, 0]), int(comp.cont[0, 1])
    start[n + iz], start[n + ie] = 0.05, 0.02  # off-centre: impacts at changing angles
    drift = []
    for dt in (1e-5, 5e-6):  # 450 and 900 steps per period of the contact spring with the disk
        res = simulate(rotor, speed=0.0, duration=0.2, dt=dt, initial=start, gravity=False, unbalance=False,
                       record="state", method="rk4")
        assert res.status == ["completed"]
        touches = sum(c.touches for c in res.contacts[0])
        assert touches >= 5  # a series of impacts, not one
        e, _ = _energy(rotor, res)
        drift.append(float(np.max(np.abs(e - e[0])) / e[0]))
    # the integrator's error, which shrinks with the step: at second order, since the contact force has a kink
    # where it starts (RK4's fourth order needs a smooth right-hand side)
    assert drift[0] < 5e-5
    assert drift[1] < drift[0] / 2.5


def _restitution_closed_form(m: float, k: float, c: float) -> float:
    """Linear spring-dashpot on a free mass ``m`` that only pushes: delta = v0/w e^(-b t) sin(w t) until
    ``k delta + c delta' = 0``, i.e. tan(w t_c) = -2 b w / (w^2 - b^2); e = -delta'(t_c) / v0.
    """
    b = c / (2.0 * m)
    w = math.sqrt(k / m - b * b)
    tc = (math.pi - math.atan2(2.0 * b * w, w * w - b * b)) / w
    return math.exp(-b * tc) * ((b / w) * math.sin(w * tc) - math.cos(w * tc))


@pytest.mark.parametrize("damping", [200.0, 5000.0, 20000.0])
def test_one_impact_restitution_matches_the_closed_form(damping):
    # a contact 1e4 times stiffer than the shaft: the shaft's own force changes the rebound velocity by less
    # than 1e-5 of it during the impact, well inside the tolerance
    contact = Contact(node=1, clearance=1e-4, stiffness=1e9, damping=damping)
    rotor = _free_rotor(contact)
    comp = compile_model(rotor, gravity=False, unbalance=False)
    n = comp.n
    iz = int(comp.cont[0, 0])
    m_eff = 1.0 / comp.cmin[0, 0, iz]  # the disk's mass at its zeta coordinate (the shaft is massless)
    start = np.zeros(2 * n)
    v0 = 1.0
    start[n + iz] = v0
    res = simulate(rotor, speed=0.0, duration=2.5e-4, dt=2e-8, initial=start, gravity=False, unbalance=False,
                   record="state", method="rk4")
    assert [c.touches for c in res.contacts[0]] == [1]
    x = res.state[0]
    r = x[:, iz]
    v = x[:, n + iz]
    inside = np.flatnonzero(r > contact.clearance)
    before, after = v[inside[0] - 1], v[-1]
    force = contact.stiffness * (r - contact.clearance) + contact.damping * v
    gone = np.flatnonzero((np.arange(r.size) > inside[0]) & (force <= 0))[0]
    e = -v[gone] / before
    assert after < 0  # it came back
    assert e == pytest.approx(_restitution_closed_form(m_eff, contact.stiffness, contact.damping), rel=1e-3)


def test_the_normal_force_only_pushes_and_friction_opposes_sliding():
    """The kernel's contact law at chosen states (:func:`anisorotor.numerics.time_kernels._contact`)."""
    from anisorotor.numerics.time_kernels import _contact

    rotor = _free_rotor(Contact(node=1, clearance=1e-3, stiffness=1e6, damping=1e3, friction=0.2, radius=0.05))
    comp = compile_model(rotor, gravity=False, unbalance=False)
    n, cont = comp.n, comp.cont
    iz, ie = int(cont[0, 0]), int(cont[0, 1])

    def at(zeta, eta, dzeta=0.0, deta=0.0, speed=0.0):
        y = np.zeros(2 * n + 2)
        y[iz], y[ie], y[n + iz], y[n + ie], y[-1] = zeta, eta, dzeta, deta, speed
        return _contact(y, n, cont, 0, speed)

    assert at(0.9e-3, 0.0)[1:3] == (0.0, 0.0)  # apart
    assert at(1.001e-3, 0.0, dzeta=-5.0)[1:3] == (0.0, 0.0)  # leaving fast: the dashpot would pull; no force
    delta, fn, ft, cz, ce = at(0.0, 1.002e-3, deta=1e-3)  # 2 um in, moving out at 1 mm/s, no sliding
    assert delta == pytest.approx(2e-6) and (cz, ce) == (0.0, 1.0)
    assert fn == pytest.approx(1e6 * 2e-6 + 1e3 * 1e-3) and ft == 0.0
    # spinning at 100 rad/s: the surface slides at Omega (r + R) forwards, friction is Coulomb's, backwards
    _, fn, ft, _, _ = at(1.002e-3, 0.0, speed=100.0)
    v = 100.0 * (1.002e-3 + 0.05)
    assert ft == pytest.approx(-0.2 * fn * v / math.hypot(v, 1e-3), rel=1e-12)
    # a backward whirl in the rotating frame at -Omega is at rest in the fixed frame: only the spin slides
    _, fn, ft_spin, _, _ = at(1.002e-3, 0.0, deta=-100.0 * 1.002e-3, speed=100.0)
    assert ft_spin == pytest.approx(-0.2 * fn * 5.0 / math.hypot(5.0, 1e-3), rel=1e-12)
    # no spin and no whirl: nothing slides and the regularized friction vanishes
    assert at(1.002e-3, 0.0)[2] == 0.0


@pytest.fixture(scope="module")
def rig_run():
    """The run-up of Figs. 4.9-4.10 in the safety bearings: 4.71 rad/s^2 from 283 to 503 rad/s."""
    rotor = load_case("test-rig-contact")
    return rotor, simulate(rotor, accel=4.71, start_speed=283.0, stop_speed=503.0)


def test_the_test_rig_runs_through_its_unstable_band_in_its_safety_bearings(rig_run):
    """Issue 26: the run-up continues through contact; the contact intervals lie inside the measured band
    (about 52-76 Hz) and each disk stays within 1.5 clearances.  Without contacts (test-rig) the same run
    stops as diverged at the clearance.
    """
    free = simulate(load_case("test-rig"), accel=4.71, start_speed=283.0, stop_speed=503.0)
    assert free.status == ["diverged"] and free.end_speed[0] < 400
    rotor, res = rig_run
    assert res.status == ["reached stop speed"]
    assert res.end_speed[0] == pytest.approx(503.0, rel=1e-6)
    spans = res.contacts[0]
    assert {c.node for c in spans} == {2, 3}
    hz = np.array([[c.start_speed, c.end_speed] for c in spans]) / (2 * np.pi)
    assert hz.min() > 52.0 and hz.max() < 76.0
    clearance = np.array([c.clearance for c in rotor.contacts])
    assert np.all(res.peak_amplitude[0] < 1.5 * clearance)
    assert np.all(res.peak_amplitude[0] > clearance)  # they did touch
    d = res.to_dict()
    assert d["contacts"][0].keys() == {"disk", "start_time", "end_time", "start_speed", "end_speed",
                                       "max_penetration", "max_force", "touches"}
    ds = res.to_xarray()
    assert ds["contact_start_speed"].dims == ("run", "contact_interval")
    assert int(ds.sizes["contact_interval"]) == len(spans)


def test_the_spectrogram_is_broadband_in_contact_and_not_outside(rig_run):
    """Fig. 4.10's observation: impacts spread the spectrum.  The broadband share (RMS away from the speed's
    harmonics) of each window of disk 1's spectrogram, for windows that overlap a contact interval of either
    disk against those that overlap none.
    """
    from anisorotor.timedomain.spectral import spectrogram

    _, res = rig_run
    sg = spectrogram(res, disk=0, fmax=400.0)
    half = 0.5 * sg.nperseg * float(np.nanmedian(np.diff(res.time[0])))
    spans = res.contacts[0]
    touching = np.array([any(c.start_time < t + half and c.end_time > t - half for c in spans) for t in sg.times])
    share = sg.broadband()
    assert touching.sum() >= 20 and (~touching).sum() >= 20
    assert share[~touching].max() < 0.05  # harmonics of the speed only
    assert np.median(share[touching]) > 0.5  # most of the response away from them


def test_contacts_refuse_what_they_cannot_take(capsys):
    rotor = load_case("test-rig-contact")
    with pytest.raises(ValueError, match="^method: newmark"):
        simulate(rotor, speed=100.0, duration=0.01, method="newmark")
    with pytest.raises(ValueError, match="^reduce: "):
        simulate(rotor, speed=100.0, duration=0.01, reduce=True)
    with pytest.raises(ValueError, match="^contact_gap: "):
        simulate(rotor, speed=100.0, duration=0.01, contact_gap=0.0)
    # a node with no mass of its own on a massless shaft: refused as the rotor is built (check finds it)
    assert main(["check", "test-rig-contact", "--set", "contacts.0.node=1"]) == 2
    assert "contacts.0.node: node 1 is a rigid support" in capsys.readouterr().err
    assert main(["check", "twisted6", "--set", "contacts=[{node = 3, clearance = 1e-3, stiffness = 1e6}]"]) == 2
    assert "contacts.0.node: node 3 has no mass of its own on a massless shaft" in capsys.readouterr().err
    assert main(["check", "test-rig-contact", "--set", "contacts.0.friction=0.2", "--set",
                 "contacts.0.radius=0"]) == 2
    assert capsys.readouterr().err.strip().endswith(
        "contacts.0.radius: needed with friction: the radius (m) of the rotor surface that slides on the "
        "stator, for its sliding speed Omega R")
    assert main(["check", "test-rig-contact", "--set", "contacts.1.stiffness=-1"]) == 2
    assert "contacts.1.stiffness: must be positive, got -1.0" in capsys.readouterr().err
