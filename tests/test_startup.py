"""Start-up: the lazy package, the command line importing only its command's modules, the kernels run in
blocks of a batch, and the notice of a first compilation.  No timings (benchmarks/startup.py measures them).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys

import numpy as np
import pytest

import anisorotor
from anisorotor import cli
from anisorotor.numerics import floquet_kernels, threads, warmup

HEAVY = ("numpy", "scipy", "numba", "xarray", "matplotlib", "pydantic")


def _loaded_after(code: str) -> list[str]:
    """The heavy top-level packages a fresh interpreter holds after running ``code``."""
    probe = (f"import sys\n{code}\n"
             "import json; print(json.dumps(sorted({m.split('.')[0] for m in sys.modules} & set(%r))))" % (HEAVY,))
    proc = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return json.loads(proc.stdout.splitlines()[-1])


def test_every_public_name_resolves_to_its_definition():
    import importlib

    assert len(set(anisorotor.__all__)) == len(anisorotor.__all__)
    for name in anisorotor.__all__:
        module = importlib.import_module(anisorotor._WHERE[name])
        assert getattr(anisorotor, name) is getattr(module, name), name
    assert set(anisorotor.__all__) <= set(dir(anisorotor))
    assert {"model", "analysis", "timedomain", "__version__"} <= set(dir(anisorotor))
    assert anisorotor.timedomain.simulate.__name__ == "anisorotor.timedomain.simulate"
    assert anisorotor.__version__ == importlib.import_module("anisorotor._version").__version__
    with pytest.raises(AttributeError, match="no_such_name"):
        anisorotor.no_such_name  # noqa: B018


def test_every_defined_public_name_is_in_all():
    """Every name the table makes lazy is public, and nothing of ``__all__`` lacks a source."""
    assert set(anisorotor._WHERE) - {"__version__"} == set(anisorotor.__all__)


def test_import_loads_nothing_heavy():
    assert _loaded_after("import anisorotor") == []
    assert _loaded_after("from anisorotor import __version__") == []


@pytest.mark.parametrize("argv", [["--version"], ["--help"], ["no-such-command"]])
def test_version_and_help_load_nothing_heavy(argv):
    code = f"from anisorotor.cli import main\ntry:\n    main({argv!r})\nexcept SystemExit:\n    pass"
    loaded = _loaded_after(code)
    assert loaded == [], loaded


def test_modal_loads_no_compiled_kernels_and_no_scipy():
    """A small dense rotor's modal analysis is numpy's: scipy (0.6 s to import) waits for sparse or large work."""
    loaded = _loaded_after("from anisorotor.cli import main\nmain(['modal', 'model3', '--speed', '100'])")
    assert "numba" not in loaded and "scipy" not in loaded and "numpy" in loaded


def _subcommands(parser):
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub, [(a.dest, a.help) for a in sub._choices_actions]


def test_command_table_matches_what_the_modules_register():
    """``anisorotor --help`` lists the commands from :data:`anisorotor.cli.COMMANDS`: the same names, lines,
    order and modules as the full parser, which imports every module.
    """
    sub, listed = _subcommands(cli.build_parser())
    assert listed == [(name, text) for name, (_, text) in cli.COMMANDS.items()]
    for name, (module, _) in cli.COMMANDS.items():
        assert sub.choices[name].get_default("func").__module__ == f"anisorotor.cli.{module}", name


@pytest.mark.parametrize("command", ["floquet", "modal", "simulate", "warm-up"])
def test_a_command_gets_the_same_options_from_its_own_module(command):
    def options(parser):
        sp = _subcommands(parser)[0].choices[command]
        return [(a.option_strings, a.dest, a.default) for a in sp._actions]

    assert options(cli.build_parser([command, "x"])) == options(cli.build_parser())
    full = _subcommands(cli.build_parser())[1]
    assert _subcommands(cli.build_parser(["--help", command]))[1] == full  # the top level's help: all of them
    assert _subcommands(cli.build_parser(["no-such-command"]))[1] == full  # and its error's list


def test_in_blocks_covers_each_item_once_and_raises_a_blocks_error(monkeypatch):
    monkeypatch.setattr(threads, "thread_count", lambda items: min(items, 3))
    seen = []
    threads.in_blocks(10, lambda lo, hi: seen.append((lo, hi)))
    assert sorted(seen) == [(0, 3), (3, 6), (6, 10)]

    def fails(lo, hi):
        if lo > 0:
            raise ValueError("block")

    with pytest.raises(ValueError, match="block"):
        threads.in_blocks(4, fails)


def test_monodromy_the_same_in_one_block_or_several(monkeypatch):
    """The speeds of a batch split over threads: each speed's product is the one of a lone run, bit for bit."""
    rng = np.random.default_rng(3)
    for n in (4, 8):  # own product loops, and BLAS
        g = [rng.standard_normal((12, 2, n, n)) * s for s in (1.0, 0.1, 1e-3)]
        speeds = np.array([40.0, 90.0, 130.0, 260.0, 300.0])
        alone = np.concatenate([floquet_kernels.monodromy(*g, speeds[i:i + 1], np.pi / 12) for i in range(5)])
        monkeypatch.setattr(threads, "thread_count", lambda items: min(items, 2))
        assert np.all(np.isfinite(alone))
        assert np.array_equal(floquet_kernels.monodromy(*g, speeds, np.pi / 12), alone)
        monkeypatch.undo()


