"""The two frames and the exact change of coordinates between them (Eq. 2.4, Table 1.1).

Per node the coordinates come in pairs that turn together: ``(zeta, eta)`` and
``(phi_zeta, phi_eta)`` in the rotating frame, ``(z, y)`` and ``(phi_z, phi_y)``
in the fixed frame.  With ``T(phi)`` the block rotation of every pair,

    x = T(phi) q,   z = zeta cos phi - eta sin phi,   y = zeta sin phi + eta cos phi   (Eq. 2.4)

and ``T' = Omega T S`` (``S`` the pairwise :data:`~anisorotor.model.elements.SKEW`).
Substituting into ``M q'' + D q' + C q = p`` and multiplying by ``T`` gives the
fixed-frame equations of a part written in the rotating frame, and the other
way round for a part written in the fixed frame (a bearing, external damping).
With the speed polynomials ``D = D0 + Omega D1``, ``C = K0 + Omega K1 + Omega^2 K2
+ alpha K3`` (``s = -1`` rotating -> fixed, ``s = +1`` fixed -> rotating, ``X~ =
T X T^T`` resp. ``T^T X T``):

    M~,  D0~,  D1 + 2 s M S,  K0~,  K1 + s D0 S,  K2 + s D1 S - M,  K3 + s M S

every one turned as ``X~``.  A matrix built of 2 x 2 blocks turned this way has
harmonics 0 and 2 in ``phi`` only, so it is exactly ``X + Xc2 cos 2phi + Xs2 sin 2phi``;
the three parts are read off ``phi = 0, pi/4, pi/2``.  This one function is how
every part reaches either frame: a disk's fixed-frame gyroscopic moment
``-Theta_p Omega S``, a bearing's rotating-frame ``Omega D_f S`` and the
``cos 2phi`` terms of Eqs. 2.104-2.108 all come out of it.
"""

from __future__ import annotations

import numpy as np

from anisorotor.equations import phase
from anisorotor.equations.system import absmax

__all__ = ["FRAMES", "check_frame", "rotation", "pair_skew", "to_frame", "clean_phase_parts", "PHASE_TOL",
           "fixed_frame_harmonics"]

FRAMES = ("rotating", "fixed")
#: phase parts below this fraction of a matrix's largest entry are round-off (a round shaft turned by phi)
PHASE_TOL = 1e-12
_PAIR = {"zeta": "eta", "phi_zeta": "phi_eta", "pedestal_zeta": "pedestal_eta"}


def check_frame(frame: str) -> str:
    """``frame`` if it is one of :data:`FRAMES`, else a ``ValueError`` naming the key."""
    if frame not in FRAMES:
        raise ValueError(f"frame: must be 'rotating' or 'fixed', got {frame!r}")
    return frame


def rotation(dofs: list, phases) -> np.ndarray:
    """T(phi) (P, n, n) on coordinates labelled ``(node, name)``: fixed = T rotating (Eq. 2.4).

    Examples
    --------
    >>> t = rotation([(0, "zeta"), (0, "eta")], [np.pi / 2])
    >>> t[0].round(12).tolist()
    [[0.0, -1.0], [1.0, 0.0]]
    """
    phases = np.atleast_1d(np.asarray(phases, dtype=float)).ravel()
    n = len(dofs)
    t = np.zeros((phases.size, n, n))
    c, s = np.cos(phases), np.sin(phases)
    index = {d: i for i, d in enumerate(dofs)}
    for i, (node, name) in enumerate(dofs):
        if name in _PAIR:
            j = index.get((node, _PAIR[name]))
            if j is None:
                raise ValueError(f"frame transformation: node {node} keeps {name} but not {_PAIR[name]}")
            t[:, i, i], t[:, i, j] = c, -s
            t[:, j, i], t[:, j, j] = s, c
        elif name not in _PAIR.values():
            raise ValueError(f"frame transformation: coordinate {name!r} of node {node} is not a turning pair "
                             "(modal coordinates cannot change frame; change the frame before reducing)")
    return t


