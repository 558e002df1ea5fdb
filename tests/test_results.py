"""Every result type has the same three methods: to_dict() (JSON-ready), to_xarray() (writes to NetCDF)
and plot() (a Figure, nothing saved)."""

from __future__ import annotations

import json

import matplotlib
import numpy as np
import pytest

from anisorotor import (campbell, floquet, floquet_chart, load_case, modal, simulate, spectral_map, spectrogram,
                        stability_chart, unstable_intervals)
from anisorotor.io import case_builder
from anisorotor.simulate import harmonic_response


def _results():
    m3, f3 = load_case("model3"), load_case("flexible3-mu03")
    run = simulate(load_case("model1"), accel=551.0, stop_speed=100.0)
    return {
        "ModalResult": modal(m3, 100.0),
        "CampbellResult": campbell(m3, np.linspace(0, 300, 7)),
        "StabilityResult": unstable_intervals(m3, 0.0, 400.0, n_grid=51),
        "ChartResult": stability_chart(case_builder("model3", "sections.flat.anisotropy"), "mu", [0.2, 0.3],
                                       np.linspace(0.5, 1.5, 5), normalized=True),
        "FloquetResult": floquet(f3, 140.0),
        "FloquetChartResult": floquet_chart(case_builder("flexible3-mu03", "sections.flat.anisotropy"), "mu",
                                            [0.3], [0.9, 1.0, 1.1], normalized=True),
        "SimulationResult": run,
        "SpectralMap": spectral_map(m3, [40.0, 50.0], revolutions=8),
        "Spectrogram": spectrogram(run),
        "HarmonicResponse": harmonic_response(load_case("model1"), 50.0),
    }


@pytest.fixture(scope="module")
def results():
    return _results()


@pytest.mark.parametrize("name", ["ModalResult", "CampbellResult", "StabilityResult", "ChartResult",
                                  "FloquetResult", "FloquetChartResult", "SimulationResult", "SpectralMap",
                                  "Spectrogram", "HarmonicResponse"])
def test_result_has_the_three_methods(name, results, tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    res = results[name]
    assert type(res).__name__ == name
    json.dumps(res.to_dict(), default=float)  # plain data
    ds = res.to_xarray()
    ds.to_netcdf(tmp_path / "r.nc", engine="h5netcdf")
    assert not any(isinstance(v, str) and v.startswith("[") for v in ds.attrs.values())  # no str(list)
    monkeypatch.chdir(tmp_path)
    before = set(tmp_path.iterdir())
    fig = res.plot()
    assert isinstance(fig, matplotlib.figure.Figure) and set(tmp_path.iterdir()) == before
    plt.close(fig)


def test_simulation_dims_do_not_depend_on_the_batch():
    one = simulate(load_case("model1"), speed=50.0, duration=0.01)
    two = simulate(load_case("model1"), speed=[50.0, 60.0], duration=0.01)
    assert one.to_xarray()["z"].dims == two.to_xarray()["z"].dims == ("run", "sample", "disk")
