"""Figures of time responses and their spectra, in the seed's normalised style.

Time histories with the speed on a second axis (Figs. 2.19, 2.20, 4.14), orbits
(Fig. 4.8), spectral map as a 3-D waterfall (Figs. 2.14a, 4.4, 4.13a), Omega and
2 Omega amplitudes against speed (Figs. 2.14b, 4.13b, 4.15), spectrogram of a
run-up (Fig. 4.10).  Each function draws into the Axes ``ax`` given, or into a
new figure when it is None, returns the Figure, and saves nothing (the same
conventions as :mod:`anisorotor.plotting.modal`).  The time histories draw the speed on
a twin of ``ax``; the waterfall needs an Axes made with ``projection="3d"``; the
spectrogram adds its colour bar beside ``ax``.
"""

from __future__ import annotations

import numpy as np

from anisorotor.plotting.axes import one_axes

__all__ = ["plot_components", "plot_orbit", "plot_runs", "plot_spectrogram", "plot_time_history",
           "plot_waterfall", "plot_steady_state"]


def _norm(res, normalize):
    """Scale: eps of the first disk (z/eps) when asked and available, else metres."""
    if normalize and res.eccentricity is not None and len(res.eccentricity) and res.eccentricity[0] > 0:
        return float(res.eccentricity[0]), "z / eps"
    return 1.0, "z [m]"


def plot_runs(results, labels, ax=None, disk: int = 0, normalize: bool = True, title: str | None = None):
    """Several runs' z (fixed frame) against time, the speed of the first on a second axis (Figs. 2.19, 2.20).

    Examples
    --------
    >>> from anisorotor import load_case
    >>> from anisorotor.timedomain.simulate import simulate
    >>> r = simulate(load_case("model1"), accel=551.0, stop_speed=50.0)
    >>> fig = plot_runs([r], ["model 1"])
    >>> len(fig.axes)
    2

    Into Axes of one's own, the speed on their twin:

    >>> import matplotlib.pyplot as plt
    >>> fig2, ax = plt.subplots()
    >>> plot_runs([r], ["model 1"], ax=ax) is fig2
    True
    >>> plt.close(fig); plt.close(fig2)
    """
    fig, ax, _ = one_axes(ax, (7, 4), "the run plot")
    scale, lab = _norm(results[0], normalize)
    for r, name in zip(results, labels):
        ax.plot(r.time[0], r.z[0, :, disk] / scale, lw=0.6, label=name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"displacement {lab}")
    ax2 = ax.twinx()
    r0 = results[0]
    ax2.plot(r0.time[0], r0.speed[0], "k--", lw=1.0, label="speed")
    ax2.set_ylabel("angular speed [rad/s]")
    ax.legend(loc="upper left", fontsize=8)
    if title:
        ax.set_title(title)
    return fig


def plot_time_history(res, ax=None, run: int = 0, normalize: bool = True, hz: bool = False):
    """Z of each disk against time, the speed on a second axis; the divergence point marked."""
    fig, ax, _ = one_axes(ax, (7, 4), "the time history")
    scale, lab = _norm(res, normalize)
    t = res.time[run]
    for d, node in enumerate(res.disk_nodes):
        ax.plot(t, res.z[run, :, d] / scale, lw=0.6, label=f"disk at node {node}")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"displacement {lab}")
    ax2 = ax.twinx()
    f = 1 / (2 * np.pi) if hz else 1.0
    ax2.plot(t, res.speed[run] * f, "k--", lw=1.0)
    ax2.set_ylabel("speed [Hz]" if hz else "angular speed [rad/s]")
    for k, span in enumerate(res.contacts[run] if res.contacts else []):  # stator contacts, shaded
        ax.axvspan(span.start_time, span.end_time, color="tab:red", alpha=0.15, lw=0,
                   label="in contact" if k == 0 else None)
    if res.status[run] == "diverged":
        ax.axvline(res.end_time[run], color="r", lw=0.8)
        ax.set_title(f"diverged at t = {res.end_time[run]:.3g} s, "
                     f"speed {res.end_speed[run]:.4g} rad/s ({res.end_speed[run] / 2 / np.pi:.4g} Hz)", fontsize=9)
    ax.legend(loc="upper left", fontsize=8)
    return fig


def plot_orbit(res, ax=None, run: int = 0, revolutions: float = 5.0, normalize: bool = False):
    """Orbits y-z (fixed frame) of each disk over the last ``revolutions`` revolutions (Fig. 4.8)."""
    fig, ax, _ = one_axes(ax, (5, 5), "the orbit plot")
    t = res.time[run]
    ok = np.isfinite(t)
    ang = res.angle[run][ok]
    sel = ang >= ang[-1] - 2 * np.pi * revolutions
    scale = float(res.eccentricity[0]) if (normalize and res.eccentricity is not None) else 1.0
    for d, node in enumerate(res.disk_nodes):
        ax.plot(res.y[run][ok][sel, d] / scale, res.z[run][ok][sel, d] / scale, lw=0.8, label=f"disk at node {node}")
    unit = "/ eps" if scale != 1.0 else "[m]"
    ax.set_xlabel(f"y {unit}")
    ax.set_ylabel(f"z {unit}")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8)
    return fig