def pair_skew(dofs: list) -> np.ndarray:
    """S: the pairwise SKEW, T(pi/2) exactly."""
    return _exact(rotation(dofs, [np.pi / 2])[0])


def _exact(x: np.ndarray) -> np.ndarray:
    return np.where(np.abs(x) < 1e-15, 0.0, np.round(x))


def _speed_terms(mats: dict, sign: float, s: np.ndarray) -> dict:
    """The speed-polynomial coefficients of the other frame, before turning (module notes): for
    each key the list of the matrices that add up to it.
    """
    n = s.shape[0]
    z = np.zeros((n, n))
    m, d0, d1 = mats.get("M", z), mats.get("D0", z), mats.get("D1", z)
    return {"M": [m], "D0": [d0], "D1": [d1, 2.0 * sign * m @ s], "K0": [mats.get("K0", z)],
            "K1": [mats.get("K1", z), sign * d0 @ s], "K2": [mats.get("K2", z), sign * d1 @ s, -m],
            "K3": [mats.get("K3", z), sign * m @ s]}


def to_frame(mats: dict, dofs: list, source: str, target: str) -> dict:
    """The coefficient matrices of a part (or of damping) written in ``source``, in ``target``.

    ``mats`` hold constant matrices (``M, D0, D1, K0..K3``, missing ones zero) on
    the coordinates ``dofs``, and a stiffness may have phase parts of its own (a
    breathing crack, :mod:`~anisorotor.equations.phase`); the result has every
    coefficient and, where the frames differ, its ``cos 2phi`` and ``sin 2phi``
    parts (keys ``Xc2``, ``Xs2``; products with the part's own phase parts for
    those), with round-off parts removed (:func:`clean_phase_parts`).

    Examples
    --------
    A disk's rotating-frame terms (Eq. 2.75) become the fixed frame's
    ``Theta_a I``, ``-Theta_p Omega S`` and ``-Theta_p alpha S`` and nothing else:

    >>> from anisorotor.model.elements import Disk
    >>> dofs = [(0, "zeta"), (0, "eta"), (0, "phi_zeta"), (0, "phi_eta")]
    >>> fx = to_frame(Disk(0, 1.0, 2e-3, 1e-3).matrices(), dofs, "rotating", "fixed")
    >>> fx["D1"][2:, 2:].round(12).tolist(), bool(np.allclose(fx["K2"], 0.0))
    ([[0.0, 0.002], [-0.002, 0.0]], True)
    """
    check_frame(source)
    check_frame(target)
    if source == target:
        return {k: np.asarray(v, dtype=float) for k, v in mats.items()}
    sign = -1.0 if source == "rotating" else 1.0
    own = {k: v for k, v in mats.items() if k not in phase.BASES}
    terms = _speed_terms({k: v for k, v in mats.items() if k in phase.BASES}, sign, pair_skew(dofs))
    t = rotation(dofs, [0.0, np.pi / 4, np.pi / 2])
    left, right = (t, np.swapaxes(t, -1, -2)) if source == "rotating" else (np.swapaxes(t, -1, -2), t)

    def turned(parts):
        """The mean, cos 2phi and sin 2phi parts of T X T^T, round-off against ``parts`` removed."""
        y = left @ sum(parts) @ right
        mean = 0.5 * (y[0] + y[2])
        scale = max(float(np.max(np.abs(x), initial=0.0)) for x in parts)
        # what cancels to round-off against the terms it came from is zero (a disk's Coriolis and
        # centrifugal terms in the fixed frame, a round part's phase parts)
        return [np.where(np.abs(v) <= PHASE_TOL * scale, 0.0, v) for v in (mean, 0.5 * (y[0] - y[2]), y[1] - mean)]

    out = {}
    for k, parts in terms.items():
        if not any(np.any(x) for x in parts):  # nothing to turn (a part without mass, say): zero, no phase parts
            out[k] = np.zeros_like(parts[0], dtype=float)
            continue
        for sfx, v in zip(("", "c2", "s2"), turned(parts)):
            out[k + sfx] = v
    for name, x in own.items():  # the part's own phase parts: products with the turn's harmonics
        base = phase.parse(name)[0]
        if base[0] != "K":
            raise ValueError(f"frame change: only stiffness may vary with the phase in a part's own frame, not {base}")
        for sfx, v in zip(("", "c2", "s2"), turned([np.asarray(x, dtype=float)])):
            for coef, out_sfx in phase.product(name[len(base):], sfx):
                out[base + out_sfx] = out.get(base + out_sfx, 0.0) + coef * v
    return clean_phase_parts(out)


