"""The web app's server, over HTTP: the case handling is the command line's (same schema errors, same
numbers), the limits are the command line's, nothing typed reads a file or runs, tabs are kept apart.
The browser itself: tests/test_app_browser.py.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
import tomllib
import urllib.request

import pytest

pytest.importorskip("starlette", reason="the web app needs the 'app' extra")
pytest.importorskip("uvicorn", reason="the web app needs the 'app' extra")

import cli_inprocess  # noqa: E402
from app_server import LiveServer, free_port  # noqa: E402

from anisorotor.app.cases import MAX_UPLOAD_BYTES  # noqa: E402
from anisorotor.cases.files import load_case, load_raw  # noqa: E402


@pytest.fixture(scope="module")
def server():
    with LiveServer() as s:
        yield s


def cli_json(*argv):
    # in-process (tests/cli_inprocess.py): the command line's output, without a second interpreter to start
    out = cli_inprocess.run(*argv, "--json")
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def run_job(server, analysis, case, params, session="testsession0001"):
    status, job = server.request("/api/jobs", {"session": session, "analysis": analysis, "case": case,
                                               "params": params}, session=session)
    assert status == 200, job
    return server.wait(job["id"], session)


def test_page_and_plotly_are_served_locally(server):
    status, page = server.request("/")
    assert status == 200 and b"/static/plotly.min.js" in page and b"https://" not in page
    status, js = server.request("/static/plotly.min.js")
    assert status == 200 and len(js) > 1_000_000


def test_stability_equals_the_cli(server):
    raw = server.request("/api/cases/model3")[1]["case"]
    raw["sections"]["flat"]["anisotropy"] = 0.5
    job = run_job(server, "stability", raw, {"from": "0", "to": "400"})
    assert job["state"] == "done", job
    want = cli_json("stability", "model3", "--from", "0", "--to", "400", "--set", "sections.flat.anisotropy=0.5")
    assert job["view"]["json"] == want


def test_modal_and_floquet_equal_the_cli(server):
    raw = load_raw("friswell-5.9.1")[1]
    job = run_job(server, "modal", raw, {"speed": "300"})
    assert job["view"]["json"] == cli_json("modal", "friswell-5.9.1", "--speed", "300")
    raw = load_raw("flexible3-mu03")[1]
    job = run_job(server, "floquet", raw, {"speed": "140"})
    assert job["view"]["json"] == cli_json("floquet", "flexible3-mu03", "--speed", "140")


def test_schema_error_is_the_cli_one_with_its_key(server):
    text = load_raw("model3")[1]
    text["material"] = {"young_modulous": 2.1e11}
    status, out = server.request("/api/check", {"case": text})
    assert status == 200 and not out["ok"]
    assert out["error"] == {"key": "material.young_modulous", "message": "unknown key (did you mean 'young_modulus'?)"}


def test_download_loads_in_the_cli_unchanged(server, tmp_path):
    raw = server.request("/api/cases/model3")[1]["case"]
    raw["sections"]["flat"]["anisotropy"] = 0.5
    status, text = server.request("/api/toml", {"case": json.loads(json.dumps(raw))})
    assert status == 200
    path = tmp_path / "case.toml"
    path.write_bytes(text)
    assert load_case(str(path)) == load_case("model3", ["sections.flat.anisotropy=0.5"])
    assert tomllib.loads(text.decode())["material"]["young_modulus"] == 210e9


def test_no_path_reads_a_file(server, tmp_path):
    secret = tmp_path / "secret.toml"
    secret.write_text('name = "secret"\n')
    for name in (str(secret), "../cases/model3", "..%2F..%2Fetc%2Fpasswd", "model3.toml"):
        status, out = server.request(f"/api/cases/{name}")
        assert status in (400, 404), (name, out)
    status, out = server.request(f"/api/cases/{secret.stem}")  # a file in the working directory is no case
    assert status == 400 and "no such built-in case" in out["error"]["message"]
    for name in ("../app/server.py", "index.html", "..%2F__init__.py"):
        assert server.request(f"/static/{name}")[0] == 404


def test_upload_is_size_limited_and_toml_only(server):
    status, out = server.request("/api/upload", {"text": "x" * (MAX_UPLOAD_BYTES + 1)})
    assert status == 400 and f"more than the {MAX_UPLOAD_BYTES // 1024} kB" in out["error"]["message"]
    status, out = server.request("/api/upload", {"text": "import os\nos.system('echo hi')\n"})
    assert status == 400 and "invalid TOML" in out["error"]["message"]


def test_unreasonable_requests_are_refused_like_the_cli(server):
    raw = load_raw("model3")[1]
    params = {"key": "sections.flat.anisotropy", "start": "0.1", "stop": "0.5", "values": "100000",
              "from": "0", "to": "400", "steps": "10000"}  # 1e9 points
    status, out = server.request("/api/jobs", {"session": "testsession0001", "analysis": "chart", "case": raw,
                                               "params": params})
    assert status == 400 and out["error"]["key"] == "steps" and "1e+09 points" in out["error"]["message"]
    status, out = server.request("/api/jobs", {"session": "testsession0001", "analysis": "campbell", "case": raw,
                                               "params": {"from": "0", "to": "1", "steps": "1000000"}})
    assert out["error"] == {"key": "steps", "message": "must be between 2 and 100000, got 1000000"}
    job = run_job(server, "simulation", raw, {"mode": "speed", "speed": "100", "duration": "1e9"})
    assert job["state"] == "error" and "integration steps" in job["error"]["message"]
    status, out = server.request("/api/jobs", {"session": "testsession0001", "analysis": "modal", "case": raw,
                                               "params": {"speed": "__import__('os')"}})
    assert out["error"]["key"] == "speed" and "expected a number" in out["error"]["message"]


def test_requests_from_elsewhere_are_refused(server):
    raw = load_raw("model3")[1]
    assert server.request("/", headers={"Host": "evil.example"})[0] == 403
    assert server.request("/api/check", {"case": raw}, headers={"Origin": "http://evil.example"})[0] == 403
    req = urllib.request.Request(server.url + "/api/check", data=json.dumps({"case": raw}).encode(),
                                 headers={"Content-Type": "text/plain"}, method="POST")
    with pytest.raises(urllib.error.HTTPError) as err:
        urllib.request.urlopen(req, timeout=10)
    assert err.value.code == 415


def test_tabs_do_not_see_each_others_jobs(server):
    raw = load_raw("model3")[1]
    a = run_job(server, "modal", raw, {"speed": "0"}, session="tabaaaaaaaaaaaa")
    status, out = server.request(f"/api/jobs/{a['id']}", session="tabbbbbbbbbbbbb")
    assert status == 400 and "no job" in out["error"]["message"]
    assert server.request(f"/api/jobs/{a['id']}/modal.csv?session=tabbbbbbbbbbbbb", session="x" * 12)[0] == 400


def test_cancel_stops_a_chart_at_its_next_step(server):
    raw = load_raw("model3")[1]
    params = {"key": "sections.flat.anisotropy", "start": "0.05", "stop": "0.6", "values": "4000", "from": "0.5",
              "to": "1.5", "steps": "400", "normalized": True}
    status, job = server.request("/api/jobs", {"session": "testsession0002", "analysis": "chart", "case": raw,
                                               "params": params}, session="testsession0002")
    time.sleep(0.3)
    status, out = server.request("/api/jobs", {"session": "testsession0002", "analysis": "modal", "case": raw,
                                               "params": {}}, session="testsession0002")
    assert status == 400 and "still running" in out["error"]["message"]
    server.request(f"/api/jobs/{job['id']}/cancel", {}, session="testsession0002")
    done = server.wait(job["id"], "testsession0002")
    # stopped before its last row (or before its first: the chart builds every value's rotor first)
    assert done["state"] == "cancelled" and (done["total"] == 0 or done["done"] < done["total"])


def test_token_required_off_localhost():
    from anisorotor.app import server_token

    assert server_token("127.0.0.1", None) == (None, False)
    token, generated = server_token("0.0.0.0", None)
    assert generated and len(token) >= 24
    with LiveServer(token="s3cret-token") as s:
        assert s.request("/api/info")[0] == 401
        assert s.request("/api/info", headers={"X-Anisorotor-Token": "s3cret-token"})[0] == 200


def test_serve_answers_within_30_seconds(tmp_path):
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "anisorotor", "serve", "--no-browser", "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline, page = time.time() + 30, None
        while time.time() < deadline and page is None:
            try:
                with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=2) as r:
                    page = r.read().decode()
            except OSError:
                time.sleep(0.2)
        assert page is not None and "<title>anisorotor</title>" in page
    finally:
        proc.terminate()
        out, err = proc.communicate(timeout=10)
    assert f"http://localhost:{port}/" in out, (out, err)


def test_serve_off_localhost_prints_a_token(tmp_path):
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "anisorotor", "serve", "--no-browser", "--host", "0.0.0.0",
                             "--port", str(port)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        first = proc.stdout.readline()
        second = proc.stdout.readline()
    finally:
        proc.terminate()
        proc.communicate(timeout=10)
    assert "needs the token" in first and "?token=" in second


def test_steady_state_response_at_one_speed_is_the_library_s(server):
    from anisorotor.analysis.response import steady_state

    raw = load_raw("flexible3-mu03")[1]
    f3 = load_case("flexible3-mu03")
    job = run_job(server, "response", raw, {"mode": "speed", "speed": "60", "from": "", "steps": "101"})
    assert job["state"] == "done", job
    assert job["view"]["json"] == steady_state(f3, [60.0]).to_dict()
    rows = job["view"]["summary"]["disks"][0]["harmonics"]
    assert [h["order"] for h in rows] == [0, 1, 2, 3] and all(h["z"][0] > 0 for h in rows)
    assert "orbit" in job["view"]["figures"] and job["downloads"] == ["response"]
    # the toggles reach the library: unbalance alone drives the odd orders of the fixed frame only (its
    # rotating-frame load is static), and they are those of both loads together (the system is linear)
    alone = run_job(server, "response", raw, {"speed": "60", "gravity": False})["view"]["json"]["disks"][0]
    for h, both in zip(alone["harmonics"], rows):
        assert h["z"] == (both["z"] if h["order"] % 2 else [0.0, 0.0]), h
    # inside the first unstable region (81.88 .. 102.84 rad/s): no steady state, as the command line says
    job = run_job(server, "response", raw, {"speed": 90})
    assert job["view"]["json"] == {"speed": 90.0, "stable": False, "disks": []} and job["view"]["figures"] == {}


@pytest.mark.parametrize("params, key, words", [
    ({"speed": "sixty"}, "speed", "expected a number"),
    ({"speed": "0"}, "speed", "must be positive"),
    ({"speed": "60", "from": "10", "to": "20"}, "speed", "not both"),
    ({"from": "10"}, "to", "needed"),
    ({"from": "20", "to": "10"}, "to", "need from < to"),
    ({"from": "-1", "to": "10"}, "from", "must be positive"),
    ({"from": "10", "to": "20", "steps": "1"}, "steps", "between 2 and 100000"),
    ({"speed": "60", "orders": "-1"}, "orders", "between 0 and 64"),
    ({"speed": "60", "orders": "2.5"}, "orders", "whole number"),
    ({"speed": "60", "harmonics": "0"}, "harmonics", "between 1 and 512"),
    ({"speed": "60", "gravity": "maybe"}, "gravity", "true or false"),
    ({"speed": "60", "gravity": False, "unbalance": False}, "unbalance", "nothing drives"),
    ({"mode": "run-up", "speed": "60"}, "mode", "one of sweep, speed"),
])
def test_steady_state_response_refuses_each_bad_field_by_name(server, params, key, words):
    raw = load_raw("flexible3-mu03")[1]
    status, out = server.request("/api/jobs", {"session": "testsession0003", "analysis": "response", "case": raw,
                                               "params": params}, session="testsession0003")
    assert status == 400 and out["error"]["key"] == key and words in out["error"]["message"], out


def test_steady_state_response_needs_a_disk(server):
    raw = load_raw("flexible3-mu03")[1]
    raw.pop("disks")
    raw["point_masses"] = [{"node": 1, "mass": 1.0}]
    status, out = server.request("/api/jobs", {"session": "testsession0003", "analysis": "response", "case": raw,
                                               "params": {"speed": "60"}}, session="testsession0003")
    assert status == 400 and out["error"]["key"] == "disks", out


def test_downloaded_figures_use_the_pages_axes_and_mode_numbers_match_the_modal_table():
    """The page draws Campbell diagrams and growth rates over Omega in rad/s; their downloaded PNG/SVG are drawn
    with the keywords the view declares, on the same axes (the library's default is Omega/omega_1, the seed's).
    The Campbell legend numbers the modes as the modal table does at the first speed (ascending frequency)."""
    import numpy as np

    from anisorotor import campbell, modal, stability
    from anisorotor.app import views

    rotor = load_case("model3")
    speeds = np.linspace(0.0, 300.0, 31)
    res = campbell(rotor, speeds)
    view = views.campbell_view(res)
    fig = res.plot(**view["plot"]["campbell"])
    assert "rad/s" in fig.axes[-1].get_xlabel() and view["figures"]["campbell"]["layout"]["xaxis"]["title"]["text"] \
        == "Omega [rad/s]"
    np.testing.assert_allclose(fig.axes[0].lines[0].get_xdata(), speeds)  # not speeds / omega_1
    table = {f"mode {r['mode']}": r["im"] for r in views.modal_view(modal(rotor, 0.0))["summary"]["rows"]}
    curves = view["figures"]["campbell"]["data"][:-1]  # the last: the line Omega
    assert {d["name"].split(" (")[0] for d in curves} == set(table)  # a mode crossing Im = 0 may show twice
    for d in curves:  # the curve a number names starts at that row's frequency
        assert abs(float(d["y"][0]) - table[d["name"].split(" (")[0]]) <= 1e-9 * max(table.values()), d["name"]
    at = 20  # 200 rad/s: each curve there is the modal table's fixed-frame whirl speed of its mode, backward too
    rows = {f"mode {r['mode']}": r for r in views.modal_view(modal(rotor, speeds[at]))["summary"]["rows"]}
    for d in curves:
        row = rows[d["name"].split(" (")[0]]
        assert abs(float(d["y"][at]) - row["fixed"]) <= 1e-9 * row["fixed"], (d["name"], d["y"][at], row)
    st = stability(rotor, 0.0, 400.0)
    sv = views.stability_view(st)
    assert "rad/s" in st.plot(**sv["plot"]["stability"]).axes[0].get_xlabel()


def test_hill_beside_floquet_with_its_truncation(server):
    """The Hill tab: the multipliers by Hill's method at one speed, with the truncation used, agree with the
    Floquet tab's monodromy multipliers (two routes to the same spectral radius); a bad truncation is refused
    by name."""
    raw = load_raw("flexible3-mu03")[1]
    hill_job = run_job(server, "hill", raw, {"speed": "140"})
    floquet_job = run_job(server, "floquet", raw, {"speed": "140"})
    assert hill_job["state"] == "done" and floquet_job["state"] == "done", (hill_job, floquet_job)
    h, f = hill_job["view"]["summary"], floquet_job["view"]["summary"]
    assert h["truncation"] >= 1 and abs(h["spectral_radius"] - f["spectral_radius"]) <= 1e-6
    title = hill_job["view"]["figures"]["multipliers"]["layout"]["title"]["text"]
    assert f"-{h['truncation']}..{h['truncation']}" in title
    status, out = server.request("/api/jobs", {"session": "testsession0001", "analysis": "hill", "case": raw,
                                              "params": {"speed": "140", "truncation": "0"}},
                                 session="testsession0001")
    assert status == 400 and out["error"]["key"] == "truncation", out


def test_modal_result_draws_each_mode_in_3d_with_its_whirl():
    """The modal view's 3D mode shapes: one mode visible at a time, chosen from a menu; each mode's bold line is
    the shape (both planes) at phase 0 scaled to the largest amplitude, and its title says the frequency and
    whirl direction of the modal table's row."""
    import numpy as np

    from anisorotor import modal
    from anisorotor.app import views

    res = modal(load_case("friswell-5.9.1"), 300.0)
    view = views.modal_view(res)
    fig, rows = view["figures"]["shape3d"], view["summary"]["rows"]
    buttons = fig["layout"]["updatemenus"][0]["buttons"]
    assert len(buttons) == min(6, len(rows))
    for k, b in enumerate(buttons):
        shown = [t for t, v in zip(fig["data"], b["args"][0]["visible"]) if v]
        bold = [t for t in shown if t["line"]["width"] == 6]
        assert len(bold) == 1
        nodes, z, e = res.shape(res.pairs[k])
        scale = max(np.abs(z).max(), np.abs(e).max())
        np.testing.assert_allclose(bold[0]["y"], z.real / scale, atol=1e-12)
        np.testing.assert_allclose(bold[0]["z"], e.real / scale, atol=1e-12)
        assert f"{rows[k]['whirl']} whirl" in b["args"][1]["title"]["text"]


