"""Build the reproduction report: every section module ``sec_*.py``, one self-contained HTML page.

``anisorotor reproduce [--out DIR] [--quick]`` calls :func:`build_report`.
Figures are embedded as base64 PNG, so ``DIR/index.html`` stands alone; the
figure files and each table as CSV are written beside it too.

The summary at the top counts what it counts: the dissertation's distinct numerical and
measured values apart from peer values (ROSS), derived rows and repeated values (each row's
``kind``, see :data:`anisorotor.report.base.KINDS`); rows that cannot be computed are failures.
A section that raises is shown on the page, and :func:`build_report` then raises
:class:`SectionsFailed` once the page is written.
"""

from __future__ import annotations

import base64
import html
import importlib
import pkgutil
import re
import traceback
from pathlib import Path

from anisorotor.report.base import Figure, Row, Section, Summary, Table
from anisorotor import __version__
from anisorotor.report import __path__ as pkg_path

BANDS = (1e-3, 1e-2, 5e-2)


def discover_sections():
    mods = []
    for info in sorted(pkgutil.iter_modules(pkg_path), key=lambda m: m.name):
        if info.name.startswith("sec_"):
            mods.append(importlib.import_module(f"{__package__}.{info.name}"))
    return mods


def _slug(label: str) -> str:
    """A file name from a label such as "Fig. 4.13b/4.15"."""
    return re.sub(r"[^A-Za-z0-9]+", "_", label).strip("_")


#: the summary's groups of rows: (title, kinds)
GROUPS = (("distinct numerical values of the dissertation", ("seed",)),
          ("distinct measured values of the dissertation", ("measured",)),
          ("peer values (ROSS 2.3, Friswell Ex. 5.9.1)", ("peer",)),
          (("derived rows (numbers of areas, the 3-element twisted rows that reprint model 7, ratios of "
            "table values)"), ("derived",)),
          ("repeated values (measured values against further models, one statement compared twice)",
           ("repeat",)),
          ("independent checks beyond the dissertation (closed forms, the other frame)", ("check",)))


class SectionsFailed(RuntimeError):
    """One or more report sections raised; the page was written all the same (``index``).

    ``sections`` lists (module name, last line of its traceback).
    """

    def __init__(self, index: Path, sections: list[tuple[str, str]]):
        self.index, self.sections = index, sections
        names = "; ".join(f"{name} ({why})" for name, why in sections)
        super().__init__(f"{len(sections)} report section{'s' if len(sections) > 1 else ''} failed: {names} "
                         f"(tracebacks in {index})")


def _value(row) -> float:
    """The computed value, NaN where it failed."""
    return float("nan") if row.computed is None else float(row.computed)


def _rel(row):
    if row.published is None or row.published == 0 or row.bound or row.failed:
        return None
    return abs(_value(row) / row.published - 1.0)


def _bound_held(row) -> bool:
    return row.published is not None and not row.failed and _value(row) >= row.published


def _status(row) -> str:
    """The 'rel. difference' cell: a percentage, a bound held or not, or the failure."""
    if row.failed:
        return "not computed" + (f": {html.escape(row.failure)}" if row.failure else "")
    if row.bound:
        return "bound held" if _bound_held(row) else "bound not held"
    rel = _rel(row)
    return "&ndash;" if rel is None else f"{100 * rel:.3f} %"


def _fmt(x):
    if x is None:
        return "&ndash;"
    if isinstance(x, (int, float)):
        return f"{x:.6g}"
    return html.escape(str(x))


CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;
color:#222;line-height:1.45}
h1{font-size:1.7em} h2{border-bottom:2px solid #ddd;padding-bottom:.2em;margin-top:2.2em}
.fig{display:flex;gap:1.2em;align-items:flex-start;margin:1.4em 0;flex-wrap:wrap}
.fig img{max-width:640px;width:100%;border:1px solid #eee}
.cap{flex:1;min-width:260px;font-size:.93em} .cap b{display:block;margin-bottom:.3em}
table{border-collapse:collapse;margin:1em 0;font-size:.9em}
td,th{border:1px solid #ccc;padding:.25em .6em;text-align:right}
th{background:#f4f4f4} td:first-child{text-align:left}
.ok{background:#e8f6e8}.near{background:#fff7db}.off{background:#fde2e2}
.summary td{text-align:left}.note{color:#555;font-size:.9em}.err{background:#fde2e2;padding:.6em;white-space:pre-wrap}
nav a{margin-right:1em}
"""


# Marks on <body> what a browser saw once the page loaded: images decoded, sections with no content.
SELF_CHECK = """<script>window.addEventListener("load", function () {
  var imgs = Array.from(document.images), b = document.body;
  b.dataset.imagesTotal = imgs.length;
  b.dataset.imagesLoaded = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  b.dataset.sections = document.querySelectorAll("section").length;
  b.dataset.emptySections = Array.from(document.querySelectorAll("section")).filter(function (s) {
    return !s.querySelector("img, table"); }).length;
});</script>"""


def _row_class(r: Row) -> str:
    if r.failed:
        return "off"
    if r.bound:
        return "ok" if _bound_held(r) else "off"
    rel = _rel(r)
    return "" if rel is None else ("ok" if rel <= 1e-3 else "near" if rel <= 5e-2 else "off")


def _render_table(t: Table, rows_out: list) -> str:
    parts = [f'<h3 id="{html.escape(t.label)}">{html.escape(t.label)}</h3>',
             f'<p class="cap">{html.escape(t.caption)}</p>',
             ("<table><tr><th>quantity</th><th>published</th><th>computed</th><th>unit</th>"
              "<th>rel. difference</th><th>counted as</th></tr>")]
    for r in t.rows:
        rows_out.append((t.label, r))
        pub = _fmt(r.published) if not r.bound or r.published is None else f"&ge; {_fmt(r.published)}"
        got = "failed" if r.failed else _fmt(_value(r))
        kind = "&ndash;" if r.published is None else r.kind
        parts.append(f'<tr class="{_row_class(r)}"><td>{html.escape(r.name)}</td><td>{pub}</td>'
                     f"<td>{got}</td><td>{html.escape(r.unit)}</td><td>{_status(r)}</td><td>{kind}</td></tr>")
    parts.append("</table>")
    if t.note:
        parts.append(f'<p class="note">{html.escape(t.note)}</p>')
    return "\n".join(parts)


def _worst(labelled) -> str:
    rel = [(_rel(r), label, r) for label, r in labelled if _rel(r) is not None]
    if not rel:
        return "&ndash;"
    x, label, r = max(rel, key=lambda t: t[0])
    return f"{100 * x:.2f} % ({html.escape(label)}: {html.escape(r.name)})"


def _counts_table(rows, nfig: int, failures) -> str:
    """The summary's counts: one line per kind of published value, then bounds, failures, tolerances."""
    head = ("<table class=summary><tr><th>published values</th><th>rows</th><th>within 0.1 %</th>"
            "<th>within 1 %</th><th>within 5 %</th><th>worst</th></tr>")
    lines = [head]
    for title, kinds in GROUPS:
        mine = [(label, r) for label, r in rows if r.published is not None and r.kind in kinds and not r.bound]
        rel = [_rel(r) for _, r in mine]
        counts = [sum(x is not None and x <= b for x in rel) for b in BANDS]
        lines.append(f"<tr><th>{html.escape(title)}</th><td>{len(mine)}</td>"
                     + "".join(f"<td>{c}</td>" for c in counts) + f"<td>{_worst(mine)}</td></tr>")
    lines.append("</table>")
    bounds = [r for _, r in rows if r.bound and r.published is not None]
    held_bounds = sum(_bound_held(r) for r in bounds)
    failed = [(label, r) for label, r in rows if r.failed]
    held = [r for _, r in rows if r.published is not None and r.tolerance is not None]
    kept = sum(not r.failed and _rel(r) is not None and _rel(r) <= r.tolerance + 1e-12 for r in held)
    lines.append("<table class=summary>"
                 f"<tr><th>published lower bounds (a chart's top) / held</th><td>{len(bounds)} / {held_bounds}"
                 "</td></tr>"
                 f"<tr><th>rows that could not be computed</th><td>{len(failed)}"
                 + "".join(f"<br>{html.escape(label)}: {html.escape(r.name)}" for label, r in failed)
                 + "</td></tr>"
                 f"<tr><th>held to a tolerance by the tests / within it</th><td>{len(held)} / {kept}</td></tr>"
                 f"<tr><th>figures</th><td>{nfig}</td></tr>"
                 f"<tr><th>sections failed</th><td>{len(failures)}"
                 + "".join(f"<br>{html.escape(name)}" for name, _ in failures) + "</td></tr></table>")
    return "\n".join(lines)


def _render_summary(item: Summary) -> str:
    parts = [f"<p>{html.escape(item.text)}</p>"]
    if item.rows:
        parts.append("<table class=summary><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in item.header)
                     + "</tr>")
        for row in item.rows:
            parts.append("<tr>" + "".join(f"<td>{_fmt(c)}</td>" for c in row) + "</tr>")
        parts.append("</table>")
    return "\n".join(parts)


def build_report(out_dir, quick: bool = False, progress=None, only=None) -> Path:
    """Run every report section and write ``out_dir/index.html``; returns its path.

    Raises
    ------
    SectionsFailed
        When a section raised: the page is written (it shows the traceback) before the exception.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    mods = discover_sections()
    sections: list[Section] = []
    failures = []
    for k, mod in enumerate(mods):
        try:
            sections.extend(sec for sec in mod.sections(quick) if only is None or sec.id in only)
        except Exception:  # noqa: BLE001 -- a failing section is shown on the page, the rest still builds
            failures.append((mod.__name__, traceback.format_exc(limit=4)))
        if progress is not None:
            progress(k + 1, len(mods))
    sections.sort(key=lambda s: s.order)
    rows: list[tuple[str, Row]] = []
    body, nav = [], []
    nfig = 0
    for sec in sections:
        nav.append(f'<a href="#{sec.id}">{html.escape(sec.title)}</a>')
        body.append(f'<section id="{sec.id}"><h2>{html.escape(sec.title)}</h2>')
        if sec.text:
            body.append(f"<p>{html.escape(sec.text)}</p>")
        for item in sec.items:
            if isinstance(item, Figure):
                nfig += 1
                png = item.png
                name = f"fig{nfig:02d}_{_slug(item.label)}.png"
                (out / name).write_bytes(png)
                b64 = base64.b64encode(png).decode()
                body.append(f'<div class="fig"><img alt="{html.escape(item.label)}" '
                            f'src="data:image/png;base64,{b64}"><div class="cap"><b>{html.escape(item.label)}'
                            f"</b>{html.escape(item.caption)}"
                            + (f'<p class="note">{html.escape(item.note)}</p>' if item.note else "")
                            + "</div></div>")
            elif isinstance(item, Table):
                body.append(_render_table(item, rows))
                with open(out / f"{_slug(item.label)}.csv", "w") as fh:
                    fh.write("quantity,published,computed,unit,kind,bound\n")
                    for r in item.rows:
                        got = "" if r.failed else r.computed
                        fh.write(f'"{r.name}",{"" if r.published is None else r.published},{got},{r.unit},'
                                 f'{r.kind},{r.bound}\n')
        body.append("</section>")
    for name, tb in failures:
        body.append(f'<section id="failed-{name}"><h2>Failed: {html.escape(name)}</h2>'
                    f'<div class="err">{html.escape(tb)}</div></section>')
    summary = ("".join(_render_summary(item) for sec in sections for item in sec.summary)
               + _counts_table(rows, nfig, failures))

    page = (f"<!doctype html><html lang=en><head><meta charset=utf-8><title>anisorotor reproduction report</title>"
            f"<style>{CSS}</style></head><body><h1>anisorotor {__version__}: reproduction of Malta (2009)</h1>"
            f"<p>Every table and figure of the seed that the package covers, recomputed"
            f"{' (quick: coarse grids)' if quick else ''}. Table rows are coloured by the relative difference: "
            f"green within 0.1 %, yellow within 5 %, red beyond (and rows that could not be computed).</p>"
            f"{summary}<nav>{' '.join(nav)}</nav>"
            + "\n".join(body) + SELF_CHECK + "</body></html>")
    index = out / "index.html"
    index.write_text(page)
    if failures:
        raise SectionsFailed(index, [(name.rsplit(".", 1)[-1], tb.strip().splitlines()[-1])
                                     for name, tb in failures])
    return index
