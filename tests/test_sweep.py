"""Sweeps (anisorotor.sweeps, `anisorotor sweep`): the same store bitwise however the work is split, a
kill at any moment survived, today's chart physics per point, one-line errors."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from anisorotor import floquet_chart, floquet_unstable_intervals, load_case, stability_chart
from anisorotor.cli import main
from anisorotor.cases.files import case_builder
from anisorotor.sweeps import chart, local_client, monte_carlo, open_sweep, plane, run_sweep, sweep
from anisorotor.sweeps.store import chunk_runs

F3 = "flexible3-mu03"
MU, KZ = "sections.flat.anisotropy", "bearings.0.stiffness_z"
SPEEDS = np.linspace(80.0, 100.0, 9)
#: a small Floquet Monte Carlo on a grid: 2 anisotropies x 3 draws of a bearing stiffness x 9 speeds
KW = dict(vary={MU: [0.2, 0.4]}, speeds=SPEEDS, sample={KZ: "normal:13763:1000"}, samples=3, seed=5,
          what="onset")
ROOT = Path(__file__).resolve().parents[1]


def _bytes(ds):
    """Every variable and coordinate of a store as raw bytes (the run counter left out)."""
    ds = ds.load()
    return {name: (ds[name].dtype.str, ds[name].values.tobytes()) for name in ds.variables if name != "chunk_run"}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The in-process sweep of KW in chunks of 2 points."""
    return _bytes(sweep(F3, store=tmp_path_factory.mktemp("ref") / "ref.zarr", chunk=2, **KW))


def test_local_cluster_equals_in_process_bitwise(reference, tmp_path):
    """2 worker processes in chunks of 1 point, 1 worker in chunks of 4: the in-process store, bit for bit."""
    with local_client(2) as client:
        assert len(client.nthreads()) == 2
        two = sweep(F3, store=tmp_path / "two.zarr", client=client, chunk=1, **KW)
        assert chunk_runs(tmp_path / "two.zarr").size == 6
    assert _bytes(two) == reference
    with local_client(1) as client:
        one = sweep(F3, store=tmp_path / "one.zarr", client=client, chunk=4, **KW)
    assert _bytes(one) == reference
    assert two.attrs["anisorotor_version"] and "[[bearings]]" in two.attrs["case"]


def test_kill_one_worker_mid_run(reference, tmp_path):
    """SIGKILL a worker process while chunks run: Dask reschedules, the store is still the reference."""
    store = tmp_path / "w.zarr"
    with local_client(2) as client:
        pids = list(client.run(os.getpid).values())
        out = {}
        t = threading.Thread(target=lambda: out.update(ds=sweep(F3, store=store, client=client, chunk=1, **KW)))
        t.start()
        deadline = time.time() + 60
        while time.time() < deadline and not (store.exists() and (chunk_runs(store) > 0).any()):
            time.sleep(0.02)
        at_kill = chunk_runs(store)
        os.kill(pids[0], signal.SIGKILL)
        t.join(120)
        assert pids[0] not in client.run(os.getpid).values()  # the nanny started a new worker
    assert (at_kill == 0).sum() >= 2, "the sweep was not caught mid-run"
    assert "ds" in out and _bytes(out["ds"]) == reference


def _cli(*argv):
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    return [sys.executable, "-m", "anisorotor", *argv], env


SLOW = ["sweep", F3, "--vary", f"{MU}=0.2:0.4:2", "--sample", f"{KZ}=normal:13763:1000", "--samples", "10",
        "--seed", "3", "--from", "80", "--to", "100", "--steps", "9", "--chunk", "1", "--in-process", "--quiet"]


