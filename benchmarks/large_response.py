"""Steady state and time response of large rotors: where a reduction pays (issue 13).

The rotor of benchmarks/large_periodic.py (a 1.5 m flatted distributed shaft on anisotropic damped bearings,
three 15 kg disks), at ``SIZES`` elements.  One BLAS thread.

* Harmonic balance (``steady_state``'s solve, one speed, H = 8): the full equations on sparse blocks
  (:class:`~anisorotor.analysis.hill.SparseHarmonics`, one sparse LU) against the dense Hill blocks the package used
  before (reference, timed at ``DENSE_AT`` elements only: minutes beyond).  A modal reduction cannot beat the
  sparse solve: its modal space alone (one dense ``eigh``) is timed beside it.
* ``simulate`` at 300 rad/s for ``REVS`` revolutions, RK4, reduced by default (basis grown until the disk
  histories change by at most 1e-3 of their largest amplitude from the next smaller basis's), against:

  - the reference, the full sparse equations by an implicit integrator (:class:`FullModel`, :func:`newmark`):
    the same problem as ``simulate`` integrates (rotating frame, gravity, the static start; the package's
    unreduced RK4 agrees with it to 1e-6 at ``CHECK_AT`` elements, printed), by Newmark's average
    acceleration (trapezoidal: A-stable, so not held to the mesh's fastest mode) with the effective matrix
    at each step's phase factored once a step by a banded LU (LAPACK via ``solve_banded``; 0.33 ms a step at
    200 elements, against 1.4 ms for ``splu``).  Its step is the coarsest of a ladder (``LADDER_START``
    steps a revolution, doubled) whose disk histories are within 1e-3 of the tight solution, the
    reduction's own measure and target; a second rung, for information, meets the reduced run's true error.
    ``solve_ivp`` was tried and rejected: its explicit first-order form needs ``M^-1``, so the Jacobian of
    the 1608 states at 200 elements is dense (0.12 s an LU); at rtol 1e-3 over the first revolution alone
    BDF took 2.7 s and Radau 15 s, and BDF did not finish the 5 revolutions in 300 s (measured while
    writing this, not in the run);
  - the tight solution: Newmark at ``TIGHT`` and ``TIGHT / 2`` steps a revolution, Richardson-extrapolated
    (the finer run's own change from it and the Hermite interpolant's error are printed); against it the
    reduced run's true error, beside its estimate (which is no strict bound);
  - for information, the unreduced RK4 (``--no-reduce``) on the step of its fastest mode (200 steps timed,
    scaled by its step count; the full run takes hours).

  - the package's own implicit route, ``simulate(method="newmark")`` (:mod:`anisorotor.timedomain.implicit`, the default
    above 100 states where it applies), with its own a-posteriori error control at 1e-3 (steps doubled until
    the disk histories change by at most 1e-3 from half as many steps), timed against the reduced run (the
    former default) and against the reference on the package run's own steps (the same method and steps, so
    the same error: matched accuracy).

  On a run (2 shared cores, one BLAS thread): the package's newmark took 0.64 s at 200 and 1.49 s at 500
  elements (512 steps a revolution, estimate 5.9e-4, true error 2.0e-4 at both); the reduced run 1.18 and
  5.32 s (basis 28, true error 4.1e-4); the reference on the same steps 0.81 and 1.60 s, and at 1e-3 of the
  tight solution (256 steps a revolution, error 7.9e-4, its step chosen knowing the tight solution) 0.39 and
  1.02 s.  Ratios: reduced / package 1.85 and 3.56; reference at matched accuracy / package 1.31 and 1.10;
  reference at 1e-3 / package 0.62 and 0.68 (the a-posteriori control runs the half-steps run too, and its
  change, about 3 times the error, stops it one doubling later than an oracle would).

Run: ``python benchmarks/large_response.py [--sizes 200 500] [--no-balance]`` (``--no-balance``: the
simulate part only).  Last line ``speedup:``, the package newmark's smallest ratio against the three: the
former default, the reference at the accuracy asked for (1e-3: the coarsest step that meets it, as
benchmarks/floquet_chart.py matches its references; here below 1, since that step is found knowing the
tight solution) and the reference on the package's own steps.
"""

