"""Matplotlib figures in the seed's normalised style (speeds over omega_1 at rest).

Every function takes a result object and an optional path; the file type
follows the extension (.png, .svg, .pdf).  They return the Figure.
"""

from __future__ import annotations

import numpy as np

from .scanning import growing


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _finish(fig, path):
    if path is not None:
        fig.savefig(path, dpi=150, bbox_inches="tight")
        _plt().close(fig)
    return fig


def plot_campbell(res, path=None, max_ratio: float | None = None, decay: bool = True):
    """Campbell diagram (Figs. 2.15a, 3.4a, 4.12a) with the decay-rate plot beneath.

    Forward whirl ``(Im(lambda) + Omega)/omega_1`` for Im(lambda) > 0 solid,
    backward ``|Im(lambda) + Omega|/omega_1`` for Im(lambda) < 0 dashed; the
    Omega and 2 Omega lines dotted; unstable speeds shaded.
    """
    plt = _plt()
    w1 = res.omega1
    x = res.speeds / w1
    fig, axes = plt.subplots(2 if decay else 1, 1, figsize=(6.4, 7.2 if decay else 4.8), sharex=True,
                             squeeze=False, gridspec_kw={"height_ratios": [2, 1]} if decay else None)
    ax = axes[0, 0]
    lam = res.eigenvalues
    for j in range(lam.shape[1]):
        im = lam[:, j].imag
        fwd = np.where(im > 0, (im + res.frame_shift) / w1, np.nan)
        bwd = np.where(im < 0, np.abs(im + res.frame_shift) / w1, np.nan)
        ax.plot(x, fwd, "-", color="C0", lw=1.2, label="forward whirl" if j == 0 else None)
        ax.plot(x, bwd, "--", color="C3", lw=1.0, label="backward whirl" if j == 0 else None)
    ax.plot(x, x, ":", color="k", lw=1, label=r"$\Omega$")
    ax.plot(x, 2 * x, "-.", color="0.4", lw=1, label=r"$2\Omega$")
    growth = lam.real.max(axis=1)
    scale = np.abs(lam).max(axis=1)
    bad = growing(growth, scale)
    for a in (axes[:, 0]):
        _shade(a, x, bad)
    top = max_ratio or float(np.nanmax(2 * x) if x.size else 1)
    ax.set_ylim(0, min(top, 1.2 * np.nanmax(np.abs(lam.imag) + res.frame_shift[:, None]) / w1))
    ax.set_ylabel(r"whirl speed $\omega'$ = $\omega/\omega_1$")
    ax.legend(loc="upper left", fontsize=8)
    ax.grid(alpha=0.3)
    if decay:
        ax2 = axes[1, 0]
        ax2.plot(x, lam.real, color="C0", lw=1)
        ax2.set_ylabel(r"decay rate $\Re(\lambda)$ [1/s]")
        ax2.grid(alpha=0.3)
    axes[-1, 0].set_xlabel(r"$\Omega/\omega_1$ at $\Omega = 0$")
    fig.tight_layout()
    return _finish(fig, path)


def _shade(ax, x, mask, color="0.85", label=None):
    mask = np.asarray(mask, bool)
    if not mask.any():
        return
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    for k, (a, b) in enumerate(zip(edges[::2], edges[1::2])):
        ax.axvspan(x[a], x[min(b, x.size) - 1], color=color, zorder=0, label=label if k == 0 else None)


def plot_growth(res, path=None):
    """max Re(lambda) over speed with the unstable intervals shaded."""
    plt = _plt()
    w1 = res.natural_frequencies[0]
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.plot(res.speeds / w1, res.growth, color="C0", lw=1)
    for a, b in res.unstable:
        ax.axvspan(a / w1, b / w1, color="C3", alpha=0.2, label="unstable")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel(r"$\Omega/\omega_1$ at $\Omega = 0$")
    ax.set_ylabel(r"max $\Re(\lambda)$ [1/s]")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return _finish(fig, path)


