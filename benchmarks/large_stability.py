"""Eigenvalue stability scans of large time-invariant rotors: the reduced scan against every eigenvalue.

The rotor of benchmarks/large_periodic.py (a 1.5 m flatted distributed Timoshenko shaft, mu_W = 0.18, three
15 kg disks) on *isotropic* damped bearings (1e7 N/m, 500 N s/m): a rotating asymmetry, time-invariant in
the rotating frame, unstable between its two critical speeds.  One BLAS thread.

* The package: ``unstable_intervals(rotor, 50, 350)`` at its defaults (2001 grid speeds, boundaries by root
  finding to 1e-10), reduced above 100 states (:mod:`anisorotor.growth_reduction`), timed whole.
* The straightforward reference: the unreduced scan, every eigenvalue of the state matrix at each grid
  speed (``reduce=False``).  Run whole where affordable (``--reference-elements``, default 50: 2001 dense
  eigenproblems of 408 states); at every size its cost is projected from one speed's eigenvalues (best of
  two) times the 2001 grid speeds, a lower bound (its boundary refinement is left out).
* Accuracy, by a second route at every size: each boundary of the reduced scan is found again on the
  unreduced sparse equations (:func:`anisorotor.equations.sparse_equations`), by root finding on the
  real part of the eigenvalue nearest the crossing one (Brent's method), computed by shift-invert Arnoldi
  (:func:`anisorotor.few_modes.quadratic_modes`; nothing dense of the model's size).  Printed: the largest
  relative difference of the boundaries.  Where the unreduced scan runs whole, its intervals are compared too.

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
from anisorotor.equations import equations, sparse_equations  # noqa: E402
from anisorotor.few_modes import quadratic_modes  # noqa: E402
from anisorotor.growth_reduction import growth_basis  # noqa: E402
from anisorotor.sections import FlattedCircle  # noqa: E402
from anisorotor.stability import unstable_intervals  # noqa: E402

LO, HI, K_BEARING, C_BEARING = 50.0, 350.0, 1.0e7, 500.0
GRID = 2001


def build(n: int) -> Rotor:
    els = [ShaftElement(LENGTH / n, FlattedCircle(DIAMETER, FLATS), 0.0, MAT) for _ in range(n)]
    disks = [Disk(k * n // 4, *DISK) for k in (1, 2, 3)]
    brg = [FlexibleBearing(node, K_BEARING, K_BEARING, C_BEARING, C_BEARING) for node in (0, n)]
    return Rotor(els, disks, brg, model={"shaft": "distributed", "shear": True, "rotary_inertia": True})


def _sparse_lambda(mats, speed, sigma):
    """The eigenvalue of the unreduced sparse equations at ``speed`` nearest ``sigma``."""
    get = mats.get
    d = mats["D0"] + speed * get("D1", 0 * mats["D0"])
    c = mats["K0"] + speed * get("K1", 0 * mats["K0"]) + speed**2 * get("K2", 0 * mats["K0"])
    lam, _ = quadratic_modes(mats["M"], d, c, 2, sigma=sigma)
    return lam[0]


def sparse_boundary(rotor, red_eq, b: float, rtol: float = 1e-10) -> float:
    """A boundary ``b`` of the reduced scan found again on the unreduced sparse equations: Brent's method on
    the real part of the eigenvalue nearest the place of the reduced one that grows on the unstable side (0
    for a real one, ``i omega`` for a pair), bracketed by ``b (1 +- 1e-4)``.  At a divergence two
    eigenvalues near 0 meet on the real axis and one of them crosses 0: the real part of the nearest is
    continuous there, not smooth, which Brent's bracketing takes."""
    from scipy.optimize import brentq

    mats = sparse_equations(rotor).mats
    lam = np.linalg.eigvals(red_eq.state_matrix(b * (1 + np.array([-1e-4, 1e-4]))))
    side = lam[np.argmax(lam.real.max(axis=1))]  # the unstable side: the crossing eigenvalue grows there
    target = side[np.argmax(side.real)]
    sigma = 1j * abs(target.imag) if abs(target.imag) > 1e-6 * max(abs(target), 1.0) else 0.0
    return float(brentq(lambda w: _sparse_lambda(mats, w, sigma).real, b * (1 - 1e-4), b * (1 + 1e-4),
                        xtol=rtol * b, rtol=rtol))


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
        red_eq = growth_basis(eq, np.linspace(LO, HI, GRID)).equations
        edges = [b for ab in res.unstable for b in ab if LO < b < HI]
        off = max((abs(sparse_boundary(rotor, red_eq, b) - b) / b for b in edges), default=float("nan"))
        line = (f"{n:4d} el, {2 * eq.n:5d} states: reduced scan {t_red:7.2f} s, basis {red['basis']} of "
                f"{red['full']}, estimate {red['estimate']:.1e} 1/s; unstable "
                + ", ".join(f"{a:.6f}..{b:.6f}" for a, b in res.unstable)
                + f" rad/s; boundaries vs the unreduced sparse equations {off:.1e} (relative); every eigenvalue: "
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
