"""Building blocks of the reproduction report: sections of figures and tables.

Each module ``sec_*.py`` of this package defines ``sections(quick: bool) -> list[Section]``;
:mod:`anisorotor.report.build` finds them, runs them and writes one self-contained HTML page.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Figure:
    """A matplotlib figure with the seed's label and caption (and a note on what was computed)."""

    label: str  # e.g. "Fig. 2.13"
    caption: str  # the seed's caption (or a short paraphrase)
    fig: object  # matplotlib.figure.Figure
    note: str = ""


@dataclass
class Row:
    """One published value against its recomputation. ``published`` may be None (no seed value)."""

    name: str
    published: float | None
    computed: float
    unit: str = ""
    tolerance: float | None = None  # the relative tolerance the tests hold it to, if any


@dataclass
class Table:
    label: str  # e.g. "Table 2.2"
    caption: str
    rows: list[Row]
    note: str = ""


@dataclass
class Section:
    id: str  # html anchor, e.g. "single-disk-rigid"
    title: str
    order: int  # position on the page (chapter-like: 20 = ch. 2 rigid, 30 = Floquet, 40 = time, 60 = beyond)
    items: list = field(default_factory=list)  # Figure and Table objects in order
    text: str = ""  # a paragraph of explanation (plain text)
