"""Benchmark: the mu_W-speed stability chart of Fig. 2.12 (100 mu_W x 800 speeds, five delta-beta values).

The package: :func:`anisorotor.stability_chart` at its default, the chart from its boundaries
(:mod:`anisorotor.numerics.chart_boundaries`: divergence speeds from ``det C = 0``, the inertia count of
``C``, flutter boundaries root-found on each row's grid and followed from one mu_W to the next,
eigenvalues only where the structure does not decide and a cell cannot be certified).

The reference (the strongest straightforward one): batched ``numpy.linalg.eigvals`` over every
cell at the same resolution -- for each mu_W the rotor's equations, its omega_1, the state
matrices of all 800 speeds stacked and their eigenvalues in one call, unstable where
``max Re(lambda) > GROWTH_TOL max(|lambda|_max, 1)`` (the package's own threshold).  Written out
here, not the package's chart code.

Accuracy: both classify the same cells; every cell must agree (the count of disagreeing cells is
printed: 0, or the run stops).  Times are the minimum of a few runs, the two interleaved, one BLAS
thread.  Two ratios are printed:

* the whole chart (each builds its 500 rotors' equations: ``case_builder`` + ``equations`` + omega_1,
  the same for both) -- the conservative one, printed last as ``speedup:``;
* the eigenvalue work alone, on equations built beforehand (``chart_rows`` against the batched
  eigenvalues), which is what the boundaries change; the build time per row is printed too.

Also for information: the package's earlier structured path (``method="inertia"``).  It disagrees
with the reference at one cell of delta-beta 0: mu_W = 0.8 puts the upper divergence speed on
the last grid point (3 omega_1, to roundoff), where the reference's real eigenvalue (7.2e-7) falls
below the growth threshold (7.5e-7) while the inertia count says unstable; the chart from boundaries
computes the eigenvalues of a grid point that close to a divergence speed, as the reference does.

Run: python benchmarks/stability_chart.py [--quick]
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: E402,F401  (first: it sets one BLAS thread before numpy loads)

import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from anisorotor.numerics.chart_boundaries import BoundaryCurves, chart_rows  # noqa: E402
from anisorotor.equations import equations  # noqa: E402
from anisorotor.cases.files import case_builder  # noqa: E402
from anisorotor.analysis.modal import natural_frequencies  # noqa: E402
from anisorotor.analysis.eigen_stability import GROWTH_TOL, stability_chart  # noqa: E402

QUICK = "--quick" in sys.argv
N_MU, N_SPEED = (20, 200) if QUICK else (100, 800)
DELTA_BETAS = (0, 30, 45, 60, 90)
MU = np.linspace(0.0, 0.99, N_MU)
SPEEDS = np.linspace(0.0, 3.0, N_SPEED)  # Omega / omega_1 at rest
REPS = 2 if QUICK else 3


def systems_of(build):
    """Each mu_W's equations and its speeds in rad/s (the build both sides share)."""
    out = []
    for mu in MU:
        sys_ = equations(build(mu))
        out.append((sys_, SPEEDS * natural_frequencies(sys_)[0]))
    return out


def eigvals_cells(systems):
    """The reference: every eigenvalue of every cell, one batched eigvals per mu_W."""
    out = np.zeros((len(systems), SPEEDS.size), bool)
    for i, (sys_, sp) in enumerate(systems):
        lam = np.linalg.eigvals(sys_.state_matrix(sp))
        out[i] = lam.real.max(axis=1) > GROWTH_TOL * np.maximum(np.abs(lam).max(axis=1), 1.0)
    return out


def interleaved(fns, reps):
    """Minimum wall time of each of ``fns`` over ``reps`` rounds, run in turn (a loaded machine slows both)."""
    best, out = [np.inf] * len(fns), [None] * len(fns)
    for _ in range(reps):
        for k, fn in enumerate(fns):
            t0 = time.perf_counter()
            out[k] = fn()
            best[k] = min(best[k], time.perf_counter() - t0)
    return best, out


def follow(rows):
    """Boundary curves through the chart (rows linked value to value): how many were born and ended."""
    bc = BoundaryCurves()
    for mu, row in zip(MU, rows):
        bc.update(mu, row.boundaries, row.directions)
    return bc.born, bc.died


def main():
    tot = dict.fromkeys(("pkg", "ref", "inertia", "rows", "cells", "build"), 0.0)
    bad_total = 0
    for db in DELTA_BETAS:
        build = case_builder("model3", "sections.flat.anisotropy", [f"elements.1.orientation_deg={db}"])
        (tp, tr, ti), (chart, ref, inertia) = interleaved([
            lambda: stability_chart(build, "mu_W", MU, SPEEDS, normalized=True),
            lambda: eigvals_cells(systems_of(build)),
            lambda: stability_chart(build, "mu_W", MU, SPEEDS, normalized=True, method="inertia")], REPS)
        tb, systems = best_time(lambda: systems_of(build), REPS)
        (t_rows, t_cells), (rows, cells) = interleaved([
            lambda: chart_rows([s for s, _ in systems], [sp for _, sp in systems], MU),
            lambda: eigvals_cells(systems)], REPS)
        bad = int((chart.unstable != ref).sum()) + int((np.array([r.unstable for r in rows]) != cells).sum())
        bad_inertia = int((inertia.unstable != ref).sum())
        bad_total += bad
        evals = sum(r.evaluations for r in rows)
        born, died = follow(rows)
        for k, t in zip(tot, (tp, tr, ti, t_rows, t_cells, tb)):
            tot[k] += t
        print(f"delta-beta {db:3d} deg: chart from boundaries {tp:.3f} s, batched eigvals over every cell {tr:.3f} s "
              f"(inertia path {ti:.3f} s); eigenvalue work alone {t_rows:.3f} s vs {t_cells:.3f} s, building the "
              f"equations {tb:.3f} s; {int(ref.sum())} unstable cells, disagreeing cells {bad} (inertia path "
              f"{bad_inertia}); eigenvalues computed at {evals} of {ref.size} cells; {born} boundary curves "
              f"followed ({died} ended inside)")
        if bad:
            raise SystemExit("the chart from boundaries differs from the batched eigenvalues over every cell")
    n = len(DELTA_BETAS) * N_MU
    print(f"total for {len(DELTA_BETAS)} x {N_MU} x {N_SPEED} cells: chart from boundaries {tot['pkg']:.3f} s, "
          f"batched eigvals over every cell {tot['ref']:.3f} s, inertia path {tot['inertia']:.3f} s; "
          f"disagreeing cells {bad_total}")
    print(f"per mu_W row: building the equations {1e3 * tot['build'] / n:.2f} ms (both sides), eigenvalue work "
          f"{1e3 * tot['rows'] / n:.2f} ms from boundaries vs {1e3 * tot['cells'] / n:.2f} ms over every cell")
    print(f"ratio batched eigvals over every cell / chart from boundaries, eigenvalue work alone (equations built "
          f"beforehand): {tot['cells'] / tot['rows']:.1f}")
    print(f"ratio batched eigvals over every cell / inertia path (stability_chart method='inertia'), whole chart: "
          f"{tot['ref'] / tot['inertia']:.2f}")
    print(f"ratio batched eigvals over every cell / chart from boundaries, whole chart: {tot['ref'] / tot['pkg']:.2f}")
    print(f"speedup: {tot['ref'] / tot['pkg']:.2f} (whole chart, both building their equations, against batched "
          f"numpy.linalg.eigvals over every cell, the strongest reference)")


if __name__ == "__main__":
    main()
