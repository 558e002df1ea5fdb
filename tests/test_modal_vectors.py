"""The dense modal analysis's eigenvectors: numpy's eig for the eigenvalues and right vectors, the left ones
from the inverse of the right ones, against LAPACK's own pair (scipy.linalg.eig, left=True).
"""

import numpy as np
import pytest
import scipy.linalg

from anisorotor import load_case
from anisorotor.analysis import modal as modal_module
from anisorotor.analysis.modal import _modal_order, modal, time_invariant_equations


def _state_matrix(rotor, speed):
    return time_invariant_equations(rotor, speed, "modal").at_speed(speed).state_matrix(speed, 0.0)


@pytest.mark.parametrize("case, speed", [("model1", 0.0), ("model3", 100.0), ("friswell-5.9.1", 300.0),
                                         ("test-rig", 100.0), ("two-bladed", 400.0)])
def test_left_and_right_vectors_are_lapacks(case, speed):
    rotor = load_case(case)
    res, a = modal(rotor, speed), _state_matrix(rotor, speed)
    lam, vl, vr = scipy.linalg.eig(a, left=True, right=True)
    order = _modal_order(lam)
    lam, vl, vr = lam[order], vl[:, order], vr[:, order]
    scale = np.abs(lam).max()
    np.testing.assert_allclose(res.eigenvalues, lam, rtol=0, atol=1e-12 * scale)
    # left eigenvectors: l^H A = lambda l^H, unit norm, and biorthogonal to the right ones
    residual = res.left.conj().T @ a - res.eigenvalues[:, None] * res.left.conj().T
    assert np.max(np.linalg.norm(residual, axis=1)) <= 1e-13 * np.linalg.norm(a)
    np.testing.assert_allclose(np.linalg.norm(res.left, axis=0), 1.0, rtol=1e-14)
    cross = np.abs(res.left.conj().T @ res.right)
    off = cross - np.diag(np.diag(cross))
    assert np.max(off) <= 1e-9 * np.min(np.diag(cross))
    # a simple eigenvalue's vectors are LAPACK's, up to a unit factor
    simple = np.sum(np.abs(lam[:, None] - lam[None, :]) <= 1e-8 * scale, axis=0) == 1
    assert simple.any()
    for mine, lapack in ((res.left, vl), (res.right, vr)):
        overlap = np.abs(np.sum(mine.conj() * lapack, axis=0))
        np.testing.assert_allclose(overlap[simple], 1.0, rtol=0, atol=1e-9)


def test_eigenvectors_that_cannot_be_inverted_take_lapacks_left_vectors(monkeypatch):
    a = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, -1.0]])  # a Jordan block at 0: V singular

    def singular(x):
        raise np.linalg.LinAlgError("Singular matrix")

    monkeypatch.setattr(modal_module.np.linalg, "inv", singular)
    got, want = modal_module._eig(a), scipy.linalg.eig(a, left=True, right=True)
    for x, y in zip(got, want):
        np.testing.assert_array_equal(x, y)


def test_no_states_no_vectors():
    """Equations with no coordinate left: empty eigenvalues and vectors, as scipy.linalg.eig gives them."""
    lam, left, right = modal_module._eig(np.zeros((0, 0)))
    assert lam.shape == (0,) and left.shape == right.shape == (0, 0)
