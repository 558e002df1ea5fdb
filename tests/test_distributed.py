"""The distributed-mass (Timoshenko) shaft: ROSS's Friswell example, the massless limit,
mesh refinement, the seed's physics with mass, modal reduction and massive supports."""

from __future__ import annotations

import json

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings, strategies as st

import cli_inprocess
from anisorotor import Circle, Disk, RigidSupport, Rotor, load_case, natural_frequencies
from anisorotor.equations import assemble, equations
from anisorotor.cases.data import reference_rows
from anisorotor.model.elements import FlexibleBearing, Material, PointMass, ShaftElement, timoshenko_shapes
from anisorotor.analysis.modal import modal
from anisorotor.equations import modal_reduction, truncation_error
from anisorotor.report.sec_distributed import FRISWELL_ROSS, rig_variant
from anisorotor.model.sections import FlattedCircle, Rectangle
from anisorotor.analysis.eigen_stability import unstable_intervals

STEEL = ["model.shaft='distributed'", "material.density=7850.0"]


def pencil_eigenvalues(sys, speed):
    """Eigenvalues of M q'' + D q' + C q = 0 from the pencil (no M^-1: well conditioned
    when M is nearly singular, as in the massless limit)."""
    n = sys.n
    z, eye = np.zeros((n, n)), np.eye(n)
    a = np.block([[z, eye], [-sys.stiffness(speed), -sys.damping(speed)]])
    b = np.block([[eye, z], [z, sys.mats["M"]]])
    lam = scipy.linalg.eigvals(a, b)
    return lam[np.isfinite(lam)]


def nearest_error(ref, got):
    return max(float(np.min(np.abs(got - x)) / abs(x)) for x in ref)


# ------------------------------------------------------------------ elements
def test_element_matrices_symmetry_and_limits():
    mat = Material(210e9, 7850.0, 80.8e9)
    for sec in (Rectangle(8e-3, 5e-3), FlattedCircle(8e-3, 5e-3)):
        for beta in (0.0, 0.4, 2.0):
            e = ShaftElement(0.1, sec, beta, mat)
            m = e.matrices(shear=True)
            assert np.allclose(m["M"], m["M"].T, atol=0) and np.all(np.linalg.eigvalsh(m["M"]) > 0)
            for key, sign in (("D1", -1.0), ("K2", 1.0)):
                assert np.abs(m[key] - sign * m[key].T).max() <= 1e-12 * np.abs(m[key]).max()
            # Euler-Bernoulli stiffness is the massless model's, whatever the orientation
            assert np.allclose(e.matrices()["K0"], e.stiffness(), rtol=1e-12, atol=0)
            # total mass: a rigid translation picks up rho A L
            u = np.tile([1.0, 0.0, 0.0, 0.0], 2)
            assert u @ m["M"] @ u == pytest.approx(7850.0 * sec.area * 0.1, rel=1e-12)


def test_timoshenko_shapes_reduce_to_hermite():
    n, p = timoshenko_shapes(np.linspace(0, 1, 7), 0.3, 0.0)
    h = 1e-6
    n2, _ = timoshenko_shapes(np.linspace(0, 1, 7) + h, 0.3, 0.0)
    n1, _ = timoshenko_shapes(np.linspace(0, 1, 7) - h, 0.3, 0.0)
    assert np.allclose((n2 - n1) / (2 * h * 0.3), p, atol=1e-6)


def test_lumped_and_consistent_mass_agree_for_fine_meshes():
    case = "test-rig"
    ref = natural_frequencies(load_case(case, STEEL + [f"elements.{k}.divisions=4" for k in range(5)]))[:4]
    lumped = natural_frequencies(load_case(case, STEEL + ["model.mass_matrix='lumped'"] +
                       [f"elements.{k}.divisions=16" for k in range(5)]))[:4]
    assert np.allclose(lumped, ref, rtol=2e-4)


# -------------------------------------------------------------- Friswell 5.9.1
@pytest.mark.parametrize("speed", sorted(FRISWELL_ROSS))
def test_friswell_591_against_ross(speed):
    got = modal(load_case("friswell-5.9.1"), speed).fixed_frame_frequencies[:6]
    assert np.allclose(got, FRISWELL_ROSS[speed], rtol=1e-3)


