"""Compiled inner loops of the time integration (numba; plain Python if numba is missing).

The state of one run is ``y = (q, q', phi, Omega)`` (length ``2 n + 2``).  The
coefficient arrays are packed by :mod:`anisorotor.timedomain.simulate`:

``mats`` (3 nh + 3, n, n), already multiplied by ``M^-1`` from the left:
    ``[D0_h ...] [K0_h ...] [K1_h ...] D1 K2 K3`` where ``_h`` runs over the ``nh`` phase
    weights described by ``harm`` (nh, 4): ``(order k, 0 for cos / 1 for sin, gate theta or NaN, strain
    row r or -1)``, ``w_h = cos k phi`` or ``sin k phi``, times ``H(cos(phi + theta))`` where gated
    (:mod:`anisorotor.equations.phase`), or, where ``r >= 0``, times ``H(gates[r] . q)`` instead: a crack
    opened by the response, ``gates[r] . q`` the bending strain at its mouth
    (:meth:`anisorotor.model.cracks.Crack.strain_row`); the first row is the mean ``(0, 0, NaN, -1)``.
``gates`` (ng, n): those strain rows (``ng >= 1``; a row of zeros where no crack is opened by the response).
    Then ``q'' = M^-1 p - M^-1 (D q' + C q)`` with
    ``D = sum_h w_h D0_h + Omega D1``, ``C = sum_h w_h (K0_h + Omega K1_h) + Omega^2 K2 + alpha K3``
    (Eq. 2.77).
``vecs`` (5, n), ``M^-1`` times ``f2, f3, f1, g_c, g_s``.
``smat`` (same layout, 2 nd rows): the force of the shaft on each disk centre W in
    the rotating frame, ``F_el`` (restoring sign), used by the torque equation (A.20).
``disk`` (nd, 5): ``i_zeta, i_eta, eps cos(ecc angle), eps sin(ecc angle), bound``: the radial
    amplitude (m) at which the disk stops the run (its safety bearing's clearance; inf for none).
``par`` (B, 4): ``mode`` (0 prescribed acceleration, 1 driving torque), ``T_a``,
    ``alpha``, ``Omega_stop`` (stop when Omega reaches it; inf for none).
``cont`` (nc, 9): each stator contact (:mod:`anisorotor.model.contacts`): ``i_zeta, i_eta, clearance,
    stiffness, damping, friction, radius, slip velocity, gap``; ``gap`` (s) the pause after which its next
    touch opens a new contact interval.  ``cmin`` (nc, 2, n): the columns of ``M^-1`` at its coordinates.
``cint`` (B, nc, cap, 7): each run's contact intervals ``start time, end time, start speed, end speed, max
    penetration, max normal force, touches``; ``cstate`` (B, nc, 3): ``intervals, last time in contact, in
    contact now``.
``jour`` (nj, 6): each journal bearing's film (:mod:`anisorotor.model.journal`): ``i_zeta, i_eta, radius,
    length, clearance, viscosity``; ``jmin`` (nj, 2, n) the columns of ``M^-1`` at its coordinates; ``jq``
    (points, 3) the film's quadrature ``cos s_k, sin s_k, w_k``
    (:func:`anisorotor.model.journal.film_quadrature`).
    The film force is computed in the fixed frame from the journal's fixed-frame position and velocity and
    turned into the rotating frame; the equations packed carry no film terms (their mass only).

The kernels take them in five tuples: the rotor ``system = (n, harm, mats, vecs, smat, disk, theta, cont, cmin,
gates, jour, jmin, jq)``, shared by every run; and, each array indexed by run first, ``runs = (Y, T, status, h,
par)`` (the states, times, status codes, steps and the operation of each), the integrator's ``clock`` (RK4: ``nsteps,
stride, steps_done``; Dopri5: ``t_end, dt_out, hmin``) and what is ``kept`` (``rec, nrec, peak, peak_w,
peak_t, cint, cstate``: the records, the peaks of each disk, the contact intervals); last the settings ``how``
(RK4: ``rec_idx, limit, chunk``; Dopri5: those and ``rtol, atol, A, B5, E``, the tableau).
"""

from __future__ import annotations

import math
import time

import numpy as np

from anisorotor.model.journal import film_force
from anisorotor.numerics.threads import in_blocks
from anisorotor.numerics.warmup import first_use, interpreted, may_interpret, spend

