"""The web app in a real headless browser (Playwright driving the system Chromium, as CI installs it):
the scenarios of the issue, each checked against the command line. The screenshots of docs/app.md are
taken here, so that they show the page as it is: into docs/img with ``ANISOROTOR_SCREENSHOTS=docs``, else
into a temporary folder (a test run leaves the tracked files alone).
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from pathlib import Path

import pytest

pytest.importorskip("starlette", reason="the web app needs the 'app' extra")
sync_api = pytest.importorskip("playwright.sync_api", reason="the browser tests need playwright (the test extra)")
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = [pytest.mark.browser,
              pytest.mark.skipif(CHROMIUM is None, reason="no Chromium on this machine (CI installs it with apt)")]

import cli_inprocess  # noqa: E402
from app_server import LiveServer  # noqa: E402

IMG = (Path(__file__).resolve().parents[1] / "docs" / "img" if os.environ.get("ANISOROTOR_SCREENSHOTS") == "docs"
       else Path(tempfile.gettempdir()) / f"anisorotor-screenshots-{os.getpid()}")


@pytest.fixture(scope="module")
def server():
    with LiveServer() as s:
        yield s


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=["--no-sandbox"])
        yield b
        b.close()


@pytest.fixture
def page(browser, server):
    context = browser.new_context(viewport={"width": 1400, "height": 1000}, accept_downloads=True)
    pg = context.new_page()
    pg.set_default_timeout(30_000)
    pg.goto(server.url + "/")
    pg.wait_for_selector("body[data-ready=true]")
    yield pg
    context.close()


def cli_json(*argv):
    # in-process (tests/cli_inprocess.py): the command line's output, without a second interpreter to start
    out = cli_inprocess.run(*argv, "--json")
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def open_case(page, name):
    page.select_option("#builtin", name)
    page.click("#open")
    page.wait_for_selector("#case-status[data-valid=true]")


def edit(page, path, value):
    page.fill(f'[data-path="{path}"]', value)
    page.wait_for_function("document.getElementById('case-status').textContent !== 'checking...'")


def run(page, tab, **params):
    page.click(f'#tabs button[data-tab="{tab}"]')
    form = page.locator(f'form.panel[data-analysis="{tab}"]')
    for name, value in params.items():
        form.locator(f'[name="{name}"]').fill(str(value))
    form.locator("button[type=submit]").click()


def shot(page, name, selector=None):
    IMG.mkdir(exist_ok=True)
    (page.locator(selector) if selector else page).screenshot(path=str(IMG / f"app-{name}.png"))


def test_model3_at_half_anisotropy_unstable_interval_equals_the_cli(page):
    open_case(page, "model3")
    edit(page, "sections.flat.anisotropy", "0.5")
    page.wait_for_selector('span.mu[data-section=flat]:has-text("mu_W = 0.5000")')
    shot(page, "case")
    run(page, "stability", **{"from": 0, "to": 400})
    page.wait_for_selector("#unstable-intervals li.interval")
    shown = [[float(li.get_attribute("data-from")), float(li.get_attribute("data-to"))]
             for li in page.locator("#unstable-intervals li.interval").all()]
    want = cli_json("stability", "model3", "--from", "0", "--to", "400", "--set", "sections.flat.anisotropy=0.5")
    assert shown == want["unstable"]
    page.wait_for_selector("#plot-stability-growth .main-svg")  # the interactive plot is drawn
    shot(page, "stability", "#analyses")


def test_misspelt_key_in_an_upload_shows_did_you_mean_beside_it(page):
    text = Path(__file__).resolve().parents[1].joinpath("src/anisorotor/cases/model3.toml").read_text()
    text = text.replace("young_modulus", "young_modulous")
    page.set_input_files("#upload", files=[{"name": "typo.toml", "mimeType": "text/plain", "buffer": text.encode()}])
    err = page.wait_for_selector('.field-error[data-for="material.young_modulous"]')
    assert "did you mean 'young_modulus'?" in err.text_content()
    beside = err.evaluate("e => e.previousElementSibling.dataset.path")
    assert beside == "material.young_modulous"
    shot(page, "error", "#form-material")


def test_a_rotor_built_from_an_empty_case_in_the_forms(page):
    page.click("#empty")
    err = page.wait_for_selector(".field-error")
    assert page.get_attribute("#case-status", "data-valid") == "false"
    assert err.evaluate("e => e.parentElement.dataset.path") in ("sections", "elements", "bearings")
    page.click("#form-sections button:has-text('+ section')")
    for _ in range(2):
        page.click("#form-elements button:has-text('+ element')")
        page.click("#form-bearings button:has-text('+ bearing')")
    edit(page, "bearings.1.node", "2")
    # a massless shaft (the default) with no disk has no inertia: refused, naming the disks
    err = page.wait_for_selector('.field-error[data-for="disks"]')
    assert "no inertia" in err.text_content()
    page.click("#form-disks button:has-text('+ disk')")
    page.wait_for_selector("#case-status[data-valid=true]")
    assert page.get_attribute("#sketch", "src").startswith("data:image/png;base64,")
    assert "mu_W = 0.0000" in page.text_content("span.mu[data-section=section0]")  # a circle
    assert "2 elements, 1 disks, 2 bearings" in page.text_content("#summary")


def test_chart_cancelled_then_run_to_the_end_with_progress(page):
    open_case(page, "model3")
    params = {"key": "sections.flat.anisotropy", "start": 0.05, "stop": 0.6, "values": 800, "from": 0.5,
              "to": 1.5, "steps": 400}
    run(page, "chart", **params)
    page.wait_for_function("document.getElementById('progress').value > 0")
    page.click("#cancel")
    page.wait_for_selector("#job-status[data-state=cancelled]")
    assert page.eval_on_selector("#progress", "p => p.value") < 1
    page.locator('form.panel[data-analysis="chart"] button[type=submit]').click()
    seen, deadline = set(), time.time() + 120
    while page.get_attribute("#job-status", "data-state") != "done" and time.time() < deadline:
        seen.add(round(page.eval_on_selector("#progress", "p => p.value"), 3))
        time.sleep(0.05)
    assert page.get_attribute("#job-status", "data-state") == "done"
    assert any(0 < v < 1 for v in seen), seen  # the progress bar moved while the chart ran
    assert page.eval_on_selector("#progress", "p => p.value") == 1
    page.wait_for_selector("#plot-chart-chart .main-svg")
    shot(page, "chart", "#analyses")


def test_downloaded_case_loads_in_the_cli(page, tmp_path):
    open_case(page, "model3")
    edit(page, "sections.flat.anisotropy", "0.5")
    with page.expect_download() as dl:
        page.click("#download")
    path = tmp_path / "downloaded.toml"
    dl.value.save_as(path)
    got = cli_json("check", str(path))
    assert got == cli_json("check", "model3", "--set", "sections.flat.anisotropy=0.5")


def test_an_unreasonable_request_is_refused_beside_its_field(page):
    open_case(page, "model3")
    run(page, "chart", key="sections.flat.anisotropy", values=100000, steps=10000)  # 1e9 points
    err = page.wait_for_selector('form.panel[data-analysis=chart] .field-error[data-for="steps"]')
    assert "1e+09 points, more than 1e+07" in err.text_content()
    assert err.evaluate("e => e.previousElementSibling.name") == "steps"
    assert page.get_attribute("#job-status", "data-state") == "refused"


def test_two_tabs_keep_their_own_case_and_results(browser, server):
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    try:
        a, b = context.new_page(), context.new_page()
        for pg, case in ((a, "model3"), (b, "friswell-5.9.1")):
            pg.goto(server.url + "/")
            pg.wait_for_selector("body[data-ready=true]")
            open_case(pg, case)
        run(a, "modal", speed=0)
        run(b, "modal", speed=300)
        for pg in (a, b):
            pg.wait_for_selector("#job-status[data-state=done]")
        assert "model 3" in a.text_content("#case-status")
        assert "model 3" not in b.text_content("#case-status")
        want_a = cli_json("modal", "model3", "--speed", "0")
        want_b = cli_json("modal", "friswell-5.9.1", "--speed", "300")
        assert json.loads(a.text_content("#json-modal")) == want_a
        assert json.loads(b.text_content("#json-modal")) == want_b
    finally:
        context.close()


def test_modes_and_floquet_multipliers_on_screen(page):
    open_case(page, "friswell-5.9.1")
    run(page, "modal", speed=300)
    page.wait_for_selector("#job-status[data-state=done]")
    page.wait_for_selector("#plot-modal-modes .main-svg")
    assert json.loads(page.text_content("#json-modal")) == cli_json("modal", "friswell-5.9.1", "--speed", "300")
    shot(page, "modal", "#analyses")
    open_case(page, "flexible3-mu03")
    run(page, "floquet", speed=140)
    page.wait_for_selector("#result-floquet")
    page.wait_for_selector("#plot-floquet-multipliers .main-svg")
    assert "spectral radius" in page.text_content("#result-floquet")
    shot(page, "floquet", "#analyses")


def test_simulation_orbit_and_spectrum_on_screen(page):
    open_case(page, "model3")
    run(page, "simulation", speed=50, duration=1)
    page.wait_for_selector("#job-status[data-state=done]")
    for name in ("history", "orbit", "spectrum"):
        page.wait_for_selector(f"#plot-simulation-{name} .main-svg")
    links = [a.get_attribute("href") for a in page.locator("#result-simulation .downloads a").all()]
    assert any(h.split("?")[0].endswith("simulation.nc") for h in links)
    shot(page, "simulation", "#analyses")


def test_tabulated_bearing_coefficients_edit_as_lists(page):
    """A coefficient tabulated over speed shows as "a, b, c" and is edited as a list; a list of the wrong
    length is refused beside its field."""
    open_case(page, "journal-generator")
    speeds = page.input_value('[data-path="bearings.0.speeds"]')
    assert [float(x) for x in speeds.split(", ")[:2]] == [100.0, 150.0] and len(speeds.split(", ")) == 9
    edit(page, "bearings.0.damping_zy", ", ".join(["-500"] * 9))
    page.wait_for_selector("#case-status[data-valid=true]")
    edit(page, "bearings.0.damping_zy", "-500, -400")
    err = page.wait_for_selector('.field-error[data-for="bearings.0.damping_zy"]')
    assert "'speeds' has 9" in err.text_content()


def test_steady_state_sweep_draws_the_cli_bode_plot(page):
    """A damped flexible-bearing rotor swept through its first unstable region: the Bode plot's 1x z is the
    command line's, point for point, with a gap and a shaded band where there is no steady state."""
    open_case(page, "flexible3-mu03")
    edit(page, "damping.external_ratio", "0.05")
    page.wait_for_selector("#case-status[data-valid=true]")
    run(page, "response", **{"from": 30, "to": 150, "steps": 41})
    page.wait_for_selector("#job-status[data-state=done]", timeout=180_000)
    page.wait_for_selector("#plot-response-bode .main-svg")
    want = cli_json("response", "flexible3-mu03", "--from", "30", "--to", "150", "--steps", "41",
                    "--set", "damping.external_ratio=0.05")["steady_states"]
    traces = page.eval_on_selector("#plot-response-bode", "d => d.data.map((t) => [t.name, t.x, t.y])")
    assert [t[0] for t in traces[:8]] == ["0x z", "0x y", "1x z", "1x y", "2x z", "2x y", "3x z", "3x y"]
    _, x, y = traces[2]
    assert x == [s["speed"] for s in want]
    assert y == [s["disks"][0]["harmonics"][1]["z"][0] if s["stable"] else None for s in want]
    bad = [s["speed"] for s in want if not s["stable"]]
    assert bad, "the sweep should cross an unstable speed"
    shown = [[float(li.get_attribute("data-from")), float(li.get_attribute("data-to"))]
             for li in page.locator("#response-unstable li.interval").all()]
    assert shown[0][0] == bad[0] and shown[-1][1] == bad[-1]
    assert page.eval_on_selector("#plot-response-bode", "d => d.layout.shapes.length") == len(shown)
    shot(page, "response", "#analyses")


