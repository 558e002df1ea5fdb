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
from dataclasses import dataclass, field

import numpy as np

__all__ = [
    "Section",
    "Rectangle",
    "Circle",
    "Ellipse",
    "FlattedCircle",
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
