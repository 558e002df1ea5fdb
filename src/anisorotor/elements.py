"""The building blocks of a rotor: shaft elements, disks and bearings.

Every element knows its own matrices in the DOF order of its node(s).  Per
node the seed's order is kept (Fig. 2.7): ``zeta, eta, phi_zeta, phi_eta``,
where ``phi_zeta`` is the rotation about the zeta axis (the slope of the eta
deflection, ``eta'``) and ``phi_eta`` the rotation about the eta axis
(``-zeta'``), consistent with the rigid-body kinematics of Eq. 2.83.

Speed enters every rotating-frame matrix as a polynomial (DESIGN.md): an
element contributes to the coefficient matrices

``M``, ``D0``, ``D1`` (x Omega), ``K0``, ``K1`` (x Omega), ``K2`` (x Omega^2),
``K3`` (x dOmega/dt)

so that ``D = D0 + Omega D1`` and ``C = K0 + Omega K1 + Omega^2 K2 + alpha K3``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .sections import Section

__all__ = ["Material", "ShaftElement", "Disk", "RigidSupport", "FlexibleBearing",
           "DOF_NAMES", "twisted_shaft", "STEEL", "PointMass"]

DOF_NAMES = ("zeta", "eta", "phi_zeta", "phi_eta")
ZETA, ETA, PHI_ZETA, PHI_ETA = range(4)

#: 2 x 2 skew matrix [[0, -1], [1, 0]]: the rotating frame's cross product in (zeta, eta)
SKEW = np.array([[0.0, -1.0], [1.0, 0.0]])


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


_TW, _TV = _plane_maps()


@dataclass(frozen=True)
class ShaftElement:
    """A massless Euler-Bernoulli shaft element with an asymmetric cross-section.

    Parameters
    ----------
    length : float
        Element length in m.
    section : Section
        Cross-section in its principal frame.
    orientation : float
        Angle beta (rad) of the section's principal axes from the rotating frame
        (Eq. 2.3).
    material : Material
        Young's modulus (and, for later models, density).

    Examples
    --------
    >>> from anisorotor.sections import Circle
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

    def stiffness(self) -> np.ndarray:
        """Element stiffness in (node 1, node 2) x (zeta, eta, phi_zeta, phi_eta).

        From the strain energy of asymmetric bending, Eq. 2.35:
        ``U = 1/2 int E (I_eta w''^2 + I_zeta v''^2 - 2 I_eta_zeta w'' v'') dx``.
        The cubic Hermite shape functions are exact for a massless uniform element
        loaded at its nodes, so this stiffness equals the inverse of the seed's
        flexibility route (Eqs. 2.46-2.53) after condensation.
        """
        kh = self.material.young_modulus * _hermite_stiffness(self.length)
        t = self.section.tensor(self.orientation)  # [[I_eta, -I_eta_zeta], [-I_eta_zeta, I_zeta]]
        return (t[0, 0] * _TW.T @ kh @ _TW + t[1, 1] * _TV.T @ kh @ _TV
                + t[0, 1] * (_TW.T @ kh @ _TV + _TV.T @ kh @ _TW))


def twisted_shaft(length: float, section: Section, n: int, start: float, stop: float,
                  material: Material = Material()) -> list[ShaftElement]:
    """``n`` equal elements whose orientations run linearly from ``start`` to ``stop`` (rad).

    The first element has ``start`` and the last ``stop`` (Sec. 3.4.3): with three
    elements and 0..60 deg this is model 7 (0/30/60 deg), which is how the seed's
    Tables C.4-C.5 read (their 3-element rows equal model 7's of Table C.2).

    Examples
    --------
    >>> from anisorotor.sections import Rectangle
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
    """

    node: int
    mass: float
    polar_inertia: float = 0.0
    axial_inertia: float = 0.0
    eccentricity: float = 0.0
    eccentricity_angle: float = 0.0

    def matrices(self) -> dict[str, np.ndarray]:
        """The disk's 4 x 4 coefficient matrices at its node (Eqs. 2.71 and 2.75)."""
        m, tp, ta = self.mass, self.polar_inertia, self.axial_inertia
        z = np.zeros((4, 4))
        M, D1, K2, K3 = z.copy(), z.copy(), z.copy(), z.copy()
        M[:2, :2] = m * np.eye(2)  # M_T, Eq. 2.71
        M[2:, 2:] = ta * np.eye(2)  # M_G, Eq. 2.75
        D1[:2, :2] = 2.0 * m * SKEW  # Coriolis, D_T of Eq. 2.71
        D1[2:, 2:] = -(tp - 2.0 * ta) * SKEW  # gyroscopic, D_G of Eq. 2.75
        K2[:2, :2] = -m * np.eye(2)  # centrifugal, C_T of Eq. 2.71
        K2[2:, 2:] = (tp - ta) * np.eye(2)  # C_G of Eq. 2.75
        K3[:2, :2] = m * SKEW  # angular acceleration, C_T of Eq. 2.71
        K3[2:, 2:] = -(tp - ta) * SKEW  # C_G of Eq. 2.75
        return {"M": M, "D1": D1, "K2": K2, "K3": K3}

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
    self-aligning bearings); ``'clamped'`` fixes the rotations too."""

    node: int
    kind: str = "pinned"

    @property
    def fixed_dofs(self) -> tuple[int, ...]:
        return (ZETA, ETA) if self.kind == "pinned" else (ZETA, ETA, PHI_ZETA, PHI_ETA)


@dataclass(frozen=True)
class FlexibleBearing:
    """An anisotropic flexible bearing at a node, given in the fixed frame (Eqs. 2.102-2.103).

    ``stiffness_z``, ``stiffness_y`` in N/m, ``damping_z``, ``damping_y`` in N s/m,
    ``mass`` in kg (a bearing housing that moves with the node; 0 for a massless bearing).
    """

    node: int
    stiffness_z: float
    stiffness_y: float
    damping_z: float = 0.0
    damping_y: float = 0.0
    mass: float = 0.0

    @property
    def is_isotropic(self) -> bool:
        return self.stiffness_z == self.stiffness_y and self.damping_z == self.damping_y


@dataclass(frozen=True)
class PointMass:
    """A translational point mass at a node (kg): a damper ring, a bearing housing."""

    node: int
    mass: float
