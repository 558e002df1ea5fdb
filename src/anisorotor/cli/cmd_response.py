"""Subcommands of the periodic steady state: ``response`` (linear, by harmonic balance) and ``orbit-branch``
(the nonlinear periodic orbits of a rotor with stator contacts, continued over speed through their folds).
"""

from __future__ import annotations

import numpy as np

from anisorotor.cli import QUIET, UsageError
from anisorotor.cli.common import (check_out_path, check_plot_path, count, finite_speed, print_json, rotor_from_args,
                                   save_figure)
from anisorotor.analysis.periodic_orbits import HARMONICS, orbit_branch
from anisorotor.analysis.response import steady_state
from anisorotor.cli.common import check_no_reduce, check_table_range, options_named, write_dataset
from anisorotor.numerics.progress import Progress

KINDS = ("bode", "polar", "orbit")


def register(sub, common):
    p = sub.add_parser("response", parents=[common, QUIET],
                       help="periodic steady state of the disks (unbalance, gravity): harmonics in z and y")
    p.add_argument("case")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--speed", type=float, help="one speed, rad/s (> 0)")
    g.add_argument("--from", dest="lo", type=float, help="sweep from this speed, rad/s (> 0; with --to)")
    p.add_argument("--to", dest="hi", type=float, help="sweep to this speed, rad/s")
    p.add_argument("--steps", type=int, default=None, help="speeds of the sweep (default 101)")
    p.add_argument("--orders", type=int, default=3, help="fixed-frame orders reported, 0..N (default 3)")
    p.add_argument("--harmonics", type=int, default=None,
                   help="harmonic-balance truncation H in the rotating frame (default: doubled until converged)")
    p.add_argument("--no-gravity", action="store_true", help="unbalance only")
    p.add_argument("--no-unbalance", action="store_true", help="gravity only (a crack's or a shaft's own 2x, 3x)")
    p.add_argument("--no-reduce", dest="reduce", action="store_false", default=None,
                   help="the stability check and the harmonic balance on the full equations (default: above 100 "
                        "states on modal bases with their error estimates, the balance checked on the full "
                        "equations at a few speeds)")
    p.add_argument("--accuracy", type=float, default=None,
                   help="a reduced harmonic balance's accuracy: the change of the disk coefficients from the next "
                        "smaller bases, relative to the largest (default 1e-6)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--out", help="write the harmonics (.nc or .csv)")
    p.add_argument("--plot", help="figure (.png, .svg, .pdf): Bode over a sweep, the orbit at one speed")
    p.add_argument("--kind", choices=KINDS, default=None, help="what --plot draws (default: bode; orbit at one speed)")
    p.add_argument("--node", type=int, default=None, help="the disk node --plot draws (default: the first)")
    p.set_defaults(func=cmd_response)

    p = sub.add_parser("orbit-branch", parents=[common, QUIET],
                       help="nonlinear periodic orbits over speed (stator contacts): harmonic balance through the "
                            "folds, Floquet stability of each")
    p.add_argument("case")
    p.add_argument("--from", dest="lo", type=float, required=True, help="first speed, rad/s (> 0)")
    p.add_argument("--to", dest="hi", type=float, required=True, help="speed the branch runs towards, rad/s")
    p.add_argument("--harmonics", type=int, default=HARMONICS,
                   help=f"harmonics of the speed in the rotating frame (default {HARMONICS})")
    p.add_argument("--max-points", type=int, default=400, help="most orbits on the branch (default 400)")
    p.add_argument("--json", action="store_true", help="print the branch: speeds, peaks, stability, folds")
    p.add_argument("--out", help="write the branch (.nc or .csv)")
    p.add_argument("--plot", help="peak amplitude against speed, unstable dashed, folds marked (.png, .svg, .pdf)")
    p.add_argument("--node", type=int, default=None, help="the disk node --plot draws (default: the first)")
    p.set_defaults(func=cmd_orbit_branch)


def _speeds(args) -> np.ndarray:
    if args.speed is not None:
        if args.hi is not None or args.steps is not None:
            raise UsageError("--speed: give one speed or a sweep (--from, --to, --steps), not both")
        return np.array([finite_speed(args.speed, "--speed", positive=True)])
    if args.hi is None:
        raise UsageError("--to: a sweep needs --from and --to")
    lo = finite_speed(args.lo, "--from", positive=True)
    hi = finite_speed(args.hi, "--to", positive=True)
    if not lo < hi:
        raise UsageError(f"--from/--to: need from < to, got {lo} and {hi}")
    return np.linspace(lo, hi, count(args.steps if args.steps is not None else 101, "--steps", 2, 100_000))


def cmd_response(args):
    speeds = _speeds(args)
    count(args.orders, "--orders", 0, 64)
    if args.harmonics is not None:
        count(args.harmonics, "--harmonics", 1, 512)
    check_plot_path(args.plot)
    check_out_path(args.out)
    if (args.kind or args.node is not None) and not args.plot:
        raise UsageError(f"{'--kind' if args.kind else '--node'}: says what --plot draws; give --plot")
    if args.no_gravity and args.no_unbalance:
        raise UsageError("--no-unbalance: with --no-gravity nothing loads the rotor (the response is zero)")
    rotor = rotor_from_args(args)
    check_table_range(rotor, speeds[0], speeds[-1], "--speed" if args.speed is not None else "--from/--to")
    check_no_reduce(args, rotor)
    if args.node is not None and args.node not in [d.node for d in rotor.disks]:
        raise UsageError(f"--node: no disk at node {args.node} (disks at {[d.node for d in rotor.disks]})")
    with options_named({"orders": "--orders", "harmonics": "--harmonics", "reduce": "--no-reduce",
                        "unbalance": "--no-unbalance", "gravity": "--no-gravity", "accuracy": "--accuracy"}):
        res = steady_state(rotor, speeds, orders=args.orders, harmonics=args.harmonics, gravity=not args.no_gravity,
                           unbalance=not args.no_unbalance,
                           progress=Progress("response", args.quiet, force=args.force), reduce=args.reduce,
                           accuracy=args.accuracy)
    if args.plot:
        save_figure(res.plot(kind=args.kind, node=args.node), args.plot)
    if args.out:
        write_dataset(res.to_xarray(), args.out)
    if args.json:
        print_json(res.to_dict())
        return 0
    _print(res)
    return 0


