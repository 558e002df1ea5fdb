"""Every option of every subcommand either changes what the command produces or is refused.

One row per (subcommand, option): the command without and with the option, and what must happen:
``differs`` (both succeed, the outputs differ), ``file`` (the option writes the file it names),
``refused`` (exit status 2 and one line naming the option) or ``quiet`` (the progress bar goes).
A coverage test checks that the table names every option the parser offers, so an option added
without a row fails here.
"""

from __future__ import annotations

import io
import sys

import numpy as np
import pytest

from anisorotor.cli import build_parser, main

M3, F3, FR, M1, M7 = "model3", "flexible3-mu03", "friswell-5.9.1", "model1", "model7"
OUT = "{tmp}/out.csv"
PLOT = "{tmp}/fig.png"

FLOQ = ["floquet", F3, "--speed", "140", "--json"]
# above 100 states (reduced by default), on few fixed steps to keep it cheap
FLOQ_L = FLOQ + ["--steps", "16", "--accuracy", "1e-4", "--set", 'model.shaft="distributed"', "--set",
                 "material.density=7800", "--set", "elements.0.divisions=11"]
MODAL = ["modal", FR, "--speed", "300", "--json"]
STAB = ["stability", M3, "--from", "0", "--to", "400", "--json"]
STAB_F = ["stability", F3, "--from", "80", "--to", "100", "--grid", "21", "--json"]
# above 100 states, time-invariant: the eigenvalue scan reduced by default
STAB_L = STAB + ["--grid", "41", "--set", 'model.shaft="distributed"', "--set", "material.density=7800", "--set",
                 "elements.0.divisions=14"]
CAMP = ["campbell", M3, "--from", "0", "--to", "300", "--steps", "11", "--json"]
CAMP_FR = ["campbell", FR, "--from", "0", "--to", "300", "--steps", "5", "--json"]
CHART = ["chart", M3, "--vary", "sections.flat.anisotropy=0.2:0.4:2", "--from", "0.5", "--to", "1.5", "--steps", "11",
         "--normalized", "--json"]
CHART_L = CHART + ["--set", 'model.shaft="distributed"', "--set", "material.density=7800", "--set",
                   "elements.0.divisions=14"]  # rows above 100 states: reduced by default
SIM = ["simulate", M1, "--accelerate", "551", "--to", "60", "--json"]
SMAP = ["spectral-map", M7, "--from", "30", "--to", "60", "--steps", "3", "--revolutions", "8", "--json"]
SGRAM = ["spectrogram", M1, "--accelerate", "551", "--to", "100", "--limit", "1", "--out", OUT]
SW = ["sweep", M3, "--vary", "sections.flat.anisotropy=0.2:0.4:2", "--from", "0.5", "--to", "1.5", "--steps", "11",
      "--normalized", "--json", "--in-process", "--store", "{tmp}/a.zarr"]
MC = SW + ["--sample", "disks.0.mass=uniform:1:2", "--samples", "3", "--what", "onset"]
ORBIT = ["orbit", M3, "--speed", "50", "--revolutions", "6", "--out", OUT]
# an intermittent rub under gravity: the orbit's harmonics matter
BRANCH = ["orbit-branch", "jeffcott-rub", "--from", "100", "--to", "104", "--harmonics", "2", "--set", "gravity=9.81",
          "--json"]
RIG_C = ["simulate", "test-rig-contact", "--speed", "420", "--duration", "0.5", "--json"]
# a rotor saved by ROSS 2.3 (tests/data; its bearing tables are ROSS splines over 5 speeds)
IMP = ["import-ross", str(__import__("pathlib").Path(__file__).parent / "data" / "ross23_rotor.toml")]
RESP = ["response", F3, "--speed", "60", "--json"]
RESP_S = ["response", M7, "--from", "30", "--to", "60", "--steps", "4", "--json"]
# above 100 states (reduced by default): a distributed model1 (time-invariant) and flexible3 (periodic)
SIM_L = ["simulate", M1, "--speed", "50", "--duration", "0.01", "--json", "--set", 'model.shaft="distributed"', "--set",
         "material.density=7800", "--set", "elements.0.divisions=7", "--set", "elements.1.divisions=7"]