from __future__ import annotations

from _support.timing import best_time  # (first: one BLAS thread before numpy loads)

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from large_periodic import build  # noqa: E402
from scipy.interpolate import CubicHermiteSpline  # noqa: E402
from scipy.linalg import solve_banded  # noqa: E402
from scipy.sparse.linalg import splu  # noqa: E402

from anisorotor.equations import as_equations, phase  # noqa: E402
from anisorotor.equations.assembly import assemble  # noqa: E402
from anisorotor.reduction.modal_space import ModalSpace  # noqa: E402
from anisorotor.analysis.hill import HillSystem  # noqa: E402
from anisorotor.analysis.response import harmonic_balance  # noqa: E402
from anisorotor.timedomain.simulate import compile_model, simulate  # noqa: E402

SPEED, REVS, H, DENSE_AT = 300.0, 5, 8, 50
#: the implicit reference's step ladder: steps per revolution from LADDER_START, halving the step until the
#: disk histories are within ACCURACY of the tight solution (the reduction's own target)
LADDER_START, LADDER_TOP, ACCURACY = 8, 2048, 1e-3
#: the tight solution: Newmark at TIGHT and TIGHT / 2 steps per revolution, Richardson-extrapolated
TIGHT = 4096
CHECK_AT = 12  # elements: the implicit route against the package's unreduced RK4 itself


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


class FullModel:
    """The full sparse rotating-frame equations at ``SPEED`` (:func:`~anisorotor.equations.assembly.assemble`,
    nothing condensed: the flatted distributed shaft has mass at every coordinate), what ``simulate`` integrates
    (Eq. 2.77 at constant speed, ``phi = SPEED t``): ``M q'' + D q' + (C + sum_p w_p(phi) C_p) q = f +
    g_c cos phi + g_s sin phi``, ``D = D0 + W D1``, ``C = K0 + W K1 + W^2 K2``, ``f = W^2 f2 + W f1``, the phase
    parts ``C_p`` those of ``K0`` and ``K1`` (the anisotropic bearings: ``cos 2 phi``, ``sin 2 phi``).  Start:
    ``simulate``'s ``static`` one (periodic equations), the mean static deflection at ``phi = 0``, at rest.
    """

    def __init__(self, rotor):
        eq = assemble(rotor, "rotating", sparse=True)
        m, w = eq.mats, SPEED
        varying = [k for base in ("M", "D0", "D1", "K2", "K3") for k in phase.parts(m, base)]
        if varying:
            raise ValueError(f"reference: only K0 and K1 may vary with the phase here, not {varying}")
        self.M, self.D = m["M"].tocsc(), (m["D0"] + w * m["D1"]).tocsc()
        self.C = (m["K0"] + w * m["K1"] + w * w * m["K2"]).tocsc()
        self.parts = [(k, (m[k] * (w if k.startswith("K1") else 1.0)).tocoo())
                      for base in ("K0", "K1") for k in phase.parts(m, base)]
        f = eq.forces
        self.f, self.gc, self.gs = w * w * np.asarray(f["f2"]) + w * np.asarray(f["f1"]), f["g_c"], f["g_s"]
        self.disks = [eq.dofs.index((d.node, name)) for name in ("zeta", "eta") for d in rotor.disks]
        self.n = eq.n

    def load(self, phi: float) -> np.ndarray:
        return self.f + np.cos(phi) * self.gc + np.sin(phi) * self.gs


