"""The new user's first job: `anisorotor reproduce --quick --out report`, opened in a browser."""

import csv
import html
import os
import re
import shutil
import subprocess
import sys
import types

import pytest

from anisorotor.cases.data import reference_rows

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")


AREAS = {"I": 1, "II": 2, "III": 3}


def _published_in_data() -> dict:
    """Row name as the report prints it -> the value of the shipped tables (Tables 2.2-2.4, C.1-C.5)."""
    out = {}
    for r in reference_rows("single_disk_rigid.csv"):
        for what, col in (("omega_1", "omega1"), ("omega_2", "omega2"), ("lower boundary", "lower_boundary"),
                          ("upper boundary", "upper_boundary")):
            out[f"model {r['model']}, mu_W {r['mu_w']}: {what}"] = float(r[col])
    for table, label, key in (("two_disk_rigid.csv", "model {}", "model"),
                              ("twisted_two_disk_rigid.csv", "{} elements", "elements")):
        for r in reference_rows(table):
            head = label.format(r[key]) + f", mu_W {r['mu_w']}: "
            out.update({head + f"omega_{k}": float(r[f"omega{k}"]) for k in range(1, 5)})
            for area, k in AREAS.items():
                for side in ("lower", "upper"):
                    if r[f"area{k}_{side}"]:
                        out[head + f"area {area} {side}"] = float(r[f"area{k}_{side}"])
    return out


