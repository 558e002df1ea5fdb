"""Hill's method against the monodromy matrix: two routes to the same Floquet exponents (issue 12)."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from anisorotor import Disk, FlexibleBearing, Material, Rectangle, Rotor, ShaftElement, load_case
from anisorotor.equations import time_invariant_frame
from anisorotor.analysis.floquet import floquet
from anisorotor.analysis.hill import HillSystem, hill
from anisorotor.cases.files import list_cases
from anisorotor.analysis.modal import natural_frequencies


def _exponent_error(h, f):
    """Largest |lambda_hill - lambda_floquet| (1/s), matched, modulo 2 Omega i, over the exponents whose
    multipliers the monodromy resolves (|mu| > 1e-6: a fast-decaying bearing state's log is noise)."""
    from scipy.optimize import linear_sum_assignment

    keep = np.abs(f.multipliers) > 1e-6
    lf = np.log(f.multipliers[keep].astype(complex)) / f.period
    cost = np.abs(np.expm1((h.exponents[:, None] - lf[None, :]) * f.period)) / f.period
    i, j = linear_sum_assignment(cost)
    assert len(j) == keep.sum()
    return float(cost[i, j].max())


def _periodic_cases():
    out = []
    for case in list_cases():
        frames = ["rotating", "fixed"] if time_invariant_frame(load_case(case)) is None else ["fixed"]
        # the generator on journal bearings: about 10 s a frame (dense Hill, 2112 states), marked slow to go first
        marks = [pytest.mark.slow] if case == "journal-generator" else []
        out += [pytest.param(case, fr, marks=marks) for fr in frames]
    return out


#: issue 12 recorded a discrepancy on the generator on journal bearings (rotating frame, 340 rad/s): the
#: monodromy on the 6889 steps of the fastest mode's rule differed from Hill by 1.5e-6 1/s on exponents with
#: |mu| 0.2-0.5 (round-off accumulated over many steps of a stiff system); with the steps chosen from the
#: accuracy (2048) it agrees.  friswell-5.9.1 (stiff, its grid of GiBs) now takes 16 steps in the fixed frame.


@pytest.mark.parametrize("case, frame", _periodic_cases())
def test_hill_equals_floquet_on_every_builtin_periodic_case(case, frame):
    rotor = load_case(case)
    if rotor.is_speed_dependent:  # a bearing table: a speed inside it (it need not reach speed 0)
        lo, hi = next(b.table.range for b in rotor.bearings if getattr(b, "is_speed_dependent", False))
        speed = 0.5 * (lo + hi) + 0.1 * (hi - lo)
    else:
        speed = 1.02 * natural_frequencies(rotor)[0]  # inside the first unstable area of Fig. 2.18a's shafts
    h = hill(rotor, speed, frame=frame)
    # the monodromy under its error control (steps doubled until the halving estimate meets 1e-9): its
    # step rule alone misses that with a periodic mass matrix (the two-bladed disk in the fixed frame)
    f = floquet(rotor, speed, frame=frame, accuracy=1e-9)
    assert h.exponents.size == f.multipliers.size
    assert h.truncation_change < 1e-8 and h.truncation >= 4
    assert _exponent_error(h, f) < 1e-6
    assert abs(h.spectral_radius - f.spectral_radius) < 1e-8 and h.classification == f.classification


@settings(max_examples=8, deadline=None)
@given(mu_w=st.floats(0.05, 0.6), beta=st.floats(0.0, np.pi / 2), kz=st.floats(5e3, 5e4),
       ratio=st.floats(0.3, 0.95), damping=st.sampled_from([0.0, 20.0]), mass=st.sampled_from([0.0, 0.5]),
       x=st.floats(0.4, 2.5))
def test_hill_equals_floquet_on_random_periodic_rotors(mu_w, beta, kz, ratio, damping, mass, x):
    """Random asymmetric shafts on random anisotropic bearings, massless or with mass, undamped or damped
    (damped massless bearings: first-order states and a singular Hill mass matrix), at a random speed."""
    sec = Rectangle.from_anisotropy(0.008, mu_w)
    mat = Material(2.1e11)
    rotor = Rotor([ShaftElement(0.25, sec, 0.0, mat), ShaftElement(0.25, sec, beta, mat)],
                  [Disk(1, 1.0, 2.0e-3, 1.0e-3)],
                  [FlexibleBearing(0, kz, ratio * kz, damping, damping, mass),
                   FlexibleBearing(2, kz, ratio * kz, damping, damping, mass)])
    speed = x * natural_frequencies(rotor)[0]
    h = hill(rotor, speed)
    f = floquet(rotor, speed, accuracy=1e-10, check=False)
    assert h.truncation_change < 1e-8
    assert _exponent_error(h, f) < 1e-6, (h.truncation, h.exponents)


def test_block_tridiagonal_where_the_parts_are_affine():
    """An asymmetric shaft in the fixed frame is affine in cos 2phi, sin 2phi: one harmonic each side."""
    assert HillSystem(load_case("model3"), "fixed").bandwidth == 1
    assert HillSystem(load_case("flexible3-mu03")).bandwidth > 1  # condensed phase by phase: rational


def test_sparse_shift_invert_finds_the_exponents_near_a_shift():
    rotor = load_case("flexible3-mu03")
    w = natural_frequencies(rotor)[0]
    dense = hill(rotor, w, truncation=16)
    target = dense.exponents[0]  # the unstable one
    sp = hill(rotor, w, truncation=16, solver="sparse", shifts=[target + 0.5], k=4)
    assert np.min(np.abs(sp.exponents - target)) < 1e-8


def test_result_interface_and_errors(tmp_path):
    h = hill(load_case("model3"), 120.0, frame="fixed")
    d = h.to_dict()
    assert d["method"] == "hill" and d["truncation"] == h.truncation and len(d["exponents"]) == 8
    ds = h.to_xarray()
    assert ds.attrs["truncation"] == h.truncation and ds.sizes["exponent"] == 8
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="speed"):
            hill(load_case("model3"), bad, frame="fixed")
    with pytest.raises(ValueError, match="shifts"):
        hill(load_case("model3"), 100.0, frame="fixed", solver="sparse")