def test_sigkill_then_resume(tmp_path):
    """Kill the sweep process mid-run: the store stays readable; --resume computes exactly the missing
    chunks, and the result is the uninterrupted run's, bitwise."""
    store = tmp_path / "k.zarr"
    cmd, env = _cli(*SLOW, "--store", str(store))
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 120
    done = np.zeros(0, bool)
    while time.time() < deadline and proc.poll() is None:
        if (store / "chunk_run").exists():
            done = chunk_runs(store) > 0
            if done.sum() >= 3:
                break
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait(30)
    before = chunk_runs(store)
    assert 3 <= (before > 0).sum() < before.size, "the sweep was not caught mid-run"
    partial = open_sweep(store).load()  # valid at once: done chunks complete, the others at the fill value
    complete = np.asarray(partial["unstable"] >= 0).all(axis=-1).ravel()  # chunk k is point k (chunks of 1)
    assert complete[before > 0].all()  # a marked chunk is whole; an unmarked one may be written, not marked
    rc = subprocess.run(cmd + ["--resume", "--json"], env=env, capture_output=True, text=True,
                        timeout=300)
    assert rc.returncode == 0, rc.stderr
    run = json.loads(rc.stdout)["run"]
    assert run["done_before"] == (before > 0).sum() and run["computed"] == (before == 0).sum()
    after = chunk_runs(store)
    assert np.array_equal(after[before > 0], before[before > 0]) and set(before[before > 0]) == {1}
    assert set(after[before == 0]) == {2}  # computed by the second run only: nothing computed twice
    full = sweep(F3, {MU: "0.2:0.4:2"}, SPEEDS, tmp_path / "full.zarr", sample={KZ: "normal:13763:1000"},
                 samples=10, seed=3, chunk=1)  # the same sweep uninterrupted, by the API
    assert _bytes(open_sweep(store)) == _bytes(full)


def test_grid_rows_are_todays_charts(tmp_path):
    """A grid sweep's rows are those of stability_chart / floquet_chart over the same key."""
    sp = np.linspace(0.5, 1.5, 11)
    ds = sweep("model3", {MU: [0.2, 0.3, 0.4], "disks.0.mass": [1.0, 1.5]}, sp, tmp_path / "e.zarr",
               normalized=True, chunk=1)
    for j, m in enumerate([1.0, 1.5]):
        ch = stability_chart(case_builder("model3", MU, [f"disks.0.mass={m}"]), MU, [0.2, 0.3, 0.4], sp,
                             normalized=True)
        assert np.array_equal(ds["unstable"].values[:, j] == 1, ch.unstable)
        assert np.array_equal(ds["omega1"].values[:, j], ch.omega1)
    assert ds.attrs["method"] == "eigen"
    import warnings

    import xarray as xr

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a plain open_zarr reads it without a word (consolidated metadata)
        plain = xr.open_zarr(tmp_path / "e.zarr")
    assert plain["unstable"].dims == (MU, "disks.0.mass", "speed") and plain.attrs["runs"] == 1
    res = chart(ds, MU, at={"disks.0.mass": 1.5})
    assert type(res).__name__ == "ChartResult" and res.unstable.shape == (3, 11)
    fq = sweep(F3, {MU: [0.2, 0.5]}, [0.5, 0.975, 1.0, 1.05, 1.08, 1.135, 1.5], tmp_path / "f.zarr",
               normalized=True)
    ref = floquet_chart(case_builder(F3, MU), MU, [0.2, 0.5], [0.5, 0.975, 1.0, 1.05, 1.08, 1.135, 1.5],
                        normalized=True)
    assert np.array_equal(fq["unstable"].values == 1, ref.unstable)
    assert np.array_equal(fq["spectral_radius"].values, ref.spectral_radius)
    assert type(chart(fq)).__name__ == "FloquetChartResult"


def test_onset_agrees_with_floquet_unstable_intervals(tmp_path):
    """The refined onset (Brent on the chart's indicator) against the interval scan's own boundary."""
    ds = sweep(F3, {MU: [0.3]}, SPEEDS, tmp_path / "o.zarr", what="onset")
    lo = floquet_unstable_intervals(load_case(F3), 80.0, 100.0, n_grid=21).unstable[0][0]
    assert abs(float(ds["onset_speed"].values[0]) - lo) < 1e-4 * lo


