"""The jobs of issue 29's table, each run in a process of its own: its time, its reference, its agreement with
the full equations where it has one, and its peak memory (the process's resident maximum, from ``wait4``).

``python benchmarks/large_models.py --jobs [--quick] [JOB ...]`` runs them and prints one row per job; a job
alone is ``python benchmarks/_support/jobs.py JOB [--quick]`` (one JSON line).  ``--quick`` runs each job on a
part of its range (the row says which).  A job that runs past :data:`LIMIT` (30 minutes quick, 2 hours
whole; the environment's ``ANISOROTOR_JOB_LIMIT``, in seconds, sets another) is stopped, and its row says so.

The rotors:

* "the 200-element flatted rotor": the issue's (1.5 m steel shaft, 50 mm with flats 0.04 m apart, 200
  distributed Timoshenko elements, three 15 kg disks of 0.1 / 0.05 kg m^2 and 1e-5 m eccentricity, end bearings
  1e7 / 2e7 N/m and 500 N s/m, gravity on: :func:`benchmarks.large_periodic.cli_rotor`'s); its chart varies the
  flats' distance (``flats``, 0.040 to 0.049 m);
* the eigenvalue chart's 200-element rotor is the same one on isotropic bearings (2e7 N/m both ways), so that
  its rotating frame is time-invariant;
* ``journal-generator`` (7 elements) and its 203-element mesh (every element split in 29);
* ``response`` and ``stability`` of the 200-element rotor as :mod:`reduced_response` and
  :func:`large_periodic.cli_rotor` build it (``benchmarks/sweep.py --quick`` times the sweep's row itself).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:0] = [HERE, os.path.dirname(HERE)]  # timing, and the benchmarks beside (large_periodic)

import timing  # noqa: E402,F401  (one BLAS thread, before numpy)

import numpy as np  # noqa: E402

QUICK = "--quick" in sys.argv
#: seconds a job may run (its process is stopped past them, and its row says so)
LIMIT = float(os.environ.get("ANISOROTOR_JOB_LIMIT", 1800.0 if QUICK else 7200.0))


def _flatted(n: int, flats: float = 0.04, isotropic: bool = False):
    """The issue's flatted rotor on ``n`` elements (its disks as :func:`large_periodic.cli_rotor`'s: 15 kg, 0.1 / 0.05
    kg m^2, 1e-5 m eccentricity; gravity on), with the flats ``flats`` apart.
    """
    from anisorotor import Disk, FlattedCircle, FlexibleBearing, Rotor, ShaftElement
    from large_periodic import C_BEARING, KY, KZ, LENGTH, MAT, DIAMETER

    sec = FlattedCircle(DIAMETER, flats)
    els = [ShaftElement(LENGTH / n, sec, 0.0, MAT) for _ in range(n)]
    disks = [Disk(k * n // 4, 15.0, 0.1, 0.05, eccentricity=1e-5) for k in (1, 2, 3)]
    kz = KY if isotropic else KZ
    brg = [FlexibleBearing(node, kz, KY, C_BEARING, C_BEARING) for node in (0, n)]
    return Rotor(els, disks, brg, gravity=9.81,
                 model={"shaft": "distributed", "shear": True, "rotary_inertia": True})


def journal():
    """``stability journal-generator --from 100 --to 500`` (quick: 300-320)."""
    from anisorotor import load_case, stability

    lo, hi = (300.0, 320.0) if QUICK else (100.0, 500.0)
    t = time.perf_counter()
    res = stability(load_case("journal-generator"), lo, hi)
    return {"job": f"stability journal-generator {lo:g}-{hi:g} rad/s", "time_s": time.perf_counter() - t,
            "reference": "issue 29: killed at 23.8 GB after 268 s (100-500)",
            "result": f"{len(res.unstable)} unstable intervals, {res.scan.points} points of a {res.scan.grid_points}"
                      f"-point grid, resolution {res.scan.resolution_omega1:.2e} omega_1"}


def generator203():
    """The journal generator with every element split in 29 (203 elements), 100-500 rad/s (quick: 300-320)."""
    from anisorotor import stability
    from anisorotor import load_case

    lo, hi = (300.0, 320.0) if QUICK else (100.0, 500.0)
    rotor = load_case("journal-generator", [f"elements.{k}.divisions=29" for k in range(7)])
    t = time.perf_counter()
    try:
        res = stability(rotor, lo, hi)
        out = (f"{len(res.unstable)} unstable intervals, {res.scan.points} points, checked "
               f"{res.reduction.checked if res.reduction else None}")
    except Exception as exc:  # the row records a refusal as the result
        out = f"refused: {exc}"
    return {"job": f"stability of the 203-element generator {lo:g}-{hi:g} rad/s", "time_s": time.perf_counter() - t,
            "reference": "issue 29: 31 s, reduced speed by speed, boundaries unchecked", "result": out}


def fig218a():
    """Fig. 2.18a: the Floquet chart of flexible3-mu03, 81 x 271, default resolution (quick: 11 rows)."""
    from anisorotor import chart
    from anisorotor.cases.files import case_builder

    values = np.linspace(0.0, 0.8, 81)[:: 8 if QUICK else 1]
    t = time.perf_counter()
    ch = chart(case_builder("flexible3-mu03", "sections.flat.anisotropy"), "sections.flat.anisotropy", values,
               np.linspace(0.3, 3.0, 271), "floquet", normalized=True)
    return {"job": f"Fig. 2.18a Floquet chart {values.size} x 271", "time_s": time.perf_counter() - t,
            "reference": "issue 29: 157 s (81 rows), 7.9 s before the refinement",
            "result": f"{int(ch.points.sum())} points, resolution {float(np.max(ch.resolution)):.2e} omega_1"}


def _chart_row_check(build, values, speeds, ch, method):
    """The chart's middle row again on the unreduced equations at every tenth speed: the cells that differ."""
    from anisorotor import chart

    i, every = values.size // 2, max(1, speeds.size // 10)  # about 10 speeds: a dense eigen problem each
    full = chart(build, "flats", values[i:i + 1], speeds[::every], method, reduce=False)
    return int(np.sum(full.unstable[0] != ch.unstable[i, ::every]))


