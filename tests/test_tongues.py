"""No tongue or gap missed silently: Floquet scans refined where the multiplier structure changes (issue 12)."""

import json

import numpy as np
import pytest

from anisorotor import load_case
from anisorotor.cli import main
from anisorotor.analysis.floquet import Floquet, floquet, floquet_chart, floquet_unstable_intervals
from anisorotor.cases.files import case_builder
from anisorotor.analysis.modal import natural_frequencies
from anisorotor.analysis.tongues import cell_flags, refine_scan, spectra

W1 = natural_frequencies(load_case("flexible3-mu03"))[0]


def test_issue_case_three_regions_gap_found_at_default_settings():
    """Fig. 2.17 rotor, [0.3, 3] omega_1: the stable gap between the second and third regions is 0.0049
    omega_1 wide, narrower than the default grid's spacing (0.0068 omega_1), and is found."""
    res = floquet_unstable_intervals(load_case("flexible3-mu03"), 26.13, 261.28)
    assert len(res.unstable) == 3, res.unstable
    (_, b2), (a3, _) = res.unstable[1], res.unstable[2]
    # the gap, located independently on a fine grid of direct evaluations (spacing 1e-4 omega_1)
    fq = Floquet(load_case("flexible3-mu03"))
    x = np.arange(94.2, 94.9, 1e-4 * W1)
    rho = np.array([floquet(fq, w, check=False, accuracy=1e-9).spectral_radius for w in x])
    stable = x[rho <= 1 + 1e-6]
    assert abs(b2 - stable[0]) < 1e-3 * W1 and abs(a3 - stable[-1]) < 1e-3 * W1, (b2, a3, stable[[0, -1]])
    # and the issue's reading of it, 94.39-94.82 rad/s, to 1e-3 omega_1 (found: 94.333-94.757)
    assert abs(b2 - 94.39) < 1e-3 * W1 and abs(a3 - 94.82) < 1e-3 * W1
    scan = res.scan
    assert scan.resolution_omega1 <= 1e-3 and scan.points > scan.grid_points == 401


def test_plain_grid_misses_the_gap_and_says_its_resolution():
    """Without refinement (a target wider than the grid) the gap is missed, and the result says so: its
    resolution is the grid's spacing, wider than the gap."""
    res = floquet_unstable_intervals(load_case("flexible3-mu03"), 26.13, 261.28, resolution=1.0)
    assert len(res.unstable) == 2
    assert res.scan.resolution > 0.5  # rad/s: the gap (0.42 rad/s) may hide in such a cell


@pytest.mark.parametrize("width", [2e-3, 1.1e-3])
def test_synthetic_gap_and_region_narrower_than_grid(width):
    """A stable gap and an isolated unstable region, each ``width`` omega_1 wide, on a grid of spacing 0.1:
    both are found at the default resolution (1e-3).  As in a Hamiltonian system, a tongue opens where two
    multipliers on the circle meet (and pass each other)."""
    def mult(w):
        w = np.asarray(w)
        r1 = (w > 0.3) & (w < 0.55)
        r2 = (w > 0.55 + width) & (w < 0.9)
        r3 = (w > 1.4321) & (w < 1.4321 + width)
        # pair 1: a +1 tongue and a complex one, a gap between them; apart on the circle, closing in
        # towards the tongues' outer edges
        r = 1 + np.where(r1, 0.1, np.where(r2, 0.05, 0.0))
        ang = np.where(r1, 0.0, 0.2 + 0.3 * w)
        edge = np.minimum(1.2, 3.0 * np.minimum(np.abs(w - 0.3), np.abs(w - 0.9)))
        m1 = np.where(r > 1, r * np.exp(1j * ang), np.exp(1j * ang))
        m2 = np.where(r > 1, np.exp(1j * ang) / r, np.exp(1j * (ang + edge)))
        # pair 2: passing each other on the circle at 1.4331, where the narrow tongue opens
        off = np.clip(3.0 * (w - 1.4331), -1.2, 1.2)
        m3 = np.where(r3, 1.05 * np.exp(2j), np.exp(1j * (2.0 + off / 2)))
        m4 = np.where(r3, np.exp(2j) / 1.05, np.exp(1j * (2.0 - off / 2)))
        return np.stack([m1, np.conj(m1), m2, np.conj(m2), m3, np.conj(m3), m4, np.conj(m4)], 1)

    scan = refine_scan(mult, np.linspace(0.0, 2.0, 21), 1e-3)
    bad = scan.spectral_radius > 1 + 1e-6
    assert int(np.sum(np.diff(bad.astype(int)) != 0)) == 6
    assert scan.resolution <= 1e-3


