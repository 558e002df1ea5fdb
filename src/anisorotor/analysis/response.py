"""The periodic steady state: unbalance and gravity on a periodic rotor, by harmonic balance.

At a constant speed the rotating-frame equations (Eq. 2.77 with ``alpha = 0``)

    M q'' + (D0 + Omega D1) q' + (K0 + Omega K1 + Omega^2 K2) q = Omega^2 f2 + Omega f1 + g_c cos phi + g_s sin phi

have coefficients periodic in ``phi = Omega t`` with period ``pi`` (their Fourier
series in ``e^(2 i k phi)``, ``k = -B..B``, from :class:`anisorotor.analysis.hill.HillSystem`; period
``2 pi`` and ``e^(i k phi)`` with a breathing crack, read ``m - k`` for ``m - 2k`` below),
and loads of harmonics 0 (unbalance) and ``+-1`` (gravity) of ``phi``.  A stable
rotor settles into ``q = sum_m Q_m e^(i m phi)``, ``m = -H..H``; balancing each
harmonic,

    sum_k [ -((m - 2k) Omega)^2 M_k + i (m - 2k) Omega D_k + C_k ] Q_(m-2k) = F_m,
    F_0 = Omega^2 f2 + Omega f1,   F_(+-1) = (g_c -+ i g_s) / 2,

one sparse linear system (even ``m`` carry the unbalance, odd ``m`` gravity).  With
``B = 0`` (a time-invariant rotor) only ``m = 0, +-1`` remain: the equations of
:func:`anisorotor.timedomain.simulate.harmonic_response`, today's harmonic response.  ``H``
doubles from :data:`H_START` until the disk coefficients change by less than
``rtol`` of the largest (``convergence`` of the result).  The fixed-frame
harmonics follow from Eq. 2.4 (:func:`anisorotor.equations.frames.fixed_frame_harmonics`):
a 1x forward whirl from the unbalance, a static sag and a 2x from gravity on an
asymmetric shaft, and 3x, 4x, ... from the bearings' anisotropy.

Each speed is checked first (the eigenvalues where a frame is time-invariant, else
Floquet multipliers, :mod:`anisorotor.analysis.floquet`, or Hill's method where the
monodromy's phase grid would be too large): at an unstable speed no steady state
exists and none is given (NaN, ``stable`` false).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from anisorotor.equations import LinearSystem, as_equations
from anisorotor.equations.frames import fixed_frame_harmonics
from anisorotor.analysis.hill import HillSystem, hill
from anisorotor.numerics.scanning import RHO_TOL, outside_unit_circle
from anisorotor.timedomain.simulate import harmonic_table, one_sided
from anisorotor.analysis.eigen_stability import growth_rate
from anisorotor.analysis.floquet import prepare
from anisorotor.equations import equations, time_invariant_frame
from anisorotor.plotting.time_domain import plot_steady_state
from anisorotor.reduction.growth import growth_basis, reduces

__all__ = ["steady_state", "SteadyStateResult", "H_START", "harmonic_balance"]

#: first truncation (harmonics of phi, -H..H)
H_START = 4
_H_MAX = 256
_PEAK_POINTS = 2048


def _loads(forces, speed, n, h, gravity, unbalance):
    rhs = np.zeros((2 * h + 1, n), complex)
    if unbalance:
        rhs[h] = speed**2 * forces["f2"] + speed * forces["f1"]
    if gravity and h >= 1:
        rhs[h + 1] = 0.5 * (forces["g_c"] - 1j * forces["g_s"])
        rhs[h - 1] = np.conj(rhs[h + 1])
    return rhs


def harmonic_balance(hs, forces: dict, speed: float, harmonics: int, gravity: bool = True,
                     unbalance: bool = True) -> np.ndarray:
    """Rotating-frame coefficients ``Q`` (2H + 1, n) of ``e^(i m phi)``, ``m = -H..H`` (module notes); ``hs`` a
    :class:`~anisorotor.analysis.hill.HillSystem`: sparse blocks where its harmonics are exact (``hs.sparse``), else
    dense.
    """
    import scipy.sparse as sp
    import scipy.sparse.linalg as sla

    n, h = hs.n, int(harmonics)
    rhs = _loads(forces, speed, n, h, gravity, unbalance).ravel()
    if hs.sparse is not None:
        return np.asarray(sla.spsolve(hs.sparse.balance(speed, h), rhs)).reshape(2 * h + 1, n)
    m_k, d_k, c_k = hs.blocks(speed)
    b, size = hs.bandwidth, 2 * h + 1
    rows, cols, vals = [], [], []
    for m in range(-h, h + 1):
        for k in range(-b, b + 1):
            mp = m - hs.order * k
            if -h <= mp <= h:
                w = mp * speed
                rows.append(m + h)
                cols.append(mp + h)
                vals.append(-(w * w) * m_k[k + b] + 1j * w * d_k[k + b] + c_k[k + b])
    order = np.lexsort((cols, rows))
    a = sp.bsr_matrix((np.array(vals)[order], np.array(cols)[order],
                       np.r_[0, np.cumsum(np.bincount(np.array(rows), minlength=size))]),
                      shape=(n * size, n * size)).tocsc()
    q = sla.spsolve(a, rhs) if n * size > 1500 else np.linalg.solve(a.toarray(), rhs)
    return np.asarray(q).reshape(size, n)


def _disk_rows(eq, nodes):
    """Rows of the map from the coordinates to each disk's ``zeta, eta`` (constant: the disks carry mass)."""
    if isinstance(eq, LinearSystem):  # one expansion for every phase (none: the coordinates themselves)
        full, e = eq.all_dofs or eq.dofs, eq.expand
        return np.array([[e[full.index((node, name))] if e is not None else
                          np.eye(1, eq.n, full.index((node, name)))[0] for name in ("zeta", "eta")]
                         for node in nodes])
    pm = eq.at_phase(np.array([0.0, 0.4, 1.1]))
    rows = []
    for node in nodes:
        pair = []
        for name in ("zeta", "eta"):
            i = pm.all_dofs.index((node, name))
            e = pm.expand[:, i, :]
            if not np.allclose(e, e[0], rtol=0, atol=1e-12 * max(1.0, float(np.abs(e).max()))):
                raise NotImplementedError(f"steady_state: the disk at node {node} is condensed phase by phase")
            pair.append(e[0])
        rows.append(pair)
    return np.array(rows)  # (D, 2, n)