def test_cli_modal_json_fixed_frame_frequencies():
    # in-process (tests/cli_inprocess.py): the command's JSON, without a second interpreter to start
    out = cli_inprocess.run("modal", "friswell-5.9.1", "--speed", repr(4000 * np.pi / 30), "--json")
    assert out.returncode == 0, out.stderr
    got = json.loads(out.stdout)["fixed_frame_frequencies"][:6]
    assert np.allclose(got, FRISWELL_ROSS[4000 * np.pi / 30], rtol=1e-3)


def test_friswell_massless_bearing_nodes_condense():
    # the massless shaft on isotropic massless flexible bearings: the bearing nodes condense away
    r = load_case("friswell-5.9.1", ["model.shaft='massless'"])
    assert equations(r).n == 8  # the two disks' four DOFs each
    assert np.all(np.isfinite(natural_frequencies(r)))


def _ross_rotor(rs, n_el, length, diameter, disks, k, E, G, rho):
    steel = rs.Material(name="steel_x", rho=rho, E=E, G_s=G)
    shaft = [rs.ShaftElement(L=length / n_el, idl=0.0, odl=diameter, material=steel, shear_effects=True,
                             rotary_inertia=True, gyroscopic=True) for _ in range(n_el)]
    dks = [rs.DiskElement(n=node, m=m, Id=ta, Ip=tp) for node, m, tp, ta in disks]
    brg = [rs.BearingElement(n=0, kxx=k, cxx=0.0), rs.BearingElement(n=n_el, kxx=k, cxx=0.0)]
    return rs.Rotor(shaft, dks, brg)


def test_random_round_rotors_against_ross():
    rs = pytest.importorskip("ross")
    from anisorotor.cases.files import build_rotor, validate

    rng = np.random.default_rng(7)
    for _ in range(3):
        n_el = int(rng.integers(4, 8))
        length, diameter = rng.uniform(0.6, 1.5), rng.uniform(0.03, 0.07)
        k = 10 ** rng.uniform(6, 7.5)
        nodes = sorted(rng.choice(np.arange(1, n_el), size=2, replace=False))
        disks = [(int(n), rng.uniform(5, 40), rng.uniform(0.05, 0.4), 0.0) for n in nodes]
        disks = [(n, m, tp, tp * rng.uniform(0.5, 0.6)) for n, m, tp, _ in disks]
        speed = rng.uniform(100, 500)
        E, G, rho = 211e9, 81.2e9, 7810.0
        raw = {"gravity": 0.0, "material": {"young_modulus": E, "shear_modulus": G, "density": rho},
               "model": {"shaft": "distributed", "shear": True},
               "sections": {"s": {"shape": "circle", "diameter": diameter}},
               "elements": [{"length": length / n_el, "section": "s"} for _ in range(n_el)],
               "disks": [{"node": n, "mass": m, "polar_inertia": tp, "axial_inertia": ta} for n, m, tp, ta in disks],
               "bearings": [{"node": n, "kind": "flexible", "stiffness_z": k, "stiffness_y": k} for n in (0, n_el)]}
        ours = modal(build_rotor(validate(raw)), speed).fixed_frame_frequencies[:6]
        ross = _ross_rotor(rs, n_el, length, diameter, disks, k, E, G, rho)
        wn = np.sort(np.asarray(ross.run_modal(speed=speed, num_modes=24).wn))
        lateral = [w for w in wn if np.min(np.abs(ours - w) / w) < 1e-2][:6]
        assert len(lateral) == 6, (ours, wn)
        assert np.allclose(ours, lateral, rtol=1e-3)


# -------------------------------------------------------------- massless limit
LIMIT_CASES = ["model1", "model3", "model5", "model7", "model9", "twisted3", "twisted6", "twisted24", "test-rig"]


@pytest.mark.parametrize("case", LIMIT_CASES)
def test_massless_limit(case):
    base = equations(load_case(case), damping=False)
    tiny = equations(load_case(case, ["model.shaft='distributed'", "material.density=7.85e-6"]), damping=False)
    speeds = (0.0, 250.0) if case == "twisted24" else (0.0, 150.0, 400.0)
    for w in speeds:
        assert nearest_error(pencil_eigenvalues(base, w), pencil_eigenvalues(tiny, w)) < 1e-6


