"""Benchmark: the mu_W-speed stability chart of Fig. 2.12 (100 x 800 points, five delta-beta values).

The package's structured chart (:func:`anisorotor.stability_chart`, which counts
the negative eigenvalues of C(Omega) from one symmetric eigenproblem per mu_W and
computes eigenvalues only where that count cannot decide) against two references
on the same state matrices:

* the package's own batched brute force, ``stability_chart(..., structured=False)``
  (every eigenvalue of every point, the state matrices of a row stacked into one
  batched ``numpy.linalg.eig``) -- the strong reference: it isolates what the
  structure buys, not what batching buys;
* a per-point Python loop of ``numpy.linalg.eigvals`` (the naive reference).

Accuracy: all three classify the same points (exact eigenvalues, the same growth
threshold); they must agree, or differ only within one grid step of a boundary.
Times are the minimum of a few runs (the loop, the slowest, is run once; one BLAS
thread throughout).  Prints both ratios with their reference named, and last
``speedup: X``: the ratio against the batched brute force (the conservative one).

Run: python benchmarks/stability_chart.py [--quick]
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: E402,F401  (first: it sets one BLAS thread before numpy loads)

import sys  # noqa: E402

import numpy as np  # noqa: E402

from anisorotor.equations import equations  # noqa: E402
from anisorotor.io import case_builder  # noqa: E402
from anisorotor.stability import GROWTH_TOL, stability_chart  # noqa: E402

QUICK = "--quick" in sys.argv
N_MU, N_SPEED = (20, 200) if QUICK else (100, 800)
DELTA_BETAS = (0, 30, 45, 60, 90)
MU = np.linspace(0.0, 0.99, N_MU)
SPEEDS = np.linspace(0.0, 3.0, N_SPEED)  # Omega / omega_1 at rest
REPS = 2 if QUICK else 3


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
    t_pkg = t_bf = t_loop = 0.0
    for db in DELTA_BETAS:
        build = case_builder("model3", "sections.flat.anisotropy", [f"elements.1.orientation_deg={db}"])
        tp, chart = best_time(lambda: stability_chart(build, "mu_W", MU, SPEEDS, normalized=True), REPS)
        tb, brute = best_time(lambda: stability_chart(build, "mu_W", MU, SPEEDS, normalized=True,
                                                      structured=False), REPS)
        tl, loop = best_time(lambda: reference(build), 1)
        t_pkg, t_bf, t_loop = t_pkg + tp, t_bf + tb, t_loop + tl
        nd_b, bad_b = compare(chart.unstable, brute.unstable)
        nd_l, bad_l = compare(chart.unstable, loop)
        print(f"delta-beta {db:3d} deg: structured {tp:7.3f} s, batched brute force {tb:7.3f} s, "
              f"per-point loop {tl:7.3f} s; {int(loop.sum())} unstable points; differ from brute force "
              f"{nd_b} ({bad_b} not at a boundary), from the loop {nd_l} ({bad_l} not at a boundary)")
        if bad_b or bad_l:
            raise SystemExit("the package's chart differs from a reference away from boundaries")
    print(f"total for {len(DELTA_BETAS)} x {N_MU} x {N_SPEED} points: structured {t_pkg:.3f} s, "
          f"batched brute force {t_bf:.3f} s, per-point loop {t_loop:.3f} s")
    print(f"ratio per-point loop / structured: {t_loop / t_pkg:.1f}")
    print(f"ratio batched brute force (stability_chart structured=False) / structured: {t_bf / t_pkg:.2f}")
    print(f"speedup: {t_bf / t_pkg:.2f} (against the batched brute force, the strongest reference)")


if __name__ == "__main__":
    main()
