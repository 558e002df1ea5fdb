"""Eigenvalue scans of large time-invariant rotors on a modal basis with error control (issue 13)."""

import json

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from anisorotor import Disk, FlexibleBearing, Material, Rotor, ShaftElement
from anisorotor.cli import main
from anisorotor.equations import equations
from anisorotor.reduction.growth import growth_basis, reduces
from anisorotor.analysis.modal import natural_frequencies
from anisorotor.analysis.response import steady_state
from anisorotor.numerics.scanning import GROWTH_TOL, growing
from anisorotor.analysis.eigen_stability import growth_rate, stability_chart, unstable_intervals
from anisorotor.model.sections import FlattedCircle

STEEL = Material(211e9, 7810.0, 81.2e9)


def _rotor(n_el, spacing, k, damping, twist_deg, disk, mass):
    """A flatted distributed Timoshenko shaft (1.5 m, 50 mm) on isotropic damped bearings, one disk: a rotating
    asymmetry, time-invariant in the rotating frame."""
    turn = np.radians(twist_deg) / n_el
    els = [ShaftElement(1.5 / n_el, FlattedCircle(0.05, spacing), turn * i, STEEL) for i in range(n_el)]
    return Rotor(els, [Disk(disk, mass, 0.25, 0.13)], [FlexibleBearing(n, k, k, damping, damping) for n in (0, n_el)],
                 model={"shaft": "distributed", "shear": True, "rotary_inertia": True})


def test_reduced_scan_finds_the_unreduced_intervals():
    """30 elements (248 states, reduced by default): the unstable interval between the two critical speeds of
    the flatted shaft comes out of the reduced scan as out of every eigenvalue, to 1e-6 relative, on a basis a
    fraction of the equations' size."""
    rotor = _rotor(30, 0.04, 1e7, 500.0, 0.0, 15, 15.0)
    red = unstable_intervals(rotor, 100.0, 200.0, n_grid=101)
    full = unstable_intervals(rotor, 100.0, 200.0, n_grid=101, reduce=False)
    assert full.reduction is None
    info = red.reduction
    assert info.basis < info.full / 2 and info.full == 124 and info.checked_speeds > 40
    assert len(full.unstable) == 1 and len(red.unstable) == 1
    np.testing.assert_allclose(red.unstable, full.unstable, rtol=1e-6)
    wn = red.natural_frequencies  # the basis's lowest (up to 4 x the top speed), of the full equations
    assert wn.size == 2
    np.testing.assert_allclose(wn, full.natural_frequencies[:2], rtol=1e-10)
    ds = red.to_xarray()
    assert ds.attrs["reduction_basis"] == info.basis


@settings(max_examples=4, deadline=None)
@given(n_el=st.integers(4, 7), spacing=st.floats(0.03, 0.049), k=st.floats(5e6, 5e7), damping=st.floats(50.0, 1000.0),
       twist=st.floats(0.0, 30.0), disk=st.floats(0.25, 0.75), mass=st.floats(5.0, 20.0))
@example(n_el=5, spacing=0.03125, k=12582416.0, damping=59.0, twist=0.0, disk=0.25, mass=5.0)  # nested: 2 x tol
def test_reduced_growth_classifies_as_the_unreduced_within_its_estimate(n_el, spacing, k, damping, twist, disk, mass):
    """Random small rotors, the reduction forced: at every speed up to 3 omega_1 the reduced scan classifies as
    every eigenvalue of the full equations does, against their threshold (GROWTH_TOL max|lambda|), and the
    estimate checked against the unreduced equations bounds the error of max Re(lambda).  The change from the
    next smaller basis alone does not (the @example: 4.1e-5 for an error of 9.07e-5 at 272 rad/s)."""
    rotor = _rotor(n_el, spacing, k, damping, twist, min(n_el - 1, max(1, round(disk * n_el))), mass)
    eq = equations(rotor)
    speeds = np.linspace(0.0, 3.0, 61) * natural_frequencies(rotor)[0]
    red = growth_basis(eq, speeds)
    g, scale = growth_rate(eq, speeds)
    np.testing.assert_allclose(red.scale, scale, rtol=0.05)  # the full max |lambda|: left-out modes estimated
    np.testing.assert_array_equal(growing(red.growth, red.scale), growing(g, scale))
    _, est = red.checked(speeds, red.growth)
    err = np.abs(red.growth - g)
    assert np.all(err <= est * (1 + 1e-6) + 1e-12 * scale), (err / np.maximum(est, 1e-300)).max()
    np.testing.assert_array_equal(red.growth, growth_rate(red.equations, speeds)[0])


def test_reduces_by_default_above_100_states_only():
    small = equations(_rotor(6, 0.04, 1e7, 500.0, 0.0, 3, 15.0))
    large = equations(_rotor(20, 0.04, 1e7, 500.0, 0.0, 10, 15.0))
    assert (2 * small.n, 2 * large.n) == (56, 168)
    assert not reduces(small, None) and reduces(large, None) and reduces(small, True) and not reduces(large, False)