def test_eigen_onset_agrees_with_unstable_intervals(tmp_path):
    from anisorotor import unstable_intervals

    ds = sweep("model3", {MU: [0.3]}, np.linspace(0.0, 400.0, 41), tmp_path / "e.zarr", what="onset")
    lo = unstable_intervals(load_case("model3"), 0.0, 400.0).unstable[0][0]
    assert ds.attrs["method"] == "eigen" and abs(float(ds["onset_speed"].values[0]) - lo) < 1e-8 * lo


def test_resume_without_chunk_takes_the_stores(tmp_path, capsys):
    store = str(tmp_path / "c.zarr")
    assert main(BASE + ["--store", store, "--chunk", "1"]) == 0
    assert main(BASE + ["--store", store, "--resume", "--json"]) == 0
    assert "computed" in capsys.readouterr().out


def test_samples_come_from_the_seed_and_the_index(tmp_path):
    ds = sweep("model3", None, [50.0, 100.0], tmp_path / "s.zarr", sample={MU: "uniform:0.1:0.5",
               "disks.0.mass": "lognormal:0:0.1"}, samples=5, seed=11, chunk=2)
    for s in range(5):
        rng = np.random.default_rng([11, s])
        assert ds[MU].values[s] == rng.uniform(0.1, 0.5) and ds["disks.0.mass"].values[s] == rng.lognormal(0, 0.1)
    mc = monte_carlo(ds)
    assert np.array_equal(mc.probability[0], (ds["unstable"].values == 1).mean(axis=0))


def test_monte_carlo_and_plane_summaries(tmp_path):
    ds = sweep("model3", {MU: [0.2, 0.3], "disks.0.mass": [1.0, 2.0]}, np.linspace(0.9, 1.4, 6),
               tmp_path / "p.zarr", normalized=True)
    pl = plane(ds, MU, "disks.0.mass", 1.1)
    assert pl.unstable.shape == (2, 2) and np.array_equal(pl.unstable, ds["unstable"].values[:, :, 2] == 1)
    with pytest.raises(ValueError, match="no samples"):
        monte_carlo(ds)


def _fails(argv, capsys, needle):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("anisorotor: error:") and needle in err, err


BASE = ["sweep", "model3", "--vary", f"{MU}=0.2:0.4:2", "--from", "50", "--to", "150", "--steps", "5",
        "--in-process", "--quiet"]


def test_bad_input_is_one_line(tmp_path, capsys):
    store = str(tmp_path / "a.zarr")
    _fails(["sweep", "model3", "--vary", "sections.flat.anisotrpy=0.2:0.4:2", "--from", "0", "--to", "1",
            "--store", store], capsys, "did you mean 'anisotropy'")
    _fails(BASE[:4] + ["--sample", "disks.0.mass=normal:1"] + BASE[4:] + ["--samples", "2", "--store", store],
           capsys, "normal takes MEAN:SD")
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("not a sweep")
    _fails(BASE + ["--store", str(tmp_path / "mine")], capsys, "not an anisorotor sweep store")
    _fails(["sweep", F3, "--vary", f"{MU}=0.2:0.4:2", "--from", "50", "--to", "100", "--method", "eigen",
            "--in-process", "--store", store], capsys, "periodic equations in both frames")
    assert [p.name for p in (tmp_path / "mine").iterdir()] == ["notes.txt"]
    assert not Path(store).exists()
    t0 = time.time()
    _fails(BASE[:-2] + ["--scheduler", "tcp://127.0.0.1:9", "--connect-timeout", "1", "--store", store], capsys,
           "no Dask scheduler answered at tcp://127.0.0.1:9 within 1 s")
    assert time.time() - t0 < 15 and not Path(store).exists()


