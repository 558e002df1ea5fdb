"""ROSS rotors brought in (anisorotor.cases.ross, `anisorotor import-ross`), checked against ROSS itself.

Held-out rotors (tools/ross_models.py: hollow and tapered shafts of two materials, disks, cross-coupled
journal bearings tabulated over speed, a cross-coupled seal) are built and saved by ROSS 2.3 at test
time, and by ROSS 3.1 (Python 3.13) in tools/ross31_reference.py, whose files and eigenvalues sit in
tests/data (CI writes them afresh before pytest).  The lateral eigenvalues of `anisorotor modal CASE
--speed W --json` must match ROSS's run_modal to 0.5 % in damped frequency and 2 % in decay rate.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from anisorotor.cli import main
from anisorotor.cases.files import load_case

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data"
sys.path.insert(0, str(ROOT / "tools"))
import ross_models  # noqa: E402

FREQ_RTOL, DECAY_RTOL = 5e-3, 2e-2


def _cli(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def _ours(capsys, case, speed):
    code, out, err = _cli(capsys, "modal", case, "--speed", speed, "--json")
    assert code == 0, err
    ev = np.array([complex(re, im) for re, im in json.loads(out)["eigenvalues"]])
    ev = ev[ev.imag > 0]
    return ev[np.argsort(ev.imag)]


def _compare(ross_ev, ours, n=12):
    """Every one of ROSS's lowest ``n`` lateral eigenvalues has its own anisorotor eigenvalue within the
    tolerances (damped frequency 0.5 %, decay rate 2 %)."""
    ross_ev = np.asarray(ross_ev)[:n]
    assert ross_ev.size == n
    worst_f = worst_d = 0.0
    for lam in ross_ev:
        k = int(np.argmin(np.abs(ours - lam)))
        worst_f = max(worst_f, abs(ours[k].imag - lam.imag) / lam.imag)
        worst_d = max(worst_d, abs(ours[k].real - lam.real) / abs(lam.real))
    assert worst_f < FREQ_RTOL and worst_d < DECAY_RTOL, (worst_f, worst_d)
    return worst_f, worst_d


def _import(capsys, ross_file, case, *extra):
    code, out, err = _cli(capsys, "import-ross", ross_file, "--out", case, *extra)
    assert code == 0, err
    assert out == "" and err == ""


# ------------------------------------------- the installed ROSS (2.3 on 3.11; 3.1 on 3.13)
@pytest.mark.ross
@pytest.mark.parametrize("seed", [1, 2])
def test_heldout_ross_rotors_match_run_modal(seed, tmp_path, capsys):
    rs = pytest.importorskip("ross")
    rotor = ross_models.build_rotor(rs, seed)
    ross_file, case = tmp_path / "rotor.toml", tmp_path / "case.toml"
    rotor.save(ross_file)
    _import(capsys, ross_file, case)
    for speed in ross_models.SPEEDS:
        _compare(ross_models.lateral_eigenvalues(rotor, speed), _ours(capsys, case, speed))


@pytest.mark.ross
def test_interpolation_is_rosss_own(tmp_path):
    # the coefficients the importer evaluates are ROSS's own interpolants (2.3: UnivariateSpline on 5 points;
    # 3.1: PCHIP), compared with the installed ROSS's bearing evaluated synchronously
    rs = pytest.importorskip("ross")
    from anisorotor.cases.ross import read_ross, ross_coefficient

    rotor = ross_models.build_rotor(rs, 1)
    rotor.save(tmp_path / "r.toml")
    _, data = read_ross(tmp_path / "r.toml")
    brg = rotor.bearing_elements[0]
    table = next(v for k, v in data.items() if k.startswith("BearingElement") and v["n"] == brg.n)
    for name in ("kxx", "kxy", "kyx", "cyy"):
        f, axis, linear = ross_coefficient(table, name, int(rs.__version__.split(".")[0]), "b")
        assert axis.size == 5 and not linear
        for s in (0.0, 180.0, 610.0, 999.0):
            assert f(s) == pytest.approx(float(getattr(brg, f"{name}_interpolated")(s)), rel=1e-12)


@pytest.mark.ross
def test_exact_without_tables(tmp_path, capsys):
    # tapered, hollow, two materials, anisotropic direct bearings: the same finite-element model, to 1e-9
    rs = pytest.importorskip("ross")
    steel = rs.Material(name="st", rho=7810.0, E=211e9, G_s=81.2e9)
    alu = rs.Material(name="al", rho=2700.0, E=70e9, G_s=26e9)
    shaft = [rs.ShaftElement(L=0.2, idl=0.01, odl=0.05, idr=0.012, odr=0.06, material=steel if k % 2 else alu)
             for k in range(4)]
    rotor = rs.Rotor(shaft, [rs.DiskElement(n=2, m=20.0, Id=0.1, Ip=0.2)],
                     [rs.BearingElement(n=0, kxx=1e7, kyy=1.5e7, cxx=1e3, cyy=2e3),
                      rs.BearingElement(n=4, kxx=2e7, kyy=1e7, cxx=1e2, cyy=3e2)])
    rotor.save(tmp_path / "r.toml")
    _import(capsys, tmp_path / "r.toml", tmp_path / "c.toml")
    ours = _ours(capsys, tmp_path / "c.toml", 300.0)
    ross_ev = ross_models.lateral_eigenvalues(rotor, 300.0)[:14]
    assert np.allclose(ours[:14], ross_ev, rtol=1e-9)


@pytest.mark.ross
def test_element_options_come_across(tmp_path, capsys):
    # Hutchinson's shear coefficient (written as the section's shear_coefficient) and elements that differ
    # from the rest in shear and rotary inertia (their own keys; ROSS keeps the gyroscopic moments of an
    # element without rotary inertia: gyroscopic = true): ROSS's model, to 1e-9
    rs = pytest.importorskip("ross")
    steel = rs.Material(name="st", rho=7810.0, E=211e9, G_s=81.2e9)
    flags = [(True, True, "hutchinson"), (False, True, "cowper"), (True, False, "cowper"), (True, True, "cowper"),
             (True, True, "hutchinson")]
    shaft = [rs.ShaftElement(L=0.2, idl=0.02, odl=0.06, idr=0.02, odr=0.05 if k == 4 else 0.06, material=steel,
                             shear_effects=sh, rotary_inertia=ri, shear_method_calc=how)
             for k, (sh, ri, how) in enumerate(flags)]
    rotor = rs.Rotor(shaft, [rs.DiskElement(n=2, m=15.0, Id=0.08, Ip=0.15)],
                     [rs.BearingElement(n=0, kxx=3e7, kyy=4e7, cxx=300.0), rs.BearingElement(n=5, kxx=3e7, cxx=300.0)])
    rotor.save(tmp_path / "r.toml")
    _import(capsys, tmp_path / "r.toml", tmp_path / "c.toml")
    case = load_case(tmp_path / "c.toml")
    assert [e.shear for e in case.elements] == [None, False, None, None, None]
    assert [e.rotary_inertia for e in case.elements] == [None, None, False, None, None]
    assert [e.gyroscopic for e in case.elements] == [None, None, True, None, None]
    assert case.elements[0].shear_coefficient is not None and case.elements[3].shear_coefficient is None
    ours = _ours(capsys, tmp_path / "c.toml", 500.0)
    assert np.allclose(ours[:12], ross_models.lateral_eigenvalues(rotor, 500.0)[:12], rtol=1e-9)


@pytest.mark.ross
def test_from_ross_live_rotor_is_the_saved_file(tmp_path, capsys):
    rs = pytest.importorskip("ross")
    import anisorotor

    rotor = ross_models.build_rotor(rs, 2)
    rotor.save(tmp_path / "r.toml")
    _import(capsys, tmp_path / "r.toml", tmp_path / "c.toml")
    assert anisorotor.from_ross(rotor).elements == load_case(tmp_path / "c.toml").elements
    assert anisorotor.from_ross(rotor).bearings == load_case(tmp_path / "c.toml").bearings


@pytest.mark.ross
def test_cross_coupling_destabilises_the_forward_whirl_in_both(tmp_path, capsys):
    # the mapping (z, y) = (-y_R, x_R) keeps the whirl sense: ROSS's k_xy = q, k_yx = -q (q > 0) drives the
    # forward whirl unstable in ROSS, and the imported bearing drives anisorotor's forward whirl unstable
    rs = pytest.importorskip("ross")
    steel = rs.Material(name="st", rho=7810.0, E=211e9, G_s=81.2e9)
    shaft = [rs.ShaftElement(L=0.25, idl=0.0, odl=0.05, material=steel) for _ in range(4)]
    disk = rs.DiskElement(n=2, m=30.0, Id=0.15, Ip=0.3)
    k, c, q = 2e7, 200.0, 6e6
    rotor = rs.Rotor(shaft, [disk], [rs.BearingElement(n=n, kxx=k, cxx=c, kxy=q, kyx=-q) for n in (0, 4)])
    modal = rotor.run_modal(speed=100.0, num_modes=24)
    ev = np.asarray(modal.evalues)
    whirl = np.asarray(modal.whirl_direction())
    first = np.argmin(np.where(ev.imag > 1, ev.imag, np.inf))
    lowest = sorted(range(ev.size), key=lambda i: ev[i].imag if ev[i].imag > 1 else np.inf)[:2]
    unstable_ross = [i for i in lowest if ev[i].real > 0]
    assert len(unstable_ross) == 1 and whirl[unstable_ross[0]] == "Forward", (ev[lowest], whirl[lowest], first)
    rotor.save(tmp_path / "r.toml")
    _import(capsys, tmp_path / "r.toml", tmp_path / "c.toml")
    code, out, err = _cli(capsys, "modal", tmp_path / "c.toml", "--speed", 100.0, "--json")
    res = json.loads(out)
    pairs = sorted(zip(res["damped_frequencies"], res["eigenvalues"][::2], res["whirl"]))[:2]
    assert [w for f, lam, w in pairs if lam[0] > 0] == ["forward"], pairs
    assert [w for f, lam, w in pairs if lam[0] < 0] == ["backward"], pairs
    # and without the cross-coupling both are stable
    code, out, err = _cli(capsys, "modal", tmp_path / "c.toml", "--speed", 100.0, "--json",
                          "--set", "bearings.0.stiffness_zy=0.0", "--set", "bearings.0.stiffness_yz=0.0",
                          "--set", "bearings.1.stiffness_zy=0.0", "--set", "bearings.1.stiffness_yz=0.0")
    assert json.loads(out)["stable"]


@pytest.mark.ross
def test_pedestals_on_support_nodes(tmp_path, capsys):
    # ROSS's pedestal chain, bearing (n, n_link=p) + PointMass(p) + BearingElement(p) to the ground, is
    # anisorotor's bearing with pedestal_mass and support stiffness / damping (mapped like every bearing)
    rs = pytest.importorskip("ross")
    steel = rs.Material(name="st", rho=7810.0, E=211e9, G_s=81.2e9)
    shaft = [rs.ShaftElement(L=0.25, idl=0.0, odl=0.05, material=steel) for _ in range(4)]
    brg = [rs.BearingElement(n=0, n_link=5, kxx=[2e7, 3e7], kyy=[2.5e7, 3.2e7], kxy=[1e6, 3e6], kyx=[-2e6, -5e6],
                             cxx=500.0, cyy=700.0, **{"frequency" if rs.__version__ < "3" else "speed": [0, 1000]}),
           rs.BearingElement(n=5, kxx=5e7, kyy=8e7, cxx=2e3, cyy=3e3),
           rs.BearingElement(n=4, n_link=6, kxx=3e7, cxx=300.0, kxy=2e6, kyx=-2e6),
           rs.BearingElement(n=6, kxx=6e7, kyy=4e7, cxx=1e3, cyy=1e3)]
    rotor = rs.Rotor(shaft, [rs.DiskElement(n=2, m=30.0, Id=0.15, Ip=0.3)], brg,
                     [rs.PointMass(n=5, m=8.0), rs.PointMass(n=6, m=5.0)])
    rotor.save(tmp_path / "r.toml")
    _import(capsys, tmp_path / "r.toml", tmp_path / "c.toml")
    case = load_case(tmp_path / "c.toml")
    assert [b.pedestal_mass for b in case.bearings] == [8.0, 5.0]
    assert (case.bearings[0].support_stiffness_z, case.bearings[0].support_stiffness_y) == (8e7, 5e7)
    for speed in (0.0, 400.0):
        ross_ev = ross_models.lateral_eigenvalues(rotor, speed)[:12]
        assert np.allclose(_ours(capsys, tmp_path / "c.toml", speed)[:12], ross_ev, rtol=1e-9)


@pytest.mark.ross
@pytest.mark.slow
def test_compressor_example_matches_run_modal(tmp_path, capsys):
    # ROSS's own compressor (ross.compressor_example: 91 shaft elements on 55 positions, sleeves and impeller
    # hubs layered over the shaft, 7 disks, 2 bearings and 12 seals tabulated over frequency), saved by the
    # installed ROSS and imported: its layers become [[layers]], and run_modal's eigenvalues at 900 rad/s (its
    # sparse solver's 40 nearest zero, 25 of them lateral) are matched
    rs = pytest.importorskip("ross")
    rotor = rs.compressor_example()
    ross_file, case = tmp_path / "compressor.toml", tmp_path / "case.toml"
    rotor.save(ross_file)
    _import(capsys, ross_file, case)
    rotor_case = load_case(case)
    assert len(rotor_case.elements) == 55 and len(rotor_case.layers) == 36
    _compare(ross_models.lateral_eigenvalues(rotor, 900.0, num_modes=40), _ours(capsys, case, 900.0))


@pytest.mark.ross
def test_cylindrical_bearing_table_over_speed(tmp_path, capsys):
    # ROSS 2.3 saves a CylindricalBearing's table over 'speed' (not 'frequency') and reads it back as its
    # frequency axis: imported the same way, ROSS's interpolant at every speed, and run_modal matched
    rs = pytest.importorskip("ross")
    from anisorotor.cases.ross import read_ross, ross_coefficient

    steel = rs.Material(name="st", rho=7810.0, E=211e9, G_s=81.2e9)
    shaft = [rs.ShaftElement(L=0.25, idl=0.0, odl=0.05, material=steel) for _ in range(4)]
    brg = [rs.CylindricalBearing(n=n, speed=[100.0, 300.0, 600.0, 900.0, 1200.0], weight=525.0, bearing_length=0.1,
                                 journal_diameter=0.05, radial_clearance=1e-4, oil_viscosity=0.02) for n in (0, 4)]
    rotor = rs.Rotor(shaft, [rs.DiskElement(n=2, m=30.0, Id=0.15, Ip=0.3)], brg)
    rotor.save(tmp_path / "r.toml")
    _, data = read_ross(tmp_path / "r.toml")
    table = next(v for k, v in data.items() if k.startswith("CylindricalBearing"))
    version = int(rs.__version__.split(".")[0])
    for name in ("kxx", "kxy", "cyx"):
        f, axis, _ = ross_coefficient(table, name, version, "b")
        assert axis.size == 5
        for s in (150.0, 500.0, 1100.0):
            assert f(s) == pytest.approx(float(getattr(brg[0], f"{name}_interpolated")(s)), rel=1e-12)
    _import(capsys, tmp_path / "r.toml", tmp_path / "c.toml")
    _compare(ross_models.lateral_eigenvalues(rotor, 500.0), _ours(capsys, tmp_path / "c.toml", 500.0), n=6)


# ---------------------------------------------------------------- ROSS 3.1
def _ross31_reference():
    path = DATA / "ross31_reference.json"
    return json.loads(path.read_text()) if path.exists() else {"rotors": {}}


@pytest.mark.parametrize("name", sorted(_ross31_reference()["rotors"]) or ["(none)"])
def test_ross31_files_match_their_run_modal(name, tmp_path, capsys):
    ref = _ross31_reference()
    assert name in ref["rotors"], "tests/data/ross31_reference.json: run tools/ross31_reference.py with ROSS 3.1"
    assert ref["ross_version"].startswith("3.1")
    case = tmp_path / "case.toml"
    _import(capsys, DATA / name, case)
    for speed, values in ref["rotors"][name].items():
        ross_ev = np.array([complex(re, im) for re, im in values])
        _compare(ross_ev, _ours(capsys, case, float(speed)))


def test_ross31_file_frozen_at_a_speed(tmp_path, capsys):
    # --speed W freezes every coefficient at W as ROSS evaluates it (PCHIP there): the same eigenvalues at W
    ref = _ross31_reference()["rotors"]["ross31_rotor_31.toml"]
    speed = ross_models.SPEEDS[1]
    _import(capsys, DATA / "ross31_rotor_31.toml", tmp_path / "c.toml", "--speed", speed)
    assert "speeds" not in (tmp_path / "c.toml").read_text()
    _compare(np.array([complex(*v) for v in ref[str(speed)]]), _ours(capsys, tmp_path / "c.toml", speed))


# -------------------------------------------------------------- one line
def test_round_rotor_made_anisotropic_in_one_line(tmp_path, capsys):
    case = tmp_path / "c.toml"
    _import(capsys, DATA / "ross23_rotor.toml", case)
    round_rotor = load_case(case)
    flat = load_case(case, ["sections.section0.anisotropy=0.2"])
    changed = [e for e in flat.elements if e.section.anisotropy > 0]
    assert changed and all(e.section.anisotropy == pytest.approx(0.2, abs=1e-9) for e in changed
                           if not e.tapered)
    assert len(changed) == sum(1 for e in round_rotor.elements if e.section == round_rotor.elements[0].section)
    # an anisotropic shaft on anisotropic bearings is periodic in both frames: Floquet, in one line too
    # (on the lowest 8 modes, to keep the test fast)
    code, out, err = _cli(capsys, "floquet", case, "--speed", 300, "--json", "--set",
                          "sections.section0.anisotropy=0.2", "--set", "model.modes=8")
    assert code == 0, err
    flat_mu = np.abs(np.array(json.loads(out)["multipliers"]) @ [1, 1j])
    code, out, err = _cli(capsys, "floquet", case, "--speed", 300, "--json", "--set", "model.modes=8")
    round_mu = np.abs(np.array(json.loads(out)["multipliers"]) @ [1, 1j])
    assert flat_mu.shape == round_mu.shape and not np.allclose(np.sort(flat_mu), np.sort(round_mu), rtol=1e-3)
    # and the time-invariant eigen-analysis refuses the periodic equations, in one line
    code, out, err = _cli(capsys, "modal", case, "--speed", 300, "--set", "sections.section0.anisotropy=0.2")
    assert code == 2 and err.count("\n") == 1


# ------------------------------------------------------------- bad input
BAD = {
    "not TOML": ("kxx = [1, 2", "invalid TOML"),
    "not ROSS": ("a = 1\n", "ross_version"),
    "no shaft": ('ross_version = "2.3.0"\n["DiskElement_D"]\nn = 0\nm = 1.0\nId = 0.1\nIp = 0.2\n', "ShaftElement"),
}


def _ross_text(edit=None):
    text = (DATA / "ross23_rotor.toml").read_text()
    return edit(text) if edit else text


EDITS = {
    "missing L": (lambda t: t.replace("\nL = ", "\nLL = ", 1), "L: missing"),
    "unknown element": (lambda t: t + '\n["GearElement_G"]\nn = 1\nm = 1.0\n', "GearElement cannot be imported"),
    "axial force": (lambda t: t.replace("axial_force = 0", "axial_force = 100.0", 1), "axial_force"),
    "n_link": (lambda t: t.replace('tag = "Bearing 0"', 'tag = "Bearing 0"\nn_link = 12', 1),
               "node 12 has neither a support bearing nor a point mass"),
    "support node": (lambda t: t + '\n["PointMass_P"]\nn = 30\nm = 1.0\nmx = 1.0\nmy = 1.0\n',
                     "no bearing links to it"),
    "3.x as 9.x": (lambda t: t.replace('ross_version = "2.3.0"', 'ross_version = "9.0"'), "ross_version"),
    # a save that stopped midway: ROSS writes the elements one by one, shaft elements and disks first
    "partial save": (lambda t: t[:t.index('["BearingElement')], "no BearingElement: a ROSS rotor file has its "
                     "bearings (or seals) after the shaft and disks; a file whose save stopped early ends before"),
    "bearing without its table": (lambda t: t.replace("\nkxx = [ 13429080", "\nkxx_ = [ 13429080", 1),
                                  "[BearingElement_Bearing 0].kxx: missing"),
    "empty table": (lambda t: t.replace("\nkxx = [ 651780.5918182629,]", "\nkxx = []", 1), ".kxx: an empty table"),
    "node as a table": (lambda t: t.replace('tag = "Bearing 0"', 'tag = "Bearing 0"\nn_link = [1]', 1),
                        "[BearingElement_Bearing 0].n_link: expected a node number"),
    "layers of two lengths": (lambda t: t + '\n["ShaftElement_Sleeve"]\nL = 9.0\nidl = 0.05\nodl = 0.08\nn = 0\n'
                              '\n["ShaftElement_Sleeve".material]\nrho = 7800.0\nE = 2e11\nG_s = 8e10\n',
                              "[ShaftElement_Sleeve].L: the layered elements at n = 0 have one length, got 9.0"),
}


@pytest.mark.parametrize("what", sorted(BAD) + sorted(EDITS))
def test_bad_ross_file_one_line_nothing_written(what, tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    if what in BAD:
        text, expected = BAD[what]
    else:
        edit, expected = EDITS[what]
        text = _ross_text(edit)
    bad.write_text(text)
    out = tmp_path / "case.toml"
    code, stdout, err = _cli(capsys, "import-ross", bad, "--out", out)
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("anisorotor: error: ") and expected in err, err
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_failed_import_leaves_an_existing_case_alone(tmp_path, capsys):
    out = tmp_path / "case.toml"
    out.write_text("# mine\n")
    (tmp_path / "bad.toml").write_text("a = 1\n")
    assert _cli(capsys, "import-ross", tmp_path / "bad.toml", "--out", out)[0] == 2
    assert out.read_text() == "# mine\n"


#: what the reason of a refusal never is: another library's or Python's words
PYTHON_WORDS = ("argument", "NoneType", "not supported", "object", "unhashable", "subscript", "index",
                "iterable", "inhomogeneous", "internal error")


def test_every_damaged_element_gets_one_line(tmp_path, capsys):
    # every key of every kind of element in a ROSS 2.3 and a ROSS 3.1 file, left out or given the wrong type
    # (as a half-written or hand-edited file has it): imported, or refused in one line naming the element
    # (frozen at one speed, so that no table is resampled: the tables' checks are the same)
    from anisorotor.cases.ross import read_ross, ross_to_case
    from anisorotor.cases.files import CaseError, build_rotor, validate

    refused = 0
    for name in ("ross23_rotor.toml", "ross31_rotor_31.toml"):
        label, data = read_ross(DATA / name)
        seen = set()
        for key, el in data.items():
            if not isinstance(el, dict) or (key.split("_")[0], tuple(el)) in seen:
                continue
            seen.add((key.split("_")[0], tuple(el)))
            for k in el:
                for value in (None, "x", [], True, [[1.0, 2.0]]):
                    bad = {**data, key: {**el, k: value} if value is not None else
                           {kk: v for kk, v in el.items() if kk != k}}
                    try:
                        build_rotor(validate(ross_to_case(bad, label, speed=300.0), label), label)
                    except CaseError as exc:
                        msg = str(exc)
                        refused += 1
                        assert "\n" not in msg and msg.startswith(label), msg
                        assert f"[{key}]" in msg or "parameters." in msg, (key, k, value, msg)
                        assert not any(w in msg for w in PYTHON_WORDS), (key, k, value, msg)
    assert refused > 250


def _dense_error(data, case, version):
    """The largest difference between the imported tables (linear between their speeds) and ROSS's curves,
    relative to each bearing's largest stiffness (damping), on 2001 speeds per table."""
    from anisorotor.cases.ross import ROSS_TO_ANISOROTOR, ross_coefficient

    worst = 0.0
    for b in case["bearings"]:
        if "speeds" not in b:
            continue
        sp = np.asarray(b["speeds"])
        x = np.linspace(sp[0], sp[-1], 2001)
        tables = [v for v in data.values() if isinstance(v, dict) and "kxx" in v and v.get("n") == b["node"]]
        for part, ours in (("k", "stiffness"), ("c", "damping")):
            ross = {ij: sum(ross_coefficient(t, part + ij if part + ij in t or ij != "yy" else part + "xx", version,
                                             "b")[0](x) for t in tables) for ij in ("xx", "yy", "xy", "yx")}
            scale = max(np.abs(v).max() for v in ross.values())
            for suffix, (ij, sign) in ROSS_TO_ANISOROTOR.items():
                table = b.get(f"{ours}_{suffix}", 0.0)
                lin = np.interp(x, sp, table) if isinstance(table, list) else np.full(x.size, table)
                worst = max(worst, float(np.max(np.abs(lin - sign * ross[ij]))) / scale)
    return worst