def test_a_crack_is_edited_in_the_forms_and_checked_beside_its_field(page):
    """The cracked-shaft case shows its crack in the forms; a crack past the compliance law's depth is
    refused beside the depth field, with the library's reason."""
    open_case(page, "cracked-shaft")
    assert float(page.input_value('[data-path="cracks.0.depth"]')) == 0.3
    edit(page, "cracks.0.depth", "0.7")
    err = page.wait_for_selector('.field-error[data-for="cracks.0.depth"]')
    assert "0.5" in err.text_content()


def test_a_result_says_its_case_and_another_case_marks_it(page):
    """Every result is labelled with its case, analysis and settings; opening another case keeps the old result
    on screen only with a notice that it is of the case before (it never passes for the new one's)."""
    open_case(page, "model3")
    run(page, "modal", speed=100)
    label = page.wait_for_selector("#result-modal .result-label")
    assert label.get_attribute("data-case") == "model 3"  # the case's own name
    assert "case model 3 · modal · speed 100" in label.text_content()
    assert page.locator("#result-modal .stale").count() == 0
    open_case(page, "model1")
    stale = page.wait_for_selector("#result-modal .stale")
    assert "not the case now open" in stale.text_content() and "model 3" in stale.text_content()


def test_workbench_case_beside_results_and_runs_remembered(page):
    """At 1400 x 900 the case and the results sit side by side with no horizontal scrolling (wide tables scroll
    in their own panel); every run is listed, any earlier one can be shown again, and one of the same analysis
    overlaid on the plot on screen."""
    page.set_viewport_size({"width": 1400, "height": 900})
    open_case(page, "test-rig")
    assert page.evaluate("document.documentElement.scrollWidth") <= 1400
    case_box = page.locator("[data-testid=case-editor]").bounding_box()  # the stable hooks, not the markup
    results_box = page.locator("[data-testid=results]").bounding_box()
    assert case_box["x"] + case_box["width"] <= results_box["x"] + 1 and results_box["y"] < 200  # side by side
    # the sketch's smallest labels (8 pt at the 120 dpi it is drawn at) as shown: at least 11 px
    shown = page.evaluate("(() => { const i = document.getElementById('sketch'); "
                          "return i.clientWidth / i.naturalWidth; })()")
    assert 8 * 120 / 72 * shown >= 11, shown
    run(page, "campbell", **{"from": 0, "to": 300, "steps": 31})
    page.wait_for_selector("[data-testid=run-history] li:nth-child(1)")
    open_case(page, "model3")
    run(page, "campbell", **{"from": 0, "to": 300, "steps": 31})
    page.wait_for_selector("#history-list li:nth-child(2)")
    assert "case model 3" in page.text_content("#results .result-label")
    traces = page.evaluate("document.getElementById('plot-campbell-campbell').data.length")
    page.click("#history-list li:nth-child(1) button.overlay")
    page.wait_for_selector("#results .overlaid")
    assert page.evaluate("document.getElementById('plot-campbell-campbell').data.length") > traces
    page.click("#history-list li:nth-child(1) button.show")
    page.wait_for_selector("#results .result-label[data-case='test rig']")
    assert page.locator("#history-list li.current").get_attribute("data-job") == \
        page.locator("#results .result").get_attribute("data-job")


