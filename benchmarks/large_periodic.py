"""Floquet stability scans of large anisotropic rotors: the reduced route against the unreduced monodromy.

The rotor of issue 13 made anisotropic: a flatted round steel shaft (50 mm, flats 0.04 m apart, mu_W = 0.18),
1.5 m, distributed Timoshenko elements, three 15 kg disks at 1/4, 1/2 and 3/4 of the length, anisotropic
damped bearings at the ends (1e7 / 2e7 N/m, 500 N s/m); ``--twist DEG`` turns the flats' orientation
linearly along the shaft.  Periodic in both frames; the rotating frame (the default).

Timed (one BLAS thread; the compiled kernel runs the speeds on every core, as in use):

* the package: a Floquet scan over ``SPEEDS`` = 100 speeds, 50..350 rad/s (0.4 .. 2.9 omega_1), at
  ``ACCURACY`` = 1e-6 on the multipliers and on the spectral radius:
  ``prepare(rotor).multipliers(speeds, accuracy=1e-6)`` -- the equations, the modal space, the basis
  sized at each speed to the accuracy with its estimate, steps chosen from the accuracy -- timed whole;
* the straightforward reference: the unreduced monodromy with the old automatic step rule (the fastest
  mode at rest, :func:`~anisorotor.analysis.floquet.steps_per_period`: calibrated to the accuracy, so at matched
  accuracy).  Run, it is out of reach (32,768 steps at 50 elements need 244 GiB of grid, the issue): it
  is timed on its first step at the two ends of the range (the work of a step depends on its size, so
  each on its own) and scaled by its steps at every speed;
* the stronger reference: the unreduced monodromy with the new step rule, scaled the same way from the
  steps the reduced scan needed (times 1.5 for the check with half the steps): a lower bound of its cost,
  since the unreduced equations need at least as many.

Accuracy: the spectral radius at ``REF_SPEEDS`` (stable, unstable, stable) against the unreduced
monodromy itself (``reduce=False``, new step rule at 1e-7, the grid streamed) -- the slow reference,
computed once -- where it is affordable (``--reference-elements``; default 50: at 200 elements one speed
took an hour on three step counts, ``benchmarks/slow_reference.py``); at every size against the unreduced
equations by a second route, the sparse Hill solver
(``vs Hill``: the unreduced multiplier nearest the reduced dominant one, harmonics -32..32; at the stable
speeds the dominant one is an undamped high mode's, which the bearings hardly move, one of the basis or a
left-out mode's estimate, and Hill is asked near that mode's unfolded exponent,
:func:`~anisorotor.analysis.floquet.central_exponent`; the package's estimate takes a check with that shift and the
principal copy's, with fewer harmonics); and
against the basis two sizes larger (the estimate's honesty).  The last
line, ``speedup:``, is the smallest ratio of the 200-element scan (the issue's target: the scan in under
a minute).  A last table times the kernel: compiled with BLAS products against its own loops and numpy's
stacks, on the reduced equations of the 200-element rotor.

The CLI's scan (``--cli``, issue 29's row "``stability`` of that 200-element rotor from the CLI, 50-350 rad/s"):
issue 29's 200-element flatted rotor as a case (:data:`CLI_CASE`: four 0.375 m elements of 50 divisions, disks of
0.1 / 0.05 kg m^2 with 1e-5 m eccentricity, gravity on), the stages of ``stability(case, 50, 350)`` with the CLI's
defaults (:func:`~anisorotor.analysis.floquet.floquet_unstable_intervals`: 401 speeds in 20 pieces at accuracy 1e-7,
boundaries to 1e-6, checked on the unreduced equations), each timed: the modal space, the grid, the boundaries, the
checks.  The refinement between the grid and the boundaries is not run: its flags
(:func:`anisorotor.analysis.tongues.cell_flags`, the lead's to change) flag every cell of this rotor (hundreds of
multipliers within 0.05 of the unit circle, test 3) and take about a second a cell at 1608 multipliers; on the whole
scan at once they allocate ``S x N x N`` complex pairs, 16.6 GB at 401 speeds, which is what killed today's route at
23 GB.  They are timed on one window of :data:`FLAG_WINDOW` cells and scaled to the grid's.  Reference, today's route
in the same run: the grid with every piece started on the largest basis used before, each boundary by Brent with its
ends evaluated again, the checked speeds' multipliers evaluated again (with this change's reuse of the estimate's
comparison and its bound on the bases' grids: a lower bound of today's route; measured whole on this machine before the
change, at load 2-5: killed by the kernel at 23 GB after 9 min 52 s, the grid taking 4.9 min).  ``speedup:`` is
today's route over the new one, the refinement left out of both.

Run: ``python benchmarks/large_periodic.py [--quick] [--twist DEG] [--reference-elements 50 100]``
(``--quick``: 50 and 100 elements, 30 speeds); ``python benchmarks/large_periodic.py --cli [--divisions K]``
(``--divisions 12``: the 48-element mesh).
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: E402,F401  (first: it sets one BLAS thread before numpy loads)

import argparse  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from anisorotor import Disk, FlexibleBearing, Material, Rotor, ShaftElement  # noqa: E402
from anisorotor.analysis.floquet import Floquet, prepare  # noqa: E402
from anisorotor.model.sections import FlattedCircle  # noqa: E402

LENGTH, DIAMETER, FLATS = 1.5, 0.05, 0.04
MAT = Material(211e9, 7810.0, 81.2e9)
DISK = (15.0, 0.25, 0.13)  # m, Theta_p, Theta_a
KZ, KY, C_BEARING = 1.0e7, 2.0e7, 500.0
ACCURACY, REF_ACCURACY = 1e-6, 1e-7
REF_SPEEDS = np.array([60.0, 140.0, 300.0])


def build(n: int, twist_deg: float = 0.0) -> Rotor:
    sec = FlattedCircle(DIAMETER, FLATS)
    els = [ShaftElement(LENGTH / n, sec, np.radians(twist_deg) * i / max(n - 1, 1), MAT) for i in range(n)]
    disks = [Disk(k * n // 4, *DISK) for k in (1, 2, 3)]
    brg = [FlexibleBearing(node, KZ, KY, C_BEARING, C_BEARING) for node in (0, n)]
    return Rotor(els, disks, brg, model={"shaft": "distributed", "shear": True, "rotary_inertia": True})


def scan(rotor, speeds):
    fq = prepare(rotor)
    return fq, fq.multipliers(speeds, accuracy=ACCURACY)


def step_time(full: Floquet, speed: float, n: int, steps: int = 1) -> float:
    """Seconds per step of the unreduced monodromy at ``speed`` on a grid of ``n`` steps (its first ``steps``;
    the kernel is compiled by then)."""
    from anisorotor.numerics.floquet_kernels import monodromy

    (g0, g1, g2), _ = full._coefficients(n, 0, steps)
    t0 = time.perf_counter()
    monodromy(g0, g1, g2, np.array([speed]), full.phase_period / n)
    return (time.perf_counter() - t0) / steps


def references(rotor, speeds, res):
    """Projected seconds of the unreduced scan: old step rule, and new rule from the reduced scan's steps
    (each step timed at the two ends of the range on its own step size, interpolated)."""
    full = Floquet(rotor)
    old = full.steps(speeds, ACCURACY)
    ends = np.array([0, speeds.size - 1])
    t_old = np.interp(speeds, speeds[ends], [step_time(full, speeds[i], int(old[i])) for i in ends])
    t_new = np.interp(speeds, speeds[ends], [step_time(full, speeds[i], int(res.steps[i])) for i in ends])
    return float(np.sum(t_old * old)), float(np.sum(t_new * 1.5 * res.steps)), full, int(np.max(old))


def unreduced_error(full: Floquet, fq, speeds):
    """Largest |rho_reduced - rho_unreduced| at ``speeds``, the unreduced to REF_ACCURACY (grid streamed)."""
    ref = full.multipliers(speeds, accuracy=REF_ACCURACY, stream=True)
    red = fq.multipliers(speeds, accuracy=ACCURACY)
    return float(np.max(np.abs(red.spectral_radius - ref.spectral_radius))), ref


def hill_error(rotor, fq, speeds, truncation: int = 32):
    """Per speed: |rho_reduced - |mu||, ``mu`` the unreduced equations' multiplier nearest the reduced dominant
    one, by the sparse Hill solver (:func:`anisorotor.analysis.hill.hill`, harmonics -32..32), and the distance of the
    two in the complex plane; also the largest change of ``|mu|`` from -16..16.  Hill is asked near the
    dominant multiplier's central exponent
    (:meth:`~anisorotor.analysis.reduced_floquet.ReducedFloquet.central_exponent`, the modal shift of the package's
    own check, which also shifts to the principal copy and stops doubling the harmonics from 4 once the multiplier
    settles: this one takes the modal shift alone, at 16 and 32).
    A second, unreduced route: it checks that the reduced dominant multiplier is one of the unreduced
    equations', not that no other is larger.
    """
    from anisorotor.analysis.hill import hill

    red = fq.multipliers(speeds, accuracy=ACCURACY)
    out, change = [], 0.0
    for i, w in enumerate(speeds):
        mu = red.values[i][np.argmax(np.abs(red.values[i]))]
        shift = fq.central_exponent(int(red.basis[i]), w, mu)
        found = []
        for n in (truncation // 2, truncation):
            h = hill(rotor, w, solver="sparse", shifts=[shift], k=8, truncation=n, check=False)
            found.append(h.multipliers[np.argmin(np.abs(h.multipliers - mu))] if h.exponents.size else np.nan)
        out.append((abs(abs(found[1]) - red.spectral_radius[i]), abs(found[1] - mu)))
        change = max(change, abs(abs(found[1]) - abs(found[0])))
    return out, change


def larger_basis_error(fq, speeds):
    """Largest |rho_reported - rho of the basis two sizes larger| at ``speeds`` (same steps)."""
    red = fq.multipliers(speeds, accuracy=ACCURACY)
    r = fq
    level = min(len(r.sizes) - 1, r.level + 2)
    big = np.concatenate([r._at(level, np.array([w]), int(n), ACCURACY, False, "auto").spectral_radius
                          for w, n in zip(speeds, red.steps)])
    return float(np.max(np.abs(red.spectral_radius - big))), int(r.engine(r.sizes[level]).n_state // 2)


def kernel_table(fq, speeds, steps: int = 64):
    """The compiled kernel with BLAS products against its own loops and against numpy stacks, on the reduced
    engines of ``fq`` (all speeds at once, ``steps`` steps)."""
    from anisorotor.numerics.floquet_kernels import monodromy

    r = fq
    rows = []
    for k in r.sizes[:4]:
        (g0, g1, g2), h, _ = r.engine(k).grid(steps)
        t = {be: best_time(lambda be=be: monodromy(g0, g1, g2, speeds, h, be), 2)[0] for be in ("numba", "loops",
                                                                                             "blas")}
        rows.append((g0.shape[-1], t))
        print(f"kernel, {g0.shape[-1]:4d} states, {speeds.size} speeds x {steps} steps: compiled with BLAS "
              f"{t['numba']:.3f} s, its own loops {t['loops']:.3f} s ({t['loops'] / t['numba']:.1f}x), numpy "
              f"stacks {t['blas']:.3f} s ({t['blas'] / t['numba']:.1f}x)", flush=True)
    return rows


#: issue 29's 200-element flatted rotor, the case ``anisorotor stability CASE --from 50 --to 350`` scans
CLI_CASE = """name = "flatted rotor, 200 elements"
[material]
young_modulus = 211e9
density = 7810.0
shear_modulus = 81.2e9
[model]
shaft = "distributed"
shear = true
rotary_inertia = true
[sections.flat]
shape = "flatted_circle"
diameter = 0.05
thickness = 0.04
""" + "".join("""[[elements]]
length = 0.375
section = "flat"
divisions = {divisions}
""" for _ in range(4)) + "".join(f"""[[disks]]
node = {k}
mass = 15.0
polar_inertia = 0.1
axial_inertia = 0.05
eccentricity = 1e-5
""" for k in (1, 2, 3)) + "".join(f"""[[bearings]]
node = {node}
kind = "flexible"
stiffness_z = 1e7
stiffness_y = 2e7
damping_z = 500.0
damping_y = 500.0
""" for node in (0, 4))
CLI_RANGE = (50.0, 350.0)
#: cells of the window the refinement's flags are timed on
FLAG_WINDOW = 8


def cli_rotor(divisions: int = 50):
    """Issue 29's flatted rotor from its case text, as the command line loads it."""
    import tempfile
    from pathlib import Path

    from anisorotor import load_case

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "flat.toml"
        path.write_text(CLI_CASE.format(divisions=divisions))
        return load_case(str(path))


