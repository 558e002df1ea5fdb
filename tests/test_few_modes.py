"""A few modes of a large rotor: shift-invert Arnoldi on the sparse equations against the dense solver."""

import json
import tracemalloc

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import scipy.linalg

import cli_inprocess
from anisorotor import Disk, RigidSupport, Rotor, RotorError, ShaftElement, load_case
from anisorotor.model.elements import STEEL, FlexibleBearing
from anisorotor.equations import PeriodicError, assemble, equations, rest_matrices, sparse_equations, to_frame
from anisorotor.equations.assembly import free_dofs, part_terms
from anisorotor.numerics.few_modes import DENSE_LIMIT, quadratic_modes
from anisorotor.analysis.modal import _sparse_at, campbell, modal
from anisorotor.model.sections import Circle

#: Friswell's example 5.9.1 refined: 121 nodes, 484 coordinates, 968 states (above the dense limit)
REFINED = ["elements.0.divisions=20", "elements.1.divisions=20", "elements.2.divisions=20",
           "elements.3.divisions=20", "elements.4.divisions=20", "elements.5.divisions=20"]


def _by_frequency(lam):
    return np.take_along_axis(lam, np.argsort(lam.imag + 1e-9 * lam.real, axis=-1), -1)


def test_sparse_assembly_equals_dense():
    for case in ("model3", "flexible3-mu03", "friswell-5.9.1"):
        for frame in ("rotating", "fixed"):
            a, b = assemble(load_case(case), frame), assemble(load_case(case), frame, sparse=True)
            assert set(a.mats) == set(b.mats)
            for k in a.mats:
                np.testing.assert_allclose(b.mats[k].toarray(), a.mats[k], rtol=0, atol=1e-12 * np.abs(a.mats[k]).max())


def test_sparse_and_dense_modes_agree():
    r = load_case("friswell-5.9.1", REFINED + ["damping.external_coefficient=50"])
    assert 2 * equations(r).n > DENSE_LIMIT  # the automatic choice is the sparse route here
    for speed in (0.0, 400.0, 1200.0):
        a = modal(r, speed, modes=6, solver="dense")
        b = modal(r, speed, modes=6)
        np.testing.assert_allclose(_by_frequency(b.eigenvalues), _by_frequency(a.eigenvalues), rtol=1e-8)
        assert b.left is None and b.eigenvalues.size == 12
        np.testing.assert_array_equal(np.sort(a.whirl), np.sort(b.whirl))


def test_sparse_campbell_tracks_the_same_curves():
    r = load_case("friswell-5.9.1", REFINED)
    # every 200 rad/s over the same range (it was every 100): each speed a dense eigenproblem of 968 states,
    # 2 s; the routes track the same curves or not at each step whatever its size
    speeds = np.linspace(0.0, 1000.0, 6)
    a = campbell(r, speeds, modes=4, solver="dense")
    b = campbell(r, speeds, modes=4)
    assert a.frame == b.frame == "fixed"
    # every tracked column of one is a tracked column of the other, over the whole sweep
    d = np.abs(a.eigenvalues[:, :, None] - b.eigenvalues[:, None, :]).max(axis=0) / np.abs(a.eigenvalues).max()
    assert np.all(d.min(axis=0) < 1e-8)
    # omega_1 against the Rayleigh quotient of the dense route's first mode in extended precision: the
    # stiffness (condition 1.6e7) costs the dense eigh about 1e-8 of omega_1, the sparse shift-invert nothing
    m, k = rest_matrices(equations(r, "fixed"))
    x = scipy.linalg.eigh(k, m)[1][:, 0].astype(np.longdouble)
    exact = float(np.sqrt((x @ k.astype(np.longdouble) @ x) / (x @ m.astype(np.longdouble) @ x)))
    assert b.omega1 == pytest.approx(exact, rel=1e-10)
    assert a.omega1 == pytest.approx(exact, rel=1e-7)


def test_below_keeps_the_modes_under_a_frequency():
    r = load_case("friswell-5.9.1", REFINED)
    c = campbell(r, [0.0, 100.0], below=800.0)
    w = np.abs(modal(r, 0.0, modes=12, solver="dense").eigenvalues)
    assert c.eigenvalues.shape[1] == np.sum(w < 800.0)