def plot_chart(res, path=None, title: str | None = None):
    """Stability chart (Figs. 2.12, 2.16, 3.3, 3.6): shaded unstable areas, rest frequencies drawn in."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    if res.normalized:
        x = res.speeds
        xlabel = r"$\Omega/\omega_1$ at $\Omega = 0$"
        wn = res.natural_frequencies / res.omega1[:, None]
    else:
        x = res.speeds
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
    fig.tight_layout()
    return _finish(fig, path)


def plot_rotor(rotor, path=None):
    """Sketch of a rotor: elements (with their orientation and a turned cross-section glyph),
    disks, rigid supports (triangles) and flexible bearings (springs)."""
    from matplotlib.patches import Polygon, Rectangle

    from .elements import FlexibleBearing

    plt = _plt()
    pos = rotor.node_positions
    length = rotor.total_length
    fig, (ax, axs) = plt.subplots(2, 1, figsize=(9, 4.6), gridspec_kw={"height_ratios": [2.2, 1]})
    h = 0.03 * length
    for k, e in enumerate(rotor.elements):
        x0 = pos[k]
        shade = 0.35 + 0.5 * (np.degrees(e.orientation) % 180) / 180
        ax.add_patch(Rectangle((x0, -h / 2), e.length, h, facecolor=str(shade), edgecolor="k", lw=0.6))
        ax.text(x0 + e.length / 2, -1.6 * h, f"{np.degrees(e.orientation):.0f}°", ha="center", va="top",
                fontsize=8)
        # the cross-section glyph, turned by beta, below the shaft
        lo, hi = e.section.principal_moments
        ratio = (lo / hi) ** (1 / 3) if hi > 0 else 1
        bx, by = 0.5, 0.5 * ratio
        beta = e.orientation
        pts = np.array([[-bx, -by], [bx, -by], [bx, by], [-bx, by]])
        rot = np.array([[np.cos(beta), -np.sin(beta)], [np.sin(beta), np.cos(beta)]])
        g = pts @ rot.T
        cx = x0 + e.length / 2
        axs.add_patch(Polygon(np.c_[cx + g[:, 0] * 0.6 * min(e.length, 0.1 * length), g[:, 1]],
                              closed=True, facecolor="0.7", edgecolor="k"))
    for d in rotor.disks:
        dh = 6 * h
        ax.add_patch(Rectangle((pos[d.node] - 0.008 * length, -dh / 2), 0.016 * length, dh, facecolor="C0",
                               edgecolor="k"))
        ax.text(pos[d.node], dh / 2 + 0.3 * h, f"disk {d.mass:g} kg", ha="center", fontsize=8)
    for b in rotor.bearings:
        x = pos[b.node]
        if isinstance(b, FlexibleBearing):
            zz = np.linspace(-4 * h, -h / 2, 9)
            xx = x + 0.01 * length * np.array([0, 1, -1, 1, -1, 1, -1, 1, 0])
            ax.plot(xx, zz, color="C3", lw=1)
            ax.text(x, -4.6 * h, f"c_z {b.stiffness_z:.3g}\nc_y {b.stiffness_y:.3g}", ha="center", va="top",
                    fontsize=7, color="C3")
        else:
            ax.add_patch(Polygon([[x, -h / 2], [x - 0.015 * length, -2.5 * h], [x + 0.015 * length, -2.5 * h]],
                                 closed=True, facecolor="w", edgecolor="k"))
    ax.set_xlim(-0.05 * length, 1.05 * length)
    ax.set_ylim(-7 * h, 5 * h)
    ax.set_aspect("auto")
    ax.set_yticks([])
    ax.set_xlabel("x [m]")
    ax.set_title(rotor.name or "rotor")
    axs.set_xlim(ax.get_xlim())
    axs.set_ylim(-0.8, 0.8)
    axs.set_aspect("auto")
    axs.axis("off")
    axs.set_title("cross-sections turned by their orientation beta (principal frame in the rotating frame)",
                  fontsize=8)
    fig.tight_layout()
    return _finish(fig, path)


def plot_modes(res, path=None, modes: int = 4):
    """Mode shapes of a :class:`~anisorotor.modal.ModalResult`: |zeta| (solid) and |eta| (dashed)."""
    plt = _plt()
    pairs = res.pairs[:modes]
    fig, axes = plt.subplots(len(pairs), 1, figsize=(6.4, 1.9 * len(pairs)), sharex=True, squeeze=False)
    for ax, i in zip(axes[:, 0], pairs):
        nodes, z, e = res.shape(i)
        x = res.positions[nodes] if res.positions is not None else nodes
        scale = max(np.max(np.abs(z)), np.max(np.abs(e)), 1e-300)
        ax.plot(x, np.abs(z) / scale, "o-", label=r"$|\zeta|$")
        ax.plot(x, np.abs(e) / scale, "s--", label=r"$|\eta|$")
        lam = res.eigenvalues[i]
        ax.set_title(f"lambda = {lam.real:.3g} {'+' if lam.imag >= 0 else '-'} {abs(lam.imag):.5g} i 1/s "
                     f"({'forward' if res.whirl[i] > 0 else 'backward'})", fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
        ax.set_ylim(-0.05, 1.1)
    axes[-1, 0].set_xlabel("x [m]" if res.positions is not None else "node")
    fig.suptitle(f"mode shapes at Omega = {res.speed:g} rad/s ({res.frame} frame)", fontsize=10)
    fig.tight_layout()
    return _finish(fig, path)
