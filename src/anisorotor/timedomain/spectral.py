"""Frequency-domain views of time responses (seed Sec. 2.9.2 "direct investigation", Sec. 4.2).

* :func:`spectral_map`: constant-speed runs over a speed grid, integrated together
  as one batch; the FFT of the steady state of each gives the spectral map
  (waterfall, Figs. 2.14a, 4.4, 4.13a) and the amplitudes of the Omega and
  2 Omega components against speed (Figs. 2.14b, 4.13b, 4.15).
* :func:`spectrogram`: short-time spectra of a run-up (Fig. 4.10).

Transient rule (stated in every result's ``rule``): each run lasts ``revolutions``
revolutions sampled ``samples_per_rev`` times per revolution; the first
``discard`` fraction of the revolutions is dropped; when a run starts at rest
(periodic systems, or ``start="rest"``) at least ``ln(1000) / sigma_min``
seconds are dropped too, ``sigma_min`` the slowest decay rate of the rotating-frame
eigenvalues (the transient is then below 1e-3 of its start).  Time-invariant
systems start by default on their harmonic steady state
(:func:`anisorotor.timedomain.simulate.harmonic_response`), which leaves no transient to
drop, undamped rotors included; speeds where a rotating-frame eigenvalue grows have
no steady state and are marked ``diverged`` (NaN spectra) as runs that passed the
amplitude limit are.  The kept record (an integer number of
revolutions, so Omega and 2 Omega fall on FFT bins) is Hann-windowed and the
spectrum is scaled by the window's coherent gain, so a pure tone of amplitude
``a`` reads ``a``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from anisorotor.numerics import time_kernels as K
from anisorotor.timedomain.simulate import (SimulationResult, integrate_rk4, check_budget, compile_model, default_step,
                       Events, initial_state, operation)
from anisorotor.numerics.scanning import growing
from anisorotor.plotting.time_domain import plot_components, plot_spectrogram, plot_waterfall

__all__ = ["spectral_map", "SpectralMap", "amplitude_spectrum", "spectrogram", "Spectrogram"]


def amplitude_spectrum(x: np.ndarray, dt: float, window: str = "hann"):
    """Single-sided amplitude spectrum of ``x`` (last axis): frequencies (Hz) and amplitudes.

    Examples
    --------
    >>> t = np.arange(256) / 256.0
    >>> f, a = amplitude_spectrum(3.0 * np.cos(2 * np.pi * 8 * t), t[1] - t[0])
    >>> float(f[np.argmax(a)]), round(float(a.max()), 6)
    (8.0, 3.0)
    """
    x = np.asarray(x, dtype=float)
    n = x.shape[-1]
    w = np.hanning(n + 1)[:-1] if window == "hann" else np.ones(n)  # periodic Hann
    xm = x - x.mean(axis=-1, keepdims=True)
    spec = np.fft.rfft(xm * w, axis=-1)
    amp = np.abs(spec) * 2.0 / w.sum()
    return np.fft.rfftfreq(n, dt), amp


@dataclass
class SpectralMap:
    """Spectra of the steady fixed-frame response over speed.

    Attributes
    ----------
    speeds : (S,) rad/s
    orders : (F,) frequency / (Omega / 2 pi): the same bins at every speed
    z, y : (S, F, disks) amplitude spectra of the fixed-frame z and y (m)
    z1, z2 : (S, disks) amplitudes of z at Omega and 2 Omega (m)
    diverged : (S,) bool   runs that passed the amplitude limit (NaN spectra)
    """

    speeds: np.ndarray
    orders: np.ndarray
    z: np.ndarray
    y: np.ndarray
    z1: np.ndarray
    z2: np.ndarray
    diverged: np.ndarray
    disk_nodes: list
    eccentricity: np.ndarray
    rule: str
    params: dict = field(default_factory=dict)

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.orders[None, :] * self.speeds[:, None] / (2 * np.pi)

    def peak_speeds(self, order: int = 2, disk: int = 0, lo: float = 0.0, hi: float = np.inf) -> np.ndarray:
        """Speeds (rad/s) of the local maxima of the ``order`` x Omega amplitude in [lo, hi],
        refined by a parabola through the three points around each.
        """
        a = (self.z1 if order == 1 else self.z2)[:, disk]
        w = self.speeds
        out = []
        for i in range(1, len(w) - 1):
            if np.isfinite(a[i - 1:i + 2]).all() and a[i] > a[i - 1] and a[i] >= a[i + 1] and lo <= w[i] <= hi:
                x0, x1, x2 = w[i - 1:i + 2]
                y0, y1, y2 = a[i - 1:i + 2]
                den = (x0 - x1) * (x0 - x2) * (x1 - x2)
                A = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / den
                Bc = (x2**2 * (y0 - y1) + x1**2 * (y2 - y0) + x0**2 * (y1 - y2)) / den
                out.append(-Bc / (2 * A) if A < 0 else w[i])
        return np.array(out)

    def to_dict(self, disk: int = -1) -> dict:
        """Plain data of one disk (what ``anisorotor spectral-map --json`` prints): the Omega and 2 Omega
        amplitudes at every speed and their peak speeds.
        """
        d = disk % len(self.disk_nodes)
        return {"disk_node": self.disk_nodes[d], "rule": self.rule,
                "order1_peaks_hz": (self.peak_speeds(1, d) / 2 / np.pi).tolist(),
                "order2_peaks_hz": (self.peak_speeds(2, d) / 2 / np.pi).tolist(),
                "diverged_speeds": self.speeds[self.diverged].tolist(),
                "speeds": self.speeds.tolist(), "order1_amplitude_m": self.z1[:, d].tolist(),
                "order2_amplitude_m": self.z2[:, d].tolist()}

    def to_xarray(self):
        """Dataset with dims (speed, order, disk).

        Examples
        --------
        >>> from anisorotor import load_case
        >>> m = spectral_map(load_case("model3"), [40.0, 50.0], revolutions=8)
        >>> m.to_xarray()["z"].dims
        ('speed', 'order', 'disk')
        """
        import xarray as xr

        ds = xr.Dataset(
            {"z": (("speed", "order", "disk"), self.z, {"units": "m", "long_name": "amplitude of z"}),
             "y": (("speed", "order", "disk"), self.y, {"units": "m", "long_name": "amplitude of y"}),
             "z1": (("speed", "disk"), self.z1, {"units": "m", "long_name": "z amplitude at Omega"}),
             "z2": (("speed", "disk"), self.z2, {"units": "m", "long_name": "z amplitude at 2 Omega"}),
             "diverged": (("speed",), self.diverged.astype(np.int8), {"long_name": "1 where the run passed the limit"}),
             "frequency": (("speed", "order"), self.frequencies_hz, {"units": "Hz"})},
            coords={"speed": ("speed", self.speeds, {"units": "rad/s"}), "order": self.orders,
                    "disk": ("disk", np.array(self.disk_nodes))})
        ds.attrs["rule"] = self.rule
        ds.attrs.update({k: v for k, v in self.params.items() if isinstance(v, (int, float, str))})
        return ds

    def plot(self, ax=None, **kw):
        """3-D waterfall (Figs. 2.14a, 4.4, 4.13a) into ``ax`` (a 3-D Axes) or a new figure; returns the
        Figure and saves nothing.
        """
        return plot_waterfall(self, ax, **kw)

    def plot_components(self, ax=None, **kw):
        """Omega and 2 Omega amplitudes against speed (Figs. 2.14b, 4.13b, 4.15), into ``ax`` or a new
        figure; returns the Figure and saves nothing.
        """
        return plot_components(self, ax, **kw)


def spectral_map(model, speeds, revolutions: int = 48, samples_per_rev: int = 32, discard: float = 0.25,
                 start: str = "auto", points_per_period: float = 40.0, limit: float = 1.0,
                 gravity: bool = True, unbalance: bool = True, progress=None) -> SpectralMap:
    """Steady-state spectra at constant speeds, all runs integrated as one batch (RK4).

    See the module docstring for the transient rule.

    Examples
    --------
    Model 3 below its first critical speed: the unbalance gives Omega, gravity 2 Omega.

    >>> from anisorotor import load_case
    >>> m = spectral_map(load_case("model3"), [40.0], revolutions=8)
    >>> bool(m.z1[0, 0] > 0 and m.z2[0, 0] > 0)
    True
    """
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    if speeds.size == 0 or np.any(~np.isfinite(speeds)) or np.any(speeds <= 0):
        raise ValueError("speeds: need positive finite speeds")
    if revolutions < 4 or samples_per_rev < 8:
        raise ValueError("revolutions >= 4 and samples_per_rev >= 8 are needed")
    if not 0 <= discard < 1:
        raise ValueError("discard: a fraction in [0, 1)")
    comp = compile_model(model, gravity, unbalance)
    if start == "auto":
        start = "harmonic" if comp.H == 0 else "rest"
    if start not in ("harmonic", "rest"):
        raise ValueError(f"start: 'auto', 'harmonic' or 'rest', got {start!r}")
    op = operation(comp, speed=speeds, duration=1.0)  # the duration is set per run by the schedule below
    sch = _Schedule.make(comp, speeds, revolutions, samples_per_rev, discard, start, points_per_period)
    y, _ = initial_state(comp, op, start, 0.0)
    nd = len(comp.disk_nodes)
    index = np.array([int(v) for d in comp.disk for v in d[:2]] + [2 * comp.n, 2 * comp.n + 1], dtype=np.int64)
    nrec_max = int(sch.total_rev.max()) * samples_per_rev + 2
    check_budget(float(np.sum(sch.nsteps)), 8.0 * speeds.size * nrec_max * (index.size + 1), "revolutions")
    rec = np.full((speeds.size, nrec_max, index.size + 1), np.nan)
    rec[:, 0, :-1] = y[:, index]
    rec[:, 0, -1] = 0.0
    nrec = np.ones(speeds.size, dtype=np.int64)
    ev = Events.make(comp, op, limit, y)
    ev.status[:] = 0
    integrate_rk4(comp, y, ev.t_end, ev.status, op.par, sch.h, sch.nsteps, sch.sub, ev.limit, index, rec, nrec,
                   ev.peak, ev.peak_w, ev.peak_t, progress, ev.disk)
    diverged = ev.status != K.DONE
    if comp.H == 0:
        # no steady state where the eigenvalues grow: a harmonic start would hide it for a while
        lam = np.linalg.eigvals(comp.mean.state_matrix(speeds))
        diverged |= growing(lam.real.max(axis=-1), np.abs(lam).max(axis=-1))
    zs, ys = sch.spectra(rec, diverged, nd)
    i1, i2 = sch.keep_rev, 2 * sch.keep_rev
    rule = (f"{revolutions} revolutions at {samples_per_rev} samples/rev, first {sch.drop_rev} dropped"
            + (f" (at least ln(1000)/sigma_min = {sch.settle:.3g} s)" if start == "rest" else "")
            + f"; start: {start}; Hann window, coherent-gain scaled")
    ecc = np.hypot(comp.disk[:, 2], comp.disk[:, 3])
    return SpectralMap(speeds, np.arange(zs.shape[1]) / sch.keep_rev, zs, ys, zs[:, i1, :], zs[:, i2, :], diverged,
                       list(comp.disk_nodes), ecc, rule, {"revolutions": revolutions,
                                                          "samples_per_rev": samples_per_rev, "discard": discard,
                                                          "start": start, "limit": limit})


@dataclass
class _Schedule:
    """Steps and revolutions of every constant-speed run of a spectral map (module notes)."""

    odt: np.ndarray
    h: np.ndarray
    sub: np.ndarray
    nsteps: np.ndarray
    drop: np.ndarray
    total_rev: np.ndarray
    keep_rev: int
    drop_rev: int
    samples_per_rev: int
    settle: float

    @classmethod
    def make(cls, comp, speeds, revolutions, samples_per_rev, discard, start, points_per_period):
        h0 = default_step(comp, np.concatenate([speeds, [0.0]]), points_per_period)
        settle = 0.0
        if start == "rest":
            lam = np.linalg.eigvals(comp.mean.state_matrix(speeds))
            sig = -lam.real.max(axis=-1)
            sig_min = float(np.min(sig[sig > 0])) if np.any(sig > 0) else 0.0
            settle = math.log(1000.0) / sig_min if sig_min > 0 else 0.0
        odt = 2 * np.pi / (speeds * samples_per_rev)
        sub = np.maximum(1, np.ceil(odt / h0)).astype(np.int64)
        keep_rev = revolutions - int(math.floor(discard * revolutions))
        drop_rev = revolutions - keep_rev
        drop = np.maximum(drop_rev, np.ceil(settle * speeds / (2 * np.pi)).astype(np.int64))
        total_rev = drop + keep_rev
        return cls(odt, odt / sub, sub, total_rev * samples_per_rev * sub, drop, total_rev, keep_rev, drop_rev,
                   samples_per_rev, settle)

    def spectra(self, rec, diverged, nd):
        """Fixed-frame amplitude spectra of z and y (Eq. 2.4) over the kept revolutions of each run."""
        nkeep = self.keep_rev * self.samples_per_rev
        zs = np.full((rec.shape[0], nkeep // 2 + 1, nd), np.nan)
        ys = np.full_like(zs, np.nan)
        for b in np.flatnonzero(~diverged):
            k0 = int(self.drop[b]) * self.samples_per_rev
            seg = rec[b, k0:k0 + nkeep]
            c, s = np.cos(seg[:, -3])[:, None], np.sin(seg[:, -3])[:, None]
            zeta, eta = seg[:, 0:2 * nd:2], seg[:, 1:2 * nd:2]
            zs[b] = amplitude_spectrum((zeta * c - eta * s).T, self.odt[b])[1].T
            ys[b] = amplitude_spectrum((zeta * s + eta * c).T, self.odt[b])[1].T
        return zs, ys


@dataclass
class Spectrogram:
    """Short-time amplitude spectra of a run: times (s), speeds (rad/s) at those times,
    frequencies (Hz), amplitude (frequency, time) of z of one disk.
    """

    times: np.ndarray
    speeds: np.ndarray
    frequencies: np.ndarray
    amplitude: np.ndarray
    disk: int
    nperseg: int

    def to_dict(self) -> dict:
        """Plain data: times, speeds, frequencies and the amplitude (frequency x time)."""
        return {"disk": self.disk, "nperseg": self.nperseg, "times": self.times.tolist(),
                "speeds": self.speeds.tolist(), "frequencies_hz": self.frequencies.tolist(),
                "amplitude_m": self.amplitude.tolist()}

    def to_xarray(self):
        import xarray as xr

        return xr.Dataset({"amplitude": (("frequency", "time"), self.amplitude, {"units": "m"})},
                          coords={"frequency": ("frequency", self.frequencies, {"units": "Hz"}),
                                  "time": ("time", self.times, {"units": "s"}),
                                  "speed": ("time", self.speeds, {"units": "rad/s"})},
                          attrs={"disk": self.disk, "nperseg": self.nperseg})

    def plot(self, ax=None, **kw):
        """The spectrogram into ``ax`` or a new figure; returns the Figure and saves nothing."""
        return plot_spectrogram(self, ax, **kw)

    def broadband(self, orders: int = 8, bins: int = 3, floor_hz: float = 2.0) -> np.ndarray:
        """The broadband share of each window: the RMS of the amplitude away from the speed's first ``orders``
        harmonics (``bins`` frequency bins either side of each, and everything below ``floor_hz``), relative to
        the RMS of the whole spectrum.  Near 0 for a response of the speed's harmonics only; impacts spread it.

        Examples
        --------
        >>> import numpy as np
        >>> f = np.arange(0.0, 100.0, 0.5)
        >>> amp = np.where(np.isclose(f, 20.0) | np.isclose(f, 40.0), 1.0, 1e-3)[:, None]
        >>> sg = Spectrogram(np.array([1.0]), np.array([2 * np.pi * 20.0]), f, amp, 1, 256)
        >>> float(np.round(sg.broadband(orders=2, bins=0), 4)[0])  # sqrt(194 bins x 1e-6 / 2)
        0.0098
        """
        df = float(self.frequencies[1] - self.frequencies[0])
        out = np.empty(self.times.size)
        for j, w in enumerate(self.speeds):
            a2 = self.amplitude[:, j] ** 2
            fr = w / (2.0 * np.pi)
            near = self.frequencies < floor_hz
            for k in range(1, orders + 1):
                near |= np.abs(self.frequencies - k * fr) <= (bins + 0.5) * df
            total = float(a2.sum())
            out[j] = np.sqrt(float(a2[~near].sum()) / total) if total > 0 else 0.0
        return out


def spectrogram(result: SimulationResult, run: int = 0, disk: int = 0, window_s: float | None = None,
                fmax: float | None = None) -> Spectrogram:
    """Spectrogram (Hann-windowed short-time FFT, half overlap) of the fixed-frame z of a run.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> from anisorotor.timedomain.simulate import simulate
    >>> r = simulate(load_case("model1"), accel=551.0, stop_speed=200.0)
    >>> sg = spectrogram(r)
    >>> sg.amplitude.shape[1] == sg.times.size
    True
    """
    from scipy.signal import spectrogram as sp

    t = result.time[run]
    ok = np.isfinite(t)
    t = t[ok]
    if t.size < 32:
        raise ValueError(f"run: only {t.size} samples to analyse (the run {result.status[run]} at "
                         f"t = {result.end_time[run]:.3g} s); a spectrogram needs at least 32")
    z = result.z[run][ok][:, disk]
    w = result.speed[run][ok]
    dt = float(np.median(np.diff(t)))
    if window_s is None:
        window_s = max(t[-1] / 60.0, 16 * dt)
    nper = int(min(max(16, round(window_s / dt)), t.size))
    f, tt, sxx = sp(z - z.mean(), fs=1.0 / dt, window="hann", nperseg=nper, noverlap=nper // 2,
                    scaling="spectrum", mode="magnitude")
    amp = sxx * 2.0  # single-sided amplitude of a tone
    if fmax is not None:
        sel = f <= fmax
        f, amp = f[sel], amp[sel]
    tt = tt + t[0]
    return Spectrogram(tt, np.interp(tt, t, w), f, amp, result.disk_nodes[disk], nper)