def clean_phase_parts(mats: dict) -> dict:
    """Zero the phase parts that are round-off against their coefficient and its other phase parts
    (dense or scipy.sparse matrices), and drop a coefficient's phase parts when all of them are zero.
    """
    for base in phase.BASES:
        if base not in mats:
            continue
        names = phase.parts(mats, base)
        if not names:
            continue
        scale = max([absmax(mats[base])] + [absmax(mats[k]) for k in names] + [1e-300])
        for k in names:
            if absmax(mats[k]) <= PHASE_TOL * scale:
                mats[k] = mats[k] * 0.0
        if all(absmax(mats[k]) == 0.0 for k in names):
            for k in names:
                del mats[k]
    return mats


def fixed_frame_harmonics(zeta, eta, orders: int):
    """Fixed-frame harmonics of a node's periodic motion given in the rotating frame (Eq. 2.4).

    Parameters
    ----------
    zeta, eta : ndarray (..., 2H + 1) complex
        Fourier coefficients of ``e^(i m phi)``, ``m = -H..H``, of the rotating-frame
        displacements (real signals: the coefficient of ``-m`` is the conjugate of ``m``'s).
    orders : int
        Highest fixed-frame order ``p`` wanted.

    Returns
    -------
    z, y : ndarray (..., orders + 1) complex
        Coefficients of ``e^(i p phi)``, ``p = 0..orders``: ``z = sum_p Re(c_p e^(i p phi)) (2 - delta_p0)``,
        so that the one-sided amplitude of order ``p >= 1`` is ``2 |c_p|`` and its phase ``arg c_p``
        (``z = A cos(p phi + theta)``); order 0 is the static value ``c_0`` (real).

    Notes
    -----
    ``z + i y = (zeta + i eta) e^(i phi)`` (Eq. 2.4), so with ``R_m = zeta_m + i eta_m`` the fixed-frame
    order ``p`` collects ``R_(p-1)`` (forward) and ``conj(R_(-p-1))`` (backward):
    ``z_p = (R_(p-1) + conj(R_(-p-1))) / 2``, ``y_p = (R_(p-1) - conj(R_(-p-1))) / (2 i)``.

    Examples
    --------
    A constant rotating-frame offset (an unbalance response) whirls forward at order 1:

    >>> import numpy as np
    >>> z, y = fixed_frame_harmonics(np.array([0, 1e-5, 0]), np.array([0, 0, 0]), 2)
    >>> np.round(2 * np.abs(z) * 1e5, 12).tolist(), np.round(np.angle(y[1]), 6)
    ([0.0, 1.0, 0.0], np.float64(-1.570796))
    """
    zeta, eta = np.asarray(zeta, dtype=complex), np.asarray(eta, dtype=complex)
    h = (zeta.shape[-1] - 1) // 2
    r = zeta + 1j * eta

    def at(m):
        ok = (m >= -h) & (m <= h)
        return np.where(ok, r[..., np.clip(m + h, 0, 2 * h)], 0.0)

    p = np.arange(orders + 1)
    fwd, bwd = at(p - 1), np.conj(at(-p - 1))
    return 0.5 * (fwd + bwd), (fwd - bwd) / 2j
