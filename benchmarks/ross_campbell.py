"""Campbell diagram of a ROSS rotor imported by ``import-ross``, against ROSS's own ``run_campbell``.

The rotor is a held-out ROSS model (tools/ross_models.py, seed 1, 40 shaft elements: hollow and
tapered elements of two materials, two disks, two cross-coupled journal bearings tabulated over speed,
a cross-coupled seal), built and saved by ROSS in this run, then imported by anisorotor
(``anisorotor.import_ross``: no ROSS needed for that step).  Both tools then compute the damped
natural frequencies over the same speeds:

* ROSS: ``Rotor.run_campbell(speeds, frequencies=12)`` (its 6 DOF per node, sparse ARPACK,
  bearing coefficients evaluated at each speed), after one untimed call, its result cache defeated;
* anisorotor: ``campbell(rotor, speeds)`` (4 lateral DOF per node, dense eigenvalues of every mode,
  the bearing tables interpolated at each speed), and the import itself timed apart.

Matched accuracy: the lowest 12 lateral eigenvalues of both at three of the speeds are compared (ROSS's
``run_modal``), and the largest relative difference is printed; the two tools solve the same finite-element
model, so it is the resampling of ROSS's coefficient splines (about 1e-6) that separates them.
Ratios are ROSS's time over anisorotor's (import included in the conservative one).
Times are minima of repeated runs (one BLAS thread throughout).  Needs ROSS (the 'ross' extra).

Run: ``python benchmarks/ross_campbell.py [--quick]``.
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: E402,F401  (first: it sets one BLAS thread before numpy loads)

import sys  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
import ross_models  # noqa: E402

from anisorotor import import_ross  # noqa: E402
from anisorotor.cases.files import build_rotor, validate  # noqa: E402
from anisorotor.analysis.modal import campbell  # noqa: E402

QUICK = "--quick" in sys.argv
N_EL = 20 if QUICK else 40
SPEEDS = np.linspace(0.0, 1000.0, 21 if QUICK else 51)
REPS = 2 if QUICK else 3


def main() -> None:
    import ross as rs

    ross_rotor = ross_models.build_rotor(rs, 1, n_elements=N_EL)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "rotor.toml"
        ross_rotor.save(path)
        t_import, case = best_time(lambda: import_ross(path), REPS)
    rotor = build_rotor(validate(case))
    print(f"rotor: {N_EL} elements, {len(SPEEDS)} speeds 0..1000 rad/s; ROSS {rs.__version__}")

    # ROSS keeps the results of run_modal / run_campbell by their arguments (methodtools.lru_cache): every
    # timed call gets speeds scaled by a new (1 - k 1e-12), so none is answered from that cache
    shift = iter(range(1, 100))
    ross_rotor.run_campbell(SPEEDS[:2] + 0.5, frequencies=12)  # untimed first call

    def ross_run():
        return ross_rotor.run_campbell(SPEEDS * (1.0 - 1e-12 * next(shift)), frequencies=12)

    t_ross, _ = best_time(ross_run, REPS)
    t_ours, result = best_time(lambda: campbell(rotor, SPEEDS), REPS)

    worst = 0.0
    for speed in (SPEEDS[5], SPEEDS[len(SPEEDS) // 2], SPEEDS[-3]):
        ross_ev = ross_models.lateral_eigenvalues(ross_rotor, speed)[:12]
        k = int(np.argmin(np.abs(result.speeds - speed)))
        ours = result.eigenvalues[k]
        ours = ours[ours.imag > 0]
        for lam in ross_ev:
            worst = max(worst, float(np.min(np.abs(ours - lam)) / abs(lam)))
    print(f"largest relative difference of the lowest 12 lateral eigenvalues (3 speeds): {worst:.1e}")
    print(f"import-ross: {t_import * 1e3:.1f} ms")
    print(f"ROSS run_campbell (12 frequencies): {t_ross:.3f} s; anisorotor campbell (all modes): {t_ours:.3f} s")
    print(f"ratio vs ROSS run_campbell, Campbell only: {t_ross / t_ours:.1f}")
    print(f"ratio vs ROSS run_campbell, import + Campbell: {t_ross / (t_ours + t_import):.1f}")
    print(f"speedup: {t_ross / (t_ours + t_import):.1f}")


if __name__ == "__main__":
    main()
