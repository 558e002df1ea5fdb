"""A few modes of a large rotor: shift-invert Arnoldi on the sparse equations against the dense solver."""

import json
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anisorotor import Disk, Rotor, ShaftElement, load_case
from anisorotor.elements import STEEL, FlexibleBearing
from anisorotor.equations import assemble, equations, sparse_equations
from anisorotor.modal import campbell, modal
from anisorotor.sections import Circle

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
    assert 2 * equations(r).n > 600  # the automatic choice is the sparse route here
    for speed in (0.0, 400.0, 1200.0):
        a = modal(r, speed, modes=6, solver="dense")
        b = modal(r, speed, modes=6)
        np.testing.assert_allclose(_by_frequency(b.eigenvalues), _by_frequency(a.eigenvalues), rtol=1e-8)
        assert b.left is None and b.eigenvalues.size == 12
        np.testing.assert_array_equal(np.sort(a.whirl), np.sort(b.whirl))


def test_sparse_campbell_tracks_the_same_curves():
    r = load_case("friswell-5.9.1", REFINED)
    speeds = np.linspace(0.0, 1000.0, 11)
    a = campbell(r, speeds, modes=4, solver="dense")
    b = campbell(r, speeds, modes=4)
    assert a.frame == b.frame == "fixed"
    # every tracked column of one is a tracked column of the other, over the whole sweep
    d = np.abs(a.eigenvalues[:, :, None] - b.eigenvalues[:, None, :]).max(axis=0) / np.abs(a.eigenvalues).max()
    assert np.all(d.min(axis=0) < 1e-8)
    assert b.omega1 == pytest.approx(a.omega1, rel=1e-9)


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
    with pytest.raises(ValueError, match="inertia on every coordinate"):
        sparse_equations(load_case("model3"))
    with pytest.raises(ValueError, match="external_coefficient only"):
        sparse_equations(load_case("friswell-5.9.1", ["damping.external_ratio=0.01"]))


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "anisorotor", *args], capture_output=True, text=True, timeout=300)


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
