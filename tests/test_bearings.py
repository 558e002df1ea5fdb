"""Full linear bearings: cross-coupled 2 x 2 stiffness and damping, tabulated over speed."""

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import cli_inprocess
from anisorotor import Disk, RigidSupport, Rotor, ShaftElement, load_case
from anisorotor.model.elements import STEEL, FlexibleBearing
from anisorotor.equations import equations
from anisorotor.analysis.floquet import floquet
from anisorotor.cases.files import dumps_case, rotor_to_dict
from anisorotor.analysis.modal import modal
from anisorotor.model.sections import Circle
from anisorotor.model.speed_table import SpeedTable, SpeedTableError
from anisorotor.analysis.eigen_stability import unstable_intervals

M, K, C, A, L, D = 10.0, 1e6, 500.0, 1000.0, 0.5, 0.05


def _cross_coupled(table=True, q=0.0):
    """A disk at mid-span of a round massless shaft, pinned at both ends, on a bearing at the disk's
    own node with K = [[k, q], [-q, k]] and C = c I; q = A Omega tabulated over speed."""
    sec = Circle(D)
    els = [ShaftElement(L / 2, sec, 0.0, STEEL), ShaftElement(L / 2, sec, 0.0, STEEL)]
    t = SpeedTable((0.0, 2000.0), (("stiffness_zy", (0.0, 2000 * A)), ("stiffness_yz", (0.0, -2000 * A))))
    b = (FlexibleBearing(1, K, K, C, C, table=t) if table else
         FlexibleBearing(1, K, K, C, C, stiffness_zy=q, stiffness_yz=-q))
    return Rotor(els, [Disk(1, M, 1e-3, 1e-3)], [RigidSupport(0), b, RigidSupport(2)])


def _onset_closed_form():
    """m u'' + c u' + (K_d - i q) u = 0 with u = z + i y and K_d = k + 48 E I / L^3 (the pinned
    shaft's stiffness at mid-span, exact for the Hermite elements): lambda = i omega is a root when
    omega = q / c and m omega^2 = K_d, so the rotor is unstable exactly when q > c sqrt(K_d / m);
    with q = A Omega the onset speed is c sqrt(K_d / m) / A."""
    kd = K + 48 * STEEL.young_modulus * Circle(D).principal_moments[0] / L**3
    return C * np.sqrt(kd / M) / A, C * np.sqrt(kd / M)


@pytest.mark.parametrize("frame", ["rotating", "fixed"])
def test_cross_coupling_onset_is_the_closed_form(frame):
    exact, _ = _onset_closed_form()
    res = unstable_intervals(_cross_coupled(), 0.0, 2000.0, frame=frame)
    assert res.onset == pytest.approx(exact, rel=1e-6)
    assert res.unstable[0][1] == 2000.0


def test_cross_coupling_threshold_in_q():
    """Constant q just below and above c sqrt(K_d / m): stable, then unstable (at any speed)."""
    _, q_crit = _onset_closed_form()
    for q, stable in ((0.999 * q_crit, True), (1.001 * q_crit, False)):
        assert modal(_cross_coupled(table=False, q=q), 300.0, frame="fixed").is_stable is stable


def test_table_interpolates_linearly_and_refuses_outside():
    t = SpeedTable((100.0, 200.0, 400.0), (("damping_z", (1.0, 3.0, 2.0)),))
    assert t.at(100.0)["damping_z"] == 1.0 and t.at(400.0)["damping_z"] == 2.0
    assert t.at(150.0)["damping_z"] == pytest.approx(2.0) and t.at(300.0)["damping_z"] == pytest.approx(2.5)
    for w in (99.0, 401.0, float("nan")):
        with pytest.raises(SpeedTableError, match="outside the coefficient table"):
            t.at(w)


def test_speed_dependent_rotor_is_the_constant_rotor_at_each_speed():
    """The tabulated bearing at a speed gives the same equations as a constant bearing with those values."""
    r = _cross_coupled()
    for w in (0.0, 333.0, 1999.0):
        const = _cross_coupled(table=False, q=A * w)
        a = equations(r).state_matrix(np.array([w]))[0]
        b = equations(const).state_matrix(w)
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=0)


def _anisotropic_cross_coupled():
    """A round shaft on two cross-coupled, anisotropic, damped bearings with housings: periodic in the
    rotating frame, time-invariant in the fixed one."""
    sec = Circle(0.04)
    els = [ShaftElement(0.3, sec, 0.0, STEEL) for _ in range(3)]
    bearings = [FlexibleBearing(n, 2e6, 1e6, 300.0, 150.0, mass=2.0, stiffness_zy=3e5, stiffness_yz=-1e5,
                                damping_zy=20.0, damping_yz=-35.0) for n in (0, 3)]
    return Rotor(els, [Disk(1, 8.0, 0.05, 0.03), Disk(2, 5.0, 0.03, 0.02)], bearings)