def _old_start(rotor):
    """Today's route's analysis: every call started on the largest basis any call used before."""
    from anisorotor.analysis.floquet import ReducedFloquet
    from anisorotor.reduction.ladder import first_level

    class HighestStart(ReducedFloquet):
        def _starts(self, speeds):
            base = first_level(self.sizes, self.space.frequencies, float(np.max(speeds)))
            return np.full(speeds.size, max(self.level, base))

    return HighestStart(rotor)


def _peak() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20


def cli_scan(divisions: int = 50, window: int = FLAG_WINDOW):
    """The stages of the CLI's stability scan of issue 29's rotor (``floquet_unstable_intervals`` with its defaults),
    each timed, against today's route in the same run; the refinement's flags timed on one window (module notes).
    """
    from anisorotor.analysis import floquet as fl
    from anisorotor.analysis.tongues import cell_flags
    from anisorotor.numerics.scanning import boundary, intervals_from_mask, outside_unit_circle

    rotor = cli_rotor(divisions)
    acc, tol, rtol = fl.INTERVAL_ACCURACY, fl.TOL, 1e-6
    grid = np.linspace(*CLI_RANGE, 401)
    times = {}
    t0 = time.perf_counter()
    fq = fl.prepare(rotor)
    times["modal space"] = time.perf_counter() - t0
    memo: dict = {}
    log: dict = {}
    mult = fl.multipliers_of(fq, None, acc, "monodromy", grid, log, memo)
    t0 = time.perf_counter()
    mu = np.concatenate([mult(c) for c in np.array_split(grid, 20)])
    times["grid"] = time.perf_counter() - t0
    rho = np.abs(mu).max(axis=1)
    bad = outside_unit_circle(rho, tol)
    t0 = time.perf_counter()
    flags = cell_flags(mu[:window + 1], tol)
    t_window = time.perf_counter() - t0
    f = fl.rho_indicator(mult, tol)
    t0 = time.perf_counter()
    near = fl.multipliers_of(fq, None, acc, "monodromy", grid, log, memo, stream=True)  # as the scan's boundaries
    intervals = fl._batched_intervals(grid, bad, f, lambda w: np.abs(near(w)).max(axis=1) - 1.0 - tol, rtol)
    times["boundaries"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    check = fl.checked(fq, grid, intervals, None, acc, memo)
    times["checks"] = time.perf_counter() - t0
    new_total = sum(times.values())
    peak_new = _peak()
    flag_est = t_window * (grid.size - 1) / window
    print(f"CLI scan of issue 29's rotor ({divisions * 4} elements, {fq.n_state} states), {CLI_RANGE[0]:g}.."
          f"{CLI_RANGE[1]:g} rad/s, 401 speeds, accuracy {acc:g}, boundaries to {rtol:g}: "
          + ", ".join(f"{k} {v:.1f} s" for k, v in times.items()) + f"; {new_total:.1f} s in all, peak memory "
          f"{peak_new:.2f} GiB", flush=True)
    print(f"  unstable {', '.join(f'{a:.6f}..{b:.6f}' for a, b in intervals)} rad/s; basis up to {log['basis']} "
          f"coordinates, nested estimate {log['estimate']:.1e}; every boundary and {fl.CHECKED_SPEEDS} grid speeds "
          f"within {check['checked']:.1e} of the unreduced equations' multiplier (sparse Hill), "
          f"{check['checked_speeds']} speeds", flush=True)
    print(f"  the refinement (tongues.cell_flags, not run): {int(flags.sum())} of the first {window} cells flagged "
          f"(all of a cell's {fq.n_state} multipliers, {int(np.sum(np.abs(np.abs(mu[0]) - 1) <= 0.05))} within 0.05 "
          f"of the circle at {grid[0]:g} rad/s); their flags took {t_window:.1f} s, {t_window / window:.2f} s a cell: "
          f"the first round's flags on the grid about {flag_est:.0f} s (scaled by the cells), and on the whole "
          f"scan at once {(grid.size * fq.n_state**2 * 16) / 1e9:.1f} GB for its pairwise distances", flush=True)
    # today's route: every piece on the largest basis used before, each boundary by Brent with its ends evaluated
    # again (twice: boundary's signs, then brentq's), the checked speeds' multipliers evaluated again
    ref = {}
    old = _old_start(rotor)
    old_mult = fl.multipliers_of(old, None, acc, "monodromy", grid, {})
    t0 = time.perf_counter()
    old_rho = np.concatenate([np.abs(old_mult(c)).max(axis=1) for c in np.array_split(grid, 20)])
    ref["grid"] = time.perf_counter() - t0
    old_f = fl.rho_indicator(fl.multipliers_of(old, None, acc, "monodromy", grid, {}, stream=True), tol)
    t0 = time.perf_counter()
    old_intervals = intervals_from_mask(grid, outside_unit_circle(old_rho, tol),
                                        lambda a, b: boundary(old_f, a, b, rtol))
    ref["boundaries"] = time.perf_counter() - t0
    pick = np.unique(np.concatenate([grid[np.linspace(0, grid.size - 1, fl.CHECKED_SPEEDS).astype(int)],
                                     [x for ab in old_intervals for x in ab]]))
    t0 = time.perf_counter()
    old.multipliers(pick, accuracy=acc)
    ref["checks' multipliers again"] = time.perf_counter() - t0
    ref["checks (as the new route's)"] = times["checks"]
    ref_total = sum(ref.values()) + times["modal space"]
    off = max(abs(a - c) / c for (a, b), (c, d) in zip(intervals, old_intervals)) if intervals else 0.0
    off = max([off] + [abs(b - d) / d for (a, b), (c, d) in zip(intervals, old_intervals)])
    print("  today's route, same run: " + ", ".join(f"{k} {v:.1f} s" for k, v in ref.items())
          + f", modal space as above; {ref_total:.1f} s in all, peak memory {_peak():.2f} GiB; its intervals "
          f"{', '.join(f'{a:.6f}..{b:.6f}' for a, b in old_intervals)} rad/s, the new route's within "
          f"{off:.1e} relative of them (each to {rtol:g}); same classification on the grid: "
          f"{bool(np.array_equal(outside_unit_circle(old_rho, tol), bad))}", flush=True)
    print(f"ratio today's route / new route (the refinement left out of both): {ref_total / new_total:.2f}x")
    print(f"speedup: {ref_total / new_total:.2f}")


def main():
    if "--cli" in sys.argv:
        k = sys.argv.index("--divisions") + 1 if "--divisions" in sys.argv else 0
        cli_scan(int(sys.argv[k]) if k else 50)
        return
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--twist", type=float, default=0.0, help="orientation of the flats along the shaft (deg)")
    ap.add_argument("--reference-elements", type=int, nargs="*", default=None,
                    help="sizes at which the unreduced monodromy itself is computed (default 50)")
    args = ap.parse_args()
    sizes = (50, 100) if args.quick else (50, 200, 500)
    n_speeds = 30 if args.quick else 100
    ref_sizes = set(args.reference_elements if args.reference_elements is not None else [50])
    speeds = np.linspace(50.0, 350.0, n_speeds)
    Floquet(build(4, args.twist)).multipliers([100.0], steps=4)  # compile the kernel, untimed
    print(f"Floquet scan, {n_speeds} speeds {speeds[0]:g}..{speeds[-1]:g} rad/s, accuracy {ACCURACY:g}, "
          f"twist {args.twist:g} deg; reference speeds {', '.join(f'{w:g}' for w in REF_SPEEDS)} rad/s")
    print(f"{'elements':>8} {'states':>6} {'scan [s]':>9} {'basis':>7} {'steps':>9} {'red. est':>9} "
          f"{'vs unreduced':>12} {'vs Hill':>8} {'vs larger':>10} {'old rule [s]':>13} {'ratio':>8} "
          f"{'new rule [s]':>13} {'ratio':>7}")
    ratios = {}
    for n in sizes:
        rotor = build(n, args.twist)
        t_scan, (fq, res) = best_time(lambda: scan(rotor, speeds), 1)
        t_old, t_new, full, n_old = references(rotor, speeds, res)
        err_big, big = larger_basis_error(fq, REF_SPEEDS)
        by_hill, hill_change = hill_error(rotor, fq, REF_SPEEDS)
        err_hill = max(e for e, _ in by_hill)
        err_full = "n/a"
        if n in ref_sizes:
            e, ref = unreduced_error(full, fq, REF_SPEEDS)
            err_full = f"{e:.1e}"
            rho_ref = ", ".join(f"{x:.9f}" for x in ref.spectral_radius)
        ratios[n] = (t_old / t_scan, t_new / t_scan)
        if n == 200 or n == sizes[-1] and 200 not in sizes:
            fq_kernel = fq
        print(f"{n:8d} {fq.n_state:6d} {t_scan:9.2f} {int(res.basis.min()):3d}-{int(res.basis.max()):<3d} "
              f"{int(np.median(res.steps)):4d}/{int(res.steps.max()):<4d} {res.reduction_estimate.max():9.1e} "
              f"{err_full:>12} {err_hill:8.1e} {err_big:10.1e} {t_old:13.3g} {t_old / t_scan:8.2g} {t_new:13.3g} "
              f"{t_new / t_scan:7.1f}", flush=True)
        print(f"         rho at the reference speeds {', '.join(f'{x:.9f}' for x in larger_rho(fq))}"
              + (f"; unreduced {rho_ref}" if n in ref_sizes else "")
              + "; unreduced sparse Hill: |rho| off by " + ", ".join(f"{e:.1e} (mu {d:.1e} away)"
                                                                  for e, d in by_hill)
              + f", its change from N = 16 to 32 {hill_change:.1e}"
              + f"; larger basis: {big} coordinates; old rule up to {n_old} steps a period; "
              f"unstable at {int(np.sum(res.spectral_radius > 1 + 1e-6))} of {n_speeds} speeds", flush=True)
    kernel_table(fq_kernel, speeds)
    key = 200 if 200 in ratios else max(ratios)
    for n, (a, b) in ratios.items():
        print(f"ratio, {n} elements: unreduced monodromy with the old step rule (scaled) / reduced scan {a:.3g}x; "
              f"unreduced with the new rule (scaled lower bound) / reduced scan {b:.3g}x")
    print(f"speedup: {min(ratios[key]):.1f}")


def larger_rho(fq):
    return fq.multipliers(REF_SPEEDS, accuracy=ACCURACY).spectral_radius


if __name__ == "__main__":
    main()
