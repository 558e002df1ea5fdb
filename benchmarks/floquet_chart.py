"""Benchmark: the Floquet chart of Fig. 2.18a (81 mu_W x 271 speeds, Omega/omega_1 0.3..3), at matched accuracy.

Package: :func:`anisorotor.analysis.floquet.floquet_chart` at its default ``accuracy=1e-6``
on the multipliers (Magnus 4 on a shared phase grid, compiled kernel, all speeds
of a row in one batch), timed over the whole chart (minimum of a few runs), time
per point = chart time / points.

References, per point, on a sample of chart points drawn by stratified random
sampling (seeded, a Latin hypercube: one point in each of ``--ref-points`` equal
strata of the speed index, the mu_W strata permuted at random), so the mean time
per point estimates the chart's mean, not its slowest corner; and, for the accuracy match, a quarter as
many unstable cells and as many stable cells beside a boundary, drawn from the chart (where an error
would change a cell).  Each builds the
rotating-frame equations itself (:func:`anisorotor.equations.assemble`, the
massless bearings condensed in the right-hand side at every call, plain numpy)
and integrates over one period T = pi / Omega with scipy ``solve_ivp``:

* DOP853, one column of Psi(T) at a time (the straightforward monodromy);
* DOP853 on the whole matrix ODE Psi' = A(t) Psi (one call per point);
* RK45 on the whole matrix ODE.

Accuracy: the error of the spectral radius at the sampled points is measured
against a tight solution (DOP853 on the matrix ODE, rtol 1e-12, atol 1e-14).  For
each reference the rtol is the loosest in half decades from 1e-1 (atol = 1e-2 x
rtol) whose largest error over the sample is at most the package's accuracy
setting, 1e-6 -- matched to what the package promises.  The package's own error
is measured too (much smaller: the Magnus integrator keeps undamped multipliers
on the unit circle) and each reference is also timed at that error (floored at
1e-10), for information.  Prints every ratio (reference time per point / package
time per point) with its reference named, and last ``speedup: X``: the smallest
ratio at the package's accuracy setting (the conservative one).

    python benchmarks/floquet_chart.py [--quick] [--ref-points 8] [--values 81] [--speeds 271]
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: E402,F401  (first: it sets one BLAS thread before numpy loads)

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from anisorotor.equations import assemble  # noqa: E402
from anisorotor.analysis.floquet import floquet_chart  # noqa: E402
from anisorotor.cases.files import case_builder  # noqa: E402

ACCURACY = 1e-6  # the package's default accuracy on the multipliers
FLOOR = 1e-10  # the finest error asked of a reference (the tight solution is good to ~1e-13)
LADDER = 10.0 ** (-np.arange(2, 21) / 2.0)  # rtol 1e-1 .. 1e-10, half decades


def state_matrix(rotor, speed):
    """A(t) of x' = A x in the rotating frame (Eqs. 2.134-2.141), massless bearings condensed at each call."""
    full = assemble(rotor, "rotating")
    m = full.mats
    massless = np.flatnonzero(~np.any(m["M"] != 0.0, axis=1))
    keep = np.setdiff1d(np.arange(full.n), massless)
    kk, km, mm, mk = np.ix_(keep, keep), np.ix_(keep, massless), np.ix_(massless, massless), np.ix_(massless, keep)
    minv = np.linalg.inv(m["M"][kk])
    n = keep.size
    k_fixed = m["K0"] + speed * m["K1"] + speed**2 * m["K2"]
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, n:] = -minv @ (m["D0"] + speed * m["D1"])[kk]

    def at(t):
        phi = speed * t
        k = k_fixed + np.cos(2 * phi) * m["K0c2"] + np.sin(2 * phi) * m["K0s2"]
        a[n:, :n] = -minv @ (k[kk] - k[km] @ np.linalg.solve(k[mm], k[mk]))
        return a

    return at, 2 * n


def rho_columns(rotor, speed, method, rtol, atol):
    """Spectral radius of Psi(T), one column at a time."""
    at, n2 = state_matrix(rotor, speed)
    psi = np.empty((n2, n2))
    for j in range(n2):
        x0 = np.zeros(n2)
        x0[j] = 1.0
        sol = solve_ivp(lambda t, x: at(t) @ x, (0.0, np.pi / speed), x0, method=method, rtol=rtol, atol=atol)
        psi[:, j] = sol.y[:, -1]
    return float(np.abs(np.linalg.eigvals(psi)).max())


def rho_matrix(rotor, speed, method, rtol, atol):
    """Spectral radius of Psi(T), the whole matrix ODE Psi' = A(t) Psi in one call."""
    at, n2 = state_matrix(rotor, speed)
    sol = solve_ivp(lambda t, y: (at(t) @ y.reshape(n2, n2)).ravel(), (0.0, np.pi / speed), np.eye(n2).ravel(),
                    method=method, rtol=rtol, atol=atol)
    return float(np.abs(np.linalg.eigvals(sol.y[:, -1].reshape(n2, n2))).max())


REFERENCES = {
    "DOP853 column by column": (rho_columns, "DOP853"),
    "DOP853 matrix ODE": (rho_matrix, "DOP853"),
    "RK45 matrix ODE": (rho_matrix, "RK45"),
}


