"""Eigenvalue stability scans of large time-invariant rotors: the reduced scan against every eigenvalue.

The rotor of benchmarks/large_periodic.py (a 1.5 m flatted distributed Timoshenko shaft, mu_W = 0.18, three
15 kg disks) on *isotropic* damped bearings (1e7 N/m, 500 N s/m): a rotating asymmetry, time-invariant in
the rotating frame, unstable between its two critical speeds.  One BLAS thread.

* The package: ``unstable_intervals(rotor, 50, 350)`` at its defaults (2001 grid speeds, boundaries by root
  finding to 1e-10), reduced above 100 states (:mod:`anisorotor.reduction.growth`), timed whole.
* The straightforward reference: the unreduced scan, every eigenvalue of the state matrix at each grid
  speed (``reduce=False``).  Run whole where affordable (``--reference-elements``, default 50: 2001 dense
  eigenproblems of 408 states); at every size its cost is projected from one speed's eigenvalues (best of
  two) times the 2001 grid speeds, a lower bound (its boundary refinement is left out).
* Accuracy, by a second route at every size: the real eigenvalue nearest 0 of the unreduced stiffness
  ``C(Omega)`` (dense LAPACK; singular exactly where the state matrix is, :func:`bracketed`) just below and
  just above each boundary of the reduced scan (this rotor's boundaries are divergences), which the package
  moved onto the unreduced equations by shift-invert on the state matrix and root finding.
  Printed: the smallest relative offset ``delta`` of ``DELTAS`` (tried tightest first) at which that
  eigenvalue changes sign between ``b (1 - delta)`` and ``b (1 + delta)`` at every boundary.  Where the
  unreduced scan runs whole, its intervals are compared too.

The last line, ``speedup:``, is the ratio at 200 elements against the projected lower bound of the
unreduced scan.

Run: ``python benchmarks/large_stability.py [--sizes 50 200 500] [--reference-elements 50]``.
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: F401  (first: one BLAS thread before numpy loads)

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from large_periodic import DIAMETER, DISK, FLATS, LENGTH, MAT  # noqa: E402

from anisorotor import Disk, FlexibleBearing, Rotor, ShaftElement  # noqa: E402
from anisorotor.equations import equations  # noqa: E402
from anisorotor.model.sections import FlattedCircle  # noqa: E402
from anisorotor.analysis.eigen_stability import unstable_intervals  # noqa: E402

LO, HI, K_BEARING, C_BEARING = 50.0, 350.0, 1.0e7, 500.0
GRID = 2001
DELTAS = [1e-9, 1e-7, 1e-5]  # relative offsets, tightest first, at which the boundaries are bracketed


def build(n: int) -> Rotor:
    els = [ShaftElement(LENGTH / n, FlattedCircle(DIAMETER, FLATS), 0.0, MAT) for _ in range(n)]
    disks = [Disk(k * n // 4, *DISK) for k in (1, 2, 3)]
    brg = [FlexibleBearing(node, K_BEARING, K_BEARING, C_BEARING, C_BEARING) for node in (0, n)]
    return Rotor(els, disks, brg, model={"shaft": "distributed", "shear": True, "rotary_inertia": True})


def bracketed(eq, b: float, delta: float) -> bool:
    """Whether the real eigenvalue nearest 0 of the unreduced stiffness ``C(Omega) = K0 + Omega K1 + Omega^2 K2``
    (dense LAPACK, a second route beside the package's shift-invert on the state matrix) changes sign between
    ``b (1 - delta)`` and ``b (1 + delta)``: this rotor's boundaries are divergences, where ``C`` is singular,
    which is where the state matrix is.  (The state matrix's own eigenvalue nearest 0 was the route until this
    stop: its round-off near 0, the matrix's norm set by the mesh's fastest modes, failed it at 1e-9 at 200
    elements where ``C``'s brackets the same boundaries to 1e-9 and 1e-10.  The largest real part of all would
    not do either: the fastest modes' round-off is larger than the crossing eigenvalue this close to it.)"""
    c = eq.stiffness(b * (1.0 + delta * np.array([-1.0, 1.0])))
    lam = np.linalg.eigvals(c)
    near = lam[np.arange(2), np.argmin(np.abs(lam), axis=1)]
    return bool(np.all(np.abs(near.imag) == 0.0) and np.sign(near[0].real) != np.sign(near[1].real))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[50, 200, 500])
    ap.add_argument("--reference-elements", type=int, nargs="*", default=[50])
    args = ap.parse_args()
    ratios = {}
    for n in args.sizes:
        rotor = build(n)
        t0 = time.perf_counter()
        res = unstable_intervals(rotor, LO, HI)
        t_red = time.perf_counter() - t0
        red = res.extra["reduction"]
        eq = equations(rotor)
        t_one, _ = best_time(lambda eq=eq: np.linalg.eigvals(eq.state_matrix(np.array([0.5 * (LO + HI)]))),
                             1 if n >= 500 else 2)
        projected = t_one * GRID
        edges = [b for ab in res.unstable for b in ab if LO < b < HI]
        tight = next((d for d in DELTAS if all(bracketed(eq, b, d) for b in edges)), None)
        off = "(no boundary)" if not edges else "none of " + str(DELTAS) if tight is None else f"{tight:.0e}"
        line = (f"{n:4d} el, {2 * eq.n:5d} states: reduced scan {t_red:7.2f} s, basis {red['basis']} of "
                f"{red['full']}, estimate {red['estimate']:.1e} 1/s; unstable "
                + ", ".join(f"{a:.6f}..{b:.6f}" for a, b in res.unstable)
                + f" rad/s; the unreduced C(Omega)'s eigenvalue nearest 0 brackets each boundary to {off} (relative); "
                f"every eigenvalue: "
                f"{t_one:.3f} s a speed, x {GRID} = {projected:.0f} s (lower bound)")
        if n in args.reference_elements:
            t0 = time.perf_counter()
            full = unstable_intervals(rotor, LO, HI, reduce=False)
            t_full = time.perf_counter() - t0
            diff = np.max(np.abs(np.array(full.unstable) - np.array(res.unstable)) / np.array(full.unstable))
            line += f"; unreduced scan run: {t_full:.1f} s, intervals agree to {diff:.1e} (relative)"
            ratios[n] = t_full / t_red
            print(f"ratio at {n} elements, unreduced scan (run) / reduced scan: {ratios[n]:.1f}")
        print(line, flush=True)
        print(f"ratio at {n} elements, unreduced scan (projected lower bound) / reduced scan: "
              f"{projected / t_red:.1f}")
        if n == 200:
            ratios["speedup"] = projected / t_red
    if "speedup" in ratios:
        print(f"speedup: {ratios['speedup']:.0f} (200 elements, against every eigenvalue at the 2001 grid "
              "speeds, projected from one speed: a lower bound of the unreduced scan)")


if __name__ == "__main__":
    main()
