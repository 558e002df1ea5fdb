"""Plain journal bearings by the short-bearing (Ocvirk) theory: coefficients over speed.

Friswell, Penny, Garvey and Lees, *Dynamics of Rotating Machines* (2010), Sec. 5.5:
a bearing of diameter ``D``, length ``L``, radial clearance ``c`` and oil
viscosity ``eta`` carrying a static load ``f`` at speed ``Omega`` has the
modified Sommerfeld number ``S_s = D Omega eta L^3 / (8 f c^2)``; the static
eccentricity ratio ``e`` solves the quartic in ``x = e^2``

``x^4 - 4 x^3 + (6 - S_s^2 (16 - pi^2)) x^2 - (4 + pi^2 S_s^2) x + 1 = 0``

(the square of ``S_s = (1 - e^2)^2 / (e sqrt(pi^2 (1 - e^2) + 16 e^2))``, the short bearing's
load capacity ``f = eta Omega R L^3 e sqrt(pi^2 (1 - e^2) + 16 e^2) / (4 c^2 (1 - e^2)^2)``),
and the stiffness and damping are ``k_ij = (f / c) a_ij(e)`` and
``d_ij = (f / (c Omega)) b_ij(e)`` with the short-bearing functions below.  Friswell et al. write them
with ``x`` horizontal and ``y`` vertical, up against the load, the shaft turning from ``x`` towards ``y``
(ROSS's ``fluid_flow`` labels the same functions so); the one that grows without bound as ``e -> 1``,
``a_yy``, is along the load, where the film closes.  In anisorotor's fixed frame the load (gravity) acts
along +z and the shaft turns from z towards y, so ``x -> y`` and ``y -> -z``: ``k_zz = k_yy``,
``k_yy = k_xx``, ``k_zy = -k_yx``, ``k_yz = -k_xy`` (and the same for damping).  This is the Jacobian of
the nonlinear film force below at the equilibrium (``tests/test_journal_nonlinear.py``); the tables
built before this mapping was checked had ``u -> z`` along the load, a quarter turn off.

**The nonlinear force** (:class:`JournalBearing`, :func:`short_bearing_force`) is the same theory's pressure
field, integrated at any journal position and velocity.  With the journal centre at ``(z, y)`` (fixed frame,
from the bearing centre) and the angle ``theta`` measured from z towards y (the direction of rotation), the
film is ``h = c - z cos(theta) - y sin(theta)``.  The short-bearing Reynolds equation (Friswell et al. 2010,
Sec. 5.5; Childs, *Turbomachinery Rotordynamics* (1993), Ch. 3) with ``p = 0`` at the bearing's ends,

``d/dx (h^3 / (12 eta) dp/dx) = G(theta)``,  ``G = (Omega / 2) dh/dtheta + dh/dt``
``= (Omega z / 2 - y') sin(theta) - (Omega y / 2 + z') cos(theta)``,

gives ``p = 6 eta G (x^2 - L^2 / 4) / h^3`` along the bearing's axis ``x``, and over its length
``int p dx = -eta L^3 G / h^3``.  Half-Sommerfeld cavitation keeps the pressure where it is positive,
``G < 0``: with ``G = rho sin(theta + beta)`` that is the half circle ``theta = pi - beta + s``,
``0 < s < pi``, on which ``G = -rho sin(s)``.  The force on the journal,

``(F_z, F_y) = -R int p (cos(theta), sin(theta)) dtheta dx``
``= -eta R L^3 rho int_0^pi sin(s) (cos(theta), sin(theta)) / h^3 ds``,

is integrated by Gauss-Legendre over ``s`` (:data:`FILM_POINTS` points; the integrand is smooth and its
nearest complex singularity stays off the interval while ``e < 1``).  The boundary moves with the state, but
the integrand vanishes on it (``G = 0``), so the derivatives are the integrals of the derivatives, and the
Jacobian at the static equilibrium is the short-bearing coefficients above (``K = -dF/dq``, ``C = -dF/dq'``;
``tests/test_journal_nonlinear.py``).  At static equilibrium the journal sits at ``e c`` from the centre at
the attitude angle ``psi``, ``tan(psi) = pi sqrt(1 - e^2) / (4 e)``, from the load line (z) towards y
(:meth:`JournalBearing.equilibrium`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from anisorotor.model.elements import DOF_NAMES, FlexibleBearing, Terms, node_dofs
from anisorotor.model.speed_table import SpeedTable, SpeedTableError

__all__ = ["short_bearing_coefficients", "short_bearing_table", "eccentricity_ratio", "short_bearing_force",
           "film_force", "film_quadrature", "JournalBearing", "FILM_POINTS", "JOURNAL_KEYS"]

#: Gauss-Legendre points over the film's positive half (module notes): the force to rounding for e <= 0.9
FILM_POINTS = 64
#: a journal bearing's geometry and oil, in the case file's names (m, m, m, Pa s)
JOURNAL_KEYS = ("diameter", "length", "clearance", "viscosity")


def eccentricity_ratio(sommerfeld: float) -> float:
    """The static eccentricity ratio of a short bearing at modified Sommerfeld number ``S_s``.

    Examples
    --------
    >>> round(eccentricity_ratio(1.0), 6)
    0.268227
    """
    s2 = float(sommerfeld) ** 2
    roots = np.roots([1.0, -4.0, 6.0 - s2 * (16.0 - np.pi**2), -(4.0 + np.pi**2 * s2), 1.0])
    x = roots[(np.abs(roots.imag) < 1e-10) & (roots.real > 0) & (roots.real < 1)].real
    if x.size != 1:
        raise ValueError(f"journal: no unique eccentricity for the Sommerfeld number {sommerfeld:g}")
    return float(np.sqrt(x[0]))


def short_bearing_coefficients(load: float, speed: float, diameter: float, length: float, clearance: float,
                               viscosity: float) -> dict[str, float]:
    """Stiffness (N/m) and damping (N s/m) of a short plain journal bearing, in the case file's names."""
    if not all(v > 0 for v in (load, speed, diameter, length, clearance, viscosity)):
        raise ValueError("journal: load, speed, diameter, length, clearance and viscosity must be positive")
    e = eccentricity_ratio(diameter * speed * viscosity * length**3 / (8.0 * load * clearance**2))
    p2, e2, r = np.pi**2, e * e, np.sqrt(1.0 - e * e)
    h0 = 1.0 / (p2 * (1.0 - e2) + 16.0 * e2) ** 1.5
    ks, ds = load / clearance * h0, load / (clearance * speed) * h0
    # Friswell et al.'s functions, x horizontal and y up against the load (module notes)
    k_xx = ks * 4.0 * (p2 * (2.0 - e2) + 16.0 * e2)
    k_xy = ks * np.pi * (p2 * (1.0 - e2) ** 2 - 16.0 * e2 * e2) / (e * r)
    k_yx = -ks * np.pi * (p2 * (1.0 - e2) * (1.0 + 2.0 * e2) + 32.0 * e2 * (1.0 + e2)) / (e * r)
    k_yy = ks * 4.0 * (p2 * (1.0 + 2.0 * e2) + 32.0 * e2 * (1.0 + e2) / (1.0 - e2))
    d_xx = ds * 2.0 * np.pi * r * (p2 * (1.0 + 2.0 * e2) - 16.0 * e2) / e
    d_xy = -ds * 8.0 * (p2 * (1.0 + 2.0 * e2) - 16.0 * e2)
    d_yy = ds * 2.0 * np.pi * (p2 * (1.0 - e2) ** 2 + 48.0 * e2) / (e * r)
    # x -> y, y -> -z: the load along +z, the shaft turning from z towards y
    return {"stiffness_z": k_yy, "stiffness_zy": -k_yx, "stiffness_yz": -k_xy, "stiffness_y": k_xx,
            "damping_z": d_yy, "damping_zy": -d_xy, "damping_yz": -d_xy, "damping_y": d_xx}