def newmark(model: FullModel, steps: int):
    """Newmark average acceleration (trapezoidal: A-stable, second order, no numerical damping) over the run,
    ``steps`` equal steps; the effective matrix ``4/h^2 M + 2/h D + C(phi)`` at each step's end, factored
    once a step by LAPACK's banded LU (``solve_banded``: the shaft's coordinates are numbered node by node,
    bandwidth 7).  Returns the disks' ``zeta, eta`` and their rates at every step, (steps + 1, 2 disks) each.
    """
    h, mm, n = REVS * 2 * np.pi / SPEED / steps, model, model.n
    q = splu(mm.C).solve(mm.load(0.0))
    v = np.zeros(n)
    a = splu(mm.M).solve(mm.load(0.0) - mm.C @ q)
    s0 = ((4 / h**2) * mm.M + (2 / h) * mm.D + mm.C).tocoo()
    bw = int(max(np.abs(s0.row - s0.col).max(), *(np.abs(p.row - p.col).max() for _, p in mm.parts)))
    ab0 = np.zeros((2 * bw + 1, n))
    np.add.at(ab0, (bw + s0.row - s0.col, s0.col), s0.data)
    parts = [(k, bw + p.row - p.col, p.col, p.data) for k, p in mm.parts]
    back_q, back_v = ((4 / h**2) * mm.M + (2 / h) * mm.D).tocsr(), ((4 / h) * mm.M + mm.D).tocsr()
    mass = mm.M.tocsr()
    qd, vd = np.empty((steps + 1, len(mm.disks))), np.empty((steps + 1, len(mm.disks)))
    qd[0], vd[0] = q[mm.disks], v[mm.disks]
    for k in range(1, steps + 1):
        phi = SPEED * k * h
        ab = ab0.copy()
        for key, r, c, d in parts:
            ab[r, c] += phase.weight(key, [phi])[0] * d
        rhs = mm.load(phi) + back_q @ q + back_v @ v + mass @ a
        dq = solve_banded((bw, bw), ab, rhs, overwrite_ab=True, check_finite=False) - q
        q, v, a = q + dq, (2 / h) * dq - v, (4 / h**2) * dq - (4 / h) * v - a
        qd[k], vd[k] = q[mm.disks], v[mm.disks]
    return qd, vd


def deviation(a, ref) -> float:
    """The reduction's measure: the largest deviation of the disk histories from ``ref``, relative to the
    largest amplitude of ``ref``."""
    return float(np.nanmax(np.abs(a - ref)) / np.nanmax(np.abs(ref)))


