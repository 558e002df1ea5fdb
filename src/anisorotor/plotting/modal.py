"""Matplotlib figures in the seed's normalised style (speeds over omega_1 at rest).

Every function takes a result object and an optional ``ax``: it draws into the
Axes given, or into a new figure when ``ax`` is None, and returns the Figure.
Nothing is saved and no backend is selected: that is the caller's (the command
line's ``--plot`` saves the returned figure and closes it).

Figures of one panel take one Axes.  Figures of several panels take a sequence
(or array) of Axes, one per panel; a single Axes draws only the main panel
where the others are an addition (:func:`plot_campbell`: no decay-rate panel,
:func:`plot_rotor`: no cross-section row) and is refused with a ValueError
where every panel is the figure (:func:`plot_modes` with several modes).

Examples
--------
>>> import matplotlib.pyplot as plt
>>> from anisorotor import load_case
>>> from anisorotor.analysis.eigen_stability import unstable_intervals
>>> fig, ax = plt.subplots()
>>> res = unstable_intervals(load_case("model3"), 0.0, 400.0, n_grid=201)
>>> res.plot(ax=ax) is fig
True
>>> len(ax.get_lines()) > 0
True
>>> plt.close(fig)
"""

from __future__ import annotations

import numpy as np

from anisorotor.numerics.scanning import growing
from anisorotor.plotting.axes import axes_list, done, one_axes, panels
from anisorotor.model.elements import FlexibleBearing


def plot_campbell(res, ax=None, max_ratio: float | None = None, decay: bool | None = None,
                  units: str = "omega1"):
    """Campbell diagram (Figs. 2.15a, 3.4a, 4.12a) with the decay-rate plot beneath.

    Forward whirl ``(Im(lambda) + Omega)/omega_1`` for Im(lambda) > 0 solid,
    backward ``|Im(lambda) + Omega|/omega_1`` for Im(lambda) < 0 dashed; the
    Omega and 2 Omega lines dotted; unstable speeds shaded.

    Parameters
    ----------
    ax : None (a new figure), one Axes (the whirl speeds only) or two Axes (whirl speeds, decay rates).
    max_ratio : upper limit of the whirl-speed axis in the units of the axes (default: twice the top speed).
    decay : draw the decay rates in a second panel; by default when a new figure or two Axes are given.
    units : {"omega1", "rad/s"}
        Speeds and whirl speeds over omega_1 at rest (the seed's figures), or in rad/s.
    """
    axes = None if ax is None else axes_list(ax)
    if decay is None:
        decay = ax is None or (axes is not None and len(axes) == 2)
    if decay and axes is None and ax is not None:
        raise ValueError("ax: the Campbell diagram with decay=True draws two panels: pass ax=(whirl_ax, decay_ax), "
                         "or one Axes with decay=False")
    fig, axes, new = panels(ax, 2 if decay else 1, "the Campbell diagram" + (" with decay=True" if decay else ""),
                             (6.4, 7.2 if decay else 4.8), sharex=True,
                             gridspec_kw={"height_ratios": [2, 1]} if decay else None)
    w1 = _unit(res.omega1, units)
    _whirl(axes[0], res, max_ratio, w1)
    x = res.speeds / w1
    bad = growing(res.eigenvalues.real.max(axis=1), np.abs(res.eigenvalues).max(axis=1))
    for a in axes:
        _shade(a, x, bad)
    if decay:
        axes[1].plot(x, res.eigenvalues.real, color="C0", lw=1)
        axes[1].set_ylabel(r"decay rate $\Re(\lambda)$ [1/s]")
        axes[1].grid(alpha=0.3)
    axes[-1].set_xlabel(_SPEED_LABEL[units])
    return done(fig, new)


#: the speed axis of a figure in each of its units
_SPEED_LABEL = {"omega1": r"$\Omega/\omega_1$ at $\Omega = 0$", "rad/s": r"$\Omega$ [rad/s]"}