def test_collision_on_the_circle_is_flagged_and_distant_motion_is_not():
    z = lambda a: np.exp(1j * np.array(a))  # noqa: E731
    far = np.array([z([0.5, -0.5, 2.0, -2.0]), z([0.52, -0.52, 1.98, -1.98])])
    assert cell_flags(far).tolist() == [False]
    meet = np.array([z([0.5, -0.5, 0.7, -0.7]), z([0.62, -0.62, 0.58, -0.58])])  # they pass each other
    assert cell_flags(meet).tolist() == [True]
    at_minus_one = np.array([z([3.05, -3.05]), z([3.13, -3.13])])  # a conjugate pair closing in on -1
    assert cell_flags(at_minus_one).tolist() == [True]


def test_chart_cells_refined_like_scans():
    """A Floquet chart row on the issue's coarse grid carries the three regions in its intervals, and the
    resolution per row is at most 1e-3 (Omega/omega_1)."""
    build = case_builder("flexible3-mu03", "sections.flat.anisotropy")
    x = np.linspace(0.9, 1.3, 41)  # spacing 0.01 omega_1: the gap (0.0049) falls between points
    ch = floquet_chart(build, "mu_W", [0.3], x, normalized=True)
    assert len(ch.intervals[0]) == 3, ch.intervals
    assert ch.resolution[0] <= 1e-3 and ch.points[0] > x.size
    assert "intervals" in ch.to_dict() and "resolution" in ch.to_xarray()


def test_cli_grid_and_resolution_change_the_floquet_scan(capsys):
    args = ["stability", "flexible3-mu03", "--from", "80", "--to", "100", "--json", "--quiet"]
    assert main(args + ["--grid", "11", "--resolution", "10"]) == 0
    coarse = json.loads(capsys.readouterr().out)
    assert main(args + ["--grid", "401", "--resolution", "10"]) == 0
    fine = json.loads(capsys.readouterr().out)
    assert coarse["scan"]["grid_points"] == 11 and fine["scan"]["grid_points"] == 401
    assert main(args + ["--grid", "11"]) == 0
    default = json.loads(capsys.readouterr().out)
    assert len(default["unstable"]) == 3 and default["scan"]["resolution_omega1"] <= 1e-3


def test_cli_resolution_refused_for_eigenvalue_scans_and_bad_values(capsys):
    base = ["stability", "model3", "--from", "0", "--to", "400", "--json"]
    assert main(base + ["--resolution", "1e-3"]) == 2
    assert "--resolution" in capsys.readouterr().err
    assert main(["stability", "flexible3-mu03", "--from", "80", "--to", "90", "--resolution", "0"]) == 2
    assert "--resolution" in capsys.readouterr().err


def test_cli_hill_method_agrees_with_floquet(capsys):
    args = ["stability", "flexible3-mu03", "--from", "85", "--to", "97", "--grid", "25", "--json", "--quiet"]
    assert main(args + ["--method", "hill"]) == 0
    h = json.loads(capsys.readouterr().out)
    assert main(args + ["--method", "floquet"]) == 0
    f = json.loads(capsys.readouterr().out)
    assert h["method"] == "hill" and f["method"] == "floquet" and len(h["unstable"]) == len(f["unstable"]) == 3
    assert np.allclose(h["unstable"], f["unstable"], rtol=1e-6)


