"""Subcommand ``sweep``: a grid and/or Monte Carlo of case keys against speed, on Dask, into Zarr."""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from anisorotor.cli import QUIET, UsageError
from anisorotor.cli.common import (check_overrides, check_plot_path, check_writable, count, print_json, save_figure,
                                   speed_range)
from anisorotor.cases.files import CaseError, case_builder
from anisorotor.numerics.progress import Progress
from anisorotor.sweeps import chart, local_client, monte_carlo, open_sweep, parse_distribution, parse_grid, run_sweep

_MEMORY = ("A worker holds one chunk: its results take about CHUNK x STEPS x 21 bytes (Floquet; 9 for eigen), "
           "plus one point's working set (for Floquet the phase grid, 48 n^2 N bytes for n states and N steps); "
           "the client holds only the list of chunks.")


def register(sub, common):
    p = sub.add_parser(
        "sweep", parents=[common, QUIET],
        help="stability over a grid and/or random samples of case keys, against speed, into a Zarr store",
        description="Today's chart analysis (eigenvalues or Floquet, chosen as by 'chart') at every point of a "
                    "grid of --vary keys times --samples draws of --sample keys, in chunks on Dask, written "
                    "chunk by chunk into a Zarr store (xarray.open_zarr reads it). " + _MEMORY)
    p.add_argument("case")
    p.add_argument("--vary", action="append", default=[], metavar="KEY=START:STOP:N",
                   help="a grid dimension (repeatable)")
    p.add_argument("--sample", action="append", default=[], metavar="KEY=DIST",
                   help="a sampled key: normal:MEAN:SD, uniform:A:B or lognormal:MU:SIGMA (repeatable)")
    p.add_argument("--samples", type=int, default=0, help="draws of the --sample keys (the dimension 'sample')")
    p.add_argument("--seed", type=int, default=None,
                   help="with --sample: draw s comes from numpy default_rng([SEED, s]) (default 0)")
    p.add_argument("--from", dest="lo", type=float, required=True,
                   help="speed (rad/s, or Omega/omega_1 with --normalized)")
    p.add_argument("--to", dest="hi", type=float, required=True)
    p.add_argument("--steps", type=int, default=100, help="speed points")
    p.add_argument("--normalized", action="store_true", help="speeds in units of each point's omega_1 at rest")
    p.add_argument("--method", choices=["auto", "eigen", "floquet"], default="auto")
    p.add_argument("--what", choices=["chart", "onset"], default="chart",
                   help="onset: also the first unstable speed of each point, refined by Brent's method")
    p.add_argument("--store", required=True, metavar="DIR.zarr", help="the Zarr store (a folder)")
    p.add_argument("--workers", type=int, default=None,
                   help="a LocalCluster of K worker processes (default: one per core unless --scheduler)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run on an existing Dask cluster")
    p.add_argument("--connect-timeout", type=float, default=None,
                   help="with --scheduler: seconds to wait for it (default 10)")
    p.add_argument("--in-process", action="store_true", help="no Dask cluster: run the chunks in this process")
    p.add_argument("--chunk", type=int, default=None,
                   help="at most P parameter points per chunk (default: at most 100, at least 16 chunks; "
                        "with --resume, the store's)")
    p.add_argument("--resume", action="store_true", help="compute only the chunks missing from the store")
    p.add_argument("--plot", help="summary figure (.png, .svg, .pdf): P(unstable) and the onset speeds of a "
                                  "Monte Carlo; for a grid the chart of the first --vary key, the others at their "
                                  "first value")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=cmd_sweep)


def _parse(args):
    vary, sample = {}, {}
    for text in args.vary:
        key, values = parse_grid(text)  # a ValueError "--vary: ..." on bad input
        count(values.size, "--vary N", 1, 1_000_000)
        if key in vary:  # a dictionary would keep the last one silently
            raise UsageError(f"--vary {key}: given twice; give each key once")
        vary[key] = values
    for text in args.sample:
        key, sep, dist = text.partition("=")
        if not sep or not key.strip():
            raise UsageError(f"--sample: expected KEY=DIST, got {text!r}")
        key = key.strip()
        if key in sample or key in vary:
            raise UsageError(f"--sample {key}: {'given twice' if key in sample else 'also given to --vary'}; "
                             "give each key once")
        try:
            sample[key] = parse_distribution(dist)
        except ValueError as exc:
            raise UsageError(f"--sample {key}: {exc}") from None
    if sample and not args.samples:
        raise UsageError("--samples: --sample keys are drawn --samples times; give --samples N (N >= 1)")
    if args.samples and not sample:
        raise UsageError("--samples: draws of the --sample keys, and none is given")
    if args.seed is not None and not sample:
        raise UsageError("--seed: seeds the draws of --sample keys, and none is given")
    check_overrides(args, set(vary) | set(sample), "--vary/--sample")
    for option, keys in (("--vary", {k: v[0] for k, v in vary.items()}),
                         ("--sample", {k: _typical(d) for k, d in sample.items()})):
        for key, value in keys.items():  # each key with one value: a wrong key refused now, naming its option
            try:
                case_builder(args.case, key, args.overrides, option)(value)
            except CaseError as exc:
                raise UsageError(str(exc) if str(exc).startswith(option) else f"{option} {key}: {exc}") from None
    return vary, sample