def _print(res):
    if res.speeds.size == 1:
        w = res.speeds[0]
        if not res.stable[0]:
            print(f"speed {w:g} rad/s: UNSTABLE (spectral radius {res.spectral_radius[0]:.6g}): the motion grows, "
                  "there is no steady state")
            return
        print(f"speed {w:g} rad/s: stable (spectral radius {res.spectral_radius[0]:.6g}); harmonic balance with "
              f"H = {res.harmonics[0]} (change from H/2: {res.convergence[0]:.1e})")
        _print_basis(res)
        for d in res.at(0)["disks"]:
            print(f"disk at node {d['node']}: peak radial amplitude {d['peak']:.6g} m")
            print("  order   z amplitude [m]  z phase [rad]   y amplitude [m]  y phase [rad]")
            for h in d["harmonics"]:
                (az, pz), (ay, py) = h["z"], h["y"]
                print(f"  {h['order']:5d}   {az:15.6e}  {pz:+13.6f}   {ay:15.6e}  {py:+13.6f}")
        return
    print(f"{res.speeds.size} speeds from {res.speeds[0]:g} to {res.speeds[-1]:g} rad/s, "
          f"{int((~res.stable).sum())} unstable (no steady state there)")
    _print_basis(res)
    print("speed [rad/s]  " + "  ".join(f"node {n}: peak [m]   1x z [m]" for n in res.nodes))
    for s, w in enumerate(res.speeds):
        if not res.stable[s]:
            print(f"{w:13.6g}  unstable")
            continue
        cells = [f"{res.peak[s, d]:15.6e} {2 * abs(res.z[s, d, 1]) if res.z.shape[-1] > 1 else 0.0:11.4e}"
                 for d in range(len(res.nodes))]
        print(f"{w:13.6g}  " + "  ".join(cells))


def _print_basis(res):
    if res.basis is not None and np.any(res.basis > 0):
        print(f"stability check reduced: {int(res.basis.min())}..{int(res.basis.max())} coordinates, spectral radius "
              f"estimated error {np.nanmax(res.reduction_estimate):.1e} (--no-reduce: none)")
    bb, est, chk = res.balance_basis, res.balance_estimate, res.balance_check
    if bb is not None and est is not None and chk is not None and np.any(bb > 0):
        on = bb > 0
        checked = np.isfinite(chk)
        print(f"harmonic balance reduced: {int(bb[on].min())}..{int(bb[on].max())} coordinates, disk coefficients "
              f"estimated error {np.nanmax(est):.1e} of the largest"
              + (f", checked on the full equations at {int(checked.sum())} speeds: within {np.max(chk[checked]):.1e}"
                 if checked.any() else "") + " (--no-reduce: none)")


def cmd_orbit_branch(args):
    lo = finite_speed(args.lo, "--from", positive=True)
    hi = finite_speed(args.hi, "--to", positive=True)
    if not lo < hi:
        raise UsageError(f"--from/--to: need from < to, got {lo} and {hi}")
    count(args.harmonics, "--harmonics", 1, 256)
    count(args.max_points, "--max-points", 2, 100_000)
    check_plot_path(args.plot)
    check_out_path(args.out)
    rotor = rotor_from_args(args)
    if not rotor.contacts:
        raise UsageError(f"{args.case}: no stator contacts ([[contacts]]): its steady state is linear, "
                         "'anisorotor response'")
    disks = [d.node for d in rotor.disks]
    if args.node is not None and args.node not in disks:
        raise UsageError(f"--node: no disk at node {args.node} (disks at {disks})")
    if args.node is not None and not args.plot:
        raise UsageError("--node: says what --plot draws; give --plot")
    with options_named({"harmonics": "--harmonics", "max_points": "--max-points"}):
        branch = orbit_branch(rotor, lo, hi, harmonics=args.harmonics, max_points=args.max_points,
                              progress=Progress("orbit-branch", args.quiet, force=args.force))
    if args.plot:
        save_figure(branch.plot(disk=disks.index(args.node) if args.node is not None else 0), args.plot)
    if args.out:
        write_dataset(branch.to_xarray(), args.out)
    if args.json:
        print_json(branch.to_dict())
        return 0
    w, peak, stable = branch.speeds, branch.peak, branch.stable
    print(f"{len(w)} orbits from {w[0]:.5g} to {w[-1]:.5g} rad/s, {args.harmonics} harmonics; "
          f"{int((~stable).sum())} unstable")
    for i in branch.folds:
        print(f"  fold at {w[i]:.5g} rad/s ({w[i] / 2 / np.pi:.4g} Hz): peak amplitude "
              + ", ".join(f"{a:.4g} m" for a in peak[i]))
    return 0
