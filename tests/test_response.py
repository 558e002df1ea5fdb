"""The periodic steady state by harmonic balance, by independent routes (issue 12)."""

import json

import numpy as np
import pytest

from anisorotor import load_case, simulate
from anisorotor.cli import main
from anisorotor.cases.files import build_rotor, validate
from anisorotor.analysis.response import steady_state
from anisorotor.timedomain.simulate import harmonic_response

DAMPED = ["damping.external_ratio=0.05"]


@pytest.mark.parametrize("speed", [60.0, 140.0])
def test_harmonic_balance_equals_a_long_simulation_after_its_transient(speed):
    """Fig. 2.17 rotor (massless anisotropic bearings, mu_W 0.3), external damping, below and above its
    unstable areas: the simulated motion over the last two revolutions of 6 s from rest, against the
    harmonic balance at the same angles, within 1e-3 of the peak (measured: 2.6e-6 and 1.5e-5)."""
    rotor = load_case("flexible3-mu03", DAMPED)
    ss = steady_state(rotor, [speed])
    assert ss.stable[0] and ss.bandwidth > 1  # condensed phase by phase: many harmonics of 2 phi
    run = simulate(rotor, speed=speed, duration=6.0, method="dopri5", rtol=1e-10, initial="rest")
    t = run.time[0]
    rev = 2 * np.pi / speed
    errs = []
    for k in (2, 4):  # the last two revolutions and the two before: the transient has decayed
        sel = (t > t[np.isfinite(t)].max() - k * rev) & (t <= t[np.isfinite(t)].max() - (k - 2) * rev)
        phi = run.angle[0][sel]
        x = ss.rotating[0, 0]
        h = (x.shape[-1] - 1) // 2
        e = np.exp(1j * np.outer(np.arange(-h, h + 1), phi))
        errs.append(max(np.abs((x[0] @ e).real - run.zeta[0][sel, 0]).max(),
                        np.abs((x[1] @ e).real - run.eta[0][sel, 0]).max()) / ss.peak[0, 0])
    assert errs[0] < 1e-3 and errs[1] < 1e-3, errs
    r = np.hypot(run.zeta[0][sel, 0], run.eta[0][sel, 0]).max()
    assert abs(r / ss.peak[0, 0] - 1) < 1e-3


def test_time_invariant_rotor_is_todays_harmonic_response():
    """Model 1 (time-invariant in the rotating frame): the harmonic balance keeps orders 0, 1, 2 only and
    equals :func:`harmonic_response`, solved directly."""
    for case, w in (("model1", 50.0), ("model3", 200.0)):
        ss = steady_state(load_case(case), [w])
        direct = harmonic_response(load_case(case), w)
        assert ss.bandwidth == 0
        for d, node in enumerate(ss.nodes):
            got = ss.to_dict()["disks"][d]["harmonics"]
            want = direct.disk_harmonics(node)
            for g, h in zip(got, want):
                assert np.allclose(g["z"][0], h["z"][0], rtol=1e-10, atol=1e-18)
                assert np.allclose(g["y"][0], h["y"][0], rtol=1e-10, atol=1e-18)
            assert got[3]["z"][0] < 1e-12 * got[1]["z"][0]  # no 3x without anisotropic bearings


def test_unstable_speed_says_so():
    ss = steady_state(load_case("flexible3-mu03"), [90.0, 60.0])
    assert ss.stable.tolist() == [False, True] and np.isnan(ss.peak[0]).all()
    assert ss.to_dict()["steady_states"][0] == {"speed": 90.0, "stable": False, "disks": []}


