"""Time-periodic rotors: phase-wise static condensation and the fixed frame (Secs. 2.6, 2.8, Table 1.1).

With anisotropic flexible bearings the rotating-frame matrices depend on time
through the phase ``phi = Omega t`` only, via ``cos 2phi`` and ``sin 2phi``
(Eqs. 2.104-2.108); they are periodic with ``T = pi / Omega``.  Massless
bearing DOFs have rows ``C21 q_W + C22(phi) q_L = 0``; condensing them
(Eqs. 2.116-2.120) gives retained matrices that are rational, not
trigonometric, functions of the phase: ``C11 - C12 C22(phi)^-1 C21``.  This
module evaluates them exactly on any grid of phases (batched), which is what the
Floquet analysis and the time integration need: the condensed matrices depend
on the phase alone, so one evaluation on a phase grid serves every speed.

Bearing damping on a massless bearing node makes its rows first order,
``D22 q_L' + C21 q_W + C22 q_L = 0`` (Eq. 2.111 with ``M_L = 0``): those
coordinates are kept as first-order states ``q_d`` of the state vector
``x = (q_m, q_m', q_d)`` (see :meth:`PhaseMatrices.state_matrix`); the purely
elastic massless DOFs are condensed statically.

The fixed frame (Table 1.1) is built physically, not by a change of
variables: in it the shaft's principal axes stand at ``beta_k + phi``, so the
shaft stiffness is ``T K_W T^T`` evaluated from the elements at the turned
orientation; disks carry ``m I``, ``Theta_a I`` and the gyroscopic
``-Theta_p Omega SKEW`` only; the bearings are the constant ``diag(c_z, c_y)``
and ``diag(d_z, d_y)`` of Eqs. 2.102-2.103; internal damping, which acts on
the deformation velocity in the rotating frame, becomes ``T D_i T^T`` with the
circulatory part ``-Omega T D_i S T^T``; external damping acts on the absolute
velocity, ``d_a`` on the disk translations.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .damping import Damping
from .elements import DOF_NAMES, SKEW, FlexibleBearing, RigidSupport
from .rotor import external_damping_terms
from .system import COEFFICIENTS, PHASE_KEYS, LinearSystem

__all__ = ["PhaseMatrices", "PeriodicSystem", "condensed_at_phase", "needs_phase_condensation",
           "frame_system", "fixed_frame_system", "default_frame", "is_time_invariant", "FRAMES"]

FRAMES = ("rotating", "fixed")
_REL_ZERO = 1e-12


# ------------------------------------------------------------------ helpers
def _phase_value(mats: dict, key: str, phases: np.ndarray) -> np.ndarray:
    """``X + Xc cos 2phi + Xs sin 2phi`` on ``phases``: (P, n, n)."""
    x = np.broadcast_to(mats[key], (phases.size,) + mats[key].shape).copy()
    if key in PHASE_KEYS and key + "c" in mats:
        c = np.cos(2.0 * phases)[:, None, None]
        s = np.sin(2.0 * phases)[:, None, None]
        x = x + c * mats[key + "c"] + s * mats[key + "s"]
    return x


def _massless_sets(full: LinearSystem):
    """(retained, static massless, first-order massless) index arrays of a full system."""
    m = full.mats["M"]
    massless = np.flatnonzero(~np.any(m != 0.0, axis=1))
    dmp = sum(np.abs(full.mats[k]) for k in ("D0", "D0c", "D0s", "D1") if k in full.mats)
    damped = np.array([i for i in massless if np.any(dmp[i, :]) or np.any(dmp[:, i])], dtype=int)
    static = np.setdiff1d(massless, damped)
    keep = np.setdiff1d(np.arange(full.n), static)
    for key in ("K1", "K1c", "K1s", "K2", "K3", "D0", "D0c", "D0s", "D1"):
        x = full.mats.get(key)
        if x is not None and static.size and (np.any(x[static, :]) or np.any(x[:, static])):
            raise ValueError(f"static condensation: massless DOFs carry {key}")
    return keep, static, damped


def needs_phase_condensation(full: LinearSystem) -> bool:
    """True when the massless block of ``full`` varies with the phase (Sec. 2.8's warning)
    or carries damping (first-order bearing states)."""
    keep, s, d = _massless_sets(full)
    if d.size:
        return True
    if s.size == 0:
        return False
    for k in ("K0c", "K0s"):
        x = full.mats.get(k)
        if x is not None and (np.any(x[np.ix_(s, s)]) or np.any(x[np.ix_(keep, s)])):
            return True
    return False


def _rotation_blocks(dofs: list, phases: np.ndarray) -> np.ndarray:
    """T(phi) (P, n, n): fixed = T rotating on coordinates labelled (node, name), Eq. 2.4.

    ``z = zeta cos phi - eta sin phi``, ``y = zeta sin phi + eta cos phi``; the
    rotation pair (phi_zeta, phi_eta) turns the same way.
    """
    n = len(dofs)
    t = np.zeros((phases.size, n, n))
    c, s = np.cos(phases), np.sin(phases)
    index = {d: i for i, d in enumerate(dofs)}
    for i, (node, name) in enumerate(dofs):
        if name in ("zeta", "phi_zeta"):
            other = "eta" if name == "zeta" else "phi_eta"
            j = index.get((node, other))
            if j is None:
                raise ValueError(f"frame transformation: node {node} keeps {name} but not {other}")
            t[:, i, i], t[:, i, j] = c, -s
            t[:, j, i], t[:, j, j] = s, c
    return t


def _skew_blocks(dofs: list) -> np.ndarray:
    """S: the block-diagonal SKEW on (zeta, eta) and (phi_zeta, phi_eta) pairs."""
    return _rotation_blocks(dofs, np.array([np.pi / 2]))[0]


# ------------------------------------------------------------ phase matrices
@dataclass
class PhaseMatrices:
    """Condensed coefficient matrices of a periodic rotor on a grid of phases.

    ``M q'' + D q' + C q = p`` at each phase ``phi_k`` with
    ``D = D0[k] + Omega D1[k]`` and ``C = K0[k] + Omega K1[k] + Omega^2 K2[k] + alpha K3[k]``.

    Attributes
    ----------
    phases : ndarray (P,)
        Rotation angles phi (rad); the matrices have period pi in phi.
    M : ndarray (n, n)
        Mass matrix (constant).  Rows of first-order coordinates are zero.
    D0, D1, K0, K1, K2, K3 : ndarray (P, n, n)
    forces : dict
        ``f2, f3, f1, g_c, g_s`` on the retained coordinates (massless rows carry none).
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
        return self.M.shape[0]

    @property
    def n_state(self) -> int:
        return 2 * self.n - self.first_order.size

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
        minv = np.linalg.inv(self.M[np.ix_(m, m)])
        shape = d.shape[:-2]
        a = np.zeros(shape + (2 * nm + nd, 2 * nm + nd))
        a[..., :nm, nm:2 * nm] = np.eye(nm)
        mm, dd = np.ix_(m, m), np.ix_(fo, fo)
        if nd == 0:
            a[..., nm:, :nm] = -minv @ c[..., mm[0], mm[1]]
            a[..., nm:, nm:] = -minv @ d[..., mm[0], mm[1]]
            return a
        dm, md = np.ix_(fo, m), np.ix_(m, fo)
        d_dd = d[..., dd[0], dd[1]]
        try:
            g = -np.linalg.solve(d_dd, np.concatenate([c[..., dm[0], dm[1]], d[..., dm[0], dm[1]],
                                                         c[..., dd[0], dd[1]]], axis=-1))
        except np.linalg.LinAlgError:
            raise ValueError("bearings: a massless bearing with damping needs damping in both "
                             "directions (damping_z and damping_y), or a mass") from None
        # q_d' = g @ (q_m, q_m', q_d)
        a[..., 2 * nm:, :] = g
        # q_m'' = -M^-1 (C_mm q_m + D_mm q_m' + C_md q_d + D_md q_d')
        rhs = np.concatenate([c[..., mm[0], mm[1]], d[..., mm[0], mm[1]], c[..., md[0], md[1]]], axis=-1)
        rhs = rhs + d[..., md[0], md[1]] @ g
        a[..., nm:2 * nm, :] = -minv @ rhs
        return a

    def state_coefficients(self):
        """A0, A1, A2 (P, N, N) with ``A(Omega) = A0 + Omega A1 + Omega^2 A2`` at zero acceleration.

        ``A`` is a quadratic polynomial in Omega at each phase (D linear, C
        quadratic, the first-order rows linear); three speeds determine it exactly.
        """
        a = self.state_matrix(np.array([0.0, 1.0, -1.0]))
        a0 = a[0]
        a1 = 0.5 * (a[1] - a[2])
        a2 = 0.5 * (a[1] + a[2]) - a0
        return a0, a1, a2

    def trace_coefficients(self):
        """tr A0, tr A1, tr A2 (P,): Liouville's formula needs ``int tr A dt``."""
        a0, a1, a2 = self.state_coefficients()
        return (np.trace(a0, axis1=-2, axis2=-1), np.trace(a1, axis1=-2, axis2=-1),
                np.trace(a2, axis1=-2, axis2=-1))


def _condense(full: LinearSystem, phases: np.ndarray) -> PhaseMatrices:
    """Static condensation of the massless elastic DOFs at every phase (Eqs. 2.117-2.120)."""
    phases = np.atleast_1d(np.asarray(phases, dtype=float)).ravel()
    keep, s, d = _massless_sets(full)
    vals = {k: _phase_value(full.mats, k, phases) for k in COEFFICIENTS}
    k0 = vals["K0"]
    nk = keep.size
    expand_local = np.zeros((phases.size, full.n, nk))
    expand_local[:, keep, np.arange(nk)] = 1.0
    out = {k: v[:, keep][:, :, keep] for k, v in vals.items()}
    if s.size:
        kss = k0[:, s][:, :, s]
        ksm = k0[:, s][:, :, keep]
        x = -np.linalg.solve(kss, ksm)  # q_L = -C22^-1 C21 q_W, Eq. 2.118
        out["K0"] = out["K0"] + k0[:, keep][:, :, s] @ x  # C11 - C12 C22^-1 C21, Eq. 2.120
        expand_local[:, s, :] = x
    expand = expand_local if full.expand is None else full.expand @ expand_local
    dofs = [full.dofs[i] for i in keep]
    first = np.array([int(np.flatnonzero(keep == i)[0]) for i in d], dtype=int)
    return PhaseMatrices(phases, full.mats["M"][np.ix_(keep, keep)], out["D0"], out["D1"], out["K0"],
                         out["K1"], out["K2"], out["K3"], {k: v[keep] for k, v in full.forces.items()},
                         dofs, first, expand, full.frame, full.all_dofs or full.dofs)


# --------------------------------------------------------------- the frames
def _clean_phase_parts(mats: dict) -> dict:
    """Zero phase parts that are round-off (round shafts turned by phi)."""
    for k in PHASE_KEYS:
        if k + "c" not in mats:
            continue
        scale = max(np.max(np.abs(mats[k])), 1e-300)
        for s in "cs":
            if np.max(np.abs(mats[k + s])) <= _REL_ZERO * scale:
                mats[k + s] = np.zeros_like(mats[k + s])
    return mats


def fixed_frame_system(rotor) -> LinearSystem:
    """The fixed-frame equations of motion (Table 1.1) on the unconstrained DOFs, undamped by the
    rotor's :class:`~anisorotor.damping.Damping` (added by :func:`condensed_at_phase`).

    Coordinates per node ``z, y, phi_z, phi_y`` (labelled with the rotating names
    ``zeta, eta, phi_zeta, phi_eta`` they equal at phi = 0).  Built from the
    physics of each part (module notes); the phase parts are the shaft's:
    ``K_W(phi) = K_W,mean + K_W,c cos 2phi + K_W,s sin 2phi``, from the elements
    turned to ``beta_k + phi`` (exact: the stiffness is quadratic in cos and sin
    of the orientation).  Forces are not carried over (zero): the fixed frame
    serves the homogeneous (stability) problem.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> fx = fixed_frame_system(load_case("model3"))
    >>> fx.frame, fx.is_periodic, fx.n
    ('fixed', True, 8)
    """
    if rotor.model and rotor.model.get("shaft", "massless") != "massless":
        raise ValueError("model.shaft: the fixed-frame formulation supports the massless shaft only")
    n = 4 * rotor.n_nodes
    mats = {key: np.zeros((n, n)) for key in COEFFICIENTS}
    for key in PHASE_KEYS:
        mats[key + "c"] = np.zeros((n, n))
        mats[key + "s"] = np.zeros((n, n))
    for i, e in enumerate(rotor.elements):
        sl = slice(4 * i, 4 * i + 8)
        k_0 = replace(e, orientation=e.orientation).stiffness()
        k_45 = replace(e, orientation=e.orientation + np.pi / 4).stiffness()
        k_90 = replace(e, orientation=e.orientation + np.pi / 2).stiffness()
        mean = 0.5 * (k_0 + k_90)
        mats["K0"][sl, sl] += mean
        mats["K0c"][sl, sl] += 0.5 * (k_0 - k_90)
        mats["K0s"][sl, sl] += k_45 - mean
    for dk in rotor.disks:
        i = 4 * dk.node
        mats["M"][i:i + 2, i:i + 2] += dk.mass * np.eye(2)
        mats["M"][i + 2:i + 4, i + 2:i + 4] += dk.axial_inertia * np.eye(2)
        mats["D1"][i + 2:i + 4, i + 2:i + 4] += -dk.polar_inertia * SKEW  # gyroscopic moment
        mats["K3"][i + 2:i + 4, i + 2:i + 4] += -dk.polar_inertia * SKEW  # Theta_p dOmega/dt
    for pm in rotor.point_masses:
        i = 4 * pm.node
        mats["M"][i:i + 2, i:i + 2] += pm.mass * np.eye(2)
    for b in rotor.bearings:
        if isinstance(b, FlexibleBearing):
            i = 4 * b.node
            mats["K0"][i:i + 2, i:i + 2] += np.diag([b.stiffness_z, b.stiffness_y])  # Eqs. 2.102-2.103
            mats["D0"][i:i + 2, i:i + 2] += np.diag([b.damping_z, b.damping_y])
            mats["M"][i:i + 2, i:i + 2] += b.mass * np.eye(2)
    _clean_phase_parts(mats)
    fixed = set(rotor.fixed_dofs())  # case nodes: a massless shaft's divisions add only massless nodes
    free = [i for i in range(n) if i not in fixed]
    mats = {k: v[np.ix_(free, free)] for k, v in mats.items()}
    forces = {k: np.zeros(len(free)) for k in ("f2", "f3", "f1", "g_c", "g_s")}
    labels = [(i // 4, DOF_NAMES[i % 4]) for i in free]
    return LinearSystem(mats, forces, labels, None, "fixed", labels)


def rotating_frame_system(rotor) -> LinearSystem:
    """The rotating-frame equations on the unconstrained DOFs, before condensation and damping."""
    mats, forces = rotor._assemble()
    free = rotor.free_dofs()
    mats = {k: v[np.ix_(free, free)] for k, v in mats.items()}
    forces = {k: v[free] for k, v in forces.items()}
    labels = [(i // 4, DOF_NAMES[i % 4]) for i in free]
    return LinearSystem(mats, forces, labels, None, "rotating", labels)


def _shaft_is_round(rotor) -> bool:
    for e in rotor.elements:
        lo, hi = e.section.principal_moments
        if abs(hi - lo) > _REL_ZERO * hi or abs(e.section.i_eta_zeta_star) > _REL_ZERO * hi:
            return False
    return True


def is_time_invariant(rotor, frame: str) -> bool:
    """Whether the rotor's equations are time-invariant in ``frame`` (Table 1.1).

    Rotating frame: no anisotropic flexible bearing.  Fixed frame: a round shaft
    (then internal damping, built from the rotor at rest, is isotropic too).

    Examples
    --------
    >>> from anisorotor import load_case
    >>> r = load_case("model3")
    >>> is_time_invariant(r, "rotating"), is_time_invariant(r, "fixed")
    (True, False)
    """
    _check_frame(frame)
    if frame == "rotating":
        return not rotor.is_periodic
    return _shaft_is_round(rotor)


def default_frame(rotor) -> str:
    """The frame in which the rotor is time-invariant, if there is one; else the rotating frame.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> default_frame(load_case("model3")), default_frame(load_case("flexible3-mu03"))
    ('rotating', 'rotating')
    """
    if is_time_invariant(rotor, "rotating"):
        return "rotating"
    if is_time_invariant(rotor, "fixed"):
        return "fixed"
    return "rotating"


def _check_frame(frame):
    if frame not in FRAMES:
        raise ValueError(f"frame: must be 'rotating' or 'fixed', got {frame!r}")


def frame_system(rotor, frame: str = "rotating") -> LinearSystem:
    """The full (uncondensed, undamped) system of ``rotor`` in ``frame``."""
    _check_frame(frame)
    return rotating_frame_system(rotor) if frame == "rotating" else fixed_frame_system(rotor)


# ------------------------------------------------------------------ damping
def _damping_parts(rotor, phase0: PhaseMatrices):
    """Internal damping D_i (rotating, on the retained coordinates at rest) and d_a."""
    dmp = rotor.damping
    if not (dmp.has_internal or dmp.has_external):
        return None, 0.0
    if phase0.first_order.size:
        raise ValueError("damping: modal (internal/external) damping with damped massless bearings is not "
                         "supported; give the bearings a mass")
    sys0 = LinearSystem({"M": phase0.M, "D0": phase0.D0[0], "D1": phase0.D1[0], "K0": phase0.K0[0],
                         "K1": phase0.K1[0], "K2": phase0.K2[0], "K3": phase0.K3[0]},
                        dict(phase0.forces), phase0.dofs, None, "rotating", phase0.dofs)
    internal = rotor.with_damping(Damping(dmp.internal_ratio, dmp.internal_alpha_m, dmp.internal_alpha_c))
    di = internal._add_damping(sys0).mats["D0"] - sys0.mats["D0"] if dmp.has_internal else None
    da = rotor.external_coefficient(sys0) if dmp.has_external else 0.0
    return di, da


def _add_rotor_damping(rotor, pm: PhaseMatrices, frame: str) -> PhaseMatrices:
    """The rotor's internal and external damping added to phase matrices in ``frame``."""
    rot0 = pm if frame == "rotating" and pm.phases.size == 1 and pm.phases[0] == 0.0 else \
        _condense(rotating_frame_system(rotor), np.array([0.0]))
    di, da = _damping_parts(rotor, rot0)
    if di is None and not da:
        return pm
    if rot0.dofs != pm.dofs:
        raise ValueError("damping: the retained coordinates differ between the frames")
    d0, k1 = pm.D0.copy(), pm.K1.copy()
    f1 = np.zeros(pm.n)
    d_a, c_a, p_a = external_damping_terms(rotor.disks, pm.dofs, da or 0.0)
    if frame == "rotating":
        if di is not None:
            d0 = d0 + di
        if da:
            d0, k1, f1 = d0 + d_a, k1 + c_a, p_a  # Eq. 2.66
    else:
        if di is not None:
            t = _rotation_blocks(pm.dofs, pm.phases)
            s = _skew_blocks(pm.dofs)
            tt = np.swapaxes(t, -1, -2)
            d0 = d0 + t @ di @ tt  # the deformation velocity is a rotating-frame quantity
            k1 = k1 - t @ di @ s @ tt
        if da:
            d0 = d0 + d_a  # absolute velocity: no circulatory part in the fixed frame
    forces = dict(pm.forces)
    forces["f1"] = forces["f1"] + f1
    return replace(pm, D0=d0, K1=k1, forces=forces)


def condensed_at_phase(model, phases, frame: str | None = None, damping: bool = True) -> PhaseMatrices:
    """Condensed coefficient matrices of a (periodic) rotor at each of ``phases`` (batched).

    Signature: ``condensed_at_phase(model, phases, frame=None, damping=True) -> PhaseMatrices``.

    Parameters
    ----------
    model : Rotor or LinearSystem
        A :class:`~anisorotor.rotor.Rotor`; or a full (uncondensed) system such
        as :func:`frame_system` gives, or a :class:`PeriodicSystem`.
    phases : array_like
        Rotation angles phi in rad (any shape; flattened).  The matrices depend
        on ``2 phi``: period pi.
    frame : {"rotating", "fixed"}, optional
        For a Rotor: the frame of the equations (default rotating).  Ignored for systems.
    damping : bool
        For a Rotor: add its internal/external damping (as ``Rotor.system`` does).

    Returns
    -------
    PhaseMatrices
        ``M`` (n, n); ``D0, D1, K0, K1, K2, K3`` (P, n, n); ``expand`` (P, n_all, n);
        ``first_order`` (massless damped bearing coordinates); ``state_matrix(speed)``.

    Examples
    --------
    >>> import numpy as np
    >>> from anisorotor import load_case
    >>> pm = condensed_at_phase(load_case("flexible3-mu03"), np.linspace(0, np.pi, 5))
    >>> pm.K0.shape, pm.state_matrix(100.0).shape
    ((5, 4, 4), (5, 8, 8))
    >>> bool(np.allclose(pm.K0[0], pm.K0[-1]))  # period pi in phi
    True
    """
    from .rotor import Rotor

    phases = np.atleast_1d(np.asarray(phases, dtype=float)).ravel()
    if isinstance(model, PeriodicSystem):
        pm = _condense(model.full, phases)
        return _apply_increments(pm, model)
    if isinstance(model, LinearSystem):
        return _condense(model, phases)
    if not isinstance(model, Rotor):
        raise TypeError(f"expected a Rotor or LinearSystem, got {type(model).__name__}")
    frame = frame or "rotating"
    pm = _condense(frame_system(model, frame), phases)
    return _add_rotor_damping(model, pm, frame) if damping else pm


def _apply_increments(pm: PhaseMatrices, psys: "PeriodicSystem") -> PhaseMatrices:
    if psys.d0_extra is None:
        return pm
    forces = dict(pm.forces)
    forces["f1"] = forces["f1"] + psys.f1_extra
    return replace(pm, D0=pm.D0 + psys.d0_extra, K1=pm.K1 + psys.k1_extra, forces=forces)


# --------------------------------------------------------- PeriodicSystem
@dataclass
class PeriodicSystem(LinearSystem):
    """A :class:`LinearSystem` whose condensation depends on the phase (massless anisotropic bearings).

    ``mats`` hold the condensed matrices at phi = 0 (the rotor at rest and t = 0,
    which is where the seed reads its natural frequencies, Sec. 2.10.2); the
    methods ``damping``, ``stiffness`` and ``state_matrix`` condense exactly at the
    ``phase`` they are given.  ``full`` is the uncondensed system.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> sys = load_case("flexible3-mu03").system()
    >>> type(sys).__name__, sys.n, sys.is_periodic
    ('PeriodicSystem', 4, True)
    >>> sys.state_matrix([100.0, 200.0], phase=0.3).shape
    (2, 8, 8)
    """

    full: LinearSystem | None = None
    first_order: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    d0_extra: np.ndarray | None = None
    k1_extra: np.ndarray | None = None
    f1_extra: np.ndarray | None = None

    @property
    def is_periodic(self) -> bool:
        return True

    def at_phase(self, phases) -> PhaseMatrices:
        return condensed_at_phase(self, phases)

    def _eval(self, speed, phase, what, accel=0.0):
        sp, ph, ac = np.broadcast_arrays(np.asarray(speed, dtype=float), np.asarray(phase, dtype=float),
                                         np.asarray(accel, dtype=float))
        shape = sp.shape
        uniq, inv = np.unique(ph.ravel(), return_inverse=True)
        pm = self.at_phase(uniq)
        pm = replace(pm, phases=pm.phases[inv], D0=pm.D0[inv], D1=pm.D1[inv], K0=pm.K0[inv], K1=pm.K1[inv],
                     K2=pm.K2[inv], K3=pm.K3[inv], expand=pm.expand[inv])
        flat, acc = sp.ravel(), ac.ravel()
        if what == "A":
            out = pm.state_matrix(flat, acc, aligned=True)
        elif what == "D":
            out = pm.damping(flat, aligned=True)
        else:
            out = pm.stiffness(flat, acc, aligned=True)
        return out.reshape(shape + out.shape[-2:])

    def damping(self, speed, phase=0.0):
        return self._eval(speed, phase, "D")

    def stiffness(self, speed, accel=0.0, phase=0.0):
        return self._eval(speed, phase, "C", accel)

    def state_matrix(self, speed, accel=0.0, phase=0.0):
        return self._eval(speed, phase, "A", accel)


def _without_massless_damping(full: LinearSystem) -> LinearSystem:
    m = full.mats["M"]
    massless = np.flatnonzero(~np.any(m != 0.0, axis=1))
    mats = dict(full.mats)
    for k in ("D0", "D0c", "D0s", "K1", "K1c", "K1s"):
        if k in mats:
            x = mats[k].copy()
            x[massless, :] = 0.0
            x[:, massless] = 0.0
            mats[k] = x
    return replace(full, mats=mats)


def periodic_system(rotor, full: LinearSystem) -> PeriodicSystem:
    """``Rotor.system()`` for a rotor whose massless block varies with the phase."""
    pm0 = _condense(full, np.array([0.0]))
    damped = _add_rotor_damping(rotor, pm0, "rotating")
    d0_extra = damped.D0[0] - pm0.D0[0]
    k1_extra = damped.K1[0] - pm0.K1[0]
    f1_extra = damped.forces["f1"] - pm0.forces["f1"]
    mats = {"M": damped.M, "D0": damped.D0[0], "D1": damped.D1[0], "K0": damped.K0[0], "K1": damped.K1[0],
            "K2": damped.K2[0], "K3": damped.K3[0]}
    dofs, expand = damped.dofs, damped.expand[0]
    if damped.first_order.size:
        # ``mats`` then describe the rotor at rest with the bearing damping left out (all massless DOFs
        # condensed), for its natural frequencies; the methods stay exact with first-order states
        undamped = _condense(_without_massless_damping(full), np.array([0.0]))
        mats = {k: getattr(undamped, k) if k == "M" else getattr(undamped, k)[0] for k in mats}
        dofs, expand = undamped.dofs, undamped.expand[0]
        damped.forces = undamped.forces
    return PeriodicSystem(mats, damped.forces, dofs, expand, "rotating", damped.all_dofs,
                          full=full, first_order=damped.first_order, d0_extra=d0_extra, k1_extra=k1_extra,
                          f1_extra=f1_extra)
