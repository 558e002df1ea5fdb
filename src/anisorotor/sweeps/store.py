"""The Zarr store of a sweep: laid out once, written chunk by chunk, safe to kill at any moment.

Layout: one dimension per grid key (its values the coordinate), ``sample``,
``speed``; the data variables of :func:`~anisorotor.sweeps.compute.variables`,
chunked exactly as the sweep's chunks (:class:`~anisorotor.sweeps.space.Space`);
``chunk_run`` over ``chunk``, one Zarr chunk (one file) per sweep chunk: 0 while a
chunk is missing, else the number of the run that computed it.  The attributes
hold the case (``case``, TOML text), the options (``options``), the package
version (``anisorotor_version``) and the number of runs started (``runs``).

Why a kill leaves a valid store: the store is laid out in a temporary folder
and renamed into place whole; Zarr writes every chunk file to a temporary name
and renames it (atomic on a local or network file system); a worker writes all
of a chunk's data first and its ``chunk_run`` marker last.  A chunk killed half
way has no marker, so ``--resume`` computes it again, and its files hold either
the fill value or a complete, readable chunk.
"""

from __future__ import annotations

import json
import os
import shutil
import uuid
import warnings
from pathlib import Path

import numpy as np

from anisorotor.sweeps.compute import MODES, Plan, variables

__all__ = ["StoreError", "identity", "prepare", "write_chunk", "chunk_runs", "SWEEP_FORMAT"]

#: marks a Zarr group as an anisorotor sweep (and the version of this layout)
SWEEP_FORMAT = 1


class StoreError(ValueError):
    """A store that cannot be used for this sweep; nothing was written to it."""


def identity(plan: Plan, case_toml: str, version: str) -> dict:
    """What makes two sweeps the same: the case, the options, the package version."""
    return {"case": case_toml, "anisorotor_version": version,
            "options": {**plan.space.describe(), "speeds": [float(s) for s in plan.speeds],
                        "normalized": bool(plan.normalized), "method": plan.method, "what": plan.what}}


def _canon(obj) -> str:
    return json.dumps(obj, sort_keys=True)


def _differs(stored: dict, ident: dict) -> str | None:
    for key in ("case", "anisorotor_version"):
        if _canon(stored.get(key)) != _canon(ident[key]):
            return key
    old, new = stored.get("options") or {}, ident["options"]
    for key in sorted(set(old) | set(new)):
        if _canon(old.get(key)) != _canon(new.get(key)):
            return f"options.{key}"
    return None


def _layout(tmp: Path, plan: Plan, ident: dict) -> None:
    import zarr

    space = plan.space
    g = zarr.open_group(str(tmp), mode="w-", zarr_format=3)
    for key, values in space.grid:
        g.create_array(key, data=np.asarray(values, dtype=float), dimension_names=[key],
                       attributes={"long_name": key})
    if space.samples:
        g.create_array("sample", data=np.arange(space.samples), dimension_names=["sample"])
    sp_units = "1 (Omega / omega_1 at rest)" if plan.normalized else "rad/s"
    g.create_array("speed", data=np.asarray(plan.speeds, dtype=float), dimension_names=["speed"],
                   attributes={"units": sp_units})
    g.create_array("mode", data=np.arange(1, MODES + 1), dimension_names=["mode"])
    dims = list(space.dims)
    extra = {"speed": (["speed"], (plan.speeds.size,)), "point": ([], ()), "mode": (["mode"], (MODES,))}
    for name, (kind, dtype, fill, attrs) in variables(plan).items():
        edims, eshape = extra[kind]
        g.create_array(name, shape=space.shape + eshape, chunks=space.chunk_shape + eshape, dtype=dtype,
                       fill_value=fill, dimension_names=dims + edims, attributes=attrs)
    g.create_array("chunk_run", shape=(space.n_chunks,), chunks=(1,), dtype="i4", fill_value=0,
                   dimension_names=["chunk"],
                   attributes={"description": "0: chunk missing; else the run that computed it (attrs runs)"})
    g.attrs.update({"anisorotor_sweep": SWEEP_FORMAT, **ident, "runs": 0, "method": plan.method,
                    "what": plan.what, "chunk_shape": list(space.chunk_shape),
                    "title": f"anisorotor sweep of {plan.label}"})


def prepare(path, plan: Plan, ident: dict, resume: bool) -> tuple[int, np.ndarray]:
    """Lay the store out (or check it is this sweep's, with ``resume``); the new run's number and
    the chunks already done.  A foreign or different store raises :class:`StoreError`, untouched.
    """
    import zarr

    path = Path(path)
    if path.exists() and not (path.is_dir() and not any(path.iterdir())):
        try:  # read-only until it is known to be this sweep's store
            stored = dict(zarr.open_group(str(path), mode="r").attrs)
        except Exception:  # noqa: BLE001 - whatever it is, it is not ours
            stored = {}
        if stored.get("anisorotor_sweep") != SWEEP_FORMAT:
            raise StoreError(f"--store: {path} exists and is not an anisorotor sweep store; nothing overwritten")
        diff = _differs(stored, ident)
        if diff:
            raise StoreError(f"--store: {path} belongs to another sweep (its {diff} differs); nothing overwritten")
        done = chunk_runs(path) > 0
        if not resume:
            raise StoreError(f"--store: {path} already holds this sweep ({int(done.sum())} of {done.size} chunks "
                             "done); add --resume to complete it, or choose another store")
        g = zarr.open_group(str(path), mode="r+")
    else:
        tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.partial")
        try:
            _layout(tmp, plan, ident)
            if path.exists():
                path.rmdir()  # an empty folder given as the store
            os.replace(tmp, path)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        g = zarr.open_group(str(path), mode="r+")
        done = np.zeros(plan.space.n_chunks, bool)
    run = int(g.attrs.get("runs", 0)) + 1  # type: ignore[arg-type]
    g.attrs["runs"] = run  # the client's own bookkeeping: only it writes the attributes
    with warnings.catch_warnings():  # zarr notes that format 3 has no consolidated metadata in its spec yet
        warnings.simplefilter("ignore")
        zarr.consolidate_metadata(str(path))  # xarray.open_zarr(path) then reads it without a warning
    return run, done


def write_chunk(path, plan: Plan, k: int, arrays: dict[str, np.ndarray], run: int) -> None:
    """Write chunk ``k``'s block of every variable, then (and only then) its marker."""
    import zarr

    g = zarr.open_group(str(path), mode="r+")
    block = plan.space.chunk_slices(k)
    for name, a in arrays.items():
        g[name][block] = a  # type: ignore[index]
    g["chunk_run"][int(k)] = int(run)  # type: ignore[index]


def chunk_runs(path) -> np.ndarray:
    """``chunk_run`` of a store: 0 for a missing chunk, else the run that computed it."""
    import zarr

    return np.asarray(zarr.open_array(str(Path(path) / "chunk_run"), mode="r")[:])
