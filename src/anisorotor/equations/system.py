"""Equations of motion as speed polynomials with phase parts (Eqs. 2.77, 3.21, 2.104-2.108).

``M q'' + D q' + C q = p`` with

* ``D = D0 + Omega D1``
* ``C = K0 + Omega K1 + Omega^2 K2 + alpha K3``   (alpha = dOmega/dt)
* ``p = Omega^2 f2 + alpha f3 + Omega f1 + g_c cos(phi) + g_s sin(phi)``  (rotating frame)

A part that does not turn with the frame (an anisotropic bearing in the
rotating frame, an asymmetric shaft in the fixed frame) makes a coefficient
``X`` periodic: ``X + Xc2 cos 2phi + Xs2 sin 2phi``; a breathing crack adds other
orders and a switching gate (the phase parts of :mod:`~anisorotor.equations.phase`).  :class:`LinearSystem` holds
such coefficients directly; when condensation itself depends on the phase the
equations are a :class:`~anisorotor.equations.periodic.PeriodicSystem`.  Both
answer the same protocol: ``frame``, ``is_periodic``, ``dofs``, ``at_phase`` and
``state_matrix(speed, accel, phase)``.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field, replace

import numpy as np

from anisorotor.equations import phase as _phase

__all__ = ["LinearSystem", "PhaseMatrices", "COEFFICIENTS", "FORCES", "phase_value", "PeriodicError", "absmax"]

COEFFICIENTS = ("M", "D0", "D1", "K0", "K1", "K2", "K3")
FORCES = ("f2", "f3", "f1", "g_c", "g_s")


def array_bytes(items) -> int:
    """Bytes of the arrays (dense, or a sparse matrix's stored entries) among the values of dict ``items``."""
    total = 0
    for x in items.values():
        data = getattr(x, "data", None) if not isinstance(x, np.ndarray) else x
        total += int(getattr(data, "nbytes", 0))
    return total


def absmax(x) -> float:
    """Max |x| of a dense or a scipy.sparse matrix (0 for an empty one)."""
    sparse = sys.modules.get("scipy.sparse")  # a sparse matrix exists only once it is loaded: never imported here
    if sparse is not None and sparse.issparse(x):
        return float(abs(x).max()) if x.nnz else 0.0
    return float(np.max(np.abs(x), initial=0.0))


class PeriodicError(ValueError):
    """An analysis that needs time-invariant equations was given periodic ones."""


def phase_value(mats: dict, key: str, phases) -> np.ndarray:
    """``X(phi)`` (P, n, n) on ``phases`` (P,): the constant part and every phase part
    (:func:`anisorotor.equations.phase.value`).
    """
    return _phase.value(mats, key, phases)


@dataclass
class PhaseMatrices:
    """Coefficient matrices of (condensed) equations on a grid of phases.

    ``M q'' + D q' + C q = p`` at each phase ``phi_k`` with
    ``D = D0[k] + Omega D1[k]`` and ``C = K0[k] + Omega K1[k] + Omega^2 K2[k] + alpha K3[k]``.

    Attributes
    ----------
    phases : ndarray (P,)
        Rotation angles phi (rad); the matrices have the period of their equations' phase parts
        (pi, or 2 pi with a breathing crack).
    M : ndarray (n, n) or (P, n, n)
        Mass matrix (per phase where it varies: an asymmetric rotary inertia in the
        fixed frame).  Rows of first-order coordinates are zero.
    D0, D1, K0, K1, K2, K3 : ndarray (P, n, n)
    forces : dict
        ``f2, f3, f1, g_c, g_s`` on the retained coordinates (empty in the fixed frame).
    dofs : list of (node, name)
        The retained coordinates, in the frame ``frame``.
    first_order : ndarray of int
        Indices (into ``dofs``) of massless damped bearing coordinates, kept as
        first-order states; empty for undamped or massive bearings.
    expand : ndarray (P, n_all, n)
        ``q_all = expand[k] @ q`` at phase k (all unconstrained DOFs ``all_dofs``).
    frame : str
        ``"rotating"`` or ``"fixed"``.
    """

    phases: np.ndarray
    M: np.ndarray
    D0: np.ndarray
    D1: np.ndarray
    K0: np.ndarray
    K1: np.ndarray
    K2: np.ndarray
    K3: np.ndarray
    forces: dict
    dofs: list
    first_order: np.ndarray
    expand: np.ndarray
    frame: str = "rotating"
    all_dofs: list = field(default_factory=list)

    @property
    def n(self) -> int:
        return self.M.shape[-1]

    @property
    def n_state(self) -> int:
        return 2 * self.n - self.first_order.size

    def select(self, index) -> "PhaseMatrices":
        """The same matrices on ``phases[index]``."""
        m = self.M[index] if self.M.ndim == 3 else self.M
        return replace(self, phases=self.phases[index], M=m, expand=self.expand[index],
                       **{k: getattr(self, k)[index] for k in COEFFICIENTS[1:]})

    def _speed_axes(self, x, aligned):
        x = np.asarray(x, dtype=float)
        return x[..., None, None] if aligned else x[..., None, None, None]

    def damping(self, speed, aligned: bool = False):
        """D (..., P, n, n) for ``speed`` of any shape (speed axes first).

        With ``aligned`` ``speed`` has shape (P,): one speed per phase, result (P, n, n).
        """
        w = self._speed_axes(speed, aligned)
        return self.D0 + w * self.D1

    def stiffness(self, speed, accel=0.0, aligned: bool = False):
        """C (..., P, n, n) for ``speed`` (and ``accel``) of any shape (``aligned`` as in :meth:`damping`)."""
        w = self._speed_axes(speed, aligned)
        a = self._speed_axes(accel, aligned)
        return self.K0 + w * self.K1 + w * w * self.K2 + a * self.K3

    def state_matrix(self, speed, accel=0.0, aligned: bool = False):
        """First-order A (..., P, N, N) of ``x' = A x`` (Eq. 2.136) with ``x = (q_m, q_m', q_d)``.

        ``q_m`` are the coordinates with inertia, ``q_d`` the first-order bearing
        coordinates: ``q_d' = -D_dd^-1 (D_dm q_m' + C_dm q_m + C_dd q_d)``.
        Without first-order coordinates this is ``[[0, I], [-M^-1 C, -M^-1 D]]``.
        """
        d = self.damping(speed, aligned)
        c = self.stiffness(speed, accel, aligned)
        d, c = np.broadcast_arrays(d, c)
        fo = self.first_order
        m = np.setdiff1d(np.arange(self.n), fo)
        nm, nd = m.size, fo.size
        minv = np.linalg.inv(self.M[..., m[:, None], m[None, :]])
        a = np.zeros(d.shape[:-2] + (2 * nm + nd, 2 * nm + nd))
        a[..., :nm, nm:2 * nm] = np.eye(nm)
        mm = (m[:, None], m[None, :])
        if nd == 0:
            a[..., nm:, :nm] = -minv @ c[..., mm[0], mm[1]]
            a[..., nm:, nm:] = -minv @ d[..., mm[0], mm[1]]
            return a
        dm, md, dd = (fo[:, None], m[None, :]), (m[:, None], fo[None, :]), (fo[:, None], fo[None, :])
        try:
            g = -np.linalg.solve(d[..., dd[0], dd[1]], np.concatenate(
                [c[..., dm[0], dm[1]], d[..., dm[0], dm[1]], c[..., dd[0], dd[1]]], axis=-1))
        except np.linalg.LinAlgError:
            raise ValueError("bearings: a massless bearing with damping needs damping in both "
                             "directions (damping_z and damping_y), or a mass") from None
        a[..., 2 * nm:, :] = g  # q_d' = g @ (q_m, q_m', q_d)
        # q_m'' = -M^-1 (C_mm q_m + D_mm q_m' + C_md q_d + D_md q_d')
        rhs = np.concatenate([c[..., mm[0], mm[1]], d[..., mm[0], mm[1]], c[..., md[0], md[1]]], axis=-1)
        a[..., nm:2 * nm, :] = -minv @ (rhs + d[..., md[0], md[1]] @ g)
        return a

    def displacements(self, states: np.ndarray) -> np.ndarray:
        """The coordinates q (n, ...) of state vectors (N, ...) ``x = (q_m, q_m', q_d)`` (rows in ``dofs`` order)."""
        fo = self.first_order
        m = np.setdiff1d(np.arange(self.n), fo)
        q = np.zeros((self.n,) + states.shape[1:], dtype=states.dtype)
        q[m] = states[: m.size]
        q[fo] = states[2 * m.size:]
        return q

    def state_coefficients(self):
        """A0, A1, A2 (P, N, N) with ``A(Omega) = A0 + Omega A1 + Omega^2 A2`` at zero acceleration.

        ``A`` is a quadratic polynomial in Omega at each phase (D linear, C
        quadratic, the first-order rows linear); three speeds determine it exactly.
        """
        if self.first_order.size:
            a = self.state_matrix(np.array([0.0, 1.0, -1.0]))
            a0 = a[0]
            return a0, 0.5 * (a[1] - a[2]), 0.5 * (a[1] + a[2]) - a0
        # no first-order coordinates: the blocks of [[0, I], [-M^-1 C, -M^-1 D]] directly (one inverse of M
        # where it does not vary)
        n, p = self.n, self.phases.size
        minv = np.linalg.inv(self.M)
        out = [np.zeros((p, 2 * n, 2 * n)) for _ in range(3)]
        out[0][:, :n, n:] = np.eye(n)
        for a, k, d in zip(out, (self.K0, self.K1, self.K2), (self.D0, self.D1, None)):
            a[:, n:, :n] = -(minv @ k)
            if d is not None:
                a[:, n:, n:] = -(minv @ d)
        return tuple(out)


@dataclass
class LinearSystem:
    """Coefficient matrices of the equations of motion, with DOF labels.

    Attributes
    ----------
    mats : dict
        ``M, D0, D1, K0, K1, K2, K3`` (n x n) and, for any of them that varies with
        the phase, its phase parts (:mod:`~anisorotor.equations.phase`: ``Xc2, Xs2`` its
        cos 2phi and sin 2phi parts, and so on).
    forces : dict
        ``f2, f3, f1, g_c, g_s`` (n,): unbalance (Omega^2, dOmega/dt), external
        damping of the unbalance (Omega) and gravity (cos phi, sin phi); rotating
        frame only (the fixed-frame equations serve the homogeneous problem and
        carry none).
    dofs : list of (node, name)
        What each coordinate is.
    expand : ndarray (n_all, n)
        Map from these coordinates to all unconstrained node DOFs (a reduction's
        record, Eq. 2.118), or ``None`` for the identity.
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
    def nbytes(self) -> int:
        """Bytes of its coefficient matrices and loads (what keeping it costs)."""
        return array_bytes(self.mats) + array_bytes(self.forces)

    @property
    def is_periodic(self) -> bool:
        return _phase.is_periodic(self.mats, absmax)

    @property
    def phase_period(self) -> float:
        """The period of the equations in phi: pi, or 2 pi with a breathing crack (:func:`~.phase.period`)."""
        return _phase.period(self.mats)

    #: no part is tabulated over speed: the coefficient polynomials hold at every speed
    speed_dependent = False

    def at_speed(self, speed: float) -> "LinearSystem":
        """The equations valid at ``speed``: these, at every speed (the protocol's identity)."""
        return self

    def at_phase(self, phases) -> PhaseMatrices:
        """The coefficient matrices on a grid of phases (the protocol shared with PeriodicSystem)."""
        phases = np.atleast_1d(np.asarray(phases, dtype=float)).ravel()
        vals = {k: phase_value(self.mats, k, phases) for k in COEFFICIENTS}
        m = vals["M"] if _phase.parts(self.mats, "M") else self.mats["M"]
        expand = np.eye(self.n) if self.expand is None else self.expand
        return PhaseMatrices(phases, m, vals["D0"], vals["D1"], vals["K0"], vals["K1"], vals["K2"], vals["K3"],
                             dict(self.forces), list(self.dofs), np.zeros(0, dtype=int),
                             np.broadcast_to(expand, (phases.size,) + expand.shape), self.frame,
                             self.all_dofs or list(self.dofs))

    def state_parts(self):
        """The state coefficients ``A0, A1, A2`` (:meth:`PhaseMatrices.state_coefficients`) as phase parts, where
        they are affine in the coefficients' parts: ``A_i(phi) = A_i + sum_s w_s(phi) A_i[s]``.

        They are wherever the mass matrix does not vary and no part is gated (then ``-M^-1 X`` is linear in
        each part of ``X``); else None.  Returns ``{suffix: (A0, A1, A2)}`` (each (2n, 2n)), the constant
        part under ``""``, and a suffix's weight is :func:`~anisorotor.equations.phase.weight`.

        Examples
        --------
        >>> eq = LinearSystem({"M": np.eye(1), "D0": np.zeros((1, 1)), "D1": np.zeros((1, 1)), "K0": np.eye(1),
        ...                    "K0c2": 0.5 * np.eye(1), "K1": np.zeros((1, 1)), "K2": np.zeros((1, 1)),
        ...                    "K3": np.zeros((1, 1))}, {}, [(0, "z")])
        >>> parts = eq.state_parts()
        >>> sorted(parts), parts["c2"][0].tolist()
        (['', 'c2'], [[0.0, 0.0], [-0.5, 0.0]])
        """
        n = self.n
        minv = None
        out: dict[str, tuple] = {}
        for name, x in self.mats.items():
            try:
                base, _, _, gate = _phase.parse(name)
            except KeyError:  # not a coefficient
                continue
            if gate is not None or (base == "M" and name != "M") or not isinstance(x, np.ndarray):
                return None  # a varying mass, a gate, or a sparse matrix (a large model's: no dense grid)
            if base in ("M", "K3"):  # K3 multiplies the acceleration: not in A at constant speed
                continue
            if minv is None:
                minv = np.linalg.inv(self.mats["M"])
            parts = out.setdefault(name[len(base):], tuple(np.zeros((2 * n, 2 * n)) for _ in range(3)))
            which, block = {"K0": (0, 0), "K1": (1, 0), "K2": (2, 0), "D0": (0, 1), "D1": (1, 1)}[base]
            # Eq. 2.123: the lower blocks -M^-1 C and -M^-1 D, C = K0 + Omega K1 + Omega^2 K2, D = D0 + Omega D1
            parts[which][n:, block * n:(block + 1) * n] = -(minv @ np.asarray(x))
        out.setdefault("", tuple(np.zeros((2 * n, 2 * n)) for _ in range(3)))[0][:n, n:] = np.eye(n)
        return out

    def _part(self, key, phase):
        x = self.mats[key]
        for name in _phase.parts(self.mats, key):
            x = x + _phase.weight(name, phase)[..., None, None] * self.mats[name]
        return x

    def coefficient(self, key: str, phase=0.0):
        """One coefficient (``M, D0, D1, K0 .. K3``) at ``phase``: its constant part and its phase parts."""
        return self._part(key, phase)

    def mass(self, phase=0.0):
        """M (at ``phase`` where it varies)."""
        return self._part("M", phase)

    def damping(self, speed, phase=0.0):
        """D(Omega) = D0 + Omega D1 (broadcast over ``speed``: matrix axes last)."""
        w = np.asarray(speed, dtype=float)[..., None, None]
        return self._part("D0", phase) + w * self._part("D1", phase)

    def stiffness(self, speed, accel=0.0, phase=0.0):
        """C(Omega, alpha) = K0 + Omega K1 + Omega^2 K2 + alpha K3 (broadcast over ``speed``)."""
        w = np.asarray(speed, dtype=float)[..., None, None]
        a = np.asarray(accel, dtype=float)[..., None, None]
        return (self._part("K0", phase) + w * self._part("K1", phase) + w * w * self._part("K2", phase)
                + a * self._part("K3", phase))

    def force(self, speed, accel=0.0, angle=0.0, gravity=True):
        """P of Eq. 2.77 at a speed, acceleration and rotation angle phi (rotating frame)."""
        if not self.forces:
            raise ValueError(f"frame: the {self.frame}-frame equations carry no loads; use the rotating frame")
        f = self.forces
        p = speed**2 * f["f2"] + accel * f["f3"] + speed * f["f1"]
        if gravity:
            p = p + np.cos(angle) * f["g_c"] + np.sin(angle) * f["g_s"]
        return p

    def state_matrix(self, speed, accel=0.0, phase=0.0):
        """First-order matrix A of x' = A x, x = (q, q') (Eq. 2.123); batched over ``speed``."""
        minv = np.linalg.inv(self.mass(phase))
        d = self.damping(speed, phase)
        c = self.stiffness(speed, accel, phase)
        n = self.n
        shape = np.broadcast_shapes(d.shape, c.shape)
        a = np.zeros(shape[:-2] + (2 * n, 2 * n))
        a[..., :n, n:] = np.eye(n)
        a[..., n:, :n] = -minv @ c
        a[..., n:, n:] = -minv @ d
        return a

    def displacements(self, states: np.ndarray) -> np.ndarray:
        """The coordinates q (n, ...) of state vectors (2n, ...) ``x = (q, q')``."""
        return states[: self.n]

    def with_mats(self, **changes) -> "LinearSystem":
        mats = dict(self.mats)
        mats.update(changes)
        return replace(self, mats=mats)
