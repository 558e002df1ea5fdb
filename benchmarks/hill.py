"""Hill's method (sparse shift-invert) against the monodromy matrix on a large periodic rotor.

The rotor of ``benchmarks/large_rotor.py``: 60 distributed Timoshenko elements (mu_W = 0.2, principal
axes twisted 0..90 deg), two disks, anisotropic flexible bearings: 244 DOF, periodic in the rotating
frame (affine in cos 2phi, sin 2phi: a block-tridiagonal Hill matrix).  At ``--speeds`` speeds:

* package, monodromy: :class:`anisorotor.analysis.floquet.Floquet` (batched Magnus-4, ``accuracy`` 1e-6, 1e-7 and
  1e-8 on the multipliers, compiled kernel; the kernel is compiled before timing, the phase grid is built
  inside the timed call), all exponents;
* package, Hill sparse: :func:`anisorotor.analysis.hill.hill` with ``solver="sparse"``: one sparse LU per shift and
  ARPACK on the shift-inverted pencil (8 eigenvalues per shift), shifts at 0 and at ``i |omega_k - Omega|``
  for the lowest three natural frequencies at rest (the rotating-frame whirl: the exponents of interest are
  the slow modes and any real, divergent pair), truncation
  ``-8..8`` (the change to ``-16..16`` printed), the Hill matrices built inside the timed call.

Both run on modal reductions of the rotor (16 and 32 modes: the monodromy needs the model small; its
steps grow with the fastest mode) and Hill also on the full 244-DOF equations, where the monodromy's
phase grid would need GiBs.  Accuracy: Hill's exponents and the monodromy's (matched modulo 2 Omega i)
against a tight monodromy (accuracy 1e-11) of the same equations; each ratio is printed with the errors
of both; the matched ratio is the one of the loosest monodromy setting whose error is at most Hill's (so
the reference is never held to more than Hill delivers), and last ``speedup: X`` is the smallest matched
ratio over the model sizes (the conservative one).  The
monodromy gives every exponent, Hill only those near its shifts: that is the trade measured.

Run: ``python benchmarks/hill.py [--quick]``.
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: E402,F401  (first: it sets one BLAS thread before numpy loads)

import sys  # noqa: E402

import numpy as np  # noqa: E402

from anisorotor.equations import equations, modal_reduction  # noqa: E402
from anisorotor.analysis.floquet import Floquet  # noqa: E402
from anisorotor.analysis.hill import HillSystem, hill  # noqa: E402
from anisorotor.analysis.modal import natural_frequencies  # noqa: E402
from large_rotor import build  # noqa: E402

QUICK = "--quick" in sys.argv
SPEEDS = np.array([600.0, 1200.0]) if QUICK else np.array([600.0, 900.0, 1200.0])
MODES = (16,) if QUICK else (16, 32)
ACCURACY = 1e-8
ACCURACIES = (1e-6, 1e-7, 1e-8)  # monodromy settings tried, loosest first
TRUNCATION = 8
REPS = 1 if QUICK else 2


def _errors(exps, speed, tight):
    """Largest distance (1/s) of each exponent in ``exps`` to the tight set, modulo 2 Omega i."""
    period = np.pi / speed
    lt = np.log(tight.astype(complex)) / period
    return float(max(np.min(np.abs(np.expm1((x - lt) * period))) / period for x in exps))


def shifts_at(speed, wn):
    """0 and the rotating-frame whirl of the lowest modes at rest, ``i |omega_k - Omega|``: near the exponents
    of interest (the slow modes, a real divergent pair)."""
    return np.r_[0.0, 1j * np.abs(wn - speed)]


def hill_run(eq, wn):
    hs = HillSystem(eq)
    return [hill(hs, float(w), truncation=TRUNCATION, solver="sparse", shifts=shifts_at(w, wn), k=8, check=False)
            for w in SPEEDS]


def mono_run(eq, accuracy=1e-8):
    psi, _ = Floquet(eq).monodromy(SPEEDS, None, accuracy)
    return np.linalg.eigvals(psi)


def main():
    full = equations(build())
    wn = natural_frequencies(full)[:3]
    print(f"rotor: {full.n} DOF, periodic {full.is_periodic}; speeds {SPEEDS.tolist()} rad/s; Hill shifts 0 and "
          f"i |omega_k - Omega|, omega_k = {np.round(wn, 1).tolist()} (at rest), truncation "
          f"-{TRUNCATION}..{TRUNCATION}")
    mono_run(modal_reduction(full, 4))  # compile the monodromy kernel before any timing
    ratios = {}
    for modes in MODES:
        red = modal_reduction(full, modes)
        t_h, hres = best_time(lambda: hill_run(red, wn), REPS)
        psi_t, _ = Floquet(red).monodromy(SPEEDS, None, 1e-11)
        tight = np.linalg.eigvals(psi_t)
        e_h = max(_errors(h.exponents, w, tight[s]) for s, (w, h) in enumerate(zip(SPEEDS, hres)))
        w0 = float(SPEEDS[0])
        finer = hill(HillSystem(red), w0, truncation=2 * TRUNCATION, solver="sparse", shifts=shifts_at(w0, wn), k=8,
                     check=False)
        found = sum(h.exponents.size for h in hres)
        chg = _errors(finer.exponents, w0, np.exp(hres[0].exponents * np.pi / w0))
        print(f"{modes} modes ({2 * modes} states): Hill sparse {t_h:.3f} s ({found} exponents over {SPEEDS.size} "
              f"speeds, error {e_h:.1e} 1/s, change to truncation {2 * TRUNCATION}: {chg:.1e})")
        for acc in ACCURACIES:  # the loosest monodromy whose error on Hill's exponents is at most Hill's
            t_m, mu = best_time(lambda: mono_run(red, acc), REPS)
            e_m = 0.0
            for s, (w, h) in enumerate(zip(SPEEDS, hres)):  # the monodromy's exponents matched to Hill's
                period = np.pi / w
                lm = np.log(mu[s].astype(complex)) / period
                near = [lm[np.argmin(np.abs(np.expm1((x - lm) * period)))] for x in h.exponents]
                e_m = max(e_m, _errors(near, w, tight[s]))
            print(f"  monodromy at accuracy {acc:g}: {t_m:.3f} s (all {2 * modes} exponents), error {e_m:.1e} 1/s on "
                  f"those Hill finds; ratio monodromy / Hill sparse {t_m / t_h:.1f}")
            ratios[modes], matched = t_m / t_h, acc  # the tightest tried, if none is as good as Hill
            if e_m <= max(e_h, 1e-12):
                break
        print(f"  matched (the loosest monodromy at most Hill's error, else the tightest tried): accuracy "
              f"{matched:g}, ratio {ratios[modes]:.1f}")
    t_f, hres = best_time(lambda: hill_run(full, wn), 1)
    lead = max(float(h.exponents.real.max()) for h in hres)
    try:
        Floquet(full).monodromy(SPEEDS[:1], None, ACCURACY)
        why = "ran"
    except ValueError as exc:
        why = f"refused: {str(exc)[:110]}"
    print(f"full {full.n} DOF: Hill sparse {t_f:.2f} s, largest growth rate found {lead:.4g} 1/s; monodromy {why}")
    worst = min(ratios, key=ratios.get)
    print(f"speedup: {ratios[worst]:.1f} (Hill sparse shift-invert against the monodromy matrix, at {worst} modes, "
          f"the smallest matched ratio: the monodromy at the loosest setting as accurate as Hill, same equations)")


if __name__ == "__main__":
    main()
