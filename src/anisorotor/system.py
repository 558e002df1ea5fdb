"""Equations of motion of an assembled rotor as speed polynomials (Eqs. 2.77, 3.21).

``M q'' + D q' + C q = p`` with, in the rotating frame,

* ``D = D0 + Omega D1``
* ``C = K0 + Omega K1 + Omega^2 K2 + alpha K3``   (alpha = dOmega/dt)
* ``p = Omega^2 f2 + alpha f3 + Omega f1 + g_c cos(phi) + g_s sin(phi)``

Anisotropic bearings add parts that vary with the phase ``2 phi`` (Eqs.
2.104-2.108): every coefficient ``X`` may have ``X + Xc cos 2phi + Xs sin 2phi``.
A system whose phase parts are all zero is time-invariant.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

__all__ = ["LinearSystem", "COEFFICIENTS", "PHASE_KEYS"]

COEFFICIENTS = ("M", "D0", "D1", "K0", "K1", "K2", "K3")
PHASE_KEYS = ("D0", "K0", "K1")  # the coefficients that anisotropic bearings make periodic
FORCES = ("f2", "f3", "f1", "g_c", "g_s")


@dataclass
class LinearSystem:
    """Coefficient matrices of the equations of motion, with DOF labels.

    Attributes
    ----------
    mats : dict
        ``M, D0, D1, K0, K1, K2, K3`` (n x n) and, for periodic systems,
        ``D0c, D0s, K0c, K0s, K1c, K1s`` (cos 2phi and sin 2phi parts).
    forces : dict
        ``f2, f3, f1, g_c, g_s`` (n,): unbalance (Omega^2, dOmega/dt), external
        damping of the unbalance (Omega) and gravity (cos phi, sin phi).
    dofs : list of (node, name)
        What each coordinate is.
    expand : ndarray (n_all, n)
        Map from these coordinates to all unconstrained node DOFs (static
        condensation's record, Eq. 2.118), or ``None`` for the identity.
    frame : str
        ``"rotating"`` or ``"fixed"``.
    """

    mats: dict
    forces: dict
    dofs: list
    expand: np.ndarray | None = None
    frame: str = "rotating"
    all_dofs: list = field(default_factory=list)

    @property
    def n(self) -> int:
        return self.mats["M"].shape[0]

    @property
    def is_periodic(self) -> bool:
        return any(k + s in self.mats and np.any(self.mats[k + s]) for k in PHASE_KEYS for s in "cs")

    def _part(self, key, phase):
        x = self.mats[key]
        if key in PHASE_KEYS and (key + "c") in self.mats:
            c, s = np.cos(2.0 * np.asarray(phase))[..., None, None], np.sin(2.0 * np.asarray(phase))[..., None, None]
            x = x + c * self.mats[key + "c"] + s * self.mats[key + "s"]
        return x

    def damping(self, speed, phase=0.0):
        """D(Omega) = D0 + Omega D1 (broadcast over ``speed``: matrix axes last)."""
        w = np.asarray(speed, dtype=float)[..., None, None]
        return self._part("D0", phase) + w * self.mats["D1"]

    def stiffness(self, speed, accel=0.0, phase=0.0):
        """C(Omega, alpha) = K0 + Omega K1 + Omega^2 K2 + alpha K3 (broadcast over ``speed``)."""
        w = np.asarray(speed, dtype=float)[..., None, None]
        a = np.asarray(accel, dtype=float)[..., None, None]
        return (self._part("K0", phase) + w * self._part("K1", phase) + w * w * self.mats["K2"]
                + a * self.mats["K3"])

    def force(self, speed, accel=0.0, angle=0.0, gravity=True):
        """p of Eq. 2.77 at a speed, acceleration and rotation angle phi."""
        f = self.forces
        p = speed**2 * f["f2"] + accel * f["f3"] + speed * f["f1"]
        if gravity:
            p = p + np.cos(angle) * f["g_c"] + np.sin(angle) * f["g_s"]
        return p

    def state_matrix(self, speed, accel=0.0, phase=0.0):
        """First-order matrix A of x' = A x, x = (q, q') (Eq. 2.123); batched over ``speed``."""
        minv = np.linalg.inv(self.mats["M"])
        d = self.damping(speed, phase)
        c = self.stiffness(speed, accel, phase)
        n = self.n
        shape = np.broadcast_shapes(d.shape, c.shape)
        a = np.zeros(shape[:-2] + (2 * n, 2 * n))
        a[..., :n, n:] = np.eye(n)
        a[..., n:, :n] = -minv @ c
        a[..., n:, n:] = -minv @ d
        return a

    def with_mats(self, **changes) -> "LinearSystem":
        mats = dict(self.mats)
        mats.update(changes)
        return replace(self, mats=mats)
