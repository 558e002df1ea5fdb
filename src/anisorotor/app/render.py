"""Results as files: NetCDF or CSV from their ``to_xarray()``, PNG or SVG from their ``plot()``.

matplotlib's pyplot keeps global state, and the app renders from several threads: every figure is
drawn and saved under one lock, on the caller's backend (under the command line Agg by default, set by
:func:`anisorotor.cli.console` as ``MPLBACKEND``), and closed at once.
"""

from __future__ import annotations

import io
import os
import tempfile
import threading

from anisorotor.cases.requests import write_dataset

_LOCK = threading.Lock()

#: download formats and their media types
MEDIA = {"nc": "application/x-netcdf", "csv": "text/csv", "png": "image/png", "svg": "image/svg+xml"}


def figure_bytes(draw, fmt: str) -> bytes:
    """The figure that ``draw()`` returns, as PNG or SVG bytes (then closed)."""
    # the backend is the caller's: under `anisorotor serve` Agg by default (MPLBACKEND, cli.console)
    with _LOCK:
        import matplotlib.pyplot as plt

        fig = draw()
        try:
            buf = io.BytesIO()
            fig.savefig(buf, format=fmt, dpi=120, bbox_inches="tight")
            return buf.getvalue()
        finally:
            plt.close(fig)


def dataset_bytes(ds, fmt: str) -> bytes:
    """An xarray Dataset as NetCDF (h5netcdf, as ``--out FILE.nc``) or CSV bytes."""
    if fmt == "csv":
        return ds.to_dataframe().to_csv().encode()
    fd, path = tempfile.mkstemp(suffix=".nc")
    os.close(fd)
    try:
        write_dataset(ds, path)
        with open(path, "rb") as f:
            return f.read()
    finally:
        os.unlink(path)


def result_bytes(result, fmt: str, plot: dict | None = None) -> bytes:
    """A result (anything with ``to_xarray()`` and ``plot()``) in one of :data:`MEDIA`'s formats; ``plot``: the
    keywords of its ``plot()`` that draw the figure as the page shows it (its units).
    """
    if fmt in ("png", "svg"):
        return figure_bytes(lambda: result.plot(**(plot or {})), fmt)
    if fmt in ("nc", "csv"):
        return dataset_bytes(result.to_xarray(), fmt)
    raise ValueError(f"format: one of {', '.join(MEDIA)}, got {fmt!r}")
