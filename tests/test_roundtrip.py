"""load(save(case)) reproduces the case exactly, for every built-in case and random valid ones."""

import numpy as np
from hypothesis import HealthCheck, given, settings, strategies as st

from anisorotor.equations import time_invariant_frame
from anisorotor import (Circle, Damping, Disk, Ellipse, FlattedCircle, GeneralSection, Rectangle, RigidSupport,
                        Rotor, ShaftElement, list_cases, load_case, modal, save_case)
from anisorotor.model.elements import FlexibleBearing, Material
from anisorotor.cases.files import rotor_to_dict


def _same(a: Rotor, b: Rotor, speed=123.0):
    assert rotor_to_dict(a) == rotor_to_dict(b)
    assert a.elements == b.elements and a.disks == b.disks and a.bearings == b.bearings
    ea, eb = modal(a, speed).eigenvalues, modal(b, speed).eigenvalues
    np.testing.assert_array_equal(ea, eb)  # identical, not just close


def test_every_builtin_case_round_trips(tmp_path):
    for name in list_cases():
        rotor = load_case(name)
        path = tmp_path / f"{name}.toml"
        save_case(rotor, path)
        again = load_case(path)
        assert again == rotor, name
        if time_invariant_frame(rotor):
            _same(rotor, again)


sections = st.one_of(
    st.builds(Rectangle, st.floats(1e-3, 0.05), st.floats(1e-3, 0.05)),
    st.builds(Rectangle.from_anisotropy, st.floats(1e-3, 0.05), st.floats(0.0, 0.95)),
    st.builds(Circle, st.floats(1e-3, 0.05)),
    st.builds(Ellipse, st.floats(1e-3, 0.05), st.floats(1e-3, 0.05)),
    st.builds(lambda d, f: FlattedCircle(d, d * f), st.floats(1e-3, 0.05), st.floats(0.3, 1.0)),
    st.builds(lambda a, b, c: GeneralSection(a, b, c * np.sqrt(a * b)), st.floats(1e-12, 1e-8),
              st.floats(1e-12, 1e-8), st.floats(-0.9, 0.9)),
)


@st.composite
def rotors(draw):
    n = draw(st.integers(2, 5))
    mat = Material(draw(st.floats(50e9, 300e9)))
    els = [ShaftElement(draw(st.floats(0.02, 0.5)), draw(sections), draw(st.floats(-np.pi, np.pi)), mat)
           for _ in range(n)]
    disk_nodes = draw(st.lists(st.integers(1, n - 1), min_size=1, max_size=n - 1, unique=True))
    disks = [Disk(k, draw(st.floats(0.1, 50)), draw(st.floats(0, 1)), draw(st.floats(1e-4, 1)),
                  draw(st.floats(0, 1e-3)), draw(st.floats(-np.pi, np.pi))) for k in disk_nodes]
    rigid = draw(st.booleans())
    if rigid:
        bearings = [RigidSupport(0), RigidSupport(n)]
    else:
        bearings = [FlexibleBearing(0, draw(st.floats(1e3, 1e8)), draw(st.floats(1e3, 1e8))),
                    RigidSupport(n, draw(st.sampled_from(["pinned", "clamped"])))]
    choices = [Damping(), Damping(external_ratio=0.02), Damping(external_coefficient=3.0)]
    if rigid:  # internal damping needs rigid bearings
        choices += [Damping(internal_ratio=0.01, external_ratio=0.02),
                    Damping(internal_alpha_m=0.1, internal_alpha_c=1e-5, external_coefficient=3.0)]
    damping = draw(st.sampled_from(choices))
    return Rotor(els, disks, bearings, damping, name=draw(st.text(max_size=12)))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(rotor=rotors())
def test_random_cases_round_trip(tmp_path, rotor):
    path = tmp_path / "case.toml"
    save_case(rotor, path)
    again = load_case(path)
    assert rotor_to_dict(again) == rotor_to_dict(rotor)
    assert again.elements == rotor.elements and again.disks == rotor.disks and again.bearings == rotor.bearings
    if time_invariant_frame(rotor):
        np.testing.assert_array_equal(modal(again, 50.0).eigenvalues, modal(rotor, 50.0).eigenvalues)


def test_an_integer_key_can_be_varied_under_the_strict_schema():
    """A chart or sweep varies a key by numbers; a whole number reaches an integer key as an integer (the strict
    schema refuses 1.0 for a node), a fraction a float key as it is."""
    from anisorotor.cases.files import case_builder

    assert case_builder("model3", "disks.0.node")(1.0).disks[0].node == 1
    assert case_builder("model3", "sections.flat.anisotropy")(0.25).elements[0].section.given_anisotropy == 0.25