try:  # numba is a dependency; the fallback keeps the package importable where numba cannot be installed
    from numba import njit

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    HAVE_NUMBA = False

    def njit(*args, **kwargs):  # type: ignore[no-redef]
        if args and callable(args[0]):
            return args[0]
        return lambda f: f

RUNNING, DIVERGED, REACHED, NONFINITE, STEP_UNDERFLOW, DONE = 0, 1, 2, 3, 4, 5


@njit(cache=True)
def _apply(mats, nrows, nh, wv, W, alpha, y, n, out):
    """Out = L(y): sum_h w_h (D0_h v + K0_h q + W K1_h q) + W D1 v + W^2 K2 q + alpha K3 q."""
    for r in range(nrows):
        acc = 0.0
        for h in range(nh):
            w = wv[h]
            if w == 0.0:
                continue
            d0 = mats[h, r]
            k0 = mats[nh + h, r]
            k1 = mats[2 * nh + h, r]
            s = 0.0
            for j in range(n):
                s += d0[j] * y[n + j] + (k0[j] + W * k1[j]) * y[j]
            acc += w * s
        d1 = mats[3 * nh, r]
        k2 = mats[3 * nh + 1, r]
        k3 = mats[3 * nh + 2, r]
        s = 0.0
        for j in range(n):
            s += W * d1[j] * y[n + j] + (W * W * k2[j] + alpha * k3[j]) * y[j]
        out[r] = acc + s


@njit(cache=True)
def _contact(y, n, cont, c, W):
    """Penetration, normal force and friction force of contact ``c`` (:mod:`anisorotor.model.contacts`),
    and the unit vectors' sines: ``(delta, F_n, F_t, zeta / r, eta / r)``; ``F_n = F_t = 0`` when apart.
    """
    iz = int(cont[c, 0])
    ie = int(cont[c, 1])
    z = y[iz]
    e = y[ie]
    r = math.sqrt(z * z + e * e)
    delta = r - cont[c, 2]
    if delta <= 0.0:
        return delta, 0.0, 0.0, 0.0, 0.0
    cz = z / r
    ce = e / r
    zd = y[n + iz]
    ed = y[n + ie]
    fn = cont[c, 3] * delta + cont[c, 4] * (cz * zd + ce * ed)  # spring-dashpot on delta' (only pushes)
    if fn <= 0.0:
        return delta, 0.0, 0.0, cz, ce
    # sliding velocity: the centre's fixed-frame whirl velocity (zeta eta' - eta zeta') / r + Omega r, written
    # in the rotating frame, plus the surface's spin Omega R
    v = cz * ed - ce * zd + W * r + W * cont[c, 6]
    ft = -cont[c, 5] * fn * v / math.sqrt(v * v + cont[c, 7] * cont[c, 7])
    return delta, fn, ft, cz, ce


@njit(cache=True)
def _contacts(y, n, cont, cmin, W, acc):
    """``acc = M^-1 f_c``, the contact forces' part of q''; returns their braking torque ``sum F_t R``."""
    for i in range(n):
        acc[i] = 0.0
    tq = 0.0
    for c in range(cont.shape[0]):
        _, fn, ft, cz, ce = _contact(y, n, cont, c, W)
        if fn == 0.0:
            continue
        fz = -fn * cz - ft * ce  # -F_n e_r + F_t e_t, e_r = (cz, ce), e_t = (-ce, cz)
        fe = -fn * ce + ft * cz
        for i in range(n):
            acc[i] += cmin[c, 0, i] * fz + cmin[c, 1, i] * fe
        tq += ft * cont[c, 6]
    return tq


