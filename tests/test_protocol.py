"""The one protocol of the equations (anisorotor.equations.Equations): every kind answers it, at_speed is the
identity where nothing depends on speed, and a speed-tabulated rotor's equations at a speed are those of the
rotor with its coefficients taken there (two routes to the same matrices).
"""

from __future__ import annotations

import numpy as np
import pytest

from anisorotor import load_case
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