def test_two_cases_stability_runs_listed_and_the_first_shown_again_with_its_own_numbers(page):
    """Model3's stability, then flexible3-mu03's: the run history lists both with their case names, and the
    first shown again gives its own numbers, the command line's (issue 27's "runs remembered")."""
    open_case(page, "model3")
    run(page, "stability", **{"from": 0, "to": 400})
    page.wait_for_selector("[data-testid=run-history] li:nth-child(1)")
    open_case(page, "flexible3-mu03")
    run(page, "stability", **{"from": 26.13, "to": 261.28})
    page.wait_for_selector("[data-testid=run-history] li:nth-child(2)")
    page.wait_for_selector("#results .result-label[data-case='flexible3-mu03']")
    items = page.locator("[data-testid=run-history] li")
    assert "model 3" in items.nth(0).text_content() and "stability" in items.nth(0).text_content()
    assert "flexible3-mu03" in items.nth(1).text_content()
    second = json.loads(page.text_content("#json-stability"))
    assert second == cli_json("stability", "flexible3-mu03", "--from", "26.13", "--to", "261.28")
    items.nth(0).locator("button.show").click()
    page.wait_for_selector("#results .result-label[data-case='model 3']")
    assert json.loads(page.text_content("#json-stability")) == cli_json("stability", "model3", "--from", "0",
                                                                        "--to", "400")


