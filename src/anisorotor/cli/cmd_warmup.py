"""Subcommand ``warm-up``: compile the numba kernels now (once after install), saying what and how long.

Each family of kernels is compiled by a short analysis of a built-in case that goes through it, so that the
kernels get exactly the argument types of a real run (and numba's cache holds what later runs load).
"""

from __future__ import annotations

import time

from anisorotor.numerics.warmup import KERNELS


def register(sub, common):
    p = sub.add_parser("warm-up", help="compile the numba kernels now (done once after install; otherwise on "
                                       "first use)")
    p.add_argument("--only", choices=list(KERNELS), action="append", default=None,
                   help="one family of kernels (repeatable; default: all)")
    p.set_defaults(func=cmd_warmup)


def _floquet():
    from anisorotor.analysis.floquet import floquet
    from anisorotor.cases.files import load_case

    floquet(load_case("flexible3-mu03"), 150.0, steps=8, check=False)


def _simulate(method):
    from anisorotor.cases.files import load_case
    from anisorotor.timedomain.simulate import simulate_keywords

    rotor = load_case("model3")
    simulate_keywords(rotor, speed=100.0, duration=1e-3, method=method)
    if method == "rk4":  # the kernel of the other runs (run-ups, torque, periodic systems)
        simulate_keywords(rotor, accel=100.0, start_speed=50.0, duration=1e-3, method=method)


#: what compiles each family
RUNS = {"floquet": _floquet, "rk4": lambda: _simulate("rk4"), "dopri5": lambda: _simulate("dopri5")}


def cmd_warmup(args):
    from anisorotor.numerics import floquet_kernels, time_kernels, warmup

    kernels = {"floquet": (floquet_kernels._monodromy_nb,),
               "rk4": (time_kernels._rk4_const_runs, time_kernels._rk4_runs),
               "dopri5": (time_kernels._dopri_runs,)}
    t0 = time.perf_counter()
    policy = warmup.policy()
    warmup.set_policy(interpret=False, background=False)  # compile, whatever the size of the work
    try:
        for family in args.only or list(KERNELS):
            label = KERNELS[family][0]
            cached = all(warmup.is_cached(k) for k in kernels[family])
            t = time.perf_counter()
            RUNS[family]()
            how = "loaded from the cache" if cached else "compiled"
            print(f"{label}: {how} in {time.perf_counter() - t:.1f} s", flush=True)
    finally:
        warmup.set_policy(*policy)  # a caller in this process keeps its own
    print(f"ready in {time.perf_counter() - t0:.1f} s (later runs load the compiled kernels from numba's cache)")
    return 0
