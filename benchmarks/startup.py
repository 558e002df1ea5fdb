"""Benchmark: start-up as a new user meets it, in a fresh virtual environment this script makes itself.

It makes a virtual environment in a temporary folder (``python -m venv``), installs the repository into it
with pip, non-editable, under ``constraints.txt`` (``.[ross]``, or ``.`` with ``--no-ross``), and times, each
command in a new process started from a neutral folder (so that nothing is imported from the checkout),
wall time including the interpreter's start:

* the first and the second ``anisorotor floquet flexible3-mu03 --speed 150`` and
  ``anisorotor simulate model3 --speed 100 --duration 0.1`` (the first ones compile numba's kernels: nothing
  is cached in a fresh install);
* ``python -c "import anisorotor"`` and the warm command line: ``modal model3 --speed 100``, ``--version``,
  ``--help`` (minimum of ``--reps`` runs);
* the references: ``python -c "import numpy, scipy.linalg"`` (the floor of any scientific Python command) and,
  where the ``ross`` extra installed, ``import ross`` and ROSS's first and second ``run_modal`` of an 8-node
  rotor with two disks on anisotropic bearings, in one process (the same figures as ours: import, first
  answer, warm answer).

Prints every figure, each goal of issue 28 with its limit, the ratios with their references named, and last
``speedup: X``: ROSS's first answer (its import, the rotor and the first ``run_modal``, one process) over
ours (``anisorotor modal model3 --speed 100``, a whole process), or against the numpy+scipy floor where ROSS
is not installed.  This is a benchmark, not a test: it needs the package registries (pip) and minutes.

    python benchmarks/startup.py [--reps 5] [--no-ross] [--keep] [--venv DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: issue 28's goals (s): the first runs after install, the import, the warm command line
GOALS = {"first floquet": 5.0, "first simulate": 5.0, "import anisorotor": 0.4, "warm modal": 0.8,
         "--version": 0.3, "--help": 0.3}

ROSS_PROBE = """
import json, time
t0 = time.perf_counter()
import ross as rs
t1 = time.perf_counter()
steel = rs.Material(name="startup_steel", rho=7810, E=211e9, G_s=81.2e9)
shaft = [rs.ShaftElement(L=0.25, idl=0.0, odl=0.05, material=steel) for _ in range(6)]
disks = [rs.DiskElement.from_geometry(n=2, material=steel, width=0.07, i_d=0.05, o_d=0.28),
         rs.DiskElement.from_geometry(n=4, material=steel, width=0.07, i_d=0.05, o_d=0.35)]
bearings = [rs.BearingElement(n=0, kxx=1e6, kyy=8e5, cxx=0), rs.BearingElement(n=6, kxx=1e6, kyy=8e5, cxx=0)]
rotor = rs.Rotor(shaft, disks, bearings)
t2 = time.perf_counter()
rotor.run_modal(speed=100.0)
t3 = time.perf_counter()
rotor.run_modal(speed=100.5)
t4 = time.perf_counter()
print(json.dumps({"import": t1 - t0, "rotor": t2 - t1, "first": t3 - t2, "second": t4 - t3}))
"""


def _env() -> dict:
    """The environment of a user's shell: none of this checkout's or numba's overrides."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR", "VIRTUAL_ENV")}
    return env


def _timed(cmd, cwd) -> tuple[float, str]:
    """Wall time of one process, and its stderr (the compile notice is there)."""
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, env=_env(), capture_output=True, text=True, timeout=1800)
    dt = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(map(str, cmd))}: exit {proc.returncode}\n{proc.stderr[-2000:]}")
    return dt, proc.stderr


def _best(cmd, cwd, reps) -> float:
    return min(_timed(cmd, cwd)[0] for _ in range(reps))


