"""Matplotlib figures in the seed's normalised style (speeds over omega_1 at rest).

Every function takes a result object and an optional path; the file type
follows the extension (.png, .svg, .pdf).  They return the Figure.
"""

from __future__ import annotations

import numpy as np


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
        fwd = np.where(im > 0, (im + res.speeds) / w1, np.nan)
        bwd = np.where(im < 0, np.abs(im + res.speeds) / w1, np.nan)
        ax.plot(x, fwd, "-", color="C0", lw=1.2, label="forward whirl" if j == 0 else None)
        ax.plot(x, bwd, "--", color="C3", lw=1.0, label="backward whirl" if j == 0 else None)
    ax.plot(x, x, ":", color="k", lw=1, label=r"$\Omega$")
    ax.plot(x, 2 * x, "-.", color="0.4", lw=1, label=r"$2\Omega$")
    growth = lam.real.max(axis=1)
    scale = np.abs(lam).max(axis=1)
    bad = growth > 1e-9 * np.maximum(scale, 1.0)
    for a in (axes[:, 0]):
        _shade(a, x, bad)
    top = max_ratio or float(np.nanmax(2 * x) if x.size else 1)
    ax.set_ylim(0, min(top, 1.2 * np.nanmax(np.abs(lam.imag) + res.speeds[:, None]) / w1))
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
