"""Dense Hill: the pencil in real coordinates (the package) against the complex pencil, at one truncation.

The package (:meth:`anisorotor.analysis.hill.HillSystem.eigen`, ``solver="dense"``) takes the Hill pencil in the real
coefficients of ``cos(j w t)``, ``sin(j w t)`` (a unitary change of the harmonics, ``hill._RealHarmonics``),
where the pencil of real equations is real, and solves it with LAPACK's real eigensolver; its eigenvectors
are mapped back for the central-harmonic weights.  The reference (the straightforward one): the same pencil
as assembled, complex, with the same elimination of the massless rows (``HillSystem._deflated``) and complex
LAPACK (``numpy.linalg.eig``, or ``scipy.linalg.eig`` on a pencil), eigenvectors included, as the package
computed it before.  Both timed whole (assembly included), minimum of ``--reps`` runs, one BLAS thread.

Accuracy: the largest distance between the two sets of eigenvalues (matched optimally), relative to the
largest modulus, is printed; both must give the same set.

Run: python benchmarks/hill_dense.py [--quick]
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: E402,F401  (first: it sets one BLAS thread before numpy loads)

import sys  # noqa: E402

import numpy as np  # noqa: E402
import scipy.linalg  # noqa: E402
from scipy.optimize import linear_sum_assignment  # noqa: E402

from anisorotor import load_case  # noqa: E402
from anisorotor.analysis.hill import HillSystem  # noqa: E402
from anisorotor.analysis.modal import natural_frequencies  # noqa: E402

QUICK = "--quick" in sys.argv
REPS = 1 if QUICK else 2
#: (case, frame, truncation): the 8-state single-disk rotor of Fig. 2.18a (massless bearings condensed), and the
#: generator on journal bearings (64 states: a pencil of 2112 at 16 harmonics)
CASES = [("flexible3-mu03", "rotating", 16), ("journal-generator", "rotating", 8 if QUICK else 16)]


def complex_route(hs, speed, n):
    """The reference: the complex pencil, deflated as the package does, complex LAPACK with vectors."""
    a, b = hs.matrices(speed, n)
    a, b = hs._deflated(a, b, n)
    lam, _ = np.linalg.eig(a) if b is None else scipy.linalg.eig(a, b)
    return lam[np.isfinite(lam)]


def speed_of(rotor):
    if rotor.is_speed_dependent:  # a bearing table: a speed inside it
        lo, hi = next(b.table.range for b in rotor.bearings if getattr(b, "is_speed_dependent", False))
        return 0.5 * (lo + hi) + 0.1 * (hi - lo), rotor.at_speed(0.5 * (lo + hi) + 0.1 * (hi - lo))
    return 1.02 * natural_frequencies(rotor)[0], rotor


def main():
    ratios = []
    for case, frame, n in CASES:
        speed, rotor = speed_of(load_case(case))
        hs = HillSystem(rotor, frame)
        tp, (lam, _) = best_time(lambda: hs.eigen(speed, n), REPS)
        tr, ref = best_time(lambda: complex_route(hs, speed, n), REPS)
        i, j = linear_sum_assignment(np.abs(lam[:, None] - ref[None, :]))
        if lam.size != ref.size:
            raise SystemExit(f"{case}: {lam.size} eigenvalues against {ref.size}")
        diff = float(np.abs(lam[i] - ref[j]).max() / np.abs(ref).max())
        size = 2 * hs.n * (2 * n + 1)
        ratios.append(tr / tp)
        print(f"{case} ({frame}, {hs.n_state} states, truncation {n}: pencil of {size}): real coordinates "
              f"{tp:.3f} s, complex pencil {tr:.3f} s, ratio complex / real {tr / tp:.2f}; eigenvalues "
              f"{lam.size}, largest difference {diff:.1e} (relative to the largest)")
    print(f"speedup: {min(ratios):.2f} (dense Hill eigenproblem, real coordinates against the complex pencil by "
          "complex LAPACK, the smaller of the two cases)")


if __name__ == "__main__":
    main()