def test_hill_tab_shows_its_truncation(page):
    open_case(page, "flexible3-mu03")
    run(page, "hill", speed=140)
    p = page.wait_for_selector("#result-hill .truncation")
    n = int(p.get_attribute("data-truncation"))
    assert n >= 1 and f"harmonics -{n}..{n}" in p.text_content()
    page.wait_for_selector("#plot-hill-multipliers .main-svg")


def test_tabulated_coefficients_in_a_table_editor_with_their_plot(page, tmp_path):
    """A bearing tabulated over speed gets a table (a row per speed, a column per coefficient) and a plot of each
    coefficient against speed; a cell edits that value of the case's list (the "a, b, c" box follows), the plot
    follows, the edited case is what the schema checks, and an analysis of it on the page gives the command
    line's numbers on the case file the page saves."""
    open_case(page, "journal-generator")
    table = page.wait_for_selector("#table-bearings-0")
    assert page.locator("#table-bearings-0 tr[data-row]").count() == 9
    page.wait_for_selector("#plot-bearings-0 .main-svg")
    n_coefficients = page.locator("#table-bearings-0 th").count() - 1  # less the speed column
    assert page.evaluate("document.getElementById('plot-bearings-0').data.length") == n_coefficients
    page.fill('[data-path="bearings.0.stiffness_z.2"]', "2.5e8")
    page.wait_for_function("document.getElementById('case-status').textContent !== 'checking...'")
    assert page.input_value('[data-path="bearings.0.stiffness_z"]').split(", ")[2] == "250000000"
    y = page.evaluate("document.getElementById('plot-bearings-0').data.find(t => t.name === 'stiffness_z').y[2]")
    assert y == 2.5e8
    page.wait_for_selector("#case-status[data-valid=true]")
    with page.expect_download() as dl:
        page.click("#download")
    saved = tmp_path / "edited.toml"
    dl.value.save_as(saved)
    # between the table's 150 and 200 rad/s rows, the second (its row 2, 200 rad/s) edited: the page's Floquet run
    # gives the command line's numbers on the saved file, and not the unedited case's
    run(page, "floquet", speed=180)
    page.wait_for_selector("#job-status[data-state=done]")
    edited = json.loads(page.text_content("#json-floquet"))
    assert edited == cli_json("floquet", str(saved), "--speed", "180")
    assert edited["spectral_radius"] != cli_json("floquet", "journal-generator", "--speed", "180")["spectral_radius"]
    page.fill('[data-path="bearings.0.speeds.3"]', "120")  # no longer increasing: the schema names the key
    err = page.wait_for_selector('.field-error[data-for="bearings.0.speeds"]')
    assert "strictly ascending" in err.text_content() and table.is_visible()