@njit(cache=True)
def _track(y, n, cont, cint, cstate, t, b):
    """Record the contacts of run ``b`` after an accepted step at time ``t`` into its intervals: a touch
    after more than ``gap`` s apart opens a new one (past the capacity, the last one grows).
    """
    W = y[2 * n + 1]
    cap = cint.shape[2]
    for c in range(cont.shape[0]):
        delta, fn, _, _, _ = _contact(y, n, cont, c, W)
        if delta <= 0.0:
            cstate[b, c, 2] = 0.0
            continue
        k = int(cstate[b, c, 0])
        if k == 0 or (t - cstate[b, c, 1] > cont[c, 8] and k < cap):
            k += 1
            cstate[b, c, 0] = k
            j = k - 1
            cint[b, c, j, 0] = t
            cint[b, c, j, 2] = W
            cint[b, c, j, 4] = 0.0
            cint[b, c, j, 5] = 0.0
            cint[b, c, j, 6] = 0.0
        j = k - 1
        cint[b, c, j, 1] = t
        cint[b, c, j, 3] = W
        cint[b, c, j, 4] = max(cint[b, c, j, 4], delta)
        cint[b, c, j, 5] = max(cint[b, c, j, 5], fn)
        if cstate[b, c, 2] == 0.0:
            cint[b, c, j, 6] += 1.0
        cstate[b, c, 1] = t
        cstate[b, c, 2] = 1.0


#: the short-bearing film force (:func:`anisorotor.model.journal.film_force`, the model's law, compiled)
_film = njit(cache=True)(film_force)


@njit(cache=True)
def _journals(y, n, jour, jmin, jq, W, acc):
    """``acc = M^-1 f_j``, the journal bearings' film forces' part of q'' (rotating frame)."""
    for i in range(n):
        acc[i] = 0.0
    phi = y[2 * n]
    c = math.cos(phi)
    s = math.sin(phi)
    for j in range(jour.shape[0]):
        iz = int(jour[j, 0])
        ie = int(jour[j, 1])
        ze = y[iz]
        et = y[ie]
        vz = y[n + iz] - W * et  # the fixed-frame velocity, in rotating components
        ve = y[n + ie] + W * ze
        fz, fy = _film(ze * c - et * s, ze * s + et * c, vz * c - ve * s, vz * s + ve * c, W, jour[j, 2],
                       jour[j, 3], jour[j, 4], jour[j, 5], jq)
        fze = fz * c + fy * s
        fet = -fz * s + fy * c
        for i in range(n):
            acc[i] += jmin[j, 0, i] * fze + jmin[j, 1, i] * fet


@njit(cache=True)
def _rhs(y, dy, system, mode, Ta, alpha0, work):
    """``dy = y'`` of one run (Eq. 2.77 and the torque equation): ``work = (wv, buf, fel, cbuf)`` its buffers."""
    n, harm, mats, vecs, smat, disk, theta, cont, cmin, gates, jour, jmin, jq = system
    wv, buf, fel, cbuf = work
    phi = y[2 * n]
    W = y[2 * n + 1]
    nh = harm.shape[0]
    for h in range(nh):
        k = harm[h, 0]
        w = 1.0
        if k != 0.0:
            w = math.cos(k * phi) if harm[h, 1] == 0.0 else math.sin(k * phi)
        if harm[h, 3] >= 0.0:  # a crack opened by the response: the strain at its mouth
            r = int(harm[h, 3])
            e = 0.0
            for j in range(n):
                e += gates[r, j] * y[j]
            if e <= 0.0:
                w = 0.0
        elif not math.isnan(harm[h, 2]) and math.cos(phi + harm[h, 2]) <= 0.0:
            w = 0.0  # a closed crack (Gasch's switching gate)
        wv[h] = w
    tc = 0.0
    if cont.shape[0]:
        tc = _contacts(y, n, cont, cmin, W, cbuf)
    alpha = alpha0
    if mode == 1:
        # torque equation, Eqs. 2.79-2.81 / 3.22-3.24 with A.20 and B.11:
        # sum Theta_p phi'' = T_a + sum_disks [(zeta + eps cos) F_eta - (eta + eps sin) F_zeta],
        # F the restoring force of the shaft on the disk centre (rotating frame).
        nd = disk.shape[0]
        _apply(smat, 2 * nd, nh, wv, W, 0.0, y, n, fel)
        tq = Ta
        for d in range(nd):
            iz = int(disk[d, 0])
            ie = int(disk[d, 1])
            tq += (y[iz] + disk[d, 2]) * fel[2 * d + 1] - (y[ie] + disk[d, 3]) * fel[2 * d]
        alpha = (tq + tc) / theta  # and the contacts' friction brakes the rotor
    _apply(mats, n, nh, wv, W, alpha, y, n, buf)
    c = math.cos(phi)
    s = math.sin(phi)
    for i in range(n):
        dy[i] = y[n + i]
        # p = Omega^2 f2 + alpha f3 + Omega f1 + g_c cos phi + g_s sin phi (Eq. 2.77)
        dy[n + i] = (W * W * vecs[0, i] + alpha * vecs[1, i] + W * vecs[2, i] + c * vecs[3, i]
                     + s * vecs[4, i] - buf[i])
    if cont.shape[0]:
        for i in range(n):
            dy[n + i] += cbuf[i]
    if jour.shape[0]:  # the contacts' part is in dy: cbuf takes the films'
        _journals(y, n, jour, jmin, jq, W, cbuf)
        for i in range(n):
            dy[n + i] += cbuf[i]
    dy[2 * n] = W
    dy[2 * n + 1] = alpha