def _unit(w1: float, units: str) -> float:
    """The speed a figure's axes divide by: omega_1 at rest, or 1 for rad/s."""
    if units not in _SPEED_LABEL:
        raise ValueError(f"units: one of {', '.join(_SPEED_LABEL)}, got {units!r}")
    return float(w1) if units == "omega1" else 1.0


def _whirl(ax, res, max_ratio, w1):
    """The whirl speeds of a Campbell diagram, forward solid and backward dashed, with Omega and 2 Omega,
    speeds divided by ``w1`` (omega_1, or 1 for rad/s).
    """
    x = res.speeds / w1
    lam = res.eigenvalues
    for j in range(lam.shape[1]):
        im = lam[:, j].imag
        fwd = np.where(im > 0, (im + res.frame_shift) / w1, np.nan)
        bwd = np.where(im < 0, np.abs(im + res.frame_shift) / w1, np.nan)
        ax.plot(x, fwd, "-", color="C0", lw=1.2, label="forward whirl" if j == 0 else None)
        ax.plot(x, bwd, "--", color="C3", lw=1.0, label="backward whirl" if j == 0 else None)
    ax.plot(x, x, ":", color="k", lw=1, label=r"$\Omega$")
    ax.plot(x, 2 * x, "-.", color="0.4", lw=1, label=r"$2\Omega$")
    top = max_ratio or float(np.nanmax(2 * x) if x.size else 1)
    ax.set_ylim(0, min(top, 1.2 * np.nanmax(np.abs(lam.imag) + res.frame_shift[:, None]) / w1))
    ax.set_ylabel(r"whirl speed $\omega'$ = $\omega/\omega_1$" if w1 != 1.0 else r"whirl speed $\omega$ [rad/s]")
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)


def _shade(ax, x, mask, color="0.85", label=None):
    mask = np.asarray(mask, bool)
    if not mask.any():
        return
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    for k, (a, b) in enumerate(zip(edges[::2], edges[1::2])):
        ax.axvspan(x[a], x[min(b, x.size) - 1], color=color, zorder=0, label=label if k == 0 else None)


def plot_growth(res, ax=None, units: str = "omega1"):
    """Max Re(lambda) over speed with the unstable intervals shaded, into ``ax`` or a new figure; speeds over
    omega_1 at rest (``units="omega1"``, the seed's figures) or in rad/s (``"rad/s"``).
    """
    w1 = _unit(res.natural_frequencies[0], units)
    fig, ax, new = one_axes(ax, (6.4, 3.6), "the growth-rate plot")
    ax.plot(res.speeds / w1, res.growth, color="C0", lw=1)
    for a, b in res.unstable:
        ax.axvspan(a / w1, b / w1, color="C3", alpha=0.2, label="unstable")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel(_SPEED_LABEL[units])
    ax.set_ylabel(r"max $\Re(\lambda)$ [1/s]")
    ax.grid(alpha=0.3)
    return done(fig, new)


def plot_chart(res, ax=None, title: str | None = None):
    """Stability chart (Figs. 2.12, 2.16, 3.3, 3.6): shaded unstable areas, rest frequencies drawn in."""
    fig, ax, new = one_axes(ax, (6.4, 4.8), "the stability chart")
    x = res.speeds
    if res.normalized:
        xlabel = r"$\Omega/\omega_1$ at $\Omega = 0$"
        wn = res.natural_frequencies / res.omega1[:, None]
    else:
        xlabel = r"$\Omega$ [rad/s]"
        wn = res.natural_frequencies
    ax.contourf(x, res.values, res.unstable.astype(float), levels=[0.5, 1.5], colors=["0.55"])
    ax.contour(x, res.values, res.unstable.astype(float), levels=[0.5], colors="k", linewidths=0.6)
    for j in range(wn.shape[1]):
        col = wn[:, j]
        if np.nanmin(col) <= x[-1]:
            ax.plot(col, res.values, "--", color="C0", lw=0.9, label=r"$\omega_k$ at rest" if j == 0 else None)
    ax.set_xlim(x[0], x[-1])
    ax.set_xlabel(xlabel)
    ax.set_ylabel(res.key)
    if title:
        ax.set_title(title)
    ax.legend(loc="lower right", fontsize=8)
    return done(fig, new)


