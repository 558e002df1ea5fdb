"""Floquet of large models: steps chosen from the accuracy, BLAS kernel, modal reduction with error control."""

import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anisorotor import Disk, FlexibleBearing, Material, Rotor, ShaftElement, load_case
from anisorotor.numerics.floquet_kernels import monodromy
from anisorotor.cli import main
from anisorotor.equations import equations
from anisorotor.reduction.modal_space import ModalSpace
from anisorotor.analysis.floquet import PRIOR_LIMIT, Floquet, floquet, floquet_unstable_intervals
from anisorotor.analysis.modal import natural_frequencies
from anisorotor.model.sections import FlattedCircle
from anisorotor.analysis.modal import rest_frequencies

STEEL = Material(211e9, 7810.0, 81.2e9)


def _rotor(n_el, spacing, kz, ky, damping, twist_deg, disk_node, disk_mass):
    """A flatted distributed Timoshenko shaft (1 m, 50 mm) on anisotropic damped bearings, one disk."""
    turn = np.radians(twist_deg) / n_el
    els = [ShaftElement(1.0 / n_el, FlattedCircle(0.05, spacing), turn * i, STEEL) for i in range(n_el)]
    return Rotor(els, [Disk(disk_node, disk_mass, 0.1, 0.06)],
                 [FlexibleBearing(0, kz, ky, damping, damping), FlexibleBearing(n_el, ky, kz, damping, damping)],
                 model={"shaft": "distributed", "shear": True, "rotary_inertia": True})


@settings(max_examples=3, deadline=None)
@given(n_el=st.integers(4, 6), spacing=st.floats(0.03, 0.049), kz=st.floats(5e6, 5e7), ky=st.floats(5e6, 5e7),
       damping=st.floats(50.0, 1000.0), twist=st.floats(0.0, 30.0), ratio=st.floats(0.5, 2.5),
       disk=st.floats(0.25, 0.75), mass=st.floats(5.0, 20.0))
def test_reduction_estimate_bounds_the_error(n_el, spacing, kz, ky, damping, twist, ratio, disk, mass):
    """On random small periodic rotors the reduced spectral radius lies within the reduction's estimate (plus
    the two integrations' own estimates, and round-off: 1e-12) of the unreduced one, and every multiplier of
    the full equations is there (the left-out modes as estimates)."""
    rotor = _rotor(n_el, spacing, kz, ky, damping, twist, min(n_el - 1, max(1, round(disk * n_el))), mass)
    speed = ratio * natural_frequencies(rotor)[0]
    red = floquet(rotor, speed, reduce=True, accuracy=1e-6)
    full = floquet(rotor, speed, reduce=False, accuracy=1e-8)
    assert red.basis_size is not None and full.basis_size is None
    assert red.multipliers.size == full.multipliers.size
    err = abs(red.spectral_radius - full.spectral_radius)
    bound = red.reduction_estimate + red.error_estimate + full.error_estimate + 1e-12
    assert err <= bound, (err, red.reduction_estimate)


