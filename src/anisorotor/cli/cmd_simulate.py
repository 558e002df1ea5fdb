"""Subcommands of the time response: simulate, spectral-map, spectrogram, orbit."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from anisorotor.cases.requests import positive as _positive
from anisorotor.cli import QUIET, UsageError
from anisorotor.cli.common import (check_no_reduce, check_out_path, check_plot_path, check_table_range, count,
                                   finite_speed, options_named, print_json, rotor_from_args, save_figure,
                                   write_dataset)
from anisorotor.numerics.progress import Progress
from anisorotor.plotting.time_domain import plot_orbit
from anisorotor.timedomain.simulate import simulate
from anisorotor.timedomain.spectral import spectral_map, spectrogram

LIMIT_HELP = ("radial amplitude sqrt(y^2+z^2) of any disk, in m, at which a run counts as diverged and stops "
              "(default: each disk's safety-bearing clearance from the case, e.g. the test rig's 1.5e-3; "
              "1 m, numerical growth, for a disk without one)")


def register(sub, common):
    p = sub.add_parser("simulate", parents=[common, QUIET],
                       help="forced response in time (constant speed, run-up, torque)")
    p.add_argument("case")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--speed", type=float, help="constant speed, rad/s")
    g.add_argument("--accelerate", type=float, metavar="ALPHA", help="constant angular acceleration, rad/s^2")
    g.add_argument("--torque", type=float, metavar="T", help="constant driving torque T_a, N m (speed is a state)")
    p.add_argument("--from", dest="lo", type=float, default=None,
                   help="start speed, rad/s, with --accelerate or --torque (default 0)")
    p.add_argument("--to", dest="hi", type=float, help="stop speed, rad/s (required with --accelerate "
                   "unless --duration is given; optional with --torque)")
    p.add_argument("--duration", type=float, help="seconds (required for --speed and --torque)")
    p.add_argument("--limit", type=float, default=None, help=LIMIT_HELP)
    p.add_argument("--method", choices=["rk4", "dopri5", "newmark"], default=None,
                   help="fixed-step RK4 (the seed's), adaptive Dormand-Prince 5(4), or Newmark's average acceleration "
                        "on the full sparse equations, its steps doubled until the disk histories change by at most "
                        "--accuracy (default: newmark above 100 states where it applies, else rk4)")
    p.add_argument("--dt", type=float,
                   help="RK4 step in s (default: 1/40 of the shortest natural period); dopri5's first step")
    p.add_argument("--rtol", type=float, default=None, help="dopri5 relative tolerance (default 1e-8)")
    p.add_argument("--no-gravity", action="store_true")
    p.add_argument("--no-reduce", dest="reduce", action="store_false", default=None,
                   help="integrate the full equations by rk4 (default above 100 states: newmark where it applies, "
                        "else rk4 on a modal basis grown until the disk histories change by at most --accuracy "
                        "from the next smaller basis)")
    p.add_argument("--accuracy", type=float, default=None,
                   help="relative accuracy of a newmark or reduced run's disk histories (default 1e-3)")
    p.add_argument("--out", help="write the time histories (.nc or .csv)")
    p.add_argument("--plot", help="time history with the speed on a second axis (.png, .svg, .pdf)")
    p.add_argument("--contact-gap", type=float, default=None, metavar="S",
                   help="seconds apart after which a stator contact's next touch starts a new contact interval "
                        "(default 0.1; only for a case with [[contacts]])")
    p.add_argument("--json", action="store_true", help="print a JSON summary (peaks, divergence, contact intervals)")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("spectral-map", parents=[common, QUIET],
                       help="steady-state spectra over a speed range (waterfall)")
    p.add_argument("case")
    p.add_argument("--from", dest="lo", type=float, required=True, help="rad/s (Hz with --hz)")
    p.add_argument("--to", dest="hi", type=float, required=True, help="rad/s (Hz with --hz)")
    p.add_argument("--steps", type=int, default=40, help="number of speeds (default 40)")
    p.add_argument("--hz", action="store_true", help="--from/--to in Hz")
    p.add_argument("--revolutions", type=int, default=48, help="revolutions per speed (default 48; 1/4 dropped)")
    p.add_argument("--disk", type=int, default=-1, help="disk index to plot (default the last)")
    p.add_argument("--plot", help="waterfall figure (.png, .svg, .pdf); the components plot goes beside it")
    p.add_argument("--out", help="write the spectra (.nc or .csv)")
    p.add_argument("--json", action="store_true", help="print the Omega and 2 Omega peak speeds")
    p.set_defaults(func=cmd_spectral_map)

    p = sub.add_parser("spectrogram", parents=[common, QUIET], help="spectrogram of a run-up at constant acceleration")
    p.add_argument("case")
    p.add_argument("--accelerate", type=float, required=True, metavar="ALPHA", help="rad/s^2")
    p.add_argument("--from", dest="lo", type=float, default=0.0, help="rad/s")
    p.add_argument("--to", dest="hi", type=float, required=True, help="rad/s")
    p.add_argument("--limit", type=float, default=None, help=LIMIT_HELP)
    p.add_argument("--disk", type=int, default=-1, help="disk index (default the last)")
    p.add_argument("--window", type=float, help="window length in s (default 1/60 of the run)")
    p.add_argument("--fmax", type=float, help="highest frequency shown, Hz")
    p.add_argument("--plot", help="figure (.png, .svg, .pdf)")
    p.add_argument("--out", help="write the spectrogram (.nc or .csv)")
    p.set_defaults(func=cmd_spectrogram)

    p = sub.add_parser("orbit", parents=[common, QUIET], help="orbits of the disks at a constant speed")
    p.add_argument("case")
    p.add_argument("--speed", type=float, required=True, help="rad/s")
    p.add_argument("--revolutions", type=float, default=20.0, help="revolutions simulated (default 20)")
    p.add_argument("--show", type=float, default=None, help="with --plot: the last revolutions drawn (default 3)")
    p.add_argument("--limit", type=float, default=None, help=LIMIT_HELP)
    p.add_argument("--plot", help="figure (.png, .svg, .pdf)")
    p.add_argument("--out", help="write the time histories (.nc or .csv)")
    p.set_defaults(func=cmd_orbit)


#: the command-line option of each keyword of :func:`anisorotor.simulate` that it may refuse
SIMULATE_OPTIONS = {"dt": "--dt", "accuracy": "--accuracy", "rtol": "--rtol", "limit": "--limit",
                    "duration": "--duration", "method": "--method", "reduce": "--no-reduce", "speed": "--speed",
                    "accel": "--accelerate", "torque": "--torque", "start_speed": "--from", "stop_speed": "--to",
                    "contact_gap": "--contact-gap"}


def _contact_gap(args, rotor) -> dict:
    """``--contact-gap`` as simulate's keyword, for a case with stator contacts only."""
    if args.contact_gap is None:
        return {}
    _positive(args.contact_gap, "--contact-gap")
    if not rotor.contacts:
        raise UsageError("--contact-gap: only for a case with stator contacts ([[contacts]])")
    return {"contact_gap": args.contact_gap}


