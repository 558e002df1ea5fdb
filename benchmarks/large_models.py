"""Industrial-size rotors: a few modes and a Campbell diagram, anisorotor against ROSS, as the mesh grows.

The rotor of issue 13: one uniform round steel shaft, 1.5 m long, 50 mm in diameter, Timoshenko
elements with distributed mass, three disks (at 1/4, 1/2 and 3/4 of the length) and isotropic damped
bearings at the ends; 50, 200, 500 and 1000 elements (204 .. 4004 coordinates).  The same rotor is built
in ROSS 2.3 (the 'ross' extra), the reference: the package a rotordynamicist would otherwise use.

Timed (one BLAS thread, best of repeated runs where a run is short; the machine is shared, so the times
are noisy but each ratio is measured in the same run):

* the lowest ``MODES`` = 12 lateral whirl frequencies at one speed: anisorotor's ``modal(..., modes=12)``
  (shift-invert Arnoldi on the sparse quadratic eigenproblem, :mod:`anisorotor.numerics.few_modes`) against
  ROSS's ``run_modal(speed, num_modes=ROSS_MODES)``, 20 frequencies, which hold the lowest 12 lateral
  ones (ROSS 2.3's elements have 6 DOF per node: 8 axial and torsional modes come among them; ROSS
  forms the dense state matrix, ``M^-1 K`` by a dense solve, and runs ARPACK shift-invert on its dense
  LU).  Up to 200 elements anisorotor's own dense route (``solver="dense"``, every eigenvalue of the
  state matrix) is timed too, with its agreement with the sparse route;
* a Campbell diagram over ``SPEEDS`` = 50 speeds: ``campbell(..., modes=12)`` (Arnoldi warm-started from
  the last speed's modes, modes tracked) against ``run_campbell(speeds, frequencies=20)``.  ROSS's cost
  per speed does not depend on the speed, and it is minutes a speed on the large meshes, so its Campbell
  is timed on ``ROSS_CAMPBELL_SPEEDS[n]`` of the 50 speeds (evenly spread) and scaled to 50; the output
  says on how many.

Matched accuracy: both tools give their frequencies to about machine precision of their own models;
the two models differ (element formulations), so the agreement of the lowest 12 lateral frequencies is
printed beside the times (the target: 0.1 %).  How the cost grows with N is fitted (``time ~ N^p``)
over 200 .. 1000 elements for each tool.  The last line, ``speedup:``, is the Campbell at 500 elements
against ROSS's, the issue's target of 10x.

``--jobs [--quick] [JOB ...]`` runs issue 29's table instead, one row a job with its time, reference, agreement
and peak memory (:mod:`_support.jobs`).

Run: ``python benchmarks/large_models.py [--quick]`` (``--quick``: 50 and 200 elements, two minutes;
the full run took 47 minutes on a loaded 2-core machine, 45 of them ROSS: about 140 s a speed at 500
elements and 810 s at 1000, two calls each at 1000).
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: E402,F401  (first: it sets one BLAS thread before numpy loads)

import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from anisorotor import Circle, Disk, FlexibleBearing, Material, Rotor, ShaftElement  # noqa: E402
from anisorotor.analysis.modal import campbell, modal  # noqa: E402

QUICK = "--quick" in sys.argv
SIZES = (50, 200) if QUICK else (50, 200, 500, 1000)
LENGTH, DIAMETER = 1.5, 0.05
MAT = Material(211e9, 7810.0, 81.2e9)
DISK = (15.0, 0.25, 0.13)  # m, Theta_p, Theta_a
K_BEARING, C_BEARING = 2.0e7, 500.0
MODES, SPEEDS, SPEED = 12, 50, 500.0
ROSS_FREQUENCIES = 20  # frequencies asked of ROSS: they hold the lowest 12 lateral ones (checked below)
ROSS_MODES = 2 * ROSS_FREQUENCIES
ROSS_CAMPBELL_SPEEDS = {50: 5, 200: 5, 500: 2, 1000: 1}  # speeds of ROSS's Campbell actually run


def build(n: int) -> Rotor:
    els = [ShaftElement(LENGTH / n, Circle(DIAMETER), 0.0, MAT) for _ in range(n)]
    disks = [Disk(k * n // 4, *DISK) for k in (1, 2, 3)]
    brg = [FlexibleBearing(node, K_BEARING, K_BEARING, C_BEARING, C_BEARING) for node in (0, n)]
    return Rotor(els, disks, brg, model={"shaft": "distributed", "shear": True, "rotary_inertia": True})


def build_ross(n: int):
    import ross as rs

    steel = rs.Material(name="steel_large", rho=MAT.density, E=MAT.young_modulus, G_s=MAT.shear_modulus)
    shaft = [rs.ShaftElement(L=LENGTH / n, idl=0.0, odl=DIAMETER, material=steel, shear_effects=True,
                             rotary_inertia=True, gyroscopic=True) for _ in range(n)]
    disks = [rs.DiskElement(n=k * n // 4, m=DISK[0], Id=DISK[2], Ip=DISK[1]) for k in (1, 2, 3)]
    brg = [rs.BearingElement(n=node, kxx=K_BEARING, cxx=C_BEARING) for node in (0, n)]
    return rs.Rotor(shaft, disks, brg)


def ross_lateral(ross, res):
    """ROSS's damped frequencies of a ``run_modal`` result, split into lateral ones (x, y and the two
    tilts carry most of the mode; ROSS 2.3's elements have 6 DOF per node, with axial and torsional modes
    among the lowest) and the count of the others."""
    ev, vec = np.asarray(res.evalues), np.asarray(res.evectors)
    disp = vec[: ross.ndof]
    lateral = np.isin(np.arange(ross.ndof) % ross.number_dof, [0, 1, 3, 4])
    share = np.sum(np.abs(disp[lateral]) ** 2, axis=0) / np.sum(np.abs(disp) ** 2, axis=0)
    up = ev.imag > 1e-6
    return np.sort(ev.imag[up & (share > 0.5)]), int(np.sum(up & (share <= 0.5)))


def timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def measure(n: int, speeds: np.ndarray) -> dict:
    """Every time and agreement of one mesh (see the module notes)."""
    rotor, ross = build(n), build_ross(n)
    small = n <= 200
    row = {"n": n, "dof": 4 * (n + 1)}
    row["modal"], ours = best_time(lambda: modal(rotor, SPEED, modes=MODES), 3 if small else 2)
    if small:  # anisorotor's own dense route on the same equations
        row["dense"], dense = best_time(lambda: modal(rotor, SPEED, modes=MODES, solver="dense"), 2)
        a, b = (np.sort_complex(x.eigenvalues) for x in (dense, ours))
        row["dense_diff"] = float(np.max(np.abs(a - b) / np.abs(a)))
    row["campbell"] = best_time(lambda: campbell(rotor, speeds, modes=MODES), 2 if small else 1)[0]
    # ROSS caches run_modal per speed (methodtools.lru_cache): each timed call at a speed of its own
    fresh = iter(SPEED * (1.0 + 1e-9 * np.arange(1, 10)))
    row["ross_modal"], res = best_time(lambda: ross.run_modal(next(fresh), num_modes=ROSS_MODES), 2 if small else 1)
    theirs, other = ross_lateral(ross, res)
    if theirs.size < MODES:
        raise RuntimeError(f"{n} elements: ROSS's {ROSS_FREQUENCIES} frequencies hold {theirs.size} lateral ones")
    row["freq_diff"] = float(np.max(np.abs(np.sort(ours.fixed_frame_frequencies) / theirs[:MODES] - 1.0)))
    row["ross_other"] = other
    count = ROSS_CAMPBELL_SPEEDS[n]
    pick = np.linspace(0, speeds.size - 1, count).round().astype(int) if count > 1 else [speeds.size // 2]
    sub = speeds[pick]
    row["ross_speeds"] = count
    row["ross_campbell"] = timed(lambda: ross.run_campbell(sub, frequencies=ROSS_FREQUENCIES))[0] * speeds.size / count
    return row


def report(rows: list) -> None:
    print()
    print(f"{'elements':>8} {'DOF':>5} {'modal [s]':>10} {'dense [s]':>10} {'ROSS modal':>11} {'ratio':>6} "
          f"{'campbell [s]':>13} {'ROSS campbell':>14} {'(speeds run)':>13} {'ratio':>7} {'freq. diff':>11}")
    for r in rows:
        dense = f"{r['dense']:10.3f}" if "dense" in r else f"{'-':>10}"
        print(f"{r['n']:8d} {r['dof']:5d} {r['modal']:10.3f} {dense} {r['ross_modal']:11.2f} "
              f"{r['ross_modal'] / r['modal']:6.1f} {r['campbell']:13.2f} {r['ross_campbell']:14.1f} "
              f"{r['ross_speeds']:>10d}/50 {r['ross_campbell'] / r['campbell']:7.1f} {100 * r['freq_diff']:10.1e}%")
    for r in rows:
        if "dense" in r:
            print(f"{r['n']} elements: anisorotor sparse vs dense route, largest eigenvalue difference "
                  f"{r['dense_diff']:.1e} (relative); dense / sparse time {r['dense'] / r['modal']:.1f}x")
    print(f"ROSS asked for {ROSS_FREQUENCIES} frequencies ({ROSS_MODES} eigenvalues; run_campbell asks run_modal for "
          f"{2 * (ROSS_FREQUENCIES + 2)}): {rows[-1]['ross_other']} of them axial or torsional at {rows[-1]['n']} "
          "elements, the lowest 12 lateral ones compared")
    print("ROSS's Campbell timed on the speeds run (spread over the 50) and scaled to 50; anisorotor's on all 50")
    worst = max(r["freq_diff"] for r in rows)
    print(f"lowest {MODES} lateral frequencies at {SPEED:g} rad/s, anisorotor against ROSS: within {100 * worst:.1e} % "
          f"on every mesh ({'within' if worst <= 1e-3 else 'OUTSIDE'} the 0.1 % asked)")
    big = [r for r in rows if r["n"] >= 200]
    if len(big) >= 2:
        ns = np.log([r["n"] for r in big])
        for label, key in (("anisorotor modal", "modal"), ("ROSS run_modal", "ross_modal"),
                           ("anisorotor campbell", "campbell"), ("ROSS run_campbell", "ross_campbell")):
            slope = np.polyfit(ns, np.log([r[key] for r in big]), 1)[0]
            print(f"cost growth, {label}: time ~ N^{slope:.2f} (fit over {', '.join(str(r['n']) for r in big)} "
                  "elements)")
    for r in rows:
        print(f"ratio ROSS run_campbell / anisorotor campbell (50 speeds, {MODES} lateral frequencies), "
              f"{r['n']} elements: {r['ross_campbell'] / r['campbell']:.1f}x")
    key = next((r for r in rows if r["n"] == 500), rows[-1])
    print(f"speedup: {key['ross_campbell'] / key['campbell']:.1f}")


def main():
    speeds = np.linspace(0.0, 1000.0, SPEEDS)
    # one-off set-up of each tool (imports, caches, ROSS's first call), not timed
    modal(build(50), 1.0, modes=MODES)
    build_ross(50).run_modal(1.0, num_modes=ROSS_MODES)
    rows = []
    for n in SIZES:
        rows.append(measure(n, speeds))
        r = rows[-1]
        print(f"{n} elements: modal {r['modal']:.3f} s, ROSS {r['ross_modal']:.2f} s; campbell {r['campbell']:.2f} s, "
              f"ROSS {r['ross_campbell']:.1f} s (scaled from {r['ross_speeds']} speeds); "
              f"frequencies within {100 * r['freq_diff']:.1e} %", flush=True)
    report(rows)


if __name__ == "__main__":
    if "--jobs" in sys.argv:  # issue 29's table: one row a job (benchmarks/_support/jobs.py)
        from _support import jobs

        jobs.main([a for a in sys.argv[1:] if not a.startswith("--")])
    else:
        main()