@njit(cache=True)
def _rhs_const(y, dy, n, De, Ke, fc, vecs):
    """Right-hand side at constant speed of a time-invariant system: D, C and the unbalance
    force fixed, only gravity turns with phi (the fast path of :func:`rk4_chunk`).
    """
    phi = y[2 * n]
    c = math.cos(phi)
    s = math.sin(phi)
    for i in range(n):
        acc = fc[i] + c * vecs[3, i] + s * vecs[4, i]
        for j in range(n):
            acc -= De[i, j] * y[n + j] + Ke[i, j] * y[j]
        dy[i] = y[n + i]
        dy[n + i] = acc
    dy[2 * n] = y[2 * n + 1]
    dy[2 * n + 1] = 0.0


@njit(cache=True)
def _const_parts(mats, vecs, n, W):
    """M^-1 D(W), M^-1 C(W) and M^-1 (W^2 f2 + W f1) of a time-invariant system (nh = 1)."""
    # loops, not array expressions: those bring the compile of numba's broadcast-error message (3.6 s, measured)
    De = np.empty((n, n))
    Ke = np.empty((n, n))
    fc = np.empty(n)
    W2 = W * W
    for i in range(n):
        for j in range(n):
            De[i, j] = mats[0, i, j] + W * mats[3, i, j]
            Ke[i, j] = mats[1, i, j] + W * mats[2, i, j] + W2 * mats[4, i, j]
        fc[i] = W2 * vecs[0, i] + W * vecs[2, i]
    return De, Ke, fc


@njit(cache=True)
def _check(y, disk, limit, peak, peak_w, peak_t, t, b):
    """Track the peak radial amplitude per disk; return a status code."""
    nd = disk.shape[0]
    W = y[y.shape[0] - 1]
    status = RUNNING
    for d in range(nd):
        z = y[int(disk[d, 0])]
        e = y[int(disk[d, 1])]
        r2 = z * z + e * e
        if not (r2 < 1e300):
            return NONFINITE
        r = math.sqrt(r2)
        if r > peak[b, d]:
            peak[b, d] = r
            peak_w[b, d] = W
            peak_t[b, d] = t
        if r > min(limit, disk[d, 4]):
            status = DIVERGED
    return status


def check_state(y, disk, limit, peak, peak_w, peak_t, t, b):
    """:func:`_check` of one state, from Python: interpreted, a few operations that need not compile or load
    the compiled kernel before a run has started.
    """
    return interpreted(_check)(y, disk, limit, peak, peak_w, peak_t, t, b)


@njit(cache=True)
def _stop(y, disk, limit, peak, peak_w, peak_t, t, b, wstop, mode):
    """The stop events after an accepted step, shared by both integrators: divergence (and the peaks),
    the stop speed, and a torque run turning backwards (the model assumes Omega >= 0).
    """
    st = _check(y, disk, limit, peak, peak_w, peak_t, t, b)
    w = y[y.shape[0] - 1]
    if st == RUNNING and (w >= wstop or (mode == 1 and w < 0.0)):
        st = REACHED
    return st


@njit(cache=True)
def _record(rec, nrec, rec_idx, y, t, b):
    """Append the recorded coordinates of run ``b`` and the time (while there is room)."""
    k = nrec[b]
    if k < rec.shape[1]:
        for j in range(rec_idx.shape[0]):
            rec[b, k, j] = y[rec_idx[j]]
        rec[b, k, rec_idx.shape[0]] = t
        nrec[b] = k + 1


