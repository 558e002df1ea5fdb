"""``anisorotor reproduce``: the reproduction report; ``anisorotor draw``: a sketch of the rotor."""

from __future__ import annotations

import sys
import time

from anisorotor.cli import QUIET
from anisorotor.cli.common import check_plot_path, check_writable, rotor_from_args, save_figure
from anisorotor.numerics.progress import Progress
from anisorotor.plotting.modal import plot_rotor


def register(sub, common):
    # not the common options: the report recomputes the seed's own cases, so --set has nothing to act on
    p = sub.add_parser("reproduce", parents=[QUIET], help="recompute the seed's tables and figures into DIR/index.html")
    p.add_argument("--out", default="report", help="output folder (default: report)")
    p.add_argument("--quick", action="store_true", help="coarse grids: under a minute")
    p.set_defaults(func=cmd_reproduce)

    p = sub.add_parser("draw", parents=[common], help="sketch of the rotor: elements, orientations, disks, bearings")
    p.add_argument("case")
    p.add_argument("--plot", required=True, help="figure file (.png, .svg, .pdf)")
    p.set_defaults(func=cmd_draw)


def cmd_reproduce(args):
    """Build the report; exit status 1, with one line on stderr naming them, when sections failed."""
    check_writable(args.out, "--out", folder=True)
    # loaded when the command runs, on purpose: every section of the report, which no other command needs
    from anisorotor.report.build import SectionsFailed, build_report

    t0 = time.perf_counter()
    try:
        index = build_report(args.out, quick=args.quick, progress=Progress("reproduce", args.quiet,
                                                                                 force=args.force))
    except SectionsFailed as exc:
        print(f"wrote {exc.index} in {time.perf_counter() - t0:.1f} s")
        print(f"anisorotor: error: reproduce: {exc}", file=sys.stderr)
        return 1
    print(f"wrote {index} in {time.perf_counter() - t0:.1f} s")
    return 0


def cmd_draw(args):
    check_plot_path(args.plot)
    save_figure(plot_rotor(rotor_from_args(args)), args.plot)
    print(f"wrote {args.plot}")