def plot_rotor(rotor, ax=None, figsize=(9, 4.6)):
    """Sketch of a rotor: elements coloured by cross-section (with their orientation and a turned cross-section
    glyph), disks, rigid supports (triangles), flexible bearings (springs) and stator contacts.

    ``ax``: None (a new figure of ``figsize`` inches: the sketch above a row of cross-sections), one Axes
    (the sketch only) or a sequence of two Axes (the sketch, the cross-sections).
    """
    axes = None if ax is None else axes_list(ax)
    n = 2 if ax is None else 1 if axes is None else min(len(axes), 2)
    fig, axes, new = panels(ax, n, "the rotor sketch", figsize,
                             gridspec_kw={"height_ratios": [2.2, 1]})
    _sketch(axes[0], rotor)
    if len(axes) == 2:
        _sections(axes[1], rotor, axes[0].get_xlim())
    return done(fig, new)


def _sketch(ax, rotor):
    """Elements as bars coloured by cross-section (their orientation written below), disks, rigid supports
    (triangles), flexible bearings (springs), stator contacts (the jaws of a ring).
    """
    from matplotlib.patches import Polygon, Rectangle

    pos = rotor.node_positions
    length = rotor.total_length
    h = 0.03 * length
    sections: list = []  # the distinct cross-sections, each its colour
    for k, e in enumerate(rotor.elements):
        x0 = pos[k]
        key = repr(e.section)
        first = key not in sections
        if first:
            sections.append(key)
        ax.add_patch(Rectangle((x0, -h / 2), e.length, h, facecolor=f"C{sections.index(key) % 10}", alpha=0.55,
                               edgecolor="k", lw=0.6,
                               label=f"section {sections.index(key) + 1}: {type(e.section).__name__}" if first
                               else None))
        ax.text(x0 + e.length / 2, -1.6 * h, f"{np.degrees(e.orientation):.0f}°", ha="center", va="top",
                fontsize=8)
    for d in rotor.disks:
        dh = 6 * h
        ax.add_patch(Rectangle((pos[d.node] - 0.008 * length, -dh / 2), 0.016 * length, dh, facecolor="C0",
                               edgecolor="k"))
        ringed = d.node in {c.node for c in getattr(rotor, "contacts", [])}  # the label above the contact's jaw
        ax.text(pos[d.node], dh / 2 + (1.1 if ringed else 0.3) * h, f"disk {d.mass:g} kg", ha="center", fontsize=8)
    for b in rotor.bearings:
        x = pos[b.node]
        if isinstance(b, FlexibleBearing):
            zz = np.linspace(-4 * h, -h / 2, 9)
            xx = x + 0.01 * length * np.array([0, 1, -1, 1, -1, 1, -1, 1, 0])
            ax.plot(xx, zz, color="C3", lw=1)
            ax.text(x, -4.6 * h, f"c_z {b.stiffness_z:.3g}\nc_y {b.stiffness_y:.3g}", ha="center", va="top",
                    fontsize=8, color="C3")
        elif getattr(b, "kind", "") == "journal":  # a bush around the journal: its film, drawn as two shells
            for y0 in (h / 2, -1.5 * h):
                ax.add_patch(Rectangle((x - 0.02 * length, y0), 0.04 * length, h, facecolor="C8", edgecolor="k",
                                       lw=0.6))
            ax.text(x, -2.0 * h, f"journal {b.diameter * 1e3:.3g} mm\nc {b.clearance * 1e6:.3g} um", ha="center",
                    va="top", fontsize=8, color="C8")
        else:
            ax.add_patch(Polygon([[x, -h / 2], [x - 0.015 * length, -2.5 * h], [x + 0.015 * length, -2.5 * h]],
                                 closed=True, facecolor="w", edgecolor="k"))
    for c in getattr(rotor, "contacts", []):  # a stator ring around the node: two jaws, the clearance between
        x, top = pos[c.node], (3.4 if c.node in {d.node for d in rotor.disks} else 1.0) * h
        for sign in (1, -1):
            ax.add_patch(Rectangle((x - 0.012 * length, sign * top - (0.5 * h if sign < 0 else 0)), 0.024 * length,
                                   0.5 * h, facecolor="C1", edgecolor="k", lw=0.6))
        ax.text(x, -top - 0.7 * h, f"contact {c.clearance * 1e3:.3g} mm", ha="center", va="top", fontsize=8,
                color="C1")
    if len(sections) > 1:
        ax.legend(loc="upper right", fontsize=8, frameon=False)
    ax.set_xlim(-0.05 * length, 1.05 * length)
    ax.set_ylim(-7 * h, 5 * h)
    ax.set_aspect("auto")
    ax.set_yticks([])
    ax.set_xlabel("x [m]")
    ax.set_title(rotor.name or "rotor")