@pytest.mark.parametrize("case", ["flexible3-mu03", "two-bladed"])
def test_real_harmonic_coordinates_keep_the_complex_pencils_eigenvalues(case):
    """The dense solver takes the Hill pencil in the real coordinates of cos / sin (a third of the complex
    eigensolver's time): every eigenvalue, and every central-harmonic weight, as the complex pencil's own by
    complex LAPACK (the rotor on massless bearings, and the two-bladed disk with a periodic mass matrix)."""
    import scipy.linalg
    from scipy.optimize import linear_sum_assignment

    hs = HillSystem(load_case(case), "fixed")
    speed, n = 1.1 * natural_frequencies(load_case(case))[0], 6
    lam, wts = hs.eigen(speed, n)
    a, b = hs.matrices(speed, n)
    assert np.iscomplexobj(a) and np.abs(a.imag).max() > 0  # the pencil as assembled is complex
    ref, vec = scipy.linalg.eig(a, b)
    ok = np.isfinite(ref)
    ref, vec = ref[ok], vec[:, ok]
    q = vec[: hs.n * (2 * n + 1)].reshape(2 * n + 1, hs.n, -1)
    energy = np.sum(np.abs(q) ** 2, axis=1)
    ref_w = energy / energy.sum(axis=0)
    assert lam.size == ref.size
    i, j = linear_sum_assignment(np.abs(lam[:, None] - ref[None, :]))
    scale = np.abs(ref).max()
    assert np.abs(lam[i] - ref[j]).max() <= 1e-10 * scale
    simple = np.min(np.abs(ref[:, None] - ref[None, :]) + np.eye(ref.size) * scale, axis=1)[j] > 1e-6 * scale
    np.testing.assert_allclose(wts[:, i][:, simple], ref_w[:, j][:, simple], atol=1e-8)


def test_exponent_change_takes_a_stiff_far_copy_as_infinitely_far():
    """A stiff exponent (Re -1e5, the journal generator's bearing mode) against copies it cannot reach: its
    multiplier ratios overflow to inf in a whole row, which the matching refused ("cost matrix is infeasible",
    scipy's words, from ``hill`` on journal-generator at 100 rad/s); the change is infinite instead."""
    from anisorotor.analysis.hill import _exponent_change

    period = np.pi / 100.0
    near = np.array([-1.0 + 50j, -1.0 - 50j])
    assert _exponent_change(near, near + 1e-9, period) < 1e-8
    far = np.array([-1.0 + 50j, 1e5 + 0j])
    assert _exponent_change(far, np.array([-1.0 + 50j, -1e5 + 0j]), period) == np.inf


