"""The documentation site builds with warnings as errors: ``mkdocs build --strict`` (the 'docs' extra).

A broken docstring section, a cross-reference without a target, a page missing from the navigation or
a dead link between pages fails the build. CI installs the extra; there a missing mkdocs is a failure,
not a skip (tests/conftest.py).
"""

from __future__ import annotations

import importlib.util
import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
#: the distributions of the 'docs' extra, by import name
DOCS_EXTRA = ("mkdocs", "material", "mkdocstrings", "mkdocstrings_handlers.python", "mkdocs_jupyter")


def _missing():
    return [m for m in DOCS_EXTRA if importlib.util.find_spec(m.split(".")[0]) is None
            or importlib.util.find_spec(m) is None]


@pytest.mark.timeout(300)
def test_docs_build_strict(tmp_path):
    missing = _missing()
    if missing:
        pytest.skip(f"the 'docs' extra is not installed (missing {', '.join(missing)}): pip install -e '.[docs]'")
    site = tmp_path / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    cmd = [sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(ROOT / "mkdocs.yml"), "-d", str(site)]
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=240, check=False)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-8000:]
    # the API pages are rendered from the docstrings, and the notebook with its stored outputs
    modal = (site / "api" / "analysis.modal.html").read_text(encoding="utf-8")
    assert 'id="anisorotor.analysis.modal.campbell"' in modal
    role = re.compile(r":(?:func|meth|class|mod|attr|data|obj|exc):")
    roles = {p.name: sorted(set(role.findall(p.read_text(encoding="utf-8")))) for p in (site / "api").glob("*.html")}
    left = {k: v for k, v in roles.items() if v}
    assert not left, f"Sphinx roles left as text (docs/_ext/sphinx_roles.py): {left}"
    tutorial = (site / "tutorials" / "first-rotor.html").read_text(encoding="utf-8")
    assert "data:image/png;base64" in tutorial, "the tutorial rendered without its figures"
    # mkdocs checks the links of Markdown pages; a notebook's links reach the site as they are written
    md_link = re.compile(r'href="(?![a-z]+:)([^"#]*\.md)[#"]')
    md_links = {p.relative_to(site).as_posix(): md_link.findall(p.read_text(encoding="utf-8"))
                for p in site.rglob("*.html")}
    dead = {k: v for k, v in md_links.items() if v}
    assert not dead, f"links to Markdown sources, not to pages: {dead}"


def test_every_top_level_name_is_on_the_api_page():
    """docs/api/anisorotor.md lists ``anisorotor.__all__`` by hand; a name added to the package must join it."""
    import anisorotor

    page = (ROOT / "docs" / "api" / "anisorotor.md").read_text(encoding="utf-8")
    linked = set(re.findall(r"\[`(\w+)`\]\[anisorotor\.", page))
    assert not set(anisorotor.__all__) - linked, sorted(set(anisorotor.__all__) - linked)


def test_every_api_page_is_in_the_navigation():
    nav = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    pages = sorted(p.relative_to(ROOT / "docs").as_posix() for p in (ROOT / "docs" / "api").glob("*.md"))
    assert pages and not [p for p in pages if p not in nav]
