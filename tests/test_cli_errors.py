"""Bad input: one clear line naming the key and the reason, exit status 2, never a traceback."""

import subprocess
import time
import sys

import pytest

from anisorotor.cli import build_parser, main

GOOD = """
name = "ok"
[material]
young_modulus = 210e9
[sections.flat]
shape = "rectangle"
width = 8e-3
anisotropy = 0.3
[[elements]]
length = 0.25
section = "flat"
orientation_deg = 0
[[elements]]
length = 0.25
section = "flat"
orientation_deg = 30
[[disks]]
node = 1
mass = 1.0
polar_inertia = 2.028e-3
inertia_ratio = 1.98
[[bearings]]
node = 0
kind = "rigid"
[[bearings]]
node = 2
kind = "rigid"
"""

# (id, edit of the good file, text expected in the message)
CASES = [
    ("wrong-type", lambda t: t.replace("length = 0.25", 'length = "long"', 1), "elements.0.length"),
    ("missing-key", lambda t: t.replace("mass = 1.0\n", ""), "disks.0.mass"),
    ("unknown-key", lambda t: t.replace("inertia_ratio", "inertia_ration"), "did you mean 'inertia_ratio'"),
    ("unknown-top-key", lambda t: t.replace("[material]", "[materiel]"), "did you mean 'material'"),
    ("negative-length", lambda t: t.replace("length = 0.25", "length = -0.25", 1), "elements.0.length"),
    ("zero-width", lambda t: t.replace("width = 8e-3", "width = 0.0"), "sections.flat.width"),
    ("mu-out-of-range", lambda t: t.replace("anisotropy = 0.3", "anisotropy = 1.2"), "sections.flat.anisotropy"),
    ("mu-negative", lambda t: t.replace("anisotropy = 0.3", "anisotropy = -0.1"), "sections.flat.anisotropy"),
    ("disk-on-support", lambda t: t.replace("node = 1\nmass", "node = 0\nmass"), "disks.0.node"),
    ("disk-missing-node", lambda t: t.replace("node = 1\nmass", "node = 7\nmass"), "disks.0.node"),
    ("duplicate-bearing", lambda t: t.replace("node = 2\nkind", "node = 0\nkind"), "bearings.1.node"),
    ("rigid-body", lambda t: t.replace('[[bearings]]\nnode = 2\nkind = "rigid"\n', ""), "rigid body"),
    ("non-finite", lambda t: t.replace("mass = 1.0", "mass = nan"), "disks.0.mass"),
    ("inf-modulus", lambda t: t.replace("young_modulus = 210e9", "young_modulus = inf"), "material.young_modulus"),
    ("empty-file", lambda t: "", "empty"),
    ("invalid-toml", lambda t: t.replace("[[elements]]", "[[elements]", 1), "invalid TOML"),
    ("unknown-section", lambda t: t.replace('section = "flat"', 'section = "flatt"', 1), "did you mean 'flat'"),
    ("unknown-shape", lambda t: t.replace('shape = "rectangle"', 'shape = "hexagon"'), "sections.flat.shape"),
    ("both-ratio-and-axial", lambda t: t.replace("inertia_ratio = 1.98", "inertia_ratio = 1.98\naxial_inertia = 1e-3"),
     "disks.0.inertia_ratio"),
    ("flexible-without-stiffness", lambda t: t.replace('node = 2\nkind = "rigid"', 'node = 2\nkind = "flexible"'),
     "bearings.1.stiffness_z"),
    ("bearing-missing-node", lambda t: t.replace('node = 2\nkind = "rigid"', 'node = 9\nkind = "rigid"'),
     "bearings.1.node"),
]


@pytest.mark.parametrize("case_id,edit,expected", CASES, ids=[c[0] for c in CASES])
def test_bad_case_file(tmp_path, capsys, case_id, edit, expected):
    path = tmp_path / "bad.toml"
    path.write_text(edit(GOOD))
    code = main(["check", str(path)])
    err = capsys.readouterr().err
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert str(path) in lines[0] and expected in lines[0], lines[0]
    assert "Traceback" not in err


def test_good_case_file_checks(tmp_path, capsys):
    path = tmp_path / "good.toml"
    path.write_text(GOOD)
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "valid" in out and "105.93" in out


@pytest.mark.parametrize("argv,expected", [
    (["modal", "model3", "--set", "sections.flat.anisotropy"], "--set"),
    (["modal", "model3", "--set", "elements.5.length=1"], "no item 5"),
    (["modal", "model3", "--set", "sections.flat.anisotropy=0.99999999"], None),
    (["modal", "model3", "--set", "sections.flat.anisotropy=1.5"], "sections.flat.anisotropy"),
    (["stability", "model3", "--from", "100", "--to", "50"], "--from"),
    (["stability", "model3", "--from", "0", "--to", "nan"], "--to"),
    (["modal", "no-such-case"], "no such file or built-in case"),
    (["modal", "modle3"], "did you mean 'model3'"),
    (["chart", "model3", "--vary", "sections.flat.anisotropy=0:0.5", "--from", "0", "--to", "2"], "--vary"),
    (["chart", "model3", "--vary", "sections.nope.anisotropy=0:0.5:3", "--from", "0", "--to", "2"], "sections.nope"),
    (["campbell", "model3", "--from", "0", "--to", "10", "--plot", "x.txt"], "--plot"),
    (["modal", "model3", "--speed", "-5"], "--speed"),
])
def test_bad_command_lines(capsys, argv, expected):
    code = main(argv)
    err = capsys.readouterr().err
    if expected is None:
        assert code == 0
        return
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and expected in err, err