def short_bearing_table(speeds, **bearing) -> SpeedTable:
    """The coefficients of :func:`short_bearing_coefficients` tabulated at ``speeds`` (rad/s).

    Examples
    --------
    >>> t = short_bearing_table([100.0, 200.0], load=1e4, diameter=0.1, length=0.03, clearance=1e-4,
    ...                         viscosity=0.03)
    >>> t.names[:2], t.range
    (('stiffness_z', 'stiffness_zy'), (100.0, 200.0))
    """
    rows = [short_bearing_coefficients(speed=float(w), **bearing) for w in speeds]
    return SpeedTable(tuple(float(w) for w in speeds), tuple((k, tuple(r[k] for r in rows)) for k in rows[0]))


def film_quadrature(points: int = FILM_POINTS) -> np.ndarray:
    """``(points, 3)``: ``cos(s_k), sin(s_k), w_k`` of the Gauss-Legendre rule on ``0 < s < pi``
    (the film's positive half, module notes), the rows the time integration's kernel reads.
    """
    x, w = np.polynomial.legendre.leggauss(int(points))
    s = 0.5 * np.pi * (x + 1.0)
    return np.column_stack([np.cos(s), np.sin(s), 0.5 * np.pi * w])


_QUADRATURE = film_quadrature()


def short_bearing_force(z, y, z_dot, y_dot, speed, diameter, length, clearance, viscosity,
                        quadrature=None) -> tuple[float, float]:
    """The film force ``(F_z, F_y)`` (N) on a journal at ``(z, y)`` (m) moving at ``(z', y')`` (m/s), fixed
    frame, the shaft turning at ``speed`` (rad/s) from z towards y: the short-bearing pressure with
    half-Sommerfeld cavitation (module notes).

    Examples
    --------
    >>> f = 1e4
    >>> b = dict(diameter=0.1, length=0.03, clearance=1e-4, viscosity=0.03)
    >>> z, y = JournalBearing(0, **b, load=f).equilibrium(200.0)
    >>> fz, fy = short_bearing_force(z, y, 0.0, 0.0, 200.0, **b)
    >>> round(fz / f, 9), round(fy / f, 9)
    (-1.0, 0.0)
    """
    q = _QUADRATURE if quadrature is None else quadrature
    fz, fy = film_force(z, y, z_dot, y_dot, speed, 0.5 * diameter, length, clearance, viscosity, q)
    return float(fz), float(fy)


