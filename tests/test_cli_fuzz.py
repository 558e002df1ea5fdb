"""Property: whatever a case file or a command line holds, the command line exits 0, or exits 2 with exactly one
line that names a key or an option. Never exit 1, never a traceback.

Hypothesis mutates built-in cases (values of every type, non-finite and overflowing numbers, keys removed,
misspelt or added, tables and lists cut or repeated) and the options of cheap commands (check, modal,
campbell), and runs the CLI in-process.  A fixed number of examples, derandomized and without a database: the
same examples every day, in a few tens of seconds.
"""

from __future__ import annotations

import contextlib
import copy
import io
import re
import string
import tempfile
from pathlib import Path

import pytest
import tomli_w

from anisorotor.cases.files import load_raw
from anisorotor.cli import main

hypothesis = pytest.importorskip("hypothesis")
st = hypothesis.strategies

BASES = {name: load_raw(name)[1] for name in ("model3", "flexible3-mu03", "journal-generator", "model7")}

WORDS = st.text(alphabet=string.ascii_letters + string.digits + "_.-", max_size=8)
NUMBERS = st.sampled_from([0, 1, -1, 2, 7, 2**63, 10**6, 0.0, -0.0, 1.0, -1.0, 0.3, 1.5, 1e-308, 5e-324, 1e-30, 1e30,
                           1e31, 1e300, 1e308, -1e308, float("nan"), float("inf"), float("-inf")])
VALUES = st.one_of(NUMBERS, st.floats(), st.integers(-3, 12), st.booleans(), WORDS,
                   st.sampled_from(["", "flat", "rigid", "flexible", "rectangle", "1.0", [], [1.0], [1.0, "a"],
                                    [3.0, 2.0, 1.0], [1.0, 2.0, 3.0], [[1.0]], {}, {"a": 1.0}]))
OPTION_VALUES = st.sampled_from(["0", "1", "-1", "3", "50", "300", "1e308", "nan", "inf", "-inf", "abc", "", "2.5",
                                 "100000000"])


def _paths(node, here=()):
    """Every path into the raw case: (keys and indices), containers included."""
    yield here
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, here + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, here + (i,))


def _at(raw, path):
    for p in path:
        raw = raw[p]
    return raw


def _misspell(key: str, k: int) -> str:
    if len(key) < 2:
        return key + "x"
    k %= len(key) - 1
    return key[:k] + key[k + 1] + key[k] + key[k + 2:]  # two letters swapped


def _mutate(data, raw):
    paths = [p for p in _paths(raw) if p]
    op = data.draw(st.sampled_from(["set", "set", "set", "delete", "add", "misspell", "cut", "repeat"]))
    path = data.draw(st.sampled_from(paths))
    parent, last = _at(raw, path[:-1]), path[-1]
    if op == "set":
        parent[last] = data.draw(VALUES)
    elif op == "delete":
        del parent[last]
    elif op == "add":
        target = _at(raw, path) if isinstance(_at(raw, path), dict) else raw
        target[data.draw(WORDS)] = data.draw(VALUES)
    elif op == "misspell" and isinstance(parent, dict):
        parent[_misspell(str(last), data.draw(st.integers(0, 20)))] = parent.pop(last)
    elif op in ("cut", "repeat"):
        lists = [p for p in paths if isinstance(_at(raw, p), list) and _at(raw, p)]
        if lists:
            seq = _at(raw, data.draw(st.sampled_from(lists)))
            if op == "cut":
                del seq[data.draw(st.integers(0, len(seq) - 1)):]
            else:
                seq.append(copy.deepcopy(seq[-1]))


def _assignment(data, raw) -> str:
    paths = [p for p in _paths(raw) if p]
    key = ".".join(str(p) for p in data.draw(st.sampled_from(paths)))
    kind = data.draw(st.sampled_from(["value", "value", "garbage"]))
    if kind == "garbage":
        return data.draw(st.sampled_from([key, "=1", "elements.99.length=1", "a..b=1", f"{key}.x=1", f"{key}=[1",
                                          f"{key}=\"x\"", "sections.nosuch.width=1", f"{key}=true"]))
    value = data.draw(VALUES)
    text = tomli_w.dumps({"v": value}).partition("=")[2].strip() if not isinstance(value, dict) else "{}"
    return f"{key}={text}"