@settings(max_examples=10, deadline=None)
@given(st.integers(2, 6), st.floats(1e6, 1e8), st.floats(0.3, 3.0), st.floats(-0.5, 0.5), st.floats(0.0, 2000.0))
def test_random_rotors_sparse_equals_dense(n_el, k, ratio, cross, speed):
    """Random distributed rotors on anisotropic, cross-coupled damped bearings (time-invariant in the
    fixed frame: round shaft and disk): the sparse route's modes are the dense ones."""
    els = [ShaftElement(0.2, Circle(0.04), 0.0, STEEL) for _ in range(n_el)]
    bearings = [FlexibleBearing(n, k, ratio * k, 200.0, 300.0, stiffness_zy=cross * k, stiffness_yz=-0.3 * k)
                for n in (0, n_el)]
    r = Rotor(els, [Disk(1, 5.0, 0.02, 0.01)], bearings, model={"shaft": "distributed"})
    a = modal(r, speed, modes=3, solver="dense", frame="fixed")
    b = modal(r, speed, modes=3, solver="sparse", frame="fixed")
    np.testing.assert_allclose(_by_frequency(b.eigenvalues), _by_frequency(a.eigenvalues), rtol=1e-8)


def test_sparse_route_refuses_what_it_cannot_take():
    with pytest.raises(ValueError, match="external_coefficient only"):
        sparse_equations(load_case("friswell-5.9.1", ["damping.external_ratio=0.01"]))
    with pytest.raises(PeriodicError, match="periodic in the fixed frame"):
        sparse_equations(load_case("model3"), "fixed")
    with pytest.raises(ValueError, match=r"k <= 8 eigenvalues for 8 coordinates \(8 finite"):
        quadratic_modes(*_sparse_at(sparse_equations(load_case("model3")), 0.0), 9)