def _typical(d) -> float:
    """A value a distribution draws often (the one the key is checked with): the mean, the midpoint, exp(MU)."""
    return d.a if d.kind == "normal" else 0.5 * (d.a + d.b) if d.kind == "uniform" else float(np.exp(d.a))


def _checked(args):
    lo, hi = speed_range(args)
    check_plot_path(args.plot)
    check_writable(args.store, "--store", folder=True)
    count(args.steps, "--steps", 2, 1_000_000)
    count(args.samples, "--samples", 0, 10**9)
    if args.seed is not None and args.seed < 0:
        raise UsageError(f"--seed: must be an integer >= 0, got {args.seed}")
    if args.chunk is not None:
        count(args.chunk, "--chunk", 1, 10**7)
    if args.workers is not None:
        count(args.workers, "--workers", 1, 4096)
    given = [o for o, v in (("--workers", args.workers is not None), ("--scheduler", args.scheduler),
                            ("--in-process", args.in_process)) if v]
    if len(given) > 1:
        raise UsageError(f"{given[1]}: give one of --workers, --scheduler and --in-process")
    if args.connect_timeout is not None:
        if not args.scheduler:
            raise UsageError("--connect-timeout: the wait for --scheduler, and none is given")
        if not (np.isfinite(args.connect_timeout) and args.connect_timeout > 0):
            raise UsageError(f"--connect-timeout: must be a positive number of seconds, got {args.connect_timeout}")
    return np.linspace(lo, hi, args.steps)


def _start(args, info, progress):
    progress.start = time.perf_counter()  # the bar's clock from the first chunk on, not the cluster's start
    if args.quiet:
        return
    where = info.where + (f", dashboard {info.dashboard}" if info.dashboard else "")
    print(f"sweep {info.store}: {info.n_chunks} chunks ({info.done_before} done already), {where}",
          file=sys.stderr)


def cmd_sweep(args):
    import contextlib


    speeds = _checked(args)
    vary, sample = _parse(args)
    if args.scheduler:
        where = contextlib.nullcontext(args.scheduler)
    elif args.in_process:
        where = contextlib.nullcontext(None)
    else:
        where = local_client(args.workers or os.cpu_count() or 1)
    progress = Progress("sweep", args.quiet, force=args.force)
    with where as client:
        info = run_sweep(args.case, vary, speeds, args.store, sample=sample, samples=args.samples,
                         seed=args.seed or 0,
                         client=client, method=args.method, what=args.what, normalized=args.normalized,
                         chunk=args.chunk, resume=args.resume, overrides=args.overrides,
                         progress=progress,
                         connect_timeout=args.connect_timeout if args.connect_timeout is not None else 10.0,
                         on_start=lambda info: _start(args, info, progress))
    return _report(args, info)


def _report(args, info):
    ds = open_sweep(args.store)
    res = monte_carlo(ds) if args.samples else chart(ds)
    if args.plot:
        save_figure(res.plot(), args.plot)
    if args.json:  # what was computed, not how long it took: the same sweep prints the same JSON
        run = {"chunks": info.n_chunks, "done_before": info.done_before, "computed": info.computed,
               "points": info.points, "where": info.where}
        summary = res.to_dict()
        if not args.samples and "onset_speed" in ds:
            summary["onset_speed"] = ds["onset_speed"].values
        print_json({"run": run, "summary": summary})
        return 0
    unstable = int((ds["unstable"] == 1).sum())
    total = int(np.prod(ds["unstable"].shape))
    print(f"{info.store}: {info.n_chunks} chunks ({info.done_before} were done, {info.computed} computed "
          f"{info.where} in {info.seconds:.1f} s), method {ds.attrs['method']}; unstable at {unstable} of {total} "
          "points")
    if args.samples:
        p = res.probability.max(axis=1)
        print("max P(unstable) over speed: " + ", ".join(f"{x:.3f}" + (f" ({lab})" if lab else "")
                                                          for x, lab in zip(p, res.labels)))
    return 0
