"""Subcommand ``floquet``: monodromy matrix and characteristic multipliers at one speed."""

from __future__ import annotations

import math

import numpy as np

from anisorotor.cli import UsageError
from anisorotor.cli.common import (check_no_reduce, check_out_path, check_plot_path, check_table_range, finite_speed,
                                   options_named, print_json, reduced_states, rotor_from_args, write_outputs)
from anisorotor.analysis.floquet import floquet
from anisorotor.equations.reduction import REDUCE_ABOVE

#: multipliers printed (the largest); all of them where there are at most twice as many
SHOWN = 24


def register(sub, common):
    p = sub.add_parser("floquet", parents=[common],
                       help="Floquet multipliers of a (periodic) rotor at one speed")
    p.add_argument("case")
    p.add_argument("--speed", type=float, required=True, help="Omega in rad/s (> 0)")
    p.add_argument("--frame", choices=["rotating", "fixed"], default=None,
                   help="frame of the equations (default: the time-invariant one, if any; else rotating)")
    p.add_argument("--steps", type=int, default=None, help="Magnus steps per period (default: automatic)")
    p.add_argument("--accuracy", type=float, default=None,
                   help="requested accuracy of the multipliers (default 1e-8): it chooses the steps, unless --steps "
                        "does, and the basis of a reduced model")
    p.add_argument("--tol", type=float, default=1e-6, help="tolerance on the spectral radius")
    p.add_argument("--no-reduce", dest="reduce", action="store_false", default=None,
                   help="no modal reduction (default: above 100 states, with error control)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", help="multipliers in the complex plane (.png, .svg, .pdf)")
    p.add_argument("--out", help="write the result (.nc or .csv)")
    p.set_defaults(func=cmd_floquet)


def cmd_floquet(args):
    if not math.isfinite(args.speed) or args.speed <= 0:
        raise UsageError(f"--speed: Floquet analysis needs a finite speed > 0 rad/s, got {args.speed}")
    finite_speed(args.speed, "--speed")  # and not beyond any rotor's
    if args.steps is not None and args.steps < 2:
        raise UsageError(f"--steps: need at least 2 steps per period, got {args.steps}")
    if args.accuracy is not None and not (math.isfinite(args.accuracy) and args.accuracy > 0):
        raise UsageError(f"--accuracy: must be a positive number, got {args.accuracy}")
    if not (math.isfinite(args.tol) and args.tol >= 0):
        raise UsageError(f"--tol: must be a finite number >= 0, got {args.tol}")
    check_plot_path(args.plot)
    check_out_path(args.out)
    rotor = rotor_from_args(args)
    check_table_range(rotor, args.speed, args.speed, "--speed")
    check_no_reduce(args, rotor)
    if args.accuracy is not None and args.steps is not None and (
            args.reduce is False or reduced_states(rotor) <= REDUCE_ABOVE):
        raise UsageError("--accuracy: --steps fixes the steps and the model is not reduced, so nothing is left for "
                         "an accuracy to choose; give one of them")
    accuracy = args.accuracy if args.accuracy is not None else 1e-8
    try:
        with options_named({"steps": "--steps", "accuracy": "--accuracy", "tol": "--tol", "speed": "--speed",
                            "frame": "--frame", "reduce": "--no-reduce"}):
            res = floquet(rotor, args.speed, frame=args.frame, steps=args.steps, accuracy=accuracy,
                          tol=args.tol, reduce=args.reduce)
    except np.linalg.LinAlgError:  # the transition matrices overflowed: too long a step for the equations
        if args.steps is None:
            raise
        raise UsageError(f"--steps: {args.steps} steps per period are too few at {args.speed:g} rad/s: the monodromy "
                         "matrix (or the one of half as many steps that checks it) leaves the floating-point range; "
                         "give more, or leave --steps out") from None
    write_outputs(res, args)
    if args.json:
        print_json(res.to_dict())
        return 0
    turn = "2 pi" if res.period * res.speed > 4.0 else "pi"  # 2 pi with a breathing crack
    print(f"speed {res.speed:g} rad/s, period T = {turn}/Omega = {res.period:.6g} s, {res.frame} frame, "
          f"{res.steps} steps per period")
    print("  k   Re(mu)          Im(mu)          |mu|           Re(lambda) [1/s]  Im(lambda) [rad/s]")
    shown = len(res.multipliers) if len(res.multipliers) <= 2 * SHOWN else SHOWN
    for k, (m, lam) in enumerate(zip(res.multipliers[:shown], res.exponents[:shown])):
        print(f"{k + 1:3d}   {m.real:+.9f}  {m.imag:+.9f}  {abs(m):.9f}  {lam.real:+16.6g}  {lam.imag:+16.6g}")
    if shown < len(res.multipliers):
        print(f"  ... {len(res.multipliers) - shown} more, of smaller modulus (--json or --out: all)")
    print(f"spectral radius {res.spectral_radius:.9f}: {res.classification} (tolerance {res.tolerance:g})")
    if res.basis_size is not None:
        print(f"reduced: {res.basis_size} coordinates (modes and static vectors) of {len(res.multipliers) // 2}, "
              f"the rest estimated one mode at a time; estimated error of the spectral radius "
              f"{res.reduction_estimate:.1e} (--no-reduce: none)")
    if res.error_estimate is not None:
        print(f"accuracy: multipliers change by {res.halving_change:.2e} with half the steps "
              f"(estimated error {res.error_estimate:.1e}); Liouville |det Psi - exp(int tr A)| "
              f"relative {res.liouville_error:.1e}")
    return 0