def test_json_in_the_issue_format_at_one_speed(capsys):
    assert main(["response", "flexible3-mu03", "--speed", "60", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"speed", "stable", "disks"} and out["speed"] == 60.0 and out["stable"] is True
    disk = out["disks"][0]
    assert set(disk) == {"node", "peak", "harmonics"} and disk["node"] == 1
    assert [h["order"] for h in disk["harmonics"]] == [0, 1, 2, 3]
    for h in disk["harmonics"]:
        assert set(h) == {"order", "z", "y"} and len(h["z"]) == len(h["y"]) == 2 and h["z"][0] >= 0
    # the peak over a revolution is at least each order's amplitude and at most their sum
    amps = [max(h["z"][0], h["y"][0]) for h in disk["harmonics"]]
    assert max(amps) <= disk["peak"] <= sum(np.hypot(h["z"][0], h["y"][0]) for h in disk["harmonics"])


def _ross_pair(rs, kz, ky):
    n_el, length, diameter = 6, 1.0, 0.05
    E, G, rho, ecc = 211e9, 81.2e9, 7810.0, 1e-4
    disks = [(2, 15.0, 0.12, 0.07), (4, 10.0, 0.08, 0.045)]
    raw = {"gravity": 0.0, "material": {"young_modulus": E, "shear_modulus": G, "density": rho},
           "model": {"shaft": "distributed", "shear": True},
           "sections": {"s": {"shape": "circle", "diameter": diameter}},
           "elements": [{"length": length / n_el, "section": "s"} for _ in range(n_el)],
           "disks": [{"node": n, "mass": m, "polar_inertia": tp, "axial_inertia": ta,
                      "eccentricity": ecc if n == 2 else 0.0} for n, m, tp, ta in disks],
           "bearings": [{"node": n, "kind": "flexible", "stiffness_z": kz, "stiffness_y": ky} for n in (0, n_el)]}
    steel = rs.Material(name="steel_ub", rho=rho, E=E, G_s=G)
    shaft = [rs.ShaftElement(L=length / n_el, idl=0.0, odl=diameter, material=steel, shear_effects=True,
                             rotary_inertia=True, gyroscopic=True) for _ in range(n_el)]
    dks = [rs.DiskElement(n=node, m=m, Id=ta, Ip=tp) for node, m, tp, ta in disks]
    brg = [rs.BearingElement(n=n, kxx=kz, kyy=ky, cxx=0.0) for n in (0, n_el)]
    return build_rotor(validate(raw)), rs.Rotor(shaft, dks, brg), 15.0 * ecc


@pytest.mark.parametrize("kz, ky", [(2e6, 2e6), (2e6, 1e6)])
def test_round_shaft_unbalance_against_ross(kz, ky):
    """A round distributed Timoshenko shaft with two disks, on isotropic and on anisotropic bearings (the
    latter periodic in the rotating frame, where the harmonic balance works): the 1x unbalance amplitudes in
    z and y at both disks against ROSS's ``run_unbalance_response`` (measured: 1e-12)."""
    rs = pytest.importorskip("ross")
    ours, ross, unbalance = _ross_pair(rs, kz, ky)
    speeds = np.array([100.0, 250.0, 400.0])
    ss = steady_state(ours, speeds, gravity=False)
    assert ss.stable.all() and (ss.bandwidth == 1) == (kz != ky)
    resp = ross.run_unbalance_response(2, unbalance, 0.0, frequency=speeds).forced_resp
    nd = ross.number_dof
    for d, node in enumerate(ss.nodes):
        assert np.allclose(2 * np.abs(ss.z[:, d, 1]), np.abs(resp[nd * node]), rtol=5e-3)
        assert np.allclose(2 * np.abs(ss.y[:, d, 1]), np.abs(resp[nd * node + 1]), rtol=5e-3)
        assert np.all(np.abs(ss.z[:, d, 2:]) < 1e-10 * np.abs(ss.z[:, d, 1:2]))  # round shaft: 1x only


def test_results_interface_and_cli_outputs(tmp_path, capsys):
    ss = steady_state(load_case("flexible3-mu03"), np.linspace(40, 70, 4))
    ds = ss.to_xarray()
    assert ds.sizes == {"speed": 4, "disk": 1, "order": 4}
    for kind in ("bode", "polar", "orbit"):
        import matplotlib.pyplot as plt

        plt.close(ss.plot(kind=kind))
    assert main(["response", "flexible3-mu03", "--from", "40", "--to", "70", "--steps", "4", "--quiet",
                 "--out", str(tmp_path / "r.nc"), "--plot", str(tmp_path / "b.png")]) == 0
    assert (tmp_path / "r.nc").exists() and (tmp_path / "b.png").exists()
    capsys.readouterr()
    for argv, key in ((["--speed", "0"], "--speed"), (["--from", "50"], "--to"), (["--speed", "60", "--steps", "3"],
                      "--speed"), (["--speed", "60", "--kind", "bode"], "--kind"), (["--speed", "60", "--node", "5",
                      "--plot", str(tmp_path / "x.png")], "--node")):
        assert main(["response", "flexible3-mu03"] + argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and key in err[0], err


# --------------------------------------------------------------- large models: sparse balance, reduced check
LARGE = ['model.shaft="distributed"', "material.density=7800", "elements.0.divisions=11"]


def test_sparse_harmonic_balance_equals_the_hill_blocks():
    """Two routes to one balance: sparse Fourier parts of the exact phase parts against the sampled Hill blocks."""
    from anisorotor.equations import as_equations
    from anisorotor.analysis.hill import HillSystem
    from anisorotor.analysis.response import harmonic_balance

    eq = as_equations(load_case("flexible3-mu03", LARGE[:2]), "rotating")
    sh, hs = HillSystem(eq), HillSystem(eq, exact=False)
    assert sh.sparse is not None and hs.sparse is None
    for w in (40.0, 90.0):
        a, b = harmonic_balance(sh, eq.forces, w, 8), harmonic_balance(hs, eq.forces, w, 8)
        assert np.abs(a - b).max() <= 1e-10 * np.abs(b).max()


def test_reduced_stability_check_reports_its_basis_and_matches_the_full_one():
    rotor = load_case("flexible3-mu03", LARGE)
    red, full = steady_state(rotor, [60.0]), steady_state(rotor, [60.0], reduce=False)
    assert red.basis[0] > 0 and full.basis[0] == 0
    assert red.reduction_estimate[0] <= 1e-6 and np.isnan(full.reduction_estimate[0])
    assert abs(red.spectral_radius[0] - full.spectral_radius[0]) <= 1e-6
    d = red.to_dict()
    assert d["basis"] == red.basis[0] and "basis" in red.to_xarray() and "basis" not in full.to_dict()
    # the balance is reduced too (tests/test_response_reduced.py), within its estimate of the full one's
    assert d["balance_basis"] > 0 and "balance_basis" not in full.to_dict()
    assert np.abs(red.peak - full.peak).max() <= red.balance_estimate[0] * np.abs(red.rotating).max()


def test_reduce_must_be_a_flag():
    with pytest.raises(ValueError, match="^reduce: "):
        steady_state(load_case("flexible3-mu03"), [60.0], reduce="yes")
