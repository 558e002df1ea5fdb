"""The Rotor: nodes, DOF map, assembly of the elements, supports and condensation.

Nodes are numbered 0..N along the shaft; element k joins nodes k and k+1.  Each
node has the four DOFs ``zeta, eta, phi_zeta, phi_eta`` (the seed's order).
Assembly fills the speed-polynomial coefficient matrices of
:class:`~anisorotor.system.LinearSystem` over all node DOFs; rigid supports
remove DOFs; the massless DOFs that remain are removed by exact static
condensation (Sec. 2.8) in :mod:`anisorotor.reduction`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .damping import Damping, caughey, external_coefficient_from_ratio
from .elements import DOF_NAMES, SKEW, Disk, FlexibleBearing, RigidSupport, ShaftElement, rigid_body_matrices
from .system import COEFFICIENTS, LinearSystem

__all__ = ["Rotor", "RotorError", "GRAVITY"]

GRAVITY = 9.81


class RotorError(ValueError):
    """A rotor that cannot be built; the message starts with the offending key."""

    def __init__(self, key: str, reason: str):
        super().__init__(f"{key}: {reason}")
        self.key = key
        self.reason = reason


@dataclass(frozen=True)
class Rotor:
    """A rotor: shaft elements in a row, disks and bearings at nodes, damping.

    Examples
    --------
    Model 3 of the seed (Table 2.1): two 0.25 m elements at 0 and 30 deg, mu_W = 0.3.

    >>> import numpy as np
    >>> from anisorotor import Rectangle, ShaftElement, Disk, RigidSupport, Rotor
    >>> flat = Rectangle.from_anisotropy(8e-3, 0.3)
    >>> rotor = Rotor(
    ...     elements=[ShaftElement(0.25, flat, 0.0), ShaftElement(0.25, flat, np.radians(30))],
    ...     disks=[Disk(1, 1.0, 2.028e-3, 2.028e-3 / 1.98)],
    ...     bearings=[RigidSupport(0), RigidSupport(2)],
    ... )
    >>> rotor.n_nodes, rotor.total_length
    (3, 0.5)
    >>> [round(float(w), 2) for w in rotor.natural_frequencies()[:2]]
    [105.93, 138.16]
    """

    elements: list
    disks: list = field(default_factory=list)
    bearings: list = field(default_factory=list)
    damping: Damping = Damping()
    gravity: float = GRAVITY
    name: str = ""
    point_masses: list = field(default_factory=list)
    model: dict = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "elements", list(self.elements))
        object.__setattr__(self, "disks", list(self.disks))
        object.__setattr__(self, "bearings", list(self.bearings))
        self.validate()

    # ------------------------------------------------------------------ checks
    @property
    def n_nodes(self) -> int:
        return len(self.elements) + 1

    @property
    def total_length(self) -> float:
        return float(sum(e.length for e in self.elements))

    @property
    def node_positions(self) -> np.ndarray:
        return np.concatenate([[0.0], np.cumsum([e.length for e in self.elements])])

    # ------------------------------------------------------------ the mesh
    @property
    def shaft_model(self) -> str:
        """``"massless"`` (the seed's, default) or ``"distributed"`` (``[model] shaft``)."""
        return (self.model or {}).get("shaft", "massless")

    @property
    def divisions(self) -> list[int]:
        """Sub-elements per case element (``divisions`` of each element, default 1)."""
        div = list((self.model or {}).get("divisions") or [])
        return [int(div[k]) if k < len(div) else 1 for k in range(len(self.elements))]

    def mesh(self) -> list[tuple]:
        """The finite-element mesh: ``(element, node_a, node_b)`` for every sub-element.

        Element k of the case is divided into ``divisions[k]`` equal sub-elements
        of the same section and orientation.  The case's nodes keep their numbers
        0..N (disks, bearings and point masses refer to them); the nodes inside an
        element are numbered after them, N+1, N+2, ... in order along the shaft,
        so every DOF label ``(node, name)`` of the case means the same thing in the
        refined model.  :attr:`mesh_node_positions` gives every node's x.

        Examples
        --------
        >>> from anisorotor import load_case
        >>> r = load_case("model3", ["elements.0.divisions=2"])
        >>> [(a, b) for _, a, b in r.mesh()]
        [(0, 3), (3, 1), (1, 2)]
        """
        out, nxt = [], self.n_nodes
        for k, (e, n) in enumerate(zip(self.elements, self.divisions)):
            nodes = [k] + list(range(nxt, nxt + n - 1)) + [k + 1]
            nxt += n - 1
            for sub, a, b in zip(e.subdivide(n) if n > 1 else [e], nodes[:-1], nodes[1:]):
                out.append((sub, a, b))
        return out

    @property
    def n_mesh_nodes(self) -> int:
        """Number of nodes of the mesh (case nodes plus the nodes inside divided elements)."""
        return self.n_nodes + sum(d - 1 for d in self.divisions)

    @property
    def mesh_node_positions(self) -> np.ndarray:
        """x (m) of every mesh node, indexed by its node number (see :meth:`mesh`)."""
        x = np.zeros(self.n_mesh_nodes)
        x[: self.n_nodes] = self.node_positions
        pos = 0.0
        for sub, a, b in self.mesh():
            x[a] = pos
            pos += sub.length
            x[b] = pos
        return x

    def validate(self) -> None:
        """Raise :class:`RotorError` naming the key of the first problem found."""
        if not self.elements:
            raise RotorError("elements", "a rotor needs at least one shaft element")
        for k, e in enumerate(self.elements):
            if not (np.isfinite(e.length) and e.length > 0):
                raise RotorError(f"elements.{k}.length", f"must be a positive length in m, got {e.length}")
            if not np.isfinite(e.orientation):
                raise RotorError(f"elements.{k}.orientation_deg", "must be finite")
            if not (np.isfinite(e.material.young_modulus) and 0 < e.material.young_modulus < 1e13):
                raise RotorError("material.young_modulus", f"must be positive and below 1e13 Pa (stiffer than any "
                                 f"material), got {e.material.young_modulus}")
            lo, hi = e.section.principal_moments
            if not (np.isfinite(lo) and lo > 0):
                raise RotorError(f"elements.{k}.section", "the section's second moments must be positive")
        last = self.n_nodes - 1
        for kind, items in (("disks", self.disks), ("bearings", self.bearings),
                            ("point_masses", self.point_masses)):
            for k, item in enumerate(items):
                if not (0 <= item.node <= last) or int(item.node) != item.node:
                    raise RotorError(f"{kind}.{k}.node",
                                     f"node {item.node} does not exist (the shaft has nodes 0..{last})")
        seen = {}
        for k, d in enumerate(self.disks):
            if not (np.isfinite(d.mass) and d.mass > 0):
                raise RotorError(f"disks.{k}.mass", f"must be positive, got {d.mass}")
            for attr in ("polar_inertia", "axial_inertia", "eccentricity"):
                v = getattr(d, attr)
                if not (np.isfinite(v) and v >= 0):
                    raise RotorError(f"disks.{k}.{attr}", f"must be finite and not negative, got {v}")
            if d.node in seen:
                raise RotorError(f"disks.{k}.node", f"node {d.node} already has disk {seen[d.node]}")
            seen[d.node] = k
        seen = {}
        for k, b in enumerate(self.bearings):
            if b.node in seen:
                raise RotorError(f"bearings.{k}.node", f"node {b.node} already has bearing {seen[b.node]}")
            seen[b.node] = k
            if isinstance(b, FlexibleBearing):
                for attr in ("stiffness_z", "stiffness_y", "damping_z", "damping_y", "mass"):
                    v = getattr(b, attr)
                    if not (np.isfinite(v) and v >= 0):
                        raise RotorError(f"bearings.{k}.{attr}", f"must be finite and not negative, got {v}")
                if b.stiffness_z <= 0 or b.stiffness_y <= 0:
                    raise RotorError(f"bearings.{k}.stiffness_z" if b.stiffness_z <= 0 else
                                     f"bearings.{k}.stiffness_y", "a flexible bearing needs a positive stiffness")
            elif isinstance(b, RigidSupport):
                if b.kind not in ("pinned", "clamped"):
                    raise RotorError(f"bearings.{k}.kind", f"unknown rigid support kind {b.kind!r}")
        for k, d in enumerate(self.disks):
            if d.node in seen and isinstance(self.bearings[seen[d.node]], RigidSupport):
                raise RotorError(f"disks.{k}.node", f"node {d.node} is a rigid support: a disk there cannot move")
        if self.damping.has_internal and any(isinstance(b, FlexibleBearing) for b in self.bearings):
            key = "damping.internal_ratio" if self.damping.internal_ratio else "damping.internal_alpha_c"
            raise RotorError(key, "internal damping together with flexible bearings is not supported: its modal "
                             "and Rayleigh forms are built on the stiffness at rest, which would damp the bearing "
                             "springs too, not only the shaft's deformation")
        self._check_rigid_body()

    def _check_rigid_body(self) -> None:
        """A support layout that leaves a rigid-body mode is an error, not a singular matrix.

        Whether a mechanism exists depends on the layout only, so the check uses the
        same elements with a unit, round section (well conditioned whatever mu_W is).
        """
        from .elements import _hermite_stiffness, _TV, _TW

        n = 4 * self.n_nodes
        k = np.zeros((n, n))
        scale = 1.0 / max(e.length for e in self.elements)
        for i, e in enumerate(self.elements):
            kh = _hermite_stiffness(e.length * scale)
            s = slice(4 * i, 4 * i + 8)
            k[s, s] += _TW.T @ kh @ _TW + _TV.T @ kh @ _TV
        for b in self.bearings:
            if isinstance(b, FlexibleBearing):
                i = 4 * b.node
                k[i:i + 2, i:i + 2] += np.eye(2)
        free = [i for i in self.free_dofs() if i < n]  # the case's nodes: the layout decides
        kf = k[np.ix_(free, free)]
        if kf.size and np.linalg.eigvalsh(kf)[0] <= 1e-9 * np.max(np.abs(np.diag(kf))):
            raise RotorError("bearings", "the support layout leaves the shaft free to move as a rigid body "
                             "(two pinned supports, one clamped support or flexible bearings are needed)")

    # ---------------------------------------------------------------- assembly
    def dof(self, node: int, name: str) -> int:
        """Index of a node DOF in the full (unconstrained) numbering."""
        return 4 * node + DOF_NAMES.index(name)

    def fixed_dofs(self) -> list[int]:
        out = []
        for b in self.bearings:
            if isinstance(b, RigidSupport):
                out.extend(4 * b.node + d for d in b.fixed_dofs)
        return sorted(out)

    def free_dofs(self) -> list[int]:
        fixed = set(self.fixed_dofs())
        return [i for i in range(4 * self.n_mesh_nodes) if i not in fixed]

    def _assemble_shaft_stiffness(self) -> np.ndarray:
        n = 4 * self.n_mesh_nodes
        k = np.zeros((n, n))
        shear = bool((self.model or {}).get("shear", False))
        for e, a, b in self.mesh():
            idx = _element_dofs(a, b)
            k[np.ix_(idx, idx)] += e.matrices(with_mass=False, shear=True)["K0"] if shear else e.stiffness()
        return k

    def _assemble_shaft_mass(self, mats: dict, forces: dict) -> None:
        """Distributed shaft mass (``[model] shaft = "distributed"``): every sub-element's
        M, D1, K2, K3 (:meth:`ShaftElement.matrices`) and its weight."""
        opts = self.model or {}
        lumped = opts.get("mass_matrix", "consistent") == "lumped"
        shear, rot = bool(opts.get("shear", False)), bool(opts.get("rotary_inertia", True))
        for e, a, b in self.mesh():
            idx = _element_dofs(a, b)
            ix = np.ix_(idx, idx)
            for key, m in e.matrices(rotary_inertia=rot, lumped=lumped, shear=shear).items():
                if key != "K0":
                    mats[key][ix] += m
            gz, ge = e.gravity_loads(lumped=lumped, shear=shear)
            # gravity along +z, Eq. 2.44: q = rho A g (cos phi e_zeta - sin phi e_eta)
            forces["g_c"][idx] += self.gravity * gz
            forces["g_s"][idx] -= self.gravity * ge

    def _bearing_rest_stiffness(self) -> np.ndarray:
        n = 4 * self.n_mesh_nodes
        k = np.zeros((n, n))
        for b in self.bearings:
            if isinstance(b, FlexibleBearing):
                i = 4 * b.node
                k[i:i + 2, i:i + 2] += np.diag([b.stiffness_z, b.stiffness_y])
        return k

    def _assemble(self) -> tuple[dict, dict]:
        """All node DOFs: coefficient matrices and force vectors (before supports)."""
        n = 4 * self.n_mesh_nodes
        mats = {key: np.zeros((n, n)) for key in COEFFICIENTS}
        for key in ("D0", "K0", "K1"):
            mats[key + "c"] = np.zeros((n, n))
            mats[key + "s"] = np.zeros((n, n))
        forces = {key: np.zeros(n) for key in ("f2", "f3", "f1", "g_c", "g_s")}
        mats["K0"] += self._assemble_shaft_stiffness()
        if self.shaft_model == "distributed":
            self._assemble_shaft_mass(mats, forces)
        for d in self.disks:
            s = slice(4 * d.node, 4 * d.node + 4)
            for key, m in d.matrices().items():
                mats[key][s, s] += m
            f2, f3 = d.unbalance()
            forces["f2"][s] += f2
            forces["f3"][s] += f3
            # gravity along +z, Eq. 2.44: F = m g (cos phi e_zeta - sin phi e_eta)
            forces["g_c"][4 * d.node] += d.mass * self.gravity
            forces["g_s"][4 * d.node + 1] -= d.mass * self.gravity
        for pm in self.point_masses:
            _add_point_mass(mats, forces, pm.node, pm.mass, self.gravity)
        for b in self.bearings:
            if isinstance(b, FlexibleBearing):
                _add_flexible_bearing(mats, forces, b, self.gravity)
        return mats, forces

    def system(self, condense: bool = True) -> LinearSystem:
        """The rotating-frame equations of motion (Eq. 2.77 / 3.21), damping included.

        With ``condense`` (default) the massless DOFs are removed by exact static
        condensation (Sec. 2.8); this needs a time-invariant massless block.
        """
        from .reduction import static_condensation

        mats, forces = self._assemble()
        free = self.free_dofs()
        mats = {k: v[np.ix_(free, free)] for k, v in mats.items()}
        forces = {k: v[free] for k, v in forces.items()}
        labels = [(i // 4, DOF_NAMES[i % 4]) for i in free]
        sys = LinearSystem(mats, forces, labels, None, "rotating", labels)
        if condense:
            from .periodic import needs_phase_condensation, periodic_system

            if needs_phase_condensation(sys):  # massless anisotropic bearings: condense at each phase
                return periodic_system(self, sys)
            sys = static_condensation(sys)
        sys = self._add_damping(sys)
        modes = (self.model or {}).get("modes")
        if modes and condense:  # [model] modes = N: modal reduction (reduction.modal_reduction)
            from .reduction import modal_reduction

            sys = modal_reduction(sys, int(modes))
        return sys

    def _add_damping(self, sys: LinearSystem) -> LinearSystem:
        dmp = self.damping
        mats = dict(sys.mats)
        m, kw = mats["M"], self._shaft_part(sys)
        if dmp.internal_ratio:
            mats["D0"] = mats["D0"] + caughey(m, kw, dmp.internal_ratio)
        if dmp.internal_alpha_m or dmp.internal_alpha_c:
            mats["D0"] = mats["D0"] + (dmp.internal_alpha_m or 0.0) * m + (dmp.internal_alpha_c or 0.0) * kw
        forces = dict(sys.forces)
        da = self.external_coefficient(sys)
        if da:
            d_a, c_a, p_a = external_damping_terms(self.disks, sys.dofs, da)
            mats["D0"] = mats["D0"] + d_a
            mats["K1"] = mats["K1"] + c_a
            forces["f1"] = forces["f1"] + p_a
        return LinearSystem(mats, forces, sys.dofs, sys.expand, sys.frame, sys.all_dofs)

    def _shaft_part(self, sys: LinearSystem) -> np.ndarray:
        """The stiffness at rest (K0 at phase 0), the C_W that internal damping is proportional to."""
        return sys.mats["K0"] + sys.mats.get("K0c", 0.0)

    def _disk_selector(self, sys: LinearSystem) -> np.ndarray:
        return np.diag(external_damping_terms(self.disks, sys.dofs, 1.0)[0])

    def external_coefficient(self, sys: LinearSystem | None = None) -> float:
        """The external damping coefficient d_a in N s/m (converted from D_a if given)."""
        dmp = self.damping
        if dmp.external_coefficient:
            return float(dmp.external_coefficient)
        if not dmp.external_ratio:
            return 0.0
        if sys is None:
            sys = self.system_undamped()
        return external_coefficient_from_ratio(sys.mats["M"], self._shaft_part(sys),
                                               self._disk_selector(sys), dmp.external_ratio)

    def system_undamped(self) -> LinearSystem:
        return replace(self, damping=Damping()).system()

    # ----------------------------------------------------------- convenience
    def natural_frequencies(self) -> np.ndarray:
        """Natural circular frequencies at rest (rad/s) of the undamped rotor, ascending."""
        from .damping import rest_modes

        sys = self.system_undamped()
        return rest_modes(sys.mats["M"], self._shaft_part(sys))[0]

    @property
    def is_periodic(self) -> bool:
        """True when the rotating-frame equations are time-periodic (anisotropic flexible bearings)."""
        return any(isinstance(b, FlexibleBearing) and not b.is_isotropic for b in self.bearings)

    def with_damping(self, damping: Damping) -> "Rotor":
        return replace(self, damping=damping)


def _element_dofs(a: int, b: int) -> list[int]:
    """The 8 full-numbering DOFs of an element from node ``a`` to node ``b``."""
    return list(range(4 * a, 4 * a + 4)) + list(range(4 * b, 4 * b + 4))


def external_damping_terms(disks, dofs, coefficient: float):
    """External damping on the disks' absolute velocity in the rotating frame (Eqs. 2.64-2.67):
    ``D_a`` (on the translational DOFs), ``C_a`` (multiplies Omega: ``d_a S`` per disk) and the
    unbalance term ``p_a`` (multiplies Omega), for coordinates labelled ``dofs``."""
    n = len(dofs)
    d_a, c_a, p_a = np.zeros((n, n)), np.zeros((n, n)), np.zeros(n)
    for d in disks:
        ix = [dofs.index((d.node, "zeta")), dofs.index((d.node, "eta"))]
        d_a[np.ix_(ix, ix)] = coefficient * np.eye(2)
        c_a[np.ix_(ix, ix)] = coefficient * SKEW
        p_a[ix] += d.external_damping_force(coefficient)[:2]
    return d_a, c_a, p_a


def _add_flexible_bearing(mats: dict, forces: dict, b: FlexibleBearing, gravity: float) -> None:
    """A bearing given in the fixed frame, in rotating coordinates (Eqs. 2.104-2.108).

    With z, y = R(phi) (zeta, eta) the bearing force ``-K_f (z, y) - D_f (z', y')``
    reads in the rotating frame ``-R^T K_f R q - R^T D_f R (q' + Omega SKEW q)``;
    ``R^T diag(a, b) R = (a+b)/2 I + (a-b)/2 [[cos 2phi, -sin 2phi], [-sin 2phi, -cos 2phi]]``.
    """
    i = 4 * b.node
    s = slice(i, i + 2)
    cos_part = np.array([[1.0, 0.0], [0.0, -1.0]])
    sin_part = np.array([[0.0, -1.0], [-1.0, 0.0]])
    for (a, bb), base in (((b.stiffness_z, b.stiffness_y), "K0"), ((b.damping_z, b.damping_y), "D0")):
        mean, half = 0.5 * (a + bb), 0.5 * (a - bb)
        mats[base][s, s] += mean * np.eye(2)
        mats[base + "c"][s, s] += half * cos_part
        mats[base + "s"][s, s] += half * sin_part
        if base == "D0":  # the Omega R^T D_f R SKEW stiffness term
            mats["K1"][s, s] += mean * SKEW
            mats["K1c"][s, s] += half * cos_part @ SKEW
            mats["K1s"][s, s] += half * sin_part @ SKEW
    if b.mass:
        _add_point_mass(mats, forces, b.node, b.mass, gravity)


def _add_point_mass(mats: dict, forces: dict, node: int, mass: float, gravity: float) -> None:
    """A translational mass at a node (Eq. 2.71) and its weight (Eq. 2.44)."""
    i = 4 * node
    for key, block in rigid_body_matrices(mass)[0].items():
        mats[key][i:i + 2, i:i + 2] += block
    forces["g_c"][i] += mass * gravity
    forces["g_s"][i + 1] -= mass * gravity
