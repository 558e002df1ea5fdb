"""Benchmark: 1 s of model 5 (two disks) at constant speed, package RK4 against scipy solve_ivp.

Both integrate the same rotating-frame equations (Eq. 2.77) with unbalance on both
disks and gravity, from rest: the package with its compiled fixed-step RK4 at the
default step (1/40 of the shortest natural period), scipy with ``solve_ivp``
(RK45, rtol 1e-8, atol 1e-12) on ``x' = A x + b(t)``.  The package is called once
before timing so numba's compilation (cached on disk) is not counted.  Prints the
two times, the largest difference of the disk displacements relative to the
peak, and last ``speedup: X`` (solve_ivp time / package time).

Run: ``.venv/bin/python benchmarks/time_response.py``
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from anisorotor import load_case
from anisorotor.equations import equations
from anisorotor.simulate import simulate


def main(speed: float = 150.0, duration: float = 1.0) -> float:
    rotor = load_case("model5")
    sys = equations(rotor)
    n = sys.n
    simulate(rotor, speed=speed, duration=0.01, initial="rest")  # compile / load the numba cache
    reps = 5
    t0 = time.perf_counter()
    for _ in range(reps):
        res = simulate(rotor, speed=speed, duration=duration, initial="rest", record="state")
    t_pkg = (time.perf_counter() - t0) / reps

    a = sys.state_matrix(speed)
    minv = np.linalg.inv(sys.mats["M"])

    def rhs(t, x):
        p = sys.force(speed, 0.0, speed * t)  # phi = Omega t
        dx = a @ x
        dx[n:] += minv @ p
        return dx

    t_eval = res.time[0][np.isfinite(res.time[0])]
    t_eval = t_eval[t_eval <= duration]
    t0 = time.perf_counter()
    ref = solve_ivp(rhs, (0.0, t_eval[-1]), np.zeros(2 * n), method="RK45", rtol=1e-8, atol=1e-12, t_eval=t_eval)
    t_ref = time.perf_counter() - t0
    q_pkg = res.state[0][: t_eval.size, :n]
    disks = [sys.dofs.index((d.node, c)) for d in rotor.disks for c in ("zeta", "eta")]
    diff = np.abs(q_pkg[:, disks] - ref.y[:n].T[:, disks]).max()
    peak = np.abs(ref.y[:n].T[:, disks]).max()
    print(f"model 5, {duration:g} s at {speed:g} rad/s from rest (unbalance + gravity)")
    print(f"package RK4: {t_pkg * 1e3:.2f} ms ({res.params['step']:.3g} s step, {t_eval.size} samples)")
    print(f"scipy solve_ivp RK45 rtol 1e-8: {t_ref * 1e3:.1f} ms ({ref.nfev} evaluations)")
    print(f"largest difference of the disk displacements: {diff:.3g} m = {diff / peak:.3g} of the peak {peak:.3g} m")
    speedup = t_ref / t_pkg
    print(f"speedup: {speedup:.1f}")
    return speedup


if __name__ == "__main__":
    main()
