"""Physical laws a wrong model would break."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from anisorotor import (Circle, Disk, Rectangle, RigidSupport, Rotor, ShaftElement, load_case, modal,
                        unstable_intervals)
from anisorotor.model.elements import Material
from anisorotor.equations import external_damping_coefficient
from anisorotor.analysis.modal import natural_frequencies
from anisorotor.model.sections import FlattedCircle, GeneralSection, rotated_moments


def test_undamped_round_shaft_is_never_unstable():
    rotor = load_case("model3", ["sections.flat.anisotropy=0.0"])
    assert unstable_intervals(rotor, 0.0, 2000.0).unstable == []


def test_round_sections_on_two_disk_rotor_stable():
    rotor = load_case("model7")
    round_rotor = Rotor([ShaftElement(e.length, Circle(8e-3), e.orientation) for e in rotor.elements],
                        rotor.disks, rotor.bearings)
    assert unstable_intervals(round_rotor, 0.0, 3000.0).unstable == []


def test_quasi_round_shaft_delta_beta_90():
    """Model 3's layout with delta-beta = 90 deg: omega_1 = omega_2, no interval wider than 1e-6 omega_1."""
    rotor = load_case("model3", ["elements.1.orientation_deg=90"])
    res = unstable_intervals(rotor, 0.0, 400.0)
    w1, w2 = res.natural_frequencies[:2]
    assert w2 == pytest.approx(w1, rel=1e-9)
    assert all(b - a <= 1e-6 * w1 for a, b in res.unstable)


@settings(max_examples=15, deadline=None)
@given(angle=st.floats(-180, 180), name=st.sampled_from(["model3", "model7", "twisted6"]))
def test_rotating_all_orientations_changes_no_eigenvalue(angle, name):
    base = load_case(name)
    turned = Rotor([ShaftElement(e.length, e.section, e.orientation + np.radians(angle), e.material)
                    for e in base.elements], base.disks, base.bearings)
    for speed in (0.0, 150.0, 600.0):
        a = np.sort_complex(modal(base, speed).eigenvalues)
        b = np.sort_complex(modal(turned, speed).eigenvalues)
        np.testing.assert_allclose(np.sort(np.abs(b)), np.sort(np.abs(a)), rtol=1e-8)
        np.testing.assert_allclose(np.sort(b.real), np.sort(a.real), atol=1e-7 * np.abs(a).max())


def test_scaling_young_modulus_by_four_doubles_every_frequency():
    a = natural_frequencies(load_case("model7"))
    b = natural_frequencies(load_case("model7", ["material.young_modulus=840e9"]))
    np.testing.assert_allclose(b, 2.0 * a, rtol=1e-12)


def test_jeffcott_limit_48EI_over_L3():
    """A centred disk on a pinned-pinned round shaft: omega = sqrt(48 E I / (m L^3))."""
    d, L, E, m = 0.01, 0.6, 200e9, 2.0
    rotor = Rotor([ShaftElement(L / 2, Circle(d), 0.0, Material(E))] * 2, [Disk(1, m, 0.0, 0.0)],
                  [RigidSupport(0), RigidSupport(2)])
    w = natural_frequencies(rotor)
    i = np.pi * d**4 / 64
    assert w[0] == pytest.approx(np.sqrt(48 * E * i / (m * L**3)), rel=1e-12)


def test_massless_node_condensation_is_exact():
    """Splitting elements into more massless elements does not change anything."""
    base = load_case("model3")
    split = Rotor([ShaftElement(e.length / 2, e.section, e.orientation) for e in base.elements for _ in (0, 1)],
                  [Disk(2, d.mass, d.polar_inertia, d.axial_inertia) for d in base.disks],
                  [RigidSupport(0), RigidSupport(4)])
    for speed in (0.0, 120.0, 500.0):
        np.testing.assert_allclose(np.sort(np.abs(modal(split, speed).eigenvalues)),
                                   np.sort(np.abs(modal(base, speed).eigenvalues)), rtol=1e-9)