def _sections(axs, rotor, xlim):
    """The cross-section glyph of each element, turned by its orientation beta, below the shaft."""
    from matplotlib.patches import Polygon

    pos = rotor.node_positions
    length = rotor.total_length
    for k, e in enumerate(rotor.elements):
        lo, hi = e.section.principal_moments
        ratio = (lo / hi) ** (1 / 3) if hi > 0 else 1
        bx, by = 0.5, 0.5 * ratio
        beta = e.orientation
        pts = np.array([[-bx, -by], [bx, -by], [bx, by], [-bx, by]])
        rot = np.array([[np.cos(beta), -np.sin(beta)], [np.sin(beta), np.cos(beta)]])
        g = pts @ rot.T
        cx = pos[k] + e.length / 2
        axs.add_patch(Polygon(np.c_[cx + g[:, 0] * 0.6 * min(e.length, 0.1 * length), g[:, 1]],
                              closed=True, facecolor="0.7", edgecolor="k"))
    axs.set_xlim(xlim)
    axs.set_ylim(-0.8, 0.8)
    axs.set_aspect("auto")
    axs.axis("off")
    axs.set_title("cross-sections turned by their orientation beta (principal frame in the rotating frame)",
                  fontsize=8)


def plot_modes(res, ax=None, modes: int = 4):
    """Mode shapes of a :class:`~anisorotor.analysis.modal.ModalResult`: |zeta| (solid) and |eta| (dashed).

    One panel per mode: ``ax`` is None (a new figure) or a sequence of as many Axes as modes are
    drawn (``min(modes, len(res.pairs))``; a single Axes when that is one).
    """
    pairs = res.pairs[:modes]
    fig, axes, new = panels(ax, len(pairs), f"the mode shapes ({len(pairs)} modes)", (6.4, 1.9 * len(pairs)),
                             sharex=True)
    for a, i in zip(axes, pairs):
        nodes, z, e = res.shape(i)
        x = res.positions[nodes] if res.positions is not None else nodes
        scale = max(np.max(np.abs(z)), np.max(np.abs(e)), 1e-300)
        a.plot(x, np.abs(z) / scale, "o-", label=r"$|\zeta|$")
        a.plot(x, np.abs(e) / scale, "s--", label=r"$|\eta|$")
        lam = res.eigenvalues[i]
        a.set_title(f"lambda = {lam.real:.3g} {'+' if lam.imag >= 0 else '-'} {abs(lam.imag):.5g} i 1/s "
                    f"({'forward' if res.whirl[i] > 0 else 'backward'})", fontsize=9)
        a.legend(fontsize=7, loc="upper right")
        a.set_ylim(-0.05, 1.1)
    axes[-1].set_xlabel("x [m]" if res.positions is not None else "node")
    if new:
        fig.suptitle(f"mode shapes at Omega = {res.speed:g} rad/s ({res.frame} frame)", fontsize=10)
    return done(fig, new)
