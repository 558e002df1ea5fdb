"""Figures of the Floquet analysis: multipliers in the complex plane, Floquet stability charts (Fig. 2.18).

Kept apart from :mod:`anisorotor.plotting.modal`, with the same conventions: each
function draws into the Axes ``ax`` given, or into a new figure when it is None,
returns the Figure, and saves nothing.
"""

from __future__ import annotations

import numpy as np

from anisorotor.plotting.axes import done, one_axes


def plot_multipliers(res, ax=None, title: str | None = None):
    """Characteristic multipliers with the unit circle (stable inside), into ``ax`` or a new figure."""
    fig, ax, new = one_axes(ax, (4.8, 4.8), "the multiplier plot")
    t = np.linspace(0, 2 * np.pi, 361)
    ax.plot(np.cos(t), np.sin(t), color="0.5", lw=0.8)
    mu = res.multipliers
    bad = np.abs(mu) > 1 + res.tolerance
    ax.plot(mu.real[~bad], mu.imag[~bad], "o", color="C0", label=r"$|\mu| \leq 1$")
    if bad.any():
        ax.plot(mu.real[bad], mu.imag[bad], "x", color="C3", ms=8, label=r"$|\mu| > 1$")
    ax.set_aspect("equal")
    ax.set_xlabel(r"Re $\mu$")
    ax.set_ylabel(r"Im $\mu$")
    ax.set_title(title or (rf"$\Omega$ = {res.speed:.4g} rad/s, $\rho$ = {res.spectral_radius:.6g} "
                           f"({res.classification})"), fontsize=9)
    ax.legend(fontsize=8, loc="upper right")
    ax.grid(alpha=0.3)
    return done(fig, new)


def plot_floquet_chart(res, ax=None, title: str | None = None, label: str | None = None):
    """Floquet stability chart in the style of Figs. 2.18a-b, 3.12a-b, 3.13a-b, into ``ax`` or a new figure.

    Unstable areas grey (grid points), each row's unstable intervals from its scan refined where the
    multipliers change structure as black lines (a gap narrower than the grid shows as a break); the first
    two natural frequencies at rest (phase 0) dashed and their mean dotted, over the parameter (normalised
    when the chart is).
    ``label`` names the parameter's axis (default: the chart's key).
    """
    fig, ax, new = one_axes(ax, (6.4, 4.8), "the Floquet chart")
    x = res.speeds
    wn = res.natural_frequencies / res.omega1[:, None] if res.normalized else res.natural_frequencies
    u = res.unstable.astype(float)
    if res.values.size > 1:
        ax.contourf(x, res.values, u, levels=[0.5, 1.5], colors=["0.6"])
        ax.contour(x, res.values, u, levels=[0.5], colors="k", linewidths=0.5)
    else:
        # one parameter value: a band of cells centred on the speeds (shading "nearest": C has X's shape)
        ax.pcolormesh(x, [res.values[0] - 0.5, res.values[0] + 0.5], np.vstack([u, u]), shading="nearest",
                      cmap="Greys", vmin=0, vmax=2)
    rows = getattr(res, "intervals", None) or []
    segs = [(v, a, b) for v, row in zip(res.values, rows) for a, b in row]
    if segs:  # each row's unstable intervals from its refined scan: gaps narrower than the grid show as breaks
        v, a, b = (np.array(t) for t in zip(*segs))
        ax.hlines(v, a, b, colors="k", lw=0.8, label="unstable (refined scan)")
    if wn.shape[1] >= 2:
        ax.plot(wn[:, 0], res.values, "--", color="C0", lw=0.9, label=r"$\omega_1$, $\omega_2$ at $\Omega = 0$")
        ax.plot(wn[:, 1], res.values, "--", color="C0", lw=0.9)
        ax.plot(0.5 * (wn[:, 0] + wn[:, 1]), res.values, ":", color="C1", lw=0.9,
                label=r"$(\omega_1+\omega_2)/2$")
    ax.set_xlim(x[0], x[-1])
    if res.values.size > 1:
        ax.set_ylim(res.values[0], res.values[-1])
    ax.set_xlabel(r"$\Omega/\omega_1$ at $\Omega = 0$" if res.normalized else r"$\Omega$ [rad/s]")
    ax.set_ylabel(label or res.key)
    if title:
        ax.set_title(title, fontsize=10)
    ax.legend(loc="upper right", fontsize=8)
    return done(fig, new)
