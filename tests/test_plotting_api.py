"""Plots as Python users expect: into the Axes given (or a new figure), the Figure returned, nothing saved,
and the backend left as the user chose it (only the command line selects one)."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest
from matplotlib.figure import Figure

from anisorotor import load_case
from anisorotor.analysis.modal import campbell
from anisorotor.plotting.modal import plot_campbell, plot_modes, plot_rotor
from anisorotor.analysis.eigen_stability import unstable_intervals


@pytest.fixture
def svg():
    """``matplotlib.use("svg")`` as a user would; the worker's backend is put back afterwards."""
    old = matplotlib.get_backend()
    matplotlib.use("svg")
    import matplotlib.pyplot as plt

    yield plt
    plt.close("all")
    matplotlib.use(old)


#: (result class, method, keywords): every plot method of every result
METHODS = [("ModalResult", "plot", {}), ("CampbellResult", "plot", {}), ("StabilityResult", "plot", {}),
           ("ChartResult", "plot", {}), ("FloquetResult", "plot", {}), ("FloquetChartResult", "plot", {}),
           ("SimulationResult", "plot", {}), ("SpectralMap", "plot", {"fmax": 200.0}),
           ("SpectralMap", "plot_components", {}), ("Spectrogram", "plot", {"fmax": 100.0}),
           ("MonteCarloSummary", "plot", {}), ("PlaneResult", "plot", {}),
           ("HillResult", "plot", {}), ("SteadyStateResult", "plot", {}),
           ("SteadyStateResult", "plot", {"kind": "polar"}), ("SteadyStateResult", "plot", {"kind": "orbit"})]


def _lines(ax):
    return len(ax.get_lines()) + len(ax.collections)


def test_stability_and_campbell_draw_into_the_given_axes_and_keep_the_backend(svg):
    plt = svg
    m3 = load_case("model3")
    for res in (unstable_intervals(m3, 0.0, 400.0, n_grid=201), campbell(m3, np.linspace(0, 300, 31))):
        fig, ax = plt.subplots()
        assert res.plot(ax=ax) is fig
        assert len(ax.get_lines()) > 0 and fig.axes == [ax]
        assert matplotlib.get_backend() == "svg"


@pytest.mark.parametrize("cls,method,kw", METHODS, ids=[f"{c}.{m}" for c, m, _ in METHODS])
def test_every_plot_returns_a_figure_and_saves_nothing(results, cls, method, kw, svg, tmp_path, monkeypatch):
    plt = svg
    monkeypatch.chdir(tmp_path)
    res = results[cls]
    assert type(res).__name__ == cls
    fig = getattr(res, method)(**kw)
    assert isinstance(fig, Figure) and fig.axes
    # and into Axes of one's own (3-D for the waterfall, one per mode for the mode shapes)
    if cls == "ModalResult":
        mine, ax = plt.subplots(len(res.pairs[:4]), 1)
    else:
        mine = plt.figure()
        ax = mine.add_subplot(projection="3d" if (cls, method) == ("SpectralMap", "plot") else None)
    assert getattr(res, method)(ax=ax, **kw) is mine
    assert all(_lines(a) > 0 for a in np.ravel(ax))
    assert matplotlib.get_backend() == "svg"
    assert list(tmp_path.iterdir()) == []


def test_several_panels(results, svg):
    plt = svg
    cb = results["CampbellResult"]
    fig, (a, b) = plt.subplots(2, 1)
    assert cb.plot(ax=(a, b)) is fig and _lines(a) > 0 and _lines(b) > 0
    fig, axes = plt.subplots(2, 1)  # an array of Axes as plt.subplots gives it
    assert plot_campbell(cb, axes, max_ratio=2.5) is fig
    fig, ax = plt.subplots()
    with pytest.raises(ValueError, match="two panels"):
        cb.plot(ax=ax, decay=True)
    assert plot_campbell(cb, ax=ax, decay=False) is fig
    modes = results["ModalResult"]
    with pytest.raises(ValueError, match="panel"):
        modes.plot(ax=ax)
    assert plot_modes(modes, ax=ax, modes=1) is fig
    rotor = load_case("test-rig")
    fig, ax = plt.subplots()
    assert plot_rotor(rotor, ax=ax) is fig and fig.axes == [ax]  # the sketch alone
    fig, axes = plt.subplots(2, 1)
    assert plot_rotor(rotor, ax=axes) is fig and len(fig.axes) == 2
    assert isinstance(plot_rotor(rotor), Figure)


def test_refused_axes(results, svg):
    plt = svg
    with pytest.raises(TypeError, match="saves nothing"):
        results["StabilityResult"].plot("growth.png")
    _, ax = plt.subplots()
    with pytest.raises(ValueError, match="3d"):
        results["SpectralMap"].plot(ax=ax)
    _, axes = plt.subplots(1, 2)
    with pytest.raises(ValueError, match="one panel"):
        results["FloquetResult"].plot(ax=axes)