def _print_contacts(spans, contacts) -> None:
    """One line per stator contact: how often it touched, over which speeds, its largest force."""
    for c in contacts:
        mine = [s for s in spans if s.node == c.node]
        if not mine:
            print(f"  contact at node {c.node}: never touched (clearance {c.clearance:g} m)")
            continue
        lo, hi = min(s.start_speed for s in mine), max(s.end_speed for s in mine)
        print(f"  contact at node {c.node}: {sum(s.touches for s in mine)} touches in {len(mine)} intervals between "
              f"{lo:.5g} and {hi:.5g} rad/s ({lo / 2 / np.pi:.4g}-{hi / 2 / np.pi:.4g} Hz), deepest "
              f"{max(s.max_penetration for s in mine):.3g} m, largest force {max(s.max_force for s in mine):.4g} N")


def _progress(args, label):
    return Progress(label, quiet=args.quiet, force=args.force)


def cmd_simulate(args):
    check_plot_path(args.plot)
    check_out_path(args.out)
    if args.limit is not None:
        _positive(args.limit, "--limit")
    if args.dt is not None:
        _positive(args.dt, "--dt")
    if args.duration is not None:
        _positive(args.duration, "--duration")
    if args.rtol is not None:
        if args.method != "dopri5":
            raise UsageError("--rtol: only with --method dopri5 (RK4 takes a fixed step, --dt)")
        _positive(args.rtol, "--rtol")
    lo = finite_speed(args.lo if args.lo is not None else 0.0, "--from")
    if args.accuracy is not None:
        _positive(args.accuracy, "--accuracy")
        if args.reduce is False and args.method != "newmark":
            raise UsageError("--accuracy: the accuracy of a newmark or reduced run; --no-reduce integrates the full "
                             "equations by rk4")
    kw = dict(method=args.method, dt=args.dt, limit=args.limit, rtol=args.rtol, gravity=not args.no_gravity,
              progress=_progress(args, "simulate"), reduce=args.reduce, accuracy=args.accuracy)
    if args.speed is not None:
        finite_speed(args.speed, "--speed")
        if args.duration is None:
            raise UsageError("--duration: needed with --speed")
        if args.hi is not None:
            raise UsageError("--to: only with --accelerate or --torque")
        if args.lo is not None:
            raise UsageError("--from: only with --accelerate or --torque (--speed is the one speed of the run)")
        kw.update(speed=args.speed, duration=args.duration)
    elif args.accelerate is not None:
        if not math.isfinite(args.accelerate) or args.accelerate == 0:
            raise UsageError(f"--accelerate: must be a finite non-zero rate, got {args.accelerate}")
        if args.hi is None and args.duration is None:
            raise UsageError("--to: give the stop speed (or --duration)")
        if args.hi is not None:
            hi = finite_speed(args.hi, "--to")
            if (hi - lo) * args.accelerate <= 0:
                raise UsageError(f"--to: a run at {args.accelerate} rad/s^2 from {lo} never reaches {hi}")
        kw.update(accel=args.accelerate, start_speed=lo, stop_speed=args.hi, duration=args.duration)
    else:
        if not (math.isfinite(args.torque) and abs(args.torque) <= 1e30):
            raise UsageError(f"--torque: must be finite and at most 1e30 N m in magnitude, got {args.torque}")
        if args.duration is None:
            raise UsageError("--duration: needed with --torque")
        if args.hi is not None:
            finite_speed(args.hi, "--to")
        kw.update(torque=args.torque, start_speed=lo, stop_speed=args.hi, duration=args.duration)
    rotor = rotor_from_args(args)
    kw.update(_contact_gap(args, rotor))
    if args.speed is not None:
        check_table_range(rotor, args.speed, args.speed, "--speed")
    elif args.hi is not None:
        check_table_range(rotor, lo, args.hi, "--from/--to")
    check_no_reduce(args, rotor)
    with options_named(SIMULATE_OPTIONS):  # the library names its keyword: the option is what the user gave
        res = simulate(rotor, **kw)
    if args.out:
        write_dataset(res.to_xarray(), args.out)
    if args.plot:
        save_figure(res.plot(), args.plot)
    summary = res.to_dict()
    if args.json:
        print_json(summary)
    else:
        print(f"{res.mode}: {summary['status']} at t = {summary['end_time']:.4g} s, "
              f"speed {summary['end_speed']:.5g} rad/s ({summary['end_speed'] / 2 / np.pi:.4g} Hz)")
        for node, a, w in zip(res.disk_nodes, summary["peak_amplitude"], summary["peak_speed"]):
            print(f"  disk at node {node}: peak radial amplitude {a:.4g} m at {w:.5g} rad/s")
        if summary["diverged"]:
            why = f"passed {res.limit:g} m" if summary["status"] == "diverged" else \
                "the state left the floating-point range"
            print(f"  diverged: {why} at {summary['diverged_at_speed']:.5g} rad/s")
        _print_contacts(res.contacts[0] if res.contacts else [], rotor.contacts)
        if res.steps is not None:
            print(f"  newmark: {summary['steps']} steps; the disk histories change by {summary['step_estimate']:.2e} "
                  "(relative) from half as many")
        if res.basis:
            print(f"  reduced: {res.basis} coordinates; the disk histories change by "
                  f"{summary['reduction_estimate']:.2e} (relative) from the next smaller basis (--no-reduce: none)")


