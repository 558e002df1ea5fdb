"""Nonlinear periodic orbits: harmonic balance with alternating frequency-time evaluation, arclength
continuation over speed, and the Floquet stability of each orbit.

At a constant speed the rotating-frame equations with stator contacts (Eq. 2.77 with ``alpha = 0``, and
:mod:`anisorotor.model.contacts`), written as the time integration has them (premultiplied by ``M^-1``,
:func:`anisorotor.timedomain.simulate.compile_model`),

    q'' + D q' + C q = p(phi) + a(q, q', Omega),   D = D0 + Omega D1,  C = K0 + Omega K1 + Omega^2 K2,
    p(phi) = Omega^2 f2 + Omega f1 + g_c cos phi + g_s sin phi,

with ``a`` the contact forces, have periodic orbits ``q(phi) = A_0 + sum_k (A_k cos k phi + B_k sin k phi)``,
``phi = Omega t``, ``k = 1..H``.  Harmonic balance asks the residual's first ``2H + 1`` Fourier coefficients to
vanish: the linear part harmonic by harmonic,

    [C - k^2 Omega^2,  k Omega D; -k Omega D,  C - k^2 Omega^2] (A_k, B_k) = (p_k^c, p_k^s) + (a_k^c, a_k^s),

and the contact forces by alternating frequency and time (AFT): the orbit at ``N`` phases, the compiled
kernel's force law there (:func:`anisorotor.numerics.time_kernels._contacts`, the law the time integration
uses), its Fourier coefficients back.  Newton's method solves it with the exact Jacobian of the linear part and
the AFT of the force law's local derivatives (finite differences of the law at each phase).

Arclength continuation (pseudo-arclength, the tangent of ``R(X, Omega) = 0`` as predictor) follows a branch
through its folds, where the speed turns back: the response curve of a rub, with its jumps.  The stability
of each orbit is Floquet's: the monodromy of the variational equation ``y' = A(t) y`` over one revolution
(RK4 on the orbit, the contacts' Jacobian at each stage), its multipliers against the unit circle.

The linear part must not vary with the phase (a time-invariant rotating frame: no anisotropic bearings, no
breathing crack); such rotors are refused.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from anisorotor.numerics import time_kernels as K
from anisorotor.numerics.scanning import RHO_TOL
from anisorotor.plotting.time_domain import plot_orbit_branch
from anisorotor.timedomain.simulate import compile_model

__all__ = ["periodic_orbit", "orbit_branch", "PeriodicOrbit", "OrbitBranch", "HARMONICS"]

#: default harmonics of the orbit (of phi, 1..H) and of the tolerance of Newton's method on the residual,
#: relative to the loads
HARMONICS = 12
TOLERANCE = 1e-10
#: relative step of the finite differences of the force law at each phase
_FD = 1e-7


@dataclass
class PeriodicOrbit:
    """A periodic orbit at one speed: the rotating-frame coefficients ``coefficients`` (2H + 1, n) of
    ``const, cos phi, sin phi, cos 2 phi, ...``, the coordinates' ``dofs``, the Floquet ``multipliers`` and
    whether it is ``stable`` (every multiplier inside the unit circle, the orbit's own neutral one aside:
    none here, the system being forced), and the residual's norm relative to the loads.
    """

    speed: float
    coefficients: np.ndarray
    dofs: list
    harmonics: int
    multipliers: np.ndarray | None = None
    residual: float = 0.0
    disk_nodes: list = field(default_factory=list)

    @property
    def stable(self) -> bool | None:
        """Every multiplier within the unit circle (to the Floquet scans' tolerance ``RHO_TOL``)."""
        if self.multipliers is None:
            return None
        return bool(np.max(np.abs(self.multipliers), initial=0.0) <= 1.0 + RHO_TOL)

    def at(self, phases) -> np.ndarray:
        """``q`` (len(phases), n) at the phases ``phi`` (rad)."""
        return _basis(np.atleast_1d(np.asarray(phases, float)), self.harmonics) @ self.coefficients

    def radial(self, node: int, samples: int = 512) -> np.ndarray:
        """The radial displacement ``sqrt(zeta^2 + eta^2)`` of ``node`` over one revolution (``samples`` phases)."""
        q = self.at(np.arange(samples) * 2 * np.pi / samples)
        return np.hypot(q[:, self.dofs.index((node, "zeta"))], q[:, self.dofs.index((node, "eta"))])

    def to_dict(self) -> dict:
        """Plain data: speed, stability, the largest multiplier, each disk's largest radial amplitude."""
        return {"speed": self.speed, "harmonics": self.harmonics, "stable": self.stable,
                "largest_multiplier": (float(np.max(np.abs(self.multipliers))) if self.multipliers is not None
                                       else None), "residual": self.residual,
                "peak_amplitude": {int(d): float(self.radial(d).max()) for d in self.disk_nodes}}


@dataclass
class OrbitBranch:
    """A branch of periodic orbits over speed, in the order of the continuation (the speed may turn back at a
    fold): each orbit's speed, its disks' largest radial amplitude ``peak`` (points, disks), its largest
    multiplier's modulus and stability, and the ``folds`` (indices where the speed turns).
    """

    orbits: list
    disk_nodes: list
    folds: list

    @property
    def speeds(self) -> np.ndarray:
        return np.array([o.speed for o in self.orbits])

    @property
    def peak(self) -> np.ndarray:
        return np.array([[o.radial(d).max() for d in self.disk_nodes] for o in self.orbits])

    @property
    def stable(self) -> np.ndarray:
        return np.array([bool(o.stable) for o in self.orbits])

    @property
    def largest_multiplier(self) -> np.ndarray:
        return np.array([float(np.max(np.abs(o.multipliers))) for o in self.orbits])

    def to_dict(self) -> dict:
        """Plain data: speeds, peaks per disk, stability, the folds' speeds."""
        return {"speeds": self.speeds.tolist(), "disk_nodes": list(self.disk_nodes),
                "peak_amplitude": self.peak.tolist(), "stable": self.stable.tolist(),
                "largest_multiplier": self.largest_multiplier.tolist(),
                "folds": [{"index": int(i), "speed": float(self.orbits[i].speed)} for i in self.folds]}

    def to_xarray(self):
        """Dataset over ``point`` (the continuation's order) and ``disk``."""
        import xarray as xr

        return xr.Dataset(
            {"speed": (("point",), self.speeds, {"units": "rad/s"}),
             "peak_amplitude": (("point", "disk"), self.peak, {"units": "m"}),
             "stable": (("point",), self.stable),
             "largest_multiplier": (("point",), self.largest_multiplier)},
            coords={"point": np.arange(len(self.orbits)), "disk": ("disk", np.array(self.disk_nodes))},
            attrs={"folds": np.array(self.folds, dtype=int), "harmonics": self.orbits[0].harmonics})

    def plot(self, ax=None, disk: int = 0, **kw):
        """Peak amplitude against speed, stable orbits solid, unstable dashed, folds marked
        (:func:`~anisorotor.plotting.time_domain.plot_orbit_branch`); returns the Figure.
        """
        return plot_orbit_branch(self, ax, disk=disk, **kw)


# ------------------------------------------------------------------ the balance
def _basis(phases: np.ndarray, h: int) -> np.ndarray:
    """(len(phases), 2h + 1): 1, cos phi, sin phi, cos 2 phi, sin 2 phi, ..."""
    out = np.empty((phases.size, 2 * h + 1))
    out[:, 0] = 1.0
    for k in range(1, h + 1):
        out[:, 2 * k - 1] = np.cos(k * phases)
        out[:, 2 * k] = np.sin(k * phases)
    return out


def _dbasis(phases: np.ndarray, h: int) -> np.ndarray:
    """d/dphi of :func:`_basis`."""
    out = np.zeros((phases.size, 2 * h + 1))
    for k in range(1, h + 1):
        out[:, 2 * k - 1] = -k * np.sin(k * phases)
        out[:, 2 * k] = k * np.cos(k * phases)
    return out


class _Balance:
    """The harmonic-balance residual ``R(X, Omega)`` and its Jacobian for a packed rotor."""

    def __init__(self, comp, h: int, samples: int):
        if comp.H:
            raise ValueError("periodic_orbit: the rotor's equations vary with the phase (anisotropic bearings or a "
                             "breathing crack); the harmonic balance of orbits takes a time-invariant rotating frame")
        self.comp, self.h, self.n = comp, h, comp.n
        self.samples = samples
        self.phases = np.arange(samples) * 2 * np.pi / samples
        self.b = _basis(self.phases, h)
        self.db = _dbasis(self.phases, h)
        # the Fourier coefficients of samples: (2h + 1, N), mean and 2/N projections
        self.proj = self.b.T * (2.0 / samples)
        self.proj[0] /= 2.0
        self.touch = sorted({int(i) for c in comp.cont for i in c[:2]})  # the contacts' coordinates

    def matrices(self, w: float):
        m = self.comp.mats
        return m[0] + w * m[3], m[1] + w * m[2] + w * w * m[4]

    def loads(self, w: float) -> np.ndarray:
        v = self.comp.vecs
        p = np.zeros((2 * self.h + 1, self.n))
        p[0] = w * w * v[0] + w * v[2]
        if self.h:
            p[1], p[2] = v[3], v[4]  # gravity turns with phi in the rotating frame
        return p

    def linear(self, w: float) -> np.ndarray:
        """The residual's linear part as a matrix on X (the coefficients, (2h + 1) n, by harmonic)."""
        d, c = self.matrices(w)
        n, h = self.n, self.h
        big = np.zeros(((2 * h + 1) * n, (2 * h + 1) * n))
        big[:n, :n] = c
        for k in range(1, h + 1):
            i, j = (2 * k - 1) * n, 2 * k * n
            diag = c - (k * w) ** 2 * np.eye(n)
            big[i:i + n, i:i + n] = diag
            big[j:j + n, j:j + n] = diag
            big[i:i + n, j:j + n] = k * w * d
            big[j:j + n, i:i + n] = -k * w * d
        return big

    def states(self, x: np.ndarray, w: float):
        coef = x.reshape(2 * self.h + 1, self.n)
        return self.b @ coef, w * (self.db @ coef)

    def contact_forces(self, q, v, w, derivatives: bool = False):
        """``a`` at each phase (N, n) and, with ``derivatives``, its Jacobians on ``q`` and ``q'`` at the
        contacts' coordinates: (N, n, len(touch)) each.
        """
        comp, n = self.comp, self.n
        out = np.zeros((len(q), n))
        jq = np.zeros((len(q), n, len(self.touch))) if derivatives else None
        jv = np.zeros_like(jq) if derivatives else None
        if not len(comp.cont):
            return out, jq, jv
        y = np.zeros(2 * n + 2)
        acc = np.empty(n)
        y[2 * n + 1] = w
        size = max(float(np.max(np.abs(q))), float(np.max(np.abs(v))) / max(w, 1e-300), 1e-12)  # m
        for s in range(len(q)):
            y[:n], y[n:2 * n] = q[s], v[s]
            K._contacts(y, n, comp.cont, comp.cmin, w, acc)
            out[s] = acc
            if jq is not None and jv is not None:  # the derivatives asked for
                for col, i in enumerate(self.touch):
                    for part, jac in ((0, jq), (n, jv)):
                        step = _FD * size * (w if part else 1.0)  # a displacement's, or a velocity's at Omega
                        keep = y[part + i]
                        y[part + i] = keep + step
                        K._contacts(y, n, comp.cont, comp.cmin, w, acc)
                        jac[s, :, col] = (acc - out[s]) / step
                        y[part + i] = keep
        return out, jq, jv

    def residual(self, x: np.ndarray, w: float, jacobian: bool = False):
        q, v = self.states(x, w)
        a, jq, jv = self.contact_forces(q, v, w, jacobian)
        lin = self.linear(w)
        r = lin @ x - (self.loads(w) + self.proj @ a).ravel()
        if not jacobian:
            return r, None
        # d a_s / dX = Jq_s (touch columns) x b_s + Jv_s x (w db_s), projected
        n, m = self.n, 2 * self.h + 1
        jac = lin.copy()
        for col, i in enumerate(self.touch):
            # (m_out, n_out, m_in) of the contact coordinate i
            part = np.einsum("ms,sa,sk->mak", self.proj, jq[:, :, col], self.b) + \
                w * np.einsum("ms,sa,sk->mak", self.proj, jv[:, :, col], self.db)
            jac[:, i::n] -= part.reshape(m * n, m)
        return r, jac

    def scale(self, w: float) -> float:
        """The size of the loads the residual is measured against."""
        return max(float(np.max(np.abs(self.loads(w)))), 1e-300)


def _newton(bal: _Balance, x: np.ndarray, w: float, tol: float, iterations: int = 40):
    """Solve ``R(X, w) = 0`` from ``x``; returns ``(x, relative residual, iterations)``."""
    scale = bal.scale(w)
    r, jac = bal.residual(x, w, True)
    for it in range(iterations):
        err = float(np.max(np.abs(r))) / scale
        if err < tol:
            return x, err, it
        dx = np.linalg.solve(jac, -r)
        t = 1.0
        while True:  # a step that makes the residual smaller (or a tiny one)
            r_new, jac_new = bal.residual(x + t * dx, w, True)
            if np.max(np.abs(r_new)) < np.max(np.abs(r)) or t < 1e-4:
                break
            t *= 0.5
        x, r, jac = x + t * dx, r_new, jac_new
    return x, float(np.max(np.abs(r))) / scale, iterations


# ------------------------------------------------------------------ stability
def _multipliers(bal: _Balance, x: np.ndarray, w: float, steps: int | None = None) -> np.ndarray:
    """Floquet multipliers of the orbit: RK4 on ``Y' = A(phi) Y / w`` over one revolution of ``phi`` in
    ``steps`` steps (default 8 per phase of the balance), ``A`` the linearization on the orbit.
    """
    n = bal.n
    d, c = bal.matrices(w)
    steps = steps or 8 * bal.samples
    hstep = 2 * np.pi / steps
    phases = np.arange(2 * steps + 1) * (0.5 * hstep)  # every RK4 stage's phase
    coef = x.reshape(2 * bal.h + 1, n)
    q, v = _basis(phases, bal.h) @ coef, w * (_dbasis(phases, bal.h) @ coef)
    _, jq, jv = bal.contact_forces(q, v, w, True)
    assert jq is not None and jv is not None
    a = np.zeros((phases.size, 2 * n, 2 * n))
    a[:, :n, n:] = np.eye(n)
    a[:, n:, :n] = -c
    a[:, n:, n:] = -d
    a[:, n:, bal.touch] += jq
    a[:, n:, [n + i for i in bal.touch]] += jv
    a /= w  # d/dphi = (1 / Omega) d/dt
    y = np.eye(2 * n)
    for k in range(steps):
        a0, am, a1 = a[2 * k], a[2 * k + 1], a[2 * k + 2]
        k1 = a0 @ y
        k2 = am @ (y + 0.5 * hstep * k1)
        k3 = am @ (y + 0.5 * hstep * k2)
        k4 = a1 @ (y + hstep * k3)
        y = y + hstep / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return np.linalg.eigvals(y)


# ------------------------------------------------------------------ entry points
def _packed(model):
    comp = compile_model(model)
    if not len(comp.cont):
        raise ValueError("periodic_orbit: the rotor has no stator contacts ([[contacts]]): its steady state is "
                         "linear, anisorotor.analysis.response.steady_state")
    if len(comp.jour):  # packed without their films: the balance would leave the bearings out
        raise ValueError("bearings: the harmonic balance of orbits does not take journal bearings' film forces; "
                         "simulate such a rotor in time")
    return comp


def _check(harmonics, samples):
    if int(harmonics) != harmonics or not 1 <= harmonics <= 256:
        raise ValueError(f"harmonics: a whole number from 1 to 256, got {harmonics!r}")
    samples = samples or max(64, 8 * int(harmonics))
    if samples < 4 * harmonics + 2:
        raise ValueError(f"samples: at least 4 harmonics + 2 = {4 * harmonics + 2} phases, got {samples}")
    return int(harmonics), int(samples)


def periodic_orbit(model, speed: float, harmonics: int = HARMONICS, samples: int | None = None,
                   start: PeriodicOrbit | None = None, stability: bool = True,
                   tolerance: float = TOLERANCE) -> PeriodicOrbit:
    """The periodic orbit of a rotor with stator contacts at a constant ``speed`` (rad/s), by harmonic balance
    with ``harmonics`` harmonics of the speed and the contact forces at ``samples`` phases (default
    ``max(64, 8 H)``); Newton's method from ``start`` (default: the linear orbit, the contacts' forces left
    out), to a residual of ``tolerance`` of the loads; its Floquet multipliers unless ``stability`` is False.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> rig = load_case("test-rig-contact")
    >>> orbit = periodic_orbit(rig, 100.0, harmonics=4)  # far below the band: no contact
    >>> orbit.stable, round(orbit.residual, 12)
    (True, 0.0)
    """
    h, samples = _check(harmonics, samples)
    if not (np.isfinite(speed) and speed > 0):
        raise ValueError(f"speed: must be a positive speed in rad/s, got {speed}")
    comp = _packed(model)
    bal = _Balance(comp, h, samples)
    if start is not None:
        x = _resampled(start, h).ravel()
    else:
        x = np.linalg.solve(bal.linear(speed), bal.loads(speed).ravel())
    x, err, _ = _newton(bal, x, float(speed), tolerance)
    if not err < max(1e3 * tolerance, 1e-8):
        raise ValueError(f"speed: harmonic balance did not converge at {speed:g} rad/s (residual {err:.2e} of the "
                         "loads); start from a nearby orbit (orbit_branch) or take more harmonics")
    mult = _multipliers(bal, x, float(speed)) if stability else None
    return PeriodicOrbit(float(speed), x.reshape(2 * h + 1, bal.n), list(comp.system.dofs), h, mult, err,
                         list(comp.disk_nodes))


def _resampled(orbit: PeriodicOrbit, h: int) -> np.ndarray:
    out = np.zeros((2 * h + 1, orbit.coefficients.shape[1]))
    m = min(out.shape[0], orbit.coefficients.shape[0])
    out[:m] = orbit.coefficients[:m]
    return out


def orbit_branch(model, lo: float, hi: float, harmonics: int = HARMONICS, samples: int | None = None,
                 step: float | None = None, max_step: float = 0.1, max_points: int = 400,
                 tolerance: float = TOLERANCE, progress=None) -> OrbitBranch:
    """The branch of periodic orbits from speed ``lo`` towards ``hi`` (rad/s) by pseudo-arclength continuation,
    through its folds: each orbit by harmonic balance (:func:`periodic_orbit`'s), its Floquet stability, and
    the points where the speed turns (``folds``), until the speed passes ``hi`` (or falls below ``lo / 2``, or
    ``max_points`` orbits).  ``step``: the first arclength step, in the scaled variables
    (speed over ``lo``, coefficients over the smallest clearance), adapted to Newton's iterations up to
    ``max_step``.  ``progress``: called as ``progress(done, 1000)`` with the share of the speed range
    passed (it goes back at a fold), then the orbits' stability as the rest.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> b = orbit_branch(load_case("test-rig-contact"), 100.0, 110.0, harmonics=2, step=0.05)
    >>> bool(b.stable.all()), b.folds, round(float(b.speeds[-1]), 6) >= 110.0
    (True, [], True)
    """
    h, samples = _check(harmonics, samples)
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise ValueError(f"--from/--to: need 0 < lo < hi, got {lo} and {hi}")
    if int(max_points) != max_points or max_points < 2:
        raise ValueError(f"max_points: at least 2, got {max_points!r}")
    comp = _packed(model)
    bal = _Balance(comp, h, samples)
    first = periodic_orbit(model, lo, h, samples, stability=False, tolerance=tolerance)
    xs = float(np.min(comp.cont[:, 2]))  # scales: the coefficients by the smallest clearance, the speed by lo
    ws = float(lo)
    z = np.concatenate([first.coefficients.ravel() / xs, [lo / ws]])
    ds = 0.02 if step is None else float(step)
    tangent = np.zeros_like(z)
    tangent[-1] = 1.0
    orbits = [first]
    before = None  # the point before z
    while len(orbits) < max_points and 0.5 * lo < z[-1] * ws < hi:
        tangent = _tangent(bal, z, xs, ws, tangent)
        for _ in range(30):
            found = _corrector(bal, z + ds * tangent, tangent, xs, ws, tolerance)
            if found is not None and before is not None and \
                    np.linalg.norm(found[0] - before) < np.linalg.norm(z - before):
                # back towards the point before: past a corner of the branch (a contact closing or opening, where
                # the tangent turns by more than a right angle), the other way on is the branch's
                tangent = -tangent
                found = _corrector(bal, z + ds * tangent, tangent, xs, ws, tolerance)
            if found is not None and np.linalg.norm(found[0] - z) <= 2.0 * ds:  # not a far part of the branch
                break
            ds *= 0.5
        else:
            raise ValueError(f"orbit_branch: the continuation stalled at {z[-1] * ws:g} rad/s")
        before, z = z, found[0]
        ds = min(ds * (1.5 if found[1] <= 3 else 1.0 if found[1] <= 6 else 0.6), max_step)
        w = float(z[-1] * ws)
        x = z[:-1] * xs
        err = float(np.max(np.abs(bal.residual(x, w)[0]))) / bal.scale(w)
        orbits.append(PeriodicOrbit(w, x.reshape(2 * h + 1, bal.n), list(comp.system.dofs), h, None, err,
                                    list(comp.disk_nodes)))
        if progress is not None:
            progress(int(800 * min(max((w - lo) / (hi - lo), 0.0), 1.0)), 1000)
    for k, o in enumerate(orbits):
        o.multipliers = _multipliers(bal, o.coefficients.ravel(), o.speed)
        if progress is not None:
            progress(800 + (200 * (k + 1)) // len(orbits), 1000)
    speeds = np.array([o.speed for o in orbits])
    dw = np.sign(np.diff(speeds))
    folds = [int(i) + 1 for i in np.flatnonzero(dw[1:] * dw[:-1] < 0)]
    return OrbitBranch(orbits, list(comp.disk_nodes), folds)


def _scaled_jacobian(bal, z, xs, ws):
    """``[dR/dx, dR/dw]`` of the residual scaled by the loads, in the scaled variables."""
    x, w = z[:-1] * xs, float(z[-1] * ws)
    scale = bal.scale(w)
    r, jac = bal.residual(x, w, True)
    dw = 1e-7 * w
    r2, _ = bal.residual(x, w + dw)
    return r / scale, np.column_stack([jac * xs / scale, (r2 - r) / dw * ws / scale])


def _tangent(bal, z, xs, ws, previous):
    """The unit tangent of the branch at ``z``, pointing the way ``previous`` did."""
    _, jz = _scaled_jacobian(bal, z, xs, ws)
    t = np.linalg.solve(np.vstack([jz, previous]), np.r_[np.zeros(jz.shape[0]), 1.0])
    t /= np.linalg.norm(t)
    return t if t @ previous >= 0 else -t


def _corrector(bal, z, tangent, xs, ws, tol, iterations: int = 12):
    """Newton on ``R = 0`` and ``tangent . (z - z_pred) = 0``; ``(z, iterations)`` or None."""
    pred = z.copy()
    for it in range(iterations):
        r, jz = _scaled_jacobian(bal, z, xs, ws)
        if np.max(np.abs(r)) < tol:
            return z, it
        dz = np.linalg.solve(np.vstack([jz, tangent]), -np.r_[r, tangent @ (z - pred)])
        z = z + dz
        if not np.all(np.isfinite(z)) or z[-1] <= 0:
            return None
    return None
