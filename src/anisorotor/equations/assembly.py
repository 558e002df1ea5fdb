"""The one assembly: every part of a rotor into the equations of motion, in either frame.

This is the only code that reads a rotor's parts.  Each part gives its
:class:`~anisorotor.model.elements.Terms` (constant matrices in the frame it is at rest
in, and its loads); :func:`~anisorotor.equations.frames.to_frame` turns them
into the frame asked for; they are added into the matrices of all node DOFs
(Fig. 3.1's numbering: four per node, ``zeta, eta, phi_zeta, phi_eta``), and the
DOFs of rigid supports are removed.  Where each matrix comes from, in one look:

* mass, gyroscopic (``D1``), centrifugal (``K2``) and angular-acceleration
  (``K3``) terms: :func:`anisorotor.model.elements.rigid_body_matrices` (Eqs. 2.71,
  2.75), used by :meth:`Disk.matrices`, :meth:`ShaftElement.matrices` and
  :meth:`PointMass.terms`;
* shaft stiffness: :meth:`ShaftElement.stiffness` (Eq. 2.35) or its Timoshenko form;
* bearings: :meth:`FlexibleBearing.terms` (Eqs. 2.102-2.103; in the rotating
  frame Eqs. 2.104-2.108 come out of the frame change);
* external damping: :meth:`Disk.external_damping_terms` (Eqs. 2.64-2.67);
  internal damping: :mod:`anisorotor.equations.damping` (Eqs. 2.56-2.61).
"""

from __future__ import annotations

import numpy as np

from anisorotor.model.elements import DOF_NAMES, PEDESTAL_NAMES, FlexibleBearing, RigidSupport, Terms, node_dofs
from anisorotor.model.journal import JournalBearing
from anisorotor.equations.frames import check_frame, clean_phase_parts, to_frame
from anisorotor.equations.system import COEFFICIENTS, FORCES, LinearSystem

__all__ = ["assemble", "part_terms", "scatter", "disk_damping_terms", "is_time_invariant", "crack_strain_rows"]

_ROUND_TOL = 1e-12


def _shaft_is_round(rotor) -> bool:
    for e in rotor.elements + [layer.shaft for layer in rotor.layers]:
        lo, hi = e.section.principal_moments
        if abs(hi - lo) > _ROUND_TOL * hi or abs(e.section.i_eta_zeta_star) > _ROUND_TOL * hi:
            return False
    return True


def is_time_invariant(rotor, frame: str) -> bool:
    """Whether the rotor's equations are time-invariant in ``frame`` (Table 1.1).

    Rotating frame: no anisotropic flexible bearing (one whose K and C are not of
    the form ``a I + b S``).  Fixed frame: a round shaft and round disks (then
    internal damping, built from the rotor at rest, is isotropic too).  A breathing crack makes
    both frames periodic; an open one is a rotating asymmetry (time-invariant there).

    Examples
    --------
    >>> from anisorotor import load_case
    >>> r = load_case("model3")
    >>> is_time_invariant(r, "rotating"), is_time_invariant(r, "fixed")
    (True, False)
    """
    check_frame(frame)
    cracks = [c for c in rotor.cracks if c.depth > 0.0]
    if any(c.breathing != "open" for c in cracks):
        return False
    if frame == "rotating":
        return not any(isinstance(b, (FlexibleBearing, JournalBearing)) and not b.is_isotropic for b in rotor.bearings)
    return _shaft_is_round(rotor) and all(d.is_round for d in rotor.disks) and not cracks


def part_terms(rotor, without: frozenset = frozenset()) -> list[Terms]:
    """The terms of every part of ``rotor``: shaft mesh and its layers, cracks, disks, point masses, bearings
    (but the bearings numbered in ``without``).
    """
    opts, g = rotor.options, rotor.gravity
    out = [e.terms(a, b, opts, g) for e, a, b in rotor.mesh() + rotor.layer_mesh()]
    out += [crack_terms(c, e, a, b, x, opts, k) for k, (c, e, a, b, x) in enumerate(rotor.cracked_mesh())]
    out += [d.terms(g) for d in rotor.disks]
    out += [p.terms(g) for p in rotor.point_masses]
    out += [b.terms(g) for k, b in enumerate(rotor.bearings)
            if isinstance(b, (FlexibleBearing, JournalBearing)) and k not in without]
    return out


def crack_terms(crack, element, node_a: int, node_b: int, position: float, options, index: int | None = None
                ) -> Terms:
    """A crack's breathing stiffness loss on its (sub-)element, against that element's own closed
    stiffness for the ``[model]`` options (:meth:`anisorotor.model.cracks.Crack.terms`); ``index`` its place
    in ``rotor.cracks``.
    """
    closed = element.terms(node_a, node_b, options).mats["K0"]
    return crack.terms(element, closed, node_a, node_b, position, index)