@njit(cache=True, nogil=True)
def _rk4_runs(runs, clock, kept, system, how):
    """The runs of one block that are not at constant speed or have a periodic system, one after the other:
    :func:`rk4_chunk`'s compiled part (serial and nogil, for the threads of :mod:`~anisorotor.numerics.threads`).
    """
    # serial, not parallel=True: the parallel transform compiled 3.7 times slower (30 s against 8.2 s, measured)
    Y, T, status, h, par = runs
    nsteps, stride, steps_done = clock
    rec, nrec, peak, peak_w, peak_t, cint, cstate = kept
    n, harm, mats, vecs, smat, disk, theta, cont, cmin, gates, jour, jmin, jq = system
    rec_idx, limit, chunk = how
    B = Y.shape[0]
    N = Y.shape[1]
    nd = disk.shape[0]
    for b in range(B):
        if status[b] != RUNNING:
            continue
        y = Y[b].copy()
        k1 = np.empty(N)
        k2 = np.empty(N)
        k3 = np.empty(N)
        k4 = np.empty(N)
        tmp = np.empty(N)
        work = (np.empty(harm.shape[0]), np.empty(n), np.empty(max(2 * nd, 1)), np.empty(n))
        mode = int(par[b, 0])
        Ta = par[b, 1]
        a0 = par[b, 2]
        wstop = par[b, 3]
        hb = h[b]
        t = T[b]
        st = RUNNING
        todo = min(chunk, nsteps[b] - steps_done[b])
        for _ in range(todo):
            _rhs(y, k1, system, mode, Ta, a0, work)
            for i in range(N):
                tmp[i] = y[i] + 0.5 * hb * k1[i]
            _rhs(tmp, k2, system, mode, Ta, a0, work)
            for i in range(N):
                tmp[i] = y[i] + 0.5 * hb * k2[i]
            _rhs(tmp, k3, system, mode, Ta, a0, work)
            for i in range(N):
                tmp[i] = y[i] + hb * k3[i]
            _rhs(tmp, k4, system, mode, Ta, a0, work)
            for i in range(N):
                y[i] += hb / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            steps_done[b] += 1
            t = steps_done[b] * hb
            st = _stop(y, disk, limit, peak, peak_w, peak_t, t, b, wstop, mode)
            if cont.shape[0]:
                _track(y, n, cont, cint, cstate, t, b)
            if steps_done[b] % stride[b] == 0 or st != RUNNING:
                _record(rec, nrec, rec_idx, y, t, b)
            if st != RUNNING:
                break
        for i in range(N):  # a loop, as in _const_parts
            Y[b, i] = y[i]
        T[b] = t
        if st != RUNNING:
            status[b] = st
        elif steps_done[b] >= nsteps[b]:
            status[b] = DONE


@njit(cache=True, nogil=True)
def _rk4_const_runs(runs, clock, kept, system, how):
    """The runs of one block at constant speed of a time-invariant system (:func:`_rhs_const`), one after the
    other: apart from :func:`_rk4_runs`, so that a constant-speed run compiles only this kernel.
    """
    # alone, 0.43 of the compile time of one kernel with both paths (16.3 s against 37.6 s, measured)
    Y, T, status, h, par = runs
    nsteps, stride, steps_done = clock
    rec, nrec, peak, peak_w, peak_t, _, _ = kept
    n, _, mats, vecs, _, disk, _, _, _, _, _, _, _ = system
    rec_idx, limit, chunk = how
    B = Y.shape[0]
    N = Y.shape[1]
    for b in range(B):
        if status[b] != RUNNING:
            continue
        y = Y[b].copy()
        k1 = np.empty(N)
        k2 = np.empty(N)
        k3 = np.empty(N)
        k4 = np.empty(N)
        tmp = np.empty(N)
        mode = int(par[b, 0])
        wstop = par[b, 3]
        hb = h[b]
        t = T[b]
        st = RUNNING
        todo = min(chunk, nsteps[b] - steps_done[b])
        De, Ke, fc = _const_parts(mats, vecs, n, y[N - 1])
        for _ in range(todo):
            _rhs_const(y, k1, n, De, Ke, fc, vecs)
            for i in range(N):
                tmp[i] = y[i] + 0.5 * hb * k1[i]
            _rhs_const(tmp, k2, n, De, Ke, fc, vecs)
            for i in range(N):
                tmp[i] = y[i] + 0.5 * hb * k2[i]
            _rhs_const(tmp, k3, n, De, Ke, fc, vecs)
            for i in range(N):
                tmp[i] = y[i] + hb * k3[i]
            _rhs_const(tmp, k4, n, De, Ke, fc, vecs)
            for i in range(N):
                y[i] += hb / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            steps_done[b] += 1
            t = steps_done[b] * hb
            st = _stop(y, disk, limit, peak, peak_w, peak_t, t, b, wstop, mode)
            if steps_done[b] % stride[b] == 0 or st != RUNNING:
                _record(rec, nrec, rec_idx, y, t, b)
            if st != RUNNING:
                break
        for i in range(N):  # a loop, as in _const_parts
            Y[b, i] = y[i]
        T[b] = t
        if st != RUNNING:
            status[b] = st
        elif steps_done[b] >= nsteps[b]:
            status[b] = DONE


