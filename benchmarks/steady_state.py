"""The periodic steady state over a speed sweep: harmonic balance against the long time integration it replaces.

Rotor: Fig. 2.17 (flexible3-mu03: massless anisotropic bearings, mu_W 0.3) with external damping
D_a = 0.05, unbalance and gravity, at ``--speeds`` speeds from 30 to 200 rad/s (the unstable ones are
skipped by both routes: no steady state there).

* package: :func:`anisorotor.analysis.response.steady_state` (stability check, harmonic balance with its truncation
  doubled to 1e-10, fixed-frame harmonics and peaks), the whole sweep in one call;
* reference: :func:`anisorotor.timedomain.simulate` at constant speed from rest, all stable speeds in one compiled,
  parallel batch (the package's own integrator: the strongest straightforward reference), RK4 at its
  default step and adaptive Dormand-Prince (rtol 1e-8), for the shortest duration in a ladder (0.5 s
  doubling) whose motion over the last two revolutions lies within ``--target`` (1e-3, the issue's
  tolerance) of the peak at every speed.  The error is measured against the harmonic balance (the two
  agree to 1e-5 and better after the transient, tests/test_response.py).

Prints each time, the ratio reference / package with the reference named, and last ``speedup: X``,
the smaller ratio (the conservative one).  The harmonic balance is far more accurate than the target
(its truncation change is printed), so the ratio understates its advantage.

Run: ``python benchmarks/steady_state.py [--quick] [--speeds 40] [--target 1e-3]``.
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: E402,F401  (first: it sets one BLAS thread before numpy loads)

import argparse  # noqa: E402

import numpy as np  # noqa: E402

from anisorotor import load_case, simulate  # noqa: E402
from anisorotor.analysis.response import steady_state  # noqa: E402


def sim_error(ss, stable_idx, run):
    """Largest deviation (relative to each peak) of the last two simulated revolutions from the steady state."""
    worst = 0.0
    for r, s in enumerate(stable_idx):
        t = run.time[r]
        end = t[np.isfinite(t)].max()
        sel = t > end - 2 * 2 * np.pi / ss.speeds[s]
        x = ss.rotating[s, 0]
        h = (x.shape[-1] - 1) // 2
        e = np.exp(1j * np.outer(np.arange(-h, h + 1), run.angle[r][sel]))
        d = max(np.abs((x[0] @ e).real - run.zeta[r][sel, 0]).max(), np.abs((x[1] @ e).real - run.eta[r][sel, 0]).max())
        worst = max(worst, d / ss.peak[s, 0])
    return worst


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--speeds", type=int, default=None)
    ap.add_argument("--target", type=float, default=1e-3)
    args = ap.parse_args()
    n = args.speeds or (10 if args.quick else 40)
    rotor = load_case("flexible3-mu03", ["damping.external_ratio=0.05"])
    speeds = np.linspace(30.0, 200.0, n)
    steady_state(rotor, speeds[:2])  # warm caches
    t_pkg, ss = best_time(lambda: steady_state(rotor, speeds), 2)
    idx = np.flatnonzero(ss.stable)
    print(f"package steady_state: {n} speeds ({idx.size} stable), {t_pkg:.3f} s; truncation H up to "
          f"{int(ss.harmonics.max())}, largest change from H/2 {np.nanmax(ss.convergence):.1e}")
    w = speeds[idx]
    simulate(rotor, speed=w[:2], duration=0.05, initial="rest")  # compile the kernels
    simulate(rotor, speed=w[:2], duration=0.05, initial="rest", method="dopri5", rtol=1e-8)
    ratios = {}
    for name, kw in (("RK4 simulate", {}), ("dopri5 simulate", {"method": "dopri5", "rtol": 1e-8})):
        dur = 0.5
        while dur <= 64:
            t_ref, run = best_time(lambda: simulate(rotor, speed=w, duration=dur, initial="rest", **kw), 1)
            err = sim_error(ss, idx, run)
            if err <= args.target:
                break
            dur *= 2
        if err > args.target:
            print(f"reference {name}: no duration up to 64 s reaches {args.target:g}")
            continue
        ratios[name] = t_ref / t_pkg
        print(f"reference {name}: {dur:g} s of motion per speed from rest (the shortest in the ladder within "
              f"{args.target:g} of the peak: error {err:.1e}), {t_ref:.2f} s; ratio {name} / package "
              f"{ratios[name]:.1f}")
    worst = min(ratios, key=ratios.get)
    print(f"speedup: {ratios[worst]:.1f} (steady-state sweep by harmonic balance against {worst}, the stronger "
          f"reference, at {args.target:g} of the peak)")


if __name__ == "__main__":
    main()