def _speeds(args):
    lo, hi = finite_speed(args.lo, "--from", positive=True), finite_speed(args.hi, "--to")
    if not lo < hi:
        raise UsageError(f"--from/--to: need from < to, got {lo} and {hi}")
    count(args.steps, "--steps", 2, 10_000)
    sp = np.linspace(lo, hi, args.steps)
    return sp * 2 * np.pi if args.hz else sp


def _disk(args, n):
    if not -n <= args.disk < n:
        raise UsageError(f"--disk: the case has {n} disk(s), got {args.disk}")
    return args.disk % n


def cmd_spectral_map(args):
    check_plot_path(args.plot)
    check_out_path(args.out)
    count(args.revolutions, "--revolutions", 8, 100_000)
    speeds = _speeds(args)
    rotor = rotor_from_args(args)
    check_table_range(rotor, speeds[0], speeds[-1], "--from/--to")
    d = _disk(args, len(rotor.disks))
    with options_named({"duration": "--revolutions", "revolutions": "--revolutions", "speeds": "--from/--to"}):
        smap = spectral_map(rotor, speeds, revolutions=args.revolutions, progress=_progress(args, "spectral map"))
    if args.out:
        write_dataset(smap.to_xarray(), args.out)
    if args.plot:
        save_figure(smap.plot(disk=d), args.plot)
        p = Path(args.plot)
        save_figure(smap.plot_components(disk=d), p.with_name(p.stem + "-components" + p.suffix))
    out = smap.to_dict(d)
    if args.json:
        print_json(out)
    else:
        print(f"spectral map of disk at node {out['disk_node']}: {len(speeds)} speeds; {smap.rule}")
        print("  2 Omega peaks [Hz]: " + ", ".join(f"{f:.4g}" for f in out["order2_peaks_hz"]))
        print("  Omega peaks [Hz]: " + ", ".join(f"{f:.4g}" for f in out["order1_peaks_hz"]))
        if out["diverged_speeds"]:
            print(f"  diverged (unstable) at {len(out['diverged_speeds'])} speed(s)")