def test_exit_status_from_a_real_process():
    proc = subprocess.run([sys.executable, "-m", "anisorotor", "modal", "model3", "--set", "disks.0.mass=-1"],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "disks.0.mass" in proc.stderr


@pytest.mark.parametrize("argv,expected", [
    (["simulate", "model1", "--speed", "80", "--duration", "1e9"], "duration"),
    (["simulate", "model1", "--speed", "80", "--duration", "0.1", "--dt", "1e-12"], "duration"),
    (["simulate", "model1", "--speed", "80", "--duration", "0.1", "--dt", "1"], "RK4 stability limit"),
    (["simulate", "model1", "--torque", "1e9", "--duration", "0.1"], "duration"),
    (["floquet", "flexible3-mu03", "--speed", "1e-9"], "speed"),
    (["floquet", "flexible3-mu03", "--speed", "87", "--steps", "100000000"], "steps"),
    (["chart", "model3", "--vary", "sections.flat.anisotropy=0:0.5:3", "--from", "0", "--to", "2",
      "--steps", "1000000000"], "--steps"),
    # each count within its bound, the chart (1e9 points) not: refused before any rotor is built
    (["chart", "model3", "--vary", "sections.flat.anisotropy=0:0.5:100000", "--from", "0", "--to", "2",
      "--steps", "10000"], "--vary N x --steps"),
    (["spectral-map", "model1", "--from", "10", "--to", "100", "--steps", "5", "--revolutions", "1000000000"],
     "--revolutions"),
    (["modal", "model3", "--set", "model.shaft=\"distributed\"", "--set", "material.density=7800",
      "--set", "elements.0.divisions=1000000000"], "elements.0.divisions"),
    (["modal", "model3", "--set", "material.young_modulus=1e300"], "material.young_modulus"),
    (["modal", "flexible3-mu03", "--set", "damping.internal_ratio=0.01"], "damping.internal_ratio"),
    (["floquet", "flexible3-mu03", "--frame", "moving", "--speed", "3"], "--frame"),
    (["simulate", "model1", "--speed", "80", "--torque", "3"], "not allowed"),
    (["simulate", "model1"], "required"),
    (["stability", "model3", "--from", "0", "--to", "10", "--method", "euler"], "--method"),
])
def test_no_hang_no_memory_blowup_one_line(capsys, argv, expected):
    """Extreme values are refused at once (not a hang, a MemoryError or numerical blow-up called divergence)."""
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's usage errors
        code = exc.code
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and expected in err, err


def test_main_leaves_the_callers_backend_and_the_command_defaults_to_agg(tmp_path):
    """main(), called from Python, picks no matplotlib backend (the caller's stays); the executable's entry
    point gives Agg by default through MPLBACKEND, and a MPLBACKEND the user set stays."""
    import os
    import subprocess
    import sys

    import matplotlib

    before = matplotlib.get_backend()
    matplotlib.use("pdf")
    try:
        assert main(["campbell", "model3", "--from", "0", "--to", "300", "--steps", "5",
                     "--plot", str(tmp_path / "c.png")]) == 0
        assert matplotlib.get_backend() == "pdf" and (tmp_path / "c.png").stat().st_size > 0
    finally:
        matplotlib.use(before)
    code = "import os, anisorotor.cli as c; c.main = lambda: print(os.environ['MPLBACKEND']) or 0; c.console()"
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "Agg"
    out = subprocess.run([sys.executable, "-c", code], env={**env, "MPLBACKEND": "svg"}, capture_output=True,
                         text=True, check=True)
    assert out.stdout.strip() == "svg"


@pytest.mark.parametrize("argv, option", [
    (["stability", "model3", "--from", "0", "--to", "400", "--out", "/nonexistent-folder/x.nc"], "--out"),
    (["stability", "model3", "--from", "0", "--to", "400", "--plot", "/proc/x.png"], "--plot"),
    (["simulate", "model3", "--speed", "100", "--duration", "0.1", "--out", "/proc/x.nc"], "--out"),
    (["reproduce", "--quick", "--out", "/proc/report"], "--out"),
    (["sweep", "flexible3-mu03", "--vary", "sections.flat.anisotropy=0:0.8:2", "--from", "0.5", "--to", "2",
      "--steps", "5", "--normalized", "--store", "/proc/x.zarr"], "--store"),
])
def test_an_unwritable_output_fails_before_any_work(argv, option, capsys):
    """An output that cannot be written is refused in under a second, naming its option, before the case is
    even loaded (it was found after the whole computation, in HDF5's or errno's words).  The command's module is
    imported first (``build_parser``, as ``main`` does): loading the code is not the work being timed."""
    build_parser(argv)
    t0 = time.perf_counter()
    assert main(argv) == 2
    assert time.perf_counter() - t0 < 1.0
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"anisorotor: error: {option}: ") and "\n" not in err, err