def tight(model: FullModel):
    """The tight solution: Newmark at ``TIGHT`` and ``TIGHT / 2`` steps a revolution, Richardson-extrapolated
    (error ``O(h^4)``) on the coarser grid, with a cubic Hermite interpolant (the rates extrapolated too);
    returns it, its values on the grid, and two checks: the finer run's own deviation from it (the
    un-extrapolated error) and the interpolant's error on a grid twice as coarse (at the skipped points).
    """
    fine, half = newmark(model, REVS * TIGHT), newmark(model, REVS * TIGHT // 2)
    q, v = [(4 * f[::2] - c) / 3 for f, c in zip(fine, half)]
    t = np.linspace(0.0, REVS * 2 * np.pi / SPEED, q.shape[0])
    interp = CubicHermiteSpline(t, q, v, axis=0)
    coarse = CubicHermiteSpline(t[::2], q[::2], v[::2], axis=0)
    return interp, q, deviation(fine[0][::2], q), deviation(coarse(t[1::2]), q[1::2])


def ladder(model: FullModel, ref_q, target=ACCURACY, per=LADDER_START):
    """Steps per revolution from ``per``, doubled until Newmark's disk histories deviate from the tight ones (at
    its own steps, which the tight grid holds) by at most ``target``: the coarsest such, and every rung's
    deviation."""
    rungs = []
    while per <= LADDER_TOP:
        qd, _ = newmark(model, REVS * per)
        rungs.append((per, deviation(qd, ref_q[:: (TIGHT // 2) // per])))
        if rungs[-1][1] <= target:
            return per, rungs
        per *= 2
    raise RuntimeError(f"reference: Newmark not within {target:g} at {LADDER_TOP} steps a revolution: {rungs}")


def histories(res):
    """The reduction's disk histories of run 0: ``zeta`` of every disk, then ``eta``, (samples, 2 disks)."""
    return np.concatenate([res.zeta[0], res.eta[0]], axis=-1)


def check(n=CHECK_AT):
    """The implicit route integrates the package's problem: its tight solution against the package's own
    unreduced RK4 (``reduce=False``, step of the fastest mode) at ``n`` elements, on the RK4's samples."""
    rotor = build(n)
    rk4 = simulate(rotor, speed=SPEED, duration=REVS * 2 * np.pi / SPEED, reduce=False)
    interp, _, own, _ = tight(FullModel(rotor))
    err = deviation(interp(rk4.time[0]), histories(rk4))
    print(f"check, {n} el: the implicit route's tight solution against the package's unreduced RK4 (step "
          f"{rk4.params['step']:.2e} s): disk histories agree to {err:.1e} (the tight's own Richardson change "
          f"{own:.1e})", flush=True)


def rk4_scaled(rotor, duration):
    """The unreduced RK4 (``--no-reduce``) on the step of its fastest mode: 200 steps timed, scaled."""
    comp = compile_model(rotor)
    w_max = float(ModalSpace(as_equations(rotor, "rotating")).frequencies.max())
    h = 2 * np.pi / (40.0 * max(w_max, 2 * SPEED))
    simulate(rotor, speed=SPEED, duration=20 * h, dt=h, compiled=comp, reduce=False)  # warm
    t0 = time.perf_counter()
    simulate(rotor, speed=SPEED, duration=200 * h, dt=h, compiled=comp, reduce=False)
    per_step = (time.perf_counter() - t0) / 200
    return per_step * duration / h, h, per_step


def time_response(n):
    rotor = build(n)
    duration = REVS * 2 * np.pi / SPEED
    t_red, red = best_time(lambda: simulate(rotor, speed=SPEED, duration=duration, method="rk4"), 2)
    t_pkg, pkg = best_time(lambda: simulate(rotor, speed=SPEED, duration=duration, method="newmark"), 2)
    interp, ref_q, own, hermite = tight(FullModel(rotor))
    true = deviation(histories(red), interp(red.time[0]))
    true_pkg = deviation(histories(pkg), interp(pkg.time[0]))
    model = FullModel(rotor)
    per, rungs = ladder(model, ref_q)
    t_imp, _ = best_time(lambda: newmark(FullModel(rotor), REVS * per), 2)
    # for information: the rung that also meets the reduced run's own true error
    per2, more = (per, []) if rungs[-1][1] <= true else ladder(model, ref_q, true, 2 * per)
    t_imp2 = t_imp if per2 == per else best_time(lambda: newmark(FullModel(rotor), REVS * per2), 2)[0]
    # matched accuracy: the reference at the package run's own steps (the same method on the same steps: the same
    # error, printed), one run, its step known beforehand (it is not: the package pays for finding it)
    per3 = round(pkg.steps[0] / REVS)
    t_imp3, (ref3, _) = best_time(lambda: newmark(FullModel(rotor), REVS * per3), 2)
    err3 = deviation(ref3, ref_q[:: (TIGHT // 2) // per3]) if (TIGHT // 2) % per3 == 0 else float("nan")
    t_rk4, h, per_step = rk4_scaled(rotor, duration)
    print(f"{n:5d} el: reduced simulate {t_red:7.2f} s (basis {red.basis}, estimate "
          f"{red.reduction_estimate[0]:.1e}, true error {true:.1e}, RK4 step {red.params['step']:.2e} s)", flush=True)
    print(f"         tight: Newmark at {TIGHT} and {TIGHT // 2} steps a revolution, Richardson (the finer run's "
          f"own change {own:.1e}, its interpolant's error at twice the step {hermite:.1e}); ladder "
          + ", ".join(f"{p}: {e:.1e}" for p, e in rungs + more) + " (steps a revolution: error)", flush=True)
    print(f"         implicit full model: Newmark, banded LU a step, {per} steps a revolution ({REVS * per} "
          f"steps), error {rungs[-1][1]:.1e} <= {ACCURACY:g}: {t_imp:7.2f} s; ratio {t_imp / t_red:.2f}x; at "
          f"the reduced run's true error ({per2} a revolution, error {(rungs + more)[-1][1]:.1e}): {t_imp2:7.2f} s, "
          f"ratio {t_imp2 / t_red:.2f}x", flush=True)
    print(f"         unreduced RK4 step {h:.2e} s x {duration / h:.3g} steps x {per_step * 1e3:.2f} ms = "
          f"{t_rk4:.3g} s (scaled); ratio {t_rk4 / t_red:.0f}x", flush=True)
    print(f"         package newmark (simulate(method='newmark'), its own error control at {ACCURACY:g}): "
          f"{t_pkg:7.2f} s ({pkg.steps[0]} steps, {pkg.params['steps_per_revolution']:.0f} a revolution, estimate "
          f"{pkg.step_estimate[0]:.1e}, true error {true_pkg:.1e}); reduced simulate / package newmark "
          f"{t_red / t_pkg:.2f}x; reference Newmark at {ACCURACY:g} / package newmark {t_imp / t_pkg:.2f}x; "
          f"reference Newmark on the package's steps ({per3} a revolution, error {err3:.1e}: matched accuracy) / "
          f"package newmark {t_imp3 / t_pkg:.2f}x",
          flush=True)
    return t_red / t_pkg, t_imp / t_pkg, t_imp3 / t_pkg, t_rk4 / t_pkg


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="*", default=[200, 500])
    ap.add_argument("--no-balance", action="store_true", help="the simulate part only")
    args = ap.parse_args()
    simulate(build(4), speed=SPEED, duration=1e-3, reduce=False)  # compile the kernels, untimed
    if not args.no_balance:
        print(f"harmonic balance at {SPEED:g} rad/s, H = {H} (reference: the dense Hill blocks, at {DENSE_AT} "
              "elements)")
        for n in [DENSE_AT] + list(args.sizes):
            balance(n)
    print(f"simulate at {SPEED:g} rad/s, {REVS} revolutions, RK4, reduced (references: the full sparse equations "
          f"by Newmark, steps halved to {ACCURACY:g} of the tight solution; unreduced RK4, scaled, for information)")
    check()
    ratios = {n: time_response(n) for n in args.sizes}
    for n, (red, imp, imp3, rk4) in ratios.items():
        print(f"ratio, {n} elements: reduced simulate (the former default) / package newmark {red:.2f}x; reference "
              f"Newmark at {ACCURACY:g} of the tight solution (its step chosen knowing the tight solution; a coarser "
              f"accuracy than the package run's) / package newmark {imp:.2f}x; reference Newmark on the package's "
              f"steps (matched accuracy) / package newmark {imp3:.2f}x; unreduced RK4 (scaled) / package newmark "
              f"{rk4:.0f}x")
    # conservative: the smallest ratio of all three, the reference at the accuracy asked for included (the
    # convention of benchmarks/floquet_chart.py: a reference's step is the coarsest that meets the package's
    # accuracy setting), though its step is an oracle's
    names = ("the reduced simulate (the former default)", f"the reference Newmark at {ACCURACY:g}",
             "the reference Newmark on the package's steps")
    n, k = min(((n, k) for n in ratios for k in range(3)), key=lambda nk: ratios[nk[0]][nk[1]])
    print(f"speedup: {ratios[n][k]:.2f} (against {names[k]}, {n} elements: the smallest ratio)")


if __name__ == "__main__":
    main()
