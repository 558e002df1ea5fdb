"""``anisorotor import-ross FILE --out CASE.toml``: a rotor saved by ROSS as an anisorotor case."""

from __future__ import annotations

import math
import sys

from anisorotor.cli import UsageError
from anisorotor.cli.common import check_writable, options_named
from anisorotor.cases.files import dumps_case
from anisorotor.cases.ross import RTOL, import_ross


def register(sub, common):
    p = sub.add_parser("import-ross", help="write a rotor saved by ROSS (Rotor.save, .toml) as an anisorotor case")
    p.add_argument("file", help="the ROSS rotor file (ROSS 2.3 or 3.1)")
    p.add_argument("--out", help="the case file to write (.toml; default: print it)")
    p.add_argument("--speed", type=float, default=None,
                   help="freeze every bearing and seal coefficient at this speed (rad/s), as ROSS evaluates it")
    p.add_argument("--resample", type=int, default=None,
                   help="points added per interval of a coefficient table that ROSS interpolates non-linearly, "
                        "instead of as many as --rtol needs")
    p.add_argument("--rtol", type=float, default=None,
                   help="the written tables follow ROSS's curves to this fraction of each bearing's largest "
                        f"stiffness (damping) coefficient (default {RTOL:g}); points are added where needed")
    p.set_defaults(func=cmd_import_ross)


def cmd_import_ross(args):
    if args.speed is not None and not math.isfinite(args.speed):
        raise UsageError(f"--speed: must be a finite number, got {args.speed}")
    if args.resample is not None and args.resample < 0:
        raise UsageError(f"--resample: must not be negative, got {args.resample}")
    if args.rtol is not None and not (math.isfinite(args.rtol) and 0 < args.rtol < 1):
        raise UsageError(f"--rtol: must be between 0 and 1, got {args.rtol}")
    if args.rtol is not None and args.resample is not None:
        raise UsageError("--rtol: the tables are resampled either by a number of points (--resample) or to a "
                         "tolerance (--rtol), not both")
    if args.speed is not None and (args.resample is not None or args.rtol is not None):
        option = "--resample" if args.resample is not None else "--rtol"
        raise UsageError(f"{option}: --speed writes constant coefficients, so there is no table to resample")
    if args.out is not None and not args.out.lower().endswith(".toml"):
        raise UsageError(f"--out: {args.out}: a case file ends in .toml")
    if args.out is not None:
        check_writable(args.out, "--out")
    with options_named({"speed": "--speed"}):  # a speed outside a coefficient table: refused, not extrapolated
        case = import_ross(args.file, args.out, speed=args.speed, resample=args.resample,
                           rtol=RTOL if args.rtol is None else args.rtol)
    if args.out is None:
        sys.stdout.write(dumps_case(case))
    return 0
