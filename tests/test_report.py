"""The new user's first job: `anisorotor reproduce --quick --out report`, opened in a browser."""

import re
import shutil
import subprocess
import sys

import pytest

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    proc = subprocess.run([sys.executable, "-m", "anisorotor", "reproduce", "--quick", "--out", str(out)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return out / "index.html"


def test_report_has_every_section_with_content(report):
    html = report.read_text()
    assert "Failed:" not in html
    sections = re.findall(r'<section id="([^"]+)">(.*?)</section>', html, re.S)
    assert len(sections) >= 3
    for sid, body in sections:
        assert "<img" in body or "<table" in body, sid
    assert "within 0.1 %" in html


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


def test_full_report_builds_every_section(tmp_path):
    """The full report (about a minute on two cores): no section fails, every table row the tests
    hold to a tolerance is within it."""
    proc = subprocess.run([sys.executable, "-m", "anisorotor", "reproduce", "--out", str(tmp_path), "--quiet"],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr
    html = (tmp_path / "index.html").read_text()
    assert "Failed:" not in html
    held = re.search(r"held to a tolerance by the tests / within it</th><td>(\d+) / (\d+)<", html)
    assert held and held.group(1) == held.group(2) and int(held.group(1)) > 300
