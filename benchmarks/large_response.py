"""Steady state and time response of large rotors: where a reduction pays (issue 13).

The rotor of benchmarks/large_periodic.py (a 1.5 m flatted distributed shaft on anisotropic damped bearings,
three 15 kg disks), at ``SIZES`` elements.  One BLAS thread.

* Harmonic balance (``steady_state``'s solve, one speed, H = 8): the full equations on sparse blocks
  (:class:`~anisorotor.hill.SparseHarmonics`, one sparse LU) against the dense Hill blocks the package used
  before (reference, timed at ``DENSE_AT`` elements only: minutes beyond).  A modal reduction cannot beat the
  sparse solve: its modal space alone (one dense ``eigh``) is timed beside it.
* ``simulate`` at 300 rad/s for ``REVS`` revolutions, RK4: reduced by default (basis grown to 1e-3 on the disk
  histories) against the unreduced RK4 on the step of its fastest mode (reference: 200 steps timed, scaled
  by its step count; the full run takes hours).  Both at 40 points per period of their fastest mode; the
  reduced run's error against the full one is estimated by its change from the next smaller basis, which is
  not a strict bound (``tests/test_simulate.py`` checks the error itself against full runs at 6 and 12
  elements).  This reference is what ``--no-reduce`` does; it is not the strongest straightforward one:
  an implicit integrator on the full sparse equations is not held to the fastest mode's step, and it is
  not measured here, so the ratios overstate the gain over the best unreduced route.

Run: ``python benchmarks/large_response.py [--sizes 200 500]``.  Last line ``speedup:``, the smaller
simulate ratio.
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: F401  (first: one BLAS thread before numpy loads)

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from large_periodic import build  # noqa: E402

from anisorotor.equations import as_equations  # noqa: E402
from anisorotor.equations.reduction import ModalSpace  # noqa: E402
from anisorotor.hill import HillSystem  # noqa: E402
from anisorotor.response import harmonic_balance  # noqa: E402
from anisorotor.simulate import compile_model, simulate  # noqa: E402

SPEED, REVS, H, DENSE_AT = 300.0, 5, 8, 50


def _timed(f):
    t0 = time.perf_counter()
    out = f()
    return time.perf_counter() - t0, out


def balance(n):
    eq = as_equations(build(n), "rotating")
    t_sparse, q = _timed(lambda: harmonic_balance(HillSystem(eq), eq.forces, SPEED, H))
    t_space, _ = _timed(lambda: ModalSpace(eq))
    line = f"{n:5d} el, {eq.n:5d} dof: sparse balance {t_sparse:7.3f} s; modal space alone {t_space:7.2f} s"
    if n <= DENSE_AT:
        t_dense, qd = _timed(lambda: harmonic_balance(HillSystem(eq, exact=False), eq.forces, SPEED, H))
        line += (f"; dense Hill blocks {t_dense:7.2f} s ({t_dense / t_sparse:.0f}x), agree to "
                 f"{np.abs(q - qd).max() / np.abs(qd).max():.1e}")
    print(line, flush=True)


def time_response(n):
    rotor = build(n)
    duration = REVS * 2 * np.pi / SPEED
    t_red, red = _timed(lambda: simulate(rotor, speed=SPEED, duration=duration))
    comp = compile_model(rotor)
    w_max = float(ModalSpace(as_equations(rotor, "rotating")).frequencies.max())
    h = 2 * np.pi / (40.0 * max(w_max, 2 * SPEED))
    simulate(rotor, speed=SPEED, duration=20 * h, dt=h, compiled=comp, reduce=False)  # warm
    t0 = time.perf_counter()
    simulate(rotor, speed=SPEED, duration=200 * h, dt=h, compiled=comp, reduce=False)
    per_step = (time.perf_counter() - t0) / 200
    t_full = per_step * duration / h
    print(f"{n:5d} el: reduced simulate {t_red:7.2f} s (basis {red.basis}, estimate {red.reduction_estimate[0]:.1e}, "
          f"step {red.params['step']:.2e} s); unreduced RK4 step {h:.2e} s x {duration / h:.3g} steps x "
          f"{per_step * 1e3:.2f} ms = {t_full:.3g} s (scaled); ratio {t_full / t_red:.0f}x", flush=True)
    return t_full / t_red


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="*", default=[200, 500])
    args = ap.parse_args()
    simulate(build(4), speed=SPEED, duration=1e-3, reduce=False)  # compile the kernels, untimed
    print(f"harmonic balance at {SPEED:g} rad/s, H = {H} (reference: the dense Hill blocks, at {DENSE_AT} elements)")
    for n in [DENSE_AT] + list(args.sizes):
        balance(n)
    print(f"simulate at {SPEED:g} rad/s, {REVS} revolutions, RK4 (reference: unreduced RK4, scaled from 200 steps)")
    ratios = [time_response(n) for n in args.sizes]
    print(f"speedup: {min(ratios):.0f}")


if __name__ == "__main__":
    main()
