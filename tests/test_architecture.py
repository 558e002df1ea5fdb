"""The shape of the code, checked: imports go one way, no import cycle, small functions."""

from __future__ import annotations

import ast
from pathlib import Path

import grimp
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "anisorotor"
#: the longest function allowed in the package (the report's section builders, lists of rows, excepted)
MAX_LINES = 80


def test_import_layers_contract(monkeypatch):
    """The import-linter contract of pyproject.toml: model -> equations -> analyses -> I/O, report, CLI."""
    from importlinter.cli import lint_imports

    monkeypatch.chdir(ROOT)
    assert lint_imports(config_filename=str(ROOT / "pyproject.toml")) == 0


def test_no_import_cycle():
    graph = grimp.build_graph("anisorotor")
    cycles = []
    for module in sorted(graph.modules):
        for imported in graph.find_modules_directly_imported_by(module):
            back = graph.find_shortest_chain(importer=imported, imported=module)
            if back:
                cycles.append((module,) + tuple(back))
    assert not cycles, f"import cycles: {cycles[:3]}"


def _functions():
    for path in sorted(PACKAGE.rglob("*.py")):
        if "report" in path.relative_to(PACKAGE).parts:
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                yield f"{path.relative_to(PACKAGE)}:{node.name}", node.end_lineno - node.lineno + 1


@pytest.mark.parametrize("limit", [MAX_LINES])
def test_no_long_functions(limit):
    long = [(name, n) for name, n in _functions() if n > limit]
    assert not long, f"functions over {limit} lines: {long}"