#: the cheap commands: what each needs, and options to add (None: a value drawn)
COMMANDS = {
    "check": ([], [["--json"], ["--nosuch"]]),
    "modal": ([], [["--json"], ["--modes", None], ["--near", None], ["--solver", "dense"], ["--frame", "fixed"],
                   ["--frame", "moving"], ["--speed", None], ["--out", "OUT.csv"], ["--nosuch"]]),
    "campbell": ([["--from", None], ["--to", None], ["--steps", "3"]],
                 [["--json"], ["--modes", None], ["--below", None], ["--steps", None], ["--frame", "rotating"],
                  ["--out", "OUT.csv"]]),
    "floquet": ([["--speed", None], ["--steps", "8"]],
                [["--json"], ["--tol", None], ["--frame", "fixed"], ["--no-reduce"], ["--out", "OUT.csv"],
                 ["--accuracy", None]]),
    # dearer: in the wider runs of the same property (all of COMMANDS), not in the suite's
    "stability": ([["--from", None], ["--to", None], ["--grid", "5"], ["--method", "eigen"]],
                  [["--json"], ["--resolution", None], ["--method", "floquet"], ["--no-reduce"], ["--grid", None]]),
    "response": ([["--speed", None], ["--harmonics", "2"]],
                 [["--json"], ["--orders", None], ["--no-gravity"], ["--no-unbalance"], ["--node", None]]),
    "simulate": ([["--speed", None], ["--duration", "0.005"]],
                 [["--json"], ["--limit", None], ["--dt", None], ["--method", "rk4"], ["--from", None],
                  ["--accuracy", None], ["--rtol", None]]),
    "chart": ([["--vary", "VARY"], ["--from", None], ["--to", None], ["--steps", "3"], ["--method", "eigen"]],
              [["--json"], ["--normalized"], ["--resolution", None], ["--no-reduce"], ["--steps", None]]),
    "orbit": ([["--speed", None], ["--revolutions", "2"]],
              [["--show", None], ["--limit", None], ["--out", "OUT.csv"]]),
}


def _token(data, raw, tok):
    """An option's value: drawn (None), a --set assignment ("SET"), a --vary range ("VARY") or as given."""
    if tok is None:
        return data.draw(OPTION_VALUES)
    if tok == "SET":
        return _assignment(data, raw)
    if tok == "VARY":
        key = _assignment(data, raw).partition("=")[0]
        return f"{key}={data.draw(st.sampled_from(['0.1:0.2:2', '1:2:2', 'nan:1:2', '1:2:0', '0.2:0.3', 'a:b:c']))}"
    return tok


def _command(data, path: str, raw, commands=("check", "check", "modal", "modal", "campbell", "floquet")) -> list[str]:
    cmd = data.draw(st.sampled_from(list(commands)))
    needed, extras = COMMANDS[cmd]
    argv = [cmd, path]
    for opt, value in needed:
        if data.draw(st.integers(0, 9)):  # now and then a required option left out
            argv += [opt, _token(data, raw, value)]
    for _ in range(data.draw(st.integers(0, 3))):
        extra = data.draw(st.sampled_from(extras + [["--set", "SET"]]))
        for tok in extra:
            argv.append(_token(data, raw, tok))
    return argv


#: a case key at the head of a message that does not name the file (the rotor's own checks)
CASE_KEY = re.compile(r"^(name|gravity|material|materials|sections|elements|disks|bearings|point_masses|cracks|damping"
                      r"|model)(\.\S+)?: ")


def _names_key_or_option(msg: str, path: str) -> bool:
    """``FILE: KEY: reason`` (a key: no spaces), ``KEY: reason`` for a case key, or a message naming an option."""
    if re.search(r"(^|[\s('/])--[a-z]", msg) or CASE_KEY.match(msg):
        return True
    rest = msg.removeprefix(f"{path}: ")
    head = rest.partition(": ")[0]
    return rest != msg and bool(head) and " " not in head or head == "(top level)"


@hypothesis.settings(max_examples=120, derandomize=True, database=None, deadline=None,
                     suppress_health_check=list(hypothesis.HealthCheck))
@hypothesis.given(st.data())
def test_any_case_and_any_options_exit_0_or_2_with_one_line(data):
    base = data.draw(st.sampled_from(sorted(BASES)))
    raw = copy.deepcopy(BASES[base])
    for _ in range(data.draw(st.integers(1, 3))):
        _mutate(data, raw)
    with tempfile.TemporaryDirectory() as tmp:
        path = str(Path(tmp) / "case.toml")
        Path(path).write_text(tomli_w.dumps(raw))
        argv = [a.replace("OUT.csv", str(Path(tmp) / "out.csv")) for a in _command(data, path, raw)]
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as exc:  # argparse's refusals
                code = exc.code
    text = err.getvalue()
    hypothesis.note(f"argv: {argv}\nstderr: {text}")
    assert code in (0, 2), text
    assert "Traceback" not in text
    if code == 2:
        lines = text.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("anisorotor: error: "), text
        assert _names_key_or_option(lines[0].removeprefix("anisorotor: error: "), path), lines[0]
