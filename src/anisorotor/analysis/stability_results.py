"""The results of a stability analysis, whichever method found them: unstable speed intervals
(:class:`StabilityResult`) and stability charts (:class:`ChartResult`), with the typed reports of how the scan
was refined (:class:`ScanReport`) and reduced (:class:`ReductionReport`).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from anisorotor.plotting.modal import plot_chart, plot_growth


@dataclass(frozen=True)
class ScanReport:
    """How a periodic scan was refined where the multiplier structure changes (:mod:`anisorotor.analysis.tongues`).

    Attributes
    ----------
    grid_points, points : int
        Speeds on the scan's grid, and evaluated in all (the grid and the refinement).
    resolution, target_resolution : float
        The width (rad/s) above which no stable gap or unstable region is missed, and the width asked for.
    flagged_cells : int
        Grid cells where the multiplier structure changed.
    resolution_omega1, target_omega1 : float
        The same two widths in units of omega_1, the first natural frequency at rest.
    """

    grid_points: int
    points: int
    resolution: float
    target_resolution: float
    flagged_cells: int
    resolution_omega1: float
    target_omega1: float

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class ReductionReport:
    """How a scan was reduced to a modal basis, and how far its quantity can be from the unreduced one.

    Attributes
    ----------
    basis : int
        Coordinates of the (largest) reduced basis.
    estimate : float
        The error estimate of the scan's quantity: ``max Re(lambda)`` (1/s) for eigenvalues, the spectral
        radius for Floquet multipliers (the change from the next smaller basis).
    full : int or None
        Coordinates of the unreduced equations.
    checked : float or None
        The largest distance from the unreduced equations where it was checked (Floquet).
    checked_speeds : int or None
        At how many speeds the reduced scan was checked on the unreduced equations.
    """

    basis: int
    estimate: float
    full: int | None = None
    checked: float | None = None
    checked_speeds: int | None = None

    def to_dict(self) -> dict:
        return {k: v for k, v in asdict(self).items() if v is not None}


@dataclass
class StabilityResult:
    """Unstable speed intervals of a rotor in [lo, hi] (rad/s).

    Attributes
    ----------
    unstable : list of (lower, upper)
        Intervals where the rotor is unstable, ascending, boundaries to rtol.
    natural_frequencies : ndarray
        At rest (rad/s), ascending.
    speeds, growth : ndarray
        The scan grid and max Re(lambda) on it (for a periodic rotor ln(rho) / T, the largest real part of
        the Floquet exponents).
    lo, hi : float
        The speed range scanned (rad/s).
    method : str
        "eigen", "floquet" (monodromy matrices) or "hill".
    frame : str or None
        The frame of a periodic scan's equations (None: eigenvalues, which are the same in either).
    tolerance : float or None
        A periodic scan's threshold: unstable where the spectral radius exceeds ``1 + tolerance``.
    scan : ScanReport or None
        A periodic scan's refinement: its guaranteed resolution.
    reduction : ReductionReport or None
        Where the scan ran on a reduced basis: its size and error estimate (None: unreduced).
    note : str
        How the boundaries were found where that is not the default.
    """

    unstable: list
    natural_frequencies: np.ndarray
    speeds: np.ndarray
    growth: np.ndarray
    lo: float
    hi: float
    method: str = "eigen"
    frame: str | None = None
    tolerance: float | None = None
    scan: ScanReport | None = None
    reduction: ReductionReport | None = None
    note: str = ""

    @property
    def onset(self) -> float | None:
        """The onset speed of instability: the lowest speed above ``lo`` where the rotor turns unstable
        (a root-found boundary); None if it is stable throughout or already unstable at ``lo``.
        """
        if not self.unstable or self.unstable[0][0] <= self.lo:
            return None
        return float(self.unstable[0][0])

    def to_dict(self) -> dict:
        return {"natural_frequencies": [float(w) for w in self.natural_frequencies],
                "unstable": [[float(a), float(b)] for a, b in self.unstable], "onset": self.onset,
                "range": [self.lo, self.hi], "method": self.method, **self._reports()}

    def _reports(self) -> dict:
        out: dict = {}
        if self.frame is not None:
            out["frame"] = self.frame
        if self.tolerance is not None:
            out["tolerance"] = self.tolerance
        if self.scan is not None:
            out["scan"] = self.scan.to_dict()
        if self.reduction is not None:
            out["reduction"] = self.reduction.to_dict()
        if self.note:
            out["note"] = self.note
        return out

    def to_xarray(self):
        import xarray as xr

        bounds = np.array(self.unstable, dtype=float).reshape(-1, 2)
        # the intervals as numbers (attributes: a variable of its own would multiply the CSV by them)
        red = {f"reduction_{k}": v for k, v in (self.reduction.to_dict() if self.reduction else {}).items()}
        return xr.Dataset({"growth_rate": ("speed", self.growth, {"units": "1/s", "long_name": "max Re(lambda)"})},
                          coords={"speed": ("speed", self.speeds, {"units": "rad/s"})},
                          attrs={"method": self.method, "unstable_from_rad_s": bounds[:, 0],
                                 "unstable_to_rad_s": bounds[:, 1], **red})

    def plot(self, ax=None, **kw):
        """Max Re(lambda) over speed, unstable intervals shaded, into ``ax`` or a new figure.

        Returns the Figure and saves nothing (see :func:`anisorotor.plotting.modal.plot_growth`).
        """
        return plot_growth(self, ax, **kw)




@dataclass
class ChartResult:
    """A stability chart: ``unstable[i, j]`` at parameter ``values[i]`` and ``speeds[j]``.

    ``omega1[i]`` is the first natural frequency at rest of each parameter value
    (the seed normalises speeds by it); ``natural_frequencies[i]`` all of them.  ``basis[i]``: where
    rows were reduced (:mod:`anisorotor.reduction.growth`), the coordinates of each row's basis (0: that
    row was not; None: none was).
    """

    key: str
    values: np.ndarray
    speeds: np.ndarray
    unstable: np.ndarray
    growth: np.ndarray | None
    omega1: np.ndarray
    natural_frequencies: np.ndarray
    normalized: bool = False
    method: str = "eigen"
    basis: np.ndarray | None = None

    def to_dict(self) -> dict:
        """Plain data (what ``anisorotor chart --json`` prints)."""
        out = {"key": self.key, "values": self.values.tolist(), "speeds": self.speeds.tolist(),
               "normalized": bool(self.normalized), "method": self.method,
               "unstable": self.unstable.astype(int).tolist(), "omega1": np.asarray(self.omega1).tolist()}
        if self.basis is not None:
            out["basis"] = np.asarray(self.basis).tolist()
        return out

    def to_xarray(self):
        import xarray as xr

        data = {"unstable": (("value", "speed"), self.unstable.astype(np.int8),
                             {"description": "1 where the rotor is unstable"}),
                "omega1": ("value", self.omega1, {"units": "rad/s"}),
                "natural_frequencies": (("value", "mode"), self.natural_frequencies, {"units": "rad/s"})}
        if self.growth is not None:
            data["growth_rate"] = (("value", "speed"), self.growth, {"units": "1/s"})
        if self.basis is not None:
            data["basis"] = ("value", np.asarray(self.basis), {"long_name": "coordinates of the row's modal basis"})
        sp_units = "1 (Omega / omega_1 at rest)" if self.normalized else "rad/s"
        return xr.Dataset(data, coords={"value": ("value", self.values, {"long_name": self.key}),
                                        "speed": ("speed", self.speeds, {"units": sp_units})},
                          attrs={"key": self.key, "method": self.method})

    def plot(self, ax=None, **kw):
        """The stability chart into ``ax`` or a new figure; returns the Figure and saves nothing.

        Keywords as :func:`anisorotor.plotting.modal.plot_chart` (``title``).
        """
        return plot_chart(self, ax, **kw)




def padded(rows) -> np.ndarray:
    """Rows of different lengths (natural frequencies per parameter value) as one array, NaN-padded."""
    out = np.full((len(rows), max(len(r) for r in rows)), np.nan)
    for i, r in enumerate(rows):
        out[i, : len(r)] = r
    return out