def _stability(model, eq, speeds, tol, reduce):
    """Spectral radius of the multipliers at each speed, the basis size (0: not reduced) and its estimate:
    from the eigenvalues where a frame is time-invariant (``rho = exp(max Re(lambda) T)``; above
    :data:`~anisorotor.analysis.floquet.REDUCE_ABOVE` states on the basis of
    :func:`~anisorotor.reduction.growth.growth_basis` unless ``reduce`` is False), else Floquet multipliers
    (accuracy 1e-6: the classification's; above :data:`~anisorotor.analysis.floquet.REDUCE_ABOVE` states on a modal
    basis sized to it unless ``reduce`` is False), else Hill's method where the monodromy's phase grid would
    be too large.
    """
    none = np.zeros(speeds.size, dtype=int), np.full(speeds.size, np.nan)
    frame = time_invariant_frame(model)
    if frame is not None:
        ti = equations(model, frame)
        if not reduces(ti, reduce):
            g, _ = growth_rate(ti, speeds)
            return (np.exp(g * eq.phase_period / speeds), *none)
        red = growth_basis(ti, speeds)
        g, est = red.checked(speeds, red.growth)  # the estimate of max Re(lambda) turned into one of rho
        rho = np.exp(g * eq.phase_period / speeds)
        return rho, np.full(speeds.size, red.basis), rho * np.expm1(est * eq.phase_period / speeds)
    try:
        res = prepare(eq, reduce=reduce).multipliers(speeds, accuracy=1e-6)
        return res.spectral_radius, res.basis.astype(int), np.where(res.basis > 0, res.reduction_estimate, np.nan)
    except ValueError:
        hs = HillSystem(eq)
        return (np.array([hill(hs, float(w), tol=tol).spectral_radius for w in speeds]), *none)