@pytest.mark.parametrize("name", ["ross23_rotor.toml", "ross31_rotor_31.toml", "ross31_compressor.toml"])
def test_resampled_tables_follow_rosss_curves_to_rtol(name):
    # ROSS 2.3's UnivariateSpline, ROSS 3.1's PCHIP and its 2-D table's diagonal, resampled to rtol: the
    # written tables are within rtol of ROSS's curves between the probes too (1.1 rtol: the quarter points
    # measure the error of a cubic piece, not its exact maximum)
    from anisorotor.cases.ross import RTOL, read_ross, ross_to_case

    path = DATA / name
    if not path.exists():
        pytest.fail(f"tests/data/{name}: run tools/ross31_reference.py with ROSS 3.1")
    label, data = read_ross(path)
    version = 2 if str(data["ross_version"]).startswith("2") else 3
    for rtol in (RTOL, 1e-4):
        case = ross_to_case(data, label, rtol=rtol)
        error = _dense_error(data, case, version)
        assert error < 1.1 * rtol, (rtol, error)
    # a fixed number of points per interval is what it was: a coarser, unchecked table
    fixed = ross_to_case(data, label, resample=2)
    assert _dense_error(data, fixed, version) > 10 * RTOL


def test_default_resampling_gives_rosss_eigenvalues_closely(tmp_path, capsys):
    # the docs' figure for the default resampling (docs/ross.md): ROSS 3.1's PCHIP tables of a held-out
    # rotor at speeds between the table points, damped frequencies to 1e-6 and decay rates to 1e-5
    ref = _ross31_reference()["rotors"]
    name = "ross31_rotor_32.toml"
    assert name in ref, "tests/data/ross31_reference.json: run tools/ross31_reference.py with ROSS 3.1"
    _import(capsys, DATA / name, tmp_path / "c.toml")
    for speed, values in ref[name].items():
        ross_ev = np.array([complex(re, im) for re, im in values])[:12]
        ours = _ours(capsys, tmp_path / "c.toml", float(speed))
        k = [int(np.argmin(np.abs(ours - lam))) for lam in ross_ev]
        assert np.max(np.abs(ours[k].imag - ross_ev.imag) / ross_ev.imag) < 1e-6
        assert np.max(np.abs(ours[k].real - ross_ev.real) / np.abs(ross_ev.real)) < 1e-5


