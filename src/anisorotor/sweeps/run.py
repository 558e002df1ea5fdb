"""Running a sweep: in-process, on a local Dask cluster or on any Dask scheduler, by one code path.

Each chunk is one task, :func:`run_chunk`: compute the chunk's points, write
them into the store, mark the chunk done.  In-process the tasks run one after
the other in this process; with a Dask client they are submitted together and
the scheduler spreads them over its workers (and runs a task again elsewhere
when a worker dies).  The client keeps only the list of chunks and the counts:
the results go from the workers straight into the store, which every worker
must reach by the same path (a local folder for a local cluster, a shared file
system for a cluster).
"""

from __future__ import annotations

import contextlib
import logging
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from anisorotor.sweeps.compute import Plan, build_point, compute_chunk
from anisorotor.sweeps.space import Distribution, Space, parse_distribution, parse_grid
from anisorotor.sweeps.store import chunk_runs, identity, prepare, write_chunk
from anisorotor._version import __version__
from anisorotor.analysis.floquet import needs_floquet
from anisorotor.cases.files import apply_override, dumps_case, load_raw, rotor_to_dict, validate
from anisorotor.model.rotor import Rotor

__all__ = ["sweep", "run_sweep", "SweepRun", "run_chunk", "local_client", "connect", "open_sweep",
           "CONNECT_TIMEOUT", "DEFAULT_CHUNK"]

#: seconds to wait for a Dask scheduler to answer before giving up with a clear error
CONNECT_TIMEOUT = 10.0
#: the most parameter points a chunk gets by default (each with every speed): seconds of Floquet work
#: for ~100 speeds
DEFAULT_CHUNK = 100
#: chunks a sweep is cut into at least by default (for the progress bar and the balance between workers),
#: as long as chunks stay above one point; from the sweep alone, never from the number of workers
MIN_CHUNKS = 16


@dataclass
class SweepRun:
    """What one run of a sweep did: chunks in all, chunks found done, chunks computed, points, time."""

    store: str
    run: int
    n_chunks: int
    done_before: int
    computed: int
    points: int
    seconds: float
    where: str
    dashboard: str | None = None


def run_chunk(k: int, plan: Plan, path: str, run: int) -> tuple[int, int]:
    """The task of chunk ``k`` (in-process and on every Dask worker): compute, write, mark done."""
    arrays = compute_chunk(plan, k)
    write_chunk(path, plan, k, arrays, run)
    n = int(np.prod([s.stop - s.start for s in plan.space.chunk_slices(k)]))
    return int(k), n


def _case(model, overrides) -> tuple[dict, str]:
    """(raw case dictionary, label) of a Rotor, a case name or file, or a case dictionary."""
    import copy


    if isinstance(model, Rotor):
        raw, label = rotor_to_dict(model), model.name or "rotor"
    elif isinstance(model, dict):
        raw, label = copy.deepcopy(model), str(model.get("name") or "case")
    else:
        label, raw = load_raw(model)
    for o in overrides:
        raw = apply_override(raw, o)
    validate(raw, label)
    return raw, label


def _space(vary, sample, samples, seed, chunk) -> Space:
    grid = []
    for key, values in (vary or {}).items():
        if isinstance(values, str):
            values = parse_grid(f"{key}={values}", name=f"vary.{key}")[1]
        values = np.atleast_1d(np.asarray(values, dtype=float))
        if values.size < 1 or not np.all(np.isfinite(values)):
            raise ValueError(f"{key}: the values to vary must be finite, at least one")
        grid.append((str(key), values))
    dists = []
    for key, dist in (sample or {}).items():
        if not isinstance(dist, Distribution):
            try:
                dist = parse_distribution(dist)
            except ValueError as exc:
                raise ValueError(f"--sample {key}: {exc}") from None
        dists.append((str(key), dist))
    return Space(tuple(grid), tuple(dists), int(samples), int(seed), int(chunk))


def _check_points(plan: Plan, method: str) -> str:
    """Build the points at the corners of the grid (the first and last samples' draws): every key is checked
    (an unknown one named, with a near match) before any work starts; the analysis as ``chart`` picks it:
    Floquet as soon as one of these rotors has no time-invariant frame.
    """
    from itertools import product


    space = plan.space
    corners = [(0, n - 1) if n > 1 else (0,) for n in space.shape]
    points = list(product(*corners)) if len(space.shape) <= 6 else [  # else each dimension's ends alone
        tuple(c[-1] if d == i else 0 for d, c in enumerate(corners)) for i in range(len(corners))] + [
        tuple(0 for _ in corners), tuple(c[-1] for c in corners)]
    floquet = False
    for index in points:
        values = space.point_values(index)
        rotor = build_point(plan, values)
        if method == "eigen" and needs_floquet(rotor, "auto"):
            at = ", ".join(f"{k}={v:.6g}" for k, v in values.items())
            raise ValueError(f"--method: eigen, but the rotor at {at} has periodic equations in both frames "
                             "(use floquet or auto)")
        floquet |= needs_floquet(rotor, method)
    return "floquet" if floquet else "eigen"


