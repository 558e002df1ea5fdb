"""The cheap per-row set-up of a chart (issue 13) computes what the plain one does.

* the dense assembly (one ``bincount`` over the triplets) against the sparse one (scipy.sparse COO
  summation), every coefficient and phase part, in both frames;
* the vectorised massless sets against their definition written out here;
* a chart's rows prepared in batches of one state size against the brute force, with rows of two
  sizes mixed;
* an override copies only its path: the case it was applied to is left as it was.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from anisorotor import load_case
from anisorotor.numerics.chart_boundaries import chart_rows
from anisorotor.equations import PeriodicError, assemble, equations
from anisorotor.equations.reduction import massless_sets
from anisorotor.cases.files import apply_override, load_raw
from anisorotor.analysis.modal import natural_frequencies
from anisorotor.numerics.scanning import growing

CASES = ["model3", "model5", "flexible3-mu03", "cracked-shaft", "test-rig", "journal-generator", "twisted6",
         "cross-coupled"]


#: a massless bearing with damping: two first-order coordinates
DAMPED_MASSLESS = ("flexible3-mu03", ["bearings.0.damping_z=300.0", "bearings.0.damping_y=400.0"])


def _rotor(case):
    rotor = load_case(*case) if isinstance(case, tuple) else load_case(case)
    return rotor.at_speed(100.0) if rotor.is_speed_dependent else rotor  # a bearing table: at one speed


@pytest.mark.parametrize("case", CASES + [DAMPED_MASSLESS])
@pytest.mark.parametrize("frame", ["rotating", "fixed"])
def test_dense_assembly_equals_the_sparse_one(case, frame):
    rotor = _rotor(case)
    dense, sparse = assemble(rotor, frame), assemble(rotor, frame, sparse=True)
    assert sorted(dense.mats) == sorted(sparse.mats)
    for key, x in dense.mats.items():
        ref = sparse.mats[key].toarray()
        scale = max(np.abs(ref).max(), 1e-300)
        assert np.abs(x - ref).max() <= 1e-14 * scale, key
    for key, f in dense.forces.items():
        np.testing.assert_allclose(f, sparse.forces[key], rtol=0, atol=1e-14 * max(np.abs(f).max(), 1e-300))


def _massless_sets_by_definition(full):
    """Massless: no mass in the row; damped: massless with any damping in its row or column; the rest static."""
    m = full.mats["M"]
    massless = [i for i in range(full.n) if not np.any(m[i] != 0.0)]
    damping = [x for k, x in full.mats.items() if k.startswith("D")]
    damped = [i for i in massless if any(np.any(x[i] != 0.0) or np.any(x[:, i] != 0.0) for x in damping)]
    static = [i for i in massless if i not in damped]
    return [i for i in range(full.n) if i not in static], static, damped


@pytest.mark.parametrize("case", CASES + [DAMPED_MASSLESS])
@pytest.mark.parametrize("frame", ["rotating", "fixed"])
def test_massless_sets_match_their_definition(case, frame):
    full = assemble(_rotor(case), frame)
    try:
        got = massless_sets(full)
    except ValueError as exc:  # massless DOFs carrying K1..K3: the definition says so too
        assert "massless DOFs carry" in str(exc)
        return
    for a, b in zip(got, _massless_sets_by_definition(full)):
        assert a.tolist() == b
    if case == DAMPED_MASSLESS:
        assert got[2].size == 2


def test_rows_of_two_sizes_prepared_in_batches_equal_the_brute_force():
    cases = [("model3", "sections.flat.anisotropy=0.2"), ("model5", None), ("model3", "sections.flat.anisotropy=0.4"),
             ("model5", None)]
    systems, speeds = [], []
    for case, override in cases:
        try:
            eq = equations(load_case(case, [override] if override else []))
        except PeriodicError:
            pytest.skip(f"{case} is periodic")
        systems.append(eq)
        speeds.append(np.linspace(0.0, 3.0, 150) * natural_frequencies(eq)[0])
    assert len({s.n for s in systems}) == 2
    rows = chart_rows(systems, speeds)
    for row, sys, sp in zip(rows, systems, speeds):
        lam = np.linalg.eigvals(sys.state_matrix(sp))
        np.testing.assert_array_equal(row.unstable, growing(lam.real.max(axis=1), np.abs(lam).max(axis=1)))


def test_an_override_leaves_the_case_it_was_applied_to_unchanged():
    _, raw = load_raw("model3")
    before = copy.deepcopy(raw)
    out = apply_override(raw, "elements.1.orientation_deg=45")
    out = apply_override(out, "sections.flat.anisotropy=0.7")
    out = apply_override(out, "damping.internal_ratio=0.01")
    assert raw == before
    assert out["elements"][1]["orientation_deg"] == 45 and out["sections"]["flat"]["anisotropy"] == 0.7
    assert out["damping"] == {"internal_ratio": 0.01} and "damping" not in raw
    assert out["elements"][0] == raw["elements"][0] and out["disks"] is raw["disks"]  # the rest is shared


@pytest.mark.parametrize("frame", ["rotating", "fixed"])
@pytest.mark.parametrize("case", ["cross-coupled", "journal-generator"])
def test_speed_assembly_is_the_assembly_at_each_speed_bit_for_bit(case, frame):
    """A tabulated rotor's equations are built at every speed a scan asks for: its other parts are placed once
    (SpeedAssembly), the tabulated bearings' terms added; every matrix, phase part and load is assemble's."""
    from anisorotor.equations.assembly import SpeedAssembly

    rotor = load_case(case)
    parts = SpeedAssembly(rotor, frame)
    lo, hi = next(b.table.range for b in rotor.bearings if getattr(b, "is_speed_dependent", False))
    for w in np.linspace(lo, hi, 5):
        fast, ref = parts(rotor.at_speed(w)), assemble(rotor.at_speed(w), frame)
        assert list(fast.mats) == list(ref.mats) and fast.dofs == ref.dofs
        for k in ref.mats:
            np.testing.assert_array_equal(fast.mats[k], ref.mats[k])
        for k in ref.forces:
            np.testing.assert_array_equal(fast.forces[k], ref.forces[k])
