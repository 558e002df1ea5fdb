"""The one assembly in both frames: random rotors and every [model] combination give the same
Floquet multipliers in the rotating and the fixed frame, and where one frame is time-invariant its
eigenvalues give the other frame's multipliers (|mu| = exp(Re(lambda) T), T = pi / Omega)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from anisorotor import (Damping, Disk, FlexibleBearing, Material, Rectangle, RigidSupport, Rotor, ShaftElement,
                        floquet, modal, natural_frequencies)
from anisorotor.model.elements import SKEW
from anisorotor.equations import assemble, equations, is_time_invariant

STEEL = Material(210e9, 7850.0, 80.8e9)
MODELS = [
    {},
    {"shear": True},
    {"shaft": "distributed"},
    {"shaft": "distributed", "shear": True},
    {"shaft": "distributed", "rotary_inertia": False},
    {"shaft": "distributed", "mass_matrix": "lumped"},
    {"shaft": "distributed", "shear": True, "modes": 8},
    {"modes": 2},
]


@st.composite
def rotors(draw, kind):
    """A shaft of 2-3 elements with one or two disks; ``kind`` says which part is anisotropic."""
    n_el = draw(st.integers(2, 3))
    mu_shaft = 0.0 if kind == "round shaft" else draw(st.floats(0.1, 0.6))
    section = Rectangle.from_anisotropy(8e-3, mu_shaft)
    elements = [ShaftElement(draw(st.floats(0.15, 0.3)), section, np.radians(draw(st.floats(0.0, 90.0))), STEEL)
                for _ in range(n_el)]
    inner = list(range(1, n_el))
    disk_nodes = draw(st.lists(st.sampled_from(inner), min_size=1, max_size=len(inner), unique=True))
    disks = [Disk(k, draw(st.floats(0.5, 2.0)), 2e-3, 1e-3) for k in disk_nodes]
    mu_bearing = 0.0 if kind == "round bearings" else draw(st.floats(0.2, 0.6))
    c = draw(st.floats(5e3, 5e4))
    cz, cy = c * (1 + mu_bearing), c * (1 - mu_bearing)
    bmass = draw(st.sampled_from([0.0, 0.3]))
    damped = draw(st.booleans())
    dz, dy = (5.0, 3.0) if damped and kind != "round bearings" else ((4.0, 4.0) if damped else (0.0, 0.0))
    bearings = [FlexibleBearing(0, cz, cy, dz, dy, bmass), FlexibleBearing(n_el, cz, cy, dz, dy, bmass)]
    if bmass == 0.0 and damped:  # first-order bearing states take no modal damping or reduction
        damping, model = Damping(), draw(st.sampled_from([m for m in MODELS if "modes" not in m]))
    else:
        damping = draw(st.sampled_from([Damping(), Damping(external_coefficient=2.0), Damping(external_ratio=0.02)]))
        model = draw(st.sampled_from(MODELS))
    return Rotor(elements, disks, bearings, damping, model=dict(model))


def _moduli(res):
    return np.sort(np.abs(res.multipliers))


def _check_frames(rotor, ratio):
    w = ratio * natural_frequencies(rotor)[0]
    rot, fix = floquet(rotor, w, frame="rotating"), floquet(rotor, w, frame="fixed")
    np.testing.assert_allclose(_moduli(rot), _moduli(fix), atol=1e-6)
    assert abs(rot.spectral_radius - fix.spectral_radius) < 1e-6
    for frame in ("rotating", "fixed"):
        other = "fixed" if frame == "rotating" else "rotating"
        if is_time_invariant(rotor, frame) and not equations(rotor, frame).is_periodic:
            if equations(rotor, frame).at_phase([0.0]).first_order.size:
                continue  # eigen-analysis needs inertia on every coordinate
            lam = modal(rotor, w, frame=frame).eigenvalues
            periodic = rot if other == "rotating" else fix
            np.testing.assert_allclose(np.sort(np.exp(lam.real * np.pi / w)), _moduli(periodic), atol=1e-6)


@pytest.mark.parametrize("kind", ["round shaft", "round bearings", "both anisotropic"])
@settings(max_examples=12, deadline=None)
@given(data=st.data())
def test_rotating_and_fixed_frames_agree(kind, data):
    rotor = data.draw(rotors(kind))
    _check_frames(rotor, data.draw(st.floats(0.3, 2.5)))


def test_fixed_frame_round_shaft_on_anisotropic_bearings_is_time_invariant():
    r = Rotor([ShaftElement(0.25, Rectangle.from_anisotropy(8e-3, 0.0), 0.3, STEEL)] * 2, [Disk(1, 1.0, 2e-3, 1e-3)],
              [FlexibleBearing(0, 2e4, 1e4), FlexibleBearing(2, 2e4, 1e4)],
              model={"shaft": "distributed", "shear": True})
    assert equations(r, "rotating").is_periodic and not equations(r, "fixed").is_periodic
    assert equations(r).frame == "fixed"  # the default frame is the time-invariant one


def test_bearing_in_the_rotating_frame_is_eqs_2_104_to_2_108():
    """The frame change of a fixed-frame bearing against the closed form of Eqs. 2.104-2.108:
    R^T diag(a, b) R = (a+b)/2 I + (a-b)/2 [[cos 2phi, -sin 2phi], [-sin 2phi, -cos 2phi]], and the
    damping's Omega R^T D R S stiffness."""
    r = Rotor([ShaftElement(0.5, Rectangle.from_anisotropy(8e-3, 0.3))], [],
              [FlexibleBearing(0, 3e4, 1e4, 7.0, 2.0), RigidSupport(1)])
    m = assemble(r).mats
    i = [assemble(r).dofs.index((0, n)) for n in ("zeta", "eta")]
    ix = np.ix_(i, i)
    cos_part, sin_part = np.array([[1.0, 0.0], [0.0, -1.0]]), np.array([[0.0, -1.0], [-1.0, 0.0]])
    shaft = assemble(Rotor(r.elements, [], [RigidSupport(1), FlexibleBearing(0, 1.0, 1.0)])).mats["K0"][ix] - np.eye(2)
    np.testing.assert_allclose(m["K0"][ix] - shaft, 2e4 * np.eye(2), atol=1e-6)
    np.testing.assert_allclose(m["K0c2"][ix], 1e4 * cos_part, atol=1e-6)
    np.testing.assert_allclose(m["K0s2"][ix], 1e4 * sin_part, atol=1e-6)
    np.testing.assert_allclose(m["D0"][ix], 4.5 * np.eye(2), atol=1e-12)
    np.testing.assert_allclose(m["K1"][ix], 4.5 * SKEW, atol=1e-12)
    np.testing.assert_allclose(m["K1c2"][ix], 2.5 * cos_part @ SKEW, atol=1e-12)
    np.testing.assert_allclose(m["K1s2"][ix], 2.5 * sin_part @ SKEW, atol=1e-12)


