"""Shaft geometry for ROSS-like models: annular and flatted hollow sections, tapered elements, materials.

Independent routes: the flatted annulus's closed-form moments against numerical integration over its
area (strips across zeta*); the tapered element against ROSS 2.3's own tapered element (where ROSS is
installed) and against a fine stack of uniform elements (the taper's limit).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from anisorotor import natural_frequencies
from anisorotor.model.elements import (Material, ShaftElement, _plane_stiffness, _tapered_plane_stiffness,
                                 _tapered_plane_stiffness_shapes, PLANE_W)
from anisorotor.cases.files import CaseError, build_rotor, dumps_case, rotor_to_dict, validate
from anisorotor.model.sections import Annulus, Circle, FlattedCircle


def _by_strips(D, d, t):
    """(A, int zeta*^2 dA, int eta*^2 dA) of the flatted annulus by integrating over zeta* strips: at height
    z the section is the chord of the outer circle less the chord of the bore (no closed form used)."""
    R, r, h = D / 2, d / 2, (D / 2 if t is None else t / 2)

    def width(z):
        outer = 2 * math.sqrt(max(R * R - z * z, 0.0))
        inner = 2 * math.sqrt(max(r * r - z * z, 0.0))
        return outer - inner

    def eta2(z):  # int eta^2 over the strip: 2 (a^3 - b^3) / 3 per side pair
        a = math.sqrt(max(R * R - z * z, 0.0))
        b = math.sqrt(max(r * r - z * z, 0.0))
        return 2.0 * (a**3 - b**3) / 3.0

    pts = [p for p in (-r, r) if -h < p < h]
    area = quad(width, -h, h, points=pts, epsabs=0, epsrel=1e-12, limit=200)[0]
    i_eta = quad(lambda z: z * z * width(z), -h, h, points=pts, epsabs=0, epsrel=1e-12, limit=200)[0]
    i_zeta = quad(eta2, -h, h, points=pts, epsabs=0, epsrel=1e-12, limit=200)[0]
    return area, i_eta, i_zeta


@pytest.mark.parametrize("D, d, t", [(0.05, 0.02, 0.03), (0.05, 0.02, 0.015), (0.05, 0.0, 0.04),
                                     (0.08, 0.06, 0.07), (0.08, 0.06, 0.02), (0.05, 0.02, None)])
def test_flatted_annulus_against_integration_over_the_area(D, d, t):
    a = Annulus(D, d, t)
    want = _by_strips(D, d, t)
    assert np.allclose([a.area, a.i_eta_star, a.i_zeta_star], want, rtol=1e-9)


@settings(max_examples=40, deadline=None)
@given(D=st.floats(0.01, 0.2), bore=st.floats(0.0, 0.95), flats=st.floats(0.02, 1.0))
def test_flatted_annulus_property(D, bore, flats):
    a = Annulus(D, bore * D, flats * D)
    want = _by_strips(D, bore * D, flats * D)
    assert np.allclose([a.area, a.i_eta_star, a.i_zeta_star], want, rtol=1e-7)
    # the flats remove material across zeta*: never more bending stiffness than the round annulus
    ring = Annulus(D, bore * D)
    assert a.i_eta_star <= ring.i_eta_star * (1 + 1e-12) and a.i_zeta_star <= ring.i_zeta_star * (1 + 1e-12)
    assert a.i_eta_star <= a.i_zeta_star * (1 + 1e-12)


def test_annulus_limits():
    assert Annulus(0.05, 0.0).i_eta_star == pytest.approx(Circle(0.05).i_eta_star, rel=1e-14)
    solid_flat, fc = Annulus(0.05, 0.0, 0.03), FlattedCircle(0.05, 0.03)
    assert (solid_flat.area, solid_flat.i_eta_star, solid_flat.i_zeta_star) == pytest.approx(
        (fc.area, fc.i_eta_star, fc.i_zeta_star), rel=1e-14)
    assert Annulus(0.05, 0.02, 0.05).anisotropy == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("mu", [0.05, 0.2, 0.5, 0.9])
def test_annulus_cut_to_an_anisotropy(mu):
    a = Annulus.from_anisotropy(0.06, 0.02, mu)
    assert a.anisotropy == pytest.approx(mu, abs=1e-12)
    assert a.to_dict()["anisotropy"] == mu


def test_bad_annulus():
    with pytest.raises(ValueError, match="inner_diameter"):
        Annulus(0.05, 0.05)
    with pytest.raises(ValueError, match="thickness"):
        Annulus(0.05, 0.0, 0.06)


# ---------------------------------------------------------------- tapered
def test_tapered_plane_stiffness_of_a_uniform_beam_is_the_closed_form():
    # both tapered forms (shape functions; flexibility) reduce to Przemieniecki's closed form
    for f in (0.0, 0.05, 0.8):
        L, ei = 0.3, 2.1e4
        ga = 12 * ei / (f * L * L) if f else None  # kappa G A from Phi
        want = _plane_stiffness(ei, L, f)
        got = _tapered_plane_stiffness_shapes(lambda xi, ei=ei: ei, ga * L if f else 0.0, L, f)
        assert np.allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
        got = _tapered_plane_stiffness(lambda xi, ei=ei: ei, (lambda xi, ga=ga: ga) if f else None, L)
        assert np.allclose(got, want, rtol=1e-10, atol=1e-12 * np.abs(want).max())


@pytest.mark.ross
@pytest.mark.parametrize("shear", [False, True])
@pytest.mark.parametrize("geom", [(0.01, 0.05, 0.02, 0.08), (0.0, 0.1, 0.0, 0.04), (0.02, 0.06, 0.02, 0.06)])
def test_tapered_element_equals_rosss(shear, geom):
    rs = pytest.importorskip("ross")
    idl, odl, idr, odr = geom
    E, G, rho, L = 211e9, 81.2e9, 7810.0, 0.3
    ross = rs.ShaftElement(L=L, idl=idl, odl=odl, idr=idr, odr=odr, material=rs.Material(name="m", rho=rho, E=E,
                           G_s=G), shear_effects=shear, rotary_inertia=True)
    ours = ShaftElement(L, Annulus(odl, idl), 0.0, Material(E, rho, G), section_right=Annulus(odr, idr)).matrices(
        shear=shear)
    plane = [0, 4, 6, 10]  # ROSS's (x, beta) plane: deflection and slope at both nodes
    for key, ross_m in (("K0", ross.K()), ("M", ross.M())):
        want = ross_m[np.ix_(plane, plane)]
        assert np.allclose(PLANE_W @ ours[key] @ PLANE_W.T, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


def _cone_case(n_el=1, divisions=1, stepped=0, taper="shapes"):
    secs = {"a": {"shape": "annulus", "diameter": 0.08, "inner_diameter": 0.02},
            "b": {"shape": "annulus", "diameter": 0.04, "inner_diameter": 0.01}}
    elements = [{"length": 0.9, "section": "a", "section_right": "b", "divisions": divisions}]
    if stepped:  # the same cone as uniform steps, each with its mid-length section
        secs = {}
        elements = []
        for k in range(stepped):
            xi = (k + 0.5) / stepped
            secs[f"s{k}"] = {"shape": "annulus", "diameter": 0.08 + (0.04 - 0.08) * xi,
                             "inner_diameter": 0.02 + (0.01 - 0.02) * xi}
            elements.append({"length": 0.9 / stepped, "section": f"s{k}"})
    n = len(elements)
    return {"gravity": 0.0, "material": {"young_modulus": 2.1e11, "density": 7800.0, "shear_modulus": 8.1e10},
            "model": {"shaft": "distributed", "shear": True, "taper": taper}, "sections": secs, "elements": elements,
            "bearings": [{"node": 0, "kind": "flexible", "stiffness_z": 5e7, "stiffness_y": 5e7},
                         {"node": n, "kind": "flexible", "stiffness_z": 5e7, "stiffness_y": 5e7}]}


def test_tapered_shaft_converges_to_the_stepped_limit():
    # a cone (D 80 -> 40 mm, bore 20 -> 10 mm, 0.9 m, Timoshenko) as tapered elements divided 24 and 48
    # times, and as 48 and 96 uniform steps: all converge as h^2, so their Richardson limits
    # (4 f_h/2 - f_h) / 3 must agree (two independent routes to the same cone)
    def freqs(**kw):
        return natural_frequencies(build_rotor(validate(_cone_case(**kw))))[:6]

    def richardson(coarse, fine):
        return (4 * fine - coarse) / 3

    stepped = richardson(freqs(stepped=48), freqs(stepped=96))
    flex48, flex96 = freqs(divisions=24, taper="flexibility"), freqs(divisions=48, taper="flexibility")
    assert np.allclose(richardson(flex48, flex96), stepped, rtol=3e-6)
    shapes48, shapes96 = freqs(divisions=24), freqs(divisions=48)
    assert np.allclose(richardson(shapes48, shapes96), stepped, rtol=2e-5)
    # the exact static stiffness is the more accurate on the same mesh
    assert np.all(np.abs(flex48 - stepped) < np.abs(shapes48 - stepped))


def test_subdivided_taper_keeps_its_sections():
    e = ShaftElement(0.9, Annulus(0.08, 0.02), section_right=Annulus(0.04, 0.01))
    subs = e.subdivide(3)
    assert subs[0].section == Annulus(0.08, 0.02) and subs[-1].section_right == pytest.approx(Annulus(0.04, 0.01))
    assert subs[1].section.diameter == pytest.approx(0.08 - 0.04 / 3)


# -------------------------------------------------------------- case keys
def test_case_keys_round_trip_with_materials_and_taper():
    raw = _cone_case()
    raw["materials"] = {"alu": {"young_modulus": 7e10, "density": 2700.0, "shear_modulus": 2.6e10}}
    raw["sections"]["c"] = {"shape": "circle", "diameter": 0.04, "anisotropy": 0.3}
    raw["elements"] += [{"length": 0.2, "section": "b", "material": "alu", "shear": False},
                        {"length": 0.2, "section": "c", "rotary_inertia": False}]
    raw["bearings"][1]["node"] = 3
    rotor = build_rotor(validate(raw))
    assert rotor.elements[1].material.density == 2700.0 and rotor.elements[1].shear is False
    assert rotor.elements[2].section.anisotropy == pytest.approx(0.3, abs=1e-12)
    import tomllib

    again = build_rotor(validate(tomllib.loads(dumps_case(rotor_to_dict(rotor)))))
    assert again == rotor
    assert np.allclose(natural_frequencies(again), natural_frequencies(rotor), rtol=1e-13)


@pytest.mark.parametrize("edit, expected", [
    (lambda r: r["elements"][0].update(section_right="zz"), "elements.0.section_right: unknown section"),
    (lambda r: r["elements"][0].update(material="steel"), "elements.0.material: unknown material"),
    (lambda r: r["sections"]["b"].update(shape="circle", inner_diameter=None, diameter=0.04),
     "section_right: a tapered element joins two sections of one shape"),
    (lambda r: r["sections"]["a"].update(inner_diameter=0.09), "inner_diameter: the bore must lie in"),
    (lambda r: r["sections"]["a"].update(thickness=0.05, anisotropy=0.2), "not both"),
])
def test_bad_geometry_keys(edit, expected):
    raw = _cone_case()
    edit(raw)
    for sec in raw["sections"].values():
        for k in [k for k, v in sec.items() if v is None]:
            del sec[k]
    with pytest.raises(CaseError, match=expected):
        build_rotor(validate(raw, "case"), "case")