def eigen_chart200():
    """A 20 x 401 eigenvalue stability chart of a 200-element rotor (quick: 4 x 101)."""
    from anisorotor import chart

    values = np.linspace(0.040, 0.049, 4 if QUICK else 20)
    speeds = np.linspace(50.0, 350.0, 101 if QUICK else 401)

    def build(v):
        return _flatted(200, float(v), isotropic=True)

    t = time.perf_counter()
    ch = chart(build, "flats", values, speeds, "eigen")
    took = time.perf_counter() - t
    t = time.perf_counter()
    differ = _chart_row_check(build, values, speeds, ch, "eigen")
    return {"job": f"eigenvalue chart {values.size} x {speeds.size}, 200 elements", "time_s": took,
            "reference": f"the middle row unreduced at {speeds[::max(1, speeds.size // 10)].size} speeds: "
                         f"{time.perf_counter() - t:.1f} s",
            "result": f"{int(ch.unstable.sum())} unstable cells; middle row vs unreduced: {differ} cells differ"}


def floquet_chart200():
    """A 10 x 101 Floquet chart of the 200-element flatted rotor (quick: 3 x 31)."""
    from anisorotor import chart

    values = np.linspace(0.040, 0.049, 3 if QUICK else 10)
    speeds = np.linspace(50.0, 350.0, 31 if QUICK else 101)

    def build(v):
        return _flatted(200, float(v))

    t = time.perf_counter()
    ch = chart(build, "flats", values, speeds, "floquet")
    return {"job": f"Floquet chart {values.size} x {speeds.size}, 200 elements", "time_s": time.perf_counter() - t,
            "reference": "issue 29: none before",
            "result": f"{int(ch.unstable.sum())} unstable cells, {int(ch.points.sum())} points; checked on the "
                      f"unreduced equations: largest distance {ch.checked} at {ch.checked_speeds} speeds"}


