"""The building blocks of a rotor: shaft elements, disks and bearings.

Every element knows its own matrices in the DOF order of its node(s).  Per
node the seed's order is kept (Fig. 2.7): ``zeta, eta, phi_zeta, phi_eta``,
where ``phi_zeta`` is the rotation about the zeta axis (the slope of the eta
deflection, ``eta'``) and ``phi_eta`` the rotation about the eta axis
(``-zeta'``), consistent with the rigid-body kinematics of Eq. 2.83.

Speed enters every matrix as a polynomial (DESIGN.md): a part contributes to
the coefficient matrices

``M``, ``D0``, ``D1`` (x Omega), ``K0``, ``K1`` (x Omega), ``K2`` (x Omega^2),
``K3`` (x dOmega/dt)

so that ``D = D0 + Omega D1`` and ``C = K0 + Omega K1 + Omega^2 K2 + alpha K3``.
Every part's ``terms(...)`` gives them as :class:`Terms`: constant matrices in
the frame the part is at rest in (the shaft, disks and point masses turn with
the rotating frame; bearings and external damping stand in the fixed frame) and
its loads.  The equations layer (:func:`anisorotor.equations.assemble`) turns
them into whichever frame is asked for (:mod:`anisorotor.equations.frames`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from anisorotor.model.options import ModelOptions
from anisorotor.model.sections import Section
from anisorotor.model.speed_table import SpeedTable
from anisorotor.model.sections import Annulus, Circle, Ellipse, FlattedCircle, Rectangle

__all__ = ["Material", "ShaftElement", "Layer", "Disk", "RigidSupport", "FlexibleBearing",
           "DOF_NAMES", "twisted_shaft", "STEEL", "PointMass", "cowper_shear_coefficients",
           "timoshenko_shapes", "Terms", "node_dofs", "BEARING_COEFFICIENTS", "PEDESTAL_NAMES"]

DOF_NAMES = ("zeta", "eta", "phi_zeta", "phi_eta")
#: the coordinates of a bearing's pedestal at its node (a turning pair like zeta, eta)
PEDESTAL_NAMES = ("pedestal_zeta", "pedestal_eta")
ZETA, ETA, PHI_ZETA, PHI_ETA = range(4)

#: 2 x 2 skew matrix [[0, -1], [1, 0]]: the rotating frame's cross product in (zeta, eta)
SKEW = np.array([[0.0, -1.0], [1.0, 0.0]])


def node_dofs(node: int, names=DOF_NAMES) -> list[tuple[int, str]]:
    """The labels ``(node, name)`` of a node's coordinates."""
    return [(int(node), name) for name in names]


@dataclass(frozen=True)
class Terms:
    """What one part adds to the equations of motion.

    Attributes
    ----------
    frame : str
        The frame the matrices are written in, the one the part is at rest in:
        ``"rotating"`` (shaft, disks, point masses) or ``"fixed"`` (bearings,
        external damping).  The equations layer turns them into the frame asked for.
    dofs : list of (node, name)
        The part's coordinates, in pairs that turn together.
    mats : dict
        Constant coefficient matrices (``M, D0, D1, K0, K1, K2, K3``; missing ones zero).
    loads : dict
        Rotating-frame load vectors ``f2, f3, f1, g_c, g_s`` on ``dofs`` (per unit of
        ``Omega^2``, ``alpha``, ``Omega``, ``cos phi`` and ``sin phi``, Eq. 2.77).
    """

    frame: str
    dofs: list
    mats: dict
    loads: dict


def _weight(mass: float, gravity: float) -> dict:
    """Gravity along +z on a translation pair, Eq. 2.44: F = m g (cos phi e_zeta - sin phi e_eta)."""
    return {"g_c": np.array([mass * gravity, 0.0]), "g_s": np.array([0.0, -mass * gravity])}


@dataclass(frozen=True)
class Material:
    """Linear-elastic isotropic material (SI units).

    ``density`` and ``shear_modulus`` are needed only by the distributed-mass
    and shear-deformable shaft models.
    """

    young_modulus: float = 210e9
    density: float | None = None
    shear_modulus: float | None = None


STEEL = Material(210e9, 7850.0, 80.8e9)
_DEFAULT_OPTIONS = ModelOptions()

# Hermite cubic bending stiffness of a unit-EI beam in (w1, w1', w2, w2').
def _hermite_stiffness(length: float) -> np.ndarray:
    L = length
    return np.array([[12.0, 6 * L, -12.0, 6 * L],
                     [6 * L, 4 * L * L, -6 * L, 2 * L * L],
                     [-12.0, -6 * L, 12.0, -6 * L],
                     [6 * L, 2 * L * L, -6 * L, 4 * L * L]]) / L**3


def _plane_maps() -> tuple[np.ndarray, np.ndarray]:
    """Maps from the 8 element DOFs to the zeta-plane (w, w') and eta-plane (v, v') DOFs.

    ``w = zeta``, ``w' = -phi_eta``; ``v = eta``, ``v' = phi_zeta``.
    """
    tw = np.zeros((4, 8))
    tv = np.zeros((4, 8))
    for node in range(2):
        o = 4 * node
        tw[2 * node, o + ZETA] = 1.0
        tw[2 * node + 1, o + PHI_ETA] = -1.0
        tv[2 * node, o + ETA] = 1.0
        tv[2 * node + 1, o + PHI_ZETA] = 1.0
    return tw, tv


PLANE_W, PLANE_V = _plane_maps()


