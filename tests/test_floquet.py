"""Floquet analysis of time-periodic rotors (seed Sec. 2.9.2, 2.10.2, 3.5): consistency and Fig. 2.18."""

import json

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from anisorotor import load_case, modal, natural_frequencies
from anisorotor.equations import equations
from anisorotor.cli import main
from anisorotor.analysis.floquet import Floquet, floquet, floquet_chart, floquet_unstable_intervals
from anisorotor.cases.files import case_builder
from anisorotor.equations import assemble, default_frame, is_time_invariant


def _match(a, b):
    """Largest distance between two multiplier sets, optimally matched."""
    c = np.abs(np.asarray(a)[:, None] - np.asarray(b)[None, :])
    i, j = linear_sum_assignment(c)
    return c[i, j].max()


def _regions(mask, x):
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    return [(x[a], x[b - 1]) for a, b in zip(edges[::2], edges[1::2])]


# ---------------------------------------------------------------- frames
@pytest.mark.parametrize("ratio", [0.8, 1.1, 1.25, 1.5])
def test_rigid_fixed_frame_floquet_equals_rotating_eigenvalues(ratio):
    """Model 3 (rigid bearings) is time-invariant in the rotating frame and periodic in the fixed one:
    the fixed-frame multipliers are -exp(lambda T) of the rotating-frame eigenvalues (T(pi) = -I),
    i.e. the exponents shift by i Omega; stability agrees inside (1.1, 1.25) and outside the unstable area."""
    rotor = load_case("model3")
    w1 = natural_frequencies(rotor)[0]
    speed = ratio * w1
    lam = modal(rotor, speed).eigenvalues
    res = floquet(rotor, speed, frame="fixed")
    assert res.frame == "fixed"
    period = np.pi / speed
    expected = -np.exp(lam * period)
    assert _match(res.multipliers, expected) < 1e-6
    # exponents modulo the frame's shift: lambda_fixed = lambda_rot + i Omega (mod 2 i Omega)
    assert abs(np.max(res.exponents.real) - np.max(lam.real)) < 1e-5 * w1
    eig_unstable = np.max(lam.real) > 1e-9 * np.max(np.abs(lam))
    assert (res.classification == "unstable") == eig_unstable
    assert eig_unstable == (1.0002 < ratio < 1.3051)


def test_rigid_rotating_frame_floquet_is_exp_lambda_T():
    rotor = load_case("model7")
    speed = 1.2 * natural_frequencies(rotor)[0]
    lam = modal(rotor, speed).eigenvalues
    res = floquet(rotor, speed)  # rotating frame is the default (time-invariant)
    assert res.frame == "rotating"
    assert _match(res.multipliers, np.exp(lam * np.pi / speed)) < 1e-7


def test_isotropic_flexible_bearings_time_invariant():
    """c_z = c_y: a time-invariant rotating-frame system; multipliers equal exp(lambda T)."""
    rotor = load_case("flexible3-mu03", ["bearings.0.stiffness_y=13763", "bearings.1.stiffness_y=13763"])
    assert is_time_invariant(rotor, "rotating") and not is_time_invariant(rotor, "fixed")
    w1 = natural_frequencies(rotor)[0]
    for ratio in (0.7, 1.05, 2.0):
        speed = ratio * w1
        lam = modal(rotor, speed).eigenvalues
        res = floquet(rotor, speed)
        assert _match(res.multipliers, np.exp(lam * np.pi / speed)) < 1e-7
        # the physically built fixed frame (periodic shaft) gives the shifted multipliers
        fx = floquet(rotor, speed, frame="fixed")
        assert _match(fx.multipliers, -np.exp(lam * np.pi / speed)) < 1e-6


def test_anisotropic_bearings_both_frames_agree():
    """Both frames periodic (Table 1.1): mu_fixed = -mu_rotating."""
    rotor = load_case("flexible7-mu06")
    w1 = natural_frequencies(rotor)[0]
    for ratio in (0.95, 1.3):
        r = floquet(rotor, ratio * w1, frame="rotating")
        f = floquet(rotor, ratio * w1, frame="fixed")
        assert _match(f.multipliers, -r.multipliers) < 1e-6
        assert r.classification == f.classification


def test_round_shaft_on_anisotropic_bearings_default_fixed_frame():
    rotor = load_case("flexible3-mu03", ["sections.flat.anisotropy=0.0"])
    assert default_frame(rotor) == "fixed"
    res = floquet(rotor, 1.0 * natural_frequencies(rotor)[0])
    assert res.frame == "fixed" and res.classification == "metastable"  # undamped, no instability


def test_stiff_bearings_converge_to_rigid():
    """Flexible anisotropic bearings stiffened towards infinity give the rigid-bearing result."""
    rigid = load_case("model3")
    w1 = natural_frequencies(rigid)[0]
    speed = 1.15 * w1
    rho_rigid = np.exp(np.max(modal(rigid, speed).eigenvalues.real) * np.pi / speed)
    errs = []
    for c in (1e7, 1e9, 1e11):
        flex = load_case("flexible3-mu03", [f"bearings.0.stiffness_z={c}", f"bearings.0.stiffness_y={0.5 * c}",
                                            f"bearings.1.stiffness_z={c}", f"bearings.1.stiffness_y={0.5 * c}"])
        assert not is_time_invariant(flex, "rotating")
        errs.append(abs(floquet(flex, speed).spectral_radius - rho_rigid))
    assert errs[0] > errs[1] > errs[2] and errs[2] < 1e-5
    assert abs(natural_frequencies(flex)[0] - w1) < 1e-4 * w1