def test_cross_coupled_anisotropic_bearings_frames_agree():
    """Fixed-frame eigenvalues and rotating-frame Floquet multipliers: |mu| = exp(Re(lambda) pi / Omega)."""
    r = _anisotropic_cross_coupled()
    assert not equations(r, "fixed").is_periodic and equations(r, "rotating").is_periodic
    for w in (150.0, 420.0):
        lam = modal(r, w, frame="fixed").eigenvalues
        mu = np.sort(np.abs(floquet(r, w, frame="rotating").multipliers))
        np.testing.assert_allclose(mu, np.sort(np.exp(lam.real * np.pi / w)), rtol=1e-6)


def test_case_file_keys_round_trip():
    r = load_case("journal-generator")
    b = [x for x in r.bearings if isinstance(x, FlexibleBearing)][0]
    assert b.is_speed_dependent and b.table.names
    again = load_case_from_text(dumps_case(rotor_to_dict(r)))
    assert again.bearings == r.bearings


def load_case_from_text(text, tmp=None):
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as d:
        p = Path(d) / "case.toml"
        p.write_text(text)
        return load_case(p)


#: the generator's body made round: a round shaft on the journal bearings, time-invariant in the fixed frame
ROUND = "sections.body.thickness=0.5"


def _cli(*args):
    # in-process: these tests are about the output and the exit status, not the process (tests/cli_inprocess.py)
    return cli_inprocess.run(*args)


@pytest.mark.parametrize("override, key", [
    ("bearings.0.stiffness_z=-5", "bearings.0.stiffness_z"),
    ("bearings.0.stiffness_y=nan", "bearings.0.stiffness_y"),
    ("bearings.0.damping_z=-1", "bearings.0.damping_z"),
    ("bearings.0.speeds=[100.0, 200.0]", "bearings.0.stiffness_z"),
    ("bearings.0.speeds=[300.0, 200.0, 500.0, 700.0, 900.0]", "bearings.0.speeds"),
])
def test_bad_bearing_input_is_one_line(override, key):
    out = _cli("modal", "journal-generator", "--speed", "300", "--set", ROUND, "--set", override)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and key in lines[0], out.stderr


def test_speed_outside_the_table_is_one_line():
    out = _cli("modal", "journal-generator", "--speed", "5000", "--set", ROUND)
    assert out.returncode == 2 and "outside the coefficient table" in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1


def test_modal_json_has_log_decrements():
    out = _cli("modal", "journal-generator", "--speed", "300", "--json", "--set", ROUND)
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert len(data["log_decrements"]) == len(data["fixed_frame_frequencies"])
    res = modal(load_case("journal-generator", [ROUND]), 300.0)
    sigma, w = res._fixed_pairs()
    osc = w > 0  # the massless damped bearings' first-order states do not oscillate: no log decrement (null)
    assert all(v is None for v, o in zip(data["log_decrements"], osc) if not o) and osc.sum() >= 6
    np.testing.assert_allclose(np.array(data["log_decrements"])[osc].astype(float), -2 * np.pi * sigma[osc] / w[osc])
    np.testing.assert_allclose(res.damping_ratios, -sigma / np.hypot(sigma, w))
    # the two definitions agree: delta = 2 pi zeta / sqrt(1 - zeta^2)
    z = res.damping_ratios[osc]
    np.testing.assert_allclose(res.log_decrements[osc], 2 * np.pi * z / np.sqrt(1 - z**2), rtol=1e-10)


def test_generator_case_tables_are_the_short_bearing_theory():
    """The built-in case's tables are what anisorotor.model.journal gives for the parameters its reference states."""
    from anisorotor.model.journal import short_bearing_table

    b = load_case("journal-generator").bearings[0]
    t = short_bearing_table(b.table.speeds, load=1.6e4, diameter=0.25, length=0.15, clearance=2.0e-4,
                            viscosity=0.03)
    for name, vals in t.values:
        np.testing.assert_allclose(b.table.column(name), vals, rtol=1e-8)


def test_short_bearing_destabilises_the_forward_mode():
    """The journal bearing's cross-coupling (k_zy - k_yz > 0 with the shaft turning from z to y) feeds the
    forward whirl: the least damped flexible mode at high speed whirls forward."""
    res = modal(load_case("journal-generator", [ROUND]), 500.0, frame="fixed")
    osc = res.pairs[np.abs(res.eigenvalues.imag[res.pairs]) > 1.0]
    least = osc[np.argmax(res.eigenvalues.real[osc])]
    assert res.whirl[least] > 0


