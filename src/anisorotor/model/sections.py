"""Shaft cross-sections: principal second moments, anisotropy and rotation.

Conventions (seed Sec. 2.1, Eqs. 2.3 and 2.5-2.7): a section is described in its
own principal frame (eta*, zeta*); ``i_eta_star`` is the integral of zeta*^2 dA
and ``i_zeta_star`` the integral of eta*^2 dA.  Turning the section by the
orientation angle beta about the shaft axis gives the second moments in the
rotating frame (eta, zeta) of Eqs. 2.5-2.7.

The anisotropy of a section is Eq. 2.142,
``mu_W = (I_zeta* - I_eta*) / (I_zeta* + I_eta*)``, taken with principal
moments ordered so that it lies in [0, 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

__all__ = [
    "Section",
    "Rectangle",
    "Circle",
    "Ellipse",
    "FlattedCircle",
    "Annulus",
    "GeneralSection",
    "rotated_moments",
]


def rotated_moments(i_eta_star, i_zeta_star, i_eta_zeta_star, beta):
    """Second moments in the rotating frame of a section turned by ``beta`` (rad).

    Implements Eqs. 2.5-2.7 of the seed.  Vectorized over ``beta``.

    Returns
    -------
    i_eta, i_zeta, i_eta_zeta : float or ndarray
        ``I_eta = int zeta^2 dA``, ``I_zeta = int eta^2 dA`` and
        ``I_eta_zeta = -int eta zeta dA``.

    Examples
    --------
    >>> i_eta, i_zeta, i_ez = rotated_moments(1.0, 3.0, 0.0, np.pi / 2)
    >>> round(float(i_eta), 12), round(float(i_zeta), 12), abs(round(float(i_ez), 12))
    (3.0, 1.0, 0.0)
    """
    c2 = np.cos(2.0 * np.asarray(beta, dtype=float))
    s2 = np.sin(2.0 * np.asarray(beta, dtype=float))
    mean = 0.5 * (i_eta_star + i_zeta_star)
    half = 0.5 * (i_eta_star - i_zeta_star)
    i_zeta = mean - half * c2 - i_eta_zeta_star * s2  # Eq. 2.5
    i_eta = mean + half * c2 + i_eta_zeta_star * s2  # Eq. 2.6
    i_eta_zeta = -half * s2 + i_eta_zeta_star * c2  # Eq. 2.7
    return i_eta, i_zeta, i_eta_zeta


@dataclass(frozen=True)
class Section:
    """Base class of a cross-section given in its own (eta*, zeta*) frame."""

    @property
    def area(self) -> float:  # pragma: no cover - overridden
        raise NotImplementedError

    @property
    def i_eta_star(self) -> float:  # pragma: no cover - overridden
        raise NotImplementedError

    @property
    def i_zeta_star(self) -> float:  # pragma: no cover - overridden
        raise NotImplementedError

    @property
    def i_eta_zeta_star(self) -> float:
        return 0.0

    @property
    def principal_moments(self) -> tuple[float, float]:
        """The principal second moments (smaller, larger) in m^4."""
        a, b, c = self.i_eta_star, self.i_zeta_star, self.i_eta_zeta_star
        mean = 0.5 * (a + b)
        rad = math.hypot(0.5 * (a - b), c)
        return mean - rad, mean + rad

    @property
    def anisotropy(self) -> float:
        """mu_W of Eq. 2.142: (I_max - I_min) / (I_max + I_min), in [0, 1)."""
        lo, hi = self.principal_moments
        return (hi - lo) / (hi + lo)

    def moments(self, beta: float = 0.0):
        """(I_eta, I_zeta, I_eta_zeta) of the section turned by ``beta`` radians."""
        return rotated_moments(self.i_eta_star, self.i_zeta_star, self.i_eta_zeta_star, beta)

    def tensor(self, beta=0.0) -> np.ndarray:
        """Second-moment tensor ``[[int zeta^2, int eta zeta], [int eta zeta, int eta^2]]``.

        In the (zeta, eta) coordinates of the rotating frame; it is what the
        strain energy Eq. 2.35 weights the bending curvatures (w'', v'') with.
        Vectorized over ``beta``: the tensor axes are last.
        """
        i_eta, i_zeta, i_ez = self.moments(beta)
        out = np.empty(np.shape(i_eta) + (2, 2))
        out[..., 0, 0] = i_eta
        out[..., 1, 1] = i_zeta
        out[..., 0, 1] = out[..., 1, 0] = -i_ez
        return out

    def to_dict(self) -> dict:  # pragma: no cover - overridden
        raise NotImplementedError

    def interpolate(self, other: "Section", xi: float) -> "Section":
        """The section a fraction ``xi`` of the way from this one to ``other`` (a tapered element).

        Both must be of the same kind; every dimension (diameters, widths, flat spacings, or a
        general section's moments and area) runs linearly, ``(1 - xi) a + xi b``, as ROSS's
        tapered elements do with ``idl, odl -> idr, odr``.

        Examples
        --------
        >>> mid = Annulus(0.05, 0.01).interpolate(Annulus(0.07, 0.03), 0.5)
        >>> round(mid.diameter, 12), round(mid.inner_diameter, 12), mid.thickness
        (0.06, 0.02, None)
        """
        if type(other) is not type(self):
            raise ValueError(f"section_right: a tapered element joins two sections of one kind, got "
                             f"{type(self).__name__} and {type(other).__name__}")
        values: dict = {}
        for f in fields(self):
            if not f.init or not f.compare:
                continue
            a, b = getattr(self, f.name), getattr(other, f.name)
            if a is None or b is None:
                if (a is None) != (b is None):
                    raise ValueError(f"section_right: {f.name} is given at one end of the taper only")
                values[f.name] = None
            else:
                values[f.name] = (1.0 - xi) * a + xi * b
        return type(self)(**values)


@dataclass(frozen=True)
class Rectangle(Section):
    """Rectangle of ``width`` b (along eta*) and ``thickness`` h (along zeta*).

    Examples
    --------
    >>> r = Rectangle.from_anisotropy(8e-3, 0.3)
    >>> round(r.anisotropy, 12)
    0.3
    >>> round(r.thickness / r.width, 6)  # Eq. 2.143: sqrt((1 - mu) / (1 + mu))
    0.733799
    """

    width: float
    thickness: float
    #: the mu_W the rectangle was made from, if any (kept so that saving writes it back)
    given_anisotropy: float | None = field(default=None, compare=False)
    shape: str = field(default="rectangle", init=False, repr=False)

    @classmethod
    def from_anisotropy(cls, width: float, anisotropy: float) -> "Rectangle":
        """The rectangle of Eq. 2.143: h = b sqrt((1 - mu_W) / (1 + mu_W))."""
        thickness = width * math.sqrt((1.0 - anisotropy) / (1.0 + anisotropy))
        return cls(width, thickness, given_anisotropy=anisotropy)

    @property
    def area(self) -> float:
        return self.width * self.thickness

    @property
    def i_eta_star(self) -> float:
        return self.width * self.thickness**3 / 12.0

    @property
    def i_zeta_star(self) -> float:
        return self.thickness * self.width**3 / 12.0

    def to_dict(self) -> dict:
        if self.given_anisotropy is not None:
            return {"shape": "rectangle", "width": self.width, "anisotropy": self.given_anisotropy}
        return {"shape": "rectangle", "width": self.width, "thickness": self.thickness}


@dataclass(frozen=True)
class Circle(Section):
    """Solid circle of ``diameter`` d.

    Examples
    --------
    >>> Circle(0.05).anisotropy
    0.0
    """

    diameter: float
    shape: str = field(default="circle", init=False, repr=False)

    @property
    def area(self) -> float:
        return math.pi * self.diameter**2 / 4.0

    @property
    def i_eta_star(self) -> float:
        return math.pi * self.diameter**4 / 64.0

    @property
    def i_zeta_star(self) -> float:
        return self.i_eta_star

    def to_dict(self) -> dict:
        return {"shape": "circle", "diameter": self.diameter}


@dataclass(frozen=True)
class Ellipse(Section):
    """Solid ellipse with axis ``width`` along eta* and ``thickness`` along zeta*."""

    width: float
    thickness: float
    shape: str = field(default="ellipse", init=False, repr=False)

    @property
    def area(self) -> float:
        return math.pi * self.width * self.thickness / 4.0

    @property
    def i_eta_star(self) -> float:
        return math.pi * self.width * self.thickness**3 / 64.0

    @property
    def i_zeta_star(self) -> float:
        return math.pi * self.thickness * self.width**3 / 64.0

    def to_dict(self) -> dict:
        return {"shape": "ellipse", "width": self.width, "thickness": self.thickness}


@dataclass(frozen=True)
class FlattedCircle(Section):
    """Circle of ``diameter`` d with two parallel flats ``thickness`` apart.

    The flats are normal to zeta*.  With alpha = asin(t / d) the moments are
    ``I_eta* = R^4 / 8 (4 alpha - sin 4 alpha)`` and
    ``I_zeta* = 2/3 R^4 (3 alpha / 4 + sin 2 alpha / 2 + sin 4 alpha / 16)``
    (integration of the circular segment; both give pi R^4 / 4 at t = d).

    Examples
    --------
    >>> round(FlattedCircle(8e-3, 5e-3).anisotropy, 2)  # the test rig, Sec. 4.1.1
    0.41
    """

    diameter: float
    thickness: float
    shape: str = field(default="flatted_circle", init=False, repr=False)

    @property
    def _alpha(self) -> float:
        return math.asin(min(1.0, self.thickness / self.diameter))

    @property
    def area(self) -> float:
        r, a = self.diameter / 2.0, self._alpha
        return r * r * (2.0 * a + math.sin(2.0 * a))

    @property
    def i_eta_star(self) -> float:
        r, a = self.diameter / 2.0, self._alpha
        return r**4 / 8.0 * (4.0 * a - math.sin(4.0 * a))

    @property
    def i_zeta_star(self) -> float:
        r, a = self.diameter / 2.0, self._alpha
        return 2.0 / 3.0 * r**4 * (0.75 * a + 0.5 * math.sin(2.0 * a) + math.sin(4.0 * a) / 16.0)

    def to_dict(self) -> dict:
        return {"shape": "flatted_circle", "diameter": self.diameter, "thickness": self.thickness}


def _flatted_disk(radius: float, half_spacing: float) -> tuple[float, float, float]:
    """(area, int zeta*^2 dA, int eta*^2 dA) of a solid disk of ``radius`` cut by flats at
    ``zeta* = +-half_spacing`` (the disk itself when the flats miss it): the circular-segment
    integrals of :class:`FlattedCircle`, with alpha = asin(t / d).
    """
    if radius <= 0.0:
        return 0.0, 0.0, 0.0
    a = math.asin(min(1.0, half_spacing / radius))
    r4 = radius**4
    return (radius * radius * (2.0 * a + math.sin(2.0 * a)),
            r4 / 8.0 * (4.0 * a - math.sin(4.0 * a)),
            2.0 / 3.0 * r4 * (0.75 * a + 0.5 * math.sin(2.0 * a) + math.sin(4.0 * a) / 16.0))


@dataclass(frozen=True)
class Annulus(Section):
    """A hollow round section (ROSS's ``idl``/``odl``), optionally with two flats: a flatted hollow shaft.

    ``diameter`` D outside, ``inner_diameter`` d of the bore (0: solid), and ``thickness`` t, the
    spacing of two parallel flats normal to zeta* (None: round).  The flatted section is the outer
    disk cut by the flats less the bore cut by the same flats, so its moments are differences of two
    :class:`FlattedCircle` integrals (closed form; when ``t < d`` the flats cut into the bore and the
    section falls into two pieces, which the same difference still describes).  Round:
    ``A = pi (D^2 - d^2) / 4``, ``I = pi (D^4 - d^4) / 64``.

    Examples
    --------
    >>> a = Annulus(0.05, 0.02)
    >>> round(a.i_eta_star / (math.pi * (0.05**4 - 0.02**4) / 64), 12), a.anisotropy
    (1.0, 0.0)
    >>> round(Annulus.from_anisotropy(0.05, 0.02, 0.2).anisotropy, 10)
    0.2
    """

    diameter: float
    inner_diameter: float = 0.0
    thickness: float | None = None
    #: the mu_W the flats were cut for, if any (kept so that saving writes it back)
    given_anisotropy: float | None = field(default=None, compare=False, repr=False)
    shape: str = field(default="annulus", init=False, repr=False)

    def __post_init__(self):
        if not 0.0 <= self.inner_diameter < self.diameter:
            raise ValueError(f"inner_diameter: must lie in [0, diameter), got {self.inner_diameter}")
        if self.thickness is not None and not 0.0 < self.thickness <= self.diameter:
            raise ValueError(f"thickness: the flats must lie in (0, diameter], got {self.thickness}")

    @classmethod
    def from_anisotropy(cls, diameter: float, inner_diameter: float, anisotropy: float) -> "Annulus":
        """The flatted annulus whose flat spacing gives ``mu_W = anisotropy`` (Eq. 2.142), by root finding.

        mu_W falls from 1 (flats closing on the centre) to 0 (flats at the rim) as the spacing grows.
        """
        from scipy.optimize import brentq

        if not 0.0 <= anisotropy < 1.0:
            raise ValueError(f"anisotropy: mu_W must lie in [0, 1), got {anisotropy}")
        if anisotropy == 0.0:
            return cls(diameter, inner_diameter, None, given_anisotropy=0.0)
        t = brentq(lambda t: cls(diameter, inner_diameter, t).anisotropy - anisotropy,
                   1e-9 * diameter, diameter, xtol=1e-15 * diameter, rtol=1e-15)
        return cls(diameter, inner_diameter, float(t), given_anisotropy=anisotropy)

    def _integrals(self) -> tuple[float, float, float]:
        if self.thickness is None:
            r4 = (self.diameter**4 - self.inner_diameter**4) / 16.0
            return math.pi * (self.diameter**2 - self.inner_diameter**2) / 4.0, math.pi * r4 / 4.0, math.pi * r4 / 4.0
        h = self.thickness / 2.0
        outer = _flatted_disk(self.diameter / 2.0, h)
        inner = _flatted_disk(self.inner_diameter / 2.0, h)
        return outer[0] - inner[0], outer[1] - inner[1], outer[2] - inner[2]

    @property
    def area(self) -> float:
        return self._integrals()[0]

    @property
    def i_eta_star(self) -> float:
        return self._integrals()[1]

    @property
    def i_zeta_star(self) -> float:
        return self._integrals()[2]

    def to_dict(self) -> dict:
        out: dict = {"shape": "annulus", "diameter": self.diameter, "inner_diameter": self.inner_diameter}
        if self.given_anisotropy is not None:
            out["anisotropy"] = self.given_anisotropy
        elif self.thickness is not None:
            out["thickness"] = self.thickness
        return out


@dataclass(frozen=True)
class GeneralSection(Section):
    """A section given by its second moments in the (eta*, zeta*) frame (m^4)."""

    i_eta: float
    i_zeta: float
    i_eta_zeta: float = 0.0
    section_area: float | None = None
    shape: str = field(default="general", init=False, repr=False)

    @property
    def area(self) -> float:
        if self.section_area is None:
            raise ValueError("general section: 'area' is needed for a shaft with mass")
        return self.section_area

    @property
    def i_eta_star(self) -> float:
        return self.i_eta

    @property
    def i_zeta_star(self) -> float:
        return self.i_zeta

    @property
    def i_eta_zeta_star(self) -> float:
        return self.i_eta_zeta

    def to_dict(self) -> dict:
        out = {"shape": "general", "i_eta": self.i_eta, "i_zeta": self.i_zeta,
               "i_eta_zeta": self.i_eta_zeta}
        if self.section_area is not None:
            out["area"] = self.section_area
        return out
