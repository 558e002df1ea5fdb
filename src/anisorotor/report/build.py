"""Build the reproduction report: every section module ``sec_*.py``, one self-contained HTML page.

``anisorotor reproduce [--out DIR] [--quick]`` calls :func:`build_report`.
Figures are embedded as base64 PNG, so ``DIR/index.html`` stands alone; the
figure files and each table as CSV are written beside it too.
"""

from __future__ import annotations

import base64
import html
import importlib
import io
import pkgutil
import re
import traceback
from pathlib import Path

from .base import Figure, Section, Table

BANDS = (1e-3, 1e-2, 5e-2)


def discover_sections():
    from . import __path__ as pkg_path

    mods = []
    for info in sorted(pkgutil.iter_modules(pkg_path), key=lambda m: m.name):
        if info.name.startswith("sec_"):
            mods.append(importlib.import_module(f"{__package__}.{info.name}"))
    return mods


def _slug(label: str) -> str:
    """A file name from a label such as "Fig. 4.13b/4.15"."""
    return re.sub(r"[^A-Za-z0-9]+", "_", label).strip("_")


def _png(fig) -> bytes:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


def _rel(row):
    if row.published is None or row.published == 0:
        return None
    return abs(row.computed / row.published - 1.0)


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
table{border-collapse:collapse;margin:1em 0;font-size:.9em} td,th{border:1px solid #ccc;padding:.25em .6em;text-align:right}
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


def _render_table(t: Table, rows_out: list) -> str:
    parts = [f'<h3 id="{html.escape(t.label)}">{html.escape(t.label)}</h3>',
             f'<p class="cap">{html.escape(t.caption)}</p>',
             "<table><tr><th>quantity</th><th>published</th><th>computed</th><th>unit</th>"
             "<th>rel. difference</th></tr>"]
    for r in t.rows:
        rel = _rel(r)
        rows_out.append((rel, r.tolerance))
        cls = "" if rel is None else ("ok" if rel <= 1e-3 else "near" if rel <= 5e-2 else "off")
        parts.append(f'<tr class="{cls}"><td>{html.escape(r.name)}</td><td>{_fmt(r.published)}</td>'
                     f"<td>{_fmt(float(r.computed))}</td><td>{html.escape(r.unit)}</td>"
                     f"<td>{'&ndash;' if rel is None else f'{100 * rel:.3f} %'}</td></tr>")
    parts.append("</table>")
    if t.note:
        parts.append(f'<p class="note">{html.escape(t.note)}</p>')
    return "\n".join(parts)


def build_report(out_dir, quick: bool = False, progress=None, only=None) -> Path:
    """Run every report section and write ``out_dir/index.html``; returns its path."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    mods = discover_sections()
    sections: list[Section] = []
    failures = []
    for k, mod in enumerate(mods):
        try:
            sections.extend(sec for sec in mod.sections(quick) if only is None or sec.id in only)
        except Exception:  # a failing section is shown on the page, the rest still builds
            failures.append((mod.__name__, traceback.format_exc(limit=4)))
        if progress is not None:
            progress(k + 1, len(mods))
    sections.sort(key=lambda s: s.order)
    rows, body, nav = [], [], []
    nfig = 0
    for sec in sections:
        nav.append(f'<a href="#{sec.id}">{html.escape(sec.title)}</a>')
        body.append(f'<section id="{sec.id}"><h2>{html.escape(sec.title)}</h2>')
        if sec.text:
            body.append(f"<p>{html.escape(sec.text)}</p>")
        for item in sec.items:
            if isinstance(item, Figure):
                nfig += 1
                png = _png(item.fig)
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
                    fh.write("quantity,published,computed,unit\n")
                    for r in item.rows:
                        fh.write(f'"{r.name}",{"" if r.published is None else r.published},{r.computed},{r.unit}\n')
        body.append("</section>")
    for name, tb in failures:
        body.append(f'<section id="failed-{name}"><h2>Failed: {html.escape(name)}</h2>'
                    f'<div class="err">{html.escape(tb)}</div></section>')
    compared = [r for r, _ in rows if r is not None]
    counts = [sum(r <= b for r in compared) for b in BANDS]
    held = [(r, tol) for r, tol in rows if r is not None and tol is not None]
    kept = sum(r <= tol + 1e-12 for r, tol in held)
    summary = ("<table class=summary><tr><th>published values compared</th><td>{}</td></tr>"
               "<tr><th>within 0.1 %</th><td>{}</td></tr><tr><th>within 1 %</th><td>{}</td></tr>"
               "<tr><th>within 5 %</th><td>{}</td></tr>"
               "<tr><th>held to a tolerance by the tests / within it</th><td>{} / {}</td></tr>"
               "<tr><th>figures</th><td>{}</td></tr>"
               "<tr><th>sections failed</th><td>{}</td></tr></table>").format(
        len(compared), *counts, len(held), kept, nfig, len(failures))
    from .. import __version__

    page = (f"<!doctype html><html lang=en><head><meta charset=utf-8><title>anisorotor reproduction report</title>"
            f"<style>{CSS}</style></head><body><h1>anisorotor {__version__}: reproduction of Malta (2009)</h1>"
            f"<p>Every table and figure of the seed that the package covers, recomputed"
            f"{' (quick: coarse grids)' if quick else ''}. Table rows are coloured by the relative difference: "
            f"green within 0.1 %, yellow within 5 %, red beyond.</p>{summary}<nav>{' '.join(nav)}</nav>"
            + "\n".join(body) + SELF_CHECK + "</body></html>")
    index = out / "index.html"
    index.write_text(page)
    return index