def test_an_address_that_speaks_no_dask_is_one_line(tmp_path):
    """A port on this machine that answers with other bytes (Dask would read a frame length of exabytes from
    them) and an address without a port: one line each, exit 2, no store, no complaint of a half-made Client."""
    import socket

    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(4)
    port = srv.getsockname()[1]

    def serve():
        srv.settimeout(30)
        for _ in range(4):
            try:
                conn, _ = srv.accept()
            except OSError:
                return
            conn.sendall(b"HTTP/1.1 200 OK\r\n\r\nnot dask" * 8)
            conn.close()

    threading.Thread(target=serve, daemon=True).start()
    store = tmp_path / "n.zarr"
    for address, needle in ((f"tcp://127.0.0.1:{port}", "no Dask scheduler answered there"),
                            ("foo", "is not a scheduler address")):
        cmd, env = _cli(*BASE[:-2], "--scheduler", address, "--connect-timeout", "2", "--store", str(store))
        rc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
        assert rc.returncode == 2 and rc.stderr.count("\n") == 1 and needle in rc.stderr, rc.stderr
    srv.close()
    assert not store.exists()


def test_foreign_or_finished_store_is_left_alone(tmp_path, capsys):
    store = tmp_path / "a.zarr"
    assert main(BASE + ["--store", str(store)]) == 0
    capsys.readouterr()
    snapshot = {p: p.read_bytes() for p in store.rglob("*") if p.is_file()}
    _fails(BASE + ["--store", str(store)], capsys, "add --resume")
    _fails(BASE + ["--store", str(store), "--set", "disks.0.mass=2", "--resume"], capsys,
           "belongs to another sweep (its case differs)")
    _fails(_with_steps(BASE, "7") + ["--store", str(store), "--resume"], capsys, "options.speeds differs")
    assert {p: p.read_bytes() for p in store.rglob("*") if p.is_file()} == snapshot
    assert main(BASE + ["--store", str(store), "--resume", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["run"]["computed"] == 0


def _with_steps(argv, n):
    i = argv.index("--steps")
    return argv[:i + 1] + [n] + argv[i + 2:]


def test_run_reports_what_it_did(tmp_path):
    info = run_sweep("model3", {MU: [0.2, 0.3, 0.4]}, [50.0, 100.0], tmp_path / "r.zarr", chunk=1)
    assert (info.n_chunks, info.done_before, info.computed, info.points) == (3, 0, 3, 3)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(1, 7), min_size=1, max_size=4), st.integers(0, 5), st.integers(1, 60))
def test_chunks_tile_the_points_once(shape, samples, chunk):
    """However a sweep is chunked, its chunks cover every point exactly once, at most ``chunk`` each."""
    from anisorotor.sweeps.space import Space, parse_distribution

    grid = tuple((f"k{i}", np.arange(float(n))) for i, n in enumerate(shape))
    sample = (("s", parse_distribution("normal:0:1")),) if samples else ()
    space = Space(grid, sample, samples, 0, chunk)
    seen = np.zeros(space.shape, int)
    for k in range(space.n_chunks):
        block = space.chunk_slices(k)
        assert 1 <= int(np.prod([s.stop - s.start for s in block])) <= chunk
        seen[block] += 1
    assert (seen == 1).all()


def test_a_floquet_sweep_row_is_its_refined_charts_grid_values_unrefined():
    """A sweep keeps a point's values on its speeds only; its Floquet row is not refined (the refinement was
    95 % of a sweep's time and none of what a point stores): every stored value equals, bit for bit, the
    refined chart's on the same speeds, and the unrefined row still says what its grid guarantees."""
    from anisorotor.analysis.floquet import FloquetChartResult
    from anisorotor.analysis.stability import FloquetMethod, chart as stability_api_chart

    rotor = load_case("flexible3-mu03")
    speeds = np.linspace(0.3, 3.0, 24)
    refined = floquet_chart(lambda _: rotor, "point", [0.0], speeds, normalized=True)
    grid = stability_api_chart(lambda _: rotor, "point", [0.0], speeds, FloquetMethod(resolution=None),
                               normalized=True)
    assert isinstance(grid, FloquetChartResult)
    for name in ("spectral_radius", "steps", "unstable", "growth", "omega1"):
        assert np.array_equal(getattr(grid, name), getattr(refined, name), equal_nan=True), name
    assert grid.points[0] == speeds.size < refined.points[0]
    assert grid.resolution[0] >= refined.resolution[0] and grid.target_resolution is None
