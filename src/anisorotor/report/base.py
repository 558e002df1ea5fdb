"""Building blocks of the reproduction report: sections of figures and tables.

Each module ``sec_*.py`` of this package defines ``sections(quick: bool) -> list[Section]``;
:mod:`anisorotor.report.build` finds them, runs them and writes one self-contained HTML page.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from anisorotor.cases.files import load_case


@dataclass
class Figure:
    """A matplotlib figure with the seed's label and caption (and a note on what was computed).

    The figure is rendered to PNG and closed as soon as it is wrapped, so a report never holds more
    than the figures of the item being drawn (``png``; ``fig`` is None afterwards).
    """

    label: str  # e.g. "Fig. 2.13"
    caption: str  # the seed's caption (or a short paraphrase)
    fig: object  # matplotlib.figure.Figure
    note: str = ""
    png: bytes = b""

    def __post_init__(self):
        if self.fig is not None:
            import io

            import matplotlib.pyplot as plt

            buf = io.BytesIO()
            self.fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
            plt.close(self.fig)
            self.png, self.fig = buf.getvalue(), None


#: what a row's published value is, as the summary counts it
KINDS = {
    "seed": "a numerical value published in the dissertation, compared once",
    "measured": "a measured value published in the dissertation, compared once",
    "peer": "a value of another code (ROSS)",
    "derived": "not an independent published value: a number of areas, a reprint of another row, "
               "a ratio of table values",
    "repeat": "a published value already compared in another row (against another model, or one "
              "statement compared twice)",
    "check": "not a published value: an independent route to the same quantity (a closed form, the other "
             "frame), for the parts the dissertation does not cover",
}


@dataclass
class Row:
    """One published value against its recomputation. ``published`` may be None (no seed value).

    ``computed`` is None (or NaN) where it cannot be computed; the row is then shown as a failure,
    with ``failure`` saying why. ``bound`` = ">=" makes ``published`` a lower bound (a chart's top):
    the row holds when ``computed >= published`` and has no relative difference.
    """

    name: str
    published: float | None
    computed: float | None
    unit: str = ""
    tolerance: float | None = None  # the relative tolerance the tests hold it to, if any
    kind: str = "seed"  # one of KINDS
    bound: str = ""  # "" (a value) or ">=" (published is a lower bound)
    failure: str = ""  # why ``computed`` is missing

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"Row {self.name!r}: kind {self.kind!r} is not one of {sorted(KINDS)}")
        if self.bound not in ("", ">="):
            raise ValueError(f"Row {self.name!r}: bound {self.bound!r} is not '' or '>='")

    @property
    def failed(self) -> bool:
        """True where the value could not be computed."""
        return self.computed is None or not math.isfinite(float(self.computed))


@dataclass
class Summary:
    """A statement for the top of the report: a paragraph and a small table (header, rows of cells)."""

    text: str
    header: list[str] = field(default_factory=list)
    rows: list[list] = field(default_factory=list)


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
    summary: list = field(default_factory=list)  # Summary objects, shown at the top of the page


#: the seed's stated disk of the laboratory models (Sec. 2.10.1, 3.4): 1 kg, radius 0.06 m, 0.01 m thick
SEED_DISK_MASS, SEED_DISK_RADIUS = 1.0, 0.06


def disk_inertia() -> tuple[float, float, float]:
    """(fitted Theta_p of the built-in seed cases, Theta_p of the seed's stated disk, Theta_p/Theta_a).

    The cases carry the fitted value; the stated one is the thin disk m r^2 / 2.
    """
    disk = load_case("model1").disks[0]
    return disk.polar_inertia, 0.5 * SEED_DISK_MASS * SEED_DISK_RADIUS ** 2, disk.polar_inertia / disk.axial_inertia


def sci(x: float, digits: int = 4) -> str:
    """``x`` as the report writes it: 2.028e-3, 1.8e-3."""
    mantissa, exponent = f"{x:.{digits - 1}e}".split("e")
    return f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"


def fitted_note() -> str:
    """The declaration of the fitted disk inertia, for every table and figure that uses it."""
    fitted, stated, ratio = disk_inertia()
    return (f"Fitted parameter: Theta_p = {sci(fitted)} kg m^2 (Theta_a = Theta_p/{ratio:.3g}) on every disk, "
            f"fitted to Tables 2.2-2.4 and C.1-C.3; the seed's stated disk (radius {SEED_DISK_RADIUS} m) has "
            f"{sci(stated)} kg m^2 (see the summary).")