def plot_waterfall(smap, ax=None, disk: int = 0, normalize: bool = True, hz: bool = True,
                   fmax: float | None = None, component: str = "z", log: bool = False):
    """3-D waterfall: amplitude spectrum of z against frequency, one line per speed.

    ``log`` draws log10 of the amplitude (four decades), so that a resonance near the
    edge of an unstable interval does not flatten every other line.  A given ``ax`` must be
    3-D (``fig.add_subplot(projection="3d")``).
    """
    fig, ax, _ = one_axes(ax, (7, 5), "the waterfall", projection="3d")
    if getattr(ax, "name", None) != "3d":
        raise ValueError('ax: the waterfall is 3-D: pass an Axes made with projection="3d"')
    eps = float(smap.eccentricity[disk]) if normalize and smap.eccentricity[disk] > 0 else 1.0
    f = 1 / (2 * np.pi) if hz else 1.0
    amp = getattr(smap, component)
    freq = smap.frequencies_hz * (1.0 if hz else 2 * np.pi)
    for i, w in enumerate(smap.speeds):
        a = amp[i, :, disk] / eps
        x = freq[i]
        if fmax is not None:
            sel = x <= fmax
            x, a = x[sel], a[sel]
        if log:  # four decades below the largest amplitude
            a = np.log10(np.maximum(a, 1e-4 * np.nanmax(np.abs(amp[..., disk])) / eps + 1e-300))
        ax.plot(x, np.full_like(x, w * f), a, lw=0.7, color="C0")
    ax.set_xlabel("frequency [Hz]" if hz else "frequency [rad/s]")
    ax.set_ylabel("speed [Hz]" if hz else "speed [rad/s]")
    label = f"{component} / eps" if eps != 1.0 else f"{component} [m]"
    ax.set_zlabel(f"log10 {label}" if log else label)
    return fig


def plot_components(smap, ax=None, disk: int = 0, normalize: bool = True, hz: bool = True, marks=()):
    """Amplitudes of the Omega and 2 Omega components of z against speed."""
    fig, ax, _ = one_axes(ax, (7, 4), "the components plot")
    eps = float(smap.eccentricity[disk]) if normalize and smap.eccentricity[disk] > 0 else 1.0
    x = smap.speeds / (2 * np.pi) if hz else smap.speeds
    ax.semilogy(x, smap.z1[:, disk] / eps, "o-", ms=2, label="Omega")
    ax.semilogy(x, smap.z2[:, disk] / eps, "s-", ms=2, label="2 Omega")
    for m in marks:
        ax.axvline(m, color="0.6", lw=0.7, ls=":")
    if np.any(smap.diverged):
        for w in x[smap.diverged]:
            ax.axvspan(w - 0.5 * np.diff(x).mean() if x.size > 1 else w, w + 0.5 * np.diff(x).mean() if x.size > 1
                       else w, color="0.85", lw=0)
    ax.set_xlabel("speed [Hz]" if hz else "speed [rad/s]")
    ax.set_ylabel("amplitude of z / eps" if eps != 1.0 else "amplitude of z [m]")
    ax.legend(fontsize=8)
    return fig


def plot_spectrogram(sg, ax=None, hz: bool = True, fmax: float | None = None, orders=(1, 2)):
    """Spectrogram of a run: frequency against the run's speed, colour the amplitude (Fig. 4.10)."""
    fig, ax, _ = one_axes(ax, (7, 4.5), "the spectrogram")
    f = 1 / (2 * np.pi) if hz else 1.0
    x = sg.speeds * f
    y = sg.frequencies * (1.0 if hz else 2 * np.pi)
    amp = np.log10(np.maximum(sg.amplitude, 1e-12))
    order = np.argsort(x)
    mesh = ax.pcolormesh(x[order], y, amp[:, order], shading="nearest", cmap="viridis")
    for k in orders:
        ax.plot(x[order], k * x[order], "w--", lw=0.7)
    if fmax is not None:
        ax.set_ylim(0, fmax)
    ax.set_xlabel("speed [Hz]" if hz else "speed [rad/s]")
    ax.set_ylabel("frequency [Hz]" if hz else "frequency [rad/s]")
    fig.colorbar(mesh, ax=ax, label="log10 amplitude of z [m]")
    return fig


STEADY_KINDS = ("bode", "polar", "orbit")