@settings(max_examples=40, deadline=None)
@given(st.floats(0.02, 0.95))
def test_eccentricity_inverts_the_short_bearing_load_capacity(e):
    """The quartic's root is the eccentricity whose load capacity f = eta Omega R L^3 e sqrt(pi^2 (1 - e^2)
    + 16 e^2) / (4 c^2 (1 - e^2)^2) carries the load: S_s from that formula gives e back."""
    from anisorotor.model.journal import eccentricity_ratio

    s = (1 - e * e) ** 2 / (e * np.sqrt(np.pi**2 * (1 - e * e) + 16 * e * e))
    assert eccentricity_ratio(s) == pytest.approx(e, rel=1e-9)


def test_builtin_case_is_the_closed_form_case():
    """The built-in 'cross-coupled' case is the rotor above, so the CLI's onset is the closed form."""
    out = _cli("stability", "cross-coupled", "--from", "0", "--to", "2000", "--json")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["onset"] == pytest.approx(_onset_closed_form()[0], rel=1e-6)


def test_chart_over_a_cross_coupled_stiffness_cell_by_cell():
    """A stability map over bearings.1.stiffness_zy equals per-cell eigenvalue stability (fixed frame)."""
    from anisorotor.cases.files import case_builder
    from anisorotor.analysis.eigen_stability import stability_chart

    build = case_builder("cross-coupled", "bearings.1.stiffness_zy")
    values, speeds = np.array([-2e6, 0.0, 1e6, 3e6]), np.linspace(100.0, 1900.0, 6)
    chart = stability_chart(build, "bearings.1.stiffness_zy", values, speeds)
    cells = np.array([[not modal(build(v), w, frame="fixed").is_stable for w in speeds] for v in values])
    np.testing.assert_array_equal(chart.unstable, cells)
    assert cells.any() and not cells.all()


def _on_pedestals(**pedestal):
    sec = Circle(0.04)
    els = [ShaftElement(0.3, sec, 0.0, STEEL) for _ in range(3)]
    bearings = [FlexibleBearing(n, 4e6, 2e6, **pedestal) for n in (0, 3)]
    return Rotor(els, [Disk(1, 8.0, 0.05, 0.03), Disk(2, 5.0, 0.03, 0.02)], bearings)


def test_massless_pedestal_is_springs_in_series():
    """A massless, undamped pedestal on supports k_s: the bearing and the support in series,
    k = k_b k_s / (k_b + k_s) per direction (the pedestal's coordinates condense out exactly)."""
    from anisorotor.analysis.modal import natural_frequencies

    ks_z, ks_y = 6e6, 3e6
    with_pedestal = _on_pedestals(support_stiffness_z=ks_z, support_stiffness_y=ks_y)
    series = _on_pedestals()
    series = Rotor(series.elements, series.disks, [FlexibleBearing(b.node, 4e6 * ks_z / (4e6 + ks_z),
                                                                   2e6 * ks_y / (2e6 + ks_y)) for b in series.bearings])
    np.testing.assert_allclose(natural_frequencies(with_pedestal), natural_frequencies(series), rtol=1e-10)


def test_pedestal_mass_adds_modes_and_frames_agree():
    """A massive, damped, anisotropic pedestal: two more modes per pedestal, and the fixed frame's eigenvalues
    equal the rotating frame's Floquet multipliers (|mu| = exp(Re(lambda) pi / Omega))."""
    r = _on_pedestals(pedestal_mass=20.0, support_stiffness_z=5e7, support_stiffness_y=2e7,
                      support_damping_z=800.0, support_damping_y=300.0, damping_z=100.0, damping_y=100.0)
    plain = _on_pedestals(damping_z=100.0, damping_y=100.0)
    assert equations(r, "fixed").n == equations(plain, "fixed").n + 4
    w = 250.0
    lam = modal(r, w, frame="fixed").eigenvalues
    mu = np.sort(np.abs(floquet(r, w, frame="rotating").multipliers))
    # the massless damped bearings' first-order states decay within the period to round-off (1e-17..1e-16)
    np.testing.assert_allclose(mu, np.sort(np.exp(lam.real * np.pi / w)), rtol=1e-6, atol=1e-15)


