"""Helpers shared by the subcommands: loading the case, output files, JSON."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np

from ..io import load_case
from . import UsageError

PLOT_SUFFIXES = (".png", ".svg", ".pdf")


def rotor_from_args(args):
    return load_case(args.case, args.overrides)


def finite_speed(value: float, name: str, positive: bool = False, allow_zero: bool = True) -> float:
    if not math.isfinite(value):
        raise UsageError(f"{name}: must be a finite number, got {value}")
    if value < 0 or (positive and value == 0):
        raise UsageError(f"{name}: must be {'positive' if positive else 'zero or positive'}, got {value}")
    return value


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


def write_dataset(ds, path) -> None:
    """Write an xarray Dataset as NetCDF (.nc) or CSV (.csv)."""
    path = Path(path)
    if path.suffix.lower() == ".nc":
        ds.to_netcdf(path, engine="h5netcdf")
    else:
        ds.to_dataframe().to_csv(path)


def _clean(obj):
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    return obj


def print_json(obj) -> None:
    json.dump(_clean(obj), sys.stdout, indent=2)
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


def count(value: int, name: str, lo: int, hi: int) -> int:
    """A count option within [lo, hi] (the upper bound keeps a typo from filling the memory)."""
    if not lo <= value <= hi:
        raise UsageError(f"{name}: must be between {lo} and {hi}, got {value}")
    return value