def test_reduced_multiplier_of_a_200_element_rotor_is_one_of_the_unreduced_equations():
    """The benchmark rotor of issue 13 at 200 elements (1608 states: a 1.5 m flatted distributed shaft, the flats
    twisted by 30 deg along it, three disks, anisotropic damped bearings) at 140 rad/s, where it is unstable: the
    reduced dominant multiplier (default reduction, accuracy 1e-6) is a multiplier of the unreduced equations,
    found by the second route, the sparse Hill solver near its exponent, to the accuracy asked for.  It checks
    that the reduced multiplier is the full equations', not that no other is larger."""
    from anisorotor.analysis.hill import hill

    n = 200
    els = [ShaftElement(1.5 / n, FlattedCircle(0.05, 0.04), np.radians(30.0) * i / (n - 1), STEEL) for i in range(n)]
    rotor = Rotor(els, [Disk(k * n // 4, 15.0, 0.25, 0.13) for k in (1, 2, 3)],
                  [FlexibleBearing(node, 1e7, 2e7, 500.0, 500.0) for node in (0, n)],
                  model={"shaft": "distributed", "shear": True, "rotary_inertia": True})
    red = floquet(rotor, 140.0, accuracy=1e-6, check=False)
    assert red.basis_size is not None and 2 * red.basis_size < red.multipliers.size
    mu = red.multipliers[np.argmax(np.abs(red.multipliers))]
    assert red.spectral_radius > 1.2  # unstable: a low mode's multiplier, not one of the mesh's near the circle
    shift = np.log(complex(mu)) / red.period  # the principal copy, 16 harmonics (the package's check shifts there too)
    full = hill(rotor, 140.0, solver="sparse", shifts=[shift], k=4, truncation=16, check=False)
    near = full.multipliers[np.argmin(np.abs(full.multipliers - mu))]
    assert abs(near - mu) <= 1e-6 and abs(abs(near) - red.spectral_radius) <= 1e-6, (near, mu)
    # and the reduction's estimate, which takes a Hill check of its own, covers this one's distance
    assert abs(abs(near) - red.spectral_radius) <= red.reduction_estimate + 1e-12, red.reduction_estimate


def test_reduction_estimate_finds_the_error_where_a_high_mode_decides():
    """A flatted shaft on isotropic damped bearings (time-invariant in the rotating frame, 248 states): the
    spectral radius is set by a lightly damped high mode of the mesh (297843 rad/s) whose decay every nested basis
    gets wrong alike (-2.1e-5 against -1.2e-4 1/s at 60 rad/s), so the change between bases says 1e-11 where rho
    is off by 5e-6 to 3e-5.  For time-invariant equations the estimate also takes the distance to the unreduced
    equations' eigenvalue nearest the reduced dominant one (shift-invert): it is then the error itself, to the
    shift-invert's round-off (1e-12 of 5e-6 here)."""
    rotor = _high_mode_rotor(1e7)
    assert not equations(rotor).is_periodic
    for speed in (60.0, 300.0):
        _assert_estimate_is_the_error(rotor, speed)


def _high_mode_rotor(ky):
    """The flatted 30-element shaft of the test above, one disk, bearings of 1e7 / ``ky`` N/m, 500 N s/m."""
    els = [ShaftElement(1.5 / 30, FlattedCircle(0.05, 0.04), 0.0, STEEL) for _ in range(30)]
    brg = [FlexibleBearing(node, 1e7, ky, 500.0, 500.0) for node in (0, 30)]
    return Rotor(els, [Disk(15, 15.0, 0.25, 0.13)], brg,
                 model={"shaft": "distributed", "shear": True, "rotary_inertia": True})


def _assert_estimate_is_the_error(rotor, speed):
    """The reduced spectral radius is off the unreduced monodromy's by more than the accuracy, and the reduction's
    estimate is that error to 1e-5 relative; returns the error."""
    red = floquet(rotor, speed, accuracy=1e-6)
    full = floquet(rotor, speed, reduce=False, accuracy=1e-8)
    assert red.basis_size is not None
    err = abs(red.spectral_radius - full.spectral_radius)
    assert err > 1e-6 and abs(red.reduction_estimate - err) <= 1e-5 * err, (err, red.reduction_estimate)
    return err


def test_periodic_reduction_estimate_finds_the_error_where_a_high_mode_decides():
    """The rotor above on bearings of 1e7 / 1.02e7 N/m: periodic in both frames, and the same lightly damped mesh
    mode decides (nested estimate 4e-11 where rho is off by 2.7e-5 at 300 rad/s).  For periodic equations the
    estimate takes the distance to the unreduced multiplier nearest the reduced dominant one, by the sparse Hill
    solver near its central exponent: the error against the unreduced monodromy (a third route), to 1e-5
    relative (3e-9 measured)."""
    rotor = _high_mode_rotor(1.02e7)
    assert equations(rotor).is_periodic
    err = _assert_estimate_is_the_error(rotor, 300.0)
    # a scan checks its boundaries and a few of its speeds (the first, 300 rad/s, among them) the same way
    scan = floquet_unstable_intervals(rotor, 300.0, 310.0, n_grid=3, accuracy=1e-6)
    info = scan.reduction
    assert info.checked_speeds >= 3 and info.estimate < 1e-9 and info.checked >= (1 - 1e-5) * err, info
    # its natural frequencies at rest: the lowest, up to 4 x the top speed, by shift-invert; the dense ones'
    dense = rest_frequencies(equations(rotor))
    assert 0 < scan.natural_frequencies.size < dense.size and dense[scan.natural_frequencies.size] > 4 * 310.0
    np.testing.assert_allclose(scan.natural_frequencies, dense[: scan.natural_frequencies.size], rtol=1e-10)


def test_steps_from_the_accuracy_meet_it():
    """A stiff model (distributed shaft: the fastest mode hundreds of times the speed) where the rule of the fastest
    mode asks for far more steps than needed: the steps chosen a posteriori meet the accuracy against many
    steps, with a fraction of the rule's steps."""
    rotor = _rotor(4, 0.04, 1e7, 2e7, 500.0, 0.0, 2, 15.0)
    fq = Floquet(rotor)
    speeds = np.array([60.0, 150.0])
    acc = 1e-7
    prior = fq.steps(speeds, acc)
    assert np.all(prior > PRIOR_LIMIT)
    res = fq.multipliers(speeds, accuracy=acc)
    ref = fq.multipliers(speeds, steps=2048)
    assert np.all(res.steps <= prior / 4) and np.all(res.estimate <= acc)
    for mu, mu_ref in zip(res.values, ref.values):
        c = np.abs(mu[:, None] - mu_ref[None, :])
        from scipy.optimize import linear_sum_assignment

        i, j = linear_sum_assignment(c)
        assert c[i, j].max() <= acc


def test_kernels_and_pieces_agree(monkeypatch):
    """The compiled kernel (BLAS products), the BLAS-stack and the plain numpy routes give the same monodromy,
    and a grid made and used in pieces gives what the cached grid does."""
    fq = Floquet(load_case("flexible5-mu03"))
    (g0, g1, g2), h, _ = fq.grid(32)
    speeds = np.array([80.0, 140.0])
    ref = monodromy(g0, g1, g2, speeds, h, "numpy")
    for backend in ("numba", "loops", "blas"):
        np.testing.assert_allclose(monodromy(g0, g1, g2, speeds, h, backend), ref, rtol=0, atol=1e-11)
    whole = fq._psi(32, speeds)
    piece_bytes = 3 * 2 * fq.n_state**2 * 8 * 7
    monkeypatch.setattr(sys.modules["anisorotor.analysis.monodromy"], "PIECE_BYTES", piece_bytes)
    assert fq._pieces(32) == 5  # 7 steps a piece
    np.testing.assert_allclose(fq._psi(32, speeds, stream=True), whole, rtol=0, atol=1e-12)


def test_state_coefficients_equal_three_speeds():
    """The direct blocks of A0, A1, A2 equal the state matrix's speed polynomial through three speeds."""
    pm = equations(load_case("flexible3-mu03")).at_phase(np.linspace(0.0, 3.0, 5))
    a = pm.state_matrix(np.array([0.0, 1.0, -1.0]))
    for x, y in zip(pm.state_coefficients(), (a[0], 0.5 * (a[1] - a[2]), 0.5 * (a[1] + a[2]) - a[0])):
        np.testing.assert_allclose(x, y, rtol=0, atol=1e-9 * np.abs(y).max())


def test_modal_space_bases():
    """Bases are mass-orthonormal, hold partners together, and with the left-out modes count every mode."""
    eq = equations(_rotor(8, 0.04, 1e7, 2e7, 500.0, 10.0, 4, 15.0))
    space = ModalSpace(eq)
    assert space.static_size == 4  # the two bearings' translations vary with the phase (rotating frame)
    m = space.mean["M"]
    for k in (4, 8, 12):
        b = space.basis(k)
        np.testing.assert_allclose(b.T @ m @ b, np.eye(b.shape[1]), atol=1e-9)
        chosen = space.selected(k)
        partners = space.partner[chosen]
        assert np.all(np.isin(partners[partners >= 0], chosen))
        assert b.shape[1] + space.omitted(k).size == space.n


def test_large_rotor_reduces_by_default():
    """Above REDUCE_ABOVE states floquet() reduces (no state matrix of the full model), reports the basis and the
    estimate, and agrees with the unreduced result within them; reduce=False does not reduce."""
    rotor = _rotor(14, 0.04, 1e7, 2e7, 500.0, 0.0, 7, 15.0)
    speed = 1.1 * natural_frequencies(rotor)[0]
    red = floquet(rotor, speed, accuracy=1e-6)
    assert red.basis_size is not None and red.basis_size < 60 and red.monodromy.shape[0] == 2 * red.basis_size
    assert red.multipliers.size == 4 * 15 * 2  # every state of the full equations
    d = red.to_dict()
    assert d["basis_size"] == red.basis_size and d["reduction_estimate"] == red.reduction_estimate
    assert floquet(load_case("flexible3-mu03"), 80.0).basis_size is None  # small: as it is


@pytest.mark.parametrize("argv, key", [
    (["stability", "flexible3-mu03", "--from", "70", "--to", "110", "--method", "hill", "--no-reduce"],
     "--no-reduce"),
    # 8 states: nothing reduces it (the unreduced route of a large model: test_cli_options' floquet --no-reduce)
    (["floquet", "flexible3-mu03", "--speed", "87", "--no-reduce", "--json"], "--no-reduce: the model has 8 states"),
])
def test_cli_no_reduce_refused_where_meaningless(argv, key, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and key in err[0], err


def test_reduced_floquet_chart_has_the_unreduced_cells():
    """A Floquet chart of a periodic rotor above 100 states: its rows reduced by default (a row's grid once
    took the reduced monodromy's eigenvalues, without the modes left out, and the refinement's multipliers did
    not match them: the chart failed), the same cells as unreduced rows, the basis reported."""
    from anisorotor.analysis.floquet import floquet_chart

    def build(spacing):
        return _rotor(14, spacing, 1e7, 2e7, 500.0, 0.0, 7, 15.0)

    speeds = np.array([60.0, 140.0, 300.0])
    red = floquet_chart(build, "spacing", [0.04], speeds, resolution=2.0)
    full = floquet_chart(build, "spacing", [0.04], speeds, resolution=2.0, reduce=False)
    assert full.basis is None and red.basis.tolist() == [20] and red.to_dict()["basis"] == [20]
    np.testing.assert_array_equal(red.unstable, full.unstable)
    assert red.unstable.tolist() == [[False, False, True]]
    np.testing.assert_allclose(red.spectral_radius, full.spectral_radius, rtol=0, atol=1e-6)
    # the row checked on the unreduced equations (sparse Hill) at its three speeds and its boundary
    assert full.checked is None and red.checked_speeds == 4 and red.to_dict()["checked"] == red.checked
    assert np.abs(red.spectral_radius - full.spectral_radius).max() <= red.checked + 2e-6  # + both integrations


def test_check_of_a_parametric_resonance_finds_the_unreduced_multiplier():
    """Fig. 2.18a's rotor on a distributed shaft of 14 elements (128 states, reduced), mu_W = 0.2, at 90 rad/s,
    inside its first unstable region: the dominant multiplier (|mu| = 1.0495) couples two modes, and no single
    mode's estimate lies near it (the nearest, a mesh mode's, is 0.09 off).  The check once shifted Hill to that
    mesh mode's copy, beyond the truncation, found a multiplier on the unit circle and reported an error of 0.05
    where the reduced and the unreduced monodromy agree to 1e-9; it now also shifts to the principal copy."""
    rotor = load_case("flexible3-mu03", ['model.shaft="distributed"', "material.density=7800",
                                         "elements.0.divisions=14", "sections.flat.anisotropy=0.2"])
    red, full = floquet(rotor, 90.0), floquet(rotor, 90.0, reduce=False)
    assert red.basis_size is not None and full.basis_size is None
    assert abs(red.spectral_radius - 1.0495439) < 1e-6
    assert abs(red.spectral_radius - full.spectral_radius) <= red.reduction_estimate + 1e-8
    assert red.reduction_estimate < 1e-7


def test_dominant_shape_on_the_reduced_equations_is_the_unreduced_one():
    """The dominant multiplier's shape of a reduced Floquet result, taken to every node from the modal basis (with
    the phase-wise condensed bearings' motion), is the unreduced result's: the same node displacements and whirl."""
    rotor = load_case("flexible3-mu03", ["damping.external_ratio=0.05"])
    for speed in (60.0, 140.0):
        red, full = floquet(rotor, speed, reduce=True), floquet(rotor, speed, reduce=False)
        assert red.basis_size is not None and full.basis_size is None
        a, b = red.dominant, full.dominant
        assert a.whirl == b.whirl and a.whirl is not None and a.nodes.tolist() == b.nodes.tolist()
        np.testing.assert_allclose(np.abs(a.zeta), np.abs(b.zeta), atol=1e-7)
        np.testing.assert_allclose(np.abs(a.eta), np.abs(b.eta), atol=1e-7)


def test_reduce_on_condensed_periodic_equations_gives_the_unreduced_intervals():
    """flexible7-mu03's massless anisotropic bearings are condensed phase by phase (a PeriodicSystem); asked to
    reduce, the scan's rest frequencies came from a LinearSystem-only path (AttributeError: no 'mass').  Its
    modal space holds every mode: the same intervals and frequencies as without reduction."""
    rotor = load_case("flexible7-mu03")
    red = floquet_unstable_intervals(rotor, 60.0, 110.0, n_grid=21, reduce=True)
    full = floquet_unstable_intervals(rotor, 60.0, 110.0, n_grid=21, reduce=False)
    assert red.reduction is not None and len(red.unstable) == len(full.unstable) > 0
    assert np.allclose(red.unstable, full.unstable, rtol=1e-9)
    low = red.natural_frequencies  # those up to the basis's reach of the scan
    assert low.size >= 2 and np.allclose(low, full.natural_frequencies[:low.size], rtol=1e-9)
