"""Benchmark: the mu_W-speed stability chart of Fig. 2.12 (100 x 800 points, five delta-beta values).

The package's chart code (:func:`anisorotor.stability_chart`, which counts the
negative eigenvalues of C(Omega) from one symmetric eigenproblem per mu_W and
computes eigenvalues only where that count cannot decide) against a per-point
Python loop of ``numpy.linalg.eigvals`` on the same state matrices.  Both must
give the same unstable points, or boundaries within one grid step.

Run: python benchmarks/stability_chart.py [--quick]
"""

from __future__ import annotations

import sys
import time

import numpy as np

from anisorotor.equations import equations
from anisorotor.io import case_builder
from anisorotor.stability import GROWTH_TOL, stability_chart

QUICK = "--quick" in sys.argv
N_MU, N_SPEED = (20, 200) if QUICK else (100, 800)
DELTA_BETAS = (0, 30, 45, 60, 90)
MU = np.linspace(0.0, 0.99, N_MU)
SPEEDS = np.linspace(0.0, 3.0, N_SPEED)  # Omega / omega_1 at rest


def reference(build):
    out = np.zeros((MU.size, SPEEDS.size), bool)
    for i, mu in enumerate(MU):
        sys_ = equations(build(mu))
        w1 = np.sqrt(np.linalg.eigvalsh(np.linalg.solve(np.linalg.cholesky(sys_.mats["M"]),
                                                        np.linalg.solve(np.linalg.cholesky(sys_.mats["M"]),
                                                                        sys_.mats["K0"]).T))[0])
        for j, s in enumerate(SPEEDS):
            lam = np.linalg.eigvals(sys_.state_matrix(s * w1))
            out[i, j] = lam.real.max() > GROWTH_TOL * max(np.abs(lam).max(), 1.0)
    return out


def compare(a, b):
    """Points that differ must sit at a boundary: within one grid step of a change in ``b``."""
    diff = np.argwhere(a != b)
    bad = 0
    for i, j in diff:
        lo, hi = max(j - 1, 0), min(j + 2, b.shape[1])
        if np.all(b[i, lo:hi] == b[i, j]):
            bad += 1
    return diff.shape[0], bad


def main():
    t_pkg = t_ref = 0.0
    for db in DELTA_BETAS:
        build = case_builder("model3", "sections.flat.anisotropy", [f"elements.1.orientation_deg={db}"])
        t0 = time.perf_counter()
        chart = stability_chart(build, "mu_W", MU, SPEEDS, normalized=True)
        t1 = time.perf_counter()
        ref = reference(build)
        t2 = time.perf_counter()
        t_pkg += t1 - t0
        t_ref += t2 - t1
        ndiff, bad = compare(chart.unstable, ref)
        print(f"delta-beta {db:3d} deg: package {t1 - t0:7.3f} s, loop {t2 - t1:7.3f} s, "
              f"{int(ref.sum())} unstable points, {ndiff} differ ({bad} not at a boundary)")
        if bad:
            raise SystemExit("the package's chart differs from the reference away from boundaries")
    print(f"total: package {t_pkg:.3f} s, per-point loop {t_ref:.3f} s for {len(DELTA_BETAS)} x {N_MU} x {N_SPEED} points")
    print(f"speedup: {t_ref / t_pkg:.1f}")


if __name__ == "__main__":
    main()
