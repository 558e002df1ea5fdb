"""Every result type has the same three methods: to_dict() (JSON-ready), to_xarray() (writes to NetCDF)
and plot() (a Figure, nothing saved)."""

from __future__ import annotations

import json

import matplotlib
import pytest

from anisorotor import load_case, simulate


@pytest.mark.parametrize("name", ["ModalResult", "CampbellResult", "StabilityResult", "ChartResult",
                                  "FloquetResult", "FloquetChartResult", "FloquetChartResult, one value",
                                  "SimulationResult", "SpectralMap", "Spectrogram", "HarmonicResponse",
                                  "MonteCarloSummary", "PlaneResult",
                                  "HillResult", "SteadyStateResult", "SteadyStateResult, one speed"])
def test_result_has_the_three_methods(name, results, tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    res = results[name]
    assert type(res).__name__ == name.split(",")[0]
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
