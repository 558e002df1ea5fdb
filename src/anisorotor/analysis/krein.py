"""The Krein signature of an undamped rotor's multipliers: which collisions on the unit circle can open a tongue.

An undamped rotor whose damping matrix is skew (gyroscopic and Coriolis terms only) and whose stiffness is
symmetric at every phase, ``M q'' + G q' + K(phi) q = 0`` with constant ``M``, is a linear Hamiltonian
system: with ``x = (q, q')`` and

    S = [[G, M], [-M, 0]]   (A^T S + S A = 0 for A = [[0, I], [-M^-1 K, -M^-1 G]]),

its monodromy matrix is ``S``-symplectic, ``Psi^T S Psi = S``.  A multiplier on the unit circle with
eigenvector ``v`` has the Krein signature ``sign Im(v^H S v)``.  Two multipliers of the same signature that
meet on the circle pass through each other and stay on it (Krein, Gelfand and Lidskii): only a collision of
opposite signatures (a multiplier and its conjugate at +1 or -1, or a combination resonance of two modes of
opposite signature) can open a tongue.  The refinement of a Floquet scan (:mod:`anisorotor.analysis.tongues`)
therefore need not bisect where two multipliers of the same definite signature pass each other.

The signature is normalised to ``kappa = Im(v^H S v) / (2 sqrt(a^H M a  b^H M b))`` for ``v = (a, b)``: about
+-1 for a mode ``b = i omega a`` (it is ``omega a^H M a`` plus the gyroscopic term over the same scale), 0 for a
multiplier off the circle, and independent of the eigenvector's scale.
"""

from __future__ import annotations

import numpy as np

__all__ = ["KREIN_MIN", "hamiltonian_parts", "krein_form", "signatures"]

#: a normalised signature smaller than this is taken as indefinite (a collision is near)
KREIN_MIN = 1e-3
#: phases at which the equations are checked to be Hamiltonian
_PHASES = 16
#: relative size of a non-skew damping or non-symmetric stiffness part that still counts as round-off
_ROUND_OFF = 1e-12


def hamiltonian_parts(pm):
    """``(M, D0, D1)`` of phase matrices ``pm`` (sampled over a period) where the equations they come from are
    Hamiltonian at every speed: constant symmetric mass, skew damping parts, symmetric stiffness parts, no
    first-order coordinates; else None.
    """
    if pm.first_order.size or np.asarray(pm.M).ndim != 2:
        return None
    m = np.asarray(pm.M)

    def scale(x):
        return max(float(np.abs(x).max(initial=0.0)), 1e-300)

    if np.abs(m - m.T).max(initial=0.0) > _ROUND_OFF * scale(m):
        return None
    for name, sign in (("D0", -1.0), ("D1", -1.0), ("K0", 1.0), ("K1", 1.0), ("K2", 1.0)):
        x = np.asarray(getattr(pm, name))
        if np.abs(x - sign * np.swapaxes(x, -1, -2)).max(initial=0.0) > _ROUND_OFF * scale(x):
            return None
    d0, d1 = np.asarray(pm.D0), np.asarray(pm.D1)
    return m, d0.reshape(-1, *m.shape)[0], d1.reshape(-1, *m.shape)[0]


def krein_form(parts, speeds) -> np.ndarray:
    """``S`` (S, 2n, 2n) at each of ``speeds`` from :func:`hamiltonian_parts` (the damping at phase 0: ``S`` of
    the monodromy from phase 0).
    """
    m, d0, d1 = parts
    w = np.atleast_1d(np.asarray(speeds, dtype=float))
    n = m.shape[0]
    out = np.zeros((w.size, 2 * n, 2 * n))
    out[:, :n, :n] = d0 + w[:, None, None] * d1
    out[:, :n, n:] = m
    out[:, n:, :n] = -m
    return out


def signatures(psi, values, forms, mass, tol: float = 1e-8) -> np.ndarray:
    """The normalised Krein signatures (S, N) of the multipliers ``values`` (S, N), the eigenvalues of the
    monodromy matrices ``psi`` (S, N, N) in their order, with the forms ``forms`` (S, N, N) (:func:`krein_form`
    at each speed); NaN at a speed whose ``psi`` is not symplectic to ``tol`` (relative to ``|S| |Psi|^2``,
    Frobenius norms) or has a repeated multiplier (no single vector to sign).

    Examples
    --------
    An undamped oscillator of frequency 2 over the period 1: its two multipliers ``exp(+-2i)`` have opposite
    signatures, the sign of the frequency.

    >>> import scipy.linalg
    >>> m = np.eye(1)
    >>> psi = scipy.linalg.expm(np.array([[0.0, 1.0], [-4.0, 0.0]]))[None]
    >>> mu = np.linalg.eigvals(psi)
    >>> (signatures(psi, mu, krein_form((m, 0 * m, 0 * m), 0.0), m) * np.sign(mu.imag)).round(6)
    array([[1., 1.]])
    """
    psi = np.asarray(psi, dtype=float)
    values = np.asarray(values, dtype=complex)
    out = np.full(values.shape, np.nan)
    if not values.size:
        return out
    size = np.abs(forms).max(axis=(1, 2)) * np.einsum("sij,sij->s", psi, psi)
    ok = np.abs(np.swapaxes(psi, 1, 2) @ forms @ psi - forms).max(axis=(1, 2)) <= tol * size
    if not ok.any():
        return out
    lam, v = np.linalg.eig(psi[ok])
    # the eigenvectors in the order of ``values`` (the same eigenvalues, from eigvals: equal to round-off)
    order = np.argmin(np.abs(values[ok][:, :, None] - lam[:, None, :]), axis=2)
    single = np.array([np.unique(o).size == o.size for o in order])
    v = np.take_along_axis(v, order[:, None, :], axis=2)
    n = mass.shape[0]
    a, b = v[:, :n], v[:, n:]
    num = np.einsum("sij,sij->sj", v.conj(), forms[ok] @ v).imag
    ma = np.einsum("sij,sij->sj", a.conj(), mass @ a).real
    mb = np.einsum("sij,sij->sj", b.conj(), mass @ b).real
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = np.where((ma > 0) & (mb > 0), num / (2.0 * np.sqrt(ma * mb)), np.nan)
    kappa[~single] = np.nan
    out[ok] = kappa
    return out
