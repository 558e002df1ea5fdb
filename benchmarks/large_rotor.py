"""A large anisotropic rotor: Campbell diagram and Floquet spectral radius, timed.

60 distributed-mass Timoshenko elements (rectangular section, mu_W = 0.2, the
principal axes twisted 0..90 deg along the shaft), two disks, anisotropic
flexible bearings at the ends: 61 nodes x 4 = 244 DOF.

* Campbell over 200 speeds of the rotor on the mean (isotropic) bearings --
  time-invariant in the rotating frame -- on the full 244-DOF system (dense
  eigenvalues, timed on every twentieth speed) and on modal reductions (error of the
  lowest pairs printed), timed against ROSS's ``run_campbell`` (sparse, 12
  frequencies, timed on every twentieth speed after one untimed call) on the
  same rotor made round (equal mean second moment), where ROSS is installed.
* Floquet spectral radius at 50 speeds of the rotor on its anisotropic bearings
  (time-periodic), on a modal reduction to the lowest modes (truncation error
  printed), by :class:`anisorotor.analysis.floquet.Floquet` (batched Magnus monodromy,
  ``accuracy=1e-8`` on the multipliers), timed against per-point references on
  the same reduced equations, timed on every tenth speed and scaled to all
  speeds: ``solve_ivp`` on the whole matrix ODE ``Psi' = A(t) Psi`` with RK45
  and with DOP853.  (Column by column, as in ``benchmarks/floquet_chart.py``, is
  the weaker form and is left out here.)

Accuracy: the spectral radius at the timed speeds is compared with a tight
solution (DOP853, rtol 1e-12, atol 1e-14).  Each reference's rtol is the loosest
in half decades from 1e-2 (atol = 1e-2 x rtol) whose largest error is at most
(a) the package's accuracy setting 1e-8 and (b) the package's measured error
(floored at 1e-11); both ratios are printed with the reference named.  The last
line is ``speedup: X``, the smallest ratio at (a), the conservative one.  Times
are minima of repeated runs (one BLAS thread throughout); the machine's load
makes them noisy.

The Campbell ratios against ROSS (a round rotor, not the same equations, the
package's reduced route at its printed truncation error) are for information.

Run: ``python benchmarks/large_rotor.py [--quick]``.
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: E402,F401  (first: it sets one BLAS thread before numpy loads)

import sys  # noqa: E402

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from anisorotor import Disk, FlexibleBearing, Material, Rectangle, Rotor, ShaftElement  # noqa: E402
from anisorotor.analysis.floquet import Floquet  # noqa: E402
from anisorotor.analysis.modal import campbell  # noqa: E402
from anisorotor.equations import equations, modal_reduction, truncation_error  # noqa: E402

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


ACCURACY = 1e-8  # the package's accuracy setting on the multipliers (Floquet.monodromy)
FLOOR = 1e-11  # the finest error asked of a reference (the tight solution is good to ~1e-13)
LADDER = 10.0 ** (-np.arange(4, 23) / 2.0)  # rtol 1e-2 .. 1e-11, half decades
REPS = 2 if QUICK else 3



def ross_campbell(speeds):
    """Seconds of ROSS's ``run_campbell`` at ``speeds`` on the round rotor, or None without ROSS."""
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
    rotor.run_campbell(speeds[:1], frequencies=MODES)  # ROSS's first call carries a one-off set-up, not timed
    return best_time(lambda: rotor.run_campbell(speeds, frequencies=MODES), 1)[0]


def reference_radius(eq, speed, method, rtol, atol):
    """Per-point reference: the whole monodromy matrix ODE over T = pi / Omega by ``solve_ivp``."""
    n2 = 2 * eq.n

    def rhs(t, y):
        a = eq.state_matrix(speed, 0.0, phase=speed * t)
        return (a @ y.reshape(n2, n2)).ravel()

    sol = solve_ivp(rhs, (0.0, np.pi / speed), np.eye(n2).ravel(), method=method, rtol=rtol, atol=atol)
    return float(np.abs(np.linalg.eigvals(sol.y[:, -1].reshape(n2, n2))).max())


