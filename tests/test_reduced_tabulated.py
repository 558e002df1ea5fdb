"""One basis for every speed of a rotor on speed-tabulated bearings (anisorotor.analysis.reduced_tabulated)."""

import numpy as np
import pytest

from anisorotor import load_case
from anisorotor.analysis.floquet import FloquetAtSpeeds, prepare
from anisorotor.analysis.reduced_tabulated import TabulatedReducedFloquet
from anisorotor.equations import equations
from anisorotor.equations.reduction import project
from anisorotor.reduction.modal_space import phase_mean

SPLIT3 = [f"elements.{k}.divisions=3" for k in range(7)]  # 21 elements, 176 states: reduced by default


def _dense(mats, key, n):
    return np.asarray(mats[key]) if key in mats else np.zeros((n, n))


@pytest.mark.parametrize("frame", ["rotating", "fixed"])
def test_the_equations_change_with_speed_on_the_bearing_coordinates_alone(frame):
    """At a speed that is neither a table end nor a table speed, the equations differ from those at another by
    the bearings' own terms on their coordinates, and by nothing elsewhere (the construction checks the table
    ends only).
    """
    eq = equations(load_case("journal-generator"), frame)
    idx = eq.speed_coordinates
    assert idx is not None and idx.size == 4  # two bearings, two translations each
    a, b = eq.at_speed(333.3), eq.at_speed(137.0)
    ta, tb = eq.speed_terms(333.3), eq.speed_terms(137.0)
    block = np.ix_(idx, idx)
    for key in set(a.mats) | set(b.mats):
        diff = _dense(a.mats, key, a.n) - _dense(b.mats, key, a.n)
        expect = np.zeros_like(diff)
        expect[block] = np.asarray(ta.get(key, 0.0)) - np.asarray(tb.get(key, 0.0))
        scale = max(np.abs(_dense(a.mats, key, a.n)).max(), 1.0)
        assert np.abs(diff - expect).max() <= 1e-12 * scale, key
    moved = [key for key in ta if np.abs(np.asarray(ta[key]) - np.asarray(tb[key])).max() > 0]
    assert "K0" in moved and "D0" in moved  # the test above compares something that changes


def test_a_modal_model_is_reduced_speed_by_speed():
    """A case reduced to its modes at rest (``model.modes``) has those modes from the bearings at each speed:
    every coordinate changes with speed, there is no one basis, and a reduced analysis is made speed by speed,
    as before.
    """
    eq = equations(load_case("journal-generator", SPLIT3 + ["model.modes=40"]))
    assert eq.speed_coordinates is None
    with pytest.raises(ValueError, match="^reduce: these equations change with speed beyond"):
        TabulatedReducedFloquet(eq)
    assert isinstance(prepare(eq, reduce=True), FloquetAtSpeeds)
    assert isinstance(prepare(equations(load_case("journal-generator", SPLIT3))), TabulatedReducedFloquet)


@pytest.fixture(scope="module")
def split3():
    return TabulatedReducedFloquet(equations(load_case("journal-generator", SPLIT3)))


@pytest.mark.parametrize("speed", [120.0, 430.0])
def test_a_basis_at_a_speed_is_the_projection_of_the_equations_there(split3, speed):
    """Two routes to a basis's equations at a speed: the reference projection with the bearings' change on
    its rows there (``V_B^T dB V_B``), and the equations built at that speed projected whole.
    """
    k = split3.sizes[2]
    fast = split3.engine_at(k, speed).equations
    whole = project(split3.equations.at_speed(speed), split3.basis(k))
    for key in set(fast.mats) | set(whole.mats):
        x, y = _dense(fast.mats, key, fast.n), _dense(whole.mats, key, fast.n)
        assert np.abs(x - y).max() <= 1e-9 * max(np.abs(y).max(), 1.0), key


def test_the_shifted_space_sees_the_bearings_at_the_speed(split3):
    """The left-out modes' estimates at a speed use the modal entries of the equations there: the shifted
    space's rank update against the modes projected on the phase-mean equations built at that speed.
    """
    speed = 210.0
    space = split3.space_at(speed)
    mean, _ = phase_mean(split3.equations.at_speed(speed))
    modes = split3.space.modes
    i = np.arange(space.n)
    for key in ("D0", "K0"):  # what the bearings change (K1 is round-off here)
        direct = np.einsum("ij,ij->j", modes, mean[key] @ modes)
        assert np.allclose(space.diagonals[key], direct, rtol=1e-9, atol=1e-9 * np.abs(direct).max()), key
        off = np.einsum("ij,ij->j", modes[:, i[:-1]], mean[key] @ modes[:, i[1:]])
        assert np.allclose(space._entry(key, i[:-1], i[1:]), off, atol=1e-9 * np.abs(direct).max()), key
    assert not np.allclose(space.diagonals["K0"], split3.space.diagonals["K0"])  # the bearings did change


def test_the_basis_holds_static_vectors_at_the_bearing_coordinates(split3):
    """Every basis spans the static response to a unit load at each bearing coordinate (the Craig-Bampton-like
    part: a bearing's change acts there, and its static effect is held exactly at every speed).
    """
    ref = split3.reference
    k0 = 0.5 * (ref.mats["K0"] + ref.mats["K0"].T)
    for k in split3.sizes[:3]:
        v = split3.basis(k)
        for c in split3.coordinates:
            x = np.linalg.solve(k0, np.eye(ref.n)[c])
            resid = x - v @ np.linalg.lstsq(v, x, rcond=None)[0]
            assert np.linalg.norm(resid) <= 1e-8 * np.linalg.norm(x), (k, c)


def test_reduced_multipliers_against_the_unreduced_equations(split3):
    """The reduced multipliers at two speeds, each on its own bearings, against the unreduced equations' (their
    own Floquet) at the faster one, within the reduction's estimate and the integration's accuracy.
    """
    speeds = np.array([180.0, 460.0])
    acc = 1e-4  # the mesh modes' radii differ by 1e-6..1e-5 from basis to basis: a tighter one climbs to all
    red = split3.multipliers(speeds, accuracy=acc)
    full = FloquetAtSpeeds(split3.equations, reduce=False)
    w, rho, est = speeds[1], red.spectral_radius[1], red.reduction_estimate[1]
    ref = full.at_speed(w).multipliers(np.array([w]), accuracy=acc, stream=True)
    assert abs(rho - ref.spectral_radius[0]) <= est + 2 * acc
    assert red.basis.max() < split3.n_state // 2  # reduced: not every mode