def crack_strain_rows(rotor) -> dict[int, tuple[list, np.ndarray]]:
    """The strain at the mouth of each response-driven crack (``breathing = "response"``) as a row on its
    sub-element's coordinates: ``{index: (dofs, row)}``, ``eps_m = row . q[dofs]``
    (:meth:`anisorotor.model.cracks.Crack.strain_row`); ``index`` the crack's place in ``rotor.cracks``.
    """
    out = {}
    for k, (c, e, a, b, x) in enumerate(rotor.cracked_mesh()):
        if c.breathing == "response":
            closed = e.terms(a, b, rotor.options).mats["K0"]
            out[k] = (node_dofs(a) + node_dofs(b), c.strain_row(e, closed, x))
    return out


def disk_damping_terms(rotor) -> list[Terms]:
    """Every disk's external damping terms for a unit coefficient (the rotor's d_a scales them)."""
    return [d.external_damping_terms(1.0) for d in rotor.disks]


class SpeedAssembly:
    """The assembly of a rotor whose bearings are tabulated over speed: every other part's terms placed once,
    the tabulated bearings' terms at each speed added to them: :func:`assemble` of the rotor at that speed, the
    same blocks summed, bit for bit where no flexible bearing that is not tabulated follows a tabulated one in
    ``rotor.bearings`` (else in another order: equal to round-off).

    Examples
    --------
    >>> import numpy as np
    >>> from anisorotor import load_case
    >>> rotor = load_case("cross-coupled")
    >>> fast = SpeedAssembly(rotor, "fixed")(rotor.at_speed(250.0))
    >>> bool(np.array_equal(fast.mats["K0"], assemble(rotor.at_speed(250.0), "fixed").mats["K0"]))
    True
    """

    def __init__(self, rotor, frame: str, sparse: bool = False):
        self.frame, self.sparse = check_frame(frame), sparse
        self.dofs = free_dofs(rotor)
        self._moving = frozenset(k for k, b in enumerate(rotor.bearings) if getattr(b, "is_speed_dependent", False))
        self._fixed = _collect(part_terms(rotor, self._moving), self.dofs, self.frame)

    def __call__(self, rotor) -> LinearSystem:
        """The full equations of ``rotor`` (this one's at a speed) in the frame."""
        blocks = {k: list(v) for k, v in self._fixed[0].items()}
        forces = {k: list(v) for k, v in self._fixed[1].items()}
        moving = [b.terms(rotor.gravity) for k, b in enumerate(rotor.bearings) if k in self._moving]
        _collect(moving, self.dofs, self.frame, (blocks, forces))
        mats, loads = _summed_parts(blocks, forces, len(self.dofs), self.sparse)
        dofs = self.dofs
        return LinearSystem(mats, loads if self.frame == "rotating" else {}, dofs, None, self.frame, list(dofs))

    def tabulated(self, rotor) -> tuple[list, dict]:
        """The tabulated bearings' own terms of ``rotor`` (this one's at a speed): their free coordinates (in the
        order of :attr:`dofs`) and their coefficient matrices on those alone, phase parts included.
        """
        moving = [b.terms(rotor.gravity) for k, b in enumerate(rotor.bearings) if k in self._moving]
        labels = {d for t in moving for d in t.dofs}
        dofs = [d for d in self.dofs if d in labels]
        blocks, _ = _collect(moving, dofs, self.frame)
        return dofs, clean_phase_parts(_summed(blocks, len(dofs), False))


def scatter(terms: list[Terms], dofs: list, frame: str, sparse: bool = False) -> tuple[dict, dict]:
    """Sum ``terms`` into matrices on the coordinates ``dofs`` in ``frame`` (their loads: rotating frame).

    Each part's block is collected as triplets and summed once: dense arrays (one ``bincount`` over the
    flat indices of every coefficient: a small model's assembly costs microseconds, not a sparse
    matrix's set-up), or with ``sparse`` scipy.sparse CSR matrices (every coefficient and phase part; a
    large model's matrices are banded).  Parts that are the same but for their node numbers (the
    sub-elements of a divided element, a uniform shaft) are turned into another frame once.
    """
    return _summed_parts(*_collect(terms, dofs, frame), len(dofs), sparse)


def _collect(terms: list[Terms], dofs: list, frame: str, into: tuple | None = None) -> tuple[dict, dict]:
    """The blocks ``(flat indices, values)`` of each coefficient and the loads' ``(rows, values)`` of ``terms``
    on ``dofs`` in ``frame``, appended to ``into`` (a ``(blocks, forces)`` pair) or to new ones.
    """
    index = {d: i for i, d in enumerate(dofs)}
    blocks: dict[str, list] = {k: [] for k in COEFFICIENTS} if into is None else into[0]
    forces: dict[str, list] = {} if into is None else into[1]
    turned: dict[tuple, dict] = {}
    for t in terms:
        keep, rows, flat = _placement(index, t.dofs)
        if keep.size == 0:
            continue
        if t.frame == frame:
            mats = to_frame(t.mats, t.dofs, t.frame, frame)
        else:
            shape = _shape_key(t, frame)
            if shape not in turned:
                turned[shape] = to_frame(t.mats, t.dofs, t.frame, frame)
            mats = turned[shape]
        names = list(mats)
        vals = np.stack([mats[k] for k in names])
        vals = (vals if keep.size == len(t.dofs) else vals[:, keep[:, None], keep[None, :]]).reshape(len(names), -1)
        for k, v in zip(names, vals):
            blocks.setdefault(k, []).append((flat, v))
        for key, f in t.loads.items():
            forces.setdefault(key, []).append((rows, np.asarray(f, dtype=float)[keep]))
    return blocks, forces


