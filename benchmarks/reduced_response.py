"""The periodic steady state of a large anisotropic rotor on a modal basis against the full-equation harmonic balance
(issue 29, item 2).

Rotor: issue 29's flatted rotor, its shaft and bearings as ``benchmarks/large_periodic.py`` builds them (1.5 m steel
shaft, 50 mm with flats 0.04 m apart, distributed Timoshenko elements, end bearings 1e7 / 2e7 N/m and 500 N s/m)
with the issue's disks (three of 15 kg at 1/4, 1/2 and 3/4 of the length, Theta_p 0.1 and Theta_a 0.05 kg m^2,
eccentricity 1e-5 m) and gravity, on 200 elements (804 coordinates) and on the 48-element mesh (12 divisions per
element, 196 coordinates); ``SPEEDS`` = 50 speeds over 50..350 rad/s.  One BLAS thread; each route runs in a process
of its own, whose peak resident memory is printed beside its time.

* package: ``steady_state(rotor, speeds)``, as ``anisorotor response --from 50 --to 350 --steps 50`` runs it: the
  stability check (the reduced Floquet multipliers above 100 states) and the harmonic balance on a modal basis
  (:class:`~anisorotor.analysis.response.ReducedBalance`: grown until the disk coefficients change by at most 1e-6,
  checked on the full equations at 3 speeds), timed whole, the stability check also alone (inside the call);
* reference: the full-equation harmonic balance (one sparse LU of all coordinates and harmonics per truncation, the
  truncation doubled to 1e-10: what ``steady_state`` solved before this change, and what ``--no-reduce`` solves),
  after the same reduced stability check (``--no-reduce``'s own, unreduced, takes hours at 200 elements), timed
  the same way;
* with ``--no-reduce-at W ...``, also ``steady_state(..., reduce=False)`` itself at 48 elements, the ``--no-reduce``
  route with its unreduced stability check, at those speeds: its balance is the reference's (the same sparse solve;
  the stability check only says where there is a steady state), and its unreduced Floquet check of 392 states is
  slow (one speed took over 40 minutes at low priority on the loaded 2-core machine).

Agreement: at every speed both call stable, the peaks (largest radial amplitude of each disk over a revolution,
relative) and the disk coefficients (relative to the largest) of the package against the reference, and the
package's estimate beside the actual distance.  The last line, ``speedup:``, is the whole call at 200 elements,
the reference's over the package's.

Run: ``python benchmarks/reduced_response.py [--quick] [--elements 48 200] [--no-reduce-at W ...]`` (``--quick``:
48 elements only, 20 speeds).
"""

from __future__ import annotations

from _support.timing import best_time  # noqa: E402,F401  (first: it sets one BLAS thread before numpy loads)

import argparse  # noqa: E402
import multiprocessing  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

SPEEDS = (50.0, 350.0, 50)


