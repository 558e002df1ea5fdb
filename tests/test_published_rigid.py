"""Every row of the seed's rigid-bearing tables (Tables 2.2-2.4, C.1-C.5), to 0.1 %."""

import numpy as np
import pytest

from anisorotor import load_case, unstable_intervals

from conftest import reference_rows

TOL = 1e-3


def _check(rotor, omegas, areas, hi):
    res = unstable_intervals(rotor, 0.0, hi)
    wn = res.natural_frequencies
    np.testing.assert_allclose(wn[: len(omegas)], omegas, rtol=TOL)
    assert len(res.unstable) == len(areas), res.unstable
    for (a, b), (pa, pb) in zip(res.unstable, areas):
        assert a == pytest.approx(pa, rel=TOL)
        assert b == pytest.approx(pb, rel=TOL)


@pytest.mark.parametrize("row", reference_rows("single_disk_rigid.csv"),
                         ids=lambda r: f"model{r['model']}-mu{r['mu_w']}")
def test_single_disk_tables_2_2_to_2_4(row):
    rotor = load_case(f"model{row['model']}", [f"sections.flat.anisotropy={row['mu_w']}"])
    _check(rotor, [float(row["omega1"]), float(row["omega2"])],
           [(float(row["lower_boundary"]), float(row["upper_boundary"]))], 400.0)
    res = unstable_intervals(rotor, 0.0, 400.0)
    a, b = res.unstable[0]
    assert b - a == pytest.approx(float(row["width"]), rel=2e-3)


def _areas(row):
    out = []
    for k in (1, 2, 3):
        lo, hi = row[f"area{k}_lower"], row[f"area{k}_upper"]
        if lo:
            out.append((float(lo), float(hi)))
    return out


@pytest.mark.parametrize("row", reference_rows("two_disk_rigid.csv"),
                         ids=lambda r: f"model{r['model']}-mu{r['mu_w']}")
def test_two_disk_tables_c1_to_c3(row):
    rotor = load_case(f"model{row['model']}", [f"sections.flat.anisotropy={row['mu_w']}"])
    _check(rotor, [float(row[f"omega{k}"]) for k in range(1, 5)], _areas(row), 1200.0)


@pytest.mark.parametrize("row", reference_rows("twisted_two_disk_rigid.csv"),
                         ids=lambda r: f"twisted{r['elements']}-mu{r['mu_w']}")
def test_twisted_tables_c4_c5(row):
    rotor = load_case(f"twisted{row['elements']}", [f"sections.flat.anisotropy={row['mu_w']}"])
    _check(rotor, [float(row[f"omega{k}"]) for k in range(1, 5)], _areas(row), 1200.0)


def test_fig_2_13_model3():
    """Fig. 2.13: unstable from 1.0002 to 1.3051 omega_1, omega_2/omega_1 = 1.3043."""
    res = unstable_intervals(load_case("model3"), 0.0, 400.0)
    w1, w2 = res.natural_frequencies[:2]
    assert w2 / w1 == pytest.approx(1.3043, rel=TOL)
    (a, b), = res.unstable
    assert a / w1 == pytest.approx(1.0002, rel=TOL)
    assert b / w1 == pytest.approx(1.3051, rel=TOL)
    # the lower boundary is resolved, not a grid point: it lies strictly above omega_1
    assert 1.0001 < a / w1 < 1.0003


def test_boundaries_refined_beyond_the_grid():
    """The same boundaries come out of a coarse and a fine scan: root finding, not the grid."""
    rotor = load_case("model7")
    coarse = unstable_intervals(rotor, 0.0, 1200.0, n_grid=301).unstable
    fine = unstable_intervals(rotor, 0.0, 1200.0, n_grid=6001).unstable
    np.testing.assert_allclose(np.array(coarse), np.array(fine), rtol=1e-6)


def test_seed_example_other_values_model5_model7():
    """Sec. 3.4.2 (Figs. 3.4, 3.5): the areas in omega_1 units, as read off the seed's Campbell plots."""
    for name, areas in (("model5", [(1.04, 1.41), (4.12, 5.61)]),
                        ("model7", [(1.04, 1.32), (2.70, 3.05), (4.22, 5.27)])):
        res = unstable_intervals(load_case(name), 0.0, 1200.0)
        w1 = res.natural_frequencies[0]
        got = [(a / w1, b / w1) for a, b in res.unstable]
        assert len(got) == len(areas)
        np.testing.assert_allclose(np.array(got), np.array(areas), atol=0.01)  # two-decimal readings
