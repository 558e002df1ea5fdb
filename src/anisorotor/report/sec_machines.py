"""Real machines beyond the seed: cross-coupled bearings, a two-bladed rotor, a generator on journal bearings,
a breathing crack.

Not in the dissertation, so no published values: each number is set against an
independent route, a closed form where one exists (the cross-coupling onset
``q = c sqrt(K/m)``, the two-bladed rotor's divergence band from beam formulas)
and the other frame's analysis where not (rotating-frame eigenvalues against
fixed-frame Floquet multipliers).
"""

from __future__ import annotations

import numpy as np

from anisorotor.report.base import Figure, Row, Section, Table
from anisorotor import load_case
from anisorotor.analysis.eigen_stability import unstable_intervals
from anisorotor.analysis.floquet import floquet
from anisorotor.analysis.hill import hill
from anisorotor.analysis.modal import campbell, modal, natural_frequencies
from anisorotor.analysis.response import steady_state

__all__ = ["sections", "two_bladed_band"]


def _cross_coupled() -> Table:
    r = load_case("cross-coupled")
    bearing, disk, e = r.bearings[1], r.disks[0], r.elements[0]
    length = sum(x.length for x in r.elements)
    kd = bearing.stiffness_z + 48 * e.material.young_modulus * e.section.principal_moments[0] / length**3
    slope = bearing.table.column("stiffness_zy")[-1] / bearing.table.speeds[-1]
    exact = bearing.damping_z * np.sqrt(kd / disk.mass) / slope
    rows = [Row(f"onset speed, {frame} frame", exact, unstable_intervals(r, 0.0, 2000.0, frame=frame).onset,
                "rad/s", 1e-6, "check") for frame in ("rotating", "fixed")]
    return Table("Cross-coupled bearing", "A 10 kg disk on a bearing with K = [[k, q], [-q, k]], c I and "
                 "q = 1000 Omega (case cross-coupled): the onset of instability against the closed form "
                 "q = c sqrt(K/m), K = k + 48 EI/L^3", rows,
                 "The 'published' column is the closed form (not a published value). The onset is root-found "
                 "on the tabulated coefficients, not read off the grid.")


def two_bladed_band(disk, e, span: float = 0.6, overhang: float = 0.3) -> list[float]:
    """The divergence band of an overhung disk with unequal diametral inertias on a massless round shaft
    (element ``e``'s section and material), supports pinned at 0 and ``span``, the disk at
    ``span + overhang``.

    The overhang's flexibility at the disk (beam formulas): deflection and slope from a force F and
    a moment M, ``[[b^2 (a+b) / 3, b (2a+3b) / 6], [b (2a+3b) / 6, (a+3b) / 3]] / EI``; its inverse
    is the stiffness k.  In the rotating frame each plane (a translation and its tilt) has the
    stiffness ``[[k11 - m Omega^2, k12], [k12, k22 + (Theta_p - Theta) Omega^2]]`` with Theta one of
    the two diametral inertias (Eq. 2.75 with an anisotropic J).  Its determinant vanishes at one
    speed per plane; between the two speeds one eigenvalue of the stiffness is negative, an odd
    count, so the rotor diverges there whatever the gyroscopic terms.
    """
    ei = e.material.young_modulus * e.section.principal_moments[0]
    a, b = span, overhang
    f = np.array([[b * b * (a + b) / 3, b * (2 * a + 3 * b) / 6], [b * (2 * a + 3 * b) / 6, (a + 3 * b) / 3]]) / ei
    k = np.linalg.inv(f)
    out = []
    for theta in (disk.axial_inertia, disk.axial_inertia_y):
        c = disk.polar_inertia - theta
        roots = np.roots([-disk.mass * c, k[0, 0] * c - disk.mass * k[1, 1], k[0, 0] * k[1, 1] - k[0, 1] ** 2])
        out.append(float(np.sqrt(roots[(roots.real > 0) & (roots.imag == 0)].real.max())))
    return sorted(out)


def _two_bladed() -> list:
    from anisorotor import load_case
    from anisorotor.analysis.eigen_stability import unstable_intervals

    undamped = load_case("two-bladed")
    lo, hi = two_bladed_band(undamped.disks[0], undamped.elements[0])
    (a, b), = unstable_intervals(undamped, 0.0, 2000.0).unstable
    # damped (d_a adds Omega d_a S to the rotating-frame stiffness, Eq. 2.66, and moves the band a little),
    # so that the multipliers' moduli are distinct and the two frames can be compared one by one
    r = load_case("two-bladed", ["damping.external_coefficient=20"])
    mid = 0.5 * (lo + hi)
    lam = modal(r, mid, frame="rotating").eigenvalues
    rho = floquet(r, mid, frame="fixed").spectral_radius
    rows = [Row("band lower end", lo, a, "rad/s", 1e-8, "check"),
            Row("band upper end", hi, b, "rad/s", 1e-8, "check"),
            Row(f"fixed-frame Floquet rho at {mid:.1f} rad/s vs exp(max Re(lambda) pi/Omega), rotating frame",
                float(np.exp(lam.real.max() * np.pi / mid)), rho, "", 1e-6, "check")]
    table = Table("Two-bladed rotor", "Two rigid blades (3 kg, 0.1-1.0 m) on a 5 kg hub, overhung 0.3 m on a "
                  "60 mm shaft (case two-bladed; undamped for the band, d_a = 20 N s/m for the frames): the "
                  "divergence band between the two planes' "
                  "critical speeds against the closed form from the beam's flexibility, and the two frames", rows,
                  "Blades rigid (no blade bending). The 'published' column is the closed form or the other frame.")
    fig = campbell(r, np.linspace(0.0, 2000.0, 101)).plot()
    return [table, Figure("Two-bladed rotor, Campbell", "Rotating-frame eigenvalues over speed (time-invariant "
                          "there: the disk turns with the frame)", fig, f"Unstable {a:.1f} .. {b:.1f} rad/s.")]


