"""Benchmark: the Floquet chart of Fig. 2.18a (81 mu_W x 271 speeds, Omega/omega_1 0.3..3).

Package: :func:`anisorotor.floquet.floquet_chart` (Magnus 4 on a shared phase grid,
compiled kernel, all speeds of a row in one batch).  Reference: a straightforward
monodromy for a subset of points, scipy ``solve_ivp`` (DOP853, rtol 1e-10,
atol 1e-12), one column of Psi(T) at a time, the state matrix assembled and the
massless bearings condensed in the right-hand side at every call (plain numpy).
Both run here, in this process, on the same machine.  Prints both times per
point, the largest difference of the spectral radius over the subset, and last
``speedup: X`` (reference time per point / package time per point).

    python benchmarks/floquet_chart.py [--ref-points 8] [--values 81] [--speeds 271]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.integrate import solve_ivp

from anisorotor.floquet import floquet_chart
from anisorotor.io import case_builder
from anisorotor.equations import assemble


def reference_rho(rotor, speed):
    """Spectral radius of Psi(T) by DOP853, column by column (rotating frame, Eqs. 2.134-2.141)."""
    full = assemble(rotor, "rotating")
    m = full.mats
    massless = np.flatnonzero(~np.any(m["M"] != 0.0, axis=1))
    keep = np.setdiff1d(np.arange(full.n), massless)
    ix = lambda a, b: np.ix_(a, b)  # noqa: E731
    minv = np.linalg.inv(m["M"][ix(keep, keep)])
    n = keep.size
    fixed = {k: m[k] for k in ("D1", "K1", "K2")}

    def rhs(t, x):
        phi = speed * t
        c2, s2 = np.cos(2 * phi), np.sin(2 * phi)
        k = m["K0"] + c2 * m["K0c"] + s2 * m["K0s"] + speed * fixed["K1"] + speed**2 * fixed["K2"]
        d = m["D0"] + speed * fixed["D1"]
        kc = k[ix(keep, keep)] - k[ix(keep, massless)] @ np.linalg.solve(k[ix(massless, massless)],
                                                                            k[ix(massless, keep)])
        q, v = x[:n], x[n:]
        return np.concatenate([v, -minv @ (kc @ q + d[ix(keep, keep)] @ v)])

    period = np.pi / speed
    psi = np.empty((2 * n, 2 * n))
    for j in range(2 * n):
        x0 = np.zeros(2 * n)
        x0[j] = 1.0
        sol = solve_ivp(rhs, (0.0, period), x0, method="DOP853", rtol=1e-10, atol=1e-12)
        psi[:, j] = sol.y[:, -1]
    return float(np.abs(np.linalg.eigvals(psi)).max())


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--values", type=int, default=81)
    ap.add_argument("--speeds", type=int, default=271)
    ap.add_argument("--ref-points", type=int, default=8)
    args = ap.parse_args()
    build = case_builder("flexible3-mu03", "sections.flat.anisotropy")
    values = np.linspace(0.0, 0.8, args.values)
    speeds = np.linspace(0.3, 3.0, args.speeds)

    floquet_chart(build, "mu_W", values[:1], speeds[:4], normalized=True)  # compile / load the kernel
    t0 = time.perf_counter()
    ch = floquet_chart(build, "mu_W", values, speeds, normalized=True)
    t_pkg = time.perf_counter() - t0
    n_pts = values.size * speeds.size
    print(f"package: {n_pts} points in {t_pkg:.2f} s = {1e3 * t_pkg / n_pts:.3f} ms per point "
          f"({int(ch.unstable.sum())} unstable; steps per period {ch.steps.min()}..{ch.steps.max()})")

    rng = np.random.default_rng(1)
    # a subset across the chart, low speeds (many oscillations per period) and unstable points included
    picks = [(int(rng.integers(values.size)), int(rng.integers(speeds.size))) for _ in range(args.ref_points - 2)]
    bad = np.argwhere(ch.unstable)
    if bad.size:
        picks.append(tuple(int(v) for v in bad[len(bad) // 2]))
    picks.append((values.size // 2, 0))
    t_ref, diffs = 0.0, []
    for i, j in picks:
        rotor = build(values[i])
        speed = speeds[j] * ch.omega1[i]
        t0 = time.perf_counter()
        rho = reference_rho(rotor, speed)
        t_ref += time.perf_counter() - t0
        diffs.append(abs(rho - ch.spectral_radius[i, j]))
        print(f"  mu_W {values[i]:.2f}  Omega/omega_1 {speeds[j]:.3f}: reference rho {rho:.10f}, "
              f"package {ch.spectral_radius[i, j]:.10f}, difference {diffs[-1]:.2e}")
    ref_pp = t_ref / len(picks)
    pkg_pp = t_pkg / n_pts
    print(f"reference: {len(picks)} points in {t_ref:.2f} s = {1e3 * ref_pp:.1f} ms per point")
    print(f"largest spectral-radius difference: {max(diffs):.2e}")
    print(f"speedup: {ref_pp / pkg_pp:.0f}")


if __name__ == "__main__":
    main()