SHAPES = Path(os.environ.get("ANISOROTOR_SHAPE_SHOTS", str(IMG)))


def test_campbell_result_draws_a_chosen_modes_shape_with_the_clis_whirl(page):
    """A Campbell result offers the shape of any mode at any of its speeds (a slider over the speeds, a menu of the
    modes, or a click on a curve): drawn as the modal tab draws it, and its whirl is that of `anisorotor modal
    --speed S --json` for the mode."""
    open_case(page, "model3")
    run(page, "campbell", **{"from": 0, "to": 300, "steps": 31})
    plot = page.wait_for_selector('#result-campbell [data-testid="mode-shape"][data-drawn]')
    speeds = page.evaluate("document.getElementById('plot-campbell-campbell').data[0].x")
    page.fill('[data-testid="shape-speed"]', "20")
    want = cli_json("modal", "model3", "--speed", str(speeds[20]))
    for mode in range(1, len(want["whirl"]) + 1):
        page.select_option('[data-testid="shape-mode"]', str(mode))
        page.wait_for_selector(f'#result-campbell [data-testid="mode-shape"][data-drawn="{speeds[20]:g}:{mode}"]')
        assert plot.get_attribute("data-whirl") == want["whirl"][mode - 1]
        assert f"{want['whirl'][mode - 1]} whirl" in page.text_content("#result-campbell .shape-status")
    page.wait_for_selector("#plot-campbell-shape3d .main-svg")
    title = page.evaluate("document.getElementById('plot-campbell-shape3d').layout.title.text")
    assert title.startswith(f"mode {len(want['whirl'])}:") and f"Omega = {speeds[20]:g} rad/s" in title
    assert page.evaluate("document.getElementById('plot-campbell-campbell').layout.shapes[0].x0") == speeds[20]
    # a click on a curve's point asks that speed and the mode numbered there (Plotly's click event, as it sends it)
    picked = page.evaluate("""(() => { const d = document.getElementById('plot-campbell-campbell');
        const t = d.data[0]; d.emit('plotly_click', {points: [{pointIndex: 7, customdata: t.customdata[7], data: t}]});
        return t.customdata[7]; })()""")
    page.wait_for_selector(f'#result-campbell [data-testid="mode-shape"][data-drawn="{speeds[7]:g}:{picked}"]')
    want = cli_json("modal", "model3", "--speed", str(speeds[7]))
    assert plot.get_attribute("data-whirl") == want["whirl"][picked - 1]
    SHAPES.mkdir(parents=True, exist_ok=True)
    page.locator("#plot-campbell-campbell").screenshot(path=str(SHAPES / "campbell-diagram.png"))
    page.locator("#campbell-shape").screenshot(path=str(SHAPES / "campbell-shape.png"))