def stratified(n_values, n_speeds, k, rng):
    """k chart points, one in each of k equal strata of the speed index, mu_W strata permuted (Latin hypercube)."""
    edges_s = np.linspace(0, n_speeds, k + 1).astype(int)
    edges_v = np.linspace(0, n_values, k + 1).astype(int)
    perm = rng.permutation(k)
    return [(int(rng.integers(edges_v[p], max(edges_v[p + 1], edges_v[p] + 1))),
             int(rng.integers(edges_s[s], max(edges_s[s + 1], edges_s[s] + 1)))) for s, p in enumerate(perm)]


def decisive(unstable, k, rng):
    """Up to ``k`` unstable cells and ``k`` stable cells next to an unstable one (a boundary), drawn at random from
    the chart's classification: where an error in the spectral radius would change a cell, which a random
    sample of a mostly stable chart can miss (all four points of a quick run were stable, rho = 1 to
    round-off, and a reference at rtol 0.1 'matched').
    """
    bad = np.asarray(unstable, bool)
    near = np.zeros_like(bad)
    near[:, 1:] |= bad[:, :-1]
    near[:, :-1] |= bad[:, 1:]
    near &= ~bad
    out = []
    for mask in (bad, near):
        cells = np.argwhere(mask)
        if cells.size:
            pick = rng.choice(len(cells), size=min(k, len(cells)), replace=False)
            out += [(int(i), int(j)) for i, j in cells[pick]]
    return out


def sample(fn, method, rtol, points):
    """(spectral radii, seconds per point) of a reference at one tolerance."""
    t0 = time.perf_counter()
    rho = np.array([fn(rotor, speed, method, rtol, 1e-2 * rtol) for rotor, speed in points])
    return rho, (time.perf_counter() - t0) / len(points)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a 21 x 68 chart, 4 reference points, fewer repeats")
    ap.add_argument("--values", type=int, default=None)
    ap.add_argument("--speeds", type=int, default=None)
    ap.add_argument("--ref-points", type=int, default=None)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    n_values = args.values or (21 if args.quick else 81)
    n_speeds = args.speeds or (68 if args.quick else 271)
    n_ref = args.ref_points or (4 if args.quick else 8)
    reps = 2 if args.quick else 3
    build = case_builder("flexible3-mu03", "sections.flat.anisotropy")
    values = np.linspace(0.0, 0.8, n_values)
    speeds = np.linspace(0.3, 3.0, n_speeds)

    floquet_chart(build, "mu_W", values[:1], speeds[:4], normalized=True)  # compile / load the kernel
    t_pkg = np.inf
    for _ in range(reps):
        t0 = time.perf_counter()
        ch = floquet_chart(build, "mu_W", values, speeds, normalized=True, accuracy=ACCURACY)
        t_pkg = min(t_pkg, time.perf_counter() - t0)
    n_pts = values.size * speeds.size
    pkg_pp = t_pkg / n_pts
    print(f"package (floquet_chart, accuracy {ACCURACY:g}): {n_pts} points in {t_pkg:.2f} s = "
          f"{1e3 * pkg_pp:.3f} ms per point ({int(ch.unstable.sum())} unstable; steps per period "
          f"{ch.steps.min()}..{ch.steps.max()})")

    rng = np.random.default_rng(args.seed)
    picks = stratified(values.size, speeds.size, n_ref, rng) + decisive(ch.unstable, max(1, n_ref // 4), rng)
    points = [(build(values[i]), speeds[j] * ch.omega1[i]) for i, j in picks]
    tight = np.array([rho_matrix(rotor, speed, "DOP853", 1e-12, 1e-14) for rotor, speed in points])
    pkg = np.array([ch.spectral_radius[i, j] for i, j in picks])
    err_pkg = float(np.abs(pkg - tight).max())
    for (i, j), r, p in zip(picks, tight, pkg):
        print(f"  sample mu_W {values[i]:.2f}  Omega/omega_1 {speeds[j]:.3f}: tight rho {r:.10f}, "
              f"package {p:.10f}, difference {abs(p - r):.1e}")
    target_fine = max(err_pkg, FLOOR)
    print(f"package error over the {len(picks)} sampled points: {err_pkg:.1e} (against DOP853 matrix ODE rtol 1e-12)")

    ratios = {}
    for name, (fn, method) in REFERENCES.items():
        found = {}
        for rtol in LADDER:
            rho, _ = sample(fn, method, rtol, points)
            err = float(np.abs(rho - tight).max())
            for label, target in (("setting", ACCURACY), ("measured", target_fine)):
                if label not in found and err <= target:
                    found[label] = rtol
            if "measured" in found:
                break
        for label, target in (("setting", ACCURACY), ("measured", target_fine)):
            if label not in found:
                print(f"reference {name}: no rtol down to {LADDER[-1]:.0e} reaches error {target:.0e}")
                continue
            rtol = found[label]
            ref_pp = np.inf
            for _ in range(reps):
                rho, t = sample(fn, method, rtol, points)
                ref_pp = min(ref_pp, t)
            err = float(np.abs(rho - tight).max())
            what = (f"the package's accuracy setting {ACCURACY:g}" if label == "setting"
                    else f"the package's measured error {target_fine:.0e}")
            print(f"reference {name} at {what} (rtol {rtol:.2g}, atol {1e-2 * rtol:.2g}): {1e3 * ref_pp:.1f} ms "
                  f"per point, error {err:.1e}; ratio {name} / package {ref_pp / pkg_pp:.3g}")
            if label == "setting":
                ratios[name] = ref_pp / pkg_pp
    strongest = min(ratios, key=ratios.get)
    print(f"speedup: {ratios[strongest]:.3g} (against {strongest}, the strongest reference, "
          f"at the package's accuracy setting {ACCURACY:g})")


if __name__ == "__main__":
    main()
