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
computed once -- where it is affordable (``--reference-elements``; default 50: at 200 elements it takes
hours a speed); at every size against the unreduced equations by a second route, the sparse Hill solver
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
0.1 / 0.05 kg m^2 with 1e-5 m eccentricity, gravity on), ``stability(case, 50, 350)`` with the CLI's defaults
(401 speeds, refined to 1e-3 omega_1, boundaries to 1e-6, checked on the unreduced equations), timed whole and by
stage from its progress calls: the grid, the refinement, the boundaries with the checks.  The refinement's flags
(:func:`anisorotor.analysis.tongues.cell_flags`, the lead's to change) are computed in overlapping windows of
:data:`FLAG_WINDOW` speeds, which gives the same flags (a cell's depend on its ends and one point either side):
called on the whole scan they allocate ``S x N x N`` complex pairs, 16.6 GB for 401 speeds of the 1608 multipliers,
which is what killed today's route at 23 GB; their time is printed on its own.  Reference, today's route in the same
run: its grid alone (every piece after the first tongue on the largest basis used before), a lower bound of today's
route (measured whole on this machine before the change: killed by the kernel at 23 GB after 9 min 52 s, the grid
taking 4.9 min).  The ``speedup:`` line of ``--cli`` is that lower bound over the whole new scan.

Run: ``python benchmarks/large_periodic.py [--quick] [--twist DEG] [--reference-elements 50 100]``
(``--quick``: 50 and 100 elements, 30 speeds); ``python benchmarks/large_periodic.py --cli``.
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
#: speeds of each window the refinement's flags are computed on
FLAG_WINDOW = 24


def cli_rotor(divisions: int = 50):
    """Issue 29's flatted rotor from its case text, as the command line loads it."""
    import tempfile
    from pathlib import Path

    from anisorotor import load_case

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "flat.toml"
        path.write_text(CLI_CASE.format(divisions=divisions))
        return load_case(str(path))


class _Windowed:
    """:func:`~anisorotor.analysis.tongues.cell_flags` on overlapping windows of :data:`FLAG_WINDOW` speeds (the same
    flags), timed, put in place of the whole-scan call for the ``with`` block."""

    def __enter__(self):
        from anisorotor.analysis import tongues

        self.module, self.whole, self.seconds, self.calls = tongues, tongues.cell_flags, 0.0, 0
        tongues.cell_flags = self
        return self

    def __exit__(self, *exc):
        self.module.cell_flags = self.whole

    def __call__(self, mu, tol):
        t0 = time.perf_counter()
        s = mu.shape[0]
        out = np.zeros(max(s - 1, 0), bool)
        k = 0
        while k < s - 1:
            lo, hi = max(0, k - 1), min(s, k + FLAG_WINDOW + 1)  # a point of context on either side
            last = hi - 2 if hi < s else s - 2
            out[k:last + 1] = self.whole(mu[lo:hi], tol)[k - lo:last - lo + 1]
            k = last + 1
        self.seconds += time.perf_counter() - t0
        self.calls += 1
        return out


def _old_start_grid(rotor, grid):
    """Today's route's grid: the scan's pieces, each started on the largest basis used before (lower bound)."""
    from anisorotor.analysis.floquet import INTERVAL_ACCURACY, ReducedFloquet
    from anisorotor.reduction.ladder import first_level

    class HighestStart(ReducedFloquet):
        def _starts(self, speeds):
            base = first_level(self.sizes, self.space.frequencies, float(np.max(speeds)))
            return np.full(speeds.size, max(self.level, base))

    t0 = time.perf_counter()
    fq = HighestStart(rotor)
    rho = np.concatenate([fq.multipliers(c, accuracy=INTERVAL_ACCURACY).spectral_radius
                          for c in np.array_split(grid, 20)])
    return time.perf_counter() - t0, rho


def cli_scan(divisions: int = 50):
    """The CLI's stability scan of issue 29's rotor, timed whole and by stage, against today's route's grid."""
    import resource

    from anisorotor.analysis.stability import stability

    rotor = cli_rotor(divisions)
    marks: list = []

    def progress(done, total):
        marks.append((time.perf_counter(), done, total))

    t0 = time.perf_counter()
    with _Windowed() as flags:
        res = stability(rotor, *CLI_RANGE, "floquet", progress=progress)
    total = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
    grid_pts = res.scan.grid_points
    t_grid = next(t for t, d, _ in marks if d >= grid_pts) - t0
    t_refined = next(t for t, d, n in marks if n == d + 1 and d == res.scan.points) - t0
    red = res.reduction
    print(f"CLI scan, {divisions * 4} elements, {CLI_RANGE[0]:g}..{CLI_RANGE[1]:g} rad/s (401 speeds, resolution "
          f"1e-3 omega_1, boundaries to 1e-6): {total:.1f} s, peak memory {peak:.2f} GiB; grid {t_grid:.1f} s, "
          f"refinement {t_refined - t_grid:.1f} s (its flags {flags.seconds:.1f} s on windows of {FLAG_WINDOW}), "
          f"boundaries and checks {total - t_refined:.1f} s", flush=True)
    print(f"  unstable {', '.join(f'{a:.6f}..{b:.6f}' for a, b in res.unstable)} rad/s; {res.scan.points} speeds, "
          f"resolution {res.scan.resolution:.3g} rad/s ({res.scan.resolution_omega1:.2g} omega_1); basis up to "
          f"{red.basis}, nested estimate {red.estimate:.1e}; every boundary within {red.checked:.1e} of the "
          f"unreduced equations' multiplier (sparse Hill) at {red.checked_speeds} speeds", flush=True)
    t_ref, rho_ref = _old_start_grid(rotor, np.linspace(*CLI_RANGE, grid_pts))
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
    print(f"  reference, today's route's grid alone (largest basis used before): {t_ref:.1f} s (peak memory so far "
          f"{peak:.2f} GiB); ratio {t_ref / total:.2f}x (a lower bound: today's refinement, boundaries and checks "
          "come on top)", flush=True)
    print(f"speedup: {t_ref / total:.2f}")


def main():
    if "--cli" in sys.argv:
        cli_scan()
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