def _table_rows(page: str) -> list:
    """(class, quantity, published, computed, rel. difference) of every row of the report's tables."""
    cells = re.findall(r'<tr class="([^"]*)"><td>(.*?)</td><td>(.*?)</td><td>(.*?)</td><td>.*?</td><td>(.*?)</td>',
                       page)
    return [(cls, *(html.unescape(c) for c in rest)) for cls, *rest in cells]


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    """The quick report, built once per run: pytest-xdist may hand this module's tests to both workers, and each
    would build it (75 s); the first builds it under a lock in the run's temporary folder, the other reads it."""
    import fcntl
    import json

    base = tmp_path_factory.getbasetemp()
    run_dir = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base  # xdist: popen-gwN of one run
    out, done = run_dir / "quick-report", run_dir / "quick-report.json"
    with open(run_dir / "quick-report.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists():
            proc = subprocess.run([sys.executable, "-m", "anisorotor", "reproduce", "--quick", "--out", str(out)],
                                  capture_output=True, text=True, timeout=600)
            done.write_text(json.dumps({"returncode": proc.returncode, "stderr": proc.stderr}))
    proc = json.loads(done.read_text())
    assert proc["returncode"] == 0, proc["stderr"]
    assert "More than 20 figures" not in proc["stderr"]  # every figure is closed once it is rendered
    return out / "index.html"


def test_report_has_every_section_with_content(report):
    html = report.read_text()
    assert "Failed:" not in html
    sections = re.findall(r'<section id="([^"]+)">(.*?)</section>', html, re.S)
    assert len(sections) >= 3
    for sid, body in sections:
        assert "<img" in body or "<table" in body, sid
    rows = _table_rows(html)
    # the published column is the shipped tables' (package data), value by value
    shipped = _published_in_data()
    shown = [(name, pub) for _, name, pub, _, _ in rows if name in shipped]
    assert len(shown) > 100
    for name, pub in shown:
        assert float(pub) == shipped[name], name
    # every printed difference and colour follows from the printed published and computed values
    checked = 0
    for cls, name, pub, got, rel in rows:
        m = re.fullmatch(r"(\d+\.\d+) %", rel)
        if not m:
            continue
        x = abs(float(got) / float(pub) - 1.0)
        assert abs(100 * x - float(m.group(1))) <= 5e-4 + 1e-3 * abs(float(got) / float(pub)), name
        if min(abs(x - b) for b in (1e-3, 5e-2)) > 1e-5:  # not at a colour's edge (6-digit rounding)
            assert cls == ("ok" if x <= 1e-3 else "near" if x <= 5e-2 else "off"), (name, cls, x)
        checked += 1
    assert checked > 100


def _summary(page):
    """The page's summary, from the title to the navigation, with its entities unescaped."""
    return html.unescape(page[page.index("<h1>"):page.index("<nav>")])


def _counts(page):
    """{group title: (rows, within 0.1 %, 1 %, 5 %)} of the summary's counts table."""
    found = re.findall(r"<tr><th>([^<]+)</th><td>(\d+)</td><td>(\d+)</td><td>(\d+)</td><td>(\d+)</td>", _summary(page))
    return {title: tuple(map(int, n)) for title, *n in found}


def test_summary_declares_the_fitted_inertia_and_counts_by_kind(report):
    """The summary opens with the fitted Theta_p against the seed's stated disk, on the same table values,
    and counts the dissertation's values apart from peer, derived and repeated ones."""
    summary = _summary(report.read_text())
    assert summary.index("Fitted parameter") < summary.index("distinct numerical values of the dissertation")
    fitted = re.search(r"<td>2\.028e-3 \(fitted\)</td><td>(\d+)</td><td>(\d+)</td>", summary)
    stated = re.search(r"<td>1\.8e-3 \(seed's disk\)</td><td>(\d+)</td><td>(\d+)</td>", summary)
    assert fitted and stated and fitted.group(1) == stated.group(1)
    assert int(stated.group(2)) < int(fitted.group(2)) / 2  # the stated disk misses most of them
    counts = _counts(report.read_text())
    peer = next(v for k, v in counts.items() if k.startswith("peer values"))
    assert peer[0] == 12  # ROSS's six frequencies at two speeds, never counted as the seed's
    assert "rows that could not be computed</th><td>0<" in summary


def _row(path, name):
    with open(path) as fh:
        return next(r for r in csv.DictReader(fh) if r["quantity"].startswith(name))


def test_failed_section_and_row_are_shown_and_exit_1(tmp_path, monkeypatch, capsys):
    """A row that cannot be computed is a red failure with its reason, not dropped; a section that raises
    is shown, and `reproduce` exits 1 with one line naming it."""
    from anisorotor.cli import main
    from anisorotor.report import build
    from anisorotor.report.base import Row, Section, Table

    def good(quick):
        rows = [Row("area I lower", 100.0, None, "rad/s", 1e-3, failure="2 unstable areas computed, 3 published"),
                Row("top", 0.8, 0.85, bound=">=")]
        return [Section("good", "Good", 10, [Table("T", "t", rows)])]

    def bad(quick):
        raise RuntimeError("no such area")

    mods = [types.SimpleNamespace(__name__="anisorotor.report.sec_good", sections=good),
            types.SimpleNamespace(__name__="anisorotor.report.sec_bad", sections=bad)]
    monkeypatch.setattr(build, "discover_sections", lambda: mods)
    assert main(["reproduce", "--out", str(tmp_path), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "sec_bad" in err and "no such area" in err
    html = (tmp_path / "index.html").read_text()
    assert "Failed: anisorotor.report.sec_bad" in html
    assert re.search(r'<tr class="off"><td>area I lower</td><td>100</td><td>failed</td>.*?not computed: 2 unstable '
                     r"areas computed, 3 published", html)
    assert re.search(r"<td>top</td><td>&ge; 0.8</td><td>0.85</td><td></td><td>bound held</td>", html)
    assert "rows that could not be computed</th><td>1<br>T: area I lower" in html
    assert re.search(r"held to a tolerance by the tests / within it</th><td>1 / 0<", html)
    assert _row(tmp_path / "T.csv", "area I lower")["computed"] == ""
    monkeypatch.setattr(build, "discover_sections", lambda: mods[:1])
    assert main(["reproduce", "--out", str(tmp_path), "--quiet"]) == 0


@pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium is not installed")
def test_report_renders_in_headless_chromium(report, tmp_path):
    proc = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                           "--no-first-run", "--disable-background-networking", "--disable-component-update",
                           "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}",
                           "--virtual-time-budget=10000", "--dump-dom", report.as_uri()],
                          capture_output=True, text=True, timeout=180)
    body = re.search(r"<body([^>]*)>", proc.stdout)
    assert body, proc.stderr[-2000:]
    attrs = dict(re.findall(r'data-([a-z-]+)="(\d+)"', body.group(1)))
    assert int(attrs["images-total"]) > 5
    assert attrs["images-loaded"] == attrs["images-total"]
    assert int(attrs["sections"]) >= 3 and attrs["empty-sections"] == "0"


@pytest.mark.slow
def test_full_report_builds_every_section(tmp_path):
    """The full report (about five minutes on one core, most of it the Floquet charts): no section fails, every
    table row the tests hold to a tolerance is within it."""
    proc = subprocess.run([sys.executable, "-m", "anisorotor", "reproduce", "--out", str(tmp_path), "--quiet"],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    html = (tmp_path / "index.html").read_text()
    assert "Failed:" not in html
    held = re.search(r"held to a tolerance by the tests / within it</th><td>(\d+) / (\d+)<", html)
    assert held and held.group(1) == held.group(2) and int(held.group(1)) > 300
    # every one of the 276 values of the shipped tables is on the page, with the shipped value as published
    shipped = _published_in_data()
    shown = [(name, pub) for _, name, pub, _, _ in _table_rows(html) if name in shipped]
    assert {name for name, _ in shown} == set(shipped) and len(shipped) == 276
    assert all(float(pub) == shipped[name] for name, pub in shown)
    # the summary names the fitted Theta_p and compares both on all 276 values of Tables 2.2-2.4, C.1-C.5
    summary = _summary(html)
    assert "Theta_p = 2.028e-3 kg m^2" in summary and "fitted to Tables 2.2-2.4 and C.1-C.3" in summary
    assert re.search(r"<td>2\.028e-3 \(fitted\)</td><td>276</td><td>276</td>", summary)
    stated = re.search(r"<td>1\.8e-3 \(seed's disk\)</td><td>276</td><td>(\d+)</td>", summary)
    assert stated and int(stated.group(1)) < 50
    # distinct values of the dissertation, apart from the 3-element twisted rows (20 reprints of model 7),
    # the numbers of areas (24), the ratios of Fig. 2.13 (3) and Sec. 3.4.2 (10), ROSS's 12 and the repeats
    counts = {k.split(" (")[0]: v for k, v in _counts(html).items()}
    assert counts["derived rows"][0] == 20 + 24 + 3 + 10
    assert counts["peer values"][0] == 12
    assert counts["distinct numerical values of the dissertation"][0] > 256  # the tables' distinct values and more
    assert "rows that could not be computed</th><td>0<" in summary and "sections failed</th><td>0<" in summary
    # Fig. 3.12b: the seed's 0.8 is its chart's top, a bound, and the scan goes beyond it
    top = _row(tmp_path / "Figs_2_18_and_3_12_structure.csv", "model 5, mu_L = 0.6: largest")
    beyond = _row(tmp_path / "Figs_2_18_and_3_12_structure.csv", "model 5, mu_L = 0.6: smallest")
    assert top["bound"] == ">=" and float(top["computed"]) >= 0.8 and float(beyond["computed"]) > 0.8