def test_collision_test_over_cells_is_the_cell_by_cell_rule():
    """Test 3 of the module notes, evaluated for all cells at once, against its statement written out for one
    cell (an exponent moving too far to be tracked, a lone multiplier reaching the circle, two near it whose
    log multipliers could have met), on a random scan of multipliers on, near and off the unit circle whose
    period changes from point to point."""
    from anisorotor.analysis.tongues import _NEAR, KAPPA, MAX_MOVE, _collision_possible

    def one(la, lb, ta, tb, tol):
        a, b = np.exp(la * ta), np.exp(lb * tb)
        move = np.abs(lb - la)
        ra, rb = np.abs(a), np.abs(b)
        near = [j for j in range(a.size) if abs(ra[j] - 1) <= _NEAR or abs(rb[j] - 1) <= _NEAR]
        if any(move[j] * max(ta, tb) > MAX_MOVE for j in near):
            return True
        for j in range(a.size):
            on = abs(ra[j] - 1) <= tol and abs(rb[j] - 1) <= tol
            reach = (np.log1p(tol) / ta - la[j].real) + (np.log1p(tol) / tb - lb[j].real)
            if not on and KAPPA * move[j] >= reach:
                return True
        dx = lb * tb - la * ta  # each log multiplier's change
        return any(KAPPA * abs(dx[j] - dx[k]) >= abs(a[j] - a[k]) + abs(b[j] - b[k])
                   for j in near for k in near if j != k)

    rng = np.random.default_rng(7)
    periods = 0.1 * np.cumprod(1 + rng.uniform(-0.05, 0.05, 400))
    decay = rng.choice([0.0, 0.0, 0.01, 0.03, 0.7], size=6)
    lam = (-decay[None, :] + 1j * rng.uniform(-np.pi, np.pi, 6)[None, :]
           + np.cumsum(rng.normal(0.0, 0.06, (400, 6)) * (1j + 0.1 * rng.normal(size=(400, 6))), axis=0)) / 0.1
    lam.real = np.minimum(lam.real, 0.0)
    mu = np.exp(lam * periods[:, None])
    got = _collision_possible(lam, periods, mu, 1e-6)
    assert got.tolist() == [one(lam[i], lam[i + 1], periods[i], periods[i + 1], 1e-6) for i in range(399)]
    assert 0 < got.sum() < got.size  # both answers occur


def test_exponents_are_followed_across_a_scan_whose_multipliers_turn_by_radians():
    """A lightly damped fast mode (journal-generator's kind): its multiplier turns by about a radian between
    neighbouring speeds because the period changes, while its exponent hardly moves.  Followed in exponent space
    with an anchor near its frequency, the exponents are recovered along the scan (so test 3 does not see the
    turning as a move), and a scan of such a rotor away from any pass is certified cell by cell."""
    from anisorotor.analysis.tongues import exponents_along

    speeds = np.linspace(300.0, 300.4, 5)
    periods = np.pi / speeds
    fast = np.array([-1.9 + 39150j, -1.9 - 39150j, -30 + 600j, -30 - 600j])  # the fast one at pi / 2 at 300 rad/s
    lam = fast[None, :] + (0.001 + 0.02j) * (speeds[:, None] - 300.0)
    mu = np.exp(lam * periods[:, None])
    turns = np.abs(np.angle(mu[1:, 0] / mu[:-1, 0]))
    assert turns.min() > 0.1  # the fast multiplier turns far, cell to cell
    anchor = lam[0] + np.array([150j, -150j, -40j, 40j])  # estimates within a quarter of the base 2 Omega
    got, order = exponents_along(mu, periods, anchor)
    assert np.allclose(got, lam, rtol=1e-12, atol=1e-8) and np.array_equal(order, np.tile(np.arange(4), (5, 1)))
    flags = cell_flags(mu, 1e-6, periods, anchor)  # the pair turns 0.54 rad in all, far from +-1: certified
    plain = cell_flags(mu, 1e-6)  # the period taken as constant: the turning is a move
    assert plain.all() and not flags.any(), (flags, plain)


def test_the_journal_generators_fast_multipliers_turn_while_their_exponents_stay():
    """On the journal generator's own equations at 300, 300.5 and 301 rad/s: the multipliers near the circle
    (|mu| 0.96 to 0.98, a lightly damped fast mode's) turn by more than 0.3 rad a cell, which the multipliers
    alone read as a move (test 3 flagged every cell of its scans: more than 20 minutes over 100-500 rad/s).
    Followed from the phase-mean equations' eigenvalues, their exponents move by less than 1e-3 of the base
    frequency, and the exponents give back the multipliers."""
    from anisorotor import load_case
    from anisorotor.analysis.floquet import INTERVAL_ACCURACY, prepare
    from anisorotor.analysis.tongues import exponents_along

    fq = prepare(load_case("journal-generator"))
    speeds = np.array([300.0, 300.5, 301.0])
    mu = fq.multipliers(speeds, None, INTERVAL_ACCURACY).values
    periods = fq.phase_period / speeds
    lam, order = exponents_along(mu, periods, fq.mean_exponents(speeds[0]))
    al = np.take_along_axis(mu, order, axis=1)
    near = np.abs(np.abs(al[0]) - 1.0) < 0.05
    assert near.sum() >= 2
    turn = np.abs(np.angle(al[1:, near] / al[:-1, near]))
    assert turn.min() > 0.3
    assert np.all(np.abs(np.diff(lam[:, near], axis=0)) * periods[1:, None] < 1e-3 * 2 * np.pi)
    assert np.allclose(np.exp(lam * periods[:, None]), al, rtol=1e-9, atol=1e-300)