@pytest.mark.parametrize("argv, expected", [
    (["--rtol", "0"], "--rtol: must be between 0 and 1, got 0.0"),
    (["--rtol", "nan"], "--rtol: must be between 0 and 1"),
    (["--rtol", "1e-5", "--resample", "4"], "--rtol: the tables are resampled either by a number of points"),
    (["--speed", "300", "--rtol", "1e-5"], "--rtol: --speed writes constant coefficients"),
    (["--speed", "300", "--resample", "4"], "--resample: --speed writes constant coefficients"),
    (["--resample", "-1"], "--resample: must not be negative"),
])
def test_resampling_options_one_line(argv, expected, tmp_path, capsys):
    code, out, err = _cli(capsys, "import-ross", DATA / "ross23_rotor.toml", "--out", tmp_path / "c.toml", *argv)
    assert code == 2 and err.count("\n") == 1 and expected in err, err
    assert not (tmp_path / "c.toml").exists()


def test_the_library_refuses_a_speed_outside_a_coefficient_table():
    """import_ross(speed=) freezes the coefficients at a speed inside ROSS's tables and refuses one outside
    (ROSS itself extrapolates from the end slopes; the docs say no extrapolation), with the table named; the
    command line names --speed for the same refusal."""
    from anisorotor.cases.ross import import_ross
    from anisorotor.model.speed_table import SpeedTableError

    inside = import_ross(DATA / "ross23_rotor.toml", speed=500.0)
    assert all("speeds" not in b for b in inside["bearings"])
    with pytest.raises(SpeedTableError, match=r"^speed: 1e\+06 rad/s is outside the coefficient table of \["):
        import_ross(DATA / "ross23_rotor.toml", speed=1e6)


