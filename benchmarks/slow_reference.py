"""The slow reference, run once: the unreduced Floquet monodromy of issue 29's 200-element flatted rotor at one speed.

Issue 29's flatted rotor as the command line loads it (:func:`large_periodic.cli_rotor`: 1.5 m steel shaft, 50 mm
with flats 0.04 m apart, four 0.375 m elements of ``--divisions`` distributed Timoshenko elements each, three 15 kg
disks, bearings 1e7 / 2e7 N/m and 500 N s/m; 1608 states at 50 divisions).  At ``--speed`` (default 140 rad/s,
inside the tongue a reduced scan finds at about 124..146 rad/s) it computes:

* the reduced analysis (:class:`~anisorotor.analysis.reduced_floquet.ReducedFloquet`, a fresh one) at
  ``--accuracy``: its spectral radius, steps, integration estimate and ``reduction_estimate``; and the reduced
  spectral radius on each of the unreduced run's step counts (the same integration, so that the difference from the
  unreduced one is the reduction's alone);
* the unreduced monodromy (:class:`~anisorotor.analysis.monodromy.Floquet`, ``multipliers(steps=n, stream=True)``:
  the phase grid made and used in pieces) on each count of ``--steps`` (default: half, once and twice the steps the
  reduced analysis needed), each timed (wall and CPU) with the process's peak memory after it.  The ``speedup:``
  line is the conservative ratio: the unreduced monodromy on the fewest steps whose spectral radius lies within the
  accuracy of the finest count's (matched accuracy, its own ladder not counted) against the reduced analysis, its
  modal space and climb included, in the same run.

The integration estimate of the unreduced spectral radius is the change between the last two counts, over 15 where
the changes between successive doublings fall by about 16 (fourth order seen; else the change itself is given).  Its
trace integral (Liouville's check) is summed in the streamed grid's pieces, as the package now does (the run recorded
in docs/floquet.md summed it so itself: the package then took 64-step pieces, 7.9 GB at 1608 states).  One BLAS
thread (:mod:`_support.timing`); progress lines (steps
done, time, the time left) every ``--every`` seconds.  Run it niced, off the test suite::

    nice -n 19 python benchmarks/slow_reference.py > slow_reference.log 2>&1

``--divisions 12`` (48 elements, 392 states) tries it in a minute.
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: F401  (first: one BLAS thread before numpy loads)

import argparse  # noqa: E402
import math  # noqa: E402
import resource  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from large_periodic import cli_rotor  # noqa: E402
from anisorotor.analysis.monodromy import Floquet, match_change  # noqa: E402
from anisorotor.analysis.reduced_floquet import ReducedFloquet  # noqa: E402


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2
        print(f"slow_reference.py: error: {message}", file=sys.stderr)
        sys.exit(2)


def peak_gib() -> float:
    """The process's resident maximum so far (GiB; ``ru_maxrss`` is in KiB on Linux)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20


def cpu_s() -> float:
    """User and system CPU seconds of the process so far, every thread."""
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


class Watched(Floquet):
    """The unreduced :class:`~anisorotor.analysis.monodromy.Floquet`, printing a progress line as each piece of a
    streamed grid is made (the steps before it are done)."""

    every = 60.0
    total = 0  # steps of every count of the run
    done = 0  # steps of the counts finished

    def _coefficients(self, n, k0, k1):
        now = time.perf_counter()
        if k1 - k0 < n and k0 and now - self._last >= self.every:
            self._last = now
            rate = (now - self._t0) / k0
            left = (self.total - self.done - k0) * rate
            print(f"  progress: {k0}/{n} steps, {now - self._t0:.0f} s, {rate:.2f} s a step, about {left / 60:.0f} "
                  f"min left in all ({time.strftime('%H:%M', time.localtime(time.time() + left))})", flush=True)
        return super()._coefficients(n, k0, k1)

    def timed(self, speed: float, n: int):
        """Multipliers on ``n`` steps, the grid streamed; wall and CPU seconds."""
        self._t0 = self._last = time.perf_counter()
        c0 = cpu_s()
        res = self.multipliers([speed], steps=n, stream=True)
        self.done += n
        return res, time.perf_counter() - self._t0, cpu_s() - c0


def parse(argv=None):
    ap = _Parser(description="the unreduced Floquet monodromy of issue 29's flatted rotor at one speed")
    ap.add_argument("--speed", type=float, default=140.0, help="rad/s (default 140, in the tongue)")
    ap.add_argument("--steps", type=int, nargs="+", default=None,
                    help="step counts per period, ascending (default: 1/2, 1 and 2 times the reduced analysis's)")
    ap.add_argument("--accuracy", type=float, default=1e-6, help="of the reduced analysis (default 1e-6)")
    ap.add_argument("--divisions", type=int, default=50, help="divisions of each of the 4 elements (default 50)")
    ap.add_argument("--every", type=float, default=60.0, help="seconds between progress lines (default 60)")
    args = ap.parse_args(argv)
    if not (math.isfinite(args.speed) and args.speed > 0):
        ap.error(f"--speed: a finite speed > 0 rad/s, got {args.speed}")
    if args.steps is not None and (len(args.steps) < 2 or min(args.steps) < 1
                                   or any(b <= a for a, b in zip(args.steps, args.steps[1:]))):
        ap.error(f"--steps: at least two ascending counts >= 1, got {' '.join(map(str, args.steps))}")
    if not (math.isfinite(args.accuracy) and 0 < args.accuracy < 1):
        ap.error(f"--accuracy: between 0 and 1, got {args.accuracy}")
    if args.divisions < 1:
        ap.error(f"--divisions: at least 1, got {args.divisions}")
    if not args.every > 0:
        ap.error(f"--every: seconds > 0, got {args.every}")
    return args


