"""Industrial-size rotors: a few modes and a Campbell diagram, anisorotor against ROSS, as the mesh grows.

The rotor of issue 13: one uniform round steel shaft, 1.5 m long, 50 mm in diameter, Timoshenko
elements with distributed mass, three disks (at 1/4, 1/2 and 3/4 of the length) and isotropic damped
bearings at the ends; 50, 200, 500 and 1000 elements (204 .. 4004 coordinates).  The same rotor is built
in ROSS 2.3 (the 'ross' extra).

Timed (one BLAS thread, best of repeated runs; the machine is shared, so the times are noisy but each
ratio is measured in the same run):

* the lowest ``MODES`` = 12 lateral whirl frequencies at one speed: anisorotor's ``modal(..., modes=12)``
  (shift-invert Arnoldi on the sparse quadratic eigenproblem, :mod:`anisorotor.few_modes`; dense
  up to 100 states) against ROSS's ``run_modal(speed, num_modes=2 F)`` with F the frequencies that hold
  the lowest 12 lateral ones (ROSS 2.3's elements have 6 DOF per node: axial and torsional modes come
  among them; ROSS forms the dense state matrix and runs ARPACK shift-invert on it);
* a Campbell diagram over ``SPEEDS`` = 50 speeds: ``campbell(..., modes=12)`` (warm-started Arnoldi,
  modes tracked) against ``run_campbell(speeds, frequencies=F)``.  ROSS's Campbell is timed on every
  tenth speed and scaled to 50 (its cost per speed does not depend on the speed); so is anisorotor's
  dense route where it is timed.

Matched accuracy: both tools give their frequencies to about machine precision of their own models;
the two models differ (element formulations), so the agreement of the lowest 12 frequencies is printed
beside the times (the target: 0.1 %).  The last line, ``speedup:``, is the Campbell at 500 elements
against ROSS's, the issue's target of 10x.

Run: ``python benchmarks/large_models.py [--quick]`` (``--quick``: 50 and 200 elements).
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: E402,F401  (first: it sets one BLAS thread before numpy loads)

import sys  # noqa: E402

import numpy as np  # noqa: E402

from anisorotor import Circle, Disk, FlexibleBearing, Material, Rotor, ShaftElement  # noqa: E402
from anisorotor.modal import campbell, modal  # noqa: E402

QUICK = "--quick" in sys.argv
SIZES = (50, 200) if QUICK else (50, 200, 500, 1000)
LENGTH, DIAMETER = 1.5, 0.05
MAT = Material(211e9, 7810.0, 81.2e9)
DISK = (15.0, 0.25, 0.13)  # m, Theta_p, Theta_a
K_BEARING, C_BEARING = 2.0e7, 500.0
MODES, SPEEDS, SPEED = 12, 50, 500.0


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


def ross_lateral(ross, speed, num_modes):
    """ROSS's damped frequencies at ``speed`` among its ``num_modes`` eigenvalues, split into lateral ones
    (x, y and the two tilts carry most of the mode; ROSS 2.3's elements have 6 DOF per node, with axial and
    torsional modes among the lowest) and the count of the others."""
    res = ross.run_modal(speed, num_modes=num_modes)
    ev, vec = np.asarray(res.evalues), np.asarray(res.evectors)
    disp = vec[: ross.ndof]
    lateral = np.isin(np.arange(ross.ndof) % ross.number_dof, [0, 1, 3, 4])
    share = np.sum(np.abs(disp[lateral]) ** 2, axis=0) / np.sum(np.abs(disp) ** 2, axis=0)
    up = ev.imag > 1e-6
    return np.sort(ev.imag[up & (share > 0.5)]), int(np.sum(up & (share <= 0.5)))


def main():
    speeds = np.linspace(0.0, 1000.0, SPEEDS)
    sub = speeds[::10]
    rows, campbell_ratio = [], {}
    print(f"{'elements':>8} {'DOF':>5} {'modal [s]':>10} {'ROSS modal':>11} {'ratio':>6} {'campbell [s]':>13} "
          f"{'ROSS campbell':>14} {'ratio':>6} {'max freq. diff':>15}")
    for n in SIZES:
        rotor = build(n)
        ross = build_ross(n)
        # ROSS asked for as many frequencies as hold the lowest MODES lateral ones (its axial and torsional
        # modes come among them); its first call carries a one-off set-up, not timed
        theirs, other = ross_lateral(ross, SPEED, 2 * MODES + 16)
        freqs = MODES + other
        t_mod = best_time(lambda: modal(rotor, SPEED, modes=MODES), 3 if n <= 200 else 2)[0]
        # ROSS caches run_modal per speed (methodtools.lru_cache): each timed call at a speed of its own
        fresh = iter(SPEED * (1.0 + 1e-9 * np.arange(1, 10)))
        t_rmod = best_time(lambda: ross.run_modal(next(fresh), num_modes=2 * freqs), 2 if n <= 200 else 1)[0]
        ours = np.sort(modal(rotor, SPEED, modes=MODES).fixed_frame_frequencies)
        diff = float(np.max(np.abs(ours / theirs[:MODES] - 1.0)))
        t_cb = best_time(lambda: campbell(rotor, speeds, modes=MODES), 1)[0]
        t_rcb = best_time(lambda: ross.run_campbell(sub, frequencies=freqs), 1)[0] * speeds.size / sub.size
        campbell_ratio[n] = t_rcb / t_cb
        rows.append((n, t_mod, t_rmod, t_cb, t_rcb))
        print(f"{n:8d} {4 * (n + 1):5d} {t_mod:10.3f} {t_rmod:11.3f} {t_rmod / t_mod:6.1f} {t_cb:13.2f} "
              f"{t_rcb:14.2f} {t_rcb / t_cb:6.1f} {100 * diff:14.4f}%", flush=True)
    ns = np.array([r[0] for r in rows], dtype=float)
    for label, col in (("anisorotor modal", 1), ("ROSS run_modal", 2), ("anisorotor campbell", 3),
                       ("ROSS run_campbell", 4)):
        t = np.array([r[col] for r in rows])
        slope = np.polyfit(np.log(ns[1:]), np.log(t[1:]), 1)[0] if ns.size > 2 else np.nan
        print(f"cost growth, {label}: time ~ N^{slope:.2f} (fit over {', '.join(str(int(x)) for x in ns[1:])} "
              "elements)")
    for n, r in campbell_ratio.items():
        print(f"ratio ROSS run_campbell / anisorotor campbell (50 speeds, {MODES} frequencies), {n} elements: "
              f"{r:.1f}x")
    key = 500 if 500 in campbell_ratio else max(campbell_ratio)
    print(f"speedup: {campbell_ratio[key]:.1f}")


if __name__ == "__main__":
    main()
