import os

import matplotlib
import pytest

matplotlib.use("Agg")

from anisorotor.data import reference_rows  # noqa: E402,F401  (the published tables, package data)

# In CI (CI set, as .ci/run does) nothing may skip: the cross-checks against ROSS and the
# headless-Chromium rendering of the report skip on a developer's machine that lacks them, but in
# CI a missing dependency is an install failure and must fail the run, not pass it silently.
IN_CI = os.environ.get("CI", "").strip().lower() not in ("", "0", "false", "no")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if IN_CI and report.skipped and not hasattr(report, "wasxfail"):
        reason = report.longrepr[2] if isinstance(report.longrepr, tuple) else str(report.longrepr)
        report.outcome = "failed"
        report.longrepr = (f"{item.nodeid} skipped in CI, which must run it ({reason}); "
                           "install its dependency in .ci/run")
