"""Implicit time integration of a rotor's full sparse equations, with error control (large models,
:func:`anisorotor.timedomain.simulate.simulate` with ``method="newmark"``).

The rotating-frame equations that :func:`~anisorotor.timedomain.simulate.simulate` integrates (Eq. 2.77),

    M q'' + (D0(phi) + Omega D1) q' + (K0(phi) + Omega K1(phi) + Omega^2 K2 + alpha K3) q
        = Omega^2 f2 + alpha f3 + Omega f1 + g_c cos phi + g_s sin phi,

assembled sparse (:func:`~anisorotor.equations.assembly.assemble`, nothing condensed: every coordinate must
carry mass), with the speed and the phase known functions of time (constant speed, or constant acceleration
``Omega = Omega_0 + alpha t``, ``phi = gamma + Omega_0 t + alpha t^2 / 2``), are integrated by Newmark's
average acceleration (the trapezoidal rule: A-stable, second order, no numerical damping), so the step is not
held to the mesh's fastest mode as an explicit integrator's is.  Each step solves

    (4/h^2 M + 2/h D + C) q_{k+1} = f + M (4/h^2 q_k + 4/h v_k + a_k) + D (2/h q_k + v_k)

with ``D, C, f`` at the step's end.  The effective matrix is factored once a step by LAPACK's banded LU
(``gbtrf``) on the coordinates renumbered to a narrow band (reverse Cuthill-McKee where it narrows it), or by
``splu`` where the band stays wide; at constant speed the factors are kept where they repeat (a time-invariant
rotor: one; phase parts whose period is a whole number of steps: one per step of the period).

Error control, a posteriori: the number of steps is doubled from :data:`NEWMARK_START` a revolution (at the
run's top speed) until the disk histories change by at most ``accuracy``, relative to their largest amplitude,
from those of the run with half as many steps (at that run's steps): the measure of
:mod:`~anisorotor.reduction.time_histories`.  For a second-order method the change is about 3 times the finer run's own
error (``e_coarse ~ 4 e_fine``, so ``change ~ 3 e_fine``) and 3/4 of the coarser run's: as an estimate of the
run returned it is conservative by about 3, asymptotically (a switching crack's kinks break the asymptotics).

Examples
--------
>>> from anisorotor import load_case
>>> rotor = load_case("model1", ['model.shaft="distributed"', "material.density=7800"])
>>> fm = FullModel(rotor)
>>> run = newmark_run(fm, Motion(50.0, 0.0, 0.0, 0.05), "static", steps=200, bounds=[1.0])
>>> run.status, run.disks.shape == (201, 2 * len(rotor.disks))
('completed', True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse
from scipy.linalg import lapack
from scipy.sparse.csgraph import reverse_cuthill_mckee
from scipy.sparse.linalg import splu

from anisorotor.equations import phase
from anisorotor.equations.assembly import assemble, disk_damping_terms, scatter

__all__ = ["FullModel", "Motion", "NewmarkRun", "newmark_run", "newmark_controlled", "NEWMARK_START",
           "NEWMARK_MAX_STEPS"]

#: steps per revolution (at the run's top speed) of the error control's first run
NEWMARK_START = 8
#: the most steps one run of the error control may take (the ladder stops there, its estimate reported)
NEWMARK_MAX_STEPS = 2_000_000
#: the most doublings the error control skips at once (where the change measured is far from the accuracy)
MAX_SKIP = 3
#: the band (half-width) up to which the banded LU is used; wider: splu
BAND_MAX = 200
#: the most memory the factors kept at constant speed may take
CACHE_BYTES = 256 * 2**20
_COEFS = ("M", "D0", "D1", "K0", "K1", "K2", "K3")


def _refuse_rotor(rotor, eq) -> None:
    """The one-line refusals of what the full-model route does not integrate as ``simulate`` would."""
    if not getattr(rotor, "disks", None) or not hasattr(rotor, "mesh"):
        raise ValueError("method: newmark needs a rotor with disks (its error control measures their histories), "
                         "not equations; method='rk4'")
    if rotor.options.modes:
        raise ValueError(f"method: newmark integrates the full equations, and the case asks for a modal reduction "
                         f"([model] modes = {rotor.options.modes}); method='rk4'")
    spec = rotor.damping
    if spec.has_internal or spec.external_ratio:
        raise ValueError("method: newmark takes bearing damping and damping.external_coefficient only (internal "
                         "damping and D_a are built on dense modes at rest); method='rk4'")
    massless = int(np.sum(np.abs(eq.mats["M"]).sum(axis=1) == 0))
    if massless:
        raise ValueError(f"method: newmark integrates the full equations and needs mass at every coordinate; "
                         f"{massless} of this rotor's {eq.n} are massless (a massless shaft, bearing housing or "
                         "pedestal), which it does not condense; method='rk4'")
    fixed = [k for base in ("M", "D1", "K2", "K3") for k in phase.parts(eq.mats, base)]
    if fixed:
        raise ValueError(f"method: only D0, K0 and K1 may vary with the phase, not {fixed}")


class FullModel:
    """A rotor's full rotating-frame equations, sparse, with the loads ``simulate`` applies (unbalance: ``f2, f3,
    f1``; gravity: ``g_c, g_s``; each dropped when not asked for), on coordinates renumbered to a narrow band.

    ``disks``: the indices of every disk's ``zeta, eta`` (disk by disk) in the assembly's numbering, ``dofs``.
    """

    def __init__(self, rotor, gravity: bool = True, unbalance: bool = True):
        eq = assemble(rotor, "rotating", sparse=True)
        _refuse_rotor(rotor, eq)
        mats, forces = dict(eq.mats), {k: np.asarray(v, dtype=float) for k, v in eq.forces.items()}
        da = rotor.damping.external_coefficient if rotor.damping.has_external else 0.0
        if da:  # d_a on the disks (Eqs. 2.64-2.67): sparse, with its load
            ext, loads = scatter(disk_damping_terms(rotor), eq.dofs, "rotating", sparse=True)
            for k, v in ext.items():
                mats[k] = mats[k] + da * v if k in mats else da * v
            forces["f1"] = forces["f1"] + da * loads["f1"]
        self.n, self.dofs, self.period = eq.n, list(eq.dofs), phase.period(mats)
        self.disks = np.array([eq.dofs.index((d.node, name)) for d in rotor.disks for name in ("zeta", "eta")])
        z = np.zeros(eq.n)
        keep = {"f2": unbalance, "f3": unbalance, "f1": unbalance, "g_c": gravity, "g_s": gravity}
        self.f = {k: forces[k] if on else z for k, on in keep.items()}
        self.mats = {k: scipy.sparse.csr_matrix(v) for k, v in mats.items() if k in _COEFS or
                     any(k in phase.parts(mats, b) for b in ("D0", "K0", "K1"))}
        for k in _COEFS:
            self.mats.setdefault(k, scipy.sparse.csr_matrix((eq.n, eq.n)))
        self.parts = [k for b in ("D0", "K0", "K1") for k in phase.parts(self.mats, b)]
        self._order()

    @property
    def time_invariant(self) -> bool:
        return not self.parts

    def _order(self) -> None:
        """The union pattern of every matrix (canonical CSR, ``self.pattern``), the renumbering that narrows its
        band, and each matrix's values on the pattern's entries (``self.values``, one row per matrix).
        """
        pat = sum((abs(m) for m in self.mats.values()), scipy.sparse.csr_matrix((self.n, self.n))).tocsr()
        pat.sum_duplicates()
        pat.sort_indices()
        coo = pat.tocoo()
        rcm = reverse_cuthill_mckee((pat + pat.T).tocsr(), symmetric_mode=True)
        inv = np.empty_like(rcm)
        inv[rcm] = np.arange(self.n)
        bw_nat = int(np.abs(coo.row - coo.col).max(initial=0))
        bw_rcm = int(np.abs(inv[coo.row] - inv[coo.col]).max(initial=0))
        use = bw_rcm < bw_nat
        self.perm, self.renumbered = (rcm if use else np.arange(self.n)), bool(use)  # renumbered i: perm[i]
        pos = inv if use else np.arange(self.n)
        self.row, self.col, self.bw = pos[coo.row], pos[coo.col], min(bw_nat, bw_rcm)
        flat = coo.row.astype(np.int64) * self.n + coo.col  # sorted (canonical CSR)
        self.names = list(self.mats)
        self.values = np.zeros((len(self.names), pat.nnz))
        for j, k in enumerate(self.names):
            m = self.mats[k].tocoo()
            np.add.at(self.values[j], np.searchsorted(flat, m.row.astype(np.int64) * self.n + m.col), m.data)
        self.pattern = pat
        self._base = np.array([_COEFS.index(phase.parse(k)[0]) for k in self.names])
        self._spec = [(j, *phase.parse(k)[1:]) for j, k in enumerate(self.names) if k in self.parts]

    def weights(self, phi: float) -> np.ndarray:
        """The weight of every matrix of ``names`` at ``phi``: 1, or its phase part's
        (:func:`~anisorotor.equations.phase.weight`).
        """
        out = np.ones(len(self.names))
        for j, order, kind, gate in self._spec:
            x = 1.0 if not order else math.cos(order * phi) if kind == "c" else math.sin(order * phi)
            out[j] = x if gate is None else x * (math.cos(phi + gate) > 0.0)
        return out

    def combination(self, cm: float, cd: float, ck: float, w: float, alpha: float, phi: float) -> np.ndarray:
        """The coefficients, one per matrix of ``names``, of ``cm M + cd D + ck C`` at speed ``w``, acceleration
        ``alpha`` and phase ``phi``.
        """
        c = np.array([cm, cd, cd * w, ck, ck * w, ck * w * w, ck * alpha])
        return c[self._base] * self.weights(phi)

    def load(self, w: float, alpha: float, phi: float) -> np.ndarray:
        f = self.f
        return w * w * f["f2"] + alpha * f["f3"] + w * f["f1"] + math.cos(phi) * f["g_c"] + math.sin(phi) * f["g_s"]

    def matrix(self, coefs: np.ndarray) -> scipy.sparse.csr_matrix:
        """``sum coefs_j X_j`` on the original numbering."""
        return sum((c * self.mats[k] for c, k in zip(coefs, self.names) if c), scipy.sparse.csr_matrix(
            (self.n, self.n))).tocsr()

    def start(self, kind: str, w: float, alpha: float, phi: float):
        """A start ``(q, v)``: ``static`` (the phase-mean static deflection at ``w``, ``alpha``, ``phi``; at rest),
        ``harmonic`` (the steady state of a time-invariant rotor at ``w``) or ``rest``.
        """
        m, f, n = self.mats, self.f, self.n
        mean_c = (m["K0"] + w * m["K1"] + w * w * m["K2"]).tocsc()
        if kind == "rest":
            return np.zeros(n), np.zeros(n)
        if kind == "static":
            p = self.load(w, alpha, phi)
            return splu((mean_c + alpha * m["K3"]).tocsc()).solve(p), np.zeros(n)
        if kind != "harmonic":
            raise ValueError(f"initial: unknown {kind!r} (auto, rest, static, harmonic or an array)")
        if self.parts:
            raise ValueError("initial: the harmonic start needs a time-invariant system")
        qu = splu(mean_c).solve(w * w * f["f2"] + w * f["f1"])
        dyn = (-w * w * m["M"] + 1j * w * (m["D0"] + w * m["D1"]) + mean_c).tocsc()
        qg = splu(dyn).solve((f["g_c"] - 1j * f["g_s"]).astype(complex)) * np.exp(1j * phi)
        return qu + qg.real, (1j * w * qg).real


@dataclass
class Motion:
    """The speed and phase as functions of time: ``Omega = w0 + alpha t``, ``phi = phi0 + w0 t + alpha t^2 / 2``,
    for ``duration`` s; the run stops where ``Omega`` reaches ``stop`` (rising).
    """

    w0: float
    alpha: float
    phi0: float
    duration: float
    stop: float = math.inf

    def at(self, t: float):
        return self.w0 + self.alpha * t, self.phi0 + self.w0 * t + 0.5 * self.alpha * t * t

    @property
    def revolutions(self) -> float:
        """Revolutions the run would take at its top speed (the error control's unit)."""
        top = max(abs(self.w0), abs(self.w0 + self.alpha * self.duration))
        return self.duration * top / (2 * math.pi)


class _Factors:
    """The effective matrix ``4/h^2 M + 2/h D + C`` at a step's end, factored (banded LU or splu), with the
    factors kept where they repeat at constant speed.
    """

    def __init__(self, fm: FullModel, motion: Motion, h: float):
        self.fm, self.h, self.banded = fm, h, fm.bw <= BAND_MAX
        self.cycle = None  # steps after which the factors repeat (constant speed)
        if motion.alpha == 0.0:
            per = fm.period / (abs(motion.w0) * h) if motion.w0 else math.inf
            m = 1 if fm.time_invariant else (round(per) if abs(per - round(per)) < 1e-9 * per else None)
            bw = fm.bw
            size = (3 * bw + 1) * fm.n * 8 if self.banded else 40 * fm.values.shape[1] * 8
            if m is not None and m * size <= CACHE_BYTES:
                self.cycle = m
        self.cache: dict = {}
        if self.banded:
            kl = fm.bw
            self.ab_index = (2 * kl + fm.row - fm.col, fm.col)  # LAPACK's band rows: kl + ku + i - j

    def solve(self, k: int, coefs, b: np.ndarray) -> np.ndarray:
        """``S^-1 b`` at step ``k``; ``coefs()`` the effective matrix's combination (:meth:`FullModel.combination`),
        asked for only where it is factored.
        """
        key = None if self.cycle is None else k % self.cycle
        lu = self.cache.get(key) if key is not None else None
        if lu is None:
            lu = self._factor(coefs())
            if key is not None:
                self.cache[key] = lu
        fm = self.fm
        bp = b[fm.perm] if fm.renumbered else b
        x = lapack.dgbtrs(lu[0], fm.bw, fm.bw, bp, lu[1])[0] if self.banded else lu.solve(bp)
        if not fm.renumbered:
            return x
        out = np.empty_like(x)
        out[fm.perm] = x
        return out

    def _factor(self, coefs: np.ndarray):
        fm = self.fm
        vals = coefs @ fm.values
        if not self.banded:
            a = scipy.sparse.csc_matrix((vals, (fm.row, fm.col)), shape=(fm.n, fm.n))
            return splu(a)
        ab = np.zeros((3 * fm.bw + 1, fm.n))
        ab[self.ab_index] = vals
        lu, piv, info = lapack.dgbtrf(ab, fm.bw, fm.bw, overwrite_ab=True)
        if info > 0:
            raise ValueError("method: the effective Newmark matrix is singular at this step")
        return lu, piv


@dataclass
class NewmarkRun:
    """One Newmark run: its status (``completed``, ``diverged``, ``reached stop speed``, ``non-finite``), where it
    ended, the disks' ``zeta, eta`` at every step (steps + 1, 2 disks), their peaks (largest radial amplitude at
    the steps, its speed and time), and the records (times, disk coordinates, the state where asked for).
    """

    status: str
    t_end: float
    w_end: float
    steps: int
    h: float
    disks: np.ndarray
    peak: np.ndarray
    peak_w: np.ndarray
    peak_t: np.ndarray
    rec_t: np.ndarray
    rec_disks: np.ndarray
    rec_state: np.ndarray | None


class _Records:
    """Samples of a run: every ``stride`` steps, or at multiples of ``output_dt`` by the cubic Hermite
    interpolant of the step's ends (``q`` and ``q'``: fourth order, below Newmark's own error).
    """

    def __init__(self, fm, stride, output_dt, state, q, v):
        self.fm, self.stride, self.dt, self.state = fm, stride, output_dt, state
        self.t, self.q, self.s = [0.0], [q[fm.disks]], ([np.concatenate([q, v])] if state else [])
        self.next = 1

    def _add(self, t, q, v):
        self.t.append(t)
        self.q.append(q[self.fm.disks])
        if self.state:
            self.s.append(np.concatenate([q, v]))

    def step(self, k, h, q0, v0, q1, v1, last):
        if self.dt is None:
            if k % self.stride == 0 or last:
                self._add(k * h, q1, v1)
            return
        t0, t1 = (k - 1) * h, k * h
        while self.next * self.dt <= t1 * (1 + 1e-12):
            t = self.next * self.dt
            s = (t - t0) / h
            h00, h10, h01, h11 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2
            q = h00 * q0 + h10 * h * v0 + h01 * q1 + h11 * h * v1
            d00, d10, d01, d11 = 6 * s**2 - 6 * s, 3 * s**2 - 4 * s + 1, -6 * s**2 + 6 * s, 3 * s**2 - 2 * s
            self._add(t, q, (d00 * q0 + d01 * q1) / h + d10 * v0 + d11 * v1)
            self.next += 1
        if last and abs(self.t[-1] - t1) > 1e-12 * max(t1, 1.0):
            self._add(t1, q1, v1)


def _check(fm, q, bounds, peak, peak_w, peak_t, w, t) -> str:
    """The stop events at a step's end: non-finite, a disk past its bound; the peaks updated."""
    x = q[fm.disks]
    r = np.sqrt(x[0::2] ** 2 + x[1::2] ** 2)
    if not r.max() < 1e150:  # NaN too
        return "non-finite"
    up = r > peak
    if up.any():
        peak[up], peak_w[up], peak_t[up] = r[up], w, t
    return "diverged" if (r > bounds).any() else "running"


def newmark_run(fm: FullModel, motion: Motion, start, steps: int, bounds, stride: int = 1,
                output_dt: float | None = None, state: bool = False, progress=None) -> NewmarkRun:
    """Newmark's average acceleration over ``motion`` in ``steps`` equal steps from ``start`` (``(q, q')`` or
    a start's name, :meth:`FullModel.start`); a run stops where a disk's radial amplitude passes its entry of
    ``bounds`` (m), or the speed reaches ``motion.stop``.
    """
    h, al = motion.duration / steps, motion.alpha
    w, phi = motion.at(0.0)
    q, v = (fm.start(start, w, al, phi) if isinstance(start, str)
            else (np.array(start[0], dtype=float), np.array(start[1], dtype=float)))
    mass = fm.mats["M"].tocsc()
    dv = fm.matrix(fm.combination(0.0, 1.0, 0.0, w, al, phi)) @ v
    a = splu(mass).solve(fm.load(w, al, phi) - dv - fm.matrix(fm.combination(0.0, 0.0, 1.0, w, al, phi)) @ q)
    bounds = np.broadcast_to(np.asarray(bounds, dtype=float), (len(fm.disks) // 2,))
    nd = bounds.size
    peak, peak_w, peak_t = np.zeros(nd), np.zeros(nd), np.zeros(nd)
    status = _check(fm, q, bounds, peak, peak_w, peak_t, w, 0.0)
    disks = np.full((steps + 1, 2 * nd), np.nan)
    disks[0] = q[fm.disks]
    rec = _Records(fm, stride, output_dt, state, q, v)
    factors, right = _Factors(fm, motion, h), _RightHandSide(fm, motion, h)
    k, every = 0, max(1, steps // 100)
    while status == "running" and k < steps:
        k += 1
        t = k * h
        w, phi = motion.at(t)
        rhs = right.at(w, al, phi, h, q, v, a)
        qn = factors.solve(k, lambda w=w, phi=phi: fm.combination(4 / h**2, 2 / h, 1.0, w, al, phi), rhs)
        dq = qn - q
        vn, a = (2 / h) * dq - v, (4 / h**2) * dq - (4 / h) * v - a
        status = _check(fm, qn, bounds, peak, peak_w, peak_t, w, t)
        if status == "running" and w >= motion.stop:
            status = "reached stop speed"
        disks[k] = qn[fm.disks]
        rec.step(k, h, q, v, qn, vn, status != "running" or k == steps)
        q, v = qn, vn
        if progress is not None and k % every == 0:
            progress(k, steps)
    st = np.array(rec.s) if state else None
    return NewmarkRun("completed" if status == "running" else status, k * h, motion.at(k * h)[0], steps, h,
                      disks[: k + 1], peak, peak_w, peak_t, np.array(rec.t), np.array(rec.q), st)


class _RightHandSide:
    """The right-hand side ``f + M (4/h^2 q + 4/h v + a) + D (2/h q + v)`` at a step's end: at constant speed with
    a constant ``D`` one product with ``[4/h^2 M + 2/h D, 4/h M + D, M]``; else ``D(Omega, phi) x`` by the
    matrices' own products, ``D0 x + Omega D1 x + sum_p w_p(phi) D0_p x``.
    """

    def __init__(self, fm: FullModel, motion: Motion, h: float):
        m = fm.mats
        self.fm, self.mass = fm, m["M"].tocsr()
        self.d0, self.d1 = m["D0"].tocsr(), m["D1"].tocsr()
        self.parts = [(fm.names.index(k), m[k].tocsr()) for k in fm.parts if phase.parse(k)[0] == "D0"]
        self.stacked = None
        if motion.alpha == 0.0 and not self.parts:
            w, f = motion.w0, fm.f
            d = m["D0"] + w * m["D1"]
            self.stacked = scipy.sparse.hstack([(4 / h**2) * m["M"] + (2 / h) * d, (4 / h) * m["M"] + d,
                                                m["M"]]).tocsr()
            self.f0, self.gc, self.gs = w * w * f["f2"] + w * f["f1"], f["g_c"], f["g_s"]

    def at(self, w: float, alpha: float, phi: float, h: float, q, v, a) -> np.ndarray:
        if self.stacked is not None:
            return self.f0 + math.cos(phi) * self.gc + math.sin(phi) * self.gs + self.stacked @ np.concatenate(
                [q, v, a])
        x = (2 / h) * q + v
        out = self.fm.load(w, alpha, phi) + self.mass @ ((4 / h**2) * q + (4 / h) * v + a) + self.d0 @ x
        out += w * (self.d1 @ x)
        if self.parts:
            wt = self.fm.weights(phi)
            for j, m in self.parts:
                out += wt[j] * (m @ x)
        return out


def history_change(fine: np.ndarray, coarse: np.ndarray) -> float:
    """The largest change of the disk histories ``fine`` (at every step) from ``coarse`` (half as many steps), at
    ``coarse``'s steps both reached, relative to the largest amplitude of ``fine`` there.
    """
    s = min(coarse.shape[0], (fine.shape[0] + 1) // 2)
    a, b = fine[: 2 * s - 1: 2], coarse[:s]
    return float(np.max(np.abs(a - b)) / max(float(np.max(np.abs(a))), 1e-300))


def newmark_controlled(fm: FullModel, motion: Motion, start, accuracy: float, bounds, record=None,
                       progress=None, first: int | None = None):
    """The run whose disk histories change by at most ``accuracy`` (relative to their largest amplitude) from
    the run with half as many steps: steps doubled from ``first`` (default :data:`NEWMARK_START` a revolution at
    the top speed, at least 16).  Where a change measured is far from the accuracy, the doublings the second order
    says cannot meet it (the change falls by about 4 a doubling) are skipped, at most :data:`MAX_SKIP` at once:
    the decision is still the measured change between the last two runs.  Returns the run and that change (its
    estimate); past :data:`NEWMARK_MAX_STEPS` the last run and its change, larger than asked (the caller warns).

    ``record``: the keywords of :func:`newmark_run` for the records (``max_records``, the most samples at the
    steps; ``output_dt``; ``state``).
    """
    rec = dict(record or {})
    per = rec.pop("max_records", None)

    def run(steps):
        stride = 1 if per is None else max(1, math.ceil(steps / per))
        return newmark_run(fm, motion, start, steps, bounds, stride=stride, progress=progress, **rec)

    steps = first if first is not None else max(16, math.ceil(NEWMARK_START * motion.revolutions))
    prev, cur = run(steps), run(2 * steps)
    steps *= 2
    while True:
        est = history_change(cur.disks, prev.disks)
        if est <= accuracy or 2 * steps > NEWMARK_MAX_STEPS:
            return cur, est
        skip = min(MAX_SKIP, max(0, math.ceil(math.log(est / accuracy) / math.log(4.0)) - 1))
        while skip and steps * 2 ** (skip + 1) > NEWMARK_MAX_STEPS:
            skip -= 1
        prev = cur if not skip else run(steps * 2**skip)
        steps *= 2 ** (skip + 1)
        cur = run(steps)