RESP_L = RESP + ["--set", 'model.shaft="distributed"', "--set", "material.density=7800", "--set",
                 "elements.0.divisions=11"]


def _with(base, *extra, drop=()):
    out, skip = [], 0
    for a in base:
        if skip:
            skip -= 1
            continue
        if a in drop:
            skip = 0 if a in ("--json", "--normalized", "--in-process") else 1
            continue
        out.append(a)
    return out + list(extra)


def _set(base, opt, value):
    i = base.index(opt)
    return base[:i + 1] + [value] + base[i + 2:]


def _b(argv):
    """The same sweep into a second store (the first belongs to the base run)."""
    return _set(argv, "--store", "{tmp}/b.zarr")


ROWS = {
    ("floquet", "--set"): (FLOQ, FLOQ + ["--set", "sections.flat.anisotropy=0.5"], "differs"),
    ("floquet", "--speed"): (FLOQ, _set(FLOQ, "--speed", "120"), "differs"),
    ("floquet", "--frame"): (FLOQ, FLOQ + ["--frame", "fixed"], "differs"),
    ("floquet", "--steps"): (FLOQ, FLOQ + ["--steps", "64"], "differs"),
    ("floquet", "--accuracy"): (FLOQ, FLOQ + ["--accuracy", "1e-4"], "differs"),
    ("floquet", "--tol"): (FLOQ, FLOQ + ["--tol", "0.5"], "differs"),
    ("floquet", "--json"): (_with(FLOQ, drop=["--json"]), FLOQ, "differs"),
    ("floquet", "--plot"): (FLOQ, FLOQ + ["--plot", PLOT], "file"),
    ("floquet", "--out"): (FLOQ, FLOQ + ["--out", OUT], "file"),
    # unreduced on fixed steps, the accuracy has nothing to choose (refused): left out
    ("floquet", "--no-reduce"): (FLOQ_L, _with(FLOQ_L, "--no-reduce", drop=["--accuracy"]), "differs"),
    ("check", "--set"): (["check", M3, "--json"], ["check", M3, "--json", "--set", "disks.0.mass=2"], "differs"),
    ("check", "--json"): (["check", M3], ["check", M3, "--json"], "differs"),
    ("modal", "--set"): (MODAL, MODAL + ["--set", "material.young_modulus=2e11"], "differs"),
    ("modal", "--speed"): (MODAL, _set(MODAL, "--speed", "100"), "differs"),
    ("modal", "--frame"): (MODAL, MODAL + ["--frame", "fixed"], "differs"),
    ("modal", "--json"): (_with(MODAL, drop=["--json"]), MODAL, "differs"),
    ("modal", "--out"): (MODAL, MODAL + ["--out", OUT], "file"),
    ("modal", "--plot"): (MODAL, MODAL + ["--plot", PLOT], "file"),
    ("modal", "--modes"): (MODAL, MODAL + ["--modes", "2"], "differs"),
    ("modal", "--near"): (MODAL + ["--modes", "2"], MODAL + ["--modes", "2", "--near", "700"], "differs"),
    ("modal", "--solver"): (MODAL, MODAL + ["--solver", "sparse"], "refused"),
    ("stability", "--set"): (STAB, STAB + ["--set", "sections.flat.anisotropy=0.5"], "differs"),
    ("stability", "--from"): (STAB, _set(STAB, "--from", "120"), "differs"),
    ("stability", "--to"): (STAB, _set(STAB, "--to", "120"), "differs"),
    ("stability", "--method"): (STAB, _set(STAB, "--from", "100") + ["--method", "floquet", "--grid", "11"], "differs"),
    ("stability", "--grid"): (_with(STAB_F, drop=["--grid"]), STAB_F, "differs"),
    ("stability", "--frame"): (STAB, STAB + ["--frame", "fixed"], "refused"),
    ("stability", "--resolution"): (STAB_F, STAB_F + ["--resolution", "0.1"], "differs"),
    ("stability", "--quiet"): (STAB_F, STAB_F + ["--quiet"], "quiet"),
    ("stability", "--json"): (_with(STAB, drop=["--json"]), STAB, "differs"),
    ("stability", "--plot"): (STAB, STAB + ["--plot", PLOT], "file"),
    ("stability", "--out"): (STAB, STAB + ["--out", OUT], "file"),
    ("stability", "--no-reduce"): (STAB_L, STAB_L + ["--no-reduce"], "differs"),
    ("stability", "--no-reduce with --method hill"): (STAB_F, STAB_F + ["--method", "hill", "--no-reduce"], "refused"),
    ("campbell", "--set"): (CAMP, CAMP + ["--set", "disks.0.mass=2"], "differs"),
    ("campbell", "--from"): (CAMP, _set(CAMP, "--from", "100"), "differs"),
    ("campbell", "--to"): (CAMP, _set(CAMP, "--to", "200"), "differs"),
    ("campbell", "--steps"): (CAMP, _set(CAMP, "--steps", "7"), "differs"),
    ("campbell", "--frame"): (CAMP, CAMP + ["--frame", "fixed"], "refused"),
    ("campbell", "--json"): (_with(CAMP, drop=["--json"]), CAMP, "differs"),
    ("campbell", "--plot"): (CAMP, CAMP + ["--plot", PLOT], "file"),
    ("campbell", "--out"): (CAMP, CAMP + ["--out", OUT], "file"),
    ("campbell", "--modes"): (CAMP_FR, CAMP_FR + ["--modes", "2"], "differs"),
    ("campbell", "--below"): (CAMP_FR, CAMP_FR + ["--below", "300"], "differs"),
    ("campbell", "--solver"): (CAMP_FR, CAMP_FR + ["--solver", "dense"], "refused"),
    ("chart", "--no-reduce"): (CHART_L, CHART_L + ["--no-reduce"], "differs"),
    ("chart", "--no-reduce with --method hill"): (CHART, CHART + ["--method", "hill", "--no-reduce"], "refused"),
    ("chart", "--set"): (CHART, CHART + ["--set", "disks.0.mass=2"], "differs"),
    ("chart", "--vary"): (CHART, _set(CHART, "--vary", "sections.flat.anisotropy=0.5:0.6:2"), "differs"),
    ("chart", "--from"): (CHART, _set(CHART, "--from", "0.8"), "differs"),
    ("chart", "--to"): (CHART, _set(CHART, "--to", "1.2"), "differs"),
    ("chart", "--steps"): (CHART, _set(CHART, "--steps", "5"), "differs"),
    ("chart", "--normalized"): (_with(CHART, "--from", "50", "--to", "150", drop=["--normalized", "--from", "--to"]),
                                _with(CHART, "--from", "50", "--to", "150", "--normalized", drop=["--normalized",
                                                                                                  "--from", "--to"]),
                                "differs"),
    ("chart", "--method"): (CHART, CHART + ["--method", "floquet"], "differs"),
    ("chart", "--resolution"): (CHART + ["--method", "floquet"], CHART + ["--method", "floquet", "--resolution", "0.1"],
                                "differs"),
    ("chart", "--quiet"): (CHART, CHART + ["--quiet"], "quiet"),
    ("chart", "--json"): (_with(CHART, drop=["--json"]), CHART, "differs"),
    ("chart", "--plot"): (CHART, CHART + ["--plot", PLOT], "file"),
    ("chart", "--out"): (CHART, CHART + ["--out", OUT], "file"),
    ("draw", "--set"): (["draw", M3, "--plot", PLOT], ["draw", M3, "--plot", PLOT, "--set",
                                                       "elements.1.orientation_deg=80"], "differs"),
    ("draw", "--plot"): (["draw", M3, "--plot", "{tmp}/a.png"], ["draw", M3, "--plot", PLOT], "file"),
    ("simulate", "--set"): (SIM, SIM + ["--set", "disks.0.mass=2"], "differs"),
    ("simulate", "--speed"): (SIM, ["simulate", M1, "--speed", "50", "--duration", "0.05", "--json"], "differs"),
    ("simulate", "--accelerate"): (SIM, _set(SIM, "--accelerate", "300"), "differs"),
    ("simulate", "--torque"): (SIM, ["simulate", M1, "--torque", "0.5", "--duration", "0.05", "--json"], "differs"),
    ("simulate", "--from"): (SIM, SIM + ["--from", "10"], "differs"),
    ("simulate", "--to"): (SIM, _set(SIM, "--to", "80"), "differs"),
    ("simulate", "--duration"): (SIM, SIM + ["--duration", "0.05"], "differs"),
    ("simulate", "--limit"): (SIM, SIM + ["--limit", "1e-6"], "differs"),
    ("simulate", "--method"): (SIM, SIM + ["--method", "dopri5"], "differs"),
    ("simulate", "--dt"): (SIM, SIM + ["--dt", "1e-4"], "differs"),
    ("simulate", "--rtol"): (SIM, SIM + ["--rtol", "1e-6"], "refused"),  # RK4 has a fixed step
    # dopri5 steps between the output times, which --dt spaces (by default the RK4 step: then it seldom adapts)
    ("simulate", "--rtol with dopri5"): (SIM + ["--method", "dopri5", "--dt", "5e-3", "--out", OUT],
                                         SIM + ["--method", "dopri5", "--dt", "5e-3", "--out", OUT, "--rtol", "1e-12"],
                                         "differs"),
    ("simulate", "--no-gravity"): (SIM, SIM + ["--no-gravity"], "differs"),
    ("simulate", "--no-reduce"): (SIM_L, SIM_L + ["--no-reduce"], "differs"),
    ("simulate", "--accuracy"): (SIM_L, SIM_L + ["--accuracy", "1e-5"], "differs"),  # newmark by default
    ("simulate", "--accuracy with --method rk4"): (SIM_L + ["--method", "rk4"],
                                                   SIM_L + ["--method", "rk4", "--accuracy", "1e-10"], "differs"),
    ("simulate", "--method newmark"): (SIM_L + ["--method", "rk4"], SIM_L + ["--method", "newmark"], "differs"),
    ("simulate", "--method newmark on a massless shaft"): (SIM, SIM + ["--method", "newmark"], "refused"),
    ("simulate", "--accuracy with --no-reduce"): (SIM_L, SIM_L + ["--no-reduce", "--accuracy", "1e-4"], "refused"),
    ("simulate", "--out"): (SIM, SIM + ["--out", OUT], "file"),
    ("simulate", "--plot"): (SIM, SIM + ["--plot", PLOT], "file"),
    ("simulate", "--json"): (_with(SIM, drop=["--json"]), SIM, "differs"),
    ("simulate", "--quiet"): (SIM, SIM + ["--quiet"], "quiet"),
    ("spectral-map", "--set"): (SMAP, SMAP + ["--set", "disks.0.mass=2"], "differs"),
    ("spectral-map", "--from"): (SMAP, _set(SMAP, "--from", "40"), "differs"),
    ("spectral-map", "--to"): (SMAP, _set(SMAP, "--to", "50"), "differs"),
    ("spectral-map", "--steps"): (SMAP, _set(SMAP, "--steps", "2"), "differs"),
    ("spectral-map", "--hz"): (SMAP, SMAP + ["--hz"], "differs"),
    ("spectral-map", "--revolutions"): (SMAP, _set(SMAP, "--revolutions", "12"), "differs"),
    ("spectral-map", "--disk"): (SMAP, SMAP + ["--disk", "0"], "differs"),
    ("spectral-map", "--plot"): (SMAP, SMAP + ["--plot", PLOT], "file"),
    ("spectral-map", "--out"): (SMAP, SMAP + ["--out", "{tmp}/map.csv"], "file"),
    ("spectral-map", "--json"): (_with(SMAP, drop=["--json"]), SMAP, "differs"),
    ("spectral-map", "--quiet"): (SMAP, SMAP + ["--quiet"], "quiet"),
    ("spectrogram", "--set"): (SGRAM, SGRAM + ["--set", "disks.0.mass=2"], "differs"),
    ("spectrogram", "--accelerate"): (SGRAM, _set(SGRAM, "--accelerate", "300"), "differs"),
    ("spectrogram", "--from"): (SGRAM, SGRAM + ["--from", "20"], "differs"),
    ("spectrogram", "--to"): (SGRAM, _set(SGRAM, "--to", "80"), "differs"),
    ("spectrogram", "--limit"): (SGRAM, _set(SGRAM, "--limit", "1.2e-3"), "differs"),
    ("spectrogram", "--disk"): (["spectrogram", M7, "--accelerate", "1000", "--to", "100", "--limit", "1", "--out",
                                 OUT], ["spectrogram", M7, "--accelerate", "1000", "--to", "100", "--limit", "1",
                                        "--out", OUT, "--disk", "0"], "differs"),
    ("spectrogram", "--window"): (SGRAM, SGRAM + ["--window", "0.01"], "differs"),
    ("spectrogram", "--fmax"): (SGRAM + ["--plot", PLOT], SGRAM + ["--plot", PLOT, "--fmax", "10"], "differs"),
    ("spectrogram", "--plot"): (SGRAM, SGRAM + ["--plot", PLOT], "file"),
    ("spectrogram", "--out"): (_with(SGRAM, "--plot", PLOT, drop=["--out"]), SGRAM + ["--plot", PLOT], "file"),
    ("spectrogram", "--quiet"): (SGRAM, SGRAM + ["--quiet"], "quiet"),
    ("sweep", "--set"): (SW, _b(SW) + ["--set", "disks.0.mass=2"], "differs"),
    ("sweep", "--vary"): (SW, _b(_set(SW, "--vary", "sections.flat.anisotropy=0.5:0.6:2")), "differs"),
    ("sweep", "--sample"): (SW, _b(SW) + ["--sample", "disks.0.mass=uniform:1:2", "--samples", "2"], "differs"),
    ("sweep", "--samples"): (MC, _b(_set(MC, "--samples", "4")), "differs"),
    ("sweep", "--seed"): (MC, _b(MC) + ["--seed", "1"], "differs"),
    ("sweep", "--from"): (SW, _b(_set(SW, "--from", "0.8")), "differs"),
    ("sweep", "--to"): (SW, _b(_set(SW, "--to", "1.2")), "differs"),
    ("sweep", "--steps"): (SW, _b(_set(SW, "--steps", "5")), "differs"),
    ("sweep", "--normalized"): (_with(SW, "--from", "50", "--to", "150", drop=["--normalized", "--from", "--to"]),
                                _b(_with(SW, "--from", "0.5", "--to", "1.5", drop=["--from", "--to"])), "differs"),
    ("sweep", "--method"): (SW, _b(SW) + ["--method", "floquet"], "differs"),
    ("sweep", "--what"): (SW, _b(SW) + ["--what", "onset"], "differs"),
    ("sweep", "--store"): (SW, _set(SW, "--store", "{tmp}"), "refused"),  # a folder that is not a sweep store
    ("sweep", "--workers"): (SW, _b(_with(SW, "--workers", "1", drop=["--in-process"])), "differs"),
    ("sweep", "--scheduler"): (SW, _b(_with(SW, "--scheduler", "tcp://127.0.0.1:9", "--connect-timeout", "1",
                                             drop=["--in-process"])), "refused"),
    ("sweep", "--connect-timeout"): (SW, _b(SW) + ["--connect-timeout", "0"], "refused"),
    ("sweep", "--in-process"): (_with(SW, "--workers", "1", drop=["--in-process"]), _b(SW), "differs"),
    ("sweep", "--chunk"): (SW, _b(SW) + ["--chunk", "2"], "differs"),  # one chunk, not two
    ("sweep", "--resume"): (SW, SW + ["--resume"], "differs"),  # the second run finds every chunk done
    ("sweep", "--plot"): (SW, _b(SW) + ["--plot", PLOT], "file"),
    ("sweep", "--json"): (_with(SW, drop=["--json"]), _b(SW), "differs"),
    ("sweep", "--quiet"): (_with(SW, drop=["--json"]), _b(_with(SW, "--quiet", drop=["--json"])), "quiet"),
    ("orbit", "--set"): (ORBIT, ORBIT + ["--set", "disks.0.mass=2"], "differs"),
    ("orbit", "--speed"): (ORBIT, _set(ORBIT, "--speed", "80"), "differs"),
    ("orbit", "--revolutions"): (ORBIT, _set(ORBIT, "--revolutions", "8"), "differs"),
    ("orbit", "--show"): (ORBIT + ["--plot", PLOT], ORBIT + ["--plot", PLOT, "--show", "1"], "differs"),
    ("orbit", "--limit"): (ORBIT, ORBIT + ["--limit", "1e-6"], "differs"),
    ("orbit", "--plot"): (ORBIT, ORBIT + ["--plot", PLOT], "file"),
    ("orbit", "--out"): (_with(ORBIT, "--plot", PLOT, drop=["--out"]), ORBIT + ["--plot", PLOT], "file"),
    ("orbit", "--quiet"): (ORBIT, ORBIT + ["--quiet"], "quiet"),
    ("import-ross", "--out"): (IMP, IMP + ["--out", "{tmp}/case.toml"], "file"),
    ("import-ross", "--speed"): (IMP, IMP + ["--speed", "300"], "differs"),
    ("import-ross", "--resample"): (IMP, IMP + ["--resample", "3"], "differs"),
    ("import-ross", "--rtol"): (IMP, IMP + ["--rtol", "1e-4"], "differs"),
    ("import-ross", "--speed nan"): (IMP, IMP + ["--speed", "nan"], "refused"),
    ("response", "--set"): (RESP, RESP + ["--set", "disks.0.mass=2"], "differs"),
    ("response", "--speed"): (RESP, _set(RESP, "--speed", "70"), "differs"),
    ("response", "--from"): (RESP_S, _set(RESP_S, "--from", "40"), "differs"),
    ("response", "--to"): (RESP_S, _set(RESP_S, "--to", "50"), "differs"),
    ("response", "--steps"): (RESP_S, _set(RESP_S, "--steps", "3"), "differs"),
    ("response", "--orders"): (RESP, RESP + ["--orders", "5"], "differs"),
    ("response", "--harmonics"): (RESP, RESP + ["--harmonics", "2"], "differs"),
    ("response", "--no-gravity"): (RESP, RESP + ["--no-gravity"], "differs"),
    ("response", "--no-unbalance"): (RESP, RESP + ["--no-unbalance"], "differs"),
    ("response", "--no-reduce"): (RESP_L, RESP_L + ["--no-reduce"], "differs"),
    ("response", "--accuracy"): (RESP_L, RESP_L + ["--accuracy", "1e-3"], "differs"),
    ("response", "--json"): (_with(RESP, drop=["--json"]), RESP, "differs"),
    ("response", "--out"): (RESP, RESP + ["--out", OUT], "file"),
    ("response", "--plot"): (RESP, RESP + ["--plot", PLOT], "file"),
    ("response", "--kind"): (RESP + ["--plot", PLOT], RESP + ["--plot", PLOT, "--kind", "polar"], "differs"),
    ("response", "--node"): (RESP_S + ["--plot", PLOT], RESP_S + ["--plot", PLOT, "--node", "2"], "differs"),
    ("response", "--quiet"): (_with(RESP_S, drop=["--json"]), _with(RESP_S, "--quiet", drop=["--json"]), "quiet"),
    ("orbit-branch", "--set"): (BRANCH, BRANCH + ["--set", "disks.0.eccentricity=0.00015"], "differs"),
    ("orbit-branch", "--from"): (BRANCH, _set(BRANCH, "--from", "98"), "differs"),
    ("orbit-branch", "--to"): (BRANCH, _set(BRANCH, "--to", "106"), "differs"),
    ("orbit-branch", "--harmonics"): (BRANCH, _set(BRANCH, "--harmonics", "4"), "differs"),
    ("orbit-branch", "--max-points"): (BRANCH, BRANCH + ["--max-points", "2"], "differs"),
    ("orbit-branch", "--json"): (_with(BRANCH, drop=["--json"]), BRANCH, "differs"),
    ("orbit-branch", "--out"): (BRANCH, BRANCH + ["--out", OUT], "file"),
    ("orbit-branch", "--plot"): (BRANCH, BRANCH + ["--plot", PLOT], "file"),
    ("orbit-branch", "--node"): (BRANCH + ["--plot", PLOT], BRANCH + ["--plot", PLOT, "--node", "2"], "refused"),
    ("orbit-branch", "--quiet"): (_with(BRANCH, drop=["--json"]), _with(BRANCH, "--quiet", drop=["--json"]),
                                  "quiet"),
    ("simulate", "--contact-gap"): (RIG_C, RIG_C + ["--contact-gap", "0.001"], "differs"),
    ("simulate", "--contact-gap without contacts"): (SIM, SIM + ["--contact-gap", "0.01"], "refused"),
    # that it compiles only the one named: tests/test_startup.py
    ("warm-up", "--only"): (["warm-up", "--only", "dopri5"], ["warm-up", "--only", "floquet"], "differs"),
}
#: options checked elsewhere: reproduce's (test_reproduce_options below) and the positional case
ELSEWHERE = {("reproduce", "--quiet"), ("reproduce", "--out"), ("reproduce", "--quick"),
             # --force lifts the bound on the estimated time: tests/test_cli_edges.py, every command that has it
             *((c, "--force") for c in ("stability", "chart", "simulate", "spectral-map", "spectrogram", "orbit",
                                        "response", "orbit-branch", "sweep", "reproduce")),
             # serve runs until stopped: test_serve_options below (and tests/test_app.py, the real server)
             ("serve", "--host"), ("serve", "--port"), ("serve", "--no-browser"), ("serve", "--token")}


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def _run(argv, tmp_path, monkeypatch, tty=False):
    argv = [a.format(tmp=tmp_path) for a in argv]
    err = _Terminal() if tty else io.StringIO()
    out = io.StringIO()
    monkeypatch.setattr(sys, "stdout", out)
    monkeypatch.setattr(sys, "stderr", err)
    try:
        rc = main(argv)
    except SystemExit as exc:
        rc = exc.code
    files = {p.name: p.read_bytes() for p in sorted(tmp_path.iterdir()) if p.is_file()}
    for p in tmp_path.iterdir():
        if p.is_file():
            p.unlink()
    return rc, out.getvalue(), err.getvalue(), files