def film_force(z, e, zd, ed, W, radius, length, clearance, viscosity, jq):
    """:func:`short_bearing_force` in the time integration's terms: journal at ``(z, e)`` moving at
    ``(zd, ed)`` (fixed frame), speed ``W``, bearing ``radius``, quadrature ``jq`` (:func:`film_quadrature`).
    Scalar loops only: the compiled kernels take this function itself
    (:func:`anisorotor.numerics.time_kernels._film`), so the law is written once.
    """
    a = 0.5 * W * z - ed
    b = -0.5 * W * e - zd
    rho = math.sqrt(a * a + b * b)
    if rho == 0.0:
        return 0.0, 0.0
    c1 = -a / rho  # theta_1 = pi - beta, the film's positive half starts there
    s1 = b / rho
    fz = 0.0
    fe = 0.0
    for k in range(jq.shape[0]):
        ct = c1 * jq[k, 0] - s1 * jq[k, 1]
        st = s1 * jq[k, 0] + c1 * jq[k, 1]
        h = clearance - z * ct - e * st
        g = jq[k, 2] * jq[k, 1] / (h * h * h)
        fz += g * ct
        fe += g * st
    scale = -radius * viscosity * length * length * length * rho
    return scale * fz, scale * fe


@dataclass(frozen=True)
class JournalBearing:
    """A plain journal bearing at ``node``: the short-bearing (Ocvirk) film with half-Sommerfeld cavitation.

    ``diameter``, ``length`` and radial ``clearance`` (m), oil ``viscosity`` (Pa s); ``load`` (N) the static
    load it carries along +z (None: from the rotor's weight, :meth:`anisorotor.model.rotor.Rotor.journal_loads`);
    ``mass`` (kg) a housing or journal mass moving with the node, as for a flexible bearing.

    The film is nonlinear (module notes).  Linear analyses take the rotor at a speed
    (:meth:`~anisorotor.model.rotor.Rotor.at_speed`), where the bearing is its linearization at the static
    equilibrium (:meth:`linearized`); the time integration evaluates the force itself, and the rotor's
    equations then leave the film out (``nonlinear=True``: :meth:`terms` is the mass alone).

    Examples
    --------
    >>> b = JournalBearing(0, diameter=0.1, length=0.03, clearance=1e-4, viscosity=0.03, load=1e4)
    >>> round(b.linearized(200.0).stiffness_z / 1e8, 4)
    13.5391
    """

    node: int
    diameter: float
    length: float
    clearance: float
    viscosity: float
    load: float | None = None
    mass: float = 0.0
    nonlinear: bool = False

    kind = "journal"

    def __post_init__(self):
        bad = self.problem()
        if bad is not None:
            raise ValueError(f"{bad[0]}: {bad[1]}")

    def problem(self) -> tuple[str, str] | None:
        """The first key with a value this bearing cannot have and why, or None."""
        for key in JOURNAL_KEYS:
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                return key, f"must be positive, got {v}"
        if self.clearance >= 0.5 * self.diameter:
            return "clearance", f"the radial clearance must be below the radius, got {self.clearance}"
        if self.load is not None and not (math.isfinite(self.load) and self.load > 0):
            return "load", f"must be positive (N along +z, the direction of gravity), got {self.load}"
        if not (math.isfinite(self.mass) and self.mass >= 0):
            return "mass", f"must be finite and not negative, got {self.mass}"
        return None

    @property
    def geometry(self) -> dict:
        """The keyword arguments of :func:`short_bearing_force` and :func:`short_bearing_coefficients`."""
        return {k: float(getattr(self, k)) for k in JOURNAL_KEYS}

    @property
    def is_speed_dependent(self) -> bool:
        """Its linearization changes with speed, unless the film is left to the time integration."""
        return not self.nonlinear

    @property
    def is_isotropic(self) -> bool:
        """The linearized film is not (its K and C are not ``a I + b S``); the mass alone is."""
        return self.nonlinear

    has_pedestal = False

    @property
    def speed_range(self) -> tuple[float, float]:
        """Speeds (rad/s) where the bearing has a linearization: any above 0 (no film at rest)."""
        return 0.0, math.inf

    def _load(self, load):
        f = self.load if load is None else load
        if f is None:
            raise ValueError(f"load: the journal bearing at node {self.node} has no load; take it from its rotor "
                             "(Rotor.at_speed) or give it")
        return float(f)

    def _speed(self, speed) -> float:
        w = float(speed)
        if not (math.isfinite(w) and w > 0):
            raise SpeedTableError(f"speed: {w:g} rad/s: the journal bearing at node {self.node} has no oil film "
                                  "below a positive speed (its static eccentricity is the clearance at rest), so "
                                  "no linearization there")
        return w

    def equilibrium(self, speed: float, load: float | None = None) -> tuple[float, float]:
        """The static position ``(z, y)`` (m) of the journal centre under ``load`` (N, along +z) at ``speed``
        (module notes: ``e c`` at the attitude angle from z towards y).
        """
        f, w = self._load(load), self._speed(speed)
        g = self.geometry
        e = eccentricity_ratio(g["diameter"] * w * g["viscosity"] * g["length"] ** 3 / (8.0 * f * g["clearance"] ** 2))
        psi = math.atan2(math.pi * math.sqrt(1.0 - e * e), 4.0 * e)
        return e * g["clearance"] * math.cos(psi), e * g["clearance"] * math.sin(psi)

    def force(self, z, y, z_dot, y_dot, speed) -> tuple[float, float]:
        """The film force ``(F_z, F_y)`` (N) at a journal position and velocity (:func:`short_bearing_force`)."""
        return short_bearing_force(z, y, z_dot, y_dot, speed, **self.geometry)

    def linearized(self, speed: float, load: float | None = None) -> FlexibleBearing:
        """The bearing linearized at its static equilibrium at ``speed`` (rad/s) under ``load`` (N; default its
        own): a :class:`~anisorotor.model.elements.FlexibleBearing` with the short-bearing coefficients.
        """
        w = self._speed(speed)
        coeffs = short_bearing_coefficients(load=self._load(load), speed=w, **self.geometry)
        return FlexibleBearing(self.node, mass=self.mass, **coeffs)  # type: ignore[arg-type]

    def terms(self, gravity: float = 0.0) -> Terms:
        """The mass moving with the node and its weight (fixed frame): the film is not a linear term (it is the
        time integration's nonlinear force, or the linearization of :meth:`linearized`).
        """
        dofs = node_dofs(self.node, DOF_NAMES[:2])
        if not self.mass:
            return Terms("fixed", dofs, {}, {})
        return Terms("fixed", dofs, {"M": self.mass * np.eye(2)},
                     {"g_c": np.array([self.mass * gravity, 0.0]), "g_s": np.array([0.0, -self.mass * gravity])})
