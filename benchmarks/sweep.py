"""Benchmark: a 2-key Floquet sweep (mu_W x bearing stiffness x speed) in-process, on 1 and on 2 Dask workers.

The sweep: case flexible3-mu03, ``sections.flat.anisotropy`` (mu_W 0..0.8) x ``bearings.0.stiffness_z``
(+-20 %) on a grid, 0.3..3 omega_1 in speed; by default 20 x 20 x 50 = 20,000 points (a point: one
parameter point at one speed, one monodromy matrix), chunks of 20 parameter points.  Every run writes its own
Zarr store; the stores are checked to be bitwise equal.

Reference: the same sweep in-process (:func:`anisorotor.sweeps.run_sweep` with no client: the same tasks run
one after the other here), with numba and BLAS on one thread like each worker, so it is the work of one core
without Dask.  Printed:

* time per point in-process (the per-point cost, rotor building and per-row setup included);
* overhead per chunk of 1 worker against in-process: (T_1 worker - T_in-process) / chunks (Dask scheduling,
  serialising the plan, each worker opening the store); the cluster's start and the workers' first task
  (numba's cached kernels loaded) are timed apart, by a warm-up sweep;
* parallel efficiency of 2 workers, T_1 / (2 T_2), and ``speedup:`` T_1 / T_2, 2 workers against 1
  (the conservative ratio: against in-process it would be larger by the 1-worker overhead);
* an estimate of a 10^7-point sweep on 100 cores from the measured per-point cost (wall time here, and the
  CPU time of the in-process run: what a core of its own would take) and chunk overhead.

Each configuration runs ``--reps`` times (2) and the fastest run counts.

The machine is shared with other jobs: its load average is printed with the numbers.

    python benchmarks/sweep.py [--quick] [--values 20] [--stiffness 20] [--speeds 50] [--chunk 20]
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")  # the in-process reference on one core, like one worker

from _support.timing import best_time  # noqa: E402,F401  (first: it sets one BLAS thread before numpy loads)

import argparse  # noqa: E402
import math  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from anisorotor.sweeps import local_client, open_sweep, run_sweep  # noqa: E402

CASE = "flexible3-mu03"
MU, KZ = "sections.flat.anisotropy", "bearings.0.stiffness_z"


def stored(path):
    ds = open_sweep(path).load()
    return {n: ds[n].values.tobytes() for n in ds.variables if n != "chunk_run"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="8 x 8 x 32 points")
    ap.add_argument("--values", type=int, default=None, help="mu_W values")
    ap.add_argument("--stiffness", type=int, default=None, help="bearing stiffness values")
    ap.add_argument("--speeds", type=int, default=None)
    ap.add_argument("--chunk", type=int, default=20, help="parameter points per chunk")
    ap.add_argument("--reps", type=int, default=2, help="runs of each configuration (the fastest counts)")
    args = ap.parse_args()
    nv = args.values or (8 if args.quick else 20)
    nk = args.stiffness or (8 if args.quick else 20)
    ns = args.speeds or (32 if args.quick else 50)
    vary = {MU: np.linspace(0.0, 0.8, nv), KZ: np.linspace(0.8, 1.2, nk) * 13763.0}
    speeds = np.linspace(0.3, 3.0, ns)
    kw = dict(normalized=True, chunk=args.chunk)
    tmp = Path(tempfile.mkdtemp(prefix="anisorotor-sweep-bench-"))
    n_pts = nv * nk * ns
    print(f"sweep {CASE}: {nv} mu_W x {nk} stiffness x {ns} speeds = {n_pts} points (Floquet), chunks of "
          f"{args.chunk} parameter points; {os.cpu_count()} cores, load average {os.getloadavg()[0]:.2f} "
          "(the machine is shared with other jobs)")

    run_sweep(CASE, {MU: [0.3]}, speeds[:4], tmp / "warm.zarr", **kw)  # numba's kernel loaded here
    t_in, cpu_pp = float("inf"), float("inf")
    for r in range(args.reps):
        cpu0 = time.process_time()
        inproc = run_sweep(CASE, vary, speeds, tmp / f"in{r}.zarr", **kw)
        cpu_pp = min(cpu_pp, (time.process_time() - cpu0) / n_pts)
        t_in = min(t_in, inproc.seconds)
    chunks = inproc.n_chunks
    pp = t_in / n_pts
    print(f"in-process (1 core): {t_in:.2f} s, {1e3 * pp:.3f} ms per point wall, {1e3 * cpu_pp:.3f} ms CPU "
          f"(what a core of its own would take), {chunks} chunks; load average now {os.getloadavg()[0]:.2f}")

    times, cpu = {}, {}
    for k in (1, 2):
        t0 = time.perf_counter()
        with local_client(k) as client:
            t_start = time.perf_counter() - t0
            t1 = time.perf_counter()
            run_sweep(CASE, {MU: np.linspace(0.3, 0.4, k)}, speeds[:4], tmp / f"warm{k}.zarr", client=client,
                      chunk=1, normalized=True)
            t_warm = time.perf_counter() - t1
            best = (float("inf"), 0.0, 0.0)
            for r in range(args.reps):
                w0, c0 = sum(client.run(time.process_time).values()), time.process_time()
                wall = run_sweep(CASE, vary, speeds, tmp / f"w{k}-{r}.zarr", client=client, **kw).seconds
                w1, c1 = sum(client.run(time.process_time).values()), time.process_time()
                best = min(best, (wall, w1 - w0, c1 - c0))
        times[k], cpu[k] = best[0], best[1:]
        print(f"{k} worker{'s' if k > 1 else ''}: {times[k]:.2f} s ({n_pts / times[k]:.0f} points/s); CPU "
              f"{cpu[k][0]:.2f} s in the workers, {cpu[k][1]:.2f} s in this process (client and scheduler); "
              f"cluster start {t_start:.1f} s, warm-up task {t_warm:.1f} s (not counted); load average now "
              f"{os.getloadavg()[0]:.2f}")
        assert stored(tmp / f"w{k}-0.zarr") == stored(tmp / "in0.zarr"), "stores differ"
    print("stores of in-process, 1 and 2 workers: bitwise equal")
    cpu_in = cpu_pp * n_pts
    overhead = (times[1] - t_in) / chunks
    cpu_over = (cpu[1][0] - cpu_in) / chunks
    eff = times[1] / (2 * times[2])
    print(f"overhead per chunk, 1 worker against in-process: {1e3 * overhead:.1f} ms wall "
          f"({100 * (times[1] - t_in) / t_in:.1f} % of the in-process time; chunk work {1e3 * t_in / chunks:.0f} ms); "
          f"{1e3 * cpu_over:.1f} ms CPU in the worker and {1e3 * cpu[1][1] / chunks:.1f} ms in the client and "
          "scheduler (CPU time does not count the other jobs' share of the cores)")
    print(f"parallel efficiency, 2 workers: T_1 / (2 T_2) = {eff:.2f} (wall; CPU in the workers: 1 worker "
          f"{cpu[1][0]:.1f} s, 2 workers {cpu[2][0]:.1f} s)")
    print(f"ratio in-process / 2 workers: {t_in / times[2]:.2f}")

    # 10^7 points on 100 cores: the same per-point cost and per-chunk overhead, chunks of this size
    n_big, cores = 10**7, 100
    chunk_pts = args.chunk * ns
    n_chunks_big = math.ceil(n_big / chunk_pts)
    per_core = math.ceil(n_chunks_big / cores)
    for label, cost, over in (("wall times here", pp, max(overhead, 0.0)),
                              ("CPU times (a core of its own)", cpu_pp, max(cpu_over, 0.0))):
        est = per_core * (chunk_pts * cost + over)
        print(f"estimate, 10^7 points on {cores} cores from the {label}, {1e3 * cost:.3f} ms a point and "
              f"{1e3 * over:.0f} ms a chunk (chunks of {args.chunk} x {ns} = {chunk_pts} points): {n_chunks_big} "
              f"chunks, {per_core} per core -> {est / 60:.1f} min ({est:.0f} s) plus the cluster's start; the "
              f"scheduler then sees {n_chunks_big / est:.0f} tasks/s")
    print(f"speedup: {times[1] / times[2]:.2f} (2 workers against 1 worker, same sweep, this shared 2-core machine)")


if __name__ == "__main__":
    main()