def test_cli_floquet_fixed_frame_distributed_shaft_with_shear_and_rotary_inertia(capsys):
    """The fixed frame takes the distributed shaft (it used to refuse it) with shear and rotary inertia,
    and its multipliers are the rotating frame's with the sign of T(pi) = -I (Table 1.1)."""
    import json

    from anisorotor.cli import main

    opts = ["--set", "model.shaft='distributed'", "--set", "model.shear=true", "--set", "model.rotary_inertia=true",
            "--set", "material.density=7850", "--set", "material.shear_modulus=80.8e9"]
    mus = {}
    for frame in ("fixed", "rotating"):
        assert main(["floquet", "flexible3-mu03", "--speed", "140", "--frame", frame, "--json"] + opts) == 0
        out = json.loads(capsys.readouterr().out)
        assert out["frame"] == frame
        mus[frame] = np.array([complex(*m) for m in out["multipliers"]])
    np.testing.assert_allclose(np.sort(np.abs(mus["fixed"])), np.sort(np.abs(mus["rotating"])), atol=1e-6)


def test_cli_modal_round_distributed_shaft_on_anisotropic_bearings_runs_in_the_fixed_frame(capsys):
    import json

    from anisorotor.cli import main

    args = ["modal", "flexible3-mu03", "--speed", "150", "--json", "--set", "sections.flat.anisotropy=0",
            "--set", "model.shaft='distributed'", "--set", "material.density=7850"]
    assert main(args) == 0
    assert json.loads(capsys.readouterr().out)["frame"] == "fixed"
    assert main(args + ["--frame", "rotating"]) == 2  # periodic there: refused, not frozen
    assert "periodic" in capsys.readouterr().err
