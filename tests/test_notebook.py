"""The tutorial notebooks run: every cell of docs/tutorials/*.ipynb executes without an error.

Each notebook runs in a fresh Jupyter kernel (nbclient, the engine of nbmake and of
``jupyter nbconvert --execute``) in an empty temporary directory, so a tutorial can neither read nor
leave files in the repository. ``pytest --nbmake docs/tutorials`` runs the same notebooks alone.
The documentation site shows the outputs stored in each notebook (mkdocs-jupyter does not re-run it),
so the stored notebook must have been executed, top to bottom, before it was committed.
"""

from __future__ import annotations

import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "docs" / "tutorials").glob("*.ipynb"))
#: per cell, seconds; the whole of first-rotor.ipynb runs in about 15 s
CELL_TIMEOUT = 180


def test_there_is_a_tutorial():
    assert any(p.name == "first-rotor.ipynb" for p in NOTEBOOKS), NOTEBOOKS


@pytest.mark.timeout(600)
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_runs(path, tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    nb = nbformat.read(path, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=CELL_TIMEOUT, kernel_name="python3", allow_errors=False,
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()  # raises CellExecutionError, with the cell and its traceback, on the first error
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors
    assert not any(tmp_path.iterdir()), "a tutorial wrote files"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_stored_notebook_was_executed_in_order(path):
    """The site renders the stored outputs: they must exist, from one run top to bottom, without errors."""
    import json

    nb = json.loads(path.read_text(encoding="utf-8"))
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert code, f"{path.name} has no code cell"
    counts = [c.get("execution_count") for c in code]
    assert counts == list(range(1, len(code) + 1)), (
        f"{path.name}: execution counts {counts}; run it top to bottom in a fresh kernel before committing "
        "(jupyter nbconvert --to notebook --execute --inplace ...)")
    assert not [o for c in code for o in c["outputs"] if o["output_type"] == "error"]