def _pedestals(n_el, shaft, pedestal_mass, bearing_damping, support_damping, speed_table=None):
    """A round shaft with two disks on isotropic bearings that stand on pedestals (their own coordinates)."""
    els = [ShaftElement(1.2 / n_el, Circle(0.04), 0.0, STEEL) for _ in range(n_el)]
    brg = [FlexibleBearing(n, 3e6, 3e6, bearing_damping, bearing_damping, pedestal_mass=pedestal_mass,
                           support_stiffness_z=5e6, support_stiffness_y=5e6, support_damping_z=support_damping,
                           support_damping_y=support_damping) for n in (0, n_el)]
    disks = [Disk(n_el // 3, 8.0, 0.05, 0.03), Disk(2 * n_el // 3, 5.0, 0.03, 0.02)]
    return Rotor(els, disks, brg, model={"shaft": shaft})


@pytest.mark.parametrize("shaft, pedestal_mass, bearing_damping, support_damping", [
    ("massless", 3.0, 150.0, 300.0),  # massless shaft nodes: static constraints
    ("distributed", 0.0, 0.0, 0.0),  # massless undamped pedestals: static constraints
    ("distributed", 0.0, 150.0, 300.0),  # massless damped pedestals: first-order coordinates
    ("massless", 0.0, 150.0, 300.0),  # both
])
def test_massless_coordinates_sparse_equals_condensed(shaft, pedestal_mass, bearing_damping, support_damping):
    """Massless coordinates stay in the sparse equations (no condensation): the few modes are the dense
    route's, which condenses them (Eq. 2.118) or keeps them as first-order states."""
    r = _pedestals(30, shaft, pedestal_mass, bearing_damping, support_damping)
    eq = sparse_equations(r, "fixed")
    assert eq.n == 4 * 31 + 4 and np.any(abs(eq.mats["M"]).sum(axis=1) == 0)  # nothing condensed
    for speed in (0.0, 700.0):
        a = modal(r, speed, modes=5, solver="dense")
        b = modal(r, speed, modes=5)  # the automatic route: sparse at this size
        assert b.left is None and b.eigenvalues.size == 10 and b.displacement.shape == (eq.n, 10)
        np.testing.assert_allclose(_by_frequency(b.eigenvalues), _by_frequency(a.eigenvalues), rtol=1e-8)
        np.testing.assert_array_equal(np.sort(a.whirl), np.sort(b.whirl))
    speeds = np.linspace(0.0, 1500.0, 6)
    a, b = campbell(r, speeds, modes=3, solver="dense"), campbell(r, speeds, modes=3)
    d = np.abs(a.eigenvalues[:, :, None] - b.eigenvalues[:, None, :]).max(axis=0) / np.abs(a.eigenvalues).max()
    assert np.all(d.min(axis=0) < 1e-8)


def test_asking_for_more_modes_than_there_are():
    """A massless shaft has two eigenvalues per coordinate with inertia only: asked for more pairs, both
    routes give the ones there are (the sparse one none of the eigenvalues at infinity)."""
    r = load_case("model3", ["elements.0.divisions=30", "elements.1.divisions=30"])
    a = modal(r, 200.0, modes=6, solver="dense")
    b = modal(r, 200.0, modes=6, solver="sparse")
    assert a.eigenvalues.size == b.eigenvalues.size == 8
    np.testing.assert_allclose(_by_frequency(b.eigenvalues), _by_frequency(a.eigenvalues), rtol=1e-8)


@settings(max_examples=10, deadline=None)
@given(st.integers(2, 6), st.sampled_from(["massless", "distributed"]), st.sampled_from([0.0, 2.0]),
       st.sampled_from([0.0, 80.0]), st.floats(0.0, 2000.0))
def test_random_pedestal_rotors_sparse_equals_dense(n_el, shaft, pedestal_mass, damping, speed):
    """Random rotors with massless or massive, damped or undamped pedestals and shafts: the same few modes."""
    r = _pedestals(n_el, shaft, pedestal_mass, damping, 2.0 * damping)
    a = modal(r, speed, modes=2, solver="dense")
    b = modal(r, speed, modes=2, solver="sparse")
    np.testing.assert_allclose(_by_frequency(b.eigenvalues), _by_frequency(a.eigenvalues), rtol=1e-8)


def test_identical_parts_turned_once_are_turned_right():
    """The assembly turns identical sub-elements into the frame once: the same matrices as turning each."""
    r = load_case("friswell-5.9.1", ["elements.0.divisions=4", "elements.3.divisions=3"])
    dofs = free_dofs(r)
    index = {d: i for i, d in enumerate(dofs)}
    for frame in ("rotating", "fixed"):
        got = assemble(r, frame).mats
        want: dict = {}
        for t in part_terms(r):
            rows = [index[d] for d in t.dofs]
            for key, v in to_frame(t.mats, t.dofs, t.frame, frame).items():
                want.setdefault(key, np.zeros((len(dofs), len(dofs))))[np.ix_(rows, rows)] += v
        for key, v in got.items():
            np.testing.assert_allclose(v, want[key], rtol=0, atol=1e-12 * np.abs(want[key]).max())


def _dense_rigid_body(elements, bearings) -> bool:
    """The rigid-body check as it was: the smallest eigenvalue of the layout's dense stiffness."""
    from anisorotor.model.elements import PLANE_V, PLANE_W, _hermite_stiffness

    n = 4 * (len(elements) + 1)
    k = np.zeros((n, n))
    scale = 1.0 / max(e.length for e in elements)
    for i, e in enumerate(elements):
        kh = _hermite_stiffness(e.length * scale)
        k[4 * i:4 * i + 8, 4 * i:4 * i + 8] += PLANE_W.T @ kh @ PLANE_W + PLANE_V.T @ kh @ PLANE_V
    held = set()
    for b in bearings:
        if isinstance(b, FlexibleBearing):
            k[4 * b.node:4 * b.node + 2, 4 * b.node:4 * b.node + 2] += np.eye(2)
        else:
            held |= {4 * b.node + d for d in b.fixed_dofs}
    free = [i for i in range(n) if i not in held]
    kf = k[np.ix_(free, free)]
    return bool(np.linalg.eigvalsh(kf)[0] <= 1e-9 * np.max(np.abs(np.diag(kf))))


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 5), st.lists(st.tuples(st.integers(0, 5), st.sampled_from(["pinned", "clamped", "flexible"])),
                                   min_size=0, max_size=3, unique_by=lambda x: x[0]),
       st.lists(st.floats(0.1, 2.0), min_size=5, max_size=5))
def test_rigid_body_check_matches_the_dense_one(n_el, supports, lengths):
    """The support layout check (two 2-column matrices, whatever the mesh) decides as the dense
    stiffness of the layout did, on small rotors."""
    supports = [(node, kind) for node, kind in supports if node <= n_el]
    els = [ShaftElement(lengths[i], Circle(0.04), 0.0, STEEL) for i in range(n_el)]
    brg = [FlexibleBearing(node, 1e6, 1e6) if kind == "flexible" else RigidSupport(node, kind)
           for node, kind in supports]
    held = {node for node, kind in supports if kind != "flexible"}
    disks = [Disk(i, 1.0, 0.01, 0.01) for i in range(n_el + 1) if i not in held][:1]
    if _dense_rigid_body(els, brg):
        with pytest.raises(RotorError, match="rigid body"):
            Rotor(els, disks, brg)
    else:
        Rotor(els, disks, brg)


