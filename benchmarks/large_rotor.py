"""A large anisotropic rotor: Campbell diagram and Floquet spectral radius, timed.

60 distributed-mass Timoshenko elements (rectangular section, mu_W = 0.2, the
principal axes twisted 0..90 deg along the shaft), two disks, anisotropic
flexible bearings at the ends: 61 nodes x 4 = 244 DOF.

* Campbell over 200 speeds of the rotor on the mean (isotropic) bearings --
  time-invariant in the rotating frame -- on the full 244-DOF system (dense
  eigenvalues, timed on every tenth speed) and on modal reductions (error of the
  lowest pairs printed), timed against ROSS's ``run_campbell`` (sparse, 12
  frequencies) on the same rotor made round (equal mean second moment), where
  ROSS is installed.
* Floquet spectral radius at 50 speeds of the rotor on its anisotropic bearings
  (time-periodic), on a modal reduction to the lowest modes (truncation error
  printed), by :class:`anisorotor.floquet.Floquet` (batched Magnus monodromy),
  timed against two per-point references, speed by speed (timed on a subset,
  scaled to all speeds): (A) ``solve_ivp`` RK45 of the whole matrix ODE
  ``Psi' = A(t) Psi``; (B) the project's straightforward Floquet reference of
  ``benchmarks/floquet_chart.py``, DOP853 at rtol 1e-10, one column at a time.

The last line is ``speedup: X``: reference B's time over the package's for the
Floquet part (reference A's ratio is printed above it).  Run: ``python benchmarks/large_rotor.py [--quick]``.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

from anisorotor import Disk, FlexibleBearing, Material, Rectangle, Rotor, ShaftElement
from anisorotor.floquet import Floquet
from anisorotor.modal import campbell
from anisorotor.equations import equations, modal_reduction, truncation_error

QUICK = "--quick" in sys.argv
N_EL, LENGTH = 60, 1.2
MAT = Material(210e9, 7850.0, 80.8e9)
SEC = Rectangle.from_anisotropy(0.04, 0.2)
DISKS = [(20, 20.0, 0.40, 0.21), (40, 20.0, 0.40, 0.21)]  # node, m, Theta_p, Theta_a
KZ, KY = 2.0e7, 1.0e7
MODES = 12  # Campbell: modes compared with ROSS's 12 frequencies
MODES_FLOQUET = 16
MODES_CAMPBELL = 48  # enough for the lowest 6 pairs to about 1e-4


def build(kz=KZ, ky=KY) -> Rotor:
    els = [ShaftElement(LENGTH / N_EL, SEC, float(b), MAT) for b in np.linspace(0.0, np.pi / 2, N_EL)]
    return Rotor(els, [Disk(n, m, tp, ta) for n, m, tp, ta in DISKS],
                 [FlexibleBearing(0, kz, ky), FlexibleBearing(N_EL, kz, ky)],
                 model={"shaft": "distributed", "shear": True})


def ross_campbell(speeds):
    try:
        import ross as rs
    except Exception:  # noqa: BLE001 - ROSS is optional
        return None
    i_mean = 0.5 * sum(SEC.principal_moments)
    d = (64.0 * i_mean / np.pi) ** 0.25
    steel = rs.Material(name="steel_bench", rho=MAT.density, E=MAT.young_modulus, G_s=MAT.shear_modulus)
    shaft = [rs.ShaftElement(L=LENGTH / N_EL, idl=0.0, odl=d, material=steel, shear_effects=True,
                             rotary_inertia=True, gyroscopic=True) for _ in range(N_EL)]
    disks = [rs.DiskElement(n=n, m=m, Id=ta, Ip=tp) for n, m, tp, ta in DISKS]
    k = 0.5 * (KZ + KY)
    brg = [rs.BearingElement(n=0, kxx=k, cxx=0.0), rs.BearingElement(n=N_EL, kxx=k, cxx=0.0)]
    rotor = rs.Rotor(shaft, disks, brg)
    t = time.perf_counter()
    rotor.run_campbell(speeds, frequencies=MODES)
    return time.perf_counter() - t


def reference_radius(sys, speed, rtol=1e-9, atol=1e-11):
    """Per-point reference (a strong one): the whole monodromy matrix ODE over T = pi / Omega, RK45."""
    n2 = 2 * sys.n

    def rhs(t, y):
        a = sys.state_matrix(speed, 0.0, phase=speed * t)
        return (a @ y.reshape(n2, n2)).ravel()

    sol = solve_ivp(rhs, (0.0, np.pi / speed), np.eye(n2).ravel(), rtol=rtol, atol=atol)
    return float(np.abs(np.linalg.eigvals(sol.y[:, -1].reshape(n2, n2))).max())


def reference_radius_columns(sys, speed):
    """The project's straightforward Floquet reference (as in benchmarks/floquet_chart.py):
    DOP853, rtol 1e-10, atol 1e-12, one column of Psi(T) at a time."""
    n2 = 2 * sys.n
    psi = np.empty((n2, n2))
    for j in range(n2):
        x0 = np.zeros(n2)
        x0[j] = 1.0
        sol = solve_ivp(lambda t, x: sys.state_matrix(speed, 0.0, phase=speed * t) @ x, (0.0, np.pi / speed), x0,
                        method="DOP853", rtol=1e-10, atol=1e-12)
        psi[:, j] = sol.y[:, -1]
    return float(np.abs(np.linalg.eigvals(psi)).max())


def main():
    rotor = build()
    full = equations(rotor)
    print(f"rotor: {N_EL} elements, {full.n} DOF, periodic: {full.is_periodic}")

    # ---------------------------------------------------------- Campbell
    speeds = np.linspace(0.0, 1500.0, 60 if QUICK else 200)
    iso = equations(build(0.5 * (KZ + KY), 0.5 * (KZ + KY)))
    sub = speeds[:: 10]  # the dense full-system route is timed on every tenth speed and scaled
    t = time.perf_counter()
    campbell(iso, sub)
    t_cb = (time.perf_counter() - t) * speeds.size / sub.size
    print(f"campbell (package, full {iso.n} DOF, dense eigenvalues, {sub.size} speeds timed, scaled to "
          f"{speeds.size}): {t_cb:.2f} s")
    for modes in (MODES, MODES_CAMPBELL):
        red_iso = modal_reduction(iso, modes)
        t = time.perf_counter()
        campbell(red_iso, speeds)
        t_cbr = time.perf_counter() - t
        err = truncation_error(iso, red_iso, speeds[::20], n_pairs=MODES // 2)
        print(f"campbell (package, modal reduction to {modes} modes, {speeds.size} speeds): {t_cbr:.3f} s, "
              f"error of the lowest {MODES // 2} pairs {err:.2e}")
    t_ross = ross_campbell(speeds)
    if t_ross is None:
        print("campbell (ROSS run_campbell, round): ROSS not installed")
    else:
        print(f"campbell (ROSS run_campbell, round, {MODES} frequencies, {speeds.size} speeds): {t_ross:.2f} s "
              f"(ROSS / package: {t_ross / t_cb:.1f} full, {t_ross / t_cbr:.0f} with {MODES_CAMPBELL} modes)")

    # ----------------------------------------------------------- Floquet
    red = modal_reduction(full, MODES_FLOQUET)
    err = truncation_error(full, red, [0.0], n_pairs=MODES_FLOQUET // 2)
    fspeeds = np.linspace(300.0, 1500.0, 10 if QUICK else 50)
    fq = Floquet(red)
    t = time.perf_counter()
    psi, steps = fq.monodromy(fspeeds, None, 1e-8)
    t_fq = time.perf_counter() - t
    rho = np.abs(np.linalg.eigvals(psi)).max(axis=-1)
    print(f"floquet (package, {MODES_FLOQUET} modes, truncation error at rest {err:.2e}, {fspeeds.size} speeds, "
          f"{int(steps.min())}-{int(steps.max())} steps/period): {t_fq:.3f} s; "
          f"max rho {rho.max():.6f}, unstable at {int(np.sum(rho > 1 + 1e-6))} speeds")
    sub = fspeeds[:: max(1, fspeeds.size // 5)]
    t = time.perf_counter()
    ref = np.array([reference_radius(red, w) for w in sub])
    t_ref = (time.perf_counter() - t) * fspeeds.size / sub.size
    idx = [list(fspeeds).index(w) for w in sub]
    dev = float(np.max(np.abs(ref - rho[idx])))
    print(f"floquet (reference A: matrix ODE by RK45 rtol 1e-9 per speed, {sub.size} speeds timed, scaled to "
          f"{fspeeds.size}): {t_ref:.2f} s; max |rho - rho_ref| = {dev:.1e}; ratio {t_ref / t_fq:.1f}")
    sub2 = sub[:2] if QUICK else sub
    t = time.perf_counter()
    ref2 = np.array([reference_radius_columns(red, w) for w in sub2])
    t_ref2 = (time.perf_counter() - t) * fspeeds.size / sub2.size
    dev2 = float(np.max(np.abs(ref2 - rho[idx[: sub2.size]])))
    print(f"floquet (reference B, the project's Floquet reference: DOP853 rtol 1e-10 column by column, "
          f"{sub2.size} speeds timed, scaled to {fspeeds.size}): {t_ref2:.2f} s; max |rho - rho_ref| = {dev2:.1e}; "
          f"ratio {t_ref2 / t_fq:.1f}")
    print(f"speedup: {t_ref2 / t_fq:.1f}")


if __name__ == "__main__":
    main()
