"""The shape of the dominant Floquet multiplier: the solution that decides the stability, drawn as a mode shape.

A periodic rotor's solutions ``x(t) = Phi(t) x(0)`` of the state ``x = (q_m, q_m', q_d)`` (Eq. 2.137) that repeat
themselves times a multiplier over a period start from an eigenvector of the monodromy matrix,
``Psi(T) x(0) = mu x(0)`` (Eq. 2.141); Hill's method gives the same solution as harmonics,
``q(t) = e^(lambda t) sum_j q_j e^(i j w t)``, whose state at ``t = 0`` is ``q(0) = sum_j q_j`` and
``q'(0) = sum_j (lambda + i j w) q_j``.  :class:`DominantShape` is that state for the multiplier of largest
modulus (:func:`from_monodromy`, :func:`from_harmonics`), with its displacements at every node in both planes
(the coordinates expanded to every node at phase 0, as :meth:`~anisorotor.analysis.modal.ModalResult.shape`
expands a mode), scaled so that the largest of them is 1.

Whirl.  A Floquet exponent's frequency is defined only modulo ``2 pi / T``, so the sense of ``e^(i Im(lambda) t)``
cannot say which way the solution turns.  Its velocity can: at ``t = 0`` a node's real motion
``Re(c x(t))`` turns at the rate ``zeta eta' - eta zeta'``, whose mean over the phase of ``c`` is
``Re(zeta conj(eta') - eta conj(zeta')) / 2``, the same for ``x`` and ``conj(x)``.  Summed over the nodes' translational
pairs it is positive for a forward whirl (with the shaft's rotation, in the frame of the equations), negative for
a backward one, and zero (within :data:`WHIRL_TOL` of its scale) for a solution that does not turn (a standing,
planar one): the whirl is then undefined (None).  The velocity is ``x'(0) = A(0) x(0)``, taken to every node with
the map ``E(phi)`` from the coordinates (a modal basis, massless parts condensed): ``q_all' = E q' + Omega
dE/dphi q``, the second term where massless bearings are condensed phase by phase.  For a time-invariant mode
(``x' = lambda x``) the sign is that of ``Im(lambda) Im(zeta conj(eta))``, the whirl
:class:`~anisorotor.analysis.modal.ModalResult` reads from its eigenvectors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from anisorotor.analysis.modal import node_planes

__all__ = ["DominantShape", "from_monodromy", "from_harmonics", "with_dominant", "WHIRL_TOL", "SAME_MULTIPLIER",
           "PHASE_STEP"]

#: the whirl is undefined where the mean turning rate is below this fraction of its scale (module notes)
WHIRL_TOL = 1e-8
#: an eigenvalue of the monodromy matrix is the reported multiplier within this (relative to max(1, |mu|))
SAME_MULTIPLIER = 1e-6


@dataclass
class DominantShape:
    """The Floquet solution of the dominant multiplier at ``t = 0`` (phase 0), as a mode shape (module notes).

    Attributes
    ----------
    multiplier : complex
        The multiplier mu of largest modulus (the first of the result's ``multipliers``).
    vector : ndarray (N,)
        Its state ``x(0) = (q_m, q_m', q_d)`` in the coordinates integrated (those of the result's monodromy
        matrix; Hill: of its equations), scaled so that the largest of ``zeta`` and ``eta`` is 1.
    nodes : ndarray (K,)
        Every node, ascending.
    zeta, eta : ndarray (K,)
        Complex displacements of each node in the two planes (the frame of the equations).
    whirl : str or None
        ``"forward"`` or ``"backward"`` (in the frame of the equations), None where the solution does not turn.
    positions : ndarray (K,) or None
        Axial position of each of ``nodes`` (m) where the analysis had a rotor.
    """

    multiplier: complex
    vector: np.ndarray
    nodes: np.ndarray
    zeta: np.ndarray
    eta: np.ndarray
    whirl: str | None
    positions: np.ndarray | None = None

    def xarray_parts(self) -> tuple[dict, dict, dict]:
        """``(variables, coordinates, attributes)`` for a result's Dataset (``to_xarray``): the displacements of
        both planes, real and imaginary parts, on a ``node`` dimension, the positions where known, and the
        multiplier and whirl as attributes (``"undefined"`` where the solution does not turn).
        """
        variables: dict[str, tuple] = {
            f"dominant_{plane}_{part}": ("node", getattr(np.asarray(getattr(self, plane)), part))
            for plane in ("zeta", "eta") for part in ("real", "imag")}
        if self.positions is not None:
            variables["dominant_position"] = ("node", np.asarray(self.positions, dtype=float), {"units": "m"})
        attrs = {"dominant_multiplier_real": float(self.multiplier.real),
                 "dominant_multiplier_imag": float(self.multiplier.imag),
                 "dominant_whirl": self.whirl or "undefined"}
        return variables, {"node": np.asarray(self.nodes)}, attrs

    def to_dict(self) -> dict:
        """Plain data: complex numbers as ``[re, im]``."""
        def pairs(a):
            return [[float(x.real), float(x.imag)] for x in np.asarray(a, dtype=complex)]

        return {"multiplier": [float(self.multiplier.real), float(self.multiplier.imag)],
                "vector": pairs(self.vector), "nodes": [int(n) for n in self.nodes],
                "zeta": pairs(self.zeta), "eta": pairs(self.eta), "whirl": self.whirl,
                "positions": None if self.positions is None else [float(x) for x in self.positions]}


def _turning(dofs, q, qdot):
    """(mean turning rate, its scale) summed over the translational pairs among ``dofs``; None without any."""
    index = {d: i for i, d in enumerate(dofs)}
    iz = [i for i, (node, name) in enumerate(dofs) if name == "zeta" and (node, "eta") in index]
    if not iz:
        return None
    ie = [index[(dofs[i][0], "eta")] for i in iz]
    z, e, zd, ed = q[iz], q[ie], qdot[iz], qdot[ie]
    rate = float(np.sum((z * np.conj(ed) - e * np.conj(zd)).real))
    scale = float(np.sum(np.abs(z) * np.abs(ed) + np.abs(e) * np.abs(zd)))
    return rate, scale


#: the phase step (rad) of the central difference that gives the rate of change of the map to every node
PHASE_STEP = 1e-6


def _expand_rate(eq) -> np.ndarray:
    """d(expand)/d(phi) at phase 0: the map from the coordinates to every node turns with the phase where massless
    parts are condensed phase by phase (zero where it does not vary); a central difference of :data:`PHASE_STEP`.
    """
    e = eq.at_phase(np.array([PHASE_STEP, -PHASE_STEP])).expand
    return (e[0] - e[1]) / (2.0 * PHASE_STEP)


def _shape(eq, speed: float, mu: complex, x: np.ndarray, positions) -> DominantShape:
    """The :class:`DominantShape` of the state ``x`` (at phase 0) of the equations ``eq`` at ``speed``: every node's
    displacements and velocities, ``q_all = E q`` and ``q_all' = E q' + Omega E_phi q`` (``E`` the map to every node).
    """
    pm = eq.at_phase(np.array([0.0]))
    expand, labels = pm.expand[0], list(pm.all_dofs or pm.dofs)
    _, zeta, eta = node_planes(expand @ pm.displacements(x), labels)
    amp = np.concatenate([zeta, eta])
    big = amp[int(np.argmax(np.abs(amp)))] if amp.size else 0.0
    x = x / (big if big != 0 else 1.0)
    q = pm.displacements(x)
    q_all = expand @ q
    qdot_all = expand @ pm.displacements(pm.state_matrix(float(speed))[0] @ x) + float(speed) * _expand_rate(eq) @ q
    turn = _turning(labels, q_all, qdot_all)
    whirl = None
    if turn is not None and abs(turn[0]) > WHIRL_TOL * turn[1]:
        whirl = "forward" if turn[0] > 0 else "backward"
    nodes, zeta, eta = node_planes(q_all, labels)
    if positions is not None:  # the rotor's node positions, by node number (as ModalResult.positions)
        positions = np.asarray(positions, dtype=float)
        positions = positions[nodes] if nodes.size and nodes.max() < positions.size else None
    return DominantShape(complex(mu), x, nodes, zeta, eta, whirl, positions)


def with_dominant(ds, shape: DominantShape | None):
    """The Dataset ``ds`` of a Floquet or Hill result with its dominant shape's variables and attributes
    (:meth:`DominantShape.xarray_parts`); as it is where there is none.
    """
    if shape is None:
        return ds
    variables, coords, attrs = shape.xarray_parts()
    return ds.assign_coords(coords).assign(variables).assign_attrs(attrs)


def from_monodromy(eq, speed: float, psi: np.ndarray, mu: complex, positions=None) -> DominantShape | None:
    """The shape of the multiplier ``mu`` of the monodromy matrix ``psi`` of the equations ``eq`` at ``speed``:
    the eigenvector of ``psi``'s eigenvalue nearest ``mu``; None where none is within :data:`SAME_MULTIPLIER`
    (a reduction's left-out mode, whose multiplier is an estimate of its own).
    """
    if psi.shape[0] != eq.at_phase(np.array([0.0])).n_state:
        return None
    w, v = np.linalg.eig(psi)
    j = int(np.argmin(np.abs(w - mu)))
    if abs(w[j] - mu) > SAME_MULTIPLIER * max(1.0, abs(mu)):
        return None
    return _shape(eq, speed, mu, v[:, j], positions)


def from_harmonics(eq, speed: float, exponent: complex, mu: complex, q: np.ndarray, w: float,
                   positions=None) -> DominantShape:
    """The shape of Hill's exponent ``exponent`` (multiplier ``mu``) of the equations ``eq`` at ``speed`` from its
    eigenvector's harmonics ``q`` (2N + 1, n), ``j = -N..N`` of the fundamental frequency ``w`` (rad/s).
    """
    pm = eq.at_phase(np.array([0.0]))
    n_harm = q.shape[0] // 2
    j = np.arange(-n_harm, n_harm + 1)
    q0 = q.sum(axis=0)
    v0 = ((exponent + 1j * j * w)[:, None] * q).sum(axis=0)
    fo = pm.first_order
    m = np.setdiff1d(np.arange(pm.n), fo)
    return _shape(eq, speed, mu, np.concatenate([q0[m], v0[m], q0[fo]]), positions)
