"""The edges of the command line, by class (issue 25): nothing accepted and silently wrong, no option that
does nothing, the right thing named in one line, and long work that says so (and is refused when far too long).
"""

from __future__ import annotations

import io
import json
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from anisorotor.cli import main
from anisorotor.numerics import progress as progress_module
from anisorotor.numerics.progress import Progress, TooLong

ROSS23 = str(Path(__file__).parent / "data" / "ross23_rotor.toml")


def _run(argv):
    try:
        return main(argv)
    except SystemExit as exc:  # argparse's own refusals
        return exc.code


def _refused(capsys, argv, *words):
    code = _run(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("anisorotor: error: "), err
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


# ------------------------------------------------------------ 1. strict values, finite arithmetic
@pytest.mark.parametrize("assignment, words", [
    ("elements.0.length=true", ["elements.0.length", "valid number", "True"]),
    ('elements.0.length="0.3"', ["elements.0.length", "valid number", "'0.3'"]),
    ("elements.0.length=abc", ["elements.0.length", "valid number"]),
    ("disks.0.node=1.0", ["disks.0.node", "valid integer"]),
    ("elements.0.shear=1", ["elements.0.shear", "valid boolean"]),
    ("name=3", ["name", "valid string"]),
    ("sections.flat.width=1e308", ["sections.flat.width", "at most 1e30"]),
    ("disks.0.mass=1e308", ["disks.0.mass", "at most 1e30"]),
    ("disks.0.eccentricity=1e300", ["disks.0.eccentricity", "at most 1e30"]),
    ("disks.0.polar_inertia=-inf", ["disks.0.polar_inertia", "finite"]),
    ("elements.0.length=1e-300", ["elements.0.length", "floating-point range"]),
])
def test_a_value_of_the_wrong_kind_or_size_is_refused_at_check(capsys, assignment, words):
    """A bool or a string where a number is due is not coerced; a number whose arithmetic overflows is
    refused naming its key by ``check`` (a width of 1e308 was exit 1, a mass of 1e308 valid)."""
    _refused(capsys, ["check", "model3", "--set", assignment], *words)


def test_an_integer_is_still_a_float_and_the_seed_cases_stay_valid(capsys):
    assert main(["check", "model3", "--set", "elements.0.length=1", "--json"]) == 0
    assert '"total_length": 1.25' in capsys.readouterr().out


def test_a_state_out_of_floating_point_range_is_divergence_not_zero():
    """An overflowing run (a Rotor built in Python, past the case files' bound) is diverged with an infinite
    peak: it was reported as "peak radial amplitude 0 m" and not diverged."""
    from anisorotor import load_case, simulate

    rotor = load_case("model3")
    rotor = replace(rotor, disks=[replace(rotor.disks[0], eccentricity=1e300)])
    res = simulate(rotor, speed=100.0, duration=0.01, limit=1e308)
    summary = res.to_dict()
    assert summary["status"] == "non-finite" and summary["diverged"] is True
    assert res.peak_amplitude[0, 0] == float("inf")


# ------------------------------------------------------------ 2. options that do nothing
SW = ["sweep", "model3", "--from", "0.5", "--to", "1.5", "--steps", "3", "--normalized", "--in-process"]


@pytest.mark.parametrize("argv, words", [
    (["modal", "model3", "--speed", "1", "--speed", "2"], ["--speed: given twice"]),
    (["chart", "model3", "--vary", "sections.flat.anisotropy=0:0.5:3", "--vary", "disks.0.mass=1:2:3",
      "--from", "0", "--to", "2"], ["--vary: given twice"]),
    (["modal", "model3", "--set", "disks.0.mass=2", "--set", "disks.0.mass=3"], ["--set disks.0.mass: given twice"]),
    (["chart", "model3", "--vary", "disks.0.mass=1:2:3", "--set", "disks.0.mass=3", "--from", "0", "--to", "2"],
     ["--set disks.0.mass", "--vary"]),
    # a later value refused before the chart starts, not at its row: the value named
    (["chart", "model3", "--vary", "elements.0.length=0.1:-0.1:3", "--from", "0", "--to", "3", "--normalized"],
     ["--vary elements.0.length=0", "must be positive"]),
    (SW + ["--vary", "disks.0.mass=1:2:2", "--vary", "disks.0.mass=1:3:2", "--store", "{tmp}/s.zarr"],
     ["--vary disks.0.mass: given twice"]),
    (SW + ["--vary", "disks.0.mass=1:2:2", "--sample", "disks.0.mass=uniform:1:2", "--samples", "2",
           "--store", "{tmp}/s.zarr"], ["--sample disks.0.mass", "--vary"]),
    (SW + ["--vary", "disks.0.mass=1:2:2", "--seed", "3", "--store", "{tmp}/s.zarr"], ["--seed"]),
    (SW + ["--sample", "disks.0.mass=uniform:1:2", "--store", "{tmp}/s.zarr"], ["--samples"]),
    (SW + ["--vary", "disks.0.mass=1:2:2", "--samples", "3", "--store", "{tmp}/s.zarr"], ["--samples"]),
    (SW + ["--vary", "disks.0.mass=1:2:2", "--connect-timeout", "3", "--store", "{tmp}/s.zarr"],
     ["--connect-timeout", "--scheduler"]),
    (["simulate", "model1", "--speed", "50", "--from", "10", "--duration", "0.01"], ["--from", "--speed"]),
    (["modal", "model3", "--modes", "100"], ["--modes", "4 modes"]),
    (["campbell", "model3", "--from", "0", "--to", "10", "--steps", "3", "--modes", "5"], ["--modes", "4 modes"]),
    (["spectrogram", "model1", "--accelerate", "551", "--to", "100", "--fmax", "0"], ["--fmax"]),
    (["import-ross", ROSS23, "--speed", "1e6"], ["--speed", "outside the coefficient table"]),
    (["import-ross", ROSS23, "--speed", "300", "--resample", "5"], ["--resample", "--speed"]),
    (["stability", "model3", "--from", "0", "--to", "100", "--no-reduce"], ["--no-reduce", "8 states"]),
    (["orbit", "model3", "--speed", "50", "--show", "2"], ["--show", "--plot"]),
    (["orbit", "model3", "--speed", "50", "--revolutions", "4", "--show", "8", "--plot", "{tmp}/o.png"],
     ["--show", "--revolutions"]),
    (["simulate", "model1", "--speed", "50", "--duration", "0.01", "--method", "newmark", "--dt", "1e-4"], ["--dt"]),
    (["simulate", "model1", "--speed", "50", "--duration", "0.01", "--accuracy", "1e-4"], ["--accuracy"]),
    (["floquet", "flexible3-mu03", "--speed", "140", "--steps", "16", "--accuracy", "1e-4"], ["--accuracy", "--steps"]),
])
def test_an_option_that_would_do_nothing_is_refused(capsys, tmp_path, argv, words):
    _refused(capsys, [a.format(tmp=tmp_path) for a in argv], *words)


def test_a_run_far_shorter_than_a_step_is_one_step(capsys):
    """A duration of 1e-300 s was a ZeroDivisionError (exit 1): it is one step of that length."""
    assert main(["simulate", "model1", "--speed", "50", "--duration", "1e-300", "--json"]) == 0
    assert '"status": "completed"' in capsys.readouterr().out


def test_import_ross_speed_inside_the_table_is_taken(capsys):
    assert main(["import-ross", ROSS23, "--speed", "300"]) == 0
    assert "speeds" not in capsys.readouterr().out  # frozen: no table left


# ------------------------------------------------------------ 3. the right thing named, in our words
@pytest.mark.parametrize("argv, words", [
    (["chart", "model3", "--vary", "elements.5.length=0.1:0.2:3", "--from", "0", "--to", "100"],
     ["--vary elements.5.length", "no item 5"]),
    (["chart", "model3", "--vary", "elements.0.section=0.1:0.2:3", "--from", "0", "--to", "100"],
     ["--vary elements.0.section"]),
    (SW + ["--sample", "elements.5.length=uniform:0.1:0.2", "--samples", "2", "--store", "{tmp}/s.zarr"],
     ["--sample elements.5.length"]),
    (["check", "model3", "--set", "sections.nosuch.width=0.1"], ["sections.nosuch", "no section 'nosuch'"]),
    (["check", "model3", "--set", "sections.flta.width=0.1"], ["did you mean 'flat'"]),
    (["check", "flexible3-mu03", "--set", 'bearings.0.stiffness_z="a"'], ["bearings.0.stiffness_z: input"]),
    (["check", "flexible3-mu03", "--set", 'bearings.0.stiffness_z=[1.0, "a"]', "--set", "bearings.0.speeds=[1.0, 2.0]"],
     ["bearings.0.stiffness_z.1: input"]),
    (["stability", "journal-generator", "--from", "100", "--to", "600"], ["--to: 600 rad/s", "table"]),
    (["stability", "journal-generator", "--from", "50", "--to", "400"], ["--from: 50 rad/s", "table"]),
    (["floquet", "journal-generator", "--speed", "50"], ["--speed", "table"]),
    (["response", "journal-generator", "--from", "200", "--to", "900", "--steps", "3"], ["--to: 900", "table"]),
    (["modal", "flexible3-mu03", "--speed", "10"], ["--speed", "periodic"]),
    (["floquet", "model7", "--speed", "1e308"], ["--speed", "at most 1e8"]),
    (["modal", "model7", "--speed", "1e308"], ["--speed", "at most 1e8"]),
    (["floquet", "flexible3-mu03", "--speed", "2.5", "--steps", "8"], ["--steps", "too few"]),
    (["simulate", "model1", "--torque", "1e308", "--duration", "0.01"], ["--torque", "1e30"]),
    (["spectrogram", "model1", "--accelerate", "1e308", "--to", "100"], ["--accelerate", "samples"]),
    (["orbit", "model3", "--speed", "50", "--revolutions", "1e9"], ["--revolutions", "integration steps"]),
    (["campbell", "model3", "--from", "0", "--to", "100", "--below", "1e-300", "--steps", "3"], ["--below"]),
    (["chart", "journal-generator", "--vary", "disks.0.mass=1:2:2", "--from", "0.5", "--to", "1", "--normalized"],
     ["--vary disks.0.mass", "no disks"]),
    (["check", "flexible3-mu03", "--set", "disks=[]"], ["disks", "no inertia"]),
])
def test_the_key_or_option_at_fault_is_named(capsys, tmp_path, argv, words):
    line = _refused(capsys, [a.format(tmp=tmp_path) for a in argv], *words)
    assert ".float" not in line


def test_a_misspelt_key_is_named_as_written(tmp_path, capsys):
    good = main(["show", "model3"]) == 0 and capsys.readouterr().out
    path = tmp_path / "c.toml"
    path.write_text(good.replace("\nmass = 1.0", "\nmas = 1.0"))
    _refused(capsys, ["check", str(path)], "disks.0.mas: unknown key", "did you mean 'mass'")


def test_a_binary_file_is_not_a_case(tmp_path, capsys):
    path = tmp_path / "c.toml"
    path.write_bytes(b"name = \xd0\xff\x00\x01")
    line = _refused(capsys, ["check", str(path)], "not a text file")
    assert "codec" not in line


def test_a_bad_host_is_named_as_the_host(capsys):
    pytest.importorskip("uvicorn", reason="the web app needs the 'app' extra")
    _refused(capsys, ["serve", "--host", "no-such-host.invalid", "--port", "8999", "--no-browser"], "--host")
    _refused(capsys, ["serve", "--host", "", "--port", "8999", "--no-browser", "--token", "abcdefghij"],
             "--host: empty")


# ------------------------------------------------------------ 4. long work says something
class _NoThread:
    def __init__(self, *args, **kwargs):
        pass

    def start(self):
        pass


class _Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


def test_progress_off_a_terminal_is_plain_lines_at_a_modest_rate(monkeypatch):
    clock = _Clock()
    monkeypatch.setattr(progress_module.time, "perf_counter", clock)
    monkeypatch.setattr(progress_module.threading, "Thread", _NoThread)  # the test ticks, not the thread
    out = io.StringIO()
    p = Progress("scan", stream=out)
    assert p.lines and not p.enabled
    for k in range(1, 61):  # 60 units, one a second
        clock.t = float(k)
        p(k, 100)
        p._tick()
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("scan: 2 % (2 of 100) in 2 s, about 98 s left")  # an estimate, early
    assert len(lines) == 1 + (60 - 2) // 10 and "\r" not in out.getvalue()
    clock.t = 100.0
    p(100, 100)
    assert out.getvalue().splitlines()[-1] == "scan: done in 1.7 min"


def test_progress_says_that_work_runs_before_its_first_report(monkeypatch):
    clock = _Clock()
    monkeypatch.setattr(progress_module.time, "perf_counter", clock)
    monkeypatch.setattr(progress_module.threading, "Thread", _NoThread)
    out = io.StringIO()
    p = Progress("floquet", stream=out)
    clock.t = 3.0
    p._tick()
    assert out.getvalue() == "floquet: running for 3 s; nothing finished yet to estimate the time from\n"
    assert Progress("x", quiet=True, stream=io.StringIO()).lines is False


def test_work_far_beyond_the_bound_stops_unless_forced(monkeypatch):
    clock = _Clock()
    monkeypatch.setattr(progress_module.time, "perf_counter", clock)
    p = Progress("chart", quiet=True)
    clock.t = 10.0
    with pytest.raises(TooLong, match=r"^--force: chart would take about 2\.8 h \(0\.1 % done in 10 s\)"):
        p(1, 1000)
    forced = Progress("chart", quiet=True, force=True)
    forced(1, 1000)  # runs on
    fine = Progress("chart", quiet=True)
    clock.t = 20.0
    fine(10, 100)  # 10 s per 5 %: well within the bound


#: the cheapest run of every command that reports progress (each calls it part-way)
LONG = [
    ["stability", "flexible3-mu03", "--from", "80", "--to", "100", "--grid", "21"],
    ["chart", "model3", "--vary", "sections.flat.anisotropy=0.2:0.4:3", "--from", "0.5", "--to", "1.5", "--steps",
     "11", "--normalized"],
    ["simulate", "model1", "--accelerate", "551", "--to", "300"],
    ["spectral-map", "model7", "--from", "30", "--to", "60", "--steps", "3", "--revolutions", "8"],
    ["spectrogram", "model1", "--accelerate", "551", "--to", "300", "--limit", "1"],
    ["orbit", "model3", "--speed", "50", "--revolutions", "6"],
    ["response", "model7", "--from", "30", "--to", "60", "--steps", "4"],
    ["orbit-branch", "jeffcott-rub", "--from", "100", "--to", "104", "--harmonics", "1"],
    ["sweep", "model3", "--vary", "sections.flat.anisotropy=0.2:0.4:3", "--from", "0.5", "--to", "1.5", "--steps",
     "5", "--normalized", "--in-process", "--store", "{tmp}/a.zarr", "--chunk", "1", "--quiet"],
]


@pytest.mark.parametrize("argv", LONG, ids=lambda a: a[0])
def test_every_long_command_takes_force(argv, tmp_path, monkeypatch, capsys):
    """With the bound at nothing, each command stops at its first part-way report with one line naming
    --force (exit 2), and runs to the end with --force (the bound holds with --quiet too).  The command runs
    once first, so that its kernels are compiled: a first part-way report that comes after a compile, with
    nothing finished yet to estimate from, says so on a line of its own (tests/test_startup.py for first use).
    """
    from anisorotor.numerics import warmup

    monkeypatch.setattr(warmup, "_interpret", False)  # the first run compiles, whatever the size of its work
    argv = [a.format(tmp=tmp_path) for a in argv]
    assert main([a.replace("a.zarr", "warm.zarr") for a in argv]) == 0, capsys.readouterr().err
    capsys.readouterr()
    monkeypatch.setattr(progress_module, "MAX_ESTIMATE_S", 0.0)
    monkeypatch.setattr(progress_module, "JUDGE_AFTER_S", 0.0)
    _refused(capsys, argv, "--force: ")
    if argv[0] == "sweep":
        argv = [a.replace("a.zarr", "b.zarr") for a in argv]
    assert main(argv + ["--force"]) == 0, capsys.readouterr().err


def test_reproduce_hands_force_to_its_progress(tmp_path, monkeypatch):
    import anisorotor.report.build as build

    seen = {}
    monkeypatch.setattr(build, "build_report", lambda out, quick, progress: seen.update(force=progress.force) or out)
    monkeypatch.setattr(sys, "stdout", io.StringIO())
    assert main(["reproduce", "--out", str(tmp_path / "r"), "--force"]) == 0 and seen == {"force": True}
    assert main(["reproduce", "--out", str(tmp_path / "r")]) == 0 and seen == {"force": False}


# ------------------------------------------------------------ outputs that exist
def test_existing_outputs_are_overwritten_and_the_wrong_kind_refused(tmp_path, capsys):
    """The policy every --help states (cli.OUTPUTS): files overwritten, a folder where a file is due (and the
    other way round) refused before any work."""
    from anisorotor.cli import OUTPUTS

    out, plot, case = tmp_path / "e.csv", tmp_path / "m.png", tmp_path / "c.toml"
    for p in (out, plot, case):
        p.write_text("old")
    assert main(["modal", "model3", "--out", str(out), "--plot", str(plot)]) == 0
    assert out.read_text() != "old" and "eigenvalue" in out.read_text().splitlines()[0]
    assert plot.read_bytes()[:4] == b"\x89PNG"
    assert main(["import-ross", ROSS23, "--out", str(case)]) == 0 and "[[elements]]" in case.read_text()
    capsys.readouterr()
    (tmp_path / "d.csv").mkdir()
    _refused(capsys, ["modal", "model3", "--out", str(tmp_path / "d.csv")], "--out", "is a folder")
    _refused(capsys, ["reproduce", "--quick", "--out", str(out)], "--out", "not a folder")
    with pytest.raises(SystemExit):
        main(["modal", "--help"])
    assert "is overwritten" in capsys.readouterr().out.replace("\n", " ") and "overwritten" in OUTPUTS


def test_the_app_refuses_a_scan_past_a_bearing_table_up_front():
    from anisorotor.app.analyses import stability_job
    from anisorotor.cases.files import load_raw
    from anisorotor.cases.requests import RequestError

    with pytest.raises(RequestError, match=r"^to: 600 rad/s is outside the coefficient table"):
        stability_job(load_raw("journal-generator")[1], {"from": 100, "to": 600})
    with pytest.raises(RequestError, match=r"^from: 50 rad/s is outside the coefficient table"):  # the end outside
        stability_job(load_raw("journal-generator")[1], {"from": 50, "to": 400})


def test_an_imported_case_file_has_the_mode_of_a_file_written_here(tmp_path, capsys):
    """import-ross writes through a temporary file (whole or not at all): the case gets the mode of a file
    written in its place (the umask's for a new one, the old one's when it replaces it), not mkstemp's 0600."""
    import os

    new, old = tmp_path / "new.toml", tmp_path / "old.toml"
    old.write_text("old")
    old.chmod(0o640)
    umask = os.umask(0o022)
    try:
        assert main(["import-ross", ROSS23, "--out", str(new)]) == 0
        assert main(["import-ross", ROSS23, "--out", str(old)]) == 0
    finally:
        os.umask(umask)
    assert new.stat().st_mode & 0o777 == 0o644
    assert old.stat().st_mode & 0o777 == 0o640


def test_a_large_rotor_summary_lists_the_lowest_frequencies_and_counts_the_rest(capsys):
    """``check`` on a distributed 20-division rotor (88 frequencies) lists the lowest 8 and says how many more;
    ``--json`` has them all (a 200-element rotor printed its 800 on one line)."""
    argv = ["check", "flexible3-mu03", "--set", "model.shaft=distributed", "--set", "material.density=7800",
            "--set", "elements.0.divisions=20"]
    assert main(argv) == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if x.startswith("natural frequencies at rest"))
    assert line.count(",") == 7 and line.endswith("rad/s and 80 more (--json lists all 88)"), line
    assert main(argv + ["--json"]) == 0
    assert len(json.loads(capsys.readouterr().out)["natural_frequencies"]) == 88
