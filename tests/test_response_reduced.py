"""The reduced periodic steady state (issue 29): the harmonic balance on a modal basis against the sparse balance of
the full equations, its estimate, its check on the full equations, and the refusals."""

import json

import numpy as np
import pytest

from anisorotor import Disk, FlexibleBearing, Material, Rotor, ShaftElement, load_case
from anisorotor.analysis.hill import HillSystem
from anisorotor.analysis.response import REDUCE_ACCURACY, ReducedBalance, harmonic_balance, steady_state
from anisorotor.cli import main
from anisorotor.equations import as_equations
from anisorotor.model.sections import FlattedCircle

STEEL = Material(211e9, 7810.0, 81.2e9)


def flatted(n: int, ky: float = 2e7) -> Rotor:
    """The flatted rotor of issue 29 (benchmarks/reduced_response.py) on ``n`` elements: 1.5 m, 50 mm with flats
    0.04 m apart, three 15 kg disks with eccentricity 1e-5 m, end bearings 1e7 / ``ky`` N/m and 500 N s/m, gravity."""
    els = [ShaftElement(1.5 / n, FlattedCircle(0.05, 0.04), 0.0, STEEL) for _ in range(n)]
    disks = [Disk(k * n // 4, 15.0, 0.1, 0.05, 1e-5) for k in (1, 2, 3)]
    brg = [FlexibleBearing(node, 1e7, ky, 500.0, 500.0) for node in (0, n)]
    return Rotor(els, disks, brg, model={"shaft": "distributed", "shear": True, "rotary_inertia": True})


def full_disks(rotor, speed: float, h: int) -> np.ndarray:
    """The disks' coefficients (D, 2, 2h + 1) of the sparse balance of the full equations, assembled here: the
    independent route (one sparse LU of all coordinates and harmonics)."""
    eq = as_equations(rotor, "rotating")
    hs = HillSystem(eq)
    assert hs.sparse is not None
    q = harmonic_balance(hs, eq.forces, speed, h)
    idx = [[eq.dofs.index((d.node, c)) for c in ("zeta", "eta")] for d in rotor.disks]
    return q.T[np.array(idx)]


def relative(x, ref) -> float:
    return float(np.abs(x - ref).max() / np.abs(ref).max())


def coefficients(res, s: int) -> np.ndarray:
    """Speed ``s``'s rotating-frame disk coefficients (D, 2, 2H + 1), without the zero padding."""
    h, mid = int(res.harmonics[s]), res.rotating.shape[-1] // 2
    return res.rotating[s][..., mid - h:mid + h + 1]


def test_reduced_balance_agrees_with_the_full_sparse_solve_within_its_estimate():
    """A 12-element anisotropic rotor (52 coordinates, periodic in both frames): reduced by default, on bases
    smaller than the equations, within the accuracy of the full balance at the same truncation, the estimate at
    least the actual distance at every speed, and the check on the full equations that distance where made."""
    rotor = flatted(12)
    n = as_equations(rotor, "rotating").n
    speeds = [40.0, 100.0, 330.0]
    res = steady_state(rotor, speeds)
    assert res.stable.all() and res.bandwidth == 1
    assert np.all((res.balance_basis > 0) & (res.balance_basis < n)), res.balance_basis
    checked = np.isfinite(res.balance_check)
    assert checked.any()
    for s, w in enumerate(speeds):
        err = relative(coefficients(res, s), full_disks(rotor, w, int(res.harmonics[s])))
        assert err <= REDUCE_ACCURACY and err <= res.balance_estimate[s], (w, err, res.balance_estimate[s])
        if checked[s]:
            assert abs(res.balance_check[s] - err) <= 1e-6 * err + 1e-15
    d = res.to_dict()["steady_states"][0]
    assert d["balance_basis"] == res.balance_basis[0] and d["balance_estimate"] == res.balance_estimate[0]
    ds = res.to_xarray()
    assert {"balance_basis", "balance_estimate", "balance_check"} <= set(ds.data_vars)


def test_no_reduce_is_the_full_sparse_solve():
    """Isotropic bearings (time-invariant in the rotating frame: only harmonics 0, +-1): ``reduce=False`` gives the
    sparse balance of the full equations itself, and no basis; by default the same rotor is reduced and agrees."""
    rotor = flatted(12, ky=1e7)
    speeds = [60.0, 250.0]
    full = steady_state(rotor, speeds, reduce=False)
    red = steady_state(rotor, speeds)
    assert full.bandwidth == 0 and np.all(full.balance_basis == 0) and np.isnan(full.balance_estimate).all()
    assert np.isnan(full.balance_check).all() and "balance_basis" not in full.to_dict()["steady_states"][0]
    for s, w in enumerate(speeds):
        assert np.array_equal(coefficients(full, s), full_disks(rotor, w, int(full.harmonics[s])))
    assert np.all(red.balance_basis > 0)
    for s in range(len(speeds)):
        assert relative(red.rotating[s], full.rotating[s]) <= red.balance_estimate[s]
    assert np.all(np.abs(red.peak / full.peak - 1) <= 1e-5)


def test_the_check_on_the_full_equations_climbs_where_every_basis_errs_alike(monkeypatch):
    """Every reduced basis off by one shift (the nested estimate cannot see it): the check on the full equations
    can, and the speeds climb to the full equations themselves."""
    rotor = flatted(12, ky=1e7)
    n = as_equations(rotor, "rotating").n
    plain = ReducedBalance.balance

    def shifted(self, level):
        bal = plain(self, level)
        if level != self.top and not getattr(bal, "shifted", False):
            disks = bal.disks
            bal.disks = lambda speed, h: disks(speed, h) + 1e-4 * np.abs(disks(speed, h)).max()
            bal.shifted = True
        return bal

    monkeypatch.setattr(ReducedBalance, "balance", shifted)
    res = steady_state(rotor, [60.0, 250.0])
    assert np.all(res.balance_basis == n) and np.all(res.balance_estimate == 0)
    for s, w in enumerate([60.0, 250.0]):
        assert np.array_equal(coefficients(res, s), full_disks(rotor, w, int(res.harmonics[s])))


@pytest.mark.parametrize("kw, key", [
    ({"reduce": "yes"}, "reduce"), ({"reduce": 1}, "reduce"),
    ({"accuracy": 0.0}, "accuracy"), ({"accuracy": 1.5}, "accuracy"), ({"accuracy": float("nan")}, "accuracy"),
    ({"accuracy": "1e-6"}, "accuracy"), ({"accuracy": True}, "accuracy"),
    ({"accuracy": 1e-6, "reduce": False}, "accuracy"), ({"accuracy": 1e-6}, "accuracy"),  # the last: not reduced
])
def test_bad_reduce_and_accuracy_are_refused_in_one_line(kw, key):
    with pytest.raises(ValueError, match=f"^{key}: ") as err:
        steady_state(load_case("flexible3-mu03"), [60.0], **kw)
    assert "\n" not in str(err.value)


def test_cli_reports_the_reduced_balance_and_refuses_accuracy_with_no_reduce(capsys):
    case = ["response", "flexible3-mu03", "--set", 'model.shaft="distributed"', "--set", "material.density=7800",
            "--set", "elements.0.divisions=11", "--speed", "60"]
    assert main(case + ["--json", "--accuracy", "1e-7"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["balance_basis"] > 0 and out["balance_estimate"] <= 1e-7
    assert main(case) == 0
    assert "harmonic balance reduced" in capsys.readouterr().out
    assert main(case + ["--no-reduce", "--accuracy", "1e-7"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--accuracy: " in err[0], err


def test_a_modal_space_with_loads_added_is_the_one_built_with_them():
    """The balance takes the stability check's modal space with the loads' static vectors added (no second
    eigensolution): the same bases as a space built with the loads, and the loads' static responses in their span."""
    from anisorotor.reduction.modal_space import ModalSpace

    eq = as_equations(flatted(12), "rotating")
    loads = np.column_stack([eq.forces[k] for k in ("f2", "g_c")])
    built, added = ModalSpace(eq, loads, moments=2), ModalSpace(eq).with_loads(loads, 2)
    for k in (8, 12):
        assert np.array_equal(built.basis(k), added.basis(k)) and built.size(k) > ModalSpace(eq).size(k)
        v = built.basis(k)
        static = np.linalg.solve(built.mean["K0"], loads)  # K^-1 f lies in every basis: the modes and the rest
        assert np.abs(static - v @ np.linalg.lstsq(v, static, rcond=None)[0]).max() <= 1e-8 * np.abs(static).max()