# ------------------------------------------------------------------- meshing
def test_divisions_keep_case_nodes_and_massless_results():
    r = load_case("model7", [f"elements.{k}.divisions=3" for k in range(3)])
    assert r.n_mesh_nodes == 4 + 3 * 2
    assert np.allclose(r.mesh_node_positions[:4], r.node_positions)
    assert np.allclose(np.sort(r.mesh_node_positions), np.linspace(0, 0.3, 10))
    # the massless model is unchanged by subdivision (Euler-Bernoulli elements are exact)
    assert np.allclose(natural_frequencies(r), natural_frequencies(load_case("model7")), rtol=1e-10)
    # disks keep their case node numbers in the DOF labels
    sys = equations(load_case("model7", STEEL + [f"elements.{k}.divisions=3" for k in range(3)]))
    assert (1, "zeta") in sys.dofs and (2, "eta") in sys.dofs


def test_test_rig_mesh_convergence_and_shaft_mass():
    f = [natural_frequencies(rig_variant(divisions=n))[:4] / (2 * np.pi) for n in (1, 2, 4)]
    assert np.allclose(f[1], f[2], rtol=1e-4) and np.allclose(f[0], f[2], rtol=1e-3)
    massless = natural_frequencies(rig_variant(shaft="massless"))[:4] / (2 * np.pi)
    # the variant, rebuilt with the dampers' nodes, is the test-rig case: extra nodes on a massless
    # Euler-Bernoulli shaft condense exactly
    np.testing.assert_allclose(massless, natural_frequencies(load_case("test-rig"))[:4] / (2 * np.pi), rtol=1e-10)
    measured = np.array([21.0, 26.0, 55.0, 68.0])
    # the shaft's mass moves every frequency towards the measured one
    assert np.all(np.abs(f[2] - measured) < np.abs(massless - measured))
    assert np.all(f[2] < massless)
    # and damper masses further still
    damped = natural_frequencies(rig_variant(damper_mass=0.2))[:4] / (2 * np.pi)
    assert np.all(damped < f[2])


@settings(max_examples=25, deadline=None)
@given(m=st.floats(0.5, 20.0), mb=st.floats(0.05, 10.0), kz=st.floats(1e3, 1e6), ky_ratio=st.floats(0.2, 1.0),
       speed=st.floats(0.0, 400.0), as_point_mass=st.booleans())
def test_bearing_mass_and_point_mass_against_a_hand_built_two_dof_system(m, mb, kz, ky_ratio, speed,
                                                                         as_point_mass):
    """A disk without rotary inertia at the middle of a massless round shaft (pinned at one end, on a
    flexible bearing with mass mb at the other): per direction, the disk sees the shaft's 48 E I / L^3
    relative to the chord, w_d - w_b / 2, and the bearing node its spring, so
    K = [[k_s, -k_s/2], [-k_s/2, k_s/4 + k_b]], M = diag(m, mb), built by hand here.  The bearing's
    mass and a point mass at its node must both give these frequencies in the fixed frame at any
    speed (no gyroscopic term), and, on isotropic bearings in the rotating frame, |omega -+ Omega|:
    the translational mass's Coriolis and centrifugal terms (Eq. 2.71)."""
    d, length, young = 0.01, 0.6, 200e9
    ks = 48 * young * (np.pi * d**4 / 64) / length**3
    elements = [ShaftElement(length / 2, Circle(d), 0.0, Material(young))] * 2
    for ky in (kz, ky_ratio * kz):
        if as_point_mass:
            rotor = Rotor(elements, [Disk(1, m)], [RigidSupport(0), FlexibleBearing(2, kz, ky)],
                          point_masses=[PointMass(2, mb)])
        else:
            rotor = Rotor(elements, [Disk(1, m)], [RigidSupport(0), FlexibleBearing(2, kz, ky, mass=mb)])
        ref = np.sort(np.concatenate([np.sqrt(scipy.linalg.eigh(
            [[ks, -ks / 2], [-ks / 2, ks / 4 + kb]], np.diag([m, mb]), eigvals_only=True)) for kb in (kz, ky)]))
        np.testing.assert_allclose(natural_frequencies(rotor), ref, rtol=1e-9)
        result = modal(rotor, speed)
        np.testing.assert_allclose(result.fixed_frame_frequencies, ref, rtol=1e-8)
        if ky == kz:
            assert result.frame == "rotating"
            whirl = np.sort(np.abs(np.concatenate([ref[::2] - speed, ref[::2] + speed])))
            np.testing.assert_allclose(np.sort(result.damped_frequencies), whirl, rtol=1e-8,
                                       atol=1e-8 * ref.max())