def build(n: int):
    from anisorotor import Disk, FlexibleBearing, Rotor, ShaftElement
    from anisorotor.model.sections import FlattedCircle
    from large_periodic import C_BEARING, DIAMETER, FLATS, KY, KZ, LENGTH, MAT

    els = [ShaftElement(LENGTH / n, FlattedCircle(DIAMETER, FLATS), 0.0, MAT) for _ in range(n)]
    disks = [Disk(k * n // 4, 15.0, 0.1, 0.05, 1e-5) for k in (1, 2, 3)]
    brg = [FlexibleBearing(node, KZ, KY, C_BEARING, C_BEARING) for node in (0, n)]
    return Rotor(els, disks, brg, model={"shaft": "distributed", "shear": True, "rotary_inertia": True})


def _route(args):
    """One route in a fresh process: seconds whole, seconds of the stability check, the result, peak RSS (MiB)."""
    route, n, speeds = args
    from anisorotor.analysis import response

    rotor = build(n)
    check = response._stability
    spent = {"stability": 0.0}

    def timed_check(model, eq, w, tol, reduce):
        t0 = time.perf_counter()
        # the reference keeps the reduced stability check: --no-reduce's own takes hours at 200 elements
        out = check(model, eq, w, tol, None if route == "reference" else reduce)
        spent["stability"] += time.perf_counter() - t0
        spent["stability memory"] = peak_memory()
        reset_peak_memory()  # from here the peak is the harmonic balance's (with what the check left allocated)
        return out

    response._stability = timed_check
    t0 = time.perf_counter()
    res = response.steady_state(rotor, speeds, reduce=False if route in ("reference", "no-reduce") else None)
    whole = time.perf_counter() - t0
    return whole, spent["stability"], res, (spent["stability memory"], peak_memory())


def reset_peak_memory() -> None:
    """Reset VmHWM to the current resident size (``5`` to ``/proc/self/clear_refs``, Linux 4.0 and later)."""
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")


def peak_memory() -> float:
    """This process's peak resident memory, MiB (VmHWM: of its own address space; ru_maxrss keeps the high-water
    mark of the process it was forked from across the exec)."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return float(line.split()[1]) / 1024.0
    return float("nan")


def run(route: str, n: int, speeds: np.ndarray):
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        return pool.map(_route, [(route, n, speeds)])[0]


def agreement(res, ref):
    """Largest relative peak difference, coefficient distance (of the largest coefficient) and distance / estimate
    over the speeds both call stable."""
    from anisorotor.analysis.response import _change

    both = np.flatnonzero(res.stable & ref.stable)
    peak = float(np.max(np.abs(res.peak[both] / ref.peak[both] - 1.0)))
    dist = np.array([_change(ref.rotating[s], res.rotating[s]) for s in both])  # zero padding: same centre
    est = res.balance_estimate[both]
    return peak, float(dist.max()), float(np.max(dist / np.where(est > 0, est, np.nan), initial=0.0)), both.size


def report(n: int, speeds: np.ndarray) -> float:
    pkg_t, pkg_stab, pkg, pkg_mem = run("package", n, speeds)
    ref_t, ref_stab, ref, ref_mem = run("reference", n, speeds)
    peak, dist, ratio, count = agreement(pkg, ref)
    on = pkg.balance_basis > 0
    checked = np.isfinite(pkg.balance_check)
    print(f"{n} elements ({4 * (n + 1)} coordinates), {speeds.size} speeds {speeds[0]:g}..{speeds[-1]:g} rad/s, "
          f"{int(pkg.stable.sum())} stable", flush=True)
    print(f"  package steady_state (reduced stability check and reduced balance): {pkg_t:.2f} s (stability check "
          f"{pkg_stab:.2f} s, harmonic balance {pkg_t - pkg_stab:.2f} s); basis {int(pkg.balance_basis[on].min())}.."
          f"{int(pkg.balance_basis[on].max())} coordinates (median {int(np.median(pkg.balance_basis[on]))}), estimate "
          f"up to {np.nanmax(pkg.balance_estimate):.1e}, checked on the full equations at {int(checked.sum())} speeds: "
          f"within {np.max(pkg.balance_check[checked]):.1e}; H up to {int(pkg.harmonics.max())}; peak memory "
          f"{pkg_mem[0]:.0f} MiB in the stability check, {pkg_mem[1]:.0f} MiB in the balance", flush=True)
    print(f"  reference, the full-equation harmonic balance (sparse LU, H doubled to 1e-10) after the same stability "
          f"check: {ref_t:.2f} s (stability check {ref_stab:.2f} s, harmonic balance {ref_t - ref_stab:.2f} s); H up "
          f"to {int(ref.harmonics.max())}; peak memory {ref_mem[0]:.0f} MiB in the stability check, "
          f"{ref_mem[1]:.0f} MiB in the balance", flush=True)
    print(f"  agreement at the {count} speeds both call stable: peaks within {peak:.1e} (relative), disk coefficients "
          f"within {dist:.1e} of the largest; actual distance / estimate at most {ratio:.2f}", flush=True)
    print(f"  ratio reference / package: harmonic balance {(ref_t - ref_stab) / (pkg_t - pkg_stab):.1f}x, whole "
          f"call {ref_t / pkg_t:.2f}x", flush=True)
    return ref_t / pkg_t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--elements", type=int, nargs="*", default=None, help="meshes (default 48 200; --quick: 48)")
    ap.add_argument("--no-reduce-at", type=float, nargs="*", default=[],
                    help="speeds at which steady_state(reduce=False) itself runs at 48 elements (slow)")
    args = ap.parse_args()
    lo, hi, count = SPEEDS
    speeds = np.linspace(lo, hi, 20 if args.quick else count)
    run("package", 4, speeds[:2])  # warm the caches (kernels compiled, files read) in a process of its own
    ratios = {}
    for n in args.elements or ((48,) if args.quick else (48, 200)):
        ratios[n] = report(n, speeds)
    w = np.array(args.no_reduce_at)
    if w.size:
        no_reduce(w)
    key = 200 if 200 in ratios else max(ratios)
    print(f"speedup: {ratios[key]:.2f} (the whole steady_state at {key} elements: the full-equation harmonic balance "
          "after the reduced stability check, over the package's reduced balance after the same check)")


def no_reduce(w: np.ndarray) -> None:
    t, _, nr, mem = run("no-reduce", 48, w)
    _, _, pkg, _ = run("package", 48, w)
    peak, dist, _, both = agreement(pkg, nr)
    print(f"48 elements, steady_state(reduce=False) itself (--no-reduce: its unreduced stability check too) at "
          f"{', '.join(f'{x:g}' for x in w)} rad/s: {t:.1f} s, peak memory {max(mem):.0f} MiB; stable "
          f"{nr.stable.tolist()} (package {pkg.stable.tolist()}); the package's peaks within {peak:.1e} of its "
          f"(relative), coefficients within {dist:.1e}", flush=True)


if __name__ == "__main__":
    main()
