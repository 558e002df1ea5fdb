"""Benchmark: the Floquet multipliers of a rotor on speed-tabulated bearings (journal-generator), speed by speed.

Package: ``prepare(rotor).multipliers(speeds, accuracy=INTERVAL_ACCURACY)``, what a stability scan of the
journal generator asks for its grid: one analysis per speed, its phase grids made from the state coefficients'
parts, several speeds at once in threads (numba's thread count), each speed's grids dropped when it is done.

Reference: the same multipliers, one speed after another, each speed's phase grids made by evaluating the
equations at every phase (what the package did before: ``Floquet`` without its parts).  The same integrator on
the same steps (the a-posteriori ladder), so the same accuracy: the multipliers agree to round-off, and that
agreement is printed.

Reference 2, independent of the package's integrator: scipy ``solve_ivp`` DOP853 on the matrix ODE
``Psi' = A(t) Psi`` over one period at a few of the speeds, ``A`` the equations' state matrix at each phase
(the loosest rtol, in half decades from 1e-3, whose spectral radius is within the package's accuracy of a
tight DOP853 solution, rtol 1e-12).  ``speedup:`` is the smaller of the two ratios.

Then the whole scan (``anisorotor.stability``) over ``--scan`` (a short range: the full 100-500 rad/s takes
many minutes, almost all of it in the refinement, see docs/floquet.md), with the speeds it evaluated.  Peak
memory (the process's maximum resident set) is printed beside every time.

    python benchmarks/tabulated_scan.py [--from 300] [--to 320] [--speeds 40] [--scan 300 305]
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: F401  (first: it sets one BLAS thread before numpy loads)

import argparse  # noqa: E402
import resource  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

import anisorotor  # noqa: E402
from anisorotor import load_case  # noqa: E402
from anisorotor.analysis.floquet import prepare  # noqa: E402
from anisorotor.analysis.monodromy import INTERVAL_ACCURACY, Floquet  # noqa: E402


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def package(rotor, speeds):
    fq = prepare(rotor)
    return np.abs(fq.multipliers(speeds, accuracy=INTERVAL_ACCURACY).values).max(axis=1)


def reference(rotor, speeds):
    tab = prepare(rotor).equations
    out = np.empty(speeds.size)
    for i, w in enumerate(speeds):
        fq = Floquet(tab.at_speed(float(w)))
        fq._parts = None  # every phase of every grid from the equations there, as before the parts
        out[i] = np.abs(fq.multipliers([w], accuracy=INTERVAL_ACCURACY).values).max()
    return out


def rho_dop853(eq, speed: float, rtol: float) -> float:
    """Spectral radius of Psi(T) by DOP853 on the matrix ODE (reference 2)."""
    n = 2 * eq.n
    period = eq.phase_period / speed

    def rhs(t, y):
        return (eq.state_matrix(speed, phase=speed * t) @ y.reshape(n, n)).ravel()

    sol = solve_ivp(rhs, (0.0, period), np.eye(n).ravel(), method="DOP853", rtol=rtol, atol=1e-2 * rtol)
    return float(np.abs(np.linalg.eigvals(sol.y[:, -1].reshape(n, n))).max())


def dop853_reference(rotor, speeds, rho_pkg):
    """(seconds a speed, rtol, error) of DOP853 at the loosest rtol matching the package's accuracy."""
    tab = prepare(rotor).equations
    eqs = [tab.at_speed(float(w)) for w in speeds]
    tight = np.array([rho_dop853(e, float(w), 1e-12) for e, w in zip(eqs, speeds)])
    print(f"package error against DOP853 rtol 1e-12 at {speeds.size} speeds: {np.max(np.abs(rho_pkg - tight)):.1e}")
    for rtol in 10.0 ** (-np.arange(6, 25) / 2.0):  # 1e-3 .. 1e-12
        t = time.perf_counter()
        rho = np.array([rho_dop853(e, float(w), rtol) for e, w in zip(eqs, speeds)])
        took = (time.perf_counter() - t) / speeds.size
        err = float(np.max(np.abs(rho - tight)))
        if err <= INTERVAL_ACCURACY:
            return took, rtol, err
    return float("nan"), float("nan"), float("nan")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--from", dest="lo", type=float, default=300.0)
    ap.add_argument("--to", dest="hi", type=float, default=320.0)
    ap.add_argument("--speeds", type=int, default=40)
    ap.add_argument("--scan", type=float, nargs=2, default=(300.0, 305.0))
    args = ap.parse_args()
    rotor = load_case("journal-generator")
    speeds = np.linspace(args.lo, args.hi, args.speeds)
    package(rotor, speeds[:1])  # the kernel compiled or loaded, outside the timing
    t = time.perf_counter()
    ref = reference(rotor, speeds)
    t_ref = time.perf_counter() - t
    m_ref = peak_mb()
    t = time.perf_counter()
    pkg = package(rotor, speeds)
    t_pkg = time.perf_counter() - t
    m_pkg = peak_mb()
    print(f"journal-generator, {speeds.size} speeds in {args.lo:g}..{args.hi:g} rad/s, accuracy {INTERVAL_ACCURACY:g}")
    print(f"package   {t_pkg:8.2f} s  {t_pkg / speeds.size * 1e3:7.1f} ms a speed  (peak RSS so far {m_pkg:.0f} MB)")
    print(f"reference {t_ref:8.2f} s  {t_ref / speeds.size * 1e3:7.1f} ms a speed  (peak RSS so far {m_ref:.0f} MB)")
    print(f"largest difference of the spectral radii: {np.max(np.abs(pkg - ref)):.2e}")
    print(f"ratio (one speed after another, every phase evaluated) / package: {t_ref / t_pkg:.2f}")
    few = speeds[:: max(1, speeds.size // 3)][:3]
    t_dop, rtol, err = dop853_reference(rotor, few, pkg[:: max(1, speeds.size // 3)][:3])
    per_pkg = t_pkg / speeds.size
    print(f"reference DOP853 matrix ODE at the package's accuracy {INTERVAL_ACCURACY:g} (rtol {rtol:.2g}, error "
          f"{err:.1e}, {few.size} speeds): {t_dop * 1e3:.1f} ms a speed; ratio DOP853 / package {t_dop / per_pkg:.2f}")
    lo, hi = args.scan
    t = time.perf_counter()
    res = anisorotor.stability(rotor, lo, hi)
    t_scan = time.perf_counter() - t
    print(f"stability scan {lo:g}..{hi:g} rad/s: {t_scan:.1f} s, {res.scan.points} speeds evaluated "
          f"({res.scan.grid_points} on the grid), resolution {res.scan.resolution:.3g} rad/s, "
          f"unstable {res.unstable}, peak RSS {peak_mb():.0f} MB")
    ratios = {"one speed after another, every phase evaluated": t_ref / t_pkg,
              "scipy DOP853 on the matrix ODE at matched accuracy": t_dop / per_pkg}
    name = min(ratios, key=lambda k: ratios[k] if np.isfinite(ratios[k]) else np.inf)
    print(f"speedup: {ratios[name]:.2f} (the multipliers of the scan's grid; against {name}, the smaller ratio)")


if __name__ == "__main__":
    main()
