import os

# A command line run in a test that interprets a kernel not yet compiled would start a detached compile of it
# (anisorotor.numerics.warmup): many at once on a fresh clone; the suite compiles where the work needs it.
os.environ.setdefault("ANISOROTOR_BACKGROUND_COMPILE", "0")

# The suite runs on as many pytest-xdist workers as cores (the README: -n 2): one BLAS thread each (set
# before numpy loads, for subprocesses, and by threadpoolctl where a plugin loaded it first), or the
# workers' BLAS pools oversubscribe the cores and a dense eigenproblem takes tens of times longer
# (seen: 13 s alone, 440 s beside a loaded worker).
if os.environ.get("PYTEST_XDIST_WORKER"):
    for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(_var, "1")
    from threadpoolctl import threadpool_limits  # a plugin may have loaded numpy's BLAS already

    _ONE_BLAS_THREAD = threadpool_limits(1, user_api="blas")

import matplotlib  # noqa: E402
import pytest  # noqa: E402

matplotlib.use("Agg")

from anisorotor.cases.data import reference_rows  # noqa: E402,F401  (the published tables, package data)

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


def pytest_collection_modifyitems(config, items):
    """Tests marked ``slow`` run first (in their order), the rest after them as collected: pytest-xdist hands
    out the first tests in turn, so the long ones start at once on different workers instead of one of them
    starting last while the other workers have nothing left (the full report, five minutes, was collected
    near the end and ran alone at the close of a run).
    """
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


@pytest.fixture(scope="session")
def results(tmp_path_factory):
    """One of every result type, small, shared by the plotting and result-interface tests."""
    import numpy as np

    from anisorotor import (campbell, floquet, floquet_chart, load_case, modal, simulate, spectral_map,
                            spectrogram, stability_chart, unstable_intervals)
    from anisorotor.cases.files import case_builder
    from anisorotor.analysis.hill import hill
    from anisorotor.analysis.response import steady_state
    from anisorotor.timedomain.simulate import harmonic_response

    m3, f3 = load_case("model3"), load_case("flexible3-mu03")
    run = simulate(load_case("model1"), accel=551.0, stop_speed=100.0, limit=1.0)
    floquet_build = case_builder("flexible3-mu03", "sections.flat.anisotropy")
    from anisorotor.sweeps import monte_carlo, plane, sweep

    mu = "sections.flat.anisotropy"
    mc = sweep("model3", {mu: [0.2, 0.3]}, np.linspace(0.9, 1.4, 6), tmp_path_factory.mktemp("sw") / "mc.zarr",
               sample={"disks.0.mass": "uniform:1:2"}, samples=3, normalized=True, what="onset")
    grid = sweep("model3", {mu: [0.2, 0.3], "disks.0.mass": [1.0, 2.0]}, np.linspace(0.9, 1.4, 6),
                 tmp_path_factory.mktemp("sw") / "grid.zarr", normalized=True)
    return {
        "MonteCarloSummary": monte_carlo(mc),
        "PlaneResult": plane(grid, mu, "disks.0.mass", 1.1),
        "ModalResult": modal(load_case("friswell-5.9.1"), 300.0),
        "CampbellResult": campbell(m3, np.linspace(0, 300, 11)),
        "StabilityResult": unstable_intervals(m3, 0.0, 400.0, n_grid=201),
        "ChartResult": stability_chart(case_builder("model3", "sections.flat.anisotropy"), "mu_W", [0.2, 0.4],
                                       np.linspace(0.5, 1.5, 11), normalized=True),
        "FloquetResult": floquet(f3, 140.0),
        "FloquetChartResult": floquet_chart(floquet_build, "mu_W", [0.2, 0.4], np.linspace(0.5, 1.5, 5),
                                            normalized=True, accuracy=1e-4),
        # one parameter value: the chart is a band (this shape once failed to plot)
        "FloquetChartResult, one value": floquet_chart(floquet_build, "mu_W", [0.3], [0.9, 1.0, 1.1],
                                                       normalized=True, accuracy=1e-4),
        "SimulationResult": run,
        "SpectralMap": spectral_map(load_case("model7"), np.linspace(30, 60, 3), revolutions=8),
        "Spectrogram": spectrogram(run),
        "HarmonicResponse": harmonic_response(load_case("model1"), 50.0),
        "HillResult": hill(f3, 140.0),
        "SteadyStateResult": steady_state(f3, np.linspace(40.0, 70.0, 4)),
        "SteadyStateResult, one speed": steady_state(f3, [60.0]),
    }