def make_venv(where: Path, ross: bool) -> tuple[Path, bool]:
    """A fresh virtual environment with the repository installed (non-editable); whether ROSS is in it."""
    subprocess.run([sys.executable, "-m", "venv", str(where)], check=True)
    py = where / "bin" / "python"
    base = [str(py), "-m", "pip", "install", "-q", "-c", str(ROOT / "constraints.txt")]
    t0 = time.perf_counter()
    if ross:
        proc = subprocess.run(base + [f"{ROOT}[ross]"], env=_env(), capture_output=True, text=True)
        if proc.returncode == 0:
            print(f"installed .[ross] in {time.perf_counter() - t0:.0f} s")
            return py, True
        print(f"the ross extra did not install ({proc.stderr.strip().splitlines()[-1:]}); without it")
    subprocess.run(base + [str(ROOT)], env=_env(), check=True)
    print(f"installed . in {time.perf_counter() - t0:.0f} s")
    return py, False


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=5, help="runs of each warm figure (the minimum is shown)")
    ap.add_argument("--no-ross", dest="ross", action="store_false", help="no ROSS reference")
    ap.add_argument("--keep", action="store_true", help="keep the virtual environment (its path is printed)")
    ap.add_argument("--venv", type=Path, help="where to make the environment (must not exist; default: a "
                                              "temporary folder)")
    args = ap.parse_args()
    if args.reps < 1:
        ap.error(f"--reps: at least 1, got {args.reps}")
    if args.venv is not None and args.venv.exists():
        ap.error(f"--venv: {args.venv} exists; give a new folder (the point is a fresh install)")
    top = Path(tempfile.mkdtemp(prefix="anisorotor-startup-"))
    where = args.venv or top / "venv"
    try:
        py, have_ross = make_venv(where, args.ross)
        cli = [str(py), "-m", "anisorotor"]
        cwd = top  # a folder without the checkout: the installed package is the one imported
        floquet = cli + ["floquet", "flexible3-mu03", "--speed", "150"]
        simulate = cli + ["simulate", "model3", "--speed", "100", "--duration", "0.1"]
        fig = {}
        fig["first floquet"], note_f = _timed(floquet, cwd)
        fig["second floquet"], _ = _timed(floquet, cwd)
        fig["first simulate"], note_s = _timed(simulate, cwd)
        fig["second simulate"], _ = _timed(simulate, cwd)
        fig["import anisorotor"] = _best([str(py), "-c", "import anisorotor"], cwd, args.reps)
        fig["warm modal"] = _best(cli + ["modal", "model3", "--speed", "100"], cwd, args.reps)
        fig["--version"] = _best(cli + ["--version"], cwd, args.reps)
        fig["--help"] = _best(cli + ["--help"], cwd, args.reps)
        fig["python start"] = _best([str(py), "-c", "pass"], cwd, args.reps)
        fig["import numpy, scipy.linalg"] = _best([str(py), "-c", "import numpy, scipy.linalg"], cwd, args.reps)
        ross = None
        if have_ross:
            t0 = time.perf_counter()
            proc = subprocess.run([str(py), "-c", ROSS_PROBE], cwd=cwd, env=_env(), capture_output=True, text=True,
                                  timeout=1800)
            if proc.returncode == 0:
                ross = json.loads(proc.stdout.strip().splitlines()[-1])
                ross["process"] = time.perf_counter() - t0
            else:
                print(f"ROSS probe failed: {proc.stderr.strip().splitlines()[-1:]}")
        print(f"Python {sys.version.split()[0]}, {os.cpu_count()} cores, load average "
              f"{', '.join(f'{x:.1f}' for x in os.getloadavg())} (wall times, each a new process)")
        for line in (note_f, note_s):
            if line.strip():
                print(f"  the first run said: {line.strip()}")
        for name, t in fig.items():
            goal = GOALS.get(name)
            verdict = f"  (goal <= {goal:g} s: {'met' if t <= goal else 'NOT met'})" if goal else ""
            print(f"{name:28s} {t:8.3f} s{verdict}")
        base = fig["import numpy, scipy.linalg"]
        print(f"ratio vs import numpy, scipy.linalg, import anisorotor: {base / fig['import anisorotor']:.2f}")
        print(f"ratio vs import numpy, scipy.linalg, warm modal command: {base / fig['warm modal']:.2f}")
        speedup = base / fig["warm modal"]
        if ross is not None:
            first = ross["import"] + ross["rotor"] + ross["first"]
            print(f"ROSS: import {ross['import']:.3f} s, rotor {ross['rotor']:.3f} s, first run_modal "
                  f"{ross['first']:.3f} s, second run_modal {ross['second']:.3f} s, whole process "
                  f"{ross['process']:.3f} s")
            print(f"ratio vs import ross, import anisorotor: {ross['import'] / fig['import anisorotor']:.1f}")
            print(f"ratio vs ROSS first answer (import, rotor, first run_modal), warm modal command: "
                  f"{first / fig['warm modal']:.1f}")
            print(f"ratio vs ROSS second run_modal (in process), warm modal command (a whole process): "
                  f"{ross['second'] / fig['warm modal']:.2f}")
            speedup = first / fig["warm modal"]
        if args.keep:
            print(f"kept: {where}")
        print(f"speedup: {speedup:.2f}")
    finally:
        if not args.keep:
            shutil.rmtree(top, ignore_errors=True)
            if args.venv is not None:
                shutil.rmtree(args.venv, ignore_errors=True)


if __name__ == "__main__":
    main()