@pytest.mark.parametrize("speed", [100.0, 300.0, 1200.0])
def test_short_bearing_coefficients_are_rosss_cylindrical_bearing(speed):
    """anisorotor's short-bearing coefficients (model.journal, load along +z) are ROSS's CylindricalBearing's
    (the same theory, load along -y_R) on the importer's axes, z = -y_R and y = x_R, every one of the eight."""
    rs = pytest.importorskip("ross")
    from anisorotor.model.journal import short_bearing_coefficients

    film = dict(bearing_length=0.1, journal_diameter=0.05, radial_clearance=1e-4, oil_viscosity=0.02)
    b = rs.CylindricalBearing(n=0, speed=[speed], weight=525.0, **film)
    def coefficient(name):  # an interpolant over the speeds given, or (one speed) their values
        v = getattr(b, name)
        return float(np.atleast_1d(v.interpolated(speed) if hasattr(v, "interpolated") else v)[0])

    ross = {k: coefficient(k) for k in ("kxx", "kyy", "kxy", "kyx", "cxx", "cyy", "cxy", "cyx")}
    ours = short_bearing_coefficients(load=525.0, speed=speed, diameter=0.05, length=0.1, clearance=1e-4,
                                      viscosity=0.02)
    expected = {"stiffness_z": ross["kyy"], "stiffness_y": ross["kxx"], "stiffness_zy": -ross["kyx"],
                "stiffness_yz": -ross["kxy"], "damping_z": ross["cyy"], "damping_y": ross["cxx"],
                "damping_zy": -ross["cyx"], "damping_yz": -ross["cxy"]}
    for key, value in expected.items():
        assert ours[key] == pytest.approx(value, rel=1e-9), key