def main(argv=None):
    args = parse(argv)
    w = args.speed
    rotor = cli_rotor(args.divisions)
    print(f"slow reference: issue 29's flatted rotor, {4 * args.divisions} elements, {w:g} rad/s, started "
          f"{time.strftime('%Y-%m-%d %H:%M:%S %Z')}", flush=True)
    t0 = time.perf_counter()
    red = ReducedFloquet(rotor)
    r = red.multipliers([w], accuracy=args.accuracy)
    t_red = time.perf_counter() - t0  # its modal space included
    n_red = int(r.steps[0])
    rho_red, est_red, change_red = float(r.spectral_radius[0]), float(r.reduction_estimate[0]), float(r.estimate[0])
    print(f"reduced (accuracy {args.accuracy:g}): rho {rho_red:.12f} on {int(r.basis[0])} coordinates, {n_red} steps, "
          f"integration estimate {change_red:.2e}, reduction estimate {est_red:.2e} ({time.perf_counter() - t0:.1f} s)",
          flush=True)
    counts = args.steps or [max(1, n_red // 2), n_red, 2 * n_red]
    same = [float(ReducedFloquet(rotor).multipliers([w], steps=n, accuracy=args.accuracy).spectral_radius[0])
            for n in counts]
    print("reduced on the same steps: " + ", ".join(f"{n}: {x:.12f}" for n, x in zip(counts, same)), flush=True)
    t0 = time.perf_counter()
    full = Watched(rotor)
    full.every, full.total = args.every, sum(counts)
    print(f"unreduced: {full.n_state} states, prepared in {time.perf_counter() - t0:.1f} s; the a-priori rule asks "
          f"{int(full.steps([w], args.accuracy)[0])} steps; streamed in pieces of "
          f"{-(-counts[0] // full._pieces(counts[0]))} steps; counts {', '.join(map(str, counts))}, "
          f"{sum(counts)} steps in all", flush=True)
    rho, values, wall, cpu = [], [], [], []
    for n in counts:
        res, t, c = full.timed(w, n)
        rho.append(float(res.spectral_radius[0]))
        values.append(res.values[0])
        wall.append(t)
        cpu.append(c)
        liou = abs(float(np.sum(np.log(np.abs(res.values[0])))) - float(res.trace[0]))
        print(f"unreduced, {n} steps: rho {rho[-1]:.12f}, wall {t:.0f} s, CPU {c:.0f} s ({t / n:.2f} s a step), peak "
              f"memory {peak_gib():.2f} GiB, Liouville |log|det| - int tr A| {liou:.1e}", flush=True)
    d_rho = [abs(b - a) for a, b in zip(rho, rho[1:])]
    d_mu = [match_change(b, a) for a, b in zip(values, values[1:])]
    ratios = [a / b if b > 0 else math.inf for a, b in zip(d_rho, d_rho[1:])]
    fourth = bool(ratios) and all(8.0 <= q <= 32.0 for q in ratios) and all(
        b == 2 * a for a, b in zip(counts, counts[1:]))
    est = d_rho[-1] / 15.0 if fourth else d_rho[-1]
    print("changes of rho between counts: " + ", ".join(f"{a}->{b}: {d:.2e}" for a, b, d in zip(counts, counts[1:],
                                                                                             d_rho))
          + "; of the multipliers (matched): " + ", ".join(f"{d:.2e}" for d in d_mu)
          + ("; ratios " + ", ".join(f"{q:.1f}" for q in ratios) if ratios else ""), flush=True)
    print(f"unreduced rho {rho[-1]:.12f} on {counts[-1]} steps, integration estimate {est:.2e} "
          f"({'change / 15, fourth order seen' if fourth else 'the last change itself, fourth order not shown'})")
    print(f"reduced rho {rho_red:.12f} ({n_red} steps, integration estimate {change_red:.2e}, reduction estimate "
          f"{est_red:.2e}); on {counts[-1]} steps {same[-1]:.12f}")
    print(f"difference reduced - unreduced: {rho_red - rho[-1]:.2e} (as reported), {same[-1] - rho[-1]:.2e} (same "
          f"{counts[-1]} steps); on each count " + ", ".join(f"{a - b:.2e}" for a, b in zip(same, rho)))
    print(f"unreduced time: wall {sum(wall):.0f} s, CPU {sum(cpu):.0f} s ({', '.join(f'{t:.0f}' for t in wall)} s "
          f"wall by count); peak memory {peak_gib():.2f} GiB; finished {time.strftime('%Y-%m-%d %H:%M:%S %Z')}")
    # matched accuracy: the fewest steps whose rho lies within the reduced analysis's accuracy of the finest count's
    match = next((i for i in range(len(counts) - 1) if abs(rho[i] - rho[-1]) <= args.accuracy), len(counts) - 1)
    print(f"ratio unreduced (every count, {sum(wall):.0f} s wall) / reduced ({t_red:.1f} s, modal space included): "
          f"{sum(wall) / t_red:.3g}")
    print(f"speedup: {wall[match] / t_red:.3g} (reference: the unreduced monodromy on {counts[match]} steps alone, the "
          f"fewest within {args.accuracy:g} of the {counts[-1]}-step value, {wall[match]:.0f} s wall, against the "
          f"reduced analysis's {t_red:.1f} s, same run)")


if __name__ == "__main__":
    main()