def _offered_options():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, sp in sub.choices.items():
        for action in sp._actions:
            if action.option_strings and action.dest != "help":
                yield name, action.option_strings[-1]


def test_every_option_has_a_row():
    missing = [o for o in _offered_options() if o not in ROWS and o not in ELSEWHERE]
    assert not missing, f"options without a test of their effect: {missing}"


#: the base commands' results, by (command line, on a terminal): many rows share one base command (the same
#: simulate line is the base of 15), which gives the same output each time; only those that write no file (no
#: {tmp} in them), so that a cached result holds no other test's paths
_BASE_RUNS: dict = {}


def _base_run(argv, tmp_path, monkeypatch, tty=False):
    if any("{tmp}" in a for a in argv):
        return _run(argv, tmp_path, monkeypatch, tty)
    key = (tuple(argv), tty)
    if key not in _BASE_RUNS:
        _BASE_RUNS[key] = _run(argv, tmp_path, monkeypatch, tty)
    return _BASE_RUNS[key]


@pytest.mark.parametrize("key", sorted(ROWS), ids=lambda k: f"{k[0]} {k[1]}")
def test_option_acts_or_is_refused(key, tmp_path, monkeypatch):
    base, variant, kind = ROWS[key]
    if kind == "quiet":
        rc0, _, err0, _ = _base_run(base, tmp_path, monkeypatch, tty=True)
        rc1, _, err1, _ = _run(variant, tmp_path, monkeypatch, tty=True)
        assert rc0 == rc1 == 0 and "[" in err0 and err1 == ""
        return
    rc0, out0, err0, files0 = _base_run(base, tmp_path, monkeypatch)
    assert rc0 == 0, err0
    rc1, out1, err1, files1 = _run(variant, tmp_path, monkeypatch)
    if kind == "refused":
        assert rc1 == 2 and err1.count("\n") == 1 and err1.startswith("anisorotor: error:"), err1
        return
    assert rc1 == 0, err1
    if kind == "file":
        assert set(files1) - set(files0), f"{key[1]} wrote no new file"
        return
    assert (out0, files0) != (out1, files1), f"{key[1]} changed nothing"


