"""A transverse crack in a shaft element, breathing with the rotation (weight-dominated).

**Compliance law.**  A straight-fronted crack of depth ``a`` in a solid round shaft of radius ``R``
adds a local rotational flexibility, from the strain energy release of Paris' equation integrated
over the crack face strip by strip (Dimarogonas and Papadopoulos, J. Sound Vib. 91 (1983) 583;
Papadopoulos and Dimarogonas, J. Sound Vib. 117 (1987) 81).  In the crack face, ``x`` runs along
the crack front (half width ``b = sqrt(a (2R - a))``), each strip at ``x`` has height
``h' = 2 sqrt(R^2 - x^2)`` and crack depth ``alpha(x) = sqrt(R^2 - x^2) - (R - a)``; with
plane strain (``E' = E / (1 - nu^2)``), for a bending moment ``M`` and ``K_I = M k(x, h)``,

    c = (2 / E') int_-b^b int_0^alpha(x) k(x, h)^2 dh dx,

* about the axis along the crack front (the moment that opens the crack, bending towards the
  crack's mouth): ``k = 4 sqrt(R^2 - x^2) / (pi R^4) sqrt(pi h) F2(h / h')``,
* about the axis through the mouth: ``k = 4 x / (pi R^4) sqrt(pi h) F1(h / h')``,

with Tada's edge-crack factors for a strip in bending and in tension
``F2(s) = sqrt(tan(pi s/2) / (pi s/2)) (0.923 + 0.199 (1 - sin(pi s/2))^4) / cos(pi s/2)`` and
``F1(s) = sqrt(tan(pi s/2) / (pi s/2)) (0.752 + 2.02 s + 0.37 (1 - sin(pi s/2))^3) / cos(pi s/2)``
(the shear and coupling terms of the full 6 x 6 compliance are left out: bending only).  The depth is
limited to ``a / D <= 0.5``: deeper, the crack passes the centre, the strips at the ends of the crack
front are cut through (``h / h' -> 1``) and the factors' ``1 / cos`` makes the integrals diverge.

**Element.**  The crack is a rotational spring of these two compliances at ``position`` along its
element: with node 1 held, the tip flexibility grows by ``c b b^T`` per bending plane
(``b = (L - x_c, 1)``, the lever of a tip force and a tip moment), and the element stiffness follows
from the tip stiffness and the element's rigid-body map (:func:`open_stiffness`).  This works for any
element (Euler-Bernoulli, Timoshenko, tapered): the crack changes the stiffness only.

**Breathing.**  The crack is open where its mouth is on the tension side of the static sag (the shaft's
weight dominates its vibration: the linear periodic approximation).  With the mouth at the angle
``theta`` from zeta in the rotating frame (``angle``) and the tension side at ``psi`` from z in the
fixed frame (``tension``; 0, the direction of gravity, for a shaft sagging between its bearings),
the mouth faces the tension side at ``phi + theta = psi`` and the stiffness is
``K_closed - f(phi) (K_closed - K_open)``:

* ``"mayes"``: ``f = (1 + cos(phi + theta - psi)) / 2`` (Mayes and Davies 1984);
* ``"gasch"``: ``f = 1`` while ``cos(phi + theta - psi) > 0``, else 0 (Gasch 1976, switching);
* ``"open"``: ``f = 1`` (an open notch: a time-invariant asymmetry in the rotating frame).

* ``"response"``: Gasch's switch driven by the response: ``f = 1`` while the bending strain at the crack's
  mouth is tensile, ``eps_m(q) > 0``, computed from the current state (below).  Every analysis but the time
  integration takes its weight-dominated limit, the ``"gasch"`` gate at ``tension``.

The three breathing models but the last are periodic with ``2 pi / Omega``
(:mod:`anisorotor.equations.phase`).

**The strain at the mouth** (``"response"``).  With ``u_m = cos(theta) zeta + sin(theta) eta`` the
deflection towards the mouth, the fibre at the mouth (radius ``R`` from the axis) is stretched by
``eps_m = -R u_m''(x_c)``.  The curvature is the closed element's: its bending moment towards the mouth at
the crack, from the forces on its right node ``F_2 = K_closed[2, :] u`` (tip force and moment,
``M_m = g^T F_2``, ``g`` the lever ``b`` of the compliance above in the plane towards the mouth), is
``E I u_m''(x_c)`` (exact for the Hermite and Timoshenko elements, which carry nodal loads exactly), so

    eps_m = s^T u,   s^T = -(R / E I) g^T K_closed[2, :]      (:meth:`Crack.strain_row`),

linear in the element's nodal coordinates ``u`` (rotating frame).  The moment that opens the crack is the
same in sign whether the crack is open or closed (the crack's flexibility divides it by
``1 + c g^T K_tip g > 0``, ``K_tip`` the closed element's stiffness at its right node, Sherman-Morrison), so
the switch is consistent from either side.  Under the static sag alone the state in the rotating frame is
the fixed-frame sag turned by ``-phi``: ``u_m''(x_c) = kappa_z cos(phi + theta) + kappa_y sin(phi + theta)``
with ``(kappa_z, kappa_y)`` the sag's curvature, ``eps_m > 0`` exactly where ``cos(phi + theta - psi) > 0``
with ``psi`` the direction of ``-(kappa_z, kappa_y)``: Gasch's periodic gate at the tension side ``psi``
(``tension``: 0 where the shaft sags, ``kappa_z < 0``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from anisorotor.model.elements import PLANE_V, PLANE_W, Terms, node_dofs
from anisorotor.model.sections import Circle

__all__ = ["Crack", "crack_compliance", "open_stiffness", "BREATHING", "MAX_DEPTH"]

BREATHING = ("mayes", "gasch", "open", "response")
#: the deepest crack the compliance law takes (module notes)
MAX_DEPTH = 0.5


def _f_tension(s):
    t = 0.5 * math.pi * s
    return math.sqrt(math.tan(t) / t) * (0.752 + 2.02 * s + 0.37 * (1.0 - math.sin(t)) ** 3) / math.cos(t)


def _f_bending(s):
    t = 0.5 * math.pi * s
    return math.sqrt(math.tan(t) / t) * (0.923 + 0.199 * (1.0 - math.sin(t)) ** 4) / math.cos(t)


@lru_cache(maxsize=256)
def _dimensionless(depth: float) -> tuple[float, float]:
    """``c E R^3 / (1 - nu^2)`` of the opening and the other bending direction, at ``a / D = depth``."""
    if depth == 0.0:
        return 0.0, 0.0
    R = 1.0
    a = 2.0 * depth * R
    b = math.sqrt(a * (2.0 * R - a))

    def alpha(x):
        return math.sqrt(R * R - x * x) - (R - a)

    def opening(h, x):
        hp = 2.0 * math.sqrt(R * R - x * x)
        return (4.0 * math.sqrt(R * R - x * x) / (math.pi * R**4)) ** 2 * math.pi * h * _f_bending(h / hp) ** 2

    def other(h, x):
        hp = 2.0 * math.sqrt(R * R - x * x)
        return (4.0 * x / (math.pi * R**4)) ** 2 * math.pi * h * _f_tension(h / hp) ** 2

    # scipy.integrate (with scipy.special and scipy.optimize: a third of a second) loaded only where a crack
    # is evaluated, not by every import of the model
    from scipy import integrate

    opts = {"epsabs": 0.0, "epsrel": 1e-11}
    c1 = integrate.dblquad(opening, -b, b, 0.0, alpha, **opts)[0]
    c2 = integrate.dblquad(other, -b, b, 0.0, alpha, **opts)[0]
    return 2.0 * c1, 2.0 * c2


def crack_compliance(depth: float, diameter: float, young_modulus: float, poisson: float) -> tuple[float, float]:
    """Local rotational compliances (rad / (N m)) of a crack of relative depth ``a / D = depth`` (module notes).

    Returns ``(c_open, c_other)``: for bending that opens the crack (the moment about the crack
    front) and for bending about the axis through its mouth.

    Examples
    --------
    >>> c1, c2 = crack_compliance(0.3, 0.05, 2.1e11, 0.3)
    >>> bool(c1 > c2 > 0), crack_compliance(0.0, 0.05, 2.1e11, 0.3)
    (True, (0.0, 0.0))
    """
    if not 0.0 <= depth <= MAX_DEPTH:
        raise ValueError(f"depth: the relative crack depth a/D must lie in [0, {MAX_DEPTH}] (the compliance law "
                         f"diverges for a crack past the centre), got {depth}")
    c1, c2 = _dimensionless(float(depth))
    scale = (1.0 - poisson**2) / (young_modulus * (0.5 * diameter) ** 3)
    return c1 * scale, c2 * scale


def open_stiffness(k: np.ndarray, length: float, position: float, angle: float,
                   compliance: tuple[float, float]) -> np.ndarray:
    """The stiffness (8 x 8, node 1 then node 2, ``zeta, eta, phi_zeta, phi_eta``) of element stiffness ``k``
    with an open crack (a rotational spring) at ``position`` (fraction of ``length`` from node 1), its
    mouth at ``angle`` from zeta; ``compliance = (c_open, c_other)`` (module notes).
    """
    c, s = math.cos(angle), math.sin(angle)
    lever = np.array([length * (1.0 - position), 1.0])  # tip force and tip moment -> moment at the crack
    planes = ((c * PLANE_W + s * PLANE_V, compliance[0]),     # deflection towards the mouth: the crack opens
              (-s * PLANE_W + c * PLANE_V, compliance[1]))    # deflection along the crack front
    k22 = k[4:, 4:]
    flex = np.linalg.inv(k22)
    for t, ci in planes:
        g = t[2:, 4:].T @ lever
        flex = flex + ci * np.outer(g, g)
    b = np.hstack([np.linalg.solve(k22, k[4:, :4]), np.eye(4)])  # elastic deformation: u2 - (rigid body of u1)
    out = b.T @ np.linalg.inv(flex) @ b
    return 0.5 * (out + out.T)


@dataclass(frozen=True)
class Crack:
    """A transverse crack on a shaft element (module notes).

    Parameters
    ----------
    element : int
        The case element (index into ``Rotor.elements``) the crack is on.
    depth : float
        Relative depth ``a / D`` in [0, 0.5].
    position : float
        Where along the element, as a fraction of its length from its left node (0..1).
    angle : float
        The crack mouth's direction in the rotating frame, rad from zeta.
    breathing : {"mayes", "gasch", "open", "response"}
    tension : float
        The fixed-frame direction (rad from z) of the tension side of the static sag: 0 for a shaft
        sagging between its bearings (gravity along +z), pi where it hogs (an overhang).  With
        ``"response"`` the time integration finds it from the state; the other analyses take it.
    poisson : float or None
        Poisson's ratio for the compliance law; None: from the element's material (``E / 2G - 1``).
    """

    element: int
    depth: float
    position: float = 0.5
    angle: float = 0.0
    breathing: str = "mayes"
    tension: float = 0.0
    poisson: float | None = None

    def __post_init__(self):
        if not 0.0 <= self.depth <= MAX_DEPTH:
            raise ValueError(f"depth: the relative crack depth a/D must lie in [0, {MAX_DEPTH}] (the compliance law "
                             f"diverges for a crack past the centre), got {self.depth}")
        if not 0.0 <= self.position <= 1.0:
            raise ValueError(f"position: a fraction of the element's length, 0..1, got {self.position}")
        if self.breathing not in BREATHING:
            raise ValueError(f"breathing: one of {', '.join(BREATHING)}, got {self.breathing!r}")
        if self.poisson is not None and not -1.0 < self.poisson < 0.5:
            raise ValueError(f"poisson: must lie in (-1, 0.5), got {self.poisson}")

    def compliance(self, element) -> tuple[float, float]:
        """``(c_open, c_other)`` on ``element`` (a ShaftElement with a round section)."""
        sec = element.section
        if not isinstance(sec, Circle) or element.tapered:
            raise ValueError(f"cracks: element {self.element} must be a uniform solid circle: the compliance law "
                             "(Dimarogonas and Papadopoulos) is for a round shaft")
        nu = self.poisson
        if nu is None:
            if element.material.shear_modulus is None:
                raise ValueError(f"cracks: element {self.element}'s material has no shear modulus; give the "
                                 "crack's poisson")
            nu = element.poisson_ratio
        return crack_compliance(self.depth, sec.diameter, element.material.young_modulus, nu)

    def strain_row(self, element, k_closed: np.ndarray, position: float) -> np.ndarray:
        """The bending strain at the crack's mouth per nodal coordinate of its (sub-)element, ``eps_m = s^T u``
        (8,: node 1 then node 2, ``zeta, eta, phi_zeta, phi_eta``; module notes): ``k_closed`` the element's
        closed stiffness, the crack at ``position`` along it.
        """
        c, s = math.cos(self.angle), math.sin(self.angle)
        mouth = c * PLANE_W + s * PLANE_V  # (u_m, u_m') of both nodes
        lever = np.array([element.length * (1.0 - position), 1.0])
        g = mouth[2:, 4:].T @ lever  # node-2 forces -> bending moment towards the mouth at the crack
        sec = element.section
        ei = element.material.young_modulus * sec.principal_moments[0]
        return -(0.5 * sec.diameter / ei) * (g @ k_closed[4:, :])

    def terms(self, element, k_closed: np.ndarray, node_a: int, node_b: int, position: float,
              index: int | None = None) -> Terms:
        """The crack's rotating-frame terms on the (sub-)element between ``node_a`` and ``node_b`` whose
        closed stiffness is ``k_closed``, the crack at ``position`` along it: ``-f(phi) (K_closed - K_open)``;
        ``index`` the crack's place in ``Rotor.cracks`` (needed with ``"response"``: it names the gate).
        """
        loss = k_closed - open_stiffness(k_closed, element.length, position, self.angle, self.compliance(element))
        dofs = node_dofs(node_a) + node_dofs(node_b)
        d = self.angle - self.tension  # the mouth faces the tension side at phi = -d
        if self.breathing == "open":
            mats = {"K0": -loss}
        elif self.breathing == "mayes":  # f = (1 + cos(phi + d)) / 2 = 1/2 + cos d cos(phi) / 2 - sin d sin(phi) / 2
            mats = {"K0": -0.5 * loss, "K0c1": -0.5 * math.cos(d) * loss, "K0s1": 0.5 * math.sin(d) * loss}
        elif self.breathing == "gasch":  # f = H(cos(phi + d))
            mats = {f"K0|open:{float(d)!r}": -loss}
        else:  # f = H(eps_m(q)); H(cos(phi + d)) in the weight-dominated limit
            if index is None:
                raise ValueError("cracks: a response-driven crack's terms need its index (the name of its gate)")
            mats = {f"K0|open:{float(d)!r}|crack:{int(index)}": -loss}
        return Terms("rotating", dofs, mats, {})
