"""A reduced Floquet scan's reuse: each speed's first basis from the speeds near it, the estimate's comparison taken
from the climb, the scan's multipliers kept for its boundaries and checks, every boundary found in one batch."""

import numpy as np
import pytest

from anisorotor import Disk, FlexibleBearing, Material, Rotor, ShaftElement
from anisorotor.analysis.tongues import spectra
from anisorotor.analysis.floquet import (INTERVAL_ACCURACY, ReducedFloquet, floquet_unstable_intervals,
                                         multipliers_of, rho_indicator)
from anisorotor.model.sections import FlattedCircle
from anisorotor.numerics.scanning import boundaries, boundary, intervals_from_mask, outside_unit_circle
from anisorotor.reduction.ladder import first_level

STEEL = Material(211e9, 7810.0, 81.2e9)


def _flatted(n: int) -> Rotor:
    """benchmarks/large_periodic.py's flatted rotor on ``n`` elements: unstable between its two first criticals."""
    els = [ShaftElement(1.5 / n, FlattedCircle(0.05, 0.04), 0.0, STEEL) for _ in range(n)]
    disks = [Disk(k * n // 4, 15.0, 0.25, 0.13) for k in (1, 2, 3)]
    brg = [FlexibleBearing(node, 1e7, 2e7, 500.0, 500.0) for node in (0, n)]
    return Rotor(els, disks, brg, model={"shaft": "distributed", "shear": True, "rotary_inertia": True})


class _HighestStart(ReducedFloquet):
    """The previous route: every call starts at the highest level any call needed before."""

    def _starts(self, speeds):
        base = first_level(self.sizes, self.space.frequencies, float(np.max(speeds)))
        return np.full(speeds.size, max(self.level, base))


def _previous_intervals(fq, lo, hi, n_grid, resolution):
    """The previous route's intervals of a scan without refinement (the grid finer than ``resolution``): the grid in
    the scan's pieces on the highest-level start, every boundary by Brent, each end evaluated again."""
    grid = np.linspace(lo, hi, n_grid)
    mult = multipliers_of(fq, None, INTERVAL_ACCURACY)
    rho = np.concatenate([np.abs(spectra(mult(c))[0]).max(axis=1) for c in np.array_split(grid, min(20, n_grid))])
    f = rho_indicator(mult)
    return intervals_from_mask(grid, outside_unit_circle(rho), lambda a, b: boundary(f, a, b, 1e-6))


def test_scan_reuse_gives_the_previous_routes_intervals():
    """Over the instability between the two criticals of an 8-element flatted rotor (reduced), the scan gives the
    previous route's intervals to the boundaries' tolerance, reports the same resolution, and its stable speeds
    past the tongue settle on a smaller basis than the highest the tongue needed."""
    rotor = _flatted(8)
    lo, hi, n_grid, resolution = 121.0, 150.0, 30, 0.02  # 1 rad/s cells, no wider than the target: unrefined
    new = floquet_unstable_intervals(rotor, lo, hi, n_grid=n_grid, reduce=True, resolution=resolution)
    old = _previous_intervals(_HighestStart(rotor), lo, hi, n_grid, resolution)
    assert len(new.unstable) == len(old) == 1
    for (a, b), (c, d) in zip(new.unstable, old):
        assert abs(a - c) <= 2e-6 * max(abs(c), 1.0) and abs(b - d) <= 2e-6 * max(abs(d), 1.0)
    assert new.scan.points == n_grid and new.scan.flagged_cells == 0 or new.scan.resolution <= resolution * 122
    assert new.reduction is not None and new.reduction.checked is not None and new.reduction.checked < 1e-5

    fq = ReducedFloquet(rotor)
    speeds = np.linspace(lo, 175.0, 28)  # in pieces as a scan's grid; the last two pieces stable
    res = [fq.multipliers(c, accuracy=INTERVAL_ACCURACY) for c in np.array_split(speeds, 7)]
    basis = np.concatenate([r.basis for r in res])
    rho = np.concatenate([r.spectral_radius for r in res])
    unstable = outside_unit_circle(rho)
    assert unstable.any() and not unstable[-1]
    assert basis[-1] < basis[unstable].max()  # past the tongue: a smaller basis again (the previous route kept it)
    assert all(np.all(r.reduction_estimate <= INTERVAL_ACCURACY) for r in res)


def test_the_estimates_comparison_taken_from_the_climb_is_the_one_computed_again():
    """Where a speed climbs past its first basis, its estimate compares with the basis below on the same steps: the
    value kept from the climb equals that basis's spectral radius integrated again on those steps, bit for bit."""
    fq = ReducedFloquet(_flatted(16))
    speeds = np.array([130.0, 135.0, 140.0])  # inside the tongue: the first basis does not settle, nor every mode
    res = fq.multipliers(speeds, accuracy=INTERVAL_ACCURACY)
    assert np.all(res.basis > fq.space.size(fq.sizes[first_level(fq.sizes, fq.space.frequencies, 140.0)]))
    assert np.all(res.basis < fq.space.n) and np.all(res.reduction_estimate > 0)
    for i in range(speeds.size):
        lv = next(j for j, k in enumerate(fq.sizes) if fq.engine(k).n_state // 2 == res.basis[i])
        again = fq._radius(lv - 1, speeds[i:i + 1], res.steps[i:i + 1], "auto")[0]
        assert res.reduction_estimate[i] == abs(res.spectral_radius[i] - again)


def test_starts_follow_the_levels_settled_and_proved_nearby():
    """A speed between two evaluated ones starts on the larger level they settled on, one beyond them on the level
    proved at the nearest, one evaluated before on its own; never below the first level."""
    fq = ReducedFloquet(_flatted(8))
    base = first_level(fq.sizes, fq.space.frequencies, 200.0)
    fq._seen = (np.array([100.0, 130.0, 140.0, 170.0]), np.array([1, 3, 2, 1]), np.array([-1, 3, -1, -1]))
    got = fq._starts(np.array([90.0, 120.0, 130.0, 135.0, 150.0, 200.0]))
    assert got.tolist() == [base, max(base, 3), max(base, 3), max(base, 3), max(base, 2), base]
    fq._seen = (np.array([100.0, 130.0]), np.array([3, 3]), np.array([3, 3]))
    assert fq._starts(np.array([140.0, 150.0])).tolist() == [max(base, 3)] * 2  # the next piece of a tongue
    fq._seen = (np.array([100.0, 130.0, 140.0, 170.0]), np.array([1, 3, 2, 1]), np.array([-1, 3, -1, -1]))
    fq._record(np.array([130.0, 150.0]), np.array([1, 2]), np.array([-1, 2]))
    assert fq._seen[0].tolist() == [100.0, 130.0, 140.0, 150.0, 170.0]
    assert fq._seen[1].tolist() == [1, 3, 2, 2, 1] and fq._seen[2].tolist() == [-1, 3, -1, 2, -1]  # 130's stays


@pytest.mark.parametrize("points", [1, 2, 3])
def test_batched_boundaries_meet_brents_tolerance(points):
    """Every boundary at once lands within the tolerance of the one found by Brent alone, a flat stable side (the
    indicator -tol, as an undamped rotor's) and a sign-less cell included, each end's value taken as given."""
    rtol = 1e-6
    calls = []

    def f(x):
        x = np.asarray(x, dtype=float)
        calls.append(x.size)
        return np.where(x < 123.15, -1e-6, np.sqrt(np.clip(x - 123.15, 0.0, None)) * 0.3 - 1e-6)

    def g(x):
        return float(f([x])[0])

    cells = [(122.75, 123.5), (146.0, 146.75), (10.0, 11.0)]
    h = lambda x: np.asarray(x) ** 2 - 146.4 ** 2  # noqa: E731
    both = lambda x: np.where(np.asarray(x) < 140.0, f(x), h(x))  # noqa: E731
    one = lambda x: float(both([x])[0])  # noqa: E731
    found = boundaries(both, [(a, b, one(a), one(b)) for a, b in cells], rtol, points)
    for (a, b), x in zip(cells[:2], found[:2]):
        ref = boundary(one, a, b, rtol)
        assert abs(x - ref) <= 2 * rtol * max(abs(b), 1.0)
    assert found[2] == 10.5  # no sign change: the midpoint, as boundary gives
    assert boundaries(g, [(1.0, 2.0, 0.0, 1.0)], rtol) == [1.0]