def test_massive_bearings_and_point_masses():
    # the total mass: a rigid translation of every node picks up shaft, disks and bearing (or point) mass
    base = load_case("friswell-5.9.1")
    shaft = sum(e.material.density * e.section.area * e.length for e in base.elements)
    total = shaft + sum(dk.mass for dk in base.disks) + 3.0
    for extra in (["bearings.0.mass=3.0"], ["point_masses=[{node = 0, mass = 3.0}]"]):
        rotor = load_case("friswell-5.9.1", extra)
        full = assemble(rotor, "fixed")
        u = np.array([1.0 if name == "zeta" else 0.0 for _, name in full.dofs])
        assert u @ full.mats["M"] @ u == pytest.approx(total, rel=1e-12)
        assert natural_frequencies(rotor)[0] < natural_frequencies(base)[0]
    # a massless shaft on a massive anisotropic bearing is time-periodic but needs no condensation
    r = load_case("friswell-5.9.1", ["model.shaft='massless'", "bearings.0.mass=1.0", "bearings.1.mass=1.0",
                                     "bearings.0.stiffness_y=2e6", "bearings.1.stiffness_y=2e6"])
    sys = equations(r, "rotating")
    assert sys.is_periodic and sys.n == 12
    assert not equations(r, "fixed").is_periodic  # a round shaft: time-invariant in the fixed frame


# ------------------------------------------------------- the seed's physics
def test_twisted_distributed_unstable_areas_converge():
    areas = []
    for n in (3, 6):
        res = unstable_intervals(load_case(f"twisted{n}", STEEL), 0.0, 1200.0, n_grid=401)
        assert len(res.unstable) == 3
        areas.append(np.array(res.unstable))
    # the trend of Tables C.4-C.5 (mu_W = 0.3): area 1 moves down, area 3 widens, changes of a few %
    assert areas[1][0, 0] < areas[0][0, 0] and areas[1][2, 1] > areas[0][2, 1]
    assert np.allclose(areas[0], areas[1], rtol=0.03)
    # refining the mesh (not the twist) changes nothing visible
    fine = unstable_intervals(load_case("twisted3", STEEL + [f"elements.{k}.divisions=2" for k in range(3)]),
                              0.0, 1200.0, n_grid=401)
    assert np.allclose(np.array(fine.unstable), areas[0], rtol=1e-4)
    # mass lowers the massless areas by about 2 % (seed, Table C.4, 3 elements, mu_W = 0.3)
    seed, = [float(r["area1_lower"]) for r in reference_rows("twisted_two_disk_rigid.csv")
             if (r["elements"], r["mu_w"]) == ("3", "0.3")]
    assert 0.97 < areas[0][0, 0] / seed < 0.995


@pytest.mark.parametrize("shear", [False, True])
def test_rotating_all_orientations_changes_no_eigenvalue(shear):
    ov = STEEL + ["material.shear_modulus=80.8e9", f"model.shear={str(shear).lower()}"]
    a = load_case("twisted3", ov + [f"elements.{k}.divisions=2" for k in range(3)])
    turned = [f"elements.{k}.orientation_deg={d + 37.0}" for k, d in enumerate((0.0, 30.0, 60.0))]
    b = load_case("twisted3", ov + turned + [f"elements.{k}.divisions=2" for k in range(3)])
    for w in (0.0, 210.0, 520.0):
        la, lb = modal(a, w).eigenvalues, modal(b, w).eigenvalues
        assert nearest_error(la, lb) < 1e-8


def test_round_distributed_shaft_is_never_unstable_undamped():
    res = unstable_intervals(load_case("friswell-5.9.1"), 0.0, 2000.0, n_grid=201)
    assert res.unstable == []


# ------------------------------------------------------------- reduction
def test_modal_reduction_truncation_error_falls_with_modes():
    full = equations(load_case("test-rig", STEEL + [f"elements.{k}.divisions=4" for k in range(5)]), damping=False)
    errs = [truncation_error(full, modal_reduction(full, m), [0.0, 200.0, 400.0], n_pairs=4) for m in (8, 16, 32)]
    assert errs[0] > errs[1] > errs[2] and errs[2] < 1e-4


def test_model_modes_key_reduces_and_keeps_whirl():
    full = modal(load_case("friswell-5.9.1"), 300.0).fixed_frame_frequencies[:4]
    red = modal(load_case("friswell-5.9.1", ["model.modes=16"]), 300.0).fixed_frame_frequencies[:4]
    assert np.allclose(red, full, rtol=1e-3)