def test_section_rotation_eqs_2_5_to_2_7_preserve_invariants():
    i_e, i_z, i_ez = rotated_moments(2.0, 5.0, 0.7, np.linspace(0, np.pi, 7))
    np.testing.assert_allclose(i_e + i_z, 7.0)
    np.testing.assert_allclose(i_e * i_z - i_ez**2, 2.0 * 5.0 - 0.7**2)


def test_section_anisotropies():
    assert Rectangle.from_anisotropy(8e-3, 0.41).anisotropy == pytest.approx(0.41, rel=1e-12)
    assert FlattedCircle(8e-3, 5e-3).anisotropy == pytest.approx(0.41, abs=0.005)
    assert FlattedCircle(8e-3, 8e-3).anisotropy == pytest.approx(0.0, abs=1e-12)
    assert FlattedCircle(8e-3, 8e-3).i_eta_star == pytest.approx(Circle(8e-3).i_eta_star, rel=1e-12)
    g = GeneralSection(1.0, 3.0, 1.0)
    lo, hi = g.principal_moments
    assert (lo, hi) == pytest.approx((2 - np.sqrt(2), 2 + np.sqrt(2)))


def test_gyroscopic_stiffening_of_overhung_disk():
    """Forward whirl rises and backward falls with speed for a disk with Theta_p > Theta_a (fixed frame)."""
    rotor = Rotor([ShaftElement(0.4, Circle(0.02))], [Disk(1, 5.0, 0.05, 0.025)], [RigidSupport(0, "clamped")])
    f0 = modal(rotor, 0.0).fixed_frame_frequencies
    f1 = modal(rotor, 500.0).fixed_frame_frequencies
    assert f1[-1] > f0[-1] and f1[0] < f0[0]


@pytest.mark.parametrize("speed", [0.0, 120.0, 300.0, 900.0])
def test_rotating_frame_gyroscopics_match_the_fixed_frame(speed):
    """A round overhung rotor: the rotating-frame eigenvalues mapped by their eigenvectors' whirl
    (|omega* +- Omega|) equal the eigenfrequencies of the fixed-frame equations (every part turned by Eq. 2.4)
    (Theta_p Omega gyroscopic moment, no Coriolis or centrifugal terms): a flipped sign in the
    rotating-frame disk matrices (Eq. 2.75) would break it."""
    from anisorotor.equations import assemble, static_condensation

    rotor = Rotor([ShaftElement(0.3, Circle(0.02)), ShaftElement(0.2, Circle(0.02))],
                  [Disk(2, 8.0, 0.09, 0.046)], [RigidSupport(0), RigidSupport(1)])
    rot = modal(rotor, speed)
    fixed = assemble(rotor, "fixed")
    assert not fixed.is_periodic

    lam = np.linalg.eigvals(static_condensation(fixed).state_matrix(speed))
    np.testing.assert_allclose(rot.fixed_frame_frequencies, np.sort(lam.imag[lam.imag > 0]), rtol=1e-9)


def test_external_damping_ratio_conversion_single_disk():
    """d_a = 2 D_a omega_1 m for a centred disk, and the first mode at rest then has ratio D_a."""
    rotor = load_case("model1", ["damping.external_ratio=0.05"])
    w1 = natural_frequencies(rotor)[0]
    assert external_damping_coefficient(rotor) == pytest.approx(2 * 0.05 * w1 * 1.0, rel=1e-9)
    lam = modal(rotor, 0.0).eigenvalues
    first = lam[np.argmin(np.abs(np.abs(lam) - w1))]
    assert -first.real / abs(first) == pytest.approx(0.05, rel=1e-6)


def test_internal_damping_caughey_ratio_at_rest():
    rotor = load_case("model7", ["damping.internal_ratio=0.01"])
    lam = modal(rotor, 0.0).eigenvalues
    np.testing.assert_allclose(-lam.real / np.abs(lam), 0.01, rtol=1e-6)


def test_internal_damping_destabilises_above_first_critical_speed():
    """Rotating damping makes a round rotor unstable above omega_1 (a classic result)."""
    rotor = load_case("model1", ["sections.flat.anisotropy=0.0", "damping.internal_ratio=0.01"])
    res = unstable_intervals(rotor, 0.0, 400.0)
    w1 = res.natural_frequencies[0]
    assert res.unstable and res.unstable[0][0] == pytest.approx(w1, rel=1e-3)