class _Dispatcher:
    """A stand-in for a numba dispatcher: no machine code in the process, a cache index as given."""

    signatures: list = []

    def __init__(self, index):
        class File:
            def _load_index(self):
                return index

        class Cache:
            _cache_file = File()

        self._cache = Cache()


def test_first_use_notice_once_and_only_when_compiling(monkeypatch):
    lines = []
    monkeypatch.setattr(warmup, "_seen", set())
    monkeypatch.setattr(warmup, "_notice", None)
    warmup.set_notice(lines.append)
    warmup.first_use("rk4", _Dispatcher({"sig": "cached"}))
    assert lines == []  # in the cache: nothing to say
    kernel = _Dispatcher({})
    warmup.first_use("floquet", kernel)
    warmup.first_use("floquet", kernel)
    assert len(lines) == 1 and lines[0].startswith("compiling the Floquet kernel, once after install: ~")
    warmup.set_notice(None)


def test_warm_up_names_each_kernel(capsys):
    assert cli.main(["warm-up", "--only", "floquet"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 2 and out[0].startswith("the Floquet kernel: ") and out[1].startswith("ready in ")
    assert floquet_kernels._monodromy_nb.signatures


def test_warm_up_refuses_an_unknown_family(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["warm-up", "--only", "gpu"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--only" in err


def test_version_read_from_the_dist_info_beside_the_package(tmp_path):
    from anisorotor import _version

    assert _version._from_dist_info(str(tmp_path)) is None  # none: importlib.metadata answers
    meta = tmp_path / "anisorotor-1.2.3.dist-info"
    meta.mkdir()
    (meta / "METADATA").write_text("Metadata-Version: 2.4\nName: anisorotor\nVersion: 1.2.3\n\nVersion: 9\n")
    assert _version._from_dist_info(str(tmp_path)) == "1.2.3"
    (tmp_path / "anisorotor-0.9.dist-info").mkdir()  # two installs' leftovers: not guessed
    assert _version._from_dist_info(str(tmp_path)) is None


def test_rk4_mixed_batch_runs_each_as_alone(monkeypatch):
    """A batch with runs at constant speed and others (two kernels, the batch in two parts): each run's
    state, records and peaks are those of the run alone, bit for bit.
    """
    import copy

    from anisorotor.cases.files import load_case
    from anisorotor.numerics import time_kernels as K
    from anisorotor.timedomain.simulate import simulate_keywords

    seen, real = [], K.rk4_chunk

    def spy(*args):
        if not seen:
            seen.append(copy.deepcopy(args))
        return real(*args)

    monkeypatch.setattr(K, "rk4_chunk", spy)
    simulate_keywords(load_case("model3"), speed=np.array([80.0, 100.0]), duration=2e-3)
    runs, clock, kept, system, how = seen[0]
    runs[4][1, 2] = 50.0  # run 1 accelerates (par): the kernel of the other runs
    mixed = copy.deepcopy((runs, clock, kept))
    real(*mixed, system, how)
    for b in (0, 1):
        alone = K._block(copy.deepcopy((runs, clock, kept)), b, b + 1)
        real(*alone, system, how)
        for whole, part in zip(mixed, alone):  # every array indexed by run
            for i, (a, one) in enumerate(zip(whole, part)):
                assert np.array_equal(a[b:b + 1], one, equal_nan=True), (b, i)
    assert not np.array_equal(mixed[0][0][0], mixed[0][0][1])  # the two runs' states differ


def _uncompiled(monkeypatch):
    """Every kernel counts as neither compiled nor cached, with its whole interpreted budget left."""
    monkeypatch.setattr(warmup, "is_cached", lambda d: False)
    monkeypatch.setattr(warmup, "is_compiled", lambda d: False)
    monkeypatch.setattr(warmup, "_spent", {})
    monkeypatch.setattr(warmup, "_interpret", True)
    monkeypatch.setattr(warmup, "_background", False)


@pytest.mark.parametrize("kw", [dict(speed=100.0, duration=0.02), dict(accel=300.0, start_speed=50.0, duration=0.02),
                                dict(speed=100.0, duration=0.02, method="dopri5")])
def test_a_small_run_before_the_kernel_is_compiled_is_the_compiled_run(monkeypatch, kw):
    """The interpreted route (the kernels' own source as Python, warmup.interpreted) gives the compiled
    kernels' histories, and takes the whole of a small run without compiling.
    """
    from anisorotor.cases.files import load_case
    from anisorotor.timedomain.simulate import simulate_keywords

    rotor = load_case("model3")
    compiled = simulate_keywords(rotor, **kw)
    _uncompiled(monkeypatch)
    family = kw.get("method", "rk4")
    ran = simulate_keywords(rotor, **kw)
    assert 0.0 < warmup._spent[family] <= warmup.KERNELS[family][1]
    # the same source: bit for bit (numba compiles it without fastmath)
    np.testing.assert_array_equal(ran.zeta, compiled.zeta)
    np.testing.assert_array_equal(ran.peak_amplitude, compiled.peak_amplitude)
    assert ran.status == compiled.status


def test_a_large_run_compiles_once_its_pace_says_it_would_take_longer(monkeypatch):
    """With a budget of 0.2 s the interpreted route takes a few pieces, measures its pace, and leaves the rest of
    a run of 10,000 steps to the compiled kernel; the histories are the compiled run's.
    """
    from anisorotor.cases.files import load_case
    from anisorotor.numerics import time_kernels as K
    from anisorotor.timedomain.simulate import simulate_keywords

    rotor = load_case("model3")
    kw = dict(accel=300.0, start_speed=50.0, duration=1.4)
    compiled = simulate_keywords(rotor, **kw)
    _uncompiled(monkeypatch)
    monkeypatch.setitem(warmup.KERNELS, "rk4", ("the RK4 integrator", 0.2))
    pieces = []
    real = warmup.interpreted

    def counting(kernel):
        fn = real(kernel)
        if kernel not in (K._rk4_runs, K._rk4_const_runs):
            return fn

        def run(*args):
            pieces.append(args[4][2])  # how: rec_idx, limit, chunk
            return fn(*args)
        return run

    monkeypatch.setattr(K, "interpreted", counting)
    ran = simulate_keywords(rotor, **kw)
    assert 1 <= len(pieces) and sum(pieces) < 0.5 * ran.time.shape[1]  # a few pieces, then compiled
    assert warmup._spent["rk4"] <= 0.2 + 2 * max(warmup._spent["rk4"] / len(pieces), 0.0)
    np.testing.assert_array_equal(ran.zeta, compiled.zeta)


def test_a_small_floquet_before_the_kernel_is_compiled_goes_through_blas(monkeypatch):
    """The multipliers of the BLAS route in pieces (before the kernel is compiled) are the compiled kernel's."""
    rng = np.random.default_rng(3)
    g = [rng.normal(size=(300, 2, 6, 6)) * 0.02 for _ in range(3)]
    speeds = np.array([90.0, 140.0])
    ref = floquet_kernels.monodromy(*g, speeds, 1e-3)
    _uncompiled(monkeypatch)
    got = floquet_kernels.monodromy(*g, speeds, 1e-3)
    assert warmup._spent["floquet"] > 0
    np.testing.assert_allclose(got, ref, rtol=1e-11, atol=1e-13)


def test_warm_up_compiles_whatever_the_size_of_the_work(monkeypatch):
    _uncompiled(monkeypatch)
    seen = []
    monkeypatch.setattr(cli_warmup_module(), "RUNS", {"rk4": lambda: seen.append(warmup.policy())})
    assert cli.main(["warm-up", "--only", "rk4"]) == 0
    assert seen == [(False, False)]  # it compiles, whatever the size of the work
    assert warmup.policy() == (True, False)  # and leaves its caller's policy as it was


def cli_warmup_module():
    from anisorotor.cli import cmd_warmup

    return cmd_warmup


def test_a_cached_kernel_is_loaded_only_for_work_longer_than_loading_it(monkeypatch):
    """Cached but not yet loaded in this process: work predicted to take less than LOAD_SECONDS runs
    interpreted, more is loaded; a detached compile is started only for a kernel the cache lacks, once.
    """
    launched = []
    monkeypatch.setattr(warmup, "is_compiled", lambda d: False)
    monkeypatch.setattr(warmup, "_spent", {})
    monkeypatch.setattr(warmup, "_launched", set())
    monkeypatch.setattr(warmup, "_background", True)
    monkeypatch.setattr(warmup, "_compile_later", launched.append)
    kernel = (floquet_kernels._monodromy_nb,)
    monkeypatch.setattr(warmup, "is_cached", lambda d: True)
    assert warmup.may_interpret("floquet", kernel, 0.1) and not warmup.may_interpret("floquet", kernel, 0.6)
    assert not warmup.may_interpret("floquet", kernel, 0.1, same=False)  # another arithmetic: only uncached
    assert launched == []
    monkeypatch.setattr(warmup, "is_cached", lambda d: False)
    assert warmup.may_interpret("floquet", kernel, 0.6) and warmup.may_interpret("floquet", kernel, 1.0)
    assert not warmup.may_interpret("floquet", kernel, warmup.KERNELS["floquet"][1] + 1.0)
    assert launched == ["floquet"]