def test_reproduce_options(tmp_path, monkeypatch):
    """``reproduce`` passes --quick, --out and --quiet to the report (the report itself is tested in
    test_report); --set is not offered, since the report recomputes the seed's own cases."""
    seen = {}

    def fake(out, quick, progress):
        seen.update(out=out, quick=quick, enabled=progress.enabled)
        return f"{out}/index.html"

    import anisorotor.report.build as build

    monkeypatch.setattr(build, "build_report", fake)
    monkeypatch.setattr(sys, "stderr", _Terminal())
    assert main(["reproduce", "--quick", "--out", str(tmp_path / "r")]) == 0
    assert seen == {"out": str(tmp_path / "r"), "quick": True, "enabled": True}
    assert main(["reproduce", "--quiet"]) == 0 and seen == {"out": "report", "quick": False, "enabled": False}
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "--set", "disks.0.mass=2"])
    assert exc.value.code == 2


def test_periodic_equations_are_refused_by_every_route():
    """modal, campbell and unstable_intervals refuse periodic equations at a speed, whether they get a
    rotor periodic in both frames, its equations, equations in a periodic frame, or a massive-bearing
    LinearSystem with phase parts."""
    from anisorotor import campbell, load_case, modal, unstable_intervals
    from anisorotor.equations import equations
    from anisorotor.equations import PeriodicError

    both = load_case(F3)  # asymmetric shaft on anisotropic bearings
    massive = load_case(F3, ["bearings.0.mass=0.1", "bearings.1.mass=0.1"])
    routes = [both, equations(both), equations(both, "fixed"), equations(load_case(M3), "fixed"),
              equations(massive, "rotating")]
    assert type(routes[-1]).__name__ == "LinearSystem" and routes[-1].is_periodic
    for model in routes:
        with pytest.raises(PeriodicError):
            modal(model, 150.0)
        with pytest.raises(PeriodicError):
            campbell(model, np.linspace(0.0, 200.0, 5))
        with pytest.raises(PeriodicError):
            unstable_intervals(model, 0.0, 200.0)
        assert modal(model, 0.0).eigenvalues.size  # at rest the phase stands still: frozen at phase 0