@dataclass
class SteadyStateResult:
    """The periodic steady state over speeds.

    Attributes
    ----------
    speeds : ndarray (S,)
        rad/s.
    stable : ndarray (S,) of bool
        Not unstable (Floquet); where false the other arrays are NaN: no steady state exists.
    spectral_radius : ndarray (S,)
    nodes : list of int
        The disk nodes.
    z, y : ndarray (S, D, P + 1) complex
        Fixed-frame coefficients of ``e^(i p phi)``, orders ``p = 0..P`` (see
        :func:`~anisorotor.equations.frames.fixed_frame_harmonics`): amplitudes ``2 |c|`` (``|c|`` at order 0),
        phases ``arg c`` with ``z = A cos(p phi + theta)``, ``phi`` the rotation angle.
    peak : ndarray (S, D)
        Largest radial amplitude ``sqrt(z^2 + y^2)`` over a revolution (m).
    harmonics : ndarray (S,) of int
        Truncation ``H`` (harmonics ``-H..H`` of phi in the rotating frame).
    convergence : ndarray (S,)
        Change of the disk coefficients from ``H / 2`` to ``H``, relative to the largest.
    rotating : ndarray (S, D, 2, 2 Hmax + 1) complex
        Rotating-frame coefficients of each disk's ``zeta, eta`` (zero-padded), for the orbits.
    bandwidth : int
        Harmonics of ``2 phi`` in the coefficients (of ``phi`` with a breathing crack; 0: a time-invariant
        rotor).
    basis, reduction_estimate : ndarray (S,)
        The stability check's modal basis (coordinates; 0: not reduced) and the estimate of its spectral
        radius's error: the change from the next smaller basis, and for time-invariant equations also the
        distance to the unreduced equations' nearest eigenvalue (NaN: not reduced).  The harmonic balance
        itself is never reduced: it is one sparse solve of the full equations (module notes).
    """

    speeds: np.ndarray
    stable: np.ndarray
    spectral_radius: np.ndarray
    nodes: list
    z: np.ndarray
    y: np.ndarray
    peak: np.ndarray
    harmonics: np.ndarray
    convergence: np.ndarray
    rotating: np.ndarray
    bandwidth: int
    gravity: bool = True
    unbalance: bool = True
    basis: np.ndarray | None = None
    reduction_estimate: np.ndarray | None = None

    @property
    def orders(self) -> np.ndarray:
        return np.arange(self.z.shape[-1])

    def at(self, s: int) -> dict:
        """Speed ``s`` as ``{"speed", "stable", "disks": [{"node", "peak", "harmonics": [...]}]}``; where the
        stability check was reduced also ``"basis"`` and ``"reduction_estimate"`` (of the spectral radius).
        """
        out = {"speed": float(self.speeds[s]), "stable": bool(self.stable[s]), "disks": []}
        est = self.reduction_estimate
        if self.basis is not None and est is not None and self.basis[s] > 0:
            out.update(basis=int(self.basis[s]), reduction_estimate=float(est[s]))
        if self.stable[s]:
            out["disks"] = [{"node": int(node), "peak": float(self.peak[s, d]),
                             "harmonics": harmonic_table(self.z[s, d], self.y[s, d])}
                            for d, node in enumerate(self.nodes)]
        return out

    def to_dict(self) -> dict:
        """One speed: exactly ``{"speed", "stable", "disks"}``; several:
        ``{"steady_states": [...]}``, one such object per speed.
        """
        if self.speeds.size == 1:
            return self.at(0)
        return {"steady_states": [self.at(s) for s in range(self.speeds.size)]}

    def to_xarray(self):
        import xarray as xr

        az, pz = one_sided(self.z)
        ay, py = one_sided(self.y)
        dims = ("speed", "disk", "order")
        amp = {"units": "m", "long_name": "one-sided amplitude (order 0: static part)"}
        ph = {"units": "rad", "long_name": "phase theta in A cos(p phi + theta), phi the rotation angle"}
        return xr.Dataset(
            {"z_amplitude": (dims, az, amp), "z_phase": (dims, pz, ph),
             "y_amplitude": (dims, ay, amp), "y_phase": (dims, py, ph),
             "peak": (("speed", "disk"), self.peak, {"units": "m", "long_name": "largest radial amplitude"}),
             "stable": ("speed", self.stable.astype(np.int8)),
             "spectral_radius": ("speed", self.spectral_radius),
             "harmonics": ("speed", self.harmonics, {"long_name": "truncation H (rotating frame)"}),
             "convergence": ("speed", self.convergence),
             **({} if self.basis is None else {
                 "basis": ("speed", self.basis, {"long_name": "stability check's modal basis (0: not reduced)"}),
                 "reduction_estimate": ("speed", self.reduction_estimate,
                                        {"long_name": "estimated error of the spectral radius from the reduction"})})},
            coords={"speed": ("speed", self.speeds, {"units": "rad/s"}), "disk": ("disk", np.asarray(self.nodes)),
                    "order": ("order", self.orders)},
            attrs={"bandwidth": self.bandwidth, "gravity": int(self.gravity), "unbalance": int(self.unbalance)})

    def orbit(self, s: int, d: int, points: int = 400):
        """Fixed-frame ``z, y`` of disk ``d`` over one revolution at speed ``s`` (``phi`` from 0 to 2 pi)."""
        phi = np.linspace(0.0, 2 * np.pi, points)
        zeta, eta = self.rotating[s, d]
        h = (zeta.size - 1) // 2
        e = np.exp(1j * np.outer(np.arange(-h, h + 1), phi))
        r = ((zeta + 1j * eta) @ e) * np.exp(1j * phi)  # z + i y = (zeta + i eta) e^(i phi), Eq. 2.4
        return r.real, r.imag

    def plot(self, ax=None, kind: str | None = None, node: int | None = None, orders=None, speed=None, **kw):
        """Bode (amplitude and phase against speed per order), polar (per order) or orbit (at ``speed``) plot
        into ``ax`` or a new figure; returns the Figure and saves nothing.  Default: Bode over a sweep,
        the orbit at one speed.
        """
        kind = kind or ("orbit" if self.speeds.size == 1 else "bode")
        return plot_steady_state(self, ax, kind=kind, node=node, orders=orders, speed=speed, **kw)