def test_a_scan_reports_its_refinement_and_root_finding_not_only_its_grid():
    """Progress counts the speeds evaluated, the refinement's too: the journal generator's scan was silent for
    more than 12 minutes after its grid's last report.  Here the refinement of flexible3-mu03 near omega_1 adds
    points after the grid, and the reports go on past the grid's count before the last one closes the work."""
    from anisorotor import load_case
    from anisorotor.analysis.floquet import floquet_unstable_intervals
    from anisorotor.analysis.modal import natural_frequencies

    rotor = load_case("flexible3-mu03")
    w1 = natural_frequencies(rotor)[0]
    calls = []
    res = floquet_unstable_intervals(rotor, 0.9 * w1, 1.1 * w1, n_grid=21, progress=lambda d, t: calls.append((d, t)))
    assert res.scan.points > 21
    done = [d for d, t in calls]
    assert done == sorted(done) and all(d <= t for d, t in calls)
    assert any(21 < d < t for d, t in calls), calls  # a report while refining
    assert calls[-1][0] == calls[-1][1] and all(d < t for d, t in calls[:-1]), calls  # only the last closes it


def test_a_long_refinement_round_reports_as_it_goes_and_its_pieces_change_nothing():
    """A round of 98 midpoints (a multiplier pair turning 1 rad a cell: every cell too coarse to track) is
    evaluated in pieces of 32 with a report before each, and gives the speeds and multipliers of one batch."""
    def mult(w):
        m = 0.9 * np.exp(1j * 100.0 * np.asarray(w))
        return np.stack([m, np.conj(m)], axis=1)

    grid = np.linspace(0.0, 1.0, 101)
    calls = []
    told = refine_scan(mult, grid, 4e-3, progress=lambda d, t: calls.append((d, t)))
    quiet = refine_scan(mult, grid, 4e-3)
    assert np.array_equal(told.speeds, quiet.speeds) and np.array_equal(told.multipliers, quiet.multipliers)
    first_round = [d for d, t in calls if t == calls[0][1]]  # the reports under the first round's estimate
    assert first_round == [101, 133, 165, 197] and calls[len(first_round)][0] > 197, calls[:6]


def test_pair_tests_in_blocks_of_cells_give_the_flags_of_one_block(monkeypatch):
    """The pair tests run a block of cells at a time (a reduced 200-element rotor has 848 multipliers near the
    circle): blocks of one or two cells give the flags of one block holding every cell."""
    import anisorotor.analysis.tongues as tongues

    rng = np.random.default_rng(3)
    periods = 0.1 * np.cumprod(1 + rng.uniform(-0.02, 0.02, 60))
    lam = (-rng.choice([0.0, 0.01, 0.3], size=6)[None, :] + 1j * rng.uniform(-np.pi, np.pi, 6)[None, :]
           + np.cumsum(rng.normal(0.0, 0.08, (60, 6)) * 1j, axis=0)) / 0.1
    mu = np.exp(lam * periods[:, None])
    whole = cell_flags(mu, 1e-6, periods)
    assert 0 < whole.sum() < whole.size
    for block in (36, 40, 80):  # 1, 1 and 2 cells of 6 x 6 pairs
        monkeypatch.setattr(tongues, "_PAIR_BLOCK", block)
        assert np.array_equal(cell_flags(mu, 1e-6, periods), whole)


def test_left_out_modes_estimates_are_not_followed_the_reduced_equations_multipliers_are():
    """A reduced scan's multipliers: the reduced equations' own (followed, tests 3 and 4) and its left-out modes'
    one-mode estimates, which the reduced equations leave uncoupled.  Two estimates passing each other on the circle
    flag nothing (no finer cell could show their collision); the same two as computed multipliers flag the cell;
    a cell where the basis changes (a stretch of one basis ends) is flagged."""
    z = lambda a: np.exp(1j * np.array(a))  # noqa: E731
    still = [2.5, -2.5]  # a computed pair far from the others, hardly moving
    mu = np.array([z(still + [0.5, -0.5, 1.5, -1.5]), z(still + [0.6, -0.6, 1.4, -1.4]),
                   z(still + [1.1, -1.1, 0.9, -0.9])])
    assert cell_flags(mu).tolist() == [False, True]  # all computed: the passing pair may have collided
    left = np.array([[False, False, True, True, True, True]] * 3)
    assert cell_flags(mu, estimated=left).tolist() == [False, False]
    changed = left.copy()
    changed[2, 2:4] = False
    assert cell_flags(mu, estimated=changed).tolist() == [False, True]
    assert cell_flags(mu, estimated=~left).tolist() == [False, True]  # the passing pair computed: followed


