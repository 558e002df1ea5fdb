"""Subcommands of the rotor model: cases, show, check, modal, stability, campbell, chart."""

from __future__ import annotations

import numpy as np

from anisorotor.analysis.modal import rest_frequency_summary
from anisorotor.cases.requests import check_chart_size, parse_vary
from anisorotor.numerics.progress import Progress
from anisorotor.cases.files import list_cases, load_raw
from anisorotor.cli import QUIET, UsageError
from anisorotor.cli.common import (check_out_path, check_plot_path, count, finite_speed, frequency_list, print_json,
                                   rotor_from_args, save_figure, speed_range, write_dataset, write_outputs)
from anisorotor.analysis.modal import campbell, modal
from anisorotor.cases.files import case_builder, resolve_case
from anisorotor.model.elements import FlexibleBearing
from anisorotor.equations import PeriodicError, equations
from anisorotor.cli.common import check_no_reduce, check_overrides, check_table_range, options_named
from anisorotor.cases.files import CaseError


def register(sub, common):
    p = sub.add_parser("cases", help="list the built-in cases")
    p.set_defaults(func=cmd_cases)

    p = sub.add_parser("show", help="print a built-in case (or a file) as TOML")
    p.add_argument("case")
    p.set_defaults(func=cmd_show)

    p = sub.add_parser("check", parents=[common], help="validate a case and print a summary")
    p.add_argument("case")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("modal", parents=[common], help="natural frequencies, eigenvalues and whirl at a speed")
    p.add_argument("case")
    p.add_argument("--speed", type=float, default=0.0, help="rad/s (default 0)")
    p.add_argument("--frame", choices=["rotating", "fixed"], default=None,
                   help="frame of the equations (default: the time-invariant one, if any; else rotating)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--out", help="write the eigenvalues (.nc or .csv)")
    p.add_argument("--plot", help="mode shapes (.png, .svg, .pdf)")
    _few_modes_options(p, below=False)
    p.set_defaults(func=cmd_modal)

    p = sub.add_parser("stability", parents=[common, QUIET], help="unstable speed intervals in a range")
    p.add_argument("case")
    p.add_argument("--from", dest="lo", type=float, required=True, help="rad/s")
    p.add_argument("--to", dest="hi", type=float, required=True, help="rad/s")
    p.add_argument("--method", choices=["auto", "eigen", "floquet", "hill"], default="auto",
                   help="eigenvalues (time-invariant), Floquet (monodromy) or Hill's method (periodic); auto picks "
                        "by the case")
    p.add_argument("--grid", type=int, default=None,
                   help="scan points before refinement (default: 2001 eigen, 401 Floquet and Hill)")
    p.add_argument("--resolution", type=float, default=None,
                   help="Floquet/Hill: refine where the multipliers change structure down to this width in omega_1 "
                        "(default 1e-3): no wider gap or region is missed")
    p.add_argument("--frame", choices=["rotating", "fixed"], default=None,
                   help="frame of the equations (default: the time-invariant one, if any; else rotating)")
    p.add_argument("--no-reduce", dest="reduce", action="store_false", default=None,
                   help="Floquet and eigenvalue scans: no modal reduction (default: above 100 states, with error "
                        "control)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", help="decay-rate plot (.png, .svg, .pdf)")
    p.add_argument("--out", help="write the scan (.nc or .csv)")
    p.set_defaults(func=cmd_stability)

    p = sub.add_parser("campbell", parents=[common], help="Campbell diagram over a speed range")
    p.add_argument("case")
    p.add_argument("--from", dest="lo", type=float, required=True, help="rad/s")
    p.add_argument("--to", dest="hi", type=float, required=True, help="rad/s")
    p.add_argument("--steps", type=int, default=301)
    p.add_argument("--frame", choices=["rotating", "fixed"], default=None,
                   help="frame of the equations (default: the time-invariant one, if any; else rotating)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--plot", help="figure file (.png, .svg, .pdf)")
    p.add_argument("--out", help="write the data (.nc or .csv)")
    _few_modes_options(p, below=True)
    p.set_defaults(func=cmd_campbell)

    p = sub.add_parser("chart", parents=[common, QUIET], help="stability chart: a case key against speed")
    p.add_argument("case")
    p.add_argument("--vary", required=True, metavar="KEY=START:STOP:N")
    p.add_argument("--from", dest="lo", type=float, required=True,
                   help="speed (rad/s, or Omega/omega_1 with --normalized)")
    p.add_argument("--to", dest="hi", type=float, required=True)
    p.add_argument("--steps", type=int, default=400, help="speed points")
    p.add_argument("--normalized", action="store_true", help="speeds in units of omega_1 at rest")
    p.add_argument("--method", choices=["auto", "eigen", "floquet", "hill"], default="auto")
    p.add_argument("--resolution", type=float, default=None,
                   help="Floquet/Hill: refine each row's cells where the multipliers change structure down to this "
                        "width in omega_1 (default 1e-3)")
    p.add_argument("--no-reduce", dest="reduce", action="store_false", default=None,
                   help="Floquet and eigenvalue charts: no modal reduction of the rows (default: above 100 states, "
                        "with error control)")
    p.add_argument("--plot", help="figure file (.png, .svg, .pdf)")
    p.add_argument("--out", help="write the chart (.nc or .csv)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_chart)


def cmd_cases(args):
    cases = list_cases()
    width = max(len(k) for k in cases)
    for name, desc in cases.items():
        print(f"{name:<{width}}  {desc}")


def cmd_show(args):
    _, text = resolve_case(args.case)
    print(text, end="" if text.endswith("\n") else "\n")


def cmd_check(args):
    rotor = rotor_from_args(args)
    label, raw = load_raw(args.case)
    wn, note = rest_frequency_summary(rotor)
    pos = rotor.node_positions
    if args.json:
        print_json({"name": rotor.name, "elements": len(rotor.elements), "layers": len(rotor.layers),
                    "disks": len(rotor.disks),
                    "bearings": len(rotor.bearings), "total_length": rotor.total_length,
                    "natural_frequencies": wn, **({"note": note} if note else {})})
        return 0
    print(f"{label}: {rotor.name or '(unnamed)'}: valid")
    layers = f" ({len(rotor.layers)} layers over them)" if rotor.layers else ""
    print(f"total length {rotor.total_length:.4g} m, {len(rotor.elements)} elements{layers}, "
          f"{len(rotor.disks)} disks, {len(rotor.bearings)} bearings")
    print("\nelement  from [m]  length [m]  beta [deg]  section      mu_W    I_min [m^4]  I_max [m^4]")
    sec_names = [e["section"] for e in raw.get("elements", [])]
    for k, e in enumerate(rotor.elements):
        lo, hi = e.section.principal_moments
        print(f"{k:7d}  {pos[k]:8.4f}  {e.length:10.4f}  {np.degrees(e.orientation):10.3f}  "
              f"{sec_names[k] if k < len(sec_names) else '':<11s}  {e.section.anisotropy:6.4f}  {lo:11.4e}  {hi:11.4e}")
    if rotor.layers:
        print("\nlayer  element  section      I_min [m^4]  I_max [m^4]")
        layer_sections = [la.get("section", "") for la in raw.get("layers", [])]
        for k, la in enumerate(rotor.layers):
            lo, hi = la.shaft.section.principal_moments
            name = layer_sections[k] if k < len(layer_sections) else ""
            print(f"{k:5d}  {la.element:7d}  {name:<11s}  {lo:11.4e}  {hi:11.4e}")
    if rotor.disks:
        print("\ndisk  node  x [m]    mass [kg]  Theta_p [kg m^2]  Theta_a [kg m^2]  eps [m]")
        for k, d in enumerate(rotor.disks):
            print(f"{k:4d}  {d.node:4d}  {pos[d.node]:7.4f}  {d.mass:9.4g}  {d.polar_inertia:16.4e}  "
                  f"{d.axial_inertia:16.4e}  {d.eccentricity:.3e}")
    print("\nbearing  node  x [m]    kind")
    for k, b in enumerate(rotor.bearings):
        film = "journal (short-bearing film) D={:g} L={:g} c={:g} m, {:g} Pa s".format(
            *(getattr(b, k, 0.0) for k in ("diameter", "length", "clearance", "viscosity")))
        kind = (b.kind if b.kind != "journal" else film) if not isinstance(b, FlexibleBearing) else (
            "flexible, {} tabulated over {:g}..{:g} rad/s".format(", ".join(b.table.names), *b.table.range)
            if b.is_speed_dependent else f"flexible c_z={b.stiffness_z:.4g} c_y={b.stiffness_y:.4g} N/m"
            + (" cross-coupled" if b.stiffness_zy or b.stiffness_yz or b.damping_zy or b.damping_yz else "")
            + (" on a pedestal" if b.has_pedestal else ""))
        print(f"{k:7d}  {b.node:4d}  {pos[b.node]:7.4f}  {kind}")
    if note:
        print("\n" + note)
    else:
        print(f"\nnatural frequencies at rest: {frequency_list(wn)}")
        print(f"                             {frequency_list(wn, 'Hz', 0.5 / np.pi)}")


def _few_modes_options(p, below: bool):
    p.add_argument("--modes", type=int, default=None, metavar="K",
                   help="only the K lowest modes (eigenvalue pairs): shift-invert Arnoldi on the sparse equations "
                        "for a large model, dense up to 100 states (--solver)")
    if below:
        p.add_argument("--below", type=float, default=None, metavar="F",
                       help="only the modes below F rad/s at the first speed")
    else:
        p.add_argument("--near", type=float, default=0.0, metavar="F",
                       help="with --modes: the K modes whose frequencies are nearest F rad/s (default 0: the lowest)")
    p.add_argument("--solver", choices=["auto", "dense", "sparse"], default="auto",
                   help="with --modes: the eigensolver (default: by size)")


def _few_modes_args(args) -> dict:
    """The few-modes keywords given, checked (an option without --modes would be ignored: refused)."""
    below = getattr(args, "below", None)
    near = getattr(args, "near", 0.0)
    if args.modes is None and below is None:
        if args.solver != "auto" or near != 0.0:
            raise UsageError("--solver/--near: need --modes" + (" or --below" if hasattr(args, "below") else ""))
        return {}
    if args.modes is not None:
        count(args.modes, "--modes", 1, 100_000)
    if hasattr(args, "below"):  # campbell
        if below is not None:
            finite_speed(below, "--below", positive=True)
        return {"modes": args.modes, "below": below, "solver": args.solver}
    finite_speed(near, "--near")
    return {"modes": args.modes, "near": near, "solver": args.solver}


#: the options of the few-modes keywords, for the library's refusals
FEW_MODES = {"modes": "--modes", "near": "--near", "below": "--below", "solver": "--solver", "frame": "--frame"}


def _check_modes(args, rotor) -> None:
    """``--modes K`` of a rotor with fewer than K modes would give them all: refused."""
    if args.modes is not None:
        have = equations(rotor).n  # coordinates: at most this many eigenvalue pairs
        if args.modes > have:
            raise UsageError(f"--modes: the rotor has {have} modes (eigenvalue pairs), asked for {args.modes}; "
                             f"give at most {have}, or leave --modes out for all of them")


def cmd_modal(args):
    finite_speed(args.speed, "--speed")
    check_out_path(args.out)
    check_plot_path(args.plot)
    few = _few_modes_args(args)
    rotor = rotor_from_args(args)
    _check_modes(args, rotor)
    check_table_range(rotor, args.speed, args.speed, "--speed")
    try:
        with options_named(FEW_MODES):
            res = modal(rotor, args.speed, frame=args.frame, **few)
    except PeriodicError as exc:  # refused before any work: the speed is what cannot be had
        raise UsageError(f"--speed: {str(exc).removeprefix('modal: ')}") from None
    if args.out:
        write_dataset(res.to_xarray(), args.out)
    if args.plot:
        save_figure(res.plot(), args.plot)
    p = res.pairs
    if args.json:
        print_json(res.to_dict())
        return 0
    print(f"speed {args.speed:g} rad/s, {res.frame} frame")
    print("mode  Re(lambda) [1/s]  Im(lambda) [rad/s]  whirl     fixed-frame [rad/s]")
    tiny = 1e-9 * max(1.0, float(np.max(np.abs(res.eigenvalues))))
    for k, i in enumerate(p):
        lam = res.eigenvalues[i]
        lam = complex(0.0 if abs(lam.real) < tiny else lam.real, lam.imag)  # round-off shown as 0
        w = abs(lam.imag)
        ff = w if res.frame == "fixed" else abs(w + res.whirl[i] * args.speed)
        print(f"{k + 1:4d}  {lam.real:16.6g}  {lam.imag:18.6g}  {'forward' if res.whirl[i] > 0 else 'backward':8s}  "
              f"{ff:12.6g}")
    print("stable" if res.is_stable else f"UNSTABLE: max Re(lambda) = {res.max_growth:.4g} 1/s")


def cmd_stability(args):
    lo, hi = speed_range(args)
    check_plot_path(args.plot)
    check_out_path(args.out)
    if args.grid is not None:
        count(args.grid, "--grid", 3, 1_000_000)
    rotor = rotor_from_args(args)
    check_table_range(rotor, lo, hi, "--from/--to")
    check_no_reduce(args, rotor)
    method = _method(args, [rotor], grid=args.grid)
    progress = Progress(method.name, args.quiet, force=args.force)
    res = _stability().stability(rotor, lo, hi, method, frame=args.frame, progress=progress)
    write_outputs(res, args)
    if args.json:
        print_json(res.to_dict())
        return 0
    if len(res.natural_frequencies):
        print(f"natural frequencies at rest: {frequency_list(res.natural_frequencies)}")
    else:
        print("natural frequencies at rest: none (a bearing table does not reach speed 0)")
    if not res.unstable:
        print(f"stable in [{lo:g}, {hi:g}] rad/s ({res.method})")
    for a, b in res.unstable:
        units = (f"  ({a / res.natural_frequencies[0]:.4f} .. {b / res.natural_frequencies[0]:.4f} omega_1)"
                 if len(res.natural_frequencies) else "")
        print(f"unstable {a:.6g} .. {b:.6g} rad/s{units}")
    if res.scan is not None:
        s = res.scan
        print(f"scan: {s.points} speeds ({s.grid_points} on the grid, the rest where the multipliers change "
              f"structure); no stable gap or unstable region wider than {s.resolution:.3g} rad/s "
              f"({s.resolution_omega1:.2g} omega_1) is missed")
    red = res.reduction
    if red is not None and res.method == "eigen":
        print(f"reduced: {red.basis} of {red.full} coordinates (modes and static vectors), the other modes "
              f"estimated one or two at a time; estimated error of max Re(lambda) {red.estimate:.1e} 1/s, checked "
              f"against the unreduced equations at {red.checked_speeds} speeds and every boundary (--no-reduce: "
              "none)")
    elif red is not None:
        checked = (f", and within {red.checked:.1e} of the unreduced equations' multiplier nearest it at "
                   f"{red.checked_speeds} speeds, every boundary among them" if red.checked is not None else "")
        print(f"reduced: at most {red.basis} coordinates (modes and static vectors), the other modes estimated "
              f"one at a time; spectral radius within {red.estimate:.1e} of the next smaller basis{checked} "
              "(--no-reduce: none)")


def _stability():
    """:mod:`anisorotor.analysis.stability`, imported by the commands that use it: with it come the Floquet and
    Hill solvers and numba, which ``modal``, ``check`` and ``campbell`` do without.
    """
    from anisorotor.analysis import stability

    return stability


#: the command-line option of each method option, for the refusals of :func:`anisorotor.analysis.stability.as_method`
FLAGS = {"grid": "--grid", "resolution": "--resolution", "reduce": "--no-reduce", "method": "--method"}


def _method(args, rotors, **options):
    """The stability method that ``--method`` and its options name (``auto`` resolved for ``rotors``), each
    refusal naming its command-line option.
    """
    try:
        return _stability().as_method(args.method, rotors, resolution=args.resolution, reduce=args.reduce, **options)
    except ValueError as exc:
        key, _, why = str(exc).partition(": ")
        raise UsageError(f"{FLAGS.get(key, key)}: {why}") from None


def cmd_campbell(args):
    lo, hi = speed_range(args)
    check_plot_path(args.plot)
    check_out_path(args.out)
    count(args.steps, "--steps", 2, 100_000)
    few = _few_modes_args(args)
    rotor = rotor_from_args(args)
    _check_modes(args, rotor)
    check_table_range(rotor, lo, hi, "--from/--to")
    # refuses a rotor periodic in both frames
    try:
        with options_named(FEW_MODES):
            res = campbell(rotor, np.linspace(lo, hi, args.steps), frame=args.frame, **few)
    except PeriodicError as exc:
        raise UsageError(f"--from/--to: {str(exc).removeprefix('campbell: ')}") from None
    write_outputs(res, args)
    if args.json:
        print_json(res.to_dict())
    elif not (args.plot or args.out):
        print(f"{args.steps} speeds, {res.eigenvalues.shape[1]} eigenvalues; use --plot, --out or --json")


def cmd_chart(args):
    key, values = parse_vary(args.vary)
    lo, hi = speed_range(args)
    check_plot_path(args.plot)
    check_out_path(args.out)
    count(args.steps, "--steps", 2, 100_000)
    count(values.size, "--vary N", 1, 100_000)
    check_chart_size(values.size, args.steps, "--vary N x --steps")
    check_overrides(args, {key})
    build = case_builder(args.case, key, args.overrides)
    first = None
    for v in values:  # every value checked before any work (one clear line for the first refused), none kept
        try:
            rotor = build(v)
        except CaseError as exc:
            text = str(exc) if str(exc).startswith("--vary") else f"--vary {key}: {exc}"
            raise UsageError(text if v == values[0] else f"--vary {key}={v:g}: {exc}") from None
        if not args.normalized:
            check_table_range(rotor, lo, hi, "--from/--to")
        first = rotor if first is None else first
    check_no_reduce(args, first)
    speeds = np.linspace(lo, hi, args.steps)
    method = _method(args, (build(v) for v in values) if args.method == "auto" else ())
    res = _stability().chart(build, key, values, speeds, method, normalized=args.normalized,
                             progress=Progress("chart", args.quiet, force=args.force))
    write_outputs(res, args)
    if args.json:
        print_json(res.to_dict())
    elif not (args.plot or args.out):
        print(f"{values.size} x {speeds.size} chart ({res.method}): {int(res.unstable.sum())} unstable points; "
              "use --plot, --out or --json")
        if getattr(res, "resolution", None) is not None:
            print(f"rows refined where the multipliers change structure: {int(np.sum(res.points))} speeds evaluated; "
                  f"no gap or region wider than {float(np.max(res.resolution)):.3g} (speed units) is missed")
        if res.basis is not None:
            _print_chart_reduction(res)


def _print_chart_reduction(res) -> None:
    """A reduced chart's bases and, for a Floquet chart, its check on the unreduced equations."""
    used = res.basis[res.basis > 0]
    checked = getattr(res, "checked", None)
    line = (f"{used.size} of {res.basis.size} rows reduced: {int(used.min())}..{int(used.max())} coordinates (modes "
            "and static vectors)")
    if checked is not None:
        line += (f"; spectral radius within {checked:.1e} of the unreduced equations' at the {res.checked_speeds} "
                 "speeds checked")
    print(line + " (--no-reduce: none)")