def _speeds(speeds, normalized: bool) -> np.ndarray:
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    if speeds.size < 1 or not np.all(np.isfinite(speeds)) or np.any(speeds < 0):
        raise ValueError("speeds: need finite speeds >= 0, at least one")
    if np.any(np.diff(speeds) <= 0):
        raise ValueError("speeds: must increase")
    return speeds


def _stored_chunk(store) -> int | None:
    """The chunk size a store was laid out with, or None (no such store, or not a sweep's)."""
    try:
        import zarr

        options = zarr.open_group(str(store), mode="r").attrs["options"]
        return int(options["chunk"])  # type: ignore[index, call-overload, arg-type]
    except Exception:  # noqa: BLE001 - whatever it is, the store check says what is wrong with it
        return None


def _probe(address: str, timeout: float) -> None:
    """Refuse an address that cannot be a scheduler's, or a tcp:// one whose port does not accept a
    connection within ``timeout`` s, before a Client is made (a Client that fails to connect is slow to go).
    """
    import socket

    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, loc = parse_address(address)
        if scheme != "tcp":
            return
        host, port = parse_host_port(loc)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"--scheduler: {address!r} is not a scheduler address like tcp://host:8786 ({exc})") from None
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as exc:
        raise ValueError(f"--scheduler: no Dask scheduler answered at {address} within {timeout:g} s "
                         f"({exc.strerror or type(exc).__name__})") from None


def connect(client, timeout: float = CONNECT_TIMEOUT):
    """A Dask client for ``client``: None (in-process), a ``distributed.Client`` or a scheduler address
    (connected here: a ValueError naming the address if nothing answers within ``timeout`` seconds).
    """
    if client is None or not isinstance(client, str):
        return client
    import gc
    import sys

    from distributed import Client

    _probe(client, timeout)
    why = None
    try:
        return Client(client, timeout=f"{float(timeout)}s", set_as_default=False)
    except Exception as exc:  # noqa: BLE001 - refused, timed out, or something that speaks no Dask
        why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    hook = sys.unraisablehook
    sys.unraisablehook = lambda *_: None  # the half-made Client's __del__ complains as it goes
    try:
        gc.collect()
    finally:
        sys.unraisablehook = hook
    raise ValueError(f"--scheduler: {client} accepts connections but no Dask scheduler answered there within "
                     f"{timeout:g} s ({why[:120]})")


@contextlib.contextmanager
def local_client(workers: int):
    """A ``LocalCluster`` of ``workers`` single-threaded worker processes and its client (closed on exit).

    Each worker runs one task at a time with one thread for numba and BLAS: ``K`` workers use ``K`` cores.
    """
    from distributed import Client, LocalCluster

    env = {"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    with LocalCluster(n_workers=int(workers), threads_per_worker=1, processes=True, dashboard_address=":0",
                      silence_logs=logging.ERROR, env=env) as cluster, \
            Client(cluster, set_as_default=False) as client:
        yield client


def _dask_run(client, plan: Plan, path: str, run: int, todo, report) -> None:
    from distributed import as_completed

    import uuid

    plan_f = client.scatter(plan, broadcast=True, hash=False)
    token = uuid.uuid4().hex[:12]  # keys of this run only: a key still known to the scheduler is not recomputed
    futures = client.map(run_chunk, list(todo), plan=plan_f, path=path, run=run, pure=False,
                         key=[f"anisorotor-sweep-{token}-r{run}-c{k}" for k in todo])
    try:
        for fut in as_completed(futures, loop=client.loop):
            report(*fut.result())  # a task's exception is raised here, as in-process
    finally:
        client.cancel(futures)