# Dormand-Prince 5(4) tableau
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_A = np.array([
    [0, 0, 0, 0, 0, 0],
    [1 / 5, 0, 0, 0, 0, 0],
    [3 / 40, 9 / 40, 0, 0, 0, 0],
    [44 / 45, -56 / 15, 32 / 9, 0, 0, 0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0, 0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0],
    [35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
])
_B5 = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0])
_E = np.array([71 / 57600, 0, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40])  # b5 - b4


@njit(cache=True, nogil=True)
def _dopri_runs(runs, clock, kept, system, how):
    """The runs of one block, one after the other: :func:`dopri_chunk`'s compiled part (serial, nogil)."""
    Y, T, status, h, par = runs
    t_end, dt_out, hmin = clock
    rec, nrec, peak, peak_w, peak_t, cint, cstate = kept
    n, harm, mats, vecs, smat, disk, theta, cont, cmin, gates, jour, jmin, jq = system
    rec_idx, limit, chunk, rtol, atol, A, B5, E = how
    Bn = Y.shape[0]
    N = Y.shape[1]
    nd = disk.shape[0]
    for b in range(Bn):
        if status[b] != RUNNING:
            continue
        y = Y[b].copy()
        K = np.empty((7, N))
        tmp = np.empty(N)
        ynew = np.empty(N)
        work = (np.empty(harm.shape[0]), np.empty(n), np.empty(max(2 * nd, 1)), np.empty(n))
        mode = int(par[b, 0])
        Ta = par[b, 1]
        a0 = par[b, 2]
        wstop = par[b, 3]
        t = T[b]
        hb = h[b]
        st = RUNNING
        accepted = 0
        while accepted < chunk and st == RUNNING:
            if t >= t_end[b] * (1.0 - 1e-14):
                status[b] = DONE
                break
            t_next = (nrec[b]) * dt_out[b]  # next output time (record k at k dt_out)
            hh = min(hb, t_next - t) if t_next > t else hb
            hh = min(hh, t_end[b] - t)
            for s in range(7):
                for i in range(N):
                    acc = y[i]
                    for j in range(s):
                        acc += hh * A[s, j] * K[j, i]
                    tmp[i] = acc
                _rhs(tmp, K[s], system, mode, Ta, a0, work)
            err = 0.0
            for i in range(N):
                acc = y[i]
                e = 0.0
                for j in range(7):
                    acc += hh * B5[j] * K[j, i]
                    e += hh * E[j] * K[j, i]
                ynew[i] = acc
                sc = atol[i] + rtol * max(abs(y[i]), abs(acc))
                err += (e / sc) ** 2
            err = math.sqrt(err / N)
            if not (err < 1e300):
                err = 1e300
            if err <= 1.0:
                t = t + hh
                for i in range(N):
                    y[i] = ynew[i]
                accepted += 1
                st = _stop(y, disk, limit, peak, peak_w, peak_t, t, b, wstop, mode)
                if cont.shape[0]:
                    _track(y, n, cont, cint, cstate, t, b)
                if abs(t - t_next) <= 1e-12 * max(1.0, t) or st != RUNNING:
                    _record(rec, nrec, rec_idx, y, t, b)
                fac = 0.9 * (1.0 / max(err, 1e-10)) ** 0.2
                prop = hh * min(5.0, max(0.2, fac))
                hb = max(prop, hb) if hh < hb else prop  # a step clipped to an output time keeps h
            else:
                fac = 0.9 * (1.0 / err) ** 0.2
                hb = hh * max(0.1, fac)
                if hb < hmin[b]:
                    st = STEP_UNDERFLOW
        for i in range(N):  # a loop, as in _const_parts
            Y[b, i] = y[i]
        T[b] = t
        h[b] = hb
        if st != RUNNING:
            status[b] = st
        elif t >= t_end[b] * (1.0 - 1e-14):
            status[b] = DONE