def test_a_fine_mesh_is_not_a_mechanism():
    """The dense check's fixed threshold took a 500-element shaft on two bearings for a mechanism (its
    lowest bending eigenvalue falls as N^-4); the layout check does not depend on the mesh."""
    for n in (500, 2000):
        Rotor([ShaftElement(1.5 / n, Circle(0.05), 0.0, STEEL) for _ in range(n)], [],
              [FlexibleBearing(0, 2e7, 2e7), FlexibleBearing(n, 2e7, 2e7)])
    with pytest.raises(RotorError, match="rigid body"):
        Rotor([ShaftElement(1.5 / n, Circle(0.05), 0.0, STEEL) for _ in range(n)], [], [RigidSupport(n // 2)])


def test_a_large_model_forms_nothing_dense():
    """modal and campbell with modes=K on a 1000-element rotor (4004 coordinates): the peak of traced
    allocations stays far below one dense 4004 x 4004 matrix (128 MB; the state matrix is 513 MB)."""
    n = 1000
    els = [ShaftElement(1.5 / n, Circle(0.05), 0.0, STEEL) for _ in range(n)]
    brg = [FlexibleBearing(node, 2e7, 2e7, 500.0, 500.0) for node in (0, n)]
    modal(_pedestals(6, "distributed", 1.0, 0.0, 0.0), 0.0, modes=2)  # imports and caches, not counted
    dense = (4 * (n + 1)) ** 2 * 8
    tracemalloc.start()
    try:
        r = Rotor(els, [Disk(k * n // 4, 15.0, 0.25, 0.13) for k in (1, 2, 3)], brg,
                  model={"shaft": "distributed", "shear": True, "rotary_inertia": True})
        res = modal(r, 300.0, modes=6)
        modal_peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.reset_peak()
        cb = campbell(r, [0.0, 500.0], modes=4)
        campbell_peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert res.eigenvalues.size == 12 and cb.eigenvalues.shape == (2, 8)
    assert modal_peak < 0.3 * dense and campbell_peak < 0.3 * dense, (modal_peak / 1e6, campbell_peak / 1e6)


def _cli(*args):
    # in-process: the test is about the output and the exit status, not the process (tests/cli_inprocess.py)
    return cli_inprocess.run(*args)


def test_cli_modes():
    out = _cli("modal", "friswell-5.9.1", "--speed", "400", "--modes", "3", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert len(data["eigenvalues"]) == 6 and data["frame"] == "fixed"
    for bad, key in ((["--modes", "0"], "--modes"), (["--near", "5"], "--solver/--near"),
                     (["--modes", "2", "--near", "-1"], "--near"),
                     (["--modes", "2", "--solver", "fast"], "--solver")):
        out = _cli("modal", "friswell-5.9.1", *bad)
        assert out.returncode == 2 and key in out.stderr and len(out.stderr.strip().splitlines()) == 1


def test_modes_near_a_frequency():
    """``near``: the pairs whose frequencies are nearest it, the same by both routes (complex shift i near)."""
    r = load_case("friswell-5.9.1", REFINED + ["damping.external_coefficient=50"])
    a = modal(r, 300.0, modes=3, near=2000.0, solver="dense")
    b = modal(r, 300.0, modes=3, near=2000.0, solver="sparse")
    np.testing.assert_allclose(_by_frequency(b.eigenvalues), _by_frequency(a.eigenvalues), rtol=1e-8)
    full = np.abs(modal(r, 300.0, frame="fixed").eigenvalues.imag)
    w = np.unique(np.round(full, 6))
    nearest = np.sort(w[np.argsort(np.abs(w - 2000.0))[:3]])
    np.testing.assert_allclose(np.sort(np.abs(a.eigenvalues.imag))[::2], nearest, rtol=1e-6)


def test_sparse_campbell_of_speed_tabulated_bearings():
    """Cross-coupling tabulated over speed on a massless shaft: the sparse sweep rebuilds the equations at
    every speed and reads omega_1 at rest, as the dense route; NaN where the table starts above rest."""
    r = load_case("cross-coupled", ["elements.0.divisions=10", "elements.1.divisions=10"])
    speeds = np.linspace(0.0, 1600.0, 5)
    a, b = campbell(r, speeds, modes=2, solver="dense"), campbell(r, speeds, modes=2, solver="sparse")
    d = np.abs(a.eigenvalues[:, :, None] - b.eigenvalues[:, None, :]).max(axis=0) / np.abs(a.eigenvalues).max()
    assert np.all(d.min(axis=0) < 1e-8)
    assert b.omega1 == pytest.approx(a.omega1, rel=1e-9)
    late = load_case("cross-coupled", ["elements.0.divisions=10", "bearings.1.speeds=[100.0, 2000.0]"])
    assert np.isnan(campbell(late, [200.0, 300.0], modes=2, solver="sparse").omega1)
