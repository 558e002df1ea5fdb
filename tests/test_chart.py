"""Stability charts: the structured path agrees with brute-force eigenvalues."""

import numpy as np
import pytest

from anisorotor import stability_chart
from anisorotor.cases.files import case_builder


@pytest.mark.parametrize("case,overrides", [("model3", []), ("model7", []), ("model8", []),
                                            ("model3", ["elements.1.orientation_deg=90"])])
def test_structured_chart_equals_brute_force(case, overrides):
    build = case_builder(case, "sections.flat.anisotropy", overrides)
    mu = np.linspace(0.05, 0.9, 7)
    speeds = np.linspace(0.0, 6.0, 600)
    fast = stability_chart(build, "mu_W", mu, speeds, normalized=True)
    inertia = stability_chart(build, "mu_W", mu, speeds, normalized=True, method="inertia")
    slow = stability_chart(build, "mu_W", mu, speeds, normalized=True, structured=False)
    assert (fast.method, inertia.method, slow.method) == ("boundaries", "inertia+eigen", "eigen")
    np.testing.assert_array_equal(fast.unstable, slow.unstable)
    np.testing.assert_array_equal(inertia.unstable, slow.unstable)


def test_chart_of_a_length_and_a_disk_position():
    """Any key can be varied: an element length (the disk moves along the shaft)."""
    build = case_builder("model1", "elements.0.length")
    ch = stability_chart(build, "l1", [0.1, 0.25], np.linspace(150, 260, 45))
    assert ch.unstable[0].any() and ch.omega1[0] > ch.omega1[1]  # a shorter, stiffer rotor
    ds = ch.to_xarray()
    assert ds["unstable"].shape == (2, 45)
