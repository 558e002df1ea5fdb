"""Stability charts from their boundaries (issue 13) give the brute force's cells, cell by cell: every
eigenvalue of every cell (batched ``numpy.linalg.eigvals`` of the state matrices, the package's growth
threshold) is the independent route."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from anisorotor import (Damping, Disk, FlexibleBearing, Material, Rectangle, RigidSupport, Rotor, ShaftElement,
                        stability_chart)
from anisorotor.numerics.chart_boundaries import (BoundaryCurves, certified, chart_rows, classify_row,
                                                  divergence_speeds, structure)
from anisorotor.equations import equations
from anisorotor.cases.files import case_builder
from anisorotor.analysis.modal import natural_frequencies
from anisorotor.model.sections import FlattedCircle
from anisorotor.numerics.scanning import growing

STEEL = Material(210e9, 7850.0, 80.8e9)


def brute(systems, speeds):
    """The reference: every eigenvalue of every cell, written out here (not the package's chart code)."""
    out = []
    for sys, sp in zip(systems, speeds):
        lam = np.linalg.eigvals(sys.state_matrix(np.asarray(sp)))
        out.append(growing(lam.real.max(axis=1), np.abs(lam).max(axis=1)))
    return np.array(out)


def test_fig_2_12_coarse_equals_brute_force_and_computes_few_cells():
    """Fig. 2.12 (model 3, mu_W against Omega / omega_1, delta-beta 0/45/90 deg) at 25 x 200: the same cells."""
    mu, x = np.linspace(0.0, 0.99, 25), np.linspace(0.0, 3.0, 200)
    for db in (0, 45, 90):
        build = case_builder("model3", "sections.flat.anisotropy", [f"elements.1.orientation_deg={db}"])
        systems = [equations(build(m)) for m in mu]
        speeds = [x * natural_frequencies(s)[0] for s in systems]
        rows = chart_rows(systems, speeds, mu)
        ref = brute(systems, speeds)
        np.testing.assert_array_equal(np.array([r.unstable for r in rows]), ref)
        assert sum(r.evaluations for r in rows) < 0.2 * ref.size  # and it is not the brute force in disguise
    assert ref.sum() == 0 and np.array([r.unstable for r in rows]).sum() == 0  # delta-beta 90: stable throughout


def test_divergence_and_flutter_in_one_row():
    """Model 7 (two disks, 0/30/60 deg): a divergence region between two roots of det C = 0 and a flutter
    region away from them (a collision of two frequencies on the axis), both found, the cells the brute force's."""
    build = case_builder("model7", "sections.flat.anisotropy")
    sys = equations(build(0.05))
    w1 = natural_frequencies(sys)[0]
    speeds = np.linspace(0.0, 6.0, 600) * w1
    ref = brute([sys], [speeds])[0]
    row = classify_row(sys, speeds)
    np.testing.assert_array_equal(row.unstable, ref)
    roots = divergence_speeds(sys, speeds[0], speeds[-1])
    in_div = np.zeros(speeds.size, bool)
    for a, b in zip(roots[::2], roots[1::2]):
        in_div |= (speeds > a) & (speeds < b)
    assert (ref & in_div).any() and (ref & ~in_div).any()  # both kinds of instability are there
    assert row.kind == "gyroscopic" and row.evaluations < 0.25 * speeds.size


def test_damped_chart_equals_brute_force():
    """Internal and external damping (a general system: no structure decides, every crossing is a Hopf one)."""
    build = case_builder("model7", "sections.flat.anisotropy", ["damping.internal_ratio=0.005",
                                                                 "damping.external_ratio=0.002"])
    mu, x = np.linspace(0.05, 0.9, 5), np.linspace(0.0, 6.0, 300)
    fast = stability_chart(build, "mu_W", mu, x, normalized=True)
    slow = stability_chart(build, "mu_W", mu, x, normalized=True, method="eigen")
    assert fast.method == "boundaries" and structure(equations(build(0.3)))[0] == "general"
    np.testing.assert_array_equal(fast.unstable, slow.unstable)
    assert slow.unstable.any() and not slow.unstable.all()


@st.composite
def rotors(draw):
    """A chart's builder: a shaft of 2-3 anisotropic elements at random orientations with one or two disks on
    isotropic bearings (rigid, or flexible with or without a housing mass and damping), perhaps rotor damping
    (internal damping on rigid bearings only, as the package requires);
    the parameter is the sections' anisotropy."""
    n_el = draw(st.integers(2, 3))
    lengths = [draw(st.floats(0.15, 0.3)) for _ in range(n_el)]
    angles = [np.radians(draw(st.floats(0.0, 90.0))) for _ in range(n_el)]
    inner = list(range(1, n_el))
    disk_nodes = draw(st.lists(st.sampled_from(inner), min_size=1, max_size=len(inner), unique=True))
    disks = [Disk(k, draw(st.floats(0.5, 2.0)), draw(st.floats(1e-3, 4e-3)), 1e-3) for k in disk_nodes]
    kind = draw(st.sampled_from(["rigid", "flexible", "massive damped"]))
    c = draw(st.floats(5e3, 5e4))
    bearing = {"rigid": lambda k: RigidSupport(k), "flexible": lambda k: FlexibleBearing(k, c, c),
               "massive damped": lambda k: FlexibleBearing(k, c, c, 4.0, 4.0, 0.3)}[kind]
    internal = [Damping(internal_ratio=0.01), Damping(external_ratio=0.01, internal_ratio=0.02)]
    damping = draw(st.sampled_from([Damping(), Damping(), Damping(external_coefficient=2.0)]
                                   + (internal if kind == "rigid" else [])))  # internal: rigid bearings only

    def build(mu):
        section = Rectangle.from_anisotropy(8e-3, mu)
        return Rotor([ShaftElement(length, section, a, STEEL) for length, a in zip(lengths, angles)], disks,
                     [bearing(0), bearing(n_el)], damping)

    return build


@settings(max_examples=6, deadline=None)
@given(build=rotors())
def test_random_rotor_charts_equal_brute_force(build):
    mu, x = np.linspace(0.05, 0.7, 5), np.linspace(0.0, 4.0, 240)
    fast = stability_chart(build, "mu_W", mu, x, normalized=True)
    slow = stability_chart(build, "mu_W", mu, x, normalized=True, method="eigen")
    np.testing.assert_array_equal(fast.unstable, slow.unstable)


def test_unsorted_and_repeated_speeds_keep_their_order():
    build = case_builder("model3", "sections.flat.anisotropy")
    x = np.array([1.5, 0.5, 1.05, 1.05, 0.0, 1.2])
    fast = stability_chart(build, "mu_W", [0.3], x, normalized=True)
    slow = stability_chart(build, "mu_W", [0.3], x, normalized=True, method="eigen")
    np.testing.assert_array_equal(fast.unstable, slow.unstable)
    assert fast.unstable.any() and not fast.unstable.all()


def test_certification_refuses_a_collision_between_the_ends():
    """Two frequencies that meet inside a cell and part again (ends alike, derivatives telling), and two that
    only move: the first cell is not certified, the second is."""
    la = np.array([[-2j, -1j, 1j, 2j]] * 2)
    lb = la.copy()
    d_meet = np.array([[2j, -2j, 2j, -2j]])  # 1j rising, 2j falling at the start, the reverse at the end
    d_move = np.zeros((1, 4), complex)
    out = certified(la, lb, np.concatenate([d_meet, d_move]), np.concatenate([-d_meet, d_move]), np.ones(2),
                    np.full(2, 1e-9), np.zeros(2, bool), True)
    assert out.tolist() == [False, True]


def test_boundary_curves_follow_a_moving_boundary_and_count_births():
    bc = BoundaryCurves()
    for v, b in [(0.0, [10]), (0.1, [12]), (0.2, [14, 40]), (0.3, [16, 41])]:
        bc.update(v, b, [1] * len(b))
    assert bc.born == 2 and bc.died == 0 and bc.predict(0.4)[0] == pytest.approx(18.5)


def test_bad_method_is_one_line():
    with pytest.raises(ValueError, match="method: one of boundaries, inertia, eigen"):
        stability_chart(case_builder("model3", "sections.flat.anisotropy"), "mu_W", [0.3], [1.0], method="fast")


def test_divergence_speeds_of_a_distributed_shaft_are_where_the_state_matrix_is_singular():
    """A flatted distributed shaft, 30 elements on isotropic damped bearings (124 coordinates, stiffness norms
    7e9, 5e2 and 15 for Omega^0, Omega^1, Omega^2): the roots of det C(Omega) = 0 are where the state matrix's
    real eigenvalue nearest 0 changes sign (a second route: LAPACK on the state matrix), to 1e-9 relative.
    Without scaling the quadratic eigenproblem they were 3.4e-8 off (the eigenvalue still 2.4e-3 1/s)."""
    els = [ShaftElement(1.5 / 30, FlattedCircle(0.05, 0.04), 0.0, Material(211e9, 7810.0, 81.2e9))
           for _ in range(30)]
    rotor = Rotor(els, [Disk(15, 15.0, 0.25, 0.13)], [FlexibleBearing(n, 1e7, 1e7, 500.0, 500.0) for n in (0, 30)],
                  model={"shaft": "distributed", "shear": True, "rotary_inertia": True})
    eq = equations(rotor)
    roots = divergence_speeds(eq, 100.0, 200.0)
    assert roots.size == 2 and eq.n == 124

    def nearest_zero(w):
        lam = np.linalg.eigvals(eq.state_matrix(w))
        return lam[np.argmin(np.abs(lam))]

    for w in roots:
        below, above = nearest_zero(w * (1 - 1e-9)), nearest_zero(w * (1 + 1e-9))
        assert below.imag == above.imag == 0 and below.real * above.real < 0, (w, below, above)
