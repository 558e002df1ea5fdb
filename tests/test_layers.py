"""Layered shaft elements ([[layers]]: a sleeve or an impeller hub over an element), in parallel at its nodes."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from anisorotor import modal, natural_frequencies
from anisorotor.cases.files import build_rotor, dumps_case, loads_raw, rotor_to_dict, validate
from anisorotor.cli import main
from anisorotor.equations import assemble, is_time_invariant


def _case(layered: bool, **model) -> dict:
    """Five steel elements on anisotropic bearings; elements 1 and 2 are 80 mm thick: one solid section
    (layered False) or a 50 mm core with a 80 / 50 mm sleeve over it (layered True)."""
    case = {"name": "sleeve", "material": {"young_modulus": 2.1e11, "density": 7800.0, "shear_modulus": 8.1e10},
            "sections": {"core": {"shape": "circle", "diameter": 0.05},
                         "sleeve": {"shape": "annulus", "diameter": 0.08, "inner_diameter": 0.05},
                         "solid": {"shape": "circle", "diameter": 0.08}},
            "elements": [{"length": 0.2, "section": "core"} for _ in range(5)],
            "disks": [{"node": 3, "mass": 10.0, "polar_inertia": 0.1, "axial_inertia": 0.05}],
            "bearings": [{"node": n, "kind": "flexible", "stiffness_z": 1e7, "stiffness_y": 2e7, "damping_z": 200.0,
                          "damping_y": 300.0}
                         for n in (0, 5)],
            "model": {"shaft": "distributed", "shear": False} | model}
    if layered:
        case["layers"] = [{"element": k, "section": "sleeve"} for k in (1, 2)]
    else:
        for k in (1, 2):
            case["elements"][k]["section"] = "solid"
    return case


def _rotor(case: dict):
    return build_rotor(validate(case, "case"), "case")


@pytest.mark.parametrize("model", [{}, {"mass_matrix": "lumped"}, {"shaft": "massless"}])
def test_a_sleeve_of_the_same_material_is_the_solid_section(model):
    # Euler-Bernoulli matrices are linear in A and I: core + sleeve = the solid 80 mm section, mass and stiffness
    layered, solid = _rotor(_case(True, **model)), _rotor(_case(False, **model))
    a, b = assemble(layered), assemble(solid)
    assert a.dofs == b.dofs
    for key in ("M", "K0", "D1", "K2"):
        scale = max(np.abs(b.mats[key]).max(), 1e-300)
        np.testing.assert_allclose(a.mats[key], b.mats[key], rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(a.forces["g_c"], b.forces["g_c"], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(modal(layered, 300.0).eigenvalues, modal(solid, 300.0).eigenvalues, rtol=1e-9)


def test_a_layer_is_divided_with_its_element():
    # divisions of a layered element divide its layers on the same inner nodes
    case = _case(True)
    case["elements"][1]["divisions"] = 3
    solid = _case(False)
    solid["elements"][1]["divisions"] = 3
    r = _rotor(case)
    assert [(a, b) for _, a, b in r.layer_mesh()] == [(1, 6), (6, 7), (7, 2), (2, 3)]
    np.testing.assert_allclose(natural_frequencies(r)[:6], natural_frequencies(_rotor(solid))[:6], rtol=1e-10)


def test_a_layer_stiffens_and_weighs():
    # a soft heavy sleeve (ROSS's compressor hubs: E = 1 psi) lowers the frequencies; a stiff light one raises them
    base = natural_frequencies(_rotor({**_case(True), "layers": []}))[0]
    heavy = _case(True)
    heavy["materials"] = {"hub": {"young_modulus": 6894.75, "density": 7800.0, "shear_modulus": 6894.75}}
    for layer in heavy["layers"]:
        layer["material"] = "hub"
    stiff = _case(True)
    stiff["materials"] = {"light": {"young_modulus": 2.1e11, "density": 10.0, "shear_modulus": 8.1e10}}
    for layer in stiff["layers"]:
        layer["material"] = "light"
    assert natural_frequencies(_rotor(heavy))[0] < 0.9 * base
    assert natural_frequencies(_rotor(stiff))[0] > 1.1 * base


def test_an_anisotropic_layer_makes_the_fixed_frame_periodic():
    case = _case(True)
    case["sections"]["flat"] = {"shape": "rectangle", "width": 0.08, "thickness": 0.04}
    assert is_time_invariant(_rotor(case), "fixed")
    case["layers"][0]["section"] = "flat"
    assert not is_time_invariant(_rotor(case), "fixed")


def test_layers_round_trip():
    case = _case(True, shear=True)
    case["sections"]["taper"] = {"shape": "annulus", "diameter": 0.09, "inner_diameter": 0.05}
    case["materials"] = {"hub": {"young_modulus": 7e10, "density": 2700.0, "shear_modulus": 2.6e10}}
    case["layers"][1] |= {"section_right": "taper", "material": "hub", "rotary_inertia": False, "gyroscopic": True,
                          "orientation_deg": 30.0}
    rotor = _rotor(case)
    text = dumps_case(rotor_to_dict(rotor))
    again = build_rotor(validate(loads_raw(text)))
    assert again == rotor and len(again.layers) == 2 and again.layers[1].shaft.tapered


BAD = {
    "element out of range": (lambda c: c["layers"][0].update(element=5), "layers.0.element: element 5 does not exist"),
    "unknown section": (lambda c: c["layers"][1].update(section="sleve"),
                        "layers.1.section: unknown section 'sleve' (did you mean 'sleeve'?)"),
    "unknown material": (lambda c: c["layers"][0].update(material="hub"), "layers.0.material: unknown material 'hub'"),
    "a length": (lambda c: c["layers"][0].update(length=0.2), "layers.0.length: unknown key"),
    "no section": (lambda c: c["layers"][0].pop("section"), "layers.0.section: missing required key"),
    "taper of two shapes": (lambda c: c["layers"][0].update(section_right="core"),
                            "layers.0.section_right: a tapered layer joins two sections of one shape"),
}


@pytest.mark.parametrize("what", sorted(BAD))
def test_bad_layers_one_line(what, tmp_path, capsys):
    case = copy.deepcopy(_case(True))
    edit, expected = BAD[what]
    edit(case)
    path = tmp_path / "c.toml"
    path.write_text(dumps_case(case))
    code = main(["check", str(path)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and expected in err, err


def test_check_lists_the_layers(tmp_path, capsys):
    path = tmp_path / "c.toml"
    path.write_text(dumps_case(_case(True)))
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "5 elements (2 layers over them)" in out
    rows = out.split("\nlayer  element")[1].splitlines()[1:3]
    assert [r.split()[:3] for r in rows] == [["0", "1", "sleeve"], ["1", "2", "sleeve"]]
    assert main(["check", str(path), "--json"]) == 0
    assert '"layers": 2' in capsys.readouterr().out