def test_serve_options(monkeypatch):
    """``serve`` hands --host, --port, --no-browser and --token to the app (which tests/test_app.py runs for
    real) and refuses what it cannot serve, in one line."""
    pytest.importorskip("uvicorn", reason="the web app needs the 'app' extra")
    import socket

    import anisorotor.app as app

    seen = {}
    monkeypatch.setattr(app, "serve", lambda host, port, open_browser, token: seen.update(
        host=host, port=port, open_browser=open_browser, token=token))
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    assert main(["serve", "--port", str(port)]) == 0
    assert seen == {"host": "127.0.0.1", "port": port, "open_browser": True, "token": None}
    assert main(["serve", "--port", str(port), "--no-browser", "--token", "abcdefgh1", "--host", "0.0.0.0"]) == 0
    assert seen == {"host": "0.0.0.0", "port": port, "open_browser": False, "token": "abcdefgh1"}
    err = io.StringIO()
    monkeypatch.setattr(sys, "stderr", err)
    assert main(["serve", "--port", "0"]) == 2 and "--port: must be between 1 and 65535" in err.getvalue()
    assert main(["serve", "--port", str(port), "--token", "short"]) == 2 and "--token: at least 8" in err.getvalue()
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        assert main(["serve", "--port", str(busy.getsockname()[1])]) == 2
    assert "--port: cannot listen on 127.0.0.1" in err.getvalue()