def test_a_job_waiting_for_a_first_compilation_says_so():
    """A kernel that must compile on first use (numba's cache empty) gives its notice to the job whose worker
    waits for it, which the page shows beside the progress ("compiling the Floquet kernel, once after
    install: ~5 s"); a kernel already compiled gives none."""
    import time as _time

    from anisorotor.app.jobs import JobManager
    from anisorotor.numerics import warmup

    class Uncompiled:  # a dispatcher whose on-disk cache holds nothing (numba's internals, as is_cached reads them)
        signatures: list = []

        class _cache:
            class _cache_file:
                @staticmethod
                def _load_index():
                    return {}

    jobs = JobManager(workers=1)
    try:
        def work(progress):
            warmup.first_use("floquet", Uncompiled())
            return {}, {}

        job = jobs.submit("testsession0002", "floquet", work)
        while job.state in ("queued", "running"):
            _time.sleep(0.01)
        assert job.status()["note"] == "compiling the Floquet kernel, once after install: ~5 s"
        done = jobs.submit("testsession0002", "floquet", lambda progress: ({}, {}))
        while done.state in ("queued", "running"):
            _time.sleep(0.01)
        assert done.status()["note"] == ""
    finally:
        jobs.shutdown()
        warmup.set_notice(None)


def test_campbell_mode_shape_is_the_modal_analysis_at_that_speed(server):
    """A Campbell result's chosen mode at a chosen speed (/api/shape): the modal analysis there in the diagram's
    frame, the mode numbered as `anisorotor modal --speed` numbers it, with that command's whirl; its shape the
    modal result's (both planes, scaled to the largest amplitude); a mode the rotor does not have is refused by
    name."""
    import numpy as np

    from anisorotor import modal

    raw = server.request("/api/cases/model3")[1]["case"]
    job = run_job(server, "campbell", raw, {"from": "0", "to": "300", "steps": "31"})
    assert job["state"] == "done", job
    shape = job["view"]["shape"]
    speed = shape["speeds"][20]
    want = cli_json("modal", "model3", "--speed", str(speed))
    assert shape["modes"] == len(want["whirl"])
    res = modal(load_case("model3"), speed, frame=shape["frame"])
    for mode in range(1, shape["modes"] + 1):
        status, out = server.request("/api/shape", {"session": "testsession0001", "case": raw,
                                                    "params": {"speed": speed, "mode": mode, "frame": shape["frame"]}})
        assert status == 200, out
        assert out["speed"] == speed and out["mode"] == mode and out["whirl"] == want["whirl"][mode - 1]
        assert out["im"] == want["eigenvalues"][2 * (mode - 1)][1]
        bold = next(t for t in out["figure"]["data"] if t["line"]["width"] == 6)
        nodes, z, e = res.shape(res.pairs[mode - 1])
        scale = max(np.abs(z).max(), np.abs(e).max())
        np.testing.assert_allclose(bold["y"], z.real / scale, atol=1e-12)
        np.testing.assert_allclose(bold["z"], e.real / scale, atol=1e-12)
        assert f"{want['whirl'][mode - 1]} whirl" in out["figure"]["layout"]["title"]["text"]
    status, out = server.request("/api/shape", {"session": "testsession0001", "case": raw,
                                                "params": {"speed": speed, "mode": 99}})
    assert status == 400 and out["error"]["key"] == "mode", out