def test_damped_massless_bearings_first_order_states():
    """Damping on a massless bearing node: first-order coordinates; both frames still agree."""
    rotor = load_case("flexible3-mu03", ["bearings.0.damping_z=20", "bearings.0.damping_y=10",
                                         "bearings.1.damping_z=20", "bearings.1.damping_y=10"])
    pm = equations(rotor).at_phase([0.0, 0.4])
    assert pm.first_order.size == 4 and pm.state_matrix(100.0).shape == (2, 12, 12)
    w1 = natural_frequencies(rotor)[0]
    for ratio in (0.7, 1.0):
        r = floquet(rotor, ratio * w1)
        f = floquet(rotor, ratio * w1, frame="fixed")
        assert _match(f.multipliers, -r.multipliers) < 1e-6
    assert floquet(rotor, 0.7 * w1).classification == "stable"  # damped: strictly inside the unit circle


def test_phase_condensation_is_the_flexibility_of_the_full_stiffness():
    """Condensing at a phase (Eq. 2.120) must give the stiffness whose inverse is the retained block of
    the full flexibility at that phase: an identity of the Schur complement, computed without it."""
    rotor = load_case("flexible5-mu03")
    eq = equations(rotor)
    full = assemble(rotor)
    for phi in (0.0, 0.7):
        pm = eq.at_phase([phi])
        keep = [full.dofs.index(d) for d in pm.dofs]
        flex = np.linalg.inv(full.stiffness(0.0, phase=phi))[np.ix_(keep, keep)]
        np.testing.assert_allclose(np.linalg.inv(pm.K0[0]), flex, rtol=1e-9, atol=1e-12 * np.abs(flex).max())
        assert np.allclose(pm.state_matrix(120.0)[0], eq.state_matrix(120.0, phase=phi))
        assert np.allclose(pm.K0[0], pm.K0[0].T)  # condensed stiffness symmetric at every phase
    assert pm.expand[0].shape == (16, 8)  # massless bearing DOFs follow the disks (Eq. 2.118)


def test_accuracy_checks_and_steps():
    rotor = load_case("flexible3-mu03")
    w1 = natural_frequencies(rotor)[0]
    res = floquet(rotor, 0.5 * w1)
    assert res.error_estimate < 1e-8 and res.liouville_error < 1e-10
    assert abs(res.spectral_radius - 1.0) < 1e-9  # undamped, stable: multipliers stay on the circle
    fine = floquet(rotor, 0.5 * w1, steps=2 * res.steps)
    assert _match(fine.multipliers, res.multipliers) < 1e-7
    ds = res.to_xarray()
    assert ds.attrs["classification"] == res.classification


def test_bad_speed_raises():
    rotor = load_case("flexible3-mu03")
    for bad in (0.0, -1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="speed"):
            floquet(rotor, bad)


# ----------------------------------------------------------- Fig. 2.18
def _row_regions(case, mu_w, lo=0.85, hi=1.75, n=361):
    build = case_builder(case, "sections.flat.anisotropy")
    x = np.linspace(lo, hi, n)
    ch = floquet_chart(build, "mu_W", [mu_w], x, normalized=True)
    return _regions(ch.unstable[0], x), ch.natural_frequencies[0] / ch.omega1[0]


@pytest.mark.parametrize("case, mu_w, count", [
    ("flexible3-mu03", 0.2, 3), ("flexible3-mu03", 0.30, 3), ("flexible3-mu03", 0.37, 1),
    ("flexible3-mu06", 0.3, 3), ("flexible3-mu06", 0.55, 3), ("flexible3-mu06", 0.62, 1),
])
def test_fig_2_18_number_of_regions(case, mu_w, count):
    """Three separate unstable regions at low mu_W, one above (seed: 0.32 for mu_L 0.3, 0.56 for 0.6).

    Computed: three up to mu_W = 0.33 and one from 0.35 (mu_L 0.3); three up to 0.56 and one from 0.60
    (mu_L 0.6).  The brackets are the closest values on both sides that hold (docs/floquet.md)."""
    regions, _ = _row_regions(case, mu_w)
    regions = [r for r in regions if r[1] - r[0] > 0.004]  # ignore single-point tongues
    assert len(regions) == count, regions


@pytest.mark.parametrize("case, mu_w, count", [
    ("flexible5-mu03", 0.60, 3), ("flexible5-mu03", 0.70, 1), ("flexible5-mu06", 0.70, 3),
])
def test_fig_3_12_first_area_splits_in_three(case, mu_w, count):
    """Model 5 on the bearings (Fig. 3.12): the first unstable area splits in three for mu_W < 0.64
    (mu_L 0.3) and mu_W < 0.8 (mu_L 0.6).  Computed: three up to 0.62, one from 0.66 (mu_L 0.3).
    Tongues narrower than 0.03 omega_1 are not counted."""
    regions, _ = _row_regions(case, mu_w, 0.85, 1.65, 321)
    regions = [r for r in regions if r[1] - r[0] > 0.03]
    assert len(regions) == count, regions


