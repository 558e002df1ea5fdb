"""Sweeps that outgrow one machine: grids and Monte Carlo samples of case keys against speed.

Chunked over Dask distributed (in-process, a ``LocalCluster`` or any scheduler), stored chunk
by chunk in Zarr, resumable, bitwise independent of the partitioning.  See ``docs/sweeps.md``.

:mod:`~anisorotor.sweeps.space` (keys, distributions, chunks), :mod:`~anisorotor.sweeps.compute`
(one chunk: today's chart analysis per point), :mod:`~anisorotor.sweeps.store` (the Zarr layout),
:mod:`~anisorotor.sweeps.run` (running it), :mod:`~anisorotor.sweeps.summary` (what it says).
"""

from anisorotor.sweeps.run import CONNECT_TIMEOUT, DEFAULT_CHUNK, SweepRun, local_client, open_sweep, run_sweep, sweep
from anisorotor.sweeps.space import parse_distribution, parse_grid
from anisorotor.sweeps.store import StoreError
from anisorotor.sweeps.summary import MonteCarloSummary, chart, monte_carlo, plane

__all__ = ["sweep", "run_sweep", "open_sweep", "SweepRun", "local_client", "CONNECT_TIMEOUT", "DEFAULT_CHUNK",
           "parse_distribution", "parse_grid", "StoreError", "MonteCarloSummary", "monte_carlo", "chart", "plane"]
