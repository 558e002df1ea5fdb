"""Helpers shared by the subcommands: loading the case, output files, JSON."""

from __future__ import annotations

import contextlib
import json
import sys
import tempfile
from pathlib import Path

from anisorotor.cases.requests import (check_table_range, count, finite_speed, plain,  # noqa: F401  (for the subcommands)
                                       write_dataset)
from anisorotor.cases.files import load_case
from anisorotor.cli import UsageError
from anisorotor.equations import as_equations
from anisorotor.equations.reduction import REDUCE_ABOVE

PLOT_SUFFIXES = (".png", ".svg", ".pdf")


def rotor_from_args(args):
    check_overrides(args)
    return load_case(args.case, args.overrides)


def check_overrides(args, varied=(), option: str = "--vary") -> None:
    """Refuse a ``--set`` key given twice (the last would win silently) or one that ``option`` also sets
    (``--vary``, ``--sample``: its values would replace the ``--set`` one at every point).
    """
    seen: dict[str, str] = {}
    for text in args.overrides:
        key = text.partition("=")[0].strip()
        if key in seen:
            raise UsageError(f"--set {key}: given twice ({seen[key]!r} and {text!r}); give it once")
        seen[key] = text
        if key in varied:
            raise UsageError(f"--set {key}: the key is also given to {option}, whose values replace it; give it "
                             "to one of them")


@contextlib.contextmanager
def options_named(mapping: dict):
    """Inside: a library refusal ``KEY: reason`` whose KEY is a keyword the command fills from an option is
    re-raised naming the option (``mapping``: keyword -> option), as the user wrote it.
    """
    try:
        yield
    except UsageError:
        raise
    except ValueError as exc:
        key, sep, why = str(exc).partition(": ")
        if sep and key in mapping:
            raise UsageError(f"{mapping[key]}: {why}") from None
        raise


def reduced_states(rotor) -> int:
    """The states the reductions count to decide (those of the condensed equations: the Floquet analysis's
    ``prepare``, the eigenvalue scans' ``reduces``, the time integration's ``reduce_choice``).
    """
    return 2 * as_equations(rotor).n


def check_no_reduce(args, rotor) -> None:
    """``--no-reduce`` on a model that no analysis reduces (at most ``REDUCE_ABOVE`` states of its condensed
    equations, :func:`reduced_states`) would do nothing: refused.
    """
    if getattr(args, "reduce", None) is False:
        states = reduced_states(rotor)
        if states <= REDUCE_ABOVE:
            raise UsageError(f"--no-reduce: the model has {states} states, and only models above {REDUCE_ABOVE} are "
                             "reduced; leave it out")


def speed_range(args) -> tuple[float, float]:
    lo, hi = finite_speed(args.lo, "--from"), finite_speed(args.hi, "--to")
    if not lo < hi:
        raise UsageError(f"--from/--to: need from < to, got {lo} and {hi}")
    return lo, hi


def check_writable(path, option: str, folder: bool = False) -> None:
    """Refuse, before any work, an output that cannot be written: a file (or with ``folder`` a folder) whose
    place does not exist, is not a folder or cannot be written in, or a folder where a file is due (and the
    other way round).  The place is probed by making a file there and removing it: permissions alone do not
    tell (a read-only file system, or root, for whom every permission is granted).
    """
    p = Path(path)
    if folder:
        if p.exists() and not p.is_dir():
            raise UsageError(f"{option}: {path}: exists and is not a folder")
        place = p
        while not place.exists() and place != place.parent:  # the folder is made, with its parents
            place = place.parent
    else:
        if p.is_dir():
            raise UsageError(f"{option}: {path}: is a folder; give a file name")
        place = p.parent
        if not place.is_dir():
            raise UsageError(f"{option}: {path}: the folder {place} does not exist")
    if not place.is_dir():
        raise UsageError(f"{option}: {path}: {place} is not a folder")
    try:
        with tempfile.TemporaryFile(dir=place):
            pass
    except OSError as exc:
        raise UsageError(f"{option}: {path}: cannot write in {place} ({exc.strerror or exc})") from None
    if p.is_file():
        try:
            with open(p, "ab"):
                pass
        except OSError as exc:
            raise UsageError(f"{option}: {path}: cannot be written ({exc.strerror or exc})") from None


def check_plot_path(path) -> None:
    if path is None:
        return
    if Path(path).suffix.lower() not in PLOT_SUFFIXES:
        raise UsageError(f"--plot: {path}: the extension must be one of {', '.join(PLOT_SUFFIXES)}")
    check_writable(path, "--plot")


def check_out_path(path) -> None:
    if path is None:
        return
    if Path(path).suffix.lower() not in (".nc", ".csv"):
        raise UsageError(f"--out: {path}: the extension must be .nc (NetCDF) or .csv")
    check_writable(path, "--out")


#: natural frequencies a summary line lists (the lowest; ``--json`` has every one)
SHOWN_FREQUENCIES = 8


def frequency_list(values, unit: str = "rad/s", scale: float = 1.0) -> str:
    """``values`` times ``scale`` as a comma list to two decimals with their ``unit``: the lowest
    :data:`SHOWN_FREQUENCIES`, and a count of the rest where there are more (a 200-element rotor has 800).

    Examples
    --------
    >>> frequency_list([1.0, 2.5])
    '1.00, 2.50 rad/s'
    >>> frequency_list(range(10), "Hz")
    '0.00, 1.00, 2.00, 3.00, 4.00, 5.00, 6.00, 7.00 Hz and 2 more (--json lists all 10)'
    """
    values = [float(w) * scale for w in values]
    head = ", ".join(f"{w:.2f}" for w in values[:SHOWN_FREQUENCIES]) + f" {unit}"
    rest = len(values) - SHOWN_FREQUENCIES
    return head + (f" and {rest} more (--json lists all {len(values)})" if rest > 0 else "")


def print_json(obj) -> None:
    json.dump(plain(obj), sys.stdout, indent=2)
    sys.stdout.write("\n")


def save_figure(fig, path) -> None:
    """``--plot``: write the figure a plot function returned (the type from the extension), then close it."""
    import matplotlib.pyplot as plt

    try:
        fig.savefig(path, dpi=150, bbox_inches="tight")
    finally:
        plt.close(fig)


def write_outputs(res, args) -> None:
    """``--plot`` and ``--out`` of a command: the result's figure and its labelled data."""
    if getattr(args, "plot", None):
        save_figure(res.plot(), args.plot)
    if getattr(args, "out", None):
        write_dataset(res.to_xarray(), args.out)
