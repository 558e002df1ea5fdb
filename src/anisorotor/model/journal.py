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
``d_ij = (f / (c Omega)) b_ij(e)`` with the short-bearing functions below
(``u`` along the load, ``v`` perpendicular to it, the shaft turning from ``u``
towards ``v``).  In anisorotor's fixed frame the load (gravity) acts along +z and
the shaft turns from z towards y, so ``u -> z`` and ``v -> y``.
"""

from __future__ import annotations

import numpy as np

from anisorotor.model.speed_table import SpeedTable

__all__ = ["short_bearing_coefficients", "short_bearing_table", "eccentricity_ratio"]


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
    return {
        "stiffness_z": ks * 4.0 * (p2 * (2.0 - e2) + 16.0 * e2),
        "stiffness_zy": ks * np.pi * (p2 * (1.0 - e2) ** 2 - 16.0 * e2 * e2) / (e * r),
        "stiffness_yz": -ks * np.pi * (p2 * (1.0 - e2) * (1.0 + 2.0 * e2) + 32.0 * e2 * (1.0 + e2)) / (e * r),
        "stiffness_y": ks * 4.0 * (p2 * (1.0 + 2.0 * e2) + 32.0 * e2 * (1.0 + e2) / (1.0 - e2)),
        "damping_z": ds * 2.0 * np.pi * r * (p2 * (1.0 + 2.0 * e2) - 16.0 * e2) / e,
        "damping_zy": -ds * 8.0 * (p2 * (1.0 + 2.0 * e2) - 16.0 * e2),
        "damping_yz": -ds * 8.0 * (p2 * (1.0 + 2.0 * e2) - 16.0 * e2),
        "damping_y": ds * 2.0 * np.pi * (p2 * (1.0 - e2) ** 2 + 48.0 * e2) / (e * r),
    }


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