def cmd_spectrogram(args):
    from anisorotor.timedomain.simulate import simulate

    check_plot_path(args.plot)
    check_out_path(args.out)
    if args.limit is not None:
        _positive(args.limit, "--limit")
    lo, hi = finite_speed(args.lo, "--from"), finite_speed(args.hi, "--to")
    if not math.isfinite(args.accelerate) or (hi - lo) * args.accelerate <= 0:
        raise UsageError(f"--accelerate: a run at {args.accelerate} rad/s^2 from {lo} never reaches {hi}")
    if args.window is not None:
        _positive(args.window, "--window")
    if args.fmax is not None:
        _positive(args.fmax, "--fmax")
    rotor = rotor_from_args(args)
    check_table_range(rotor, lo, hi, "--from/--to")
    d = _disk(args, len(rotor.disks))
    with options_named({"run": "--accelerate", "duration": "--accelerate", "limit": "--limit",
                        "window_s": "--window", "fmax": "--fmax", "window": "--window"}):
        res = simulate(rotor, accel=args.accelerate, start_speed=lo, stop_speed=hi, limit=args.limit,
                       progress=_progress(args, "run-up"))
        sg = spectrogram(res, disk=d, window_s=args.window, fmax=args.fmax)
    if args.out:
        write_dataset(sg.to_xarray(), args.out)
    if args.plot:
        save_figure(sg.plot(fmax=args.fmax), args.plot)
    print(f"run-up {res.status[0]} at {res.end_speed[0]:.5g} rad/s; spectrogram {sg.amplitude.shape[0]} "
          f"frequencies x {sg.amplitude.shape[1]} windows of {sg.nperseg} samples")


def cmd_orbit(args):
    from anisorotor.timedomain.simulate import simulate

    check_plot_path(args.plot)
    check_out_path(args.out)
    w = finite_speed(args.speed, "--speed", positive=True)
    _positive(args.revolutions, "--revolutions")
    if args.show is not None:
        _positive(args.show, "--show")
        if not args.plot:
            raise UsageError("--show: the revolutions --plot draws; give --plot")
        if args.show > args.revolutions:
            raise UsageError(f"--show: draws the last of the {args.revolutions:g} revolutions simulated "
                             f"(--revolutions), got {args.show:g}")
    rotor = rotor_from_args(args)
    check_table_range(rotor, w, w, "--speed")
    with options_named({"duration": "--revolutions", "speed": "--speed", "limit": "--limit"}):
        res = simulate(rotor, speed=w, duration=args.revolutions * 2 * np.pi / w, limit=args.limit,
                       progress=_progress(args, "orbit"))
    if args.out:
        write_dataset(res.to_xarray(), args.out)
    if args.plot:
        save_figure(plot_orbit(res, revolutions=args.show if args.show is not None else min(3.0, args.revolutions)),
                    args.plot)
    for node, a in zip(res.disk_nodes, res.peak_amplitude[0]):
        print(f"disk at node {node}: largest radial amplitude {a:.4g} m ({res.status[0]})")
