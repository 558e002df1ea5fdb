"""What a sweep says: the probability of instability and the onset speeds of a Monte Carlo, and
today's chart plots (a key against speed, two keys at one speed) out of a grid.

Every summary reads the store lazily (dask arrays behind xarray) and reduces it there, so a sweep
larger than the memory can be summarised; chunks not computed yet (``unstable`` -1) are left out
of a Monte Carlo's counts and refused by the charts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from anisorotor.analysis.stability_results import ChartResult
from anisorotor.analysis.floquet import FloquetChartResult, TOL
from anisorotor.plotting.axes import done, one_axes

__all__ = ["MonteCarloSummary", "monte_carlo", "chart", "plane", "PlaneResult"]


def _grid_keys(ds) -> list[str]:
    return [d for d in ds["unstable"].dims if d not in ("sample", "speed")]


def _normalized(ds) -> bool:
    return bool(ds.attrs.get("options", {}).get("normalized", False))


@dataclass
class MonteCarloSummary:
    """A Monte Carlo sweep at a glance: per grid point (one when nothing is varied) the probability that
    the rotor is unstable at each speed, and the onset speeds of the samples.

    Attributes
    ----------
    speeds : ndarray (S,)
    probability : ndarray (G, S)
        Fraction of the computed samples unstable at each speed, per grid point ``labels[g]``.
    onset : ndarray (G, M)
        First unstable speed of each sample (NaN: stable over the whole range, or not computed yet);
        refined by Brent's method when the sweep ran with ``what="onset"``, else the first unstable grid
        speed (``onset_source``).
    counts : ndarray (G,)
        Samples computed per grid point.
    """

    speeds: np.ndarray
    probability: np.ndarray
    onset: np.ndarray
    counts: np.ndarray
    labels: list
    onset_source: str
    normalized: bool = False

    def to_dict(self) -> dict:
        return {"speeds": self.speeds.tolist(), "labels": list(self.labels),
                "probability_unstable": self.probability.tolist(), "samples": self.counts.tolist(),
                "onset_source": self.onset_source, "normalized": self.normalized,
                "onset_quantiles": {q: [float(np.nanquantile(o, float(q))) if np.isfinite(o).any() else None
                                        for o in self.onset] for q in ("0.05", "0.5", "0.95")},
                "never_unstable": [float(np.mean(~np.isfinite(o[:n]))) if n else None
                                   for o, n in zip(self.onset, self.counts)]}

    def to_xarray(self):
        import xarray as xr

        units = "1 (Omega / omega_1 at rest)" if self.normalized else "rad/s"
        return xr.Dataset(
            {"probability_unstable": (("grid_point", "speed"), self.probability),
             "onset_speed": (("grid_point", "sample"), self.onset, {"units": units}),
             "samples": ("grid_point", self.counts)},
            coords={"speed": ("speed", self.speeds, {"units": units}),
                    "grid_point": ("grid_point", np.asarray(self.labels, dtype=str))},
            attrs={"onset_source": self.onset_source})

    def plot(self, ax=None, **kw):
        """P(unstable) over speed (solid) and the onset speeds' distribution, P(onset <= speed) (dashed),
        per grid point (at most six), into ``ax`` or a new figure; returns the Figure, saves nothing.
        """
        fig, ax, new = one_axes(ax, (7.2, 4.2), "the Monte Carlo summary")
        for g in range(min(6, self.probability.shape[0])):
            (line,) = ax.step(self.speeds, self.probability[g], where="mid", label=self.labels[g] or "P(unstable)")
            o = np.sort(self.onset[g][np.isfinite(self.onset[g])])
            n = max(int(self.counts[g]), 1)
            if o.size:
                x = np.concatenate([[self.speeds[0]], o, [self.speeds[-1]]])
                y = np.concatenate([[0.0], np.arange(1, o.size + 1) / n, [o.size / n]])
                ax.step(x, y, where="post", ls="--", lw=0.9, color=line.get_color())
        ax.set_xlim(self.speeds[0], self.speeds[-1])
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel(r"$\Omega/\omega_1$ at $\Omega = 0$" if self.normalized else r"$\Omega$ [rad/s]")
        ax.set_ylabel("probability")
        ax.set_title(kw.get("title") or f"solid: P(unstable), dashed: P(onset <= speed); "
                     f"{int(self.counts.max(initial=0))} samples, {self.onset_source} onset", fontsize=9)
        if any(self.labels):
            ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        ax.grid(alpha=0.3)
        return done(fig, new)


def monte_carlo(ds) -> MonteCarloSummary:
    """The :class:`MonteCarloSummary` of a sweep with samples (reduced lazily over the store)."""
    if "sample" not in ds["unstable"].dims:
        raise ValueError("summary: this sweep has no samples (a grid: see chart and plane)")
    keys = _grid_keys(ds)
    u = ds["unstable"].stack(grid_point=keys) if keys else ds["unstable"].expand_dims(grid_point=[0])
    u = u.transpose("grid_point", "sample", "speed")
    computed = (u >= 0).all("speed")
    counts = computed.sum("sample")
    prob = ((u == 1).sum("sample") / np.maximum(counts, 1)).values
    if "onset_speed" in ds:
        o = ds["onset_speed"].stack(grid_point=keys) if keys else ds["onset_speed"].expand_dims(grid_point=[0])
        onset, source = o.transpose("grid_point", "sample").values, "refined"
    else:
        bad = (u == 1).values
        first = bad.argmax(axis=-1)
        onset = np.where(bad.any(axis=-1), ds["speed"].values[first], np.nan)
        source = "grid"
    onset = np.where(computed.values, onset, np.nan)
    labels = [", ".join(f"{k}={v:.6g}" for k, v in zip(keys, np.atleast_1d(g))) if keys else ""
              for g in (u["grid_point"].values if keys else [0])]
    return MonteCarloSummary(ds["speed"].values, np.asarray(prob, dtype=float), onset,
                             np.asarray(counts.values), labels, source, _normalized(ds))


def _select(ds, keep, at):
    """``ds`` at the nearest values ``at`` of every grid key (and sample) not in ``keep`` (default: the first)."""
    at = dict(at or {})
    unknown = sorted(set(at) - set(ds["unstable"].dims))
    if unknown:
        raise ValueError(f"at: {unknown[0]} is not a dimension of the sweep ({', '.join(ds['unstable'].dims)})")
    sel = {}
    for d in ds["unstable"].dims:
        if d in keep or d == "speed":
            continue
        if d == "sample":
            sel[d] = int(at.get(d, 0))
        else:
            sel[d] = ds[d].values[int(np.argmin(np.abs(ds[d].values - float(at.get(d, ds[d].values[0])))))]
    out = ds.sel(sel)
    if (out["unstable"] < 0).any():
        raise ValueError("chart: the sweep is not complete there (chunks missing): resume it first")
    return out, sel


def chart(ds, key: str | None = None, at=None) -> ChartResult:
    """Today's stability chart (``anisorotor chart``) of one grid key against speed, the other keys (and the
    sample) fixed at the nearest values ``at`` (default: their first).  A Floquet sweep gives a
    :class:`~anisorotor.analysis.floquet.FloquetChartResult`, drawn like ``chart`` draws it.
    """
    keys = _grid_keys(ds)
    key = key or (keys[0] if keys else None)
    if key not in keys:
        raise ValueError(f"key: {key!r} is not a varied key of the sweep ({', '.join(keys) or 'none'})")
    s, _ = _select(ds, {key}, at)
    s = s.transpose(key, "speed", ...).load()
    base = (key, s[key].values, s["speed"].values, s["unstable"].values == 1, s["growth_rate"].values,
            s["omega1"].values, s["natural_frequencies"].values, _normalized(ds))
    if ds.attrs.get("method") == "floquet":
        return FloquetChartResult(*base, "floquet", spectral_radius=s["spectral_radius"].values,
                                  steps=s["steps"].values, boundaries=[[] for _ in s[key].values], tolerance=TOL)
    growth = base[4] if np.isfinite(base[4]).all() else None
    return ChartResult(*base[:4], growth, *base[5:], "eigen" if growth is not None else "inertia+eigen")


@dataclass
class PlaneResult:
    """Two grid keys at one speed: ``unstable[i, j]`` at ``x_values[i]``, ``y_values[j]``."""

    x_key: str
    y_key: str
    x_values: np.ndarray
    y_values: np.ndarray
    speed: float
    unstable: np.ndarray
    fixed: dict
    normalized: bool = False

    def to_dict(self) -> dict:
        return {"x_key": self.x_key, "y_key": self.y_key, "x_values": self.x_values.tolist(),
                "y_values": self.y_values.tolist(), "speed": self.speed, "normalized": self.normalized,
                "unstable": self.unstable.astype(int).tolist(), "fixed": {k: float(v) for k, v in self.fixed.items()}}

    def to_xarray(self):
        import xarray as xr

        return xr.Dataset({"unstable": (("x", "y"), self.unstable.astype(np.int8))},
                          coords={"x": ("x", self.x_values, {"long_name": self.x_key}),
                                  "y": ("y", self.y_values, {"long_name": self.y_key})},
                          attrs={"speed": self.speed, "x_key": self.x_key, "y_key": self.y_key})

    def plot(self, ax=None, **kw):
        """Unstable cells grey over the two keys, into ``ax`` or a new figure; returns the Figure."""
        from anisorotor.plotting.axes import done, one_axes

        fig, ax, new = one_axes(ax, (5.6, 4.6), "the two-key map")
        ax.pcolormesh(self.x_values, self.y_values, self.unstable.T.astype(float), shading="nearest",
                      cmap="Greys", vmin=0, vmax=1.8)
        ax.set_xlabel(self.x_key)
        ax.set_ylabel(self.y_key)
        unit = r"$\omega_1$" if self.normalized else "rad/s"
        ax.set_title(kw.get("title") or f"unstable (grey) at speed {self.speed:.4g} {unit}", fontsize=10)
        return done(fig, new)


def plane(ds, x_key: str, y_key: str, speed: float, at=None) -> PlaneResult:
    """Stability over two grid keys at the grid speed nearest ``speed``, other keys at ``at`` (default first)."""
    keys = _grid_keys(ds)
    for k in (x_key, y_key):
        if k not in keys:
            raise ValueError(f"key: {k!r} is not a varied key of the sweep ({', '.join(keys) or 'none'})")
    if x_key == y_key:
        raise ValueError("key: a two-key map needs two different keys")
    j = int(np.argmin(np.abs(ds["speed"].values - float(speed))))
    s, fixed = _select(ds.isel(speed=[j]), {x_key, y_key}, at)
    u = s["unstable"].isel(speed=0).transpose(x_key, y_key).values == 1
    return PlaneResult(x_key, y_key, s[x_key].values, s[y_key].values, float(ds["speed"].values[j]), u,
                       {k: v for k, v in fixed.items()}, _normalized(ds))