@pytest.mark.parametrize("case", ["flexible3-mu03", "flexible3-mu06"])
def test_fig_2_18_regions_at_small_anisotropy(case):
    """At small mu_W the three regions sit at omega_1, (omega_1 + omega_2)/2, omega_2 at rest."""
    regions, w = _row_regions(case, 0.03, 0.9, 1.7, 801)
    centres = [0.5 * (a + b) for a, b in regions]
    assert len(centres) == 3, regions
    expected = [1.0, 0.5 * (1.0 + w[1]), w[1]]
    assert np.allclose(centres, expected, rtol=0.015), (centres, expected)


def test_unstable_intervals_refined():
    rotor = load_case("flexible3-mu06")
    w1 = natural_frequencies(rotor)[0]
    res = floquet_unstable_intervals(rotor, 0.8 * w1, 1.6 * w1, n_grid=161)
    assert res.method == "floquet" and len(res.unstable) == 3
    fq = Floquet(rotor)
    for a, b in res.unstable:  # refined boundaries: rho crosses 1 there
        for edge, inside in ((a, a * 1.001), (b, b * 0.999)):
            rho_in = floquet(fq, inside, check=False).spectral_radius
            rho_out = floquet(fq, edge * (0.999 if edge == a else 1.001), check=False).spectral_radius
            assert rho_in > 1 + 1e-6 and rho_out <= 1 + 1e-6


# ------------------------------------------------------------------ CLI
@pytest.mark.parametrize("argv, key", [
    (["floquet", "flexible3-mu03", "--speed", "0"], "--speed"),
    (["floquet", "flexible3-mu03", "--speed", "-5"], "--speed"),
    (["floquet", "flexible3-mu03", "--speed", "nan"], "--speed"),
    (["floquet", "flexible3-mu03", "--speed", "50", "--set", "bearings.0.stiffness_y=inf"], "stiffness_y"),
    (["floquet", "flexible3-mu03", "--speed", "50", "--set", "bearings.0.stiffness_z=nan"], "stiffness_z"),
    (["floquet", "flexible3-mu03", "--speed", "50", "--set", "bearings.1.node=9"], "node"),
    (["floquet", "flexible3-mu03", "--speed", "50", "--steps", "1"], "--steps"),
])
def test_cli_bad_input(argv, key, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and key in err[0], err


def test_cli_json(capsys):
    assert main(["floquet", "flexible3-mu03", "--speed", "87", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"multipliers", "spectral_radius", "stable"} <= set(out)
    assert all(len(m) == 2 for m in out["multipliers"]) and out["stable"] is False
    assert main(["floquet", "model3", "--speed", "100", "--frame", "fixed", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["frame"] == "fixed" and out["stable"] is True
    assert main(["stability", "flexible3-mu03", "--from", "70", "--to", "110", "--json", "--quiet"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"natural_frequencies", "unstable"} <= set(out) and len(out["unstable"]) == 3


def test_cli_chart_writes_png_and_data(tmp_path):
    png, nc = tmp_path / "c.png", tmp_path / "c.nc"
    assert main(["chart", "flexible3-mu03", "--vary", "sections.flat.anisotropy=0:0.8:3", "--from", "0.3",
                 "--to", "3", "--normalized", "--steps", "21", "--plot", str(png), "--out", str(nc),
                 "--quiet"]) == 0
    assert png.stat().st_size > 1000 and nc.stat().st_size > 1000


@pytest.mark.parametrize("speed", [60.0, 150.0, 400.0])
def test_round_shaft_on_anisotropic_bearings_eigen_in_fixed_frame_equals_floquet(speed):
    """Table 1.1: a round shaft on anisotropic bearings is periodic in the rotating frame and time-invariant
    in the fixed one. modal() then works in the fixed frame, and the moduli of the rotating-frame Floquet
    multipliers equal exp(Re(lambda) T) of its eigenvalues (external damping makes them differ from 1)."""
    from anisorotor import modal

    rotor = load_case("flexible3-mu03", ["sections.flat.anisotropy=0.0", "damping.external_coefficient=2.0"])
    m = modal(rotor, speed)
    assert m.frame == "fixed"
    res = floquet(rotor, speed, frame="rotating")
    period = np.pi / speed
    np.testing.assert_allclose(np.sort(np.abs(res.multipliers)), np.sort(np.exp(m.eigenvalues.real * period)),
                               rtol=1e-7)


def test_modal_refuses_a_rotor_periodic_in_both_frames(capsys):
    code = main(["modal", "flexible3-mu03", "--speed", "100"])
    assert code == 2 and "floquet" in capsys.readouterr().err
    assert main(["modal", "flexible3-mu03"]) == 0  # at rest: the seed's natural frequencies (t = 0)
