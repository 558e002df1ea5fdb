"""``anisorotor import-ross FILE --out CASE.toml``: a rotor saved by ROSS as an anisorotor case."""

from __future__ import annotations

import math
import sys

from anisorotor.cli import UsageError
from anisorotor.cli.common import check_writable
from anisorotor.cases.files import dumps_case
from anisorotor.cases.ross import import_ross


def register(sub, common):
    p = sub.add_parser("import-ross", help="write a rotor saved by ROSS (Rotor.save, .toml) as an anisorotor case")
    p.add_argument("file", help="the ROSS rotor file (ROSS 2.3 or 3.1)")
    p.add_argument("--out", help="the case file to write (.toml; default: print it)")
    p.add_argument("--speed", type=float, default=None,
                   help="freeze every bearing and seal coefficient at this speed (rad/s), as ROSS evaluates it")
    p.add_argument("--resample", type=int, default=None,
                   help="points added per interval of a coefficient table that ROSS interpolates non-linearly "
                        "(default 10; not with --speed, which keeps no table)")
    p.set_defaults(func=cmd_import_ross)


def cmd_import_ross(args):
    if args.speed is not None and not math.isfinite(args.speed):
        raise UsageError(f"--speed: must be a finite number, got {args.speed}")
    if args.resample is not None:
        if args.speed is not None:
            raise UsageError("--resample: resamples the coefficient tables, and --speed freezes them at one speed")
        if args.resample < 0:
            raise UsageError(f"--resample: must not be negative, got {args.resample}")
    resample = args.resample if args.resample is not None else 10
    if args.out is not None and not args.out.lower().endswith(".toml"):
        raise UsageError(f"--out: {args.out}: a case file ends in .toml")
    if args.out is not None:
        check_writable(args.out, "--out")
    if args.speed is not None:  # inside every coefficient table: ROSS's tables are not extrapolated here
        tables = import_ross(args.file, None, resample=0)
        for b in tables.get("bearings", []):
            sp = b.get("speeds")
            if sp and not sp[0] <= args.speed <= sp[-1]:
                raise UsageError(f"--speed: {args.speed:g} rad/s is outside the coefficient table of the bearing at "
                                 f"node {b['node']} ({sp[0]:g} to {sp[-1]:g} rad/s); coefficients are not "
                                 "extrapolated")
    case = import_ross(args.file, args.out, speed=args.speed, resample=resample)
    if args.out is None:
        sys.stdout.write(dumps_case(case))
    return 0