def test_floquet_and_hill_views_draw_the_dominant_multipliers_shape(server):
    """A stable Floquet and Hill result (the damped flexible-bearing rotor at 60 rad/s) each draw the shape of the
    dominant multiplier as a mode shape: its bold line is the result's dominant displacements (JSON) scaled, and the
    summary names its multiplier and whirl."""
    import numpy as np

    raw = load_raw("flexible3-mu03")[1]
    raw.setdefault("damping", {})["external_ratio"] = 0.05
    for analysis in ("floquet", "hill"):
        job = run_job(server, analysis, raw, {"speed": "60"})
        assert job["state"] == "done", job
        view = job["view"]
        d = view["json"]["dominant"]
        assert view["json"]["classification"] == "stable" and d["whirl"] in ("forward", "backward")
        assert view["summary"]["dominant"]["whirl"] == d["whirl"]
        assert view["summary"]["dominant"]["abs"] == view["json"]["spectral_radius"]
        fig = view["figures"]["shape3d"]
        z, e = (np.array([complex(*c) for c in d[k]]) for k in ("zeta", "eta"))
        scale = max(np.abs(z).max(), np.abs(e).max())
        bold = next(t for t in fig["data"] if t["line"]["width"] == 6)
        np.testing.assert_allclose(bold["x"], d["positions"])
        np.testing.assert_allclose(bold["y"], z.real / scale, atol=1e-12)
        np.testing.assert_allclose(bold["z"], e.real / scale, atol=1e-12)
        assert f"{d['whirl']} whirl" in fig["layout"]["title"]["text"]