def _generator() -> Table:
    from anisorotor import load_case
    from anisorotor.analysis.floquet import floquet

    r = load_case("journal-generator")
    speeds = [300.0, 500.0]  # lower speeds need more Magnus steps than fit in memory (the stiff journals)
    rows = [Row(f"spectral radius at {w:g} rad/s", None, floquet(r, w).spectral_radius, "") for w in speeds]
    return Table("Two-pole generator on journal bearings", "A flatted generator body on two short plain journal "
                 "bearings (case journal-generator; coefficients from the short-bearing theory, Friswell et al. "
                 "2010 Sec. 5.5, tabulated 100-500 rad/s): periodic in both frames, Floquet spectral radius at "
                 "speeds of the table", rows, "No published values: this row shows the analysis runs on the "
                 "tabulated, cross-coupled coefficients with an anisotropic shaft (rho < 1: stable).")


def _cracked(quick: bool) -> list:
    """The breathing crack's signature (case cracked-shaft): 2x and 3x peaks at 1/2 and 1/3 of the critical."""
    from anisorotor import load_case
    from anisorotor.analysis.floquet import floquet

    r = load_case("cracked-shaft")
    w_open = natural_frequencies(load_case("cracked-shaft", ["cracks.0.breathing=open"]))[:2]
    w_closed = natural_frequencies(load_case("cracked-shaft", ["cracks.0.depth=0.0"]))[0]
    w1 = 0.5 * (w_open.mean() + w_closed)  # Mayes: open half the time, on average
    speeds = np.linspace(0.25, 0.62, 60 if quick else 149) * w_open.mean()
    ss = steady_state(r, speeds)
    amp = 2 * np.abs(ss.z[:, 0, :])
    rows = []
    for order in (2, 3):
        near = (speeds > 0.8 * w1 / order) & (speeds < 1.2 * w1 / order)
        peak = speeds[near][np.argmax(amp[near, order])]
        rows.append(Row(f"{order}x peak speed x {order} (steady-state sweep)", w1, order * peak, "rad/s", 0.02,
                        "check"))
    w = 100.0
    rho = floquet(r, w, accuracy=1e-10).spectral_radius
    rows.append(Row(f"spectral radius at {w:g} rad/s: Hill vs monodromy", rho, hill(r, w).spectral_radius, "", 1e-8,
                    "check"))
    table = Table("Breathing crack", "A crack of a/D = 0.3 beside the central disk of a round massless shaft "
                  "(case cracked-shaft; Dimarogonas-Papadopoulos compliance, Mayes' cosine breathing, 2 % external "
                  "damping): the fixed-frame 2x and 3x peaks against the first natural frequency, taken as the mean "
                  f"of the open crack's ({w_open[0]:.1f}, {w_open[1]:.1f} rad/s) and the closed one's "
                  f"({w_closed:.1f} rad/s); the period is 2 pi / Omega", rows,
                  "The 'published' column is the reference frequency or the other method, not a published value. "
                  "A simulated run-down shows the same peaks (tests/test_cracks.py).")
    fig = ss.plot(orders=[1, 2, 3])
    return [table, Figure("Breathing crack, steady state", "One-sided amplitudes of orders 1-3 at the disk (z solid, "
                          "y dashed) against speed", fig,
                          f"The 2x and 3x peaks near {w1 / 2:.1f} and {w1 / 3:.1f} rad/s.")]


def sections(quick: bool) -> list[Section]:
    """The report section (a few seconds quick; the full report adds the generator)."""
    items = [_cross_coupled(), *_two_bladed(), *_cracked(quick)]
    if not quick:  # about a minute: the heavily damped journal nodes make the Floquet steps many
        items.append(_generator())
    text = ("Bearings and seals are full 2 x 2 stiffness and damping matrices with independent cross terms, "
            "optionally tabulated over speed (interpolated linearly, never extrapolated); disks may have unequal "
            "diametral inertias; a shaft may carry breathing cracks. None of this is in the seed: each value is "
            "checked against an independent "
            "route instead of a published number.")
    return [Section("real-machines", "Real machines: cross-coupled bearings, asymmetric disks, journal bearings, "
                    "cracks",
                    65, items, text)]