def steady_state(model, speeds, orders: int = 3, harmonics: int | None = None, gravity: bool = True,
                 unbalance: bool = True, rtol: float = 1e-10, tol: float = RHO_TOL,
                 progress=None, reduce: bool | None = None) -> SteadyStateResult:
    """The periodic steady state at each of ``speeds`` by harmonic balance (module notes).

    Parameters
    ----------
    model : Rotor
        With disks (their unbalance; the case's gravity).
    speeds : array_like
        rad/s, > 0.
    orders : int
        Fixed-frame orders reported, 0..``orders`` (at least 3 by default).
    harmonics : int, optional
        Truncation ``H`` in the rotating frame; default: doubled from :data:`H_START` to ``rtol``.
    reduce : bool, optional
        The stability check's modal reduction with error control (:func:`anisorotor.analysis.floquet.prepare`, or
        :func:`anisorotor.reduction.growth.growth_basis` where a frame is time-invariant; default: above
        :data:`~anisorotor.analysis.floquet.REDUCE_ABOVE` states); False: the unreduced monodromy or every eigenvalue.
         The
        response is the full equations' in either case.

    Examples
    --------
    The Fig. 2.17 rotor (massless anisotropic bearings, mu_W = 0.3) below its first unstable area: the
    unbalance gives 1x, gravity a sag and 2x, the bearings 3x:

    >>> from anisorotor import load_case
    >>> res = steady_state(load_case("flexible3-mu03"), [60.0])
    >>> d = res.to_dict()
    >>> d["stable"], [h["order"] for h in d["disks"][0]["harmonics"]]
    (True, [0, 1, 2, 3])
    >>> amp = [h["z"][0] for h in d["disks"][0]["harmonics"]]
    >>> all(a > 0 for a in amp), res.bandwidth > 0
    (True, True)
    """
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    if speeds.size == 0 or not (np.all(np.isfinite(speeds)) and np.all(speeds > 0)):
        raise ValueError("speed: the steady state needs finite speeds > 0 rad/s")
    if orders < 0:
        raise ValueError(f"orders: must be >= 0, got {orders}")
    if harmonics is not None and harmonics < 1:
        raise ValueError(f"harmonics: need at least 1, got {harmonics}")
    if reduce is not None and not isinstance(reduce, (bool, np.bool_)):
        raise ValueError(f"reduce: True, False or None (by size), got {reduce!r}")
    if not hasattr(model, "disks"):
        raise TypeError("steady_state: needs a Rotor (its disks carry the unbalance)")
    eq = as_equations(model, "rotating")  # the loads are written in the rotating frame
    nodes = [d.node for d in model.disks]
    if not nodes:
        raise ValueError("disks: the steady state of the disks needs at least one disk")
    try:
        hs = HillSystem(eq)
    except ValueError as err:  # a switching crack: no finite Fourier series for the balance
        reason = str(err).split(": ", 1)[-1].split("): ")[0]
        raise ValueError(f"response: {reason}); the harmonic balance needs a finite Fourier series: use "
                         "simulate (the time integration takes the switch itself)") from None
    forces = eq.forces if isinstance(eq, LinearSystem) else eq.at_phase([0.0]).forces
    rows = _disk_rows(eq, nodes)
    rho, basis, estimate = _stability(model, eq, speeds, tol, reduce)
    stable = ~outside_unit_circle(rho, tol)
    sols = []
    for s, w in enumerate(speeds):
        sols.append(_solve(hs, forces, rows, float(w), harmonics, gravity, unbalance, rtol) if stable[s] else None)
        if progress is not None:
            progress(s + 1, speeds.size)
    res = _assemble(speeds, stable, rho, nodes, sols, orders, hs.bandwidth, gravity, unbalance)
    res.basis, res.reduction_estimate = basis, estimate
    return res


