"""The Rotor: what the machine is (parts at nodes, damping, options), and nothing of its solution.

Nodes are numbered 0..N along the shaft; element k joins nodes k and k+1.  Each
node has the four DOFs ``zeta, eta, phi_zeta, phi_eta`` (the seed's order).
The equations of motion are built from the parts by the equations layer
(:func:`anisorotor.equations.equations`), in either frame.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from anisorotor.model.damping import Damping
from anisorotor.model.elements import DOF_NAMES, FlexibleBearing, RigidSupport
from anisorotor.model.journal import JournalBearing
from anisorotor.model.options import ModelOptions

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

    ``layers`` (:class:`~anisorotor.model.elements.Layer`) are shaft elements over others (a sleeve,
    an impeller hub): on the nodes of the element they name, added in parallel.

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
    >>> from anisorotor import natural_frequencies
    >>> [round(float(w), 2) for w in natural_frequencies(rotor)[:2]]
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
    cracks: list = field(default_factory=list)
    layers: list = field(default_factory=list)
    contacts: list = field(default_factory=list)  # stator contacts (safety bearings), time simulation only
    #: the journal bearings' static loads by bearing index (:meth:`journal_loads`), found when the rotor is made
    _journal_loads: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "elements", list(self.elements))
        object.__setattr__(self, "layers", list(self.layers))
        object.__setattr__(self, "cracks", list(self.cracks))
        object.__setattr__(self, "disks", list(self.disks))
        object.__setattr__(self, "bearings", list(self.bearings))
        object.__setattr__(self, "contacts", list(self.contacts))
        self.validate()
        object.__setattr__(self, "_journal_loads", self._find_journal_loads())  # an error now, naming the key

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
        return [(sub, a, b) for e, n, nodes in zip(self.elements, self.divisions, self._element_nodes())
                for sub, a, b in zip(e.subdivide(n) if n > 1 else [e], nodes[:-1], nodes[1:])]

    def layer_mesh(self) -> list[tuple]:
        """``(sub-element, node_a, node_b)`` of every layer (:attr:`layers`), divided as its element is
        and on the same mesh nodes as that element's sub-elements (:meth:`mesh`).

        Examples
        --------
        >>> from anisorotor import load_case
        >>> from anisorotor.model.elements import Layer
        >>> from dataclasses import replace
        >>> r = load_case("model3", ["elements.1.divisions=2"])
        >>> r = replace(r, layers=[Layer(1, r.elements[1])])
        >>> [(a, b) for _, a, b in r.layer_mesh()]
        [(1, 3), (3, 2)]
        """
        nodes, divisions = self._element_nodes(), self.divisions
        out = []
        for layer in self.layers:
            n, at = divisions[layer.element], nodes[layer.element]
            subs = layer.shaft.subdivide(n) if n > 1 else [layer.shaft]
            out += [(sub, a, b) for sub, a, b in zip(subs, at[:-1], at[1:])]
        return out

    def _element_nodes(self) -> list[list[int]]:
        """The mesh nodes along each case element, its end nodes included (see :meth:`mesh`)."""
        out, nxt = [], self.n_nodes
        for k, n in enumerate(self.divisions):
            out.append([k] + list(range(nxt, nxt + n - 1)) + [k + 1])
            nxt += n - 1
        return out

    @property
    def n_mesh_nodes(self) -> int:
        """Number of nodes of the mesh (case nodes plus the nodes inside divided elements)."""
        return self.n_nodes + sum(d - 1 for d in self.divisions)

    @property
    def mesh_node_positions(self) -> np.ndarray:
        """X (m) of every mesh node, indexed by its node number (see :meth:`mesh`)."""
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
        for k, layer in enumerate(self.layers):
            self._check_layer(k, layer)
        last = self.n_nodes - 1
        for kind, items in (("disks", self.disks), ("bearings", self.bearings),
                            ("point_masses", self.point_masses), ("contacts", self.contacts)):
            for k, item in enumerate(items):
                if not (0 <= item.node <= last) or int(item.node) != item.node:
                    raise RotorError(f"{kind}.{k}.node",
                                     f"node {item.node} does not exist (the shaft has nodes 0..{last})")
        seen: dict[int, int] = {}
        for k, d in enumerate(self.disks):
            if not (np.isfinite(d.mass) and d.mass > 0):
                raise RotorError(f"disks.{k}.mass", f"must be positive, got {d.mass}")
            for attr in ("polar_inertia", "axial_inertia", "axial_inertia_y", "eccentricity"):
                v = getattr(d, attr)
                if v is not None and not (np.isfinite(v) and v >= 0):
                    raise RotorError(f"disks.{k}.{attr}", f"must be finite and not negative, got {v}")
            if not np.isfinite(d.principal_angle):
                raise RotorError(f"disks.{k}.principal_angle_deg", f"must be finite, got {d.principal_angle}")
            if d.clearance is not None and not (np.isfinite(d.clearance) and d.clearance > 0):
                raise RotorError(f"disks.{k}.clearance", f"must be a positive length in m, got {d.clearance}")
            if d.node in seen:
                raise RotorError(f"disks.{k}.node", f"node {d.node} already has disk {seen[d.node]}")
            seen[d.node] = k
        seen = {}
        for k, b in enumerate(self.bearings):
            if b.node in seen:
                raise RotorError(f"bearings.{k}.node", f"node {b.node} already has bearing {seen[b.node]}")
            seen[b.node] = k
            # a FlexibleBearing checks its own coefficients when it is made
            if isinstance(b, RigidSupport):
                if b.kind not in ("pinned", "clamped"):
                    raise RotorError(f"bearings.{k}.kind", f"unknown rigid support kind {b.kind!r}")
        for kind, items in (("disks", self.disks), ("contacts", self.contacts)):
            for k, d in enumerate(items):
                if d.node in seen and isinstance(self.bearings[seen[d.node]], RigidSupport):
                    raise RotorError(f"{kind}.{k}.node", f"node {d.node} is a rigid support: a "
                                     f"{kind[:-1]} there cannot move")
        self._check_contacts()
        if self.damping.has_internal and any(isinstance(b, (FlexibleBearing, JournalBearing)) for b in self.bearings):
            key = "damping.internal_ratio" if self.damping.internal_ratio else "damping.internal_alpha_c"
            raise RotorError(key, "internal damping together with flexible bearings is not supported: its modal "
                             "and Rayleigh forms are built on the stiffness at rest, which would damp the bearing "
                             "springs too, not only the shaft's deformation")
        if self.is_speed_dependent and self.damping.external_ratio:
            raise RotorError("damping.external_ratio", "with speed-tabulated bearing coefficients the ratio D_a "
                             "has no single first mode at rest to refer to; give external_coefficient (N s/m)")
        for k, c in enumerate(self.cracks):
            if not (0 <= c.element < len(self.elements)) or int(c.element) != c.element:
                raise RotorError(f"cracks.{k}.element", f"element {c.element} does not exist (the shaft has "
                                 f"elements 0..{len(self.elements) - 1})")
            try:
                c.compliance(self.elements[c.element])
            except ValueError as err:
                raise RotorError(f"cracks.{k}", str(err).split(": ", 1)[-1]) from None
        self._check_rigid_body()

    def _check_contacts(self) -> None:
        """Each stator contact has its values, a node of its own, and mass there on a massless shaft."""
        at: dict[int, int] = {}
        heavy = {p.node for p in self.disks + self.point_masses} | {
            b.node for b in self.bearings if getattr(b, "mass", 0.0) or getattr(b, "pedestal_mass", 0.0)}
        for k, c in enumerate(self.contacts):
            bad = c.problem()
            if bad is not None:
                raise RotorError(f"contacts.{k}.{bad[0]}", bad[1])
            if c.node in at:
                raise RotorError(f"contacts.{k}.node", f"node {c.node} already has contact {at[c.node]}")
            at[c.node] = k
            if self.shaft_model == "massless" and c.node not in heavy:
                raise RotorError(f"contacts.{k}.node", f"node {c.node} has no mass of its own on a massless shaft "
                                 "(its coordinates are condensed out); put the contact at a disk, a point mass or a "
                                 "bearing with mass, or use [model] shaft = \"distributed\"")

    def _check_layer(self, k: int, layer) -> None:
        """A layer names an element of the shaft and has its length, a section and a material."""
        n = len(self.elements)
        if not (0 <= layer.element < n) or int(layer.element) != layer.element:
            raise RotorError(f"layers.{k}.element", f"element {layer.element} does not exist (the shaft has "
                             f"elements 0..{n - 1})")
        e, length = layer.shaft, self.elements[int(layer.element)].length
        if not (np.isfinite(e.length) and abs(e.length - length) <= 1e-12 * length):
            raise RotorError(f"layers.{k}.length", f"a layer has the length of its element ({length} m), "
                             f"got {e.length}")
        if not (np.isfinite(e.material.young_modulus) and 0 < e.material.young_modulus < 1e13):
            raise RotorError(f"layers.{k}.material", f"young_modulus must be positive and below 1e13 Pa, got "
                             f"{e.material.young_modulus}")
        lo, _ = e.section.principal_moments
        if not (np.isfinite(lo) and lo > 0):
            raise RotorError(f"layers.{k}.section", "the section's second moments must be positive")
        if not np.isfinite(e.orientation):
            raise RotorError(f"layers.{k}.orientation_deg", "must be finite")

    def cracked_mesh(self) -> list[tuple]:
        """``(crack, sub-element, node_a, node_b, position)`` for every crack: the sub-element of the mesh
        (:meth:`mesh`) it lies on and where along it (a crack on a division's boundary goes to the left one).
        """
        first, k = [], 0
        for n in self.divisions:
            first.append(k)
            k += n
        mesh = self.mesh()
        out = []
        for c in self.cracks:
            n = self.divisions[c.element]
            j = min(int(c.position * n), n - 1)
            sub, a, b = mesh[first[c.element] + j]
            out.append((c, sub, a, b, c.position * n - j))
        return out

    def _check_rigid_body(self) -> None:
        """A support layout that leaves a rigid-body mode is an error, not a singular matrix.

        Whether a mechanism exists depends on the layout only.  The connected shaft's stiffness
        vanishes on its rigid motions alone, in each plane ``w = a + b x`` with slope ``b``
        (``zeta, -phi_eta`` and ``eta, phi_zeta``), so there is a mechanism where some ``(a, b)``
        moves no held DOF and no bearing spring: the constraint rows (``[1, x]`` for a held or sprung
        translation, ``[0, 1]`` for a held slope, x scaled by the length) are rank deficient.  Two
        small matrices, whatever the mesh.
        """
        x = self.node_positions / max(self.total_length, 1e-300)
        rows: dict[int, list] = {0: [], 1: []}  # plane 0: (zeta, phi_eta), plane 1: (eta, phi_zeta)
        for b in self.bearings:
            held = [0, 1] if isinstance(b, (FlexibleBearing, JournalBearing)) else [int(d) for d in b.fixed_dofs]
            for d in held:
                plane = 0 if d in (0, 3) else 1
                rows[plane].append([1.0, x[b.node]] if d in (0, 1) else [0.0, 1.0])
        for held_rows in rows.values():
            g = np.array(held_rows, dtype=float).reshape(-1, 2)
            s = np.linalg.svd(g, compute_uv=False) if g.size else np.zeros(0)
            if s.size < 2 or s[-1] <= 1e-9 * s[0]:
                raise RotorError("bearings", "the support layout leaves the shaft free to move as a rigid body "
                                 "(two pinned supports, one clamped support or flexible bearings are needed)")

    # ---------------------------------------------------------------- assembly
    def dof(self, node: int, name: str) -> int:
        """Index of a node DOF in the full (unconstrained) numbering."""
        return 4 * node + DOF_NAMES.index(name)

    def fixed_dofs(self) -> list[int]:
        out: list[int] = []
        for b in self.bearings:
            if isinstance(b, RigidSupport):
                out.extend(4 * b.node + d for d in b.fixed_dofs)
        return sorted(out)

    def free_dofs(self) -> list[int]:
        fixed = set(self.fixed_dofs())
        return [i for i in range(4 * self.n_mesh_nodes) if i not in fixed]

    # ----------------------------------------------------------- convenience
    @property
    def options(self) -> ModelOptions:
        """The ``[model]`` options, typed (:class:`~anisorotor.model.options.ModelOptions`)."""
        return ModelOptions.from_dict(self.model)

    @property
    def is_speed_dependent(self) -> bool:
        """Whether a part's coefficients are tabulated over speed (a journal bearing, a seal)."""
        return any(isinstance(b, (FlexibleBearing, JournalBearing)) and b.is_speed_dependent for b in self.bearings)

    def at_speed(self, speed: float) -> "Rotor":
        """The rotor with every tabulated coefficient taken at ``speed`` (rad/s): constant parts.  A journal
        bearing becomes its linearization at its static equilibrium there (:meth:`journal_loads`).

        Examples
        --------
        >>> from anisorotor import load_case
        >>> r = load_case("model3")
        >>> r.is_speed_dependent, r.at_speed(100.0) is r
        (False, True)
        """
        if not self.is_speed_dependent:
            return self
        loads = self.journal_loads()
        return replace(self, bearings=[
            b.at_speed(speed) if isinstance(b, FlexibleBearing)
            else b.linearized(speed, loads[k]) if isinstance(b, JournalBearing) and not b.nonlinear else b
            for k, b in enumerate(self.bearings)])

    def with_nonlinear_journals(self) -> "Rotor":
        """The rotor whose journal bearings leave their film out of its equations (their mass stays): the
        time integration adds the film's nonlinear force (:class:`~anisorotor.model.journal.JournalBearing`).
        """
        if not any(isinstance(b, JournalBearing) and not b.nonlinear for b in self.bearings):
            return self
        loads = self.journal_loads()
        return replace(self, bearings=[replace(b, nonlinear=True, load=loads[k]) if isinstance(b, JournalBearing)
                                       else b for k, b in enumerate(self.bearings)])

    def journal_loads(self) -> dict[int, float]:
        """The static load (N) of each journal bearing by its index in :attr:`bearings`
        (:meth:`_find_journal_loads`, found when the rotor is made).
        """
        return dict(self._journal_loads)

    def _find_journal_loads(self) -> dict[int, float]:
        """The static load (N, along +z) of each journal bearing, by its index in :attr:`bearings`.

        A bearing's own ``load`` where given.  Otherwise the rotor's weight carried by its two bearings,
        statically determinate whatever the shaft: with ``F`` the weight (N) of every part with mass (the
        shaft where it is distributed, disks, point masses, bearing masses) and ``M`` its moment about
        ``x = 0``, both from the parts' own consistent gravity loads, the bearings at ``x_a``, ``x_b`` carry
        ``(F x_b - M) / (x_b - x_a)`` and ``(M - F x_a) / (x_b - x_a)``.  With more than two bearings the
        reactions depend on the stiffness of the shaft and of the bearings themselves (and, for a linearized
        film, on the loads being sought), so each journal bearing's load must then be given.
        """
        out: dict[int, float] = {}
        missing: list[int] = []
        for k, b in enumerate(self.bearings):
            if isinstance(b, JournalBearing):
                if b.load is None:
                    missing.append(k)
                else:
                    out[k] = float(b.load)
        if not missing:
            return out
        k = missing[0]
        if len(self.bearings) != 2:
            raise RotorError(f"bearings.{k}.load", f"the rotor has {len(self.bearings)} bearings, so their static "
                             "reactions depend on the stiffness of the shaft and the bearings; give the journal "
                             "bearing's load (N)")
        if not (self.gravity > 0):
            raise RotorError(f"bearings.{k}.load", f"with gravity = {self.gravity} the rotor's weight loads no "
                             "bearing; give the journal bearing's load (N)")
        force, moment = self._weight_resultant()
        (xa, xb) = (self.mesh_node_positions[b.node] for b in self.bearings)
        reactions = ((force * xb - moment) / (xb - xa), (moment - force * xa) / (xb - xa))
        for j in missing:
            if not reactions[j] > 0:
                raise RotorError(f"bearings.{j}.load", f"the rotor's weight loads this bearing with "
                                 f"{reactions[j]:.4g} N (it would lift off its film); give its load (N)")
            out[j] = float(reactions[j])
        return out

    def _weight_resultant(self) -> tuple[float, float]:
        """The weight ``F`` (N, along +z) of every part with mass and its moment ``M`` (N m) about x = 0,
        from each part's consistent gravity loads at phase 0 (forces on zeta; moments on phi_eta = -zeta').
        """
        opts, g = self.options, self.gravity
        parts = [e.terms(a, b, opts, g) for e, a, b in self.mesh() + self.layer_mesh()]
        parts += [d.terms(g) for d in self.disks] + [p.terms(g) for p in self.point_masses]
        x = self.mesh_node_positions
        force = moment = 0.0
        for t in parts:
            load = t.loads.get("g_c")
            if load is None:
                continue
            for (node, name), v in zip(t.dofs, load):
                if name == "zeta":
                    force += v
                    moment += v * x[node]
                elif name == "phi_eta":  # a rigid tilt zeta = b x has phi_eta = -b
                    moment -= v
        for b in self.bearings:  # a bearing's housing moves with the node: its film carries it
            m = getattr(b, "mass", 0.0)
            force += m * g
            moment += m * g * x[b.node]
        return float(force), float(moment)

    def with_damping(self, damping: Damping) -> "Rotor":
        return replace(self, damping=damping)