def campbell_part():
    speeds = np.linspace(0.0, 1500.0, 60 if QUICK else 200)
    iso = equations(build(0.5 * (KZ + KY), 0.5 * (KZ + KY)))
    sub = speeds[::20]  # the dense full-system route and ROSS are timed on every twentieth speed and scaled
    scale = speeds.size / sub.size
    t_cb = best_time(lambda: campbell(iso, sub), 1)[0] * scale
    print(f"campbell (package, full {iso.n} DOF, dense eigenvalues, {sub.size} speeds timed, scaled to "
          f"{speeds.size}): {t_cb:.2f} s")
    t_red = {}
    for modes in (MODES, MODES_CAMPBELL):
        red_iso = modal_reduction(iso, modes)
        t_red[modes] = best_time(lambda: campbell(red_iso, speeds), REPS)[0]
        err = truncation_error(iso, red_iso, speeds[::20], n_pairs=MODES // 2)
        print(f"campbell (package, modal reduction to {modes} modes, {speeds.size} speeds): {t_red[modes]:.3f} s, "
              f"error of the lowest {MODES // 2} pairs {err:.2e}")
    t_ross = ross_campbell(sub)
    if t_ross is None:
        print("campbell (ROSS run_campbell, round): ROSS not installed")
        return
    t_ross *= scale
    print(f"campbell (ROSS run_campbell, round, {MODES} frequencies, {sub.size} speeds timed, scaled to "
          f"{speeds.size}): {t_ross:.2f} s; ratio ROSS / package full {t_ross / t_cb:.1f}, "
          f"ROSS / package {MODES_CAMPBELL} modes {t_ross / t_red[MODES_CAMPBELL]:.0f} (for information)")


def floquet_part():
    full = equations(build())
    red = modal_reduction(full, MODES_FLOQUET)
    err = truncation_error(full, red, [0.0], n_pairs=MODES_FLOQUET // 2)
    fspeeds = np.linspace(300.0, 1500.0, 10 if QUICK else 50)
    fq = Floquet(red)
    fq.monodromy(fspeeds[:2], None, ACCURACY)  # compile / load the kernel
    t_fq, (psi, steps) = best_time(lambda: fq.monodromy(fspeeds, None, ACCURACY), REPS)
    rho = np.abs(np.linalg.eigvals(psi)).max(axis=-1)
    print(f"floquet (package, accuracy {ACCURACY:g}, {MODES_FLOQUET} modes, truncation error at rest {err:.2e}, "
          f"{fspeeds.size} speeds, {int(steps.min())}-{int(steps.max())} steps/period): {t_fq:.3f} s; "
          f"max rho {rho.max():.6f}, unstable at {int(np.sum(rho > 1 + 1e-6))} speeds")
    idx = np.arange(0, fspeeds.size, max(1, fspeeds.size // 5))
    sub = fspeeds[idx]
    scale = fspeeds.size / sub.size
    tight = np.array([reference_radius(red, w, "DOP853", 1e-12, 1e-14) for w in sub])
    err_pkg = float(np.abs(rho[idx] - tight).max())
    targets = {"setting": ACCURACY, "measured": max(err_pkg, FLOOR)}
    print(f"floquet package error at the {sub.size} timed speeds: {err_pkg:.1e} "
          f"(against DOP853 matrix ODE rtol 1e-12)")
    ratios = {}
    for method in ("RK45", "DOP853"):
        name = f"{method} matrix ODE"
        found = {}
        for rtol in LADDER:
            ref = np.array([reference_radius(red, w, method, rtol, 1e-2 * rtol) for w in sub])
            e = float(np.abs(ref - tight).max())
            found.update({k: rtol for k, t in targets.items() if k not in found and e <= t})
            if "measured" in found:
                break
        for label, target in targets.items():
            if label not in found:
                print(f"floquet (reference {name}): no rtol down to {LADDER[-1]:.0e} reaches error {target:.0e}")
                continue
            rtol = found[label]
            t_ref, ref = best_time(lambda: np.array([reference_radius(red, w, method, rtol, 1e-2 * rtol)
                                                     for w in sub]), REPS)
            t_ref *= scale
            what = ("the package's accuracy setting" if label == "setting" else "the package's measured error")
            print(f"floquet (reference {name} at {what} {target:.0e}: rtol {rtol:.2g}, atol {1e-2 * rtol:.2g}, "
                  f"{sub.size} speeds timed, scaled to {fspeeds.size}): {t_ref:.2f} s, error "
                  f"{float(np.abs(ref - tight).max()):.1e}; ratio {name} / package {t_ref / t_fq:.2f}")
            if label == "setting":
                ratios[name] = t_ref / t_fq
    strongest = min(ratios, key=ratios.get)
    print(f"speedup: {ratios[strongest]:.2f} (Floquet, against {strongest}, the strongest reference, "
          f"at the package's accuracy setting {ACCURACY:g})")


def main():
    print(f"rotor: {N_EL} elements, {equations(build()).n} DOF, periodic: {equations(build()).is_periodic}")
    campbell_part()
    floquet_part()


if __name__ == "__main__":
    main()