def _solve(hs, forces, rows, speed, harmonics, gravity, unbalance, rtol):
    """Disk coefficients (D, 2, 2H + 1) at one speed, with H and its convergence."""
    def disks(h):
        q = harmonic_balance(hs, forces, speed, h, gravity, unbalance)  # (2H+1, n)
        return np.einsum("dcn,mn->dcm", rows, q)

    if harmonics is not None:
        h = int(harmonics)
        x = disks(h)
        prev = disks(max(1, h // 2)) if h >= 2 else None
    else:
        h, prev = H_START, disks(max(1, H_START // 2))
        while True:
            x = disks(h)
            if _change(x, prev) <= rtol or 2 * h > _H_MAX:
                break
            prev, h = x, 2 * h
    return x, h, (_change(x, prev) if prev is not None else float("nan"))


def _change(x, prev):
    h, hp = (x.shape[-1] - 1) // 2, (prev.shape[-1] - 1) // 2
    big = np.zeros_like(x)
    big[..., h - hp:h + hp + 1] = prev
    scale = max(float(np.abs(x).max()), 1e-300)
    return float(np.abs(x - big).max()) / scale


def _assemble(speeds, stable, rho, nodes, sols, orders, bandwidth, gravity, unbalance):
    S, D, P = speeds.size, len(nodes), orders + 1
    hmax = max((s[1] for s in sols if s is not None), default=1)
    z = np.full((S, D, P), np.nan, complex)
    y = np.full((S, D, P), np.nan, complex)
    peak = np.full((S, D), np.nan)
    rot = np.zeros((S, D, 2, 2 * hmax + 1), complex)
    hs_used = np.zeros(S, dtype=int)
    conv = np.full(S, np.nan)
    phi = np.linspace(0.0, 2 * np.pi, _PEAK_POINTS, endpoint=False)
    for s, sol in enumerate(sols):
        if sol is None:
            continue
        x, h, c = sol
        hs_used[s], conv[s] = h, c
        rot[s, :, :, hmax - h:hmax + h + 1] = x
        z[s], y[s] = fixed_frame_harmonics(x[:, 0], x[:, 1], orders)
        r = (x[:, 0] + 1j * x[:, 1]) @ np.exp(1j * np.outer(np.arange(-h, h + 1), phi))
        peak[s] = np.abs(r).max(axis=1)  # |z + i y| = |zeta + i eta|
    return SteadyStateResult(speeds, stable, rho, list(nodes), z, y, peak, hs_used, conv, rot, bandwidth,
                             gravity, unbalance)
