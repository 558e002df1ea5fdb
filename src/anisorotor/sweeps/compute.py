"""The work of one chunk: build each point's rotor and run today's chart analysis on it.

Nothing here is new physics.  A point's row over the speeds is the row of
:func:`anisorotor.analysis.stability.chart` for that one rotor (eigenvalues, with the inertia
count for undamped gyroscopic rotors, or Floquet multipliers), exactly as ``anisorotor chart`` computes
a row; the onset speed is the first unstable speed of the row, refined by
:func:`~anisorotor.numerics.scanning.boundary` (Brent) on the analysis's own signed
indicator.  Each point is computed alone, so a point's numbers do not depend on
the chunk it falls in: the store is the same bitwise however the sweep is split.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from anisorotor.analysis.eigen_stability import instability_boundary
from anisorotor.analysis.floquet import CHART_ACCURACY, FloquetChartResult, multipliers_of, prepare, rho_indicator
from anisorotor.analysis.modal import time_invariant_equations
from anisorotor.analysis.stability import EigenMethod, FloquetMethod, chart
from anisorotor.cases.files import apply_override, build_rotor, key_value, validate
from anisorotor.numerics.scanning import boundary
from anisorotor.sweeps.space import Space

__all__ = ["Plan", "variables", "compute_chunk", "MODES", "ONSET_RTOL"]

#: natural frequencies at rest kept per point (the charts draw the first two)
MODES = 4
#: relative accuracy of the refined onset speed, as in the analyses' own scans (eigen: unstable_intervals,
#: Floquet: floquet_chart's refine)
ONSET_RTOL = {"eigen": 1e-10, "floquet": 1e-6}


@dataclass(frozen=True)
class Plan:
    """What every chunk needs: the case (a raw dictionary, overrides applied), the space, the speeds,
    the analysis (``method`` "eigen" or "floquet", resolved) and ``what`` ("chart" or "onset").
    """

    raw: dict
    label: str
    space: Space
    speeds: np.ndarray
    method: str
    what: str = "chart"
    normalized: bool = False


def variables(plan: Plan) -> dict[str, tuple[str, str, object, dict]]:
    """The store's data variables: name -> (shape kind, dtype, fill value, attributes).

    Shape kinds: ``"speed"`` (point dimensions and speed), ``"point"`` (point dimensions),
    ``"mode"`` (point dimensions and mode).
    """
    sp_units = "1 (Omega / omega_1 at rest)" if plan.normalized else "rad/s"
    out: dict[str, tuple[str, str, object, dict]] = {
        "unstable": ("speed", "i1", -1, {"description": "1 unstable, 0 stable, -1 not computed yet"}),
        "growth_rate": ("speed", "f8", np.nan, {
            "units": "1/s", "long_name": "max Re(lambda)" if plan.method == "eigen" else "ln(rho) / T",
            "description": "NaN where the inertia count decided without eigenvalues (undamped gyroscopic)"
            if plan.method == "eigen" else "largest real part of the Floquet exponents"}),
        "omega1": ("point", "f8", np.nan, {"units": "rad/s", "long_name": "first natural frequency at rest"}),
        "natural_frequencies": ("mode", "f8", np.nan, {"units": "rad/s", "long_name":
                                                       f"the first {MODES} natural frequencies at rest"}),
    }
    if plan.method == "floquet":
        out["spectral_radius"] = ("speed", "f8", np.nan, {"long_name": "max |mu| (Floquet multipliers)"})
        out["steps"] = ("speed", "i4", 0, {"long_name": "Magnus steps per period"})
    if plan.what == "onset":
        out["onset_speed"] = ("point", "f8", np.nan, {
            "units": sp_units, "long_name": "first unstable speed",
            "description": "the first speed of the range where the rotor is unstable, refined by Brent's method "
                           f"to {ONSET_RTOL[plan.method]:g} relative; the lower end if unstable there; "
                           "NaN if stable over the whole range"})
    for key, dist in plan.space.sample:
        out[key] = ("point", "f8", np.nan, {"long_name": f"sampled value of {key}", "distribution": dist.text})
    return out


def build_point(plan: Plan, values: dict[str, float]):
    """The rotor of one point: the case with each key set to its value (the checks of ``load_case``)."""
    raw = plan.raw
    for key, value in values.items():
        sampled = any(key == k for k, _ in plan.space.sample)
        raw = apply_override(raw, key_value(key, value), "--sample" if sampled else "--vary")
    try:
        return build_rotor(validate(raw, plan.label), plan.label)
    except ValueError as exc:
        at = ", ".join(f"{k}={v:.6g}" for k, v in values.items())
        raise type(exc)(f"{exc} (at the sweep point {at})") from None


def _onset(plan: Plan, rotor, unstable: np.ndarray, omega1: float) -> float:
    """First unstable speed of a row: Brent between the last stable and the first unstable grid speed."""
    bad = np.flatnonzero(unstable)
    if bad.size == 0:
        return float("nan")
    j = int(bad[0])
    if j == 0:
        return float(plan.speeds[0])
    scale = omega1 if plan.normalized else 1.0
    if plan.method == "floquet":
        rho = rho_indicator(multipliers_of(prepare(rotor), accuracy=CHART_ACCURACY))  # the row's accuracy

        def ind(x):
            return rho(x * scale)
    else:  # the boundary unstable_intervals finds (the crossing mode's own zero, where it is clean)
        sys = time_invariant_equations(rotor, plan.speeds * scale, "sweep")
        lo, hi = float(plan.speeds[j - 1]) * scale, float(plan.speeds[j]) * scale
        return float(instability_boundary(sys, lo, hi, ONSET_RTOL[plan.method])) / scale
    return float(boundary(ind, float(plan.speeds[j - 1]), float(plan.speeds[j]), ONSET_RTOL[plan.method]))


def point_row(plan: Plan, rotor) -> dict[str, np.ndarray | float]:
    """One point's values over the speeds: today's chart of this one rotor."""
    speeds = plan.speeds
    row: dict[str, np.ndarray | float] = {}
    # the eigenvalue row by the inertia path: one row gains nothing from boundaries, and it keeps the growth rate
    # of damped rotors
    # a Floquet row unrefined: a point keeps the values on its speeds only, none of a refined scan (the refinement
    # was 95 % of a sweep's time and changed no stored value)
    method = FloquetMethod(resolution=None) if plan.method == "floquet" else EigenMethod(chart_cells="inertia")
    ch = chart(lambda _: rotor, "point", [0.0], speeds, method, normalized=plan.normalized)
    if isinstance(ch, FloquetChartResult):
        assert ch.spectral_radius is not None and ch.steps is not None
        row.update(spectral_radius=ch.spectral_radius[0], steps=ch.steps[0])
    row["unstable"] = ch.unstable[0]
    row["growth_rate"] = ch.growth[0] if ch.growth is not None else np.full(speeds.size, np.nan)
    row["omega1"] = float(ch.omega1[0])
    wn = np.full(MODES, np.nan)
    w = ch.natural_frequencies[0][:MODES]
    wn[: w.size] = w
    row["natural_frequencies"] = wn
    if plan.what == "onset":
        row["onset_speed"] = _onset(plan, rotor, ch.unstable[0], float(ch.omega1[0]))
    return row


def compute_chunk(plan: Plan, k: int) -> dict[str, np.ndarray]:
    """Every variable of chunk ``k``, in the chunk's block shape (point dimensions first)."""
    space = plan.space
    slices = space.chunk_slices(k)
    shape = tuple(s.stop - s.start for s in slices)
    extra = {"speed": (plan.speeds.size,), "point": (), "mode": (MODES,)}
    out = {name: np.full(shape + extra[kind], fill, dtype=dtype)
           for name, (kind, dtype, fill, _) in variables(plan).items()}
    for local in np.ndindex(*shape):
        index = tuple(s.start + i for s, i in zip(slices, local))
        values = space.point_values(index)
        rotor = build_point(plan, values)
        try:
            row = point_row(plan, rotor)
        except ValueError as exc:  # e.g. eigenvalues asked of a point whose equations are periodic
            at = ", ".join(f"{k}={v:.6g}" for k, v in values.items())
            raise type(exc)(f"{str(exc).splitlines()[0]} (at the sweep point {at}; --method)") from None
        for name, x in row.items():
            out[name][local] = x
        for key, _ in space.sample:
            out[key][local] = values[key]
    return out