def _summed_parts(blocks: dict, forces: dict, n: int, sparse: bool) -> tuple[dict, dict]:
    """The matrices (phase parts cleaned) and loads of collected blocks (:func:`_collect`)."""
    loads = {k: np.zeros(n) for k in FORCES}
    for key, parts in forces.items():
        rows, vals = (np.concatenate(x) for x in zip(*parts))
        loads[key] = loads[key] + np.bincount(rows, vals, minlength=n)
    return clean_phase_parts(_summed(blocks, n, sparse)), loads


def _summed(blocks: dict, n: int, sparse: bool) -> dict:
    """Each coefficient's blocks ``(flat index r n + c, values)`` summed into an (n, n) matrix."""
    parts = {k: (np.concatenate([f for f, _ in b]), np.concatenate([v for _, v in b])) if b
             else (np.zeros(0, int), np.zeros(0)) for k, b in blocks.items()}
    if sparse:
        import scipy.sparse  # 0.4 s to import: where a large model's sparse assembly starts, not for a dense one

        return {k: scipy.sparse.coo_matrix((v, (f // n, f % n)), shape=(n, n)).tocsr() for k, (f, v) in parts.items()}
    keys = list(parts)
    flat = np.concatenate([f + i * n * n for i, (f, _) in enumerate(parts.values())])
    out = np.bincount(flat, weights=np.concatenate([v for _, v in parts.values()]), minlength=len(keys) * n * n)
    return dict(zip(keys, out.reshape(len(keys), n, n)))


def _placement(index: dict, part_dofs: list):
    """Where a part's coordinates ``part_dofs`` sit among the coordinates numbered by ``index``: the part's
    indices kept (those numbered), their rows and the flat indices ``r n + c`` of its kept block, row by row.
    """
    idx = [index.get(d, -1) for d in part_dofs]
    keep = np.array([i for i, j in enumerate(idx) if j >= 0], dtype=int)
    rows = np.array([idx[i] for i in keep], dtype=int)
    return keep, rows, (rows[:, None] * len(index) + rows[None, :]).ravel()


def _shape_key(t: Terms, frame: str) -> tuple:
    """What :func:`~anisorotor.equations.frames.to_frame` of a part depends on: its frames, its
    matrices and its coordinates' names in pairs, with the nodes numbered in their order in the part.
    """
    nodes: dict = {}
    labels = tuple((nodes.setdefault(node, len(nodes)), name) for node, name in t.dofs)
    mats = tuple((k, np.asarray(v, dtype=float).tobytes()) for k, v in sorted(t.mats.items()))
    return t.frame, frame, labels, mats


def all_node_dofs(rotor) -> list[tuple[int, str]]:
    """Labels of every node DOF of the mesh, in the full numbering (4 per node)."""
    return [(i, name) for i in range(rotor.n_mesh_nodes) for name in DOF_NAMES]


def free_dofs(rotor) -> list[tuple[int, str]]:
    """The node DOFs that no rigid support holds, then the coordinates of bearing pedestals."""
    fixed = {(b.node, DOF_NAMES[d]) for b in rotor.bearings if isinstance(b, RigidSupport) for d in b.fixed_dofs}
    pedestals = [(b.node, name) for b in rotor.bearings if isinstance(b, FlexibleBearing) and b.has_pedestal
                 for name in PEDESTAL_NAMES]
    return [d for d in all_node_dofs(rotor) if d not in fixed] + pedestals


def assemble(rotor, frame: str = "rotating", sparse: bool = False) -> LinearSystem:
    """The full equations of ``rotor`` in ``frame``: every part, supports applied, nothing condensed.

    Bearing damping is a part's term and is included; the rotor's internal and
    external :class:`~anisorotor.model.damping.Damping` is added after condensation
    (:func:`anisorotor.equations.pipeline.add_damping`).  Loads are carried in the
    rotating frame only.  ``sparse``: the matrices as scipy.sparse CSR (see :func:`scatter`).

    Examples
    --------
    >>> from anisorotor import load_case
    >>> rot, fix = assemble(load_case("model3")), assemble(load_case("model3"), "fixed")
    >>> rot.n, rot.is_periodic, fix.is_periodic
    (8, False, True)
    """
    check_frame(frame)
    dofs = free_dofs(rotor)
    mats, loads = scatter(part_terms(rotor), dofs, frame, sparse)
    return LinearSystem(mats, loads if frame == "rotating" else {}, dofs, None, frame, list(dofs))
