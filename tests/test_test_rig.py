"""The test rig of chapter 4 (Fig. 4.11, Tables 4.1-4.2, Fig. 4.12)."""

import numpy as np
import pytest

from anisorotor import load_case, unstable_intervals
from anisorotor.equations import equations
from anisorotor.analysis.eigen_stability import growth_rate

HZ = 2 * np.pi


def test_natural_frequencies_table_4_1():
    """Computed 25.3, 33.5, 55.7, 72.8 Hz, read (as the seed does) from Im(lambda) at rest with D_a = 0.18."""
    res = unstable_intervals(load_case("test-rig"), 0.0, 600.0)
    np.testing.assert_allclose(res.natural_frequencies[:4] / HZ, [25.3, 33.5, 55.7, 72.8], rtol=0.05)


def test_damped_unstable_interval_fig_4_12b():
    """D_a = 0.18: the seed's one unstable interval 57.7-74.2 Hz, within 2 %.

    The model also finds a combination-resonance interval near 47.5 Hz (where the seed's
    Campbell diagram has the first and second forward whirls coincide, 42.7-51.8 Hz) whose
    growth rate is below 0.1 1/s: invisible on the +-20 1/s scale of Fig. 4.12b.  Its
    existence depends on the disk inertia, which the seed does not give (it vanishes for
    Theta_p below about 1.25e-3 kg m^2).
    """
    rotor = load_case("test-rig")
    res = unstable_intervals(rotor, 0.0, 600.0)
    main = [iv for iv in res.unstable if iv[1] - iv[0] > 10 * HZ]
    assert len(main) == 1
    a, b = main[0]
    assert a / HZ == pytest.approx(57.7, rel=0.02)
    assert b / HZ == pytest.approx(74.2, rel=0.02)
    sys = equations(rotor)
    for lo, hi in res.unstable:
        if (lo, hi) != main[0]:
            g, _ = growth_rate(sys, np.linspace(lo, hi, 21))
            assert g.max() < 0.1


def test_undamped_three_regions_fig_4_12a():
    """Without damping: 26.4-34.8, 42.7-51.8 and 56.3-75.7 Hz in the seed's (damped) Campbell diagram."""
    rotor = load_case("test-rig", ["damping.internal_ratio=0.0", "damping.external_ratio=0.0"])
    res = unstable_intervals(rotor, 0.0, 600.0)
    got = np.array(res.unstable) / HZ
    assert got.shape == (3, 2)
    # the undamped boundaries sit at the undamped natural frequencies; the seed read its
    # coincidence intervals off the damped diagram, so compare loosely (5 %)
    np.testing.assert_allclose(got, [[26.4, 34.8], [42.7, 51.8], [56.3, 75.7]], rtol=0.05)
