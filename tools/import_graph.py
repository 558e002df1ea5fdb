"""Draw the package's import graph between its subpackages (docs/img/import-graph.svg).

Each subpackage is a box on the row of its layer (the import-linter contract in pyproject.toml, read here);
an arrow goes from a package to each package it imports.  Run from the repository root:
``python tools/import_graph.py``.
"""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path

import grimp
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def layers() -> list[list[str]]:
    conf = tomllib.loads((ROOT / "pyproject.toml").read_text())
    (contract,) = conf["tool"]["importlinter"]["contracts"]
    return [[p.strip().split(".")[1] for p in row.split("|")] for row in contract["layers"]]


def edges(packages: set[str]) -> set[tuple[str, str]]:
    graph = grimp.build_graph("anisorotor")
    out = set()
    for a in packages:
        for b in packages:
            if a != b and graph.chain_exists(f"anisorotor.{a}", f"anisorotor.{b}", as_packages=True):
                if graph.find_shortest_chains(f"anisorotor.{a}", f"anisorotor.{b}", as_packages=True):
                    direct = any(m.startswith(f"anisorotor.{b}")
                                 for mod in graph.find_children(f"anisorotor.{a}") | {f"anisorotor.{a}"}
                                 for m in graph.find_modules_directly_imported_by(mod))
                    if direct:
                        out.add((a, b))
    return out


def main(path: Path) -> None:
    rows = layers()
    pos = {}
    for r, row in enumerate(rows):
        for c, name in enumerate(row):
            pos[name] = ((c + 1) / (len(row) + 1), 1.0 - r / (len(rows) - 1))
    fig, ax = plt.subplots(figsize=(7.5, 8.0))
    for a, b in sorted(edges(set(pos))):
        (x0, y0), (x1, y1) = pos[a], pos[b]
        ax.annotate("", xy=(x1, y1 + 0.03), xytext=(x0, y0 - 0.03),
                    arrowprops={"arrowstyle": "->", "color": "0.55", "lw": 0.8, "shrinkA": 4, "shrinkB": 4})
    for name, (x, y) in pos.items():
        ax.text(x, y, name, ha="center", va="center", fontsize=11,
                bbox={"boxstyle": "round,pad=0.4", "fc": "#e8f0fb", "ec": "#3b6db3"})
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.08, 1.08)
    ax.axis("off")
    ax.set_title("anisorotor: imports between subpackages (each row a layer; arrows point down only)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path)


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "img" / "import-graph.svg")
