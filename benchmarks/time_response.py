"""Benchmark: 1 s of model 5 (two disks) at constant speed, package RK4 against scipy solve_ivp at matched accuracy.

Both integrate the same rotating-frame equations (Eq. 2.77) with unbalance on both
disks and gravity, from rest, and both deliver the state at the package's every
step (1/40 of the shortest natural period, the default).  The package runs its
compiled fixed-step RK4, called once before timing so numba's compilation (cached
on disk) is not counted.

References: scipy ``solve_ivp`` with RK45, DOP853, LSODA and Radau (the implicit
ones given the constant Jacobian) on ``x' = A x + b0 + cos(Omega t) bc +
sin(Omega t) bs``, the forcing's three vectors precomputed (the cheapest
straightforward right-hand side).

Accuracy: every error is the largest difference of the disk displacements over
all samples, relative to their peak, against a tight solution (DOP853, rtol 1e-12,
atol 1e-18; its own error, checked against rtol 1e-13, is printed).  For each
reference method the rtol is the loosest in quarter decades from 1e-3 (a scan by
decades, then refined) whose error is at most the package's: matched accuracy;
atol is rtol x each state component's peak or 1e-12 fixed, whichever is faster.  Times are the
minimum of several runs.  Prints the package's error, each reference's tolerance,
error, time and ratio (reference time / package time), and last ``speedup: X``,
the smallest of those ratios (the conservative one).

Run: ``python benchmarks/time_response.py [--quick]``
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: E402,F401  (first: it sets one BLAS thread before numpy loads)

import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from anisorotor import load_case  # noqa: E402
from anisorotor.equations import equations  # noqa: E402
from anisorotor.timedomain.simulate import simulate  # noqa: E402

QUICK = "--quick" in sys.argv
METHODS = ("RK45", "DOP853", "LSODA", "Radau")
IMPLICIT = ("LSODA", "Radau", "BDF")
DECADES = 10.0 ** -np.arange(3, 12)  # rtol 1e-3 .. 1e-11, then refined by quarter decades
REPS = 2 if QUICK else 3



def main(speed: float = 150.0, duration: float = 1.0) -> float:
    if QUICK:
        duration = 0.25
    rotor = load_case("model5")
    sys_ = equations(rotor)
    n = sys_.n
    simulate(rotor, speed=speed, duration=0.01, initial="rest")  # compile / load the numba cache
    t_pkg, res = best_time(lambda: simulate(rotor, speed=speed, duration=duration, initial="rest",
                                            record="state"), 5 * REPS)

    a = sys_.state_matrix(speed)
    minv = np.linalg.inv(sys_.mats["M"])
    f = sys_.forces
    b0, bc, bs = np.zeros(2 * n), np.zeros(2 * n), np.zeros(2 * n)
    b0[n:] = minv @ (speed**2 * f["f2"] + speed * f["f1"])  # unbalance (constant in the rotating frame)
    bc[n:] = minv @ f["g_c"]  # gravity turns with phi = Omega t
    bs[n:] = minv @ f["g_s"]

    def rhs(t, x):
        return a @ x + b0 + np.cos(speed * t) * bc + np.sin(speed * t) * bs

    def jac(t, x):
        return a

    t_eval = res.time[0][np.isfinite(res.time[0])]
    t_eval = t_eval[t_eval <= duration]
    disks = [sys_.dofs.index((d.node, c)) for d in rotor.disks for c in ("zeta", "eta")]

    def run(method, rtol, atol):
        kw = {"jac": jac} if method in IMPLICIT else {}
        return solve_ivp(rhs, (0.0, t_eval[-1]), np.zeros(2 * n), method=method, rtol=rtol, atol=atol,
                         t_eval=t_eval, **kw)

    tight = run("DOP853", 1e-12, 1e-18)
    q_tight = tight.y[:n].T[:, disks]
    peak = np.abs(q_tight).max()
    scale = np.abs(tight.y).max(axis=1)

    def error(q):
        return float(np.abs(q - q_tight).max() / peak)

    err_tight = error(run("DOP853", 1e-13, 1e-19).y[:n].T[:, disks])
    err_pkg = error(res.state[0][: t_eval.size, :n][:, disks])
    print(f"model 5, {duration:g} s at {speed:g} rad/s from rest (unbalance + gravity), {t_eval.size} samples; "
          f"errors relative to the peak {peak:.3g} m of the disk displacements, against DOP853 rtol 1e-12 "
          f"(its own error {err_tight:.1e})")
    print(f"package RK4 ({res.params['step']:.3g} s step): {t_pkg * 1e3:.2f} ms, error {err_pkg:.2e}")

    def matched(sol):
        return sol.success and sol.y.shape[1] == t_eval.size and error(sol.y[:n].T[:, disks]) <= err_pkg

    def loosest(solve):
        """(time, rtol) of the loosest rtol in quarter decades from 1e-3 whose error is at most the package's."""
        for rtol in DECADES:
            t0 = time.perf_counter()
            ok = matched(solve(rtol))
            t1 = time.perf_counter() - t0
            if ok:
                break
        else:
            return None
        if rtol == DECADES[0]:
            return t1, rtol
        for finer in rtol * 10.0 ** (np.arange(3, 0, -1) / 4.0):  # the quarter decades above it, loosest first
            t0 = time.perf_counter()
            if matched(solve(finer)):
                return time.perf_counter() - t0, finer
        return t1, rtol

    ratios = {}
    for method in METHODS:
        best = None
        for atol_name, atol_of in (("rtol x peak", lambda r: r * scale), ("1e-12", lambda r: 1e-12)):
            found = loosest(lambda rtol: run(method, rtol, atol_of(rtol)))
            if found is not None and (best is None or found[0] < best[0]):
                best = (found[0], found[1], atol_name, atol_of(found[1]))
        if best is None:
            print(f"scipy {method}: no rtol down to {DECADES[-1]:.0e} reaches the package's error")
            continue
        _, rtol, atol_name, atol = best
        t_ref, sol = best_time(lambda: run(method, rtol, atol), REPS)
        ratios[method] = t_ref / t_pkg
        print(f"scipy solve_ivp {method} at matched accuracy (rtol {rtol:.2g}, atol {atol_name}): "
              f"{t_ref * 1e3:.1f} ms ({sol.nfev} evaluations), error {error(sol.y[:n].T[:, disks]):.2e}; "
              f"ratio {method} / package {ratios[method]:.1f}")
    strongest = min(ratios, key=ratios.get)
    print(f"speedup: {ratios[strongest]:.1f} (against scipy {strongest}, the strongest reference, at matched accuracy)")
    return ratios[strongest]


if __name__ == "__main__":
    main()
