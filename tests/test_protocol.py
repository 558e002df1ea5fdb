"""The one protocol of the equations (anisorotor.equations.Equations): every kind answers it, at_speed is the
identity where nothing depends on speed, and a speed-tabulated rotor's equations at a speed are those of the
rotor with its coefficients taken there (two routes to the same matrices).
"""

from __future__ import annotations

import numpy as np
import pytest

from anisorotor import load_case
from anisorotor.analysis.floquet import Floquet, ReducedFloquet, prepare
from anisorotor.analysis.hill import hill
from anisorotor.equations import (Equations, LinearSystem, PeriodicSystem, TabulatedSystem, equations,
                                  is_equations)


@pytest.mark.parametrize("case, frame, kind", [("friswell-5.9.1", "rotating", LinearSystem),
                                                ("flexible3-mu03", "rotating", PeriodicSystem),  # massless nodes
                                                ("journal-generator", "rotating", TabulatedSystem)])
def test_every_kind_answers_the_protocol(case, frame, kind):
    eq = equations(load_case(case), frame)
    assert type(eq) is kind and isinstance(eq, Equations) and is_equations(eq)
    assert eq.speed_dependent == (kind is TabulatedSystem)
    if not eq.speed_dependent:
        assert eq.at_speed(123.0) is eq


def test_a_rotor_is_not_equations():
    assert not is_equations(load_case("model3"))


def test_tabulated_equations_at_a_speed_are_the_rotors_there():
    rotor = load_case("journal-generator")
    eq = equations(rotor)
    w = 310.0
    at = eq.at_speed(w)
    direct = equations(rotor.at_speed(w))
    assert not at.speed_dependent
    np.testing.assert_array_equal(at.state_matrix(w), direct.state_matrix(w))
    stacked = eq.state_matrix(np.array([w, w + 5.0]))
    np.testing.assert_array_equal(stacked[0], direct.state_matrix(w))
    np.testing.assert_array_equal(stacked[1], equations(rotor.at_speed(w + 5.0)).state_matrix(w + 5.0))


def test_floquet_of_tabulated_equations_goes_speed_by_speed():
    """prepare() of a rotor with speed tables answers at_speed with the Floquet analysis of the equations there:
    its batched multipliers are those of one speed at a time (the batching over runs of speeds), and their
    spectral radius is Hill's of the equations at that speed (a second route, harmonics -4..4: 1.3e-8 apart
    at 310 rad/s); Floquet and ReducedFloquet refuse equations that differ from speed to speed, naming the
    model."""
    rotor = load_case("journal-generator")
    fq = prepare(rotor)
    speeds = np.array([300.0, 310.0, 320.0])
    batch = fq.multipliers(speeds, accuracy=1e-6)
    for w, mu in zip(speeds, batch.values):
        one = Floquet(equations(rotor.at_speed(w))).multipliers([w], accuracy=1e-6)
        np.testing.assert_allclose(mu, one.values[0], rtol=0, atol=1e-12)
    by_hill = hill(equations(rotor.at_speed(310.0)), 310.0, truncation=4, check=False).spectral_radius
    assert abs(by_hill - batch.spectral_radius[1]) <= 1e-6
    for kind in (Floquet, ReducedFloquet):
        with pytest.raises(ValueError, match=r"^model: its equations differ from speed to speed"):
            kind(rotor)


def test_a_reduced_floquet_is_floquet_of_the_reduced_equations():
    """Each basis of a ReducedFloquet is a plain Floquet of the projected equations; on every mode (the ladder's
    top) its multipliers are the unreduced equations' (a second route: the modal coordinates are a change of
    basis), and the reduction's estimate there is 0."""
    rotor = load_case("flexible3-mu03")
    red = ReducedFloquet(rotor)
    top = red.engine(red.sizes[-1])
    assert type(top) is Floquet and top.equations.n == red.space.n
    assert top.equations.expand.shape == (len(top.equations.all_dofs), red.space.n)  # back to every coordinate
    res = red.multipliers([150.0], accuracy=1e-9)
    full = Floquet(rotor).multipliers([150.0], accuracy=1e-9)
    assert res.reduction_estimate[0] == 0.0 and res.basis[0] == red.space.n
    np.testing.assert_allclose(np.sort_complex(res.values[0]), np.sort_complex(full.values[0]), rtol=0, atol=1e-7)