def plot_steady_state(res, ax=None, kind: str = "bode", node=None, orders=None, speed=None, **kw):
    """The periodic steady state (:class:`~anisorotor.analysis.response.SteadyStateResult`): ``"bode"`` (one-sided
    amplitude of each order in z, solid, and y, dashed, against speed; unstable speeds shaded), ``"polar"``
    (each order's z coefficient in the complex plane, the speed as a path) or ``"orbit"`` (y against z over a
    revolution at ``speed``, default the first, for every disk).  ``node``: one disk (default: the first;
    every disk for the orbit); ``orders``: the orders drawn (default 1..3, 0..3 in Bode).
    """
    if kind not in STEADY_KINDS:
        raise ValueError(f"kind: one of {', '.join(STEADY_KINDS)}, got {kind!r}")
    fig, ax, _ = one_axes(ax, (6.5, 4.5) if kind == "bode" else (5.5, 5), "plot_steady_state")
    if node is not None and node not in res.nodes:
        raise ValueError(f"node: no disk at node {node} (disks at {res.nodes})")
    d = res.nodes.index(node) if node is not None else 0
    if kind == "orbit":
        s = 0 if speed is None else int(np.argmin(np.abs(res.speeds - speed)))
        for k, n in enumerate(res.nodes):
            if node is not None and n != node:
                continue
            z, y = res.orbit(s, k)
            ax.plot(z, y, label=f"node {n}", **kw)
        state = "" if res.stable[s] else " (unstable: no steady state)"
        ax.set_title(f"orbit at {res.speeds[s]:g} rad/s{state}")
        ax.set_xlabel("z [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=8)
        return fig
    orders = list(orders) if orders is not None else list(range(0 if kind == "bode" else 1, min(4, res.z.shape[-1])))
    amp = 2.0 * np.abs(res.z[:, d])
    amp[:, 0] = np.abs(res.z[:, d, 0])
    amp_y = 2.0 * np.abs(res.y[:, d])
    amp_y[:, 0] = np.abs(res.y[:, d, 0])
    mk = "." if res.speeds.size < 30 else None
    for k, p in enumerate(orders):
        if kind == "bode":
            ax.semilogy(res.speeds, amp[:, p], color=f"C{k}", marker=mk, label=f"{p}x z", **kw)
            ax.semilogy(res.speeds, amp_y[:, p], color=f"C{k}", ls="--", marker=mk, label=f"{p}x y", **kw)
        else:
            c = 2.0 * res.z[:, d, p]
            ax.plot(c.real, c.imag, color=f"C{k}", label=f"{p}x z", **kw)
    if kind == "bode":
        bad = ~np.asarray(res.stable)
        for j in np.flatnonzero(bad).tolist():
            lo = res.speeds[max(j - 1, 0)]
            hi = res.speeds[min(j + 1, res.speeds.size - 1)]
            ax.axvspan(0.5 * (lo + res.speeds[j]), 0.5 * (hi + res.speeds[j]), color="0.85", lw=0)
        top = np.nanmax(np.r_[amp[:, orders].ravel(), amp_y[:, orders].ravel(), 0.0])
        if top > 0:
            ax.set_ylim(top * 1e-6, top * 3)  # round-off (a static y of 1e-20 m) would stretch the axis
        ax.set_xlabel("Omega [rad/s]")
        ax.set_ylabel("one-sided amplitude [m]")
    else:
        ax.axhline(0.0, color="0.7", lw=0.6)
        ax.axvline(0.0, color="0.7", lw=0.6)
        ax.set_xlabel("Re [m]")
        ax.set_ylabel("Im [m]")
        ax.set_aspect("equal", adjustable="datalim")
    ax.set_title(f"steady state, disk at node {res.nodes[d]}")
    ax.legend(fontsize=7, ncol=2)
    return fig


def plot_orbit_branch(branch, ax=None, disk: int = 0, hz: bool = False):
    """A branch of periodic orbits (:class:`~anisorotor.analysis.periodic_orbits.OrbitBranch`): a disk's peak
    radial amplitude against speed, stable orbits solid, unstable dashed, the folds marked.
    """
    fig, ax, _ = one_axes(ax, (7, 4.2), "the orbit branch")
    f = 1 / (2 * np.pi) if hz else 1.0
    w, a, stable = branch.speeds * f, branch.peak[:, disk], branch.stable
    for k in range(len(w) - 1):
        ax.plot(w[k:k + 2], a[k:k + 2], "-" if stable[k] and stable[k + 1] else "--", color="C0", lw=1.2)
    ax.plot([], [], "-", color="C0", label="stable")
    ax.plot([], [], "--", color="C0", label="unstable")
    if branch.folds:
        ax.plot(w[branch.folds], a[branch.folds], "o", color="C3", ms=5, label="fold")
    ax.set_xlabel("speed [Hz]" if hz else "speed [rad/s]")
    ax.set_ylabel(f"peak radial amplitude, disk at node {branch.disk_nodes[disk]} [m]")
    ax.legend(fontsize=8)
    return fig