# ---------------------------------------------------------------- the dominant multiplier's shape
def _parallel(a, b):
    """The modal assurance criterion of two complex vectors, the larger of b's and conj(b)'s: a conjugate pair's
    multipliers have one modulus, and either may come first."""
    def mac(u, v):
        return abs(np.vdot(u, v)) ** 2 / (np.vdot(u, u).real * np.vdot(v, v).real)

    return max(mac(a, b), mac(a, np.conj(b)))


@pytest.mark.parametrize("speed", [60.0, 140.0])
def test_dominant_shape_is_the_monodromys_eigenvector_and_hills_solution(speed):
    """A damped flexible-bearing rotor at stable speeds: the Floquet result's dominant shape is an eigenvector of its
    monodromy matrix for its first multiplier; Hill's, built from its eigenvector's harmonics at t = 0, is the same
    state (parallel to it) with the same multiplier and whirl; both are in the results' JSON."""
    import json

    rotor = load_case("flexible3-mu03", ["damping.external_ratio=0.05"])
    f, h = floquet(rotor, speed), hill(rotor, speed)
    assert f.classification == h.classification == "stable"
    a, b = f.dominant, h.dominant
    # the multiplier of largest modulus itself (Python's abs and numpy's may part by an ulp: compare the element)
    assert a.multiplier == f.multipliers[0] and b.multiplier == h.multipliers[int(np.argmax(np.abs(h.multipliers)))]
    assert np.linalg.norm(f.monodromy @ a.vector - a.multiplier * a.vector) < 1e-10 * np.linalg.norm(a.vector)
    assert abs(abs(a.multiplier) - abs(b.multiplier)) < 1e-8
    assert _parallel(a.vector, b.vector) > 1 - 1e-8
    assert a.whirl == b.whirl and a.whirl in ("forward", "backward")
    for res, shape in ((f, a), (h, b)):  # the Dataset (NetCDF, the app's downloads) carries the shape too
        ds = res.to_xarray()
        np.testing.assert_array_equal(ds["dominant_zeta_real"] + 1j * ds["dominant_zeta_imag"], shape.zeta)
        np.testing.assert_array_equal(ds["dominant_eta_real"] + 1j * ds["dominant_eta_imag"], shape.eta)
        assert ds["node"].values.tolist() == list(shape.nodes) and ds.attrs["dominant_whirl"] == shape.whirl
    assert a.nodes.tolist() == b.nodes.tolist() == [0, 1, 2]
    np.testing.assert_allclose(a.positions, rotor.node_positions)
    assert np.abs(np.concatenate([a.zeta, a.eta])).max() > 0
    for res in (f, h):
        d = json.loads(json.dumps(res.to_dict()))["dominant"]
        assert d["whirl"] == res.dominant.whirl and len(d["zeta"]) == 3
        assert d["multiplier"] == [res.dominant.multiplier.real, res.dominant.multiplier.imag]


def test_dominant_whirl_of_a_time_invariant_rotor_is_the_modal_whirl():
    """Model 3 (anisotropic shaft, time-invariant in the rotating frame), damped: the monodromy matrix is exp(A T),
    its dominant multiplier exp(lambda T) of the least damped mode, and the whirl read from the solution's velocity
    is the one the modal analysis reads from that mode's eigenvector."""
    from anisorotor import modal

    rotor = load_case("model3", ["damping.external_ratio=0.02"])
    for speed in (50.0, 150.0, 250.0):
        m = modal(rotor, speed, frame="rotating")
        i = m.pairs[int(np.argmax(m.eigenvalues.real[m.pairs]))]
        f = floquet(rotor, speed, frame="rotating")
        assert abs(abs(f.dominant.multiplier) - np.exp(m.eigenvalues[i].real * f.period)) < 1e-8
        assert f.dominant.whirl == ("forward" if m.whirl[i] > 0 else "backward")
        assert hill(rotor, speed, frame="rotating").dominant.whirl == f.dominant.whirl