def test_pedestal_keys_in_a_case_file():
    over = ["bearings.0.pedestal_mass=15", "bearings.0.support_stiffness_z=4e7", "bearings.0.support_stiffness_y=4e7"]
    r = load_case("cross-coupled", ["bearings.0.kind=flexible", "bearings.0.stiffness_z=1e7",
                                    "bearings.0.stiffness_y=1e7"] + over)
    assert r.bearings[0].has_pedestal and load_case_from_text(dumps_case(rotor_to_dict(r))).bearings == r.bearings
    out = _cli("modal", "cross-coupled", "--speed", "100", "--set", "bearings.1.pedestal_mass=3")
    assert out.returncode == 2 and "support_stiffness_z" in out.stderr


def test_damped_massless_isotropic_bearing_is_time_invariant():
    """Damped massless bearings (first-order states) on an isotropic layout stay time-invariant: modal
    answers, and its eigenvalues are the Floquet exponents (|mu| = exp(Re(lambda) pi / Omega))."""
    over = ["bearings.0.kind=flexible", "bearings.0.stiffness_z=1e5", "bearings.0.stiffness_y=1e5",
            "bearings.0.damping_z=10", "bearings.0.damping_y=10"]
    r = load_case("model3", over)
    assert not equations(r).is_periodic
    for w in (60.0, 120.0):
        lam = modal(r, w).eigenvalues
        mu = np.sort(np.abs(floquet(r, w).multipliers))
        np.testing.assert_allclose(mu, np.sort(np.exp(lam.real * np.pi / w)), rtol=1e-6, atol=1e-15)
    res = modal(r, 120.0)
    nodes, z, y = res.shape(int(np.argmax(res.eigenvalues.real)))
    assert nodes.size == 3 and np.all(np.isfinite(z))


def test_floquet_scan_with_a_bearing_table_is_the_scan_at_each_speed():
    """A Floquet scan of a periodic rotor whose bearing is a (constant-valued, linear-in-speed) table builds the
    equations at each speed: the same intervals as the rotor with the bearing's values at the scan's speeds.
    The table's stiffness_zy grows with speed, so a rotor frozen at any one speed would differ."""
    from anisorotor.analysis.floquet import floquet_unstable_intervals

    table = ["bearings.0.speeds=[0.0, 200.0]", "bearings.0.stiffness_zy=[0.0, 2000.0]",
             "bearings.0.stiffness_yz=[0.0, -2000.0]"]
    tab = load_case("flexible3-mu03", table)
    res = floquet_unstable_intervals(tab, 80.0, 110.0, n_grid=11, resolution=1e-2)
    assert res.unstable
    for a, b in res.unstable:  # each boundary: rho = 1 of the constant rotor at that speed
        for w in (a, b):
            const = load_case("flexible3-mu03", [f"bearings.0.stiffness_zy={10.0 * w}",
                                                 f"bearings.0.stiffness_yz={-10.0 * w}"])
            if 80.0 < w < 110.0:
                assert abs(floquet(const, w).spectral_radius - 1.0) < 1e-5


def test_massless_bearing_damped_in_one_plane_has_its_whirl(tmp_path):
    """A massless shaft on bearings damped in z only keeps those nodes' zeta as first-order coordinates and
    condenses their eta: the whirl is read from the coordinates expanded to every node (it failed with a
    KeyError, exit 1), and equals the whirl of the same rotor with a vanishing damping in y (both planes kept:
    1e-3 N s/m, a pole at -k/c = -2e10 1/s; far smaller ones ill-condition the reference's state matrix)."""
    from anisorotor import load_case, modal

    base = """name = "one-plane damping"
[material]
young_modulus = 210e9
density = 7800.0
[sections.round]
shape = "circle"
diameter = 0.05
[[elements]]
length = 0.3
section = "round"
[[elements]]
length = 0.3
section = "round"
[[disks]]
node = 1
mass = 10.0
polar_inertia = 0.1
axial_inertia = 0.05
[[bearings]]
node = 0
kind = "flexible"
stiffness_z = 1e7
stiffness_y = 2e7
damping_z = 200.0
{extra}
[[bearings]]
node = 2
kind = "flexible"
stiffness_z = 1e7
stiffness_y = 2e7
damping_z = 200.0
{extra}
[model]
shaft = "massless"
"""
    one, both = tmp_path / "one.toml", tmp_path / "both.toml"
    one.write_text(base.format(extra=""))
    both.write_text(base.format(extra="damping_y = 1e-3"))
    a, b = modal(load_case(str(one)), 100.0), modal(load_case(str(both)), 100.0)
    osc = lambda r: [(float(r.eigenvalues[i].imag), int(r.whirl[i])) for i in r.pairs  # noqa: E731
                     if r.eigenvalues[i].imag > 1.0]
    assert osc(a) and [w for _, w in osc(a)] == [w for _, w in osc(b)]
    np.testing.assert_allclose([f for f, _ in osc(a)], [f for f, _ in osc(b)], rtol=1e-6)
