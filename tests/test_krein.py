"""The Krein signature of an undamped rotor's multipliers (anisorotor.analysis.krein) and what it certifies."""

import numpy as np

from anisorotor import load_case
from anisorotor.analysis.floquet import CHART_ACCURACY, prepare
from anisorotor.analysis.modal import natural_frequencies
from anisorotor.analysis.tongues import cell_flags
from anisorotor.cases.files import case_builder


def _row(mu_w):
    rotor = case_builder("flexible3-mu03", "sections.flat.anisotropy")(mu_w)
    return prepare(rotor), natural_frequencies(rotor)[0]


def test_an_undamped_rotors_multipliers_on_the_circle_have_definite_opposite_signatures_in_conjugate_pairs():
    fq, w1 = _row(0.4)
    res = fq.multipliers(np.array([0.5, 2.5]) * w1, accuracy=CHART_ACCURACY)  # stable speeds of the row
    assert res.krein is not None and np.all(np.abs(np.abs(res.values) - 1) < 1e-9)
    assert np.all(np.abs(res.krein) > 0.1)
    for mu, kappa in zip(res.values, res.krein):
        partner = np.argmin(np.abs(mu[:, None] - np.conj(mu)[None, :]), axis=1)
        assert np.allclose(kappa[partner], -kappa, rtol=1e-6)


def test_a_multiplier_off_the_circle_has_no_signature_and_a_damped_rotor_none_at_all():
    fq, w1 = _row(0.4)
    res = fq.multipliers(np.array([1.1 * w1]), accuracy=CHART_ACCURACY)  # inside the first region
    off = np.abs(np.abs(res.values[0]) - 1) > 1e-3
    assert off.any() and np.all(np.abs(res.krein[0][off]) < 1e-6)
    damped = prepare(load_case("journal-generator")).at_speed(300.0)  # cross-coupled, damped bearings
    assert damped.multipliers(np.array([300.0])).krein is None


def test_cells_certified_by_the_signature_alone_hide_no_instability():
    """Every cell of a Fig. 2.18a row that the signatures certify and the multipliers alone would not (two
    multipliers of one signature passing each other), evaluated at 16 points inside: the rotor stays stable
    there, as Krein's theorem says (same-signature multipliers meeting on the circle stay on it)."""
    fq, w1 = _row(0.4)
    speeds = np.linspace(0.3, 3.0, 271) * w1
    res = fq.multipliers(speeds, accuracy=CHART_ACCURACY)
    periods = fq.phase_period / speeds
    anchor = fq.mean_exponents(speeds[0])
    with_sign = cell_flags(res.values, 1e-6, periods, anchor, res.krein)
    without = cell_flags(res.values, 1e-6, periods, anchor)
    certified = np.flatnonzero(without & ~with_sign)
    assert with_sign.sum() < without.sum() and certified.size >= 10
    inside = np.concatenate([np.linspace(speeds[i], speeds[i + 1], 18)[1:-1] for i in certified])
    rho = fq.multipliers(inside, accuracy=1e-9).spectral_radius
    assert np.all(rho <= 1 + 1e-6), inside[rho > 1 + 1e-6]


def test_tongues_narrower_than_the_grid_are_still_found_where_signatures_differ():
    """The other half of the rule: a pair of opposite signatures passing each other is still bisected.  At
    mu_W = 0.4 the refined row finds two combination tongues 7e-4 and 6e-4 omega_1 wide, about 1/15 of the
    grid's spacing, each confirmed by a direct evaluation at its middle."""
    from anisorotor.analysis.floquet import floquet_chart

    build = case_builder("flexible3-mu03", "sections.flat.anisotropy")
    ch = floquet_chart(build, "mu_W", [0.4], np.linspace(0.3, 3.0, 271), normalized=True)
    thin = [(a, b) for a, b in ch.intervals[0] if b - a < 0.002]
    assert len(thin) == 2 and abs(thin[0][0] - 1.781) < 2e-3 and abs(thin[1][0] - 2.172) < 2e-3, ch.intervals[0]
    fq, w1 = _row(0.4)
    rho = fq.multipliers(np.array([0.5 * (a + b) for a, b in thin]) * w1, accuracy=1e-9).spectral_radius
    assert np.all(rho > 1 + 1e-6)