def response200():
    """``response`` of the 200-element flatted rotor, 50 speeds over 50-350 rad/s (quick: 20 speeds), against the
    full-equation harmonic balance in the same run (``--no-reduce``'s, after the same reduced stability check:
    ``--no-reduce``'s own unreduced check takes hours at 200 elements), and on the 48-element mesh the peaks of both.
    Each route in a process of its own (:func:`reduced_response.run`), its peak memory its own.
    """
    from reduced_response import agreement, run

    speeds = np.linspace(50.0, 350.0, 20 if QUICK else 50)
    run("package", 4, speeds[:2])  # kernels compiled outside the time
    took, _, res, mem = run("package", 200, speeds)
    ref_took, _, _, ref_mem = run("reference", 200, speeds)
    peak, _, _, both = agreement(run("package", 48, speeds)[2], run("reference", 48, speeds)[2])
    return {"job": f"response of the 200-element flatted rotor, {speeds.size} speeds 50-350 rad/s", "time_s": took,
            "reference": f"the full-equation balance after the same check, same run: {ref_took:.1f} s, peak "
                         f"{max(ref_mem):.0f} MiB (ratio {ref_took / took:.2f}); issue 29: 49 s",
            "result": f"{int(res.stable.sum())} stable, peak {max(mem):.0f} MiB; 48 elements: peaks within "
                      f"{peak:.1e} of the full balance (relative) at the {both} speeds both call stable"}


def stability200():
    """``stability`` of the 200-element flatted rotor from its case file, 50-350 rad/s (quick: 120-150)."""
    from large_periodic import cli_rotor

    from anisorotor import stability

    lo, hi = (120.0, 150.0) if QUICK else (50.0, 350.0)
    rotor = cli_rotor(50)
    t = time.perf_counter()
    res = stability(rotor, lo, hi)
    red = res.reduction
    return {"job": f"stability of the 200-element flatted rotor {lo:g}-{hi:g} rad/s", "time_s": time.perf_counter() - t,
            "reference": "issue 29: 454 s (50-350)",
            "result": f"unstable {', '.join(f'{a:.6f}-{b:.6f}' for a, b in res.unstable)}; {res.scan.points} points, "
                      f"resolution {res.scan.resolution_omega1:.2e} omega_1; checked {red.checked:.1e} at "
                      f"{red.checked_speeds} speeds"}


JOBS = {f.__name__: f for f in (journal, generator203, fig218a, eigen_chart200, floquet_chart200, response200,
                                stability200)}


def run(name: str) -> dict:
    """Job ``name`` in a process of its own; its row, with the process's peak memory."""
    cmd = [sys.executable, os.path.abspath(__file__), name] + (["--quick"] if QUICK else [])
    t = time.perf_counter()
    with tempfile.TemporaryFile("w+") as out:
        proc = subprocess.Popen(cmd, stdout=out, text=True, env=dict(os.environ, ANISOROTOR_JOB=name))
        while (done := os.wait4(proc.pid, os.WNOHANG))[0] == 0 and time.perf_counter() - t < LIMIT:
            time.sleep(0.5)
        if done[0] == 0:  # past its limit: stopped, and its row says so
            proc.kill()
            done = os.wait4(proc.pid, 0)
        _, status, usage = done
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        lines = [x for x in out.read().splitlines() if x.startswith("{")]
    took = time.perf_counter() - t
    failed = {"job": name, "time_s": took,
              "result": f"stopped at the limit of {LIMIT:.0f} s" if took >= LIMIT else f"exit {proc.returncode}"}
    row = json.loads(lines[-1]) if proc.returncode == 0 and lines else failed
    row["peak_mb"] = usage.ru_maxrss / 1024  # kilobytes on Linux
    return row


def main(names) -> None:
    unknown = [n for n in names if n not in JOBS]
    if unknown:
        sys.exit(f"jobs: no job {', '.join(unknown)} (one of {', '.join(JOBS)})")
    for name in names or list(JOBS):
        r = run(name)
        print(f"{r['job']}: {r.get('time_s', float('nan')):.1f} s, peak {r['peak_mb']:.0f} MB; {r['result']}; "
              f"reference: {r.get('reference', '-')}", flush=True)


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if len(args) == 1 and args[0] in JOBS and os.environ.get("ANISOROTOR_JOB") == args[0]:
        print(json.dumps(JOBS[args[0]]()))  # the child run() started
    else:
        main(args)