def run_sweep(model, vary=None, speeds=None, store=None, *, sample=None, samples: int = 0, seed: int = 0,
              client=None, method: str = "auto", what: str = "chart", normalized: bool = False,
              chunk: int | None = None, resume: bool = False, overrides=(), progress=None,
              connect_timeout: float = CONNECT_TIMEOUT, on_start=None) -> SweepRun:
    """Run (or resume) a sweep into ``store``; what it did.  The arguments as :func:`sweep`;
    ``on_start(run)`` is called once the store is ready, before any chunk is computed.
    """
    if store is None or speeds is None:
        raise ValueError("store: a sweep needs speeds and a store (a folder, e.g. 'sweep.zarr')")
    if what not in ("chart", "onset"):
        raise ValueError(f"what: expected 'chart' or 'onset', got {what!r}")
    raw, label = _case(model, overrides)
    if chunk is None:  # on --resume the store's; else at most DEFAULT_CHUNK points, at least MIN_CHUNKS chunks
        n = _space(vary, sample, samples, seed, 1).n_points
        chunk = (resume and _stored_chunk(store)) or min(DEFAULT_CHUNK, max(1, n // MIN_CHUNKS))
    plan = Plan(raw, label, _space(vary, sample, samples, seed, chunk), _speeds(speeds, normalized), "eigen",
                what, bool(normalized))
    plan = Plan(raw, label, plan.space, plan.speeds, _check_points(plan, method), what, bool(normalized))
    path = str(Path(store).absolute())
    owned = isinstance(client, str)
    client = connect(client, connect_timeout)  # before the store: a dead address leaves nothing behind
    try:
        return _execute(plan, path, client, resume, progress, on_start, __version__, dumps_case(raw))
    finally:
        if owned:
            client.close()


def _execute(plan: Plan, path: str, client, resume: bool, progress, on_start, version: str, case: str):
    run, done = prepare(path, plan, identity(plan, case, version), resume)
    todo = [int(k) for k in np.flatnonzero(~done)]
    n = 0 if client is None else len(client.nthreads())
    where = "in-process" if client is None else f"on {n} Dask worker{'' if n == 1 else 's'}"
    info = SweepRun(path, run, int(done.size), int(done.sum()), 0, 0, 0.0, where,
                    None if client is None else client.dashboard_link)
    if on_start is not None:
        on_start(info)
    t0 = time.perf_counter()
    nspeed = plan.speeds.size

    def report(k, n):
        info.computed += 1
        info.points += n
        info.seconds = time.perf_counter() - t0
        if progress is not None:
            rate = info.points * nspeed / max(info.seconds, 1e-9)
            progress(info.computed, len(todo), f"{info.done_before + info.computed}/{info.n_chunks} chunks, "
                     f"{rate:.0f} points/s")

    if client is None:
        for k in todo:
            report(*run_chunk(k, plan, path, run))
    elif todo:
        _dask_run(client, plan, path, run, todo, report)
    info.seconds = time.perf_counter() - t0
    return info


def open_sweep(store):
    """The sweep in ``store`` as an xarray Dataset (lazy, backed by the store)."""
    import xarray as xr

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return xr.open_zarr(str(store))


def sweep(model, vary=None, speeds=None, store=None, *, sample=None, samples: int = 0, seed: int = 0,
          client=None, method: str = "auto", what: str = "chart", normalized: bool = False,
          chunk: int | None = None, resume: bool = False, overrides=(), progress=None,
          connect_timeout: float = CONNECT_TIMEOUT):
    """Stability over a grid of case keys and/or random samples of others, against speed, into a Zarr store.

    Parameters
    ----------
    model : Rotor, str or dict
        A rotor (its keys are those of :func:`anisorotor.cases.files.rotor_to_dict`), a built-in case name or a
        case file, or a case dictionary.
    vary : dict, optional
        ``{key: values}`` (an array, or ``"START:STOP:N"``): one dimension of the grid each.
    speeds : array_like
        Increasing speeds in rad/s (in units of each point's omega_1 at rest with ``normalized``).
    store : str or path
        The Zarr store (a folder) the results go to, chunk by chunk.
    sample : dict, optional
        ``{key: "normal:MEAN:SD" | "uniform:A:B" | "lognormal:MU:SIGMA"}``, drawn ``samples`` times
        (dimension ``sample``); draw ``s`` from ``numpy.random.default_rng([seed, s])``.
    client : None, distributed.Client or str
        None: in-process; a client or a scheduler address ``tcp://host:port`` (refused after
        ``connect_timeout`` seconds without an answer): chunks run on its workers.
    method : {"auto", "eigen", "floquet"}
        As ``anisorotor chart``: auto takes Floquet when a rotor of the sweep has no time-invariant frame.
    what : {"chart", "onset"}
        "onset" also stores each point's first unstable speed, refined by Brent's method.
    chunk : int, optional
        At most this many parameter points per chunk (blocks of the grid, see
        :mod:`anisorotor.sweeps.space`); default: the store's with ``resume``, else
        ``min(DEFAULT_CHUNK, max(1, points // MIN_CHUNKS))``.  A worker holds one chunk: its results take
        about ``chunk * len(speeds) * 21`` bytes (Floquet; 9 for eigen), besides one point's working set.
    resume : bool
        Complete the sweep already in ``store``: only missing chunks are computed, after checking that
        the case and the options are the store's.

    Returns
    -------
    xarray.Dataset
        The store, opened lazily: ``unstable``, ``growth_rate``, ``omega1``, ``natural_frequencies`` (and
        ``spectral_radius``, ``steps`` for Floquet, ``onset_speed`` with ``what="onset"``, each sampled
        key's values) over one dimension per varied key, ``sample`` and ``speed``.

    Examples
    --------
    >>> import tempfile, numpy as np
    >>> store = tempfile.mkdtemp() + "/mu.zarr"
    >>> ds = sweep("model3", {"sections.flat.anisotropy": [0.2, 0.3]}, np.linspace(0.5, 1.5, 11), store,
    ...            normalized=True)
    >>> ds["unstable"].values
    array([[0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0],
           [0, 0, 0, 0, 0, 0, 1, 1, 1, 0, 0]], dtype=int8)
    """
    run_sweep(model, vary, speeds, store, sample=sample, samples=samples, seed=seed, client=client,
              method=method, what=what, normalized=normalized, chunk=chunk, resume=resume, overrides=overrides,
              progress=progress, connect_timeout=connect_timeout)
    return open_sweep(store)


def done_fraction(store) -> float:
    """The fraction of the chunks of ``store`` that are done."""
    runs = chunk_runs(store)
    return float((runs > 0).mean()) if runs.size else 1.0