def test_a_reduced_scans_estimates_are_marked_and_its_stretches_followed_from_their_own_speed():
    """On the 48-element mesh of issue 29's flatted rotor (392 states, reduced): each speed's multipliers mark its
    left-out modes' estimates, as many computed as the basis's states, and the cell flags of the reduced scan, its
    stretches of one basis followed from their own first speed, flag every cell where the classification changes,
    as the flags on every multiplier do."""
    from anisorotor import Disk, FlexibleBearing, Material, Rotor, ShaftElement
    from anisorotor.analysis.floquet import prepare
    from anisorotor.model.sections import FlattedCircle

    n = 48
    els = [ShaftElement(1.5 / n, FlattedCircle(0.05, 0.04), 0.0, Material(211e9, 7810.0, 81.2e9)) for _ in range(n)]
    rotor = Rotor(els, [Disk(k * n // 4, 15.0, 0.1, 0.05) for k in (1, 2, 3)],
                  [FlexibleBearing(node, 1e7, 2e7, 500.0, 500.0) for node in (0, n)],
                  model={"shaft": "distributed", "shear": True, "rotary_inertia": True})
    fq = prepare(rotor)
    speeds = np.linspace(110.0, 160.0, 6)
    res = fq.multipliers(speeds)
    assert res.estimated is not None and res.basis.max() * 2 < fq.n_state
    assert np.array_equal((~res.estimated).sum(axis=1), 2 * res.basis)
    periods = fq.phase_period / speeds
    # a stretch is anchored on its own basis's phase-mean exponents: one for each computed multiplier, each
    # multiplier's exponent in the copy its estimate picks (matched against every mode's, the 392 estimates folded
    # modulo the base frequency would crowd the reduced multipliers' true copies)
    own = fq.mean_exponents(speeds[0], 2 * res.basis[0])
    assert own.size == 2 * res.basis[0] and fq.mean_exponents(speeds[0]).size == fq.n_state
    from anisorotor.analysis.tongues import _anchored

    lam = _anchored(res.values[0][~res.estimated[0]], periods[0], own)
    base = 2 * np.pi / periods[0]  # each exponent in the copy of its mode: within a quarter of the base of it
    assert np.all(np.abs(np.sort(np.abs(lam.imag)) - np.sort(np.abs(own.imag))) < 0.25 * base)
    flags = cell_flags(res.values, 1e-6, periods, lambda i, n: fq.mean_exponents(speeds[i], n), None, res.estimated)
    every = cell_flags(res.values, 1e-6, periods, fq.mean_exponents(speeds[0]))
    bad = res.spectral_radius > 1 + 1e-6
    assert 0 < bad.sum() < bad.size
    change = np.diff(bad.astype(int)) != 0
    assert np.all(flags[change]) and np.all(every[change])



def test_a_refinement_whose_grid_has_no_estimates_and_its_midpoints_have_some_keeps_one_mask_per_point():
    """The grid's speeds on every mode (no estimates), the refinement's on a smaller basis (their left-out
    modes marked): the mask grows with the points, all False on the grid's rows, the midpoints' own on theirs."""
    from types import SimpleNamespace

    def mult(w):  # a pair turning 1 rad a cell (every cell flagged), and a second pair as left-out estimates
        w = np.atleast_1d(np.asarray(w, dtype=float))
        m, f = 0.9 * np.exp(1j * 100.0 * w), 0.5 * np.exp(1j * 7.0 * w)
        values = np.stack([m, np.conj(m), f, np.conj(f)], axis=1)
        on_grid = np.isclose(w * 10, np.round(w * 10))
        est = np.zeros(values.shape, bool)
        est[~on_grid, 2:] = True
        return SimpleNamespace(values=values, krein=None, estimated=None if on_grid.all() else est)

    grid = np.linspace(0.0, 1.0, 11)
    scan = refine_scan(mult, grid, 0.03)
    assert scan.speeds.size > grid.size
    values, _, _ = spectra(mult(scan.speeds))
    assert np.array_equal(scan.multipliers, values)