def test_steady_state_check_of_a_large_rotor_is_reduced():
    """The steady state's stability check of a 30-element time-invariant rotor, reduced by default: the same
    verdict as every eigenvalue at each speed, the spectral radius within its estimate (checked against the
    unreduced equations), and between the two critical speeds of the flatted shaft, where a low mode grows,
    the same to 1e-6; no steady state there."""
    rotor = _rotor(30, 0.04, 1e7, 500.0, 0.0, 15, 15.0)
    speeds = np.array([60.0, 170.0, 300.0])
    red, full = steady_state(rotor, speeds), steady_state(rotor, speeds, reduce=False)
    assert np.all(red.basis > 0) and np.all(red.basis < 124) and np.all(full.basis == 0)
    np.testing.assert_array_equal(red.stable, [True, False, True])
    np.testing.assert_array_equal(full.stable, red.stable)
    assert np.all(np.abs(red.spectral_radius - full.spectral_radius) <= red.reduction_estimate + 1e-12)
    assert abs(red.spectral_radius[1] - full.spectral_radius[1]) <= 1e-6 and red.spectral_radius[1] > 1.001
    assert np.isnan(red.peak[1, 0]) and np.isfinite(red.peak[0, 0])


def test_checked_estimate_bounds_the_error_where_a_high_mode_decides():
    """The 30-element rotor at stable speeds, where a lightly damped mode of the mesh (297843 rad/s) sets
    max Re(lambda) and every nested basis gets its decay wrong alike (-2.1e-5 against -1.2e-4 .. -2.6e-3 1/s):
    the nested estimate misses it (the known limit), the check against the unreduced equations (the eigenvalue
    nearest the reduced dominant one, by shift-invert) does not."""
    rotor = _rotor(30, 0.04, 1e7, 500.0, 0.0, 15, 15.0)
    eq, speeds = equations(rotor), np.array([60.0, 300.0])
    red = growth_basis(eq, speeds)
    g, scale = growth_rate(eq, speeds)
    err = np.abs(red.growth - g)
    assert np.all(err > 100 * red.estimate)  # what the nested bases alone say
    growth, est = red.checked(speeds, red.growth)
    assert np.all(np.abs(growth - g) <= est + GROWTH_TOL * scale) and np.all(est >= 0.9 * err)
    assert np.all(red.refined(speeds).real <= g + GROWTH_TOL * scale)  # one of the full equations' eigenvalues


def test_cli_stability_reports_the_reduction(capsys):
    argv = ["stability", "model3", "--from", "0", "--to", "400", "--grid", "101", "--json", "--set",
            'model.shaft="distributed"', "--set", "material.density=7800", "--set", "elements.0.divisions=14"]
    assert main(argv) == 0
    red = json.loads(capsys.readouterr().out)
    assert main(argv + ["--no-reduce"]) == 0
    full = json.loads(capsys.readouterr().out)
    assert red["reduction"]["basis"] < red["reduction"]["full"] == 60 and "reduction" not in full
    np.testing.assert_allclose(red["unstable"], full["unstable"], rtol=1e-6)


def test_reduced_chart_has_the_unreduced_cells():
    """A chart of the 30-element rotor over the flats' spacing: the rows reduced by default give every cell the
    unreduced rows give, and say their bases."""
    def build(spacing):
        return _rotor(30, spacing, 1e7, 500.0, 0.0, 15, 15.0)

    speeds = np.linspace(100.0, 200.0, 81)
    red = stability_chart(build, "spacing", [0.035, 0.04, 0.045], speeds)
    full = stability_chart(build, "spacing", [0.035, 0.04, 0.045], speeds, reduce=False)
    assert full.basis is None and red.basis.shape == (3,) and np.all(red.basis < 124)
    assert red.unstable.sum() > 10
    np.testing.assert_array_equal(red.unstable, full.unstable)
    assert red.to_dict()["basis"] == red.basis.tolist() and "basis" in red.to_xarray()


def test_eigen_growth_in_batches_is_the_whole_stack(monkeypatch):
    """Batches bounded in memory (here one or two state matrices each) give what one stack of every speed does."""
    import anisorotor.numerics.scanning as scanning

    eq = equations(_rotor(6, 0.04, 1e7, 500.0, 10.0, 3, 15.0))
    speeds = np.linspace(0.0, 400.0, 7)
    lam = np.linalg.eigvals(eq.state_matrix(speeds))
    monkeypatch.setattr(scanning, "BATCH_BYTES", 2 * 8 * (2 * eq.n) ** 2)
    g, scale = scanning.eigen_growth(eq, speeds)
    np.testing.assert_array_equal(g, lam.real.max(axis=-1))
    np.testing.assert_array_equal(scale, np.abs(lam).max(axis=-1))


def test_cli_chart_reports_its_reduced_rows(capsys):
    argv = ["chart", "model3", "--vary", "sections.flat.anisotropy=0.2:0.3:2", "--from", "0", "--to", "400",
            "--steps", "41", "--set", 'model.shaft="distributed"', "--set", "material.density=7800", "--set",
            "elements.0.divisions=14"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "2 of 2 rows reduced: 16..16 coordinates" in out and "--no-reduce: none" in out
    assert main(argv + ["--no-reduce"]) == 0
    assert "reduced" not in capsys.readouterr().out