def test_stable_floquet_result_draws_its_dominant_multipliers_shape(page):
    """The damped flexible-bearing rotor at a stable speed: the Floquet result draws the shape of its dominant
    multiplier (data-testid mode-shape), with the whirl of the result's JSON, which is the command line's; Hill's
    result at that speed draws the same solution with the same whirl."""
    open_case(page, "flexible3-mu03")
    edit(page, "damping.external_ratio", "0.05")
    page.wait_for_selector("#case-status[data-valid=true]")
    run(page, "floquet", speed=60)
    plot = page.wait_for_selector('#result-floquet [data-testid="mode-shape"][data-shape="dominant-multiplier"]')
    page.wait_for_selector("#plot-floquet-shape3d .main-svg")
    shown = json.loads(page.text_content("#json-floquet"))
    want = cli_json("floquet", "flexible3-mu03", "--speed", "60", "--set", "damping.external_ratio=0.05")
    assert shown["classification"] == want["classification"] == "stable"
    assert shown["dominant"] == want["dominant"] and plot.get_attribute("data-whirl") == want["dominant"]["whirl"]
    assert f"{want['dominant']['whirl']} whirl" in page.text_content("#result-floquet p.dominant")
    bold = page.evaluate("document.getElementById('plot-floquet-shape3d').data.find(t => t.line.width === 6)")
    zeta = [complex(*c) for c in want["dominant"]["zeta"]]
    eta = [complex(*c) for c in want["dominant"]["eta"]]
    scale = max(abs(c) for c in zeta + eta)
    assert bold["x"] == want["dominant"]["positions"]
    assert bold["y"] == pytest.approx([c.real / scale for c in zeta], abs=1e-12)
    SHAPES.mkdir(parents=True, exist_ok=True)
    page.locator("#plot-floquet-shape3d").screenshot(path=str(SHAPES / "floquet-dominant-shape.png"))
    page.locator("#result-floquet table.values").screenshot(path=str(SHAPES / "floquet-multipliers.png"))
    run(page, "hill", speed=60)
    hill_plot = page.wait_for_selector('#result-hill [data-testid="mode-shape"][data-shape="dominant-multiplier"]')
    assert hill_plot.get_attribute("data-whirl") == want["dominant"]["whirl"]
    page.wait_for_selector("#plot-hill-shape3d .main-svg")
    page.locator("#plot-hill-shape3d").screenshot(path=str(SHAPES / "hill-dominant-shape.png"))