def timoshenko_shapes(xi, length: float, phi: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Shape functions of a Timoshenko beam element in one plane, at ``xi = x / L``.

    Plane DOFs ``(w1, psi1, w2, psi2)`` (deflection and cross-section rotation);
    returns ``N`` (deflection) and ``N_psi`` (rotation), each of shape ``(..., 4)``.
    ``phi = 12 E I / (kappa G A L^2)``; ``phi = 0`` gives the cubic Hermite
    functions and ``N_psi = dN/dx`` (Euler-Bernoulli).  Friswell et al.,
    Dynamics of Rotating Machines (2010), Sec. 5.4.3.

    Examples
    --------
    >>> n, p = timoshenko_shapes(0.5, 2.0, 0.3)
    >>> [round(float(v), 6) for v in n]
    [0.5, 0.25, 0.5, -0.25]
    """
    x = np.asarray(xi, dtype=float)
    L, f = length, phi
    d = 1.0 + f
    n = np.stack([1 - 3 * x**2 + 2 * x**3 + (1 - x) * f,
                  L * (x - 2 * x**2 + x**3 + 0.5 * (x - x**2) * f),
                  3 * x**2 - 2 * x**3 + x * f,
                  L * (-x**2 + x**3 - 0.5 * (x - x**2) * f)], axis=-1) / d
    p = np.stack([6 * (-x + x**2) / L,
                  1 - 4 * x + 3 * x**2 + (1 - x) * f,
                  6 * (x - x**2) / L,
                  -2 * x + 3 * x**2 + x * f], axis=-1) / d
    return n, p


def _plane_stiffness(ei: float, L: float, f: float) -> np.ndarray:
    """Timoshenko element stiffness of one plane (Przemieniecki; Friswell Eq. 5.x); f = 0: Hermite."""
    return ei / ((1 + f) * L**3) * np.array([
        [12.0, 6 * L, -12.0, 6 * L],
        [6 * L, (4 + f) * L * L, -6 * L, (2 - f) * L * L],
        [-12.0, -6 * L, 12.0, -6 * L],
        [6 * L, (2 - f) * L * L, -6 * L, (4 + f) * L * L]])


def _principal_stiffness(e, L, tw, tv, phi_w, phi_v) -> np.ndarray:
    """8 x 8 stiffness in the principal frame: the two bending planes decouple (Eq. 2.35)."""
    kw, kv = _plane_stiffness(e * tw, L, phi_w), _plane_stiffness(e * tv, L, phi_v)
    return PLANE_W.T @ kw @ PLANE_W + PLANE_V.T @ kv @ PLANE_V


#: 5-point Gauss-Legendre rule on [0, 1]: exact for the degree-6 products of cubic shape functions
_GAUSS = ((np.polynomial.legendre.leggauss(5)[0] + 1.0) / 2.0, np.polynomial.legendre.leggauss(5)[1] / 2.0)


def _interpolation(xi: float, L: float, phi_w: float, phi_v: float) -> tuple[np.ndarray, np.ndarray]:
    """(2 x 8) maps from the element DOFs to the (zeta, eta) deflection and the
    (phi_zeta, phi_eta) rotation of the slice at ``xi``, principal frame.

    ``w = zeta``, ``psi_w = -phi_eta``; ``v = eta``, ``psi_v = phi_zeta`` (the plane maps).
    """
    nw, pw = timoshenko_shapes(xi, L, phi_w)
    nv, pv = timoshenko_shapes(xi, L, phi_v)
    nt = np.vstack([nw @ PLANE_W, nv @ PLANE_V])
    nr = np.vstack([pv @ PLANE_V, -(pw @ PLANE_W)])
    return nt, nr


def rigid_body_matrices(mu: float, j=None, tp: float = 0.0) -> tuple[dict, dict | None]:
    """Rotating-frame 2 x 2 coefficient matrices of a rigid body: translation of a mass ``mu``
    (Eq. 2.71: M, Coriolis D1 = 2 mu S, centrifugal K2 = -mu I, K3 = mu S) and, given the transverse
    inertia tensor ``j`` and polar inertia ``tp``, rotation (Eq. 2.75 generalised: D1 = (tr J - tp) S,
    K2 = tp I + S J S, K3 = J S - tp S; for J = Theta_a I these are the seed's disk terms).
    One definition for disks, shaft slices (per length), point masses and bearing masses.
    """
    eye = np.eye(2)
    trans = {"M": mu * eye, "D1": 2.0 * mu * SKEW, "K2": -mu * eye, "K3": mu * SKEW}
    if j is None:
        return trans, None
    rot = {"M": j, "D1": (np.trace(j) - tp) * SKEW, "K2": tp * eye + SKEW @ j @ SKEW,
           "K3": j @ SKEW - tp * SKEW}
    return trans, rot


def _consistent(slices_at, L, phi_w, phi_v) -> dict:
    """Slice matrices ``slices_at(xi) = (trans, rot)`` integrated against the shape functions
    (5-point Gauss: exact for a uniform element, and for a linear taper of a round section, whose
    ``A(x)`` is quadratic and ``I(x)`` quartic, degree 8 with the cubic shape functions).
    """
    x, w = _GAUSS
    out: dict = {}
    for xi, wi in zip(x, w):
        trans, rot = slices_at(xi)
        nt, nr = _interpolation(xi, L, phi_w, phi_v)
        for k in trans:
            out[k] = out.get(k, np.zeros((8, 8))) + wi * L * (nt.T @ trans[k] @ nt)
            if rot is not None:
                out[k] += wi * L * (nr.T @ rot[k] @ nr)
    return out


def _lumped(slices_at, L) -> dict:
    """Half of the element's slice matrices (integrated over its length) at each node (a disk-like lump)."""
    x, w = _GAUSS
    out: dict = {}
    for xi, wi in zip(x, w):
        trans, rot = slices_at(xi)
        for k in trans:
            out.setdefault(k, np.zeros((8, 8)))
            for o in (0, 4):
                out[k][o:o + 2, o:o + 2] += 0.5 * wi * L * trans[k]
                if rot is not None:
                    out[k][o + 2:o + 4, o + 2:o + 4] += 0.5 * wi * L * rot[k]
    return out


def _rotation_slope(xi: float, L: float, f: float) -> np.ndarray:
    """The slope dN_psi/dx of :func:`timoshenko_shapes` (the curvature of the cross-section rotation)."""
    return np.array([6 * (-1 + 2 * xi) / L, -4 + 6 * xi - f, 6 * (1 - 2 * xi) / L, -2 + 6 * xi + f]) / ((1 + f) * L)


def _tapered_plane_stiffness_shapes(bending_rigidity, shear_rigidity_total: float, L: float, f: float) -> np.ndarray:
    """One plane's stiffness of a tapered element from its strain energy with the Timoshenko shape
    functions of ``f`` (Phi of the mid-element section), ``int EI(x) psi'^2 dx + kappa G int A dx gamma^2``
    (the shear strain ``gamma = w' - psi`` of those functions is constant,
    ``f / (1 + f) (-1/L, -1/2, 1/L, -1/2)``); ``shear_rigidity_total`` is ``kappa G int A dx``.
    This is ROSS's tapered element (equal to 1e-12).  For a uniform element it is
    :func:`_plane_stiffness`; for a taper it is not exact (Hermite / constant-shear assumptions).
    """
    x, w = _GAUSS
    k = np.zeros((4, 4))
    for xi, wi in zip(x, w):
        dp = _rotation_slope(xi, L, f)
        k += wi * L * bending_rigidity(xi) * np.outer(dp, dp)
    if f:
        gamma = f / (1 + f) * np.array([-1.0 / L, -0.5, 1.0 / L, -0.5])
        k += shear_rigidity_total * np.outer(gamma, gamma)
    return k


#: 16-point Gauss-Legendre rule on [0, 1] for the flexibility integrals of a tapered element (1 / I(x) is not
#: a polynomial; for a linear taper this rule is exact to about 1e-14)
_GAUSS16 = ((np.polynomial.legendre.leggauss(16)[0] + 1.0) / 2.0, np.polynomial.legendre.leggauss(16)[1] / 2.0)


def _tapered_plane_stiffness(bending_rigidity, shear_rigidity, L: float) -> np.ndarray:
    """One plane's exact static stiffness of a tapered Timoshenko element, by the flexibility route
    (the seed's route to the massless shaft, Eqs. 2.46-2.53, with the section varying).

    Node 1 clamped, node 2 loaded by a shear force V and a moment M_2: the bending moment is
    ``M_2 + V (L - x)``, the shear force V, so the flexibility of (w_2, psi_2) is
    ``F = int [[(L-x)^2, L-x], [L-x, 1]] / EI(x) dx + [[int 1 / kGA(x) dx, 0], [0, 0]]``, and the element
    stiffness is ``H F^-1 H^T`` with the equilibrium map ``H`` of (V, M_2) to the four nodal forces.
    ``bending_rigidity(xi)``, ``shear_rigidity(xi)`` give EI and kappa G A at ``xi = x / L``
    (``shear_rigidity`` None: Euler-Bernoulli).  For a uniform element this is :func:`_plane_stiffness`.
    """
    x, w = _GAUSS16
    f = np.zeros((2, 2))
    for xi, wi in zip(x, w):
        arm = L * (1.0 - xi)
        f += wi * L / bending_rigidity(xi) * np.array([[arm * arm, arm], [arm, 1.0]])
        if shear_rigidity is not None:
            f[0, 0] += wi * L / shear_rigidity(xi)
    h = np.array([[-1.0, 0.0], [-L, -1.0], [1.0, 0.0], [0.0, 1.0]])
    return h @ np.linalg.inv(f) @ h.T


def cowper_shear_coefficients(section: Section, poisson: float) -> tuple[float, float]:
    """Cowper's (1966) shear coefficients (kappa for shear along zeta*, along eta*).

    Circle ``6(1+nu)/(7+6nu)``, hollow circle (annulus, bore ratio ``m = d / D``)
    ``6(1+nu)(1+m^2)^2 / ((7+6nu)(1+m^2)^2 + (20+12nu)m^2)`` (ROSS's ``cowper``),
    rectangle ``10(1+nu)/(12+11nu)`` (both directions), ellipse
    ``12(1+nu) m^2 (3m^2+1) / ((40+37nu) m^4 + (16+10nu) m^2 + nu)`` with
    ``m`` the semi-axis along the shear over the other one.  A flatted circle
    (or flatted annulus) takes the round section's value (an approximation: Cowper
    gives none); a general section needs ``shear_coefficient``.

    Examples
    --------
    >>> from anisorotor.model.sections import Annulus, Circle, Rectangle
    >>> round(cowper_shear_coefficients(Circle(0.05), 0.3)[0], 4)
    0.8864
    >>> round(cowper_shear_coefficients(Annulus(0.05, 0.0), 0.3)[0], 4)
    0.8864
    >>> round(cowper_shear_coefficients(Rectangle(0.02, 0.01), 0.3)[1], 4)
    0.8497
    """
    nu = poisson
    if isinstance(section, (Circle, FlattedCircle)):
        k = 6 * (1 + nu) / (7 + 6 * nu)
        return k, k
    if isinstance(section, Annulus):
        m2 = (section.inner_diameter / section.diameter) ** 2
        k = 6 * (1 + m2) ** 2 * (1 + nu) / ((7 + 6 * nu) * (1 + m2) ** 2 + (20 + 12 * nu) * m2)
        return k, k
    if isinstance(section, Rectangle):
        k = 10 * (1 + nu) / (12 + 11 * nu)
        return k, k
    if isinstance(section, Ellipse):
        def cow(m):
            return 12 * (1 + nu) * m * m * (3 * m * m + 1) / ((40 + 37 * nu) * m**4 + (16 + 10 * nu) * m * m + nu)
        return cow(section.thickness / section.width), cow(section.width / section.thickness)
    raise ValueError("shear_coefficient: a general section needs its shear coefficient for shear deformation")


@dataclass(frozen=True)
class ShaftElement:
    """A shaft element with an asymmetric cross-section, uniform or tapered.

    Parameters
    ----------
    length : float
        Element length in m.
    section : Section
        Cross-section in its principal frame (at the left end of a tapered element).
    orientation : float
        Angle beta (rad) of the section's principal axes from the rotating frame
        (Eq. 2.3).
    material : Material
        Young's modulus (and, for later models, density).
    shear_coefficient : float or None
        Timoshenko shear coefficient kappa (both principal directions); None: Cowper's value.
    section_right : Section or None
        The section at the right end of a tapered element (same kind as ``section``; every
        dimension runs linearly along the element, :meth:`Section.interpolate`); None: uniform.
    shear, rotary_inertia : bool or None
        This element's shear deformation and slice rotary inertia; None: the ``[model]`` options.
    gyroscopic : bool or None
        With ``rotary_inertia`` off, ``True`` keeps the slices' polar inertia (their gyroscopic moments)
        without their diametral inertia, as ROSS does with ``rotary_inertia=False, gyroscopic=True``;
        None: the gyroscopic moments go with the rotary inertia.

    Examples
    --------
    >>> from anisorotor.model.sections import Circle
    >>> e = ShaftElement(0.5, Circle(0.01))
    >>> k = e.stiffness()
    >>> k.shape
    (8, 8)
    >>> bool(np.allclose(k, k.T))
    True
    """

    length: float
    section: Section
    orientation: float = 0.0
    material: Material = Material()
    shear_coefficient: float | None = None
    section_right: Section | None = None
    shear: bool | None = None
    rotary_inertia: bool | None = None
    gyroscopic: bool | None = None

    @property
    def tapered(self) -> bool:
        return self.section_right is not None and self.section_right != self.section

    def section_at(self, xi: float) -> Section:
        """The cross-section at ``xi = x / L`` along the element."""
        if not self.tapered:
            return self.section
        assert self.section_right is not None
        return self.section.interpolate(self.section_right, xi)

    def stiffness(self, taper: str = "shapes") -> np.ndarray:
        """Element stiffness in (node 1, node 2) x (zeta, eta, phi_zeta, phi_eta).

        From the strain energy of asymmetric bending, Eq. 2.35:
        ``U = 1/2 int E (I_eta w''^2 + I_zeta v''^2 - 2 I_eta_zeta w'' v'') dx``.
        The cubic Hermite shape functions are exact for a massless uniform element
        loaded at its nodes, so this stiffness equals the inverse of the seed's
        flexibility route (Eqs. 2.46-2.53) after condensation.  A tapered element
        integrates ``E I(x)`` against the shape functions, or with ``taper="flexibility"``
        takes the flexibility route with ``E I(x)`` (see :meth:`matrices`).
        """
        if self.tapered:
            return self.matrices(with_mass=False, taper=taper)["K0"]
        kh = self.material.young_modulus * _hermite_stiffness(self.length)
        t = self.section.tensor(self.orientation)  # [[I_eta, -I_eta_zeta], [-I_eta_zeta, I_zeta]]
        return (t[0, 0] * PLANE_W.T @ kh @ PLANE_W + t[1, 1] * PLANE_V.T @ kh @ PLANE_V
                + t[0, 1] * (PLANE_W.T @ kh @ PLANE_V + PLANE_V.T @ kh @ PLANE_W))

    # ------------------------------------------------- distributed-mass model
    @property
    def poisson_ratio(self) -> float:
        """Nu = E / (2 G) - 1 (needs the material's shear modulus)."""
        g = self.material.shear_modulus
        if g is None:
            raise ValueError("material.shear_modulus: shear deformation needs the shear modulus G")
        return self.material.young_modulus / (2.0 * g) - 1.0

    def shear_coefficients(self) -> tuple[float, float]:
        """Timoshenko shear coefficients (kappa_zeta*, kappa_eta*) for shear along the section's
        zeta* and eta* axes: the element's ``shear_coefficient`` if given, else Cowper's (1966)
        values (:func:`cowper_shear_coefficients`) of the mid-element section.
        """
        if self.shear_coefficient is not None:
            return float(self.shear_coefficient), float(self.shear_coefficient)
        return cowper_shear_coefficients(self.section_at(0.5), self.poisson_ratio)

    def principal_frame(self) -> tuple[np.ndarray, float, float]:
        """``(Q, t_w, t_v)``: ``tensor(beta) = Q diag(t_w, t_v) Q^T`` with ``Q`` a proper rotation
        taking principal (zeta*, eta*) components to rotating-frame (zeta, eta) components.

        ``t_w = int zeta*^2 dA`` weights the bending in the zeta*-plane (deflection w),
        ``t_v = int eta*^2 dA`` the eta*-plane (deflection v), Eqs. 2.5-2.7.  A tapered
        element keeps its principal axes along its length (both ends on their own axes).
        """
        c, s = math.cos(self.orientation), math.sin(self.orientation)
        rot = np.array([[c, -s], [s, c]])  # tensor(beta) = rot tensor(0) rot^T
        t0 = self.section.tensor(0.0)
        if self.tapered:
            assert self.section_right is not None
            if t0[0, 1] != 0.0 or self.section_right.tensor(0.0)[0, 1] != 0.0:
                raise ValueError("section_right: a tapered element needs both end sections on their principal "
                                 "axes (i_eta_zeta = 0)")
        if t0[0, 1] == 0.0:
            p, tw, tv = np.eye(2), t0[0, 0], t0[1, 1]
        else:  # a general section given off its principal axes
            w, p = np.linalg.eigh(t0)
            if np.linalg.det(p) < 0:
                p[:, 1] *= -1.0
            tw, tv = w
        return rot @ p, float(tw), float(tv)

    def _principal_props(self, xi: float) -> tuple[float, float, float]:
        """(t_w, t_v, area) of the section at ``xi``, in the element's principal frame."""
        if not self.tapered:
            _, tw, tv = self.principal_frame()
            return tw, tv, self.section.area
        sec = self.section_at(xi)
        return sec.i_eta_star, sec.i_zeta_star, sec.area

    def shear_parameters(self) -> tuple[float, float]:
        """Phi = 12 E I / (kappa G A L^2) of the two principal planes (w, v), Friswell Eq. 5.x;
        of the mid-element section for a tapered element (as ROSS does).
        """
        tw, tv, a = self._principal_props(0.5)
        kw, kv = self.shear_coefficients()
        g, e, L = self.material.shear_modulus, self.material.young_modulus, self.length
        if g is None:  # a shear coefficient given, but no shear modulus
            raise ValueError("material.shear_modulus: shear deformation needs the shear modulus G")
        return 12.0 * e * tw / (kw * g * a * L * L), 12.0 * e * tv / (kv * g * a * L * L)

    def _stiffness_principal(self, phi_w: float, phi_v: float, taper: str = "shapes") -> np.ndarray:
        e, L = self.material.young_modulus, self.length
        if not self.tapered:
            _, tw, tv = self.principal_frame()
            return _principal_stiffness(e, L, tw, tv, phi_w, phi_v)
        if taper not in ("shapes", "flexibility"):
            raise ValueError(f"model.taper: 'shapes' or 'flexibility', got {taper!r}")
        kappa = self.shear_coefficients() if phi_w or phi_v else (0.0, 0.0)
        g = self.material.shear_modulus or 0.0
        x, w = _GAUSS

        def plane(k: int, phi: float) -> np.ndarray:
            def ei(xi):
                return e * self._principal_props(xi)[k]

            def ga(xi):
                return kappa[k] * g * self._principal_props(xi)[2]

            if taper == "flexibility":
                return _tapered_plane_stiffness(ei, ga if phi else None, L)
            total = float(sum(wi * L * ga(xi) for xi, wi in zip(x, w))) if phi else 0.0
            return _tapered_plane_stiffness_shapes(ei, total, L, phi)

        return PLANE_W.T @ plane(0, phi_w) @ PLANE_W + PLANE_V.T @ plane(1, phi_v) @ PLANE_V

    def matrices(self, rotary_inertia: bool = True, lumped: bool = False, shear: bool = False,
                 with_mass: bool = True, taper: str = "shapes") -> dict[str, np.ndarray]:
        """The element's 8 x 8 rotating-frame coefficient matrices with distributed mass.

        ``K0`` (stiffness, Timoshenko with ``shear``) and, with ``with_mass``, ``M``,
        ``D1`` (x Omega), ``K2`` (x Omega^2), ``K3`` (x dOmega/dt), in the same
        speed-polynomial form as :meth:`Disk.matrices`.  Each slice dx is a point
        mass ``rho A dx`` (Eq. 2.71) and a rigid slice whose transverse inertia
        tensor ``J = rho (tr T I - T) dx`` (``T`` = :meth:`Section.tensor`, the
        perpendicular-axis theorem) and polar inertia ``Theta_p = rho tr T dx`` are
        constant in the rotating frame.  The Euler equations of a slice in the
        rotating frame (the derivation of Eq. 2.75 with an anisotropic ``J``) give

        ``M_G = J``, ``D_G = (J S + S J - Theta_p S) = (tr J - Theta_p) S``,
        ``C_G = (Theta_p I + S J S) Omega^2 + (J S - Theta_p S) dOmega/dt``

        with ``S`` = :data:`SKEW`; for ``J = Theta_a I`` these are Eq. 2.75.  For a
        slice ``tr J = Theta_p``: its own gyroscopic term vanishes in the rotating
        frame and the centrifugal term is ``J``.  The matrices are the integrals of
        the slice matrices weighted with the (Timoshenko) shape functions, formed
        in the section's principal frame (where the two bending planes decouple)
        and turned into the rotating frame.  A tapered element takes ``A(x)``,
        ``T(x)`` of its section at each Gauss point (with the shape functions of the
        mid-element Phi, as ROSS does) and, with ``taper="shapes"`` (default), the
        stiffness from the same shape functions (:func:`_tapered_plane_stiffness_shapes`,
        ROSS's element), or with ``taper="flexibility"`` the exact static stiffness
        (:func:`_tapered_plane_stiffness`), which converges much faster for steep
        tapers with shear.

        Examples
        --------
        >>> from anisorotor.model.sections import Circle
        >>> e = ShaftElement(0.25, Circle(0.05), 0.0, Material(211e9, 7810.0, 81.2e9))
        >>> m = e.matrices()
        >>> round(float(m["M"][0, 0] + m["M"][0, 4]), 6) == round(7810.0 * e.section.area * 0.25 / 2, 6)
        True
        >>> bool(np.allclose(e.matrices(shear=False)["K0"], e.stiffness()))
        True
        """
        q, _, _ = self.principal_frame()
        L = self.length
        phi_w, phi_v = self.shear_parameters() if shear else (0.0, 0.0)
        out = {"K0": self._stiffness_principal(phi_w, phi_v, taper)}
        if with_mass:
            rho = self.material.density
            if rho is None:
                raise ValueError("material.density: a shaft with distributed mass needs the density")

            def slices_at(xi):
                tw, tv, area = self._principal_props(xi)
                jt = rho * np.diag([tv, tw])  # J in (phi_zeta, phi_eta) order, principal frame
                if not rotary_inertia and self.gyroscopic:  # polar inertia only: J = 0, Theta_p kept
                    return rigid_body_matrices(rho * area, np.zeros((2, 2)), rho * (tw + tv))
                return rigid_body_matrices(rho * area, jt if rotary_inertia else None, rho * (tw + tv))

            if lumped and not rotary_inertia and self.gyroscopic:
                raise ValueError("gyroscopic: gyroscopic moments without rotary inertia need the consistent mass "
                                 "matrix (lumped, the rotations have no mass)")

            out.update(_lumped(slices_at, L) if lumped else _consistent(slices_at, L, phi_w, phi_v))
        tr = np.kron(np.eye(4), q)  # principal -> rotating, per (zeta, eta) and (phi_zeta, phi_eta) pair
        return {k: tr @ v @ tr.T for k, v in out.items()}

    def gravity_loads(self, lumped: bool = False, shear: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Consistent nodal loads (8,) of a unit line load ``rho A`` along zeta and along eta (per m/s^2)."""
        q, _, _ = self.principal_frame()
        rho, L = self.material.density, self.length
        if rho is None:
            raise ValueError("material.density: a shaft with distributed mass needs the density")
        phi_w, phi_v = self.shear_parameters() if shear else (0.0, 0.0)
        tr = np.kron(np.eye(4), q)
        x, w = _GAUSS
        out = []
        for u in (np.array([1.0, 0.0]), np.array([0.0, 1.0])):
            up = q.T @ u
            f = np.zeros(8)
            for xi, wi in zip(x, w):
                area = self._principal_props(xi)[2]
                if lumped:
                    f[0:2] += 0.5 * wi * L * area * up
                    f[4:6] += 0.5 * wi * L * area * up
                else:
                    nt, _ = _interpolation(xi, L, phi_w, phi_v)
                    f += wi * L * area * (nt.T @ up)
            out.append(rho * (tr @ f))
        return out[0], out[1]

    def terms(self, node_a: int, node_b: int, options: ModelOptions = _DEFAULT_OPTIONS,
              gravity: float = 0.0) -> Terms:
        """The element's rotating-frame terms between two nodes, for the ``[model]`` options.

        The massless shaft gives its stiffness only (Euler-Bernoulli, or Timoshenko
        with ``shear``); the distributed shaft adds the mass, gyroscopic,
        centrifugal and angular-acceleration terms of :meth:`matrices` and its weight.
        The element's own ``shear`` and ``rotary_inertia``, where given, override the options.

        Examples
        --------
        >>> from anisorotor.model.sections import Circle
        >>> t = ShaftElement(0.5, Circle(0.01)).terms(0, 1)
        >>> t.frame, sorted(t.mats), len(t.dofs)
        ('rotating', ['K0'], 8)
        """
        dofs = node_dofs(node_a) + node_dofs(node_b)
        shear = options.shear if self.shear is None else self.shear
        rotary = options.rotary_inertia if self.rotary_inertia is None else self.rotary_inertia
        mats, gz, ge = _shaft_terms(self, shear, rotary, options.distributed, options.mass_matrix == "lumped",
                                    options.taper)
        mats = {k: v.copy() for k, v in mats.items()}
        if not options.distributed:
            return Terms("rotating", dofs, mats, {})
        # gravity along +z, Eq. 2.44: q = rho A g (cos phi e_zeta - sin phi e_eta)
        return Terms("rotating", dofs, mats, {"g_c": gravity * gz, "g_s": -gravity * ge})

    def subdivide(self, n: int) -> list["ShaftElement"]:
        """``n`` equal sub-elements with this element's orientation and material; a tapered
        element's sub-elements take the sections at ``k / n`` and ``(k + 1) / n``.

        Examples
        --------
        >>> from anisorotor.model.sections import Circle
        >>> [round(e.length, 12) for e in ShaftElement(0.3, Circle(0.01)).subdivide(3)]
        [0.1, 0.1, 0.1]
        """
        if n < 1:
            raise ValueError("divisions: must be at least 1")
        if not self.tapered:
            return [replace(self, length=self.length / n) for _ in range(n)]
        return [replace(self, length=self.length / n, section=self.section_at(k / n),
                        section_right=self.section_at((k + 1) / n)) for k in range(n)]


@dataclass(frozen=True)
class Layer:
    """A layer over shaft element ``element``: a sleeve or an impeller hub on the shaft.

    The layer is a shaft element of its own (``shaft``: its section, material and options) on the
    nodes of element ``element`` and of the same length; its stiffness, mass and gyroscopic matrices
    are added to the element's, in parallel (the layers bend with the shaft, plane sections of both
    staying together at the nodes).  It is divided as its element is (``divisions``).

    Examples
    --------
    >>> from anisorotor.model.sections import Annulus, Circle
    >>> core = ShaftElement(0.2, Circle(0.05))
    >>> sleeve = Layer(0, ShaftElement(0.2, Annulus(0.08, 0.05)))
    >>> bool(np.allclose(core.stiffness() + sleeve.shaft.stiffness(), ShaftElement(0.2, Circle(0.08)).stiffness()))
    True
    """

    element: int
    shaft: ShaftElement


@functools.lru_cache(maxsize=4096)
def _shaft_terms(element: ShaftElement, shear: bool, rotary: bool, distributed: bool, lumped: bool, taper: str):
    """An element's rotating-frame matrices and unit gravity loads, kept: they do not depend on the speed,
    and the pipeline of a tabulated rotor assembles it anew at every speed (elements are frozen).
    """
    if not distributed:
        k0 = element.matrices(with_mass=False, shear=True, taper=taper)["K0"] if shear else element.stiffness(taper)
        return {"K0": k0}, None, None
    mats = element.matrices(rotary_inertia=rotary, lumped=lumped, shear=shear, taper=taper)
    gz, ge = element.gravity_loads(lumped=lumped, shear=shear)
    return mats, gz, ge


def twisted_shaft(length: float, section: Section, n: int, start: float, stop: float,
                  material: Material = Material()) -> list[ShaftElement]:
    """``n`` equal elements whose orientations run linearly from ``start`` to ``stop`` (rad).

    The first element has ``start`` and the last ``stop`` (Sec. 3.4.3): with three
    elements and 0..60 deg this is model 7 (0/30/60 deg), which is how the seed's
    Tables C.4-C.5 read (their 3-element rows equal model 7's of Table C.2).

    Examples
    --------
    >>> from anisorotor.model.sections import Rectangle
    >>> els = twisted_shaft(0.3, Rectangle(8e-3, 6e-3), 3, 0.0, np.pi / 3)
    >>> [round(float(np.degrees(e.orientation)), 6) for e in els]
    [0.0, 30.0, 60.0]
    """
    if n < 1:
        raise ValueError("twisted shaft: the number of elements must be at least 1")
    betas = np.linspace(start, stop, n) if n > 1 else np.array([0.5 * (start + stop)])
    return [ShaftElement(length / n, section, float(b), material) for b in betas]


@dataclass(frozen=True)
class Disk:
    """A rigid disk at a node.

    Parameters
    ----------
    node : int
        Node index (0 is the left shaft end).
    mass : float
        m in kg.
    polar_inertia, axial_inertia : float
        Theta_p (about the shaft axis) and Theta_a (about a diameter), kg m^2.
    eccentricity : float
        epsilon, the distance of the centre of gravity S from the shaft centre W, m.
    eccentricity_angle : float
        phi, the angular position of S in the rotating frame (rad), Eq. 2.2.
    clearance : float or None
        Radial clearance (m) of a safety (catcher) bearing around the disk, as on the seed's
        test rig (Sec. 4.1.1): a simulation stops as diverged when the disk's radial amplitude
        reaches it.  None: no safety bearing.
    axial_inertia_y : float or None
        An asymmetric disk (a two-bladed rotor, a two-pole generator's pole body): the
        diametral inertia about the disk's second principal axis eta*; ``axial_inertia``
        is then the one about zeta*.  None: a round disk (both equal).
    principal_angle : float
        Angle (rad) of the disk's principal axis zeta* from the rotating frame's zeta axis.

    Examples
    --------
    A two-bladed rotor: the blades along zeta* have no inertia about it.

    >>> d = Disk.bladed(1, hub_mass=2.0, hub_polar_inertia=0.01, blades=2, blade_mass=1.0,
    ...                 root_radius=0.1, tip_radius=0.7)
    >>> round(d.mass, 3), round(d.axial_inertia, 4), round(d.axial_inertia_y, 4), round(d.polar_inertia, 4)
    (4.0, 0.005, 0.385, 0.39)
    """

    node: int
    mass: float
    polar_inertia: float = 0.0
    axial_inertia: float = 0.0
    eccentricity: float = 0.0
    eccentricity_angle: float = 0.0
    clearance: float | None = None
    axial_inertia_y: float | None = None
    principal_angle: float = 0.0

    @classmethod
    def bladed(cls, node: int, hub_mass: float, hub_polar_inertia: float, blades: int, blade_mass: float,
               root_radius: float, tip_radius: float, hub_axial_inertia: float | None = None,
               principal_angle: float = 0.0, **kw) -> "Disk":
        """A hub with ``blades`` rigid slender blades, evenly spaced, blade 0 along zeta*.

        Each blade is a uniform rod of ``blade_mass`` from ``root_radius`` to ``tip_radius``;
        its inertia about the shaft axis is ``I_b = m (r0^2 + r0 r1 + r1^2) / 3``.  A blade at
        angle theta_k = 2 pi k / n adds ``I_b sin^2 theta_k`` about zeta*, ``I_b cos^2 theta_k``
        about eta* and ``I_b`` about the shaft: two blades make the disk asymmetric, three or
        more leave it round.  The hub is a round disk (``hub_axial_inertia``: default half
        its polar inertia, a thin disk).
        """
        if blades < 1 or not (0.0 <= root_radius < tip_radius):
            raise ValueError(f"blades: need at least one blade and 0 <= root_radius < tip_radius, got {blades}, "
                             f"{root_radius}, {tip_radius}")
        ib = blade_mass * (root_radius**2 + root_radius * tip_radius + tip_radius**2) / 3.0
        theta = 2.0 * np.pi * np.arange(blades) / blades
        hub_a = 0.5 * hub_polar_inertia if hub_axial_inertia is None else hub_axial_inertia
        return cls(node, hub_mass + blades * blade_mass, hub_polar_inertia + blades * ib,
                   hub_a + ib * float(np.sum(np.sin(theta) ** 2)), axial_inertia_y=hub_a + ib * float(
                       np.sum(np.cos(theta) ** 2)), principal_angle=principal_angle, **kw)

    @property
    def is_round(self) -> bool:
        """Equal diametral inertias: the disk looks the same in every direction."""
        return self.axial_inertia_y is None or self.axial_inertia_y == self.axial_inertia

    def inertia_tensor(self) -> np.ndarray:
        """The transverse inertia tensor J on (phi_zeta, phi_eta), rotating frame: ``R diag(J_z*, J_y*) R^T``."""
        jy = self.axial_inertia if self.axial_inertia_y is None else self.axial_inertia_y
        c, s = math.cos(self.principal_angle), math.sin(self.principal_angle)
        r = np.array([[c, -s], [s, c]])
        return r @ np.diag([self.axial_inertia, jy]) @ r.T

    def matrices(self) -> dict[str, np.ndarray]:
        """The disk's 4 x 4 coefficient matrices at its node (Eqs. 2.71 and 2.75)."""
        # M_T, D_T, C_T of Eq. 2.71 and M_G = Theta_a I, D_G = -(Theta_p - 2 Theta_a) S,
        # C_G = (Theta_p - Theta_a) (Omega^2 I - alpha S) of Eq. 2.75; an asymmetric disk has the
        # general J of rigid_body_matrices (constant in the rotating frame, periodic in the fixed one)
        trans, rot = rigid_body_matrices(self.mass, self.inertia_tensor(), self.polar_inertia)
        assert rot is not None  # a transverse inertia was given
        out = {}
        for key in trans:
            out[key] = np.zeros((4, 4))
            out[key][:2, :2] = trans[key]
            out[key][2:, 2:] = rot[key]
        return out

    def terms(self, gravity: float = 0.0) -> Terms:
        """The disk's rotating-frame terms at its node: :meth:`matrices`, unbalance and weight."""
        f2, f3 = self.unbalance()
        w = _weight(self.mass, gravity)
        loads = {"f2": f2, "f3": f3, "g_c": np.r_[w["g_c"], 0.0, 0.0], "g_s": np.r_[w["g_s"], 0.0, 0.0]}
        return Terms("rotating", node_dofs(self.node), self.matrices(), loads)

    def external_damping_terms(self, coefficient: float) -> Terms:
        """External damping ``d_a`` on the absolute velocity of the disk's centre (Eqs. 2.64-2.67).

        It stands in the fixed frame (``d_a I`` on the translations); in the rotating
        frame it becomes ``D_a = d_a I``, ``C_a = Omega d_a S`` (Eq. 2.66) and the
        unbalance term ``p_a``, which is given here as its rotating-frame load.
        """
        return Terms("fixed", node_dofs(self.node, DOF_NAMES[:2]), {"D0": coefficient * np.eye(2)},
                     {"f1": self.external_damping_force(coefficient)[:2]})

    def unbalance(self) -> tuple[np.ndarray, np.ndarray]:
        """Unbalance force coefficients (of Omega^2 and of dOmega/dt), p_T of Eq. 2.71."""
        me, c, s = self.mass * self.eccentricity, math.cos(self.eccentricity_angle), math.sin(self.eccentricity_angle)
        return np.array([me * c, me * s, 0.0, 0.0]), np.array([me * s, -me * c, 0.0, 0.0])

    def external_damping_force(self, coefficient: float) -> np.ndarray:
        """Coefficient of Omega in p_a of Eq. 2.66 for an external damping ``coefficient``."""
        de = coefficient * self.eccentricity
        return np.array([de * math.sin(self.eccentricity_angle), -de * math.cos(self.eccentricity_angle), 0.0, 0.0])


@dataclass(frozen=True)
class RigidSupport:
    """A rigid bearing at a node: ``kind='pinned'`` fixes zeta and eta (the seed's
    self-aligning bearings); ``'clamped'`` fixes the rotations too.
    """

    node: int
    kind: str = "pinned"

    @property
    def fixed_dofs(self) -> tuple[int, ...]:
        return (ZETA, ETA) if self.kind == "pinned" else (ZETA, ETA, PHI_ZETA, PHI_ETA)


#: a bearing's coefficients, in the case file's names: stiffness (N/m) and damping (N s/m) on (z, y)
BEARING_COEFFICIENTS = ("stiffness_z", "stiffness_y", "stiffness_zy", "stiffness_yz",
                        "damping_z", "damping_y", "damping_zy", "damping_yz")


@dataclass(frozen=True)
class FlexibleBearing:
    """A linear bearing or seal at a node, in the fixed frame (Eqs. 2.102-2.103, generalised).

    The force on the shaft is ``-K q - C q'`` on the node's fixed-frame pair ``q = (z, y)`` with

    ``K = [[stiffness_z, stiffness_zy], [stiffness_yz, stiffness_y]]`` (N/m) and
    ``C = [[damping_z, damping_zy], [damping_yz, damping_y]]`` (N s/m):

    full 2 x 2 matrices whose cross terms are independent (an oil film's are not
    symmetric).  The seed's bearing is the diagonal case.  ``mass`` (kg) is a
    bearing housing that moves with the node.  ``table`` tabulates any of the
    coefficients over speed (:class:`~anisorotor.model.speed_table.SpeedTable`,
    interpolated linearly, no extrapolation); the bearing's other coefficients are
    the constant fields.  Equations are built from a bearing at one speed
    (:meth:`at_speed`).

    Examples
    --------
    >>> from anisorotor.model.speed_table import SpeedTable
    >>> b = FlexibleBearing(0, 1e6, 1e6, 50.0, 50.0, stiffness_zy=2e5, stiffness_yz=-2e5)
    >>> b.stiffness_matrix().tolist(), b.is_isotropic
    ([[1000000.0, 200000.0], [-200000.0, 1000000.0]], True)
    >>> t = SpeedTable((0.0, 1000.0), (("stiffness_zy", (0.0, 4e5)), ("stiffness_yz", (0.0, -4e5))))
    >>> FlexibleBearing(0, 1e6, 1e6, table=t).at_speed(500.0).stiffness_zy
    200000.0
    """

    node: int
    stiffness_z: float
    stiffness_y: float
    damping_z: float = 0.0
    damping_y: float = 0.0
    mass: float = 0.0
    stiffness_zy: float = 0.0
    stiffness_yz: float = 0.0
    damping_zy: float = 0.0
    damping_yz: float = 0.0
    table: SpeedTable | None = None
    pedestal_mass: float = 0.0
    support_stiffness_z: float = 0.0
    support_stiffness_y: float = 0.0
    support_damping_z: float = 0.0
    support_damping_y: float = 0.0

    def __post_init__(self):
        if self.table is not None:
            unknown = [n for n in self.table.names if n not in BEARING_COEFFICIENTS]
            if unknown:
                raise ValueError(f"{unknown[0]}: not a bearing coefficient (one of {', '.join(BEARING_COEFFICIENTS)})")
            object.__setattr__(self, "table", replace(self.table, owner=f"the bearing at node {self.node}"))
        for name in BEARING_COEFFICIENTS:
            for v in self._values(name):
                if not math.isfinite(v):
                    raise ValueError(f"{name}: must be finite, got {v}")
                if name in ("stiffness_z", "stiffness_y") and v <= 0:
                    raise ValueError(f"{name}: a direct stiffness must be positive, got {v}")
                if name in ("damping_z", "damping_y") and v < 0:
                    raise ValueError(f"{name}: a direct damping must not be negative, got {v}")
        for name in ("mass", "pedestal_mass", "support_damping_z", "support_damping_y"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name}: must be finite and not negative, got {v}")
        if self.has_pedestal:
            for name in ("support_stiffness_z", "support_stiffness_y"):
                v = getattr(self, name)
                if not (math.isfinite(v) and v > 0):
                    raise ValueError(f"{name}: a pedestal needs a positive support stiffness in both directions, "
                                     f"got {v}")

    def _values(self, name: str) -> np.ndarray:
        """A coefficient's values: its table column, or its constant."""
        if self.table is not None and name in self.table.names:
            return self.table.column(name)
        return np.array([float(getattr(self, name))])

    @property
    def is_speed_dependent(self) -> bool:
        return self.table is not None

    @property
    def speed_range(self) -> tuple[float, float]:
        """Speeds (rad/s) at which the bearing has coefficients: its table's, or all for a constant one."""
        return self.table.range if self.table is not None else (0.0, math.inf)

    @property
    def has_pedestal(self) -> bool:
        """A pedestal: the bearing's K and C act between the node and a pedestal of ``pedestal_mass``
        on its own coordinates, which stands on the ground through the support stiffness and damping.
        """
        return bool(self.pedestal_mass or self.support_stiffness_z or self.support_stiffness_y
                    or self.support_damping_z or self.support_damping_y)

    def at_speed(self, speed: float) -> "FlexibleBearing":
        """The bearing with its tabulated coefficients interpolated at ``speed`` (rad/s): constant."""
        if self.table is None:
            return self
        return replace(self, table=None, **self.table.at(speed))  # type: ignore[arg-type]

    def stiffness_matrix(self) -> np.ndarray:
        """``K`` on (z, y), N/m (at one speed)."""
        self._require_constant()
        return np.array([[self.stiffness_z, self.stiffness_zy], [self.stiffness_yz, self.stiffness_y]], dtype=float)

    def damping_matrix(self) -> np.ndarray:
        """``C`` on (z, y), N s/m (at one speed)."""
        self._require_constant()
        return np.array([[self.damping_z, self.damping_zy], [self.damping_yz, self.damping_y]], dtype=float)

    def _require_constant(self):
        if self.table is not None:
            raise ValueError(f"speeds: the bearing at node {self.node} has speed-dependent coefficients; "
                             "take it at a speed first (at_speed)")

    @property
    def is_isotropic(self) -> bool:
        """Whether K and C commute with every rotation about the shaft (``a I + b S``), at every
        tabulated speed: then the bearing is time-invariant in the rotating frame too.
        Direct terms equal and cross terms opposite (``k_zy = -k_yz``): the classic cross-coupling.
        """
        v = self._values
        return bool(np.all(v("stiffness_z") == v("stiffness_y")) and np.all(v("damping_z") == v("damping_y"))
                    and np.all(v("stiffness_zy") == -v("stiffness_yz"))
                    and np.all(v("damping_zy") == -v("damping_yz"))
                    and self.support_stiffness_z == self.support_stiffness_y
                    and self.support_damping_z == self.support_damping_y)

    def terms(self, gravity: float = 0.0) -> Terms:
        """The bearing's fixed-frame terms (Eqs. 2.102-2.103): ``K``, ``C`` and the housing mass;
        in the rotating frame they become Eqs. 2.104-2.108 (periodic unless :attr:`is_isotropic`).

        With a pedestal the bearing acts on the relative motion of the node ``q`` and the pedestal
        ``p`` (coordinates :data:`PEDESTAL_NAMES` of the node): ``[[K, -K], [-K, K + K_s]]`` on
        ``(q, p)`` and the same for damping, with the pedestal's mass and weight on ``p``.
        """
        kb, cb = self.stiffness_matrix(), self.damping_matrix()
        dofs = node_dofs(self.node, DOF_NAMES[:2])
        loads = _weight(self.mass, gravity) if self.mass else {}
        if not self.has_pedestal:
            mats = {"K0": kb, "D0": cb}
            if self.mass:
                mats["M"] = self.mass * np.eye(2)
            return Terms("fixed", dofs, mats, loads)
        ks = np.diag([self.support_stiffness_z, self.support_stiffness_y])
        cs = np.diag([self.support_damping_z, self.support_damping_y])
        mats = {"K0": np.block([[kb, -kb], [-kb, kb + ks]]), "D0": np.block([[cb, -cb], [-cb, cb + cs]]),
                "M": np.diag([self.mass, self.mass, self.pedestal_mass, self.pedestal_mass])}
        wq, wp = _weight(self.mass, gravity), _weight(self.pedestal_mass, gravity)
        loads = {k: np.r_[wq[k], wp[k]] for k in wq}
        return Terms("fixed", dofs + node_dofs(self.node, PEDESTAL_NAMES), mats, loads)


@dataclass(frozen=True)
class PointMass:
    """A translational point mass at a node (kg): a damper ring, a bearing housing."""

    node: int
    mass: float

    def terms(self, gravity: float = 0.0) -> Terms:
        """A translational mass (Eq. 2.71) and its weight (Eq. 2.44), rotating frame."""
        return Terms("rotating", node_dofs(self.node, DOF_NAMES[:2]), rigid_body_matrices(self.mass)[0],
                     _weight(self.mass, gravity))
