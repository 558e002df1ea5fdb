"""Helpers shared by the subcommands: loading the case, output files, JSON."""

from __future__ import annotations

import json
import sys
from pathlib import Path


from anisorotor.cases.requests import count, finite_speed, plain, write_dataset  # noqa: F401  (for the subcommands)
from anisorotor.cases.files import load_case
from anisorotor.cli import UsageError

PLOT_SUFFIXES = (".png", ".svg", ".pdf")


def rotor_from_args(args):
    return load_case(args.case, args.overrides)


def speed_range(args) -> tuple[float, float]:
    lo, hi = finite_speed(args.lo, "--from"), finite_speed(args.hi, "--to")
    if not lo < hi:
        raise UsageError(f"--from/--to: need from < to, got {lo} and {hi}")
    return lo, hi


def check_plot_path(path) -> None:
    if path is not None and Path(path).suffix.lower() not in PLOT_SUFFIXES:
        raise UsageError(f"--plot: {path}: the extension must be one of {', '.join(PLOT_SUFFIXES)}")


def check_out_path(path) -> None:
    if path is not None and Path(path).suffix.lower() not in (".nc", ".csv"):
        raise UsageError(f"--out: {path}: the extension must be .nc (NetCDF) or .csv")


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