#: steps of an interpreted piece before the kernel is compiled, between which its pace is measured
PIECE = 64


def _block(parts, lo, hi):
    """Runs ``lo:hi`` of tuples of arrays indexed by run."""
    return tuple(tuple(a[lo:hi] for a in part) for part in parts)


def _by_blocks(kernel, runs, clock, kept, system, how) -> None:
    def block(lo, hi):
        kernel(*_block((runs, clock, kept), lo, hi), system, how)

    in_blocks(runs[0].shape[0], block)


def _advance(family, kernel, runs, clock, kept, system, how, left) -> None:
    """Run ``kernel`` (``how[2]`` its ``chunk``): interpreted in pieces of :data:`PIECE` steps while
    :func:`~anisorotor.numerics.warmup.may_interpret` allows it at the pace measured (``left(runs, clock)``: the
    work left, in steps or seconds of the runs), the rest compiled, the runs in blocks of threads.
    """
    status, chunk = runs[2], how[2]
    done, pace = 0, 0.0
    while done < chunk and np.any(status == RUNNING):
        before = left(runs, clock)
        if not may_interpret(family, (kernel,), pace * before):
            break
        piece = min(PIECE, chunk - done)
        t = time.perf_counter()
        interpreted(kernel)(runs, clock, kept, system, how[:2] + (piece,) + how[3:])
        took = time.perf_counter() - t
        spend(family, took)
        done += piece
        pace = took / max(before - left(runs, clock), 1e-300)
    if done < chunk and np.any(status == RUNNING):
        first_use(family, kernel)
        _by_blocks(kernel, runs, clock, kept, system, how[:2] + (chunk - done,) + how[3:])


def _rk4_left(runs, clock) -> float:
    """The most steps any running run of an RK4 batch has left."""
    running = runs[2] == RUNNING
    return float(np.max(clock[0][running] - clock[2][running], initial=0))


def _dopri_left(runs, clock) -> float:
    """The most seconds any running run of a Dopri5 batch has left to integrate."""
    running = runs[2] == RUNNING
    return float(np.max(clock[0][running] - runs[1][running], initial=0.0))


def rk4_chunk(runs, clock, kept, system, how):
    """Advance each run by up to ``how[2]`` (``chunk``) classical RK4 steps (the seed's integrator, Sec. 2.9.2).

    The arguments are the module's tuples.  The runs go in blocks, one thread each
    (:mod:`~anisorotor.numerics.threads`), through the compiled :func:`_rk4_const_runs` (constant speed,
    time-invariant) or :func:`_rk4_runs` (the others); the arrays indexed by run are updated in place.
    """
    par, harm, cont, jour = runs[4], system[1], system[7], system[10]
    # a run at constant speed (mode 0, no acceleration) of a time-invariant system (one phase weight), no contacts
    # and no journal films
    const = ((par[:, 0].astype(np.int64) == 0) & (par[:, 2] == 0.0) & (harm.shape[0] == 1)
             & (cont.shape[0] == 0) & (jour.shape[0] == 0))
    if const.all() or not const.any():
        _advance("rk4", _rk4_const_runs if const.all() else _rk4_runs, runs, clock, kept, system, how, _rk4_left)
        return
    for kernel, sel in ((_rk4_const_runs, np.flatnonzero(const)), (_rk4_runs, np.flatnonzero(~const))):
        parts = tuple(tuple(a[sel] for a in part) for part in (runs, clock, kept))
        _advance("rk4", kernel, *parts, system, how, _rk4_left)
        for whole, part in zip((runs, clock, kept), parts):
            for a, b in zip(whole, part):
                a[sel] = b


def dopri_chunk(runs, clock, kept, system, how):
    """Advance each run by up to ``how[2]`` (``chunk``) accepted Dormand-Prince 5(4) steps with error control.

    The step is clipped so that every output time ``k dt_out`` is hit exactly.  The runs go in blocks, one
    thread each, through the compiled :func:`_dopri_runs`; the arrays indexed by run are updated in place.
    """
    _advance("dopri5", _dopri_runs, runs, clock, kept, system, how, _dopri_left)
