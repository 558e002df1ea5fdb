"""Forced response in time: constant speed, run-up at constant acceleration, driving torque.

The rotating-frame equations of Eq. 2.77 (2.111, 3.47 for more disks and flexible
bearings),

    M q'' + (D0 + Omega D1) q' + (K0 + Omega K1 + Omega^2 K2 + alpha K3) q
        = Omega^2 f2 + alpha f3 + Omega f1 + g_c cos phi + g_s sin phi,

are integrated together with the rotation angle ``phi`` and the speed
``Omega = phi'`` as states.  Three kinds of operation:

1. constant speed (``alpha = 0``);
2. constant angular acceleration from a start speed, ``Omega = alpha t + Omega_0``,
   ``phi = alpha t^2 / 2 + Omega_0 t + gamma`` (Eq. 2.1);
3. a constant driving torque ``T_a``: ``phi`` couples back through the torques
   ``T_eps`` and ``T_s`` of the shaft force on the disks (Eqs. 2.79-2.81, 3.22-3.24,
   A.20, B.11).  With ``F`` the restoring force of the shaft on the disk centre W
   (rows of ``(D0 + ...) q' + (K0 + Omega K1) q`` less the disk's own inertia and
   external damping), ``-Theta_p phi'' = -T_eps - T_s - T_a`` reads

       sum_n Theta_pn phi'' = T_a + sum_n [(zeta_n + eps_n cos) F_eta,n - (eta_n + eps_n sin) F_zeta,n].

   Derivation: the massless, torsionally rigid shaft balances ``T_a`` against the
   moments of the disk forces about the axis; each disk's spin equation about
   its centre of gravity S then leaves ``T_a - sum r_S x F_shaft`` (A.20).

Integrators: the seed's fixed-step classical Runge-Kutta (Sec. 2.9.2) and an
adaptive Dormand-Prince 5(4) with error control, both compiled with numba
(:mod:`anisorotor.numerics.time_kernels`) and run over a batch of runs in parallel.  The
step defaults to ``2 pi / (points_per_period * omega_max)`` with ``omega_max``
the largest eigenvalue modulus of the state matrix over the run's speeds (or
twice the top speed, whichever is larger).

A run stops cleanly, as diverged, when the radial amplitude ``sqrt(y^2 + z^2)``
of a disk reaches the clearance of its safety bearing (``clearance`` of the disk,
a property of the machine: the test rig's 1.5 mm), or ``limit`` for every disk
when one is given.  A disk without a safety bearing stops the run only past
:data:`DIVERGENCE_BOUND` (1 m), far beyond any linear model's validity: that is
the numerical growth of an unstable rotor, not a contact.  The time and speed
are reported.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from anisorotor.numerics import time_kernels as K
from anisorotor.numerics.warmup import interpreted
from anisorotor.equations import phase
from anisorotor.equations import LinearSystem, PeriodicSystem, as_equations, external_damping_coefficient, is_equations
from anisorotor.timedomain.implicit import FullModel, Motion, newmark_controlled
from anisorotor.timedomain.pieces import keywords
from anisorotor.reduction.ladder import climb
from anisorotor.reduction.time_histories import REDUCE_ABOVE, REDUCE_ACCURACY, Reduction, reduce_choice
from anisorotor.equations.assembly import crack_strain_rows, free_dofs
from anisorotor.equations.frames import fixed_frame_harmonics, pair_skew
from anisorotor.model.elements import SKEW
from anisorotor.model.journal import JournalBearing, film_quadrature
from anisorotor.plotting.time_domain import plot_time_history

__all__ = ["simulate", "simulate_keywords", "SimulationResult", "ContactInterval", "harmonic_response",
           "HarmonicResponse",
           "harmonic_table", "one_sided",
           "compile_model",
           "default_step", "journal_equilibrium", "DIVERGENCE_BOUND"]

#: radial amplitude (m) past which a disk without a safety bearing stops a run as diverged: numerical
#: growth of an unstable rotor, far beyond any linear model's validity (module notes)
DIVERGENCE_BOUND = 1.0
#: |h lambda| on the imaginary axis up to which classical RK4 stays stable (2.83), with a margin
RK4_LIMIT = 2.5
#: default accuracy of a newmark run: the change of the disk histories from the run with half as many steps,
#: relative to their largest amplitude (:mod:`~anisorotor.timedomain.implicit`)
NEWMARK_ACCURACY = 1e-3
#: the most integration steps (runs x steps) one call may take, and the most memory for its records
MAX_STEPS = 2e8
MAX_RECORD_BYTES = 4 * 2**30
#: seconds apart after which a stator contact's next touch opens a new contact interval (closer touches, the
#: bounces of one rub, extend the interval)
CONTACT_GAP = 0.1
#: the most contact intervals kept per contact and run (past it, the last one grows)
MAX_CONTACT_INTERVALS = 1000

STATUS = {K.RUNNING: "running", K.DIVERGED: "diverged", K.REACHED: "reached stop speed",
          K.NONFINITE: "non-finite", K.STEP_UNDERFLOW: "step size underflow", K.DONE: "completed"}


# --------------------------------------------------------------------------- model packing
@dataclass
class Compiled:
    """The packed arrays the compiled kernels read (see :mod:`anisorotor.numerics.time_kernels`)."""

    system: LinearSystem
    n: int
    H: int  # the number of phase parts (0: time-invariant)
    harm: np.ndarray  # (H + 1, 4): each part's weight, the kernel's ``harm``
    mats: np.ndarray
    vecs: np.ndarray
    smat: np.ndarray
    disk: np.ndarray
    theta: float
    disk_nodes: list
    mean: LinearSystem  # the phase-mean system (the system itself when time-invariant)
    gravity: bool = True  # the loads it was packed with
    unbalance: bool = True
    cont: np.ndarray = field(default_factory=lambda: np.zeros((0, 9)))  # the stator contacts, the kernels' cont
    cmin: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 1)))  # M^-1 at their coordinates
    contact_nodes: list = field(default_factory=list)
    #: the strain at the mouth of each crack opened by the response, a row on the coordinates (the kernels'
    #: ``gates``; one row of zeros without such a crack) and the crack each row is of
    gates: np.ndarray = field(default_factory=lambda: np.zeros((1, 1)))
    gate_cracks: list = field(default_factory=list)
    jour: np.ndarray = field(default_factory=lambda: np.zeros((0, 6)))  # the journal films, the kernels' jour
    jmin: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 1)))  # M^-1 at their coordinates
    jq: np.ndarray = field(default_factory=lambda: film_quadrature())  # the films' quadrature
    journals: list = field(default_factory=list)  # the JournalBearings (each with its static load)


def _weight_rows(suffixes: list[str], gate_cracks: list | None = None) -> np.ndarray:
    """The kernel's ``harm`` rows ``(order, 0 cos / 1 sin, gate or NaN, strain row or -1)`` of phase-part
    suffixes ("" the mean); ``gate_cracks``: the crack of each strain row (:func:`_strain_gates`).
    """
    rows = []
    for sfx in suffixes:
        _, order, kind, gate = phase.parse("K0" + sfx)
        crack = phase.crack_of("K0" + sfx)
        r = -1.0 if crack is None else float((gate_cracks or []).index(crack))
        rows.append((float(order), 1.0 if kind == "s" else 0.0, np.nan if gate is None else gate, r))
    return np.array(rows, dtype=float).reshape(len(suffixes), 4)


def _with_gates(rotor, suffixes: list[str], comp: Compiled) -> Compiled:
    """``comp`` with its ``harm`` rows (:func:`_weight_rows`), and the strain rows of its cracks opened by the
    response (:func:`_strain_gates`) that they name.
    """
    comp.gates, comp.gate_cracks = _strain_gates(rotor, suffixes, comp.system.dofs)
    comp.harm = _weight_rows(suffixes, comp.gate_cracks)
    _check_tension(comp)
    return comp


def _check_tension(comp: Compiled) -> None:
    """Warn, naming the key, where a response-driven crack's ``tension`` (the side its weight-dominated limit,
    which the linear analyses take, opens it on) is not the tension side of the rotor's own sag at the crack:
    the phase at which the strain of the sag at rest (the crack closed) is largest against ``angle - tension``.
    """
    sys = comp.system
    forces = sys.forces
    if not comp.gate_cracks or not comp.gravity:
        return
    k0 = sys.mats["K0"]
    for h in range(comp.harm.shape[0]):
        r = int(comp.harm[h, 3])
        if r < 0:
            continue
        a = comp.gates[r] @ np.linalg.solve(k0, forces["g_c"])  # the strain a cos(phi) + b sin(phi)
        b = comp.gates[r] @ np.linalg.solve(k0, forces["g_s"])
        if math.hypot(a, b) == 0.0:
            continue
        # A cos(phi + theta'), theta' = angle - (the sag's tension side); harm's theta = angle - tension
        off = math.remainder(comp.harm[h, 2] - math.atan2(-b, a), 2 * math.pi)
        if abs(off) > math.radians(1.0):
            k = comp.gate_cracks[r]
            warnings.warn(f"cracks.{k}.tension: the rotor's sag has its tension side at the crack "
                          f"{math.degrees(off):+.1f} deg from the one given; the time integration follows the "
                          "strain, the other analyses take tension", RuntimeWarning, stacklevel=4)


def _strain_gates(rotor, suffixes: list[str], dofs: list) -> tuple[np.ndarray, list]:
    """The kernels' ``gates``: the strain row on ``dofs`` of each crack opened by the response whose gate is
    among ``suffixes`` (:func:`anisorotor.equations.assembly.crack_strain_rows`), and their cracks.
    """
    cracks = sorted({c for c in (phase.crack_of("K0" + sfx) for sfx in suffixes) if c is not None})
    gates = np.zeros((max(len(cracks), 1), len(dofs)))
    if not cracks:
        return gates, []
    if rotor is None:
        raise ValueError("cracks: a crack opened by the response needs the rotor, not its equations (its gate is "
                         "the strain at the crack, from the cracked element)")
    rows = crack_strain_rows(rotor)
    index = {d: i for i, d in enumerate(dofs)}
    free = set(free_dofs(rotor))  # the others a rigid support holds at 0
    for r, k in enumerate(cracks):
        for d, v in zip(*rows[k]):
            if d in index:
                gates[r, index[d]] = v
            elif d in free:
                raise ValueError(f"cracks.{k}.breathing: the strain at a response-driven crack needs its element's "
                                 f"coordinates, and these equations do not keep {d}; integrate the rotor's own "
                                 "equations (reduce=False)")
    return np.ascontiguousarray(gates), cracks


def _harmonics_from_system(sys: LinearSystem):
    """Phase parts of D0, K0, K1 by suffix ("" the mean; :mod:`~anisorotor.equations.phase`), exact."""
    suffixes = [""] + sorted({k[len(phase.parse(k)[0]):] for key in ("D0", "K0", "K1")
                              for k in phase.parts(sys.mats, key)})
    z = np.zeros_like(sys.mats["K0"])
    out = {key: [sys.mats.get(key + sfx, z) for sfx in suffixes] for key in ("D0", "K0", "K1")}
    return out, suffixes


def _harmonics_from_phase_function(eq, H: int = 6):
    """Fourier coefficients (``H`` orders of the fundamental ``2 pi / period``) of the phase-wise
    condensed matrices of periodic equations (:class:`~anisorotor.equations.PeriodicSystem`: massless
    anisotropic bearings, a crack on a massless shaft).
    """
    N = 4 * H + 2
    r = int(round(2.0 * np.pi / eq.phase_period))  # 2, or 1 with a breathing crack
    phases = np.arange(N) * eq.phase_period / N
    pm = eq.at_phase(phases)
    if pm.M.ndim == 3:
        raise NotImplementedError("simulate: a mass matrix that varies with the phase is not supported")
    if len(pm.first_order):
        raise NotImplementedError("simulate: massless damped bearings (first-order coordinates) are not "
                                  "supported; give the bearings a mass or no damping")
    suffixes = [""] + [f"{c}{r * k}" for k in range(1, H + 1) for c in "cs"]
    out = {}
    for key in ("D0", "K0", "K1"):
        x = np.asarray(getattr(pm, key))
        parts = [x.mean(axis=0)]
        for k in range(1, H + 1):
            c = np.cos(r * k * phases)[:, None, None]
            s = np.sin(r * k * phases)[:, None, None]
            parts += [2.0 / N * (c * x).sum(0), 2.0 / N * (s * x).sum(0)]
        out[key] = parts
    mats = {"M": np.asarray(pm.M), **{k: np.asarray(getattr(pm, k)).mean(axis=0) for k in ("D1", "K2", "K3")},
            **{k: out[k][0] for k in ("D0", "K0", "K1")}}
    base = LinearSystem(mats, dict(pm.forces), list(pm.dofs), None, "rotating", list(pm.all_dofs))
    return out, suffixes, base


def compile_model(model, gravity: bool = True, unbalance: bool = True, harmonics: int = 6,
                  equations=None) -> Compiled:
    """Pack a rotor's equations for the compiled integrators.

    Time-invariant systems (rigid or isotropic bearings) and periodic systems whose
    matrices are affine in ``cos 2phi, sin 2phi`` (bearings with mass) are exact;
    periodic systems with massless anisotropic bearings are condensed per phase by
    phase by phase (:class:`~anisorotor.equations.PeriodicSystem`) and expanded in ``harmonics``
    Fourier terms of ``2 phi``.  ``equations``: the rotor's equations to pack instead of its own (a reduced
    system whose first coordinates are the disks' ``zeta, eta``,
    :meth:`anisorotor.reduction.time_histories.Reduction.equations`).

    Examples
    --------
    >>> from anisorotor import load_case
    >>> c = compile_model(load_case("model1"))
    >>> c.n, c.H, c.disk_nodes
    (4, 0, [1])
    """
    # the time integration is written in the rotating frame; a journal bearing's film is its nonlinear force
    rotor = None if is_equations(model) else model.with_nonlinear_journals()
    eq = as_equations(rotor if rotor is not None else model, "rotating") if equations is None else equations
    disks = list(rotor.disks) if rotor is not None else []
    if isinstance(eq, PeriodicSystem):  # massless anisotropic bearings: condensed per phase, Fourier series
        if any(phase.parse(k)[3] is not None for k in eq.full.mats):
            raise ValueError("cracks: a switching (gasch or response) crack on a massless shaft is condensed phase by "
                             "phase, and its Fourier series would smooth the switch; use a distributed shaft "
                             "([model] shaft = \"distributed\"), where the integrator takes the switch itself")
        harm, suffixes, sys = _harmonics_from_phase_function(eq, harmonics)
    else:  # time-invariant, or with phase parts (bearings with mass, a crack on a distributed shaft): exact
        sys = eq
        if any(phase.parts(sys.mats, k) for k in ("M", "D1", "K2", "K3")):
            raise NotImplementedError("simulate: only D0, K0 and K1 may vary with the phase")
        harm, suffixes = _harmonics_from_system(sys)
    da = external_damping_coefficient(rotor) if rotor is not None else 0.0
    n = sys.n
    m = sys.mats["M"]
    minv = np.linalg.inv(m)
    nh = len(suffixes)
    blocks: list[np.ndarray] = []
    for key in ("D0", "K0", "K1"):
        blocks += list(harm[key])
    full = np.array(blocks + [sys.mats["D1"], sys.mats["K2"], sys.mats["K3"]])
    mats = np.ascontiguousarray(np.einsum("ij,hjk->hik", minv, full))
    f = sys.forces
    vec_list = [f["f2"] if unbalance else 0 * f["f2"], f["f3"] if unbalance else 0 * f["f3"],
                f["f1"] if unbalance else 0 * f["f1"], f["g_c"] if gravity else 0 * f["g_c"],
                f["g_s"] if gravity else 0 * f["g_s"]]
    vecs = np.ascontiguousarray(np.array(vec_list) @ minv.T)
    contacts = list(rotor.contacts) if rotor is not None else []
    disk_table, smat = _disk_tables(sys, disks, full, nh, da, unbalance, {c.node for c in contacts})
    theta = float(sum(d.polar_inertia for d in disks)) if disks else 1.0
    mean_mats = dict(sys.mats)
    for key in ("D0", "K0", "K1"):
        mean_mats[key] = harm[key][0]
        for part in phase.parts(mean_mats, key):
            del mean_mats[part]
    mean = LinearSystem(mean_mats, dict(sys.forces), sys.dofs, sys.expand, sys.frame, sys.all_dofs)
    cont, cmin = _pack_contacts(contacts, sys.dofs, minv)
    return _with_gates(rotor, suffixes, Compiled(sys, n, nh - 1, np.empty((0, 4)), mats, vecs, smat, disk_table,
                                                 theta, [d.node for d in disks], mean, bool(gravity), bool(unbalance),
                                                 cont, cmin, [c.node for c in contacts],
                                                 **_pack_journals(rotor, sys.dofs, minv, equations)))


def _disk_tables(sys, disks, full, nh, da, unbalance, touching):
    """The kernels' ``disk`` table (each disk's coordinates, eccentricity and stop; a disk in a stator contact,
    one of ``touching``, runs through it: no stop at its clearance) and ``smat``, the shaft's force on each disk
    (rows zeta, eta of each disk of the matrices ``full``), less the disk's own terms.
    """
    idx, drow = [], []
    for d in disks:
        iz, ie = sys.dofs.index((d.node, "zeta")), sys.dofs.index((d.node, "eta"))
        idx += [iz, ie]
        c, s = math.cos(d.eccentricity_angle), math.sin(d.eccentricity_angle)
        e = d.eccentricity if unbalance else 0.0
        stop = d.clearance if d.clearance is not None and d.node not in touching else np.inf
        drow.append([iz, ie, e * c, e * s, stop])
    nd = len(disks)
    smat = np.zeros((3 * nh + 3, max(2 * nd, 1), sys.n))
    if nd:
        smat[:, : 2 * nd, :] = full[:, idx, :]
        smat[3 * nh:, :, :] = 0.0  # D1, K2, K3 rows at a disk are its own inertia (Eqs. 2.71, 2.75)
        for k in range(nd):
            r = slice(2 * k, 2 * k + 2)
            cols = np.array([drow[k][0], drow[k][1]], dtype=np.intp)  # the disk's two node coordinates
            smat[0, r][:, cols] -= da * np.eye(2)  # external damping D_a acts on S, not via the shaft
            smat[2 * nh, r][:, cols] -= da * SKEW  # and its C_a = Omega d_a SKEW (Eq. 2.66)
    return np.array(drow, dtype=float).reshape(nd, 5), np.ascontiguousarray(smat)


def _pack_contacts(contacts, dofs, minv):
    """The kernels' ``cont`` and ``cmin`` (:mod:`anisorotor.numerics.time_kernels`) of the stator contacts."""
    n = minv.shape[0]
    cont, cmin = np.zeros((len(contacts), 9)), np.zeros((len(contacts), 2, n))
    for k, c in enumerate(contacts):
        if (c.node, "zeta") not in dofs:
            raise ValueError(f"contacts.{k}.node: node {c.node} has no mass of its own in these equations (a "
                             "massless shaft keeps only the coordinates of its disks, point masses and bearings "
                             "with mass); put the contact at one of those, or use [model] shaft = \"distributed\"")
        iz, ie = dofs.index((c.node, "zeta")), dofs.index((c.node, "eta"))
        cont[k] = [iz, ie, c.clearance, c.stiffness, c.damping, c.friction, c.radius, c.slip_velocity,
                   CONTACT_GAP]
        cmin[k] = minv[:, [iz, ie]].T
    return np.ascontiguousarray(cont), np.ascontiguousarray(cmin)


def _pack_journals(rotor, dofs, minv, equations=None):
    """The kernels' ``jour`` and ``jmin`` (:mod:`anisorotor.numerics.time_kernels`) of the journal bearings, and
    the bearings, as :class:`Compiled`'s fields (``equations``: other equations packed instead of the rotor's,
    refused with journal bearings).
    """
    journals = [b for b in (rotor.bearings if rotor is not None else []) if isinstance(b, JournalBearing)]
    if not journals:
        return {"jour": np.zeros((0, 6)), "jmin": np.zeros((0, 2, minv.shape[0])), "journals": []}
    if equations is not None:
        raise ValueError("reduce: a rotor on journal bearings is integrated on its equations as they are (the "
                         "film's force needs the journals' own coordinates)")
    rows, cols = [], []
    for k, b in enumerate(rotor.bearings):
        if not isinstance(b, JournalBearing):
            continue
        if (b.node, "zeta") not in dofs:
            raise ValueError(f"bearings.{k}.mass: the journal at node {b.node} has no mass of its own (a massless "
                             "shaft's node is condensed out), and its film's force needs its coordinates; give the "
                             "bearing a mass (the journal's) or use [model] shaft = \"distributed\"")
        iz, ie = dofs.index((b.node, "zeta")), dofs.index((b.node, "eta"))
        rows.append([iz, ie, 0.5 * b.diameter, b.length, b.clearance, b.viscosity])
        cols.append(minv[:, [iz, ie]].T)
    return {"jour": np.ascontiguousarray(np.array(rows, dtype=float)), "jmin": np.ascontiguousarray(np.array(cols)),
            "journals": journals}


def check_budget(steps: float, record_bytes: float, key: str) -> None:
    """Refuse, naming ``key``, a run that would take more than MAX_STEPS steps (runs x steps)
    or more than MAX_RECORD_BYTES for its records: a typo must not hang or fill the memory.
    """
    if steps > MAX_STEPS:
        raise ValueError(f"{key}: the run would take {steps:.3g} integration steps (all runs), more than "
                         f"{MAX_STEPS:.0e}; shorten it or use fewer runs")
    if record_bytes > MAX_RECORD_BYTES:
        raise ValueError(f"{key}: the records would need {record_bytes / 2**30:.1f} GiB; record less often, "
                         "shorten the run or use fewer runs")


def default_step(comp: Compiled, speeds, points_per_period: float = 40.0) -> float:
    """``2 pi / (points_per_period * omega_max)``: omega_max the largest |lambda| of the state
    matrix at ``speeds`` (phase-mean matrices), or twice the top speed if larger.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> c = compile_model(load_case("model1"))
    >>> round(default_step(c, [0.0, 100.0]), 7)
    0.0001409
    """
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    sys = _touching(comp.mean, comp.cont)
    if comp.journals:  # each film linearized at each speed (at rest: none)
        a = np.stack([_with_films(sys, comp, w).state_matrix(w) for w in speeds if w > 0] or [sys.state_matrix(0.0)])
    else:
        a = sys.state_matrix(speeds)
    wmax = float(np.max(np.abs(np.linalg.eigvals(a))))
    wmax = max(wmax, 2.0 * float(np.max(np.abs(speeds))), 1e-9)
    return 2.0 * np.pi / (points_per_period * wmax)


# --------------------------------------------------------------------------- harmonic solution
@dataclass
class HarmonicResponse:
    """Steady response of a time-invariant system at constant speed, solved directly.

    In the rotating frame the unbalance (and its external damping) is a constant force,
    ``C(Omega) q_u = Omega^2 f2 + Omega f1``; gravity ``g_c cos phi + g_s sin phi =
    Re[(g_c - i g_s) e^{i phi}]`` gives ``(-Omega^2 M + i Omega D + C) Q = g_c - i g_s``.
    In the fixed frame ``z + i y = (zeta + i eta) e^{i phi}``: the unbalance whirls at
    Omega, gravity gives a static sag and a 2 Omega component.
    """

    speed: float
    q_unbalance: np.ndarray
    q_gravity: np.ndarray  # complex amplitude Q
    dofs: list

    def state(self, angle: float = 0.0) -> np.ndarray:
        """(q, q') at rotation angle ``angle``."""
        e = np.exp(1j * angle)
        q = self.q_unbalance + (self.q_gravity * e).real
        v = (1j * self.speed * self.q_gravity * e).real
        return np.concatenate([q, v])

    def disk_components(self, node: int) -> dict:
        """Fixed-frame complex amplitudes of ``z + i y`` at orders 0, 1 and 2 of Omega, and of z alone."""
        iz, ie = self.dofs.index((node, "zeta")), self.dofs.index((node, "eta"))
        ru = self.q_unbalance[iz] + 1j * self.q_unbalance[ie]
        qz, qe = self.q_gravity[iz], self.q_gravity[ie]
        a = 0.5 * (qz + 1j * qe)  # e^{i phi} part of zeta + i eta
        b = 0.5 * (np.conj(qz) + 1j * np.conj(qe))  # e^{-i phi} part
        # z = Re(z + i y): amplitudes of z at 1 and 2 Omega
        return {"static": b, "order1": ru, "order2": a, "z1": abs(ru), "z2": abs(a)}

    def rotating_harmonics(self, node: int):
        """Coefficients of ``e^(i m phi)``, ``m = -1, 0, 1``, of ``zeta`` and ``eta`` at ``node`` (unbalance: the
        constant part; gravity: ``Re(Q e^(i phi))``), in the form :func:`anisorotor.periodic_response` uses.
        """
        out = []
        for name in ("zeta", "eta"):
            i = self.dofs.index((node, name))
            g = self.q_gravity[i]
            out.append(np.array([0.5 * np.conj(g), self.q_unbalance[i], 0.5 * g]))
        return out[0], out[1]

    def disk_harmonics(self, node: int, orders: int = 3) -> list:
        """Fixed-frame ``z``, ``y`` harmonics at ``node``, orders 0..``orders``: ``[{"order": p, "z": [amplitude,
        phase], "y": [...]}]`` (one-sided amplitudes in m, ``z = A cos(p phi + theta)``; order 0 static),
        the form of :meth:`anisorotor.analysis.response.SteadyStateResult.to_dict`.
        """
        zeta, eta = self.rotating_harmonics(node)
        z, y = fixed_frame_harmonics(zeta, eta, orders)
        return harmonic_table(z, y)

    def _labels(self):
        return [f"{node}:{name}" for node, name in self.dofs]

    def to_dict(self) -> dict:
        """Plain data: the speed, and per coordinate the constant (unbalance) part and the complex
        amplitude of the gravity part (real and imaginary).
        """
        return {"speed": self.speed, "dofs": self._labels(), "q_unbalance": self.q_unbalance.tolist(),
                "q_gravity_real": self.q_gravity.real.tolist(), "q_gravity_imag": self.q_gravity.imag.tolist()}

    def to_xarray(self):
        """Dataset with dim ``dof`` (labels ``node:name``, rotating frame)."""
        import xarray as xr

        return xr.Dataset({"q_unbalance": ("dof", self.q_unbalance, {"long_name": "constant part (unbalance)"}),
                           "q_gravity_real": ("dof", self.q_gravity.real),
                           "q_gravity_imag": ("dof", self.q_gravity.imag)},
                          coords={"dof": self._labels()}, attrs={"speed": self.speed, "speed_units": "rad/s"})

    def plot(self, ax=None, revolutions: float = 1.0, **kw):
        """The steady fixed-frame orbit (y against z) of every disk node over ``revolutions``, into ``ax``
        or a new figure; returns the Figure and saves nothing.
        """
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(5, 5)) if ax is None else (ax.figure, ax)
        phi = np.linspace(0.0, 2 * np.pi * revolutions, 400)
        for node in sorted({n for n, name in self.dofs if name == "zeta"}):
            iz, ie = self.dofs.index((node, "zeta")), self.dofs.index((node, "eta"))
            zeta = self.q_unbalance[iz] + (self.q_gravity[iz] * np.exp(1j * phi)).real
            eta = self.q_unbalance[ie] + (self.q_gravity[ie] * np.exp(1j * phi)).real
            z, y = zeta * np.cos(phi) - eta * np.sin(phi), zeta * np.sin(phi) + eta * np.cos(phi)  # Eq. 2.4
            ax.plot(z, y, label=f"node {node}", **kw)
        ax.set_xlabel("z [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.legend(fontsize=8)
        return fig


def one_sided(c: np.ndarray):
    """One-sided amplitudes and phases (rad) of fixed-frame coefficients ``c_p``, ``p = 0..P`` (last axis):
    ``2 |c_p|`` and ``arg c_p`` for ``p >= 1``; ``|c_0|`` and 0 or pi (its sign) for the static part.
    """
    c = np.asarray(c, dtype=complex)
    amp = 2.0 * np.abs(c)
    amp[..., 0] = np.abs(c[..., 0])
    phase = np.angle(c)
    phase[..., 0] = np.where(c[..., 0].real < 0, np.pi, 0.0)
    return amp, phase


def harmonic_table(z, y) -> list:
    """``[{"order": p, "z": [amplitude, phase], "y": [amplitude, phase]}, ...]`` from coefficients (P + 1,)."""
    az, pz = one_sided(z)
    ay, py = one_sided(y)
    return [{"order": p, "z": [float(az[p]), float(pz[p])], "y": [float(ay[p]), float(py[p])]}
            for p in range(len(az))]


def harmonic_response(model, speed: float, gravity: bool = True, unbalance: bool = True) -> HarmonicResponse:
    """Solve the steady constant-speed response of a time-invariant system directly.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> h = harmonic_response(load_case("model1"), 50.0, gravity=False)
    >>> r = h.disk_components(1)["z1"]  # eps (W/w)^2 / |1 - (W/w)^2| for a Jeffcott-like disk
    >>> bool(3e-5 < r < 6e-5)
    True
    """
    comp = model if isinstance(model, Compiled) else compile_model(model, gravity, unbalance)
    if comp.H:
        raise ValueError("harmonic_response: the system is periodic (anisotropic bearings)")
    sys = comp.system
    m = sys.mats["M"]
    c = sys.stiffness(speed)
    d = sys.damping(speed)
    mv = m  # vecs hold M^-1 f: undo
    f = comp.vecs @ mv.T
    qu = np.linalg.solve(c, speed**2 * f[0] + speed * f[2])
    qg = np.linalg.solve(-speed**2 * m + 1j * speed * d + c, f[3] - 1j * f[4])
    return HarmonicResponse(float(speed), qu, qg, sys.dofs)


def _touching(sys: LinearSystem, cont: np.ndarray) -> LinearSystem:
    """``sys`` with each stator contact's stiffness and damping added at its coordinates, in both directions:
    the fastest the rotor moves while it touches (for the step size).
    """
    if not len(cont):
        return sys
    mats = dict(sys.mats, K0=sys.mats["K0"].copy(), D0=sys.mats["D0"].copy())
    for c in cont:
        for i in (int(c[0]), int(c[1])):
            mats["K0"][i, i] += c[3]
            mats["D0"][i, i] += c[4]
    return LinearSystem(mats, dict(sys.forces), sys.dofs, sys.expand, sys.frame, sys.all_dofs)


def _with_films(sys: LinearSystem, comp: Compiled, speed: float) -> LinearSystem:
    """``sys`` with each journal film's largest linearized stiffness and damping at ``speed`` added at its
    coordinates in both directions (for the step size, as :func:`_touching`).
    """
    mats = dict(sys.mats, K0=sys.mats["K0"].copy(), D0=sys.mats["D0"].copy())
    for b, row in zip(comp.journals, comp.jour):
        lin = b.linearized(speed)
        k, c = np.abs(lin.stiffness_matrix()).max(), np.abs(lin.damping_matrix()).max()
        for i in (int(row[0]), int(row[1])):
            mats["K0"][i, i] += k
            mats["D0"][i, i] += c
    return LinearSystem(mats, dict(sys.forces), sys.dofs, sys.expand, sys.frame, sys.all_dofs)


# --------------------------------------------------------------------------- result
@dataclass(frozen=True)
class ContactInterval:
    """Touches of one stator contact, each less than the run's ``contact_gap`` s after the last.

    ``node`` the contact's node (``disk``: a disk's node); ``start_time``, ``end_time`` (s) and the speeds
    then (rad/s); ``max_penetration`` (m) the deepest ``r - clearance`` and ``max_force`` (N) the largest
    normal force, both at the accepted steps; ``touches`` the separate touches in it.
    """

    node: int
    disk: bool
    start_time: float
    end_time: float
    start_speed: float
    end_speed: float
    max_penetration: float
    max_force: float
    touches: int

    def to_dict(self) -> dict:
        out: dict = {("disk" if self.disk else "node"): self.node}
        out.update({k: getattr(self, k) for k in ("start_time", "end_time", "start_speed", "end_speed",
                                                    "max_penetration", "max_force", "touches")})
        return out


_CONTACT_UNITS = {"start_time": "s", "end_time": "s", "start_speed": "rad/s", "end_speed": "rad/s",
                  "max_penetration": "m", "max_force": "N", "touches": "1"}


def _contact_variables(contacts: list) -> dict:
    """The contact intervals as (run, contact_interval) variables, NaN (node -1) past a run's last."""
    m = max((len(r) for r in contacts), default=0)
    out = {}
    node = np.full((len(contacts), m), -1, dtype=np.int64)
    for b, run in enumerate(contacts):
        node[b, : len(run)] = [c.node for c in run]
    out["contact_node"] = (("run", "contact_interval"), node, {"long_name": "node of the stator contact"})
    for key, unit in _CONTACT_UNITS.items():
        v = np.full((len(contacts), m), np.nan)
        for b, run in enumerate(contacts):
            v[b, : len(run)] = [getattr(c, key) for c in run]
        out[f"contact_{key}"] = (("run", "contact_interval"), v, {"units": unit})
    return out


@dataclass
class SimulationResult:
    """Time histories of one run or a batch of runs (first axis ``run``).

    Attributes
    ----------
    time : ndarray (R, S)   seconds (NaN past the end of a run)
    zeta, eta : ndarray (R, S, disks)   rotating-frame disk displacements, m
    angle, speed : ndarray (R, S)   phi (rad) and Omega (rad/s)
    status : list of str   "completed", "diverged", "reached stop speed", "non-finite", ...
    peak_amplitude, peak_speed, peak_time : ndarray (R, disks)
        largest radial amplitude sqrt(y^2 + z^2) over every step, and when; infinite for a run whose state
        left the floating-point range ("non-finite", which counts as diverged).
    end_time, end_speed : ndarray (R,)   where each run stopped
    basis : int   coordinates of the reduced equations integrated (0: the equations as they are)
    reduction_estimate : ndarray (R,) or None
        reduced runs: largest change of the disk histories from the next smaller basis, relative to their
        largest amplitude (the a-posteriori estimate of the reduction, ``simulate(reduce=...)``)
    steps : ndarray (R,) or None
        ``method="newmark"``: the steps each run was integrated in (the error control's choice)
    step_estimate : ndarray (R,) or None
        ``method="newmark"``: largest change of the disk histories from the run with half as many steps,
        relative to their largest amplitude (about 3 times the run's own error, :mod:`~anisorotor.timedomain.implicit`)
    contacts : list of list of ContactInterval
        Each run's touches of its stator contacts (:mod:`anisorotor.model.contacts`), touches less than
        ``contact_gap`` s apart in one interval (an empty list for a rotor without contacts).
    """

    time: np.ndarray
    zeta: np.ndarray
    eta: np.ndarray
    angle: np.ndarray
    speed: np.ndarray
    status: list
    peak_amplitude: np.ndarray
    peak_speed: np.ndarray
    peak_time: np.ndarray
    end_time: np.ndarray
    end_speed: np.ndarray
    disk_nodes: list
    limit: float
    mode: str
    params: dict = field(default_factory=dict)
    state: np.ndarray | None = None  # (R, S, 2n) when record="state"
    eccentricity: np.ndarray | None = None
    limits: np.ndarray | None = None  # each disk's bound (m): its safety bearing's clearance, limit or the bound
    basis: int = 0  # coordinates of the reduced equations integrated (0: not reduced)
    reduction_estimate: np.ndarray | None = None  # (R,): the change from the next smaller basis (reduced runs)
    steps: np.ndarray | None = None  # (R,): newmark runs' steps
    step_estimate: np.ndarray | None = None  # (R,): their change from the run with half as many steps
    contacts: list = field(default_factory=list)  # (R,) lists of ContactInterval: each run's stator contacts

    def __post_init__(self):
        # a state that overflowed has no finite peak: inf, not the 0 it was never raised from
        for run, s in enumerate(self.status):
            if s == "non-finite":
                self.peak_amplitude[run] = np.inf

    @property
    def z(self):
        """Fixed-frame z (Eq. 2.4): zeta cos phi - eta sin phi."""
        c, s = np.cos(self.angle)[..., None], np.sin(self.angle)[..., None]
        return self.zeta * c - self.eta * s

    @property
    def y(self):
        """Fixed-frame y (Eq. 2.4): zeta sin phi + eta cos phi."""
        c, s = np.cos(self.angle)[..., None], np.sin(self.angle)[..., None]
        return self.zeta * s + self.eta * c

    @property
    def radial(self):
        return np.hypot(self.zeta, self.eta)

    @property
    def diverged(self) -> np.ndarray:
        """Each run stopped as diverged: past its limit, or its state out of floating-point range."""
        return np.array([s in ("diverged", "non-finite") for s in self.status])

    @property
    def n_runs(self) -> int:
        return self.time.shape[0]

    def to_dict(self, run: int = 0) -> dict:
        """Plain data of one run (what ``anisorotor simulate --json`` prints): status, peaks, where it ended."""
        div = bool(self.diverged[run])
        return {
            "mode": self.mode, "status": self.status[run],
            "disk_nodes": list(self.disk_nodes),
            "peak_amplitude": self.peak_amplitude[run].tolist(),
            "peak_speed": self.peak_speed[run].tolist(),
            "peak_time": self.peak_time[run].tolist(),
            "diverged": div,
            "diverged_at_time": float(self.end_time[run]) if div else None,
            "diverged_at_speed": float(self.end_speed[run]) if div else None,
            "end_time": float(self.end_time[run]), "end_speed": float(self.end_speed[run]),
            "limit": self.limit, **{k: v for k, v in self.params.items() if np.isscalar(v) or v is None},
            "basis": int(self.basis), "reduction_estimate": (float(self.reduction_estimate[run])
                                                            if self.reduction_estimate is not None else None),
            "steps": int(self.steps[run]) if self.steps is not None else None,
            "step_estimate": float(self.step_estimate[run]) if self.step_estimate is not None else None,
            "contacts": [c.to_dict() for c in self.contacts[run]] if self.contacts else [],
        }

    def to_xarray(self):
        """Labelled dataset with dims (run, sample, disk) whatever the number of runs; ``time`` is a
        (run, sample) coordinate, NaN past the end of a run that stopped early.

        Examples
        --------
        >>> from anisorotor import load_case
        >>> r = simulate(load_case("model1"), speed=50.0, duration=0.01)
        >>> ds = r.to_xarray()
        >>> sorted(ds.data_vars)[:4], ds["z"].dims
        (['angle', 'end_speed', 'end_time', 'eta'], ('run', 'sample', 'disk'))
        """
        import xarray as xr

        attrs = {"mode": self.mode, "limit_m": self.limit, "frame_note":
                 "zeta, eta rotating frame; z = zeta cos phi - eta sin phi, y = zeta sin phi + eta cos phi (Eq. 2.4)"}
        attrs.update({k: (int(v) if isinstance(v, bool) else v if v is not None else "none")
                      for k, v in self.params.items() if isinstance(v, (int, float, str)) or v is None})
        units = {"zeta": "m", "eta": "m", "z": "m", "y": "m", "radial": "m"}
        data = {"zeta": self.zeta, "eta": self.eta, "z": self.z, "y": self.y, "radial": self.radial}
        dims = ("run", "sample", "disk")
        vars_ = {k: (dims, v, {"units": units[k]}) for k, v in data.items()}
        vars_["angle"] = (("run", "sample"), self.angle, {"units": "rad"})
        vars_["speed"] = (("run", "sample"), self.speed, {"units": "rad/s"})
        vars_["peak_amplitude"] = (("run", "disk"), self.peak_amplitude, {"units": "m"})
        vars_["peak_speed"] = (("run", "disk"), self.peak_speed, {"units": "rad/s"})
        vars_["end_time"] = (("run",), self.end_time, {"units": "s"})
        vars_["end_speed"] = (("run",), self.end_speed, {"units": "rad/s"})
        vars_["status"] = (("run",), np.array(self.status, dtype=object))
        if self.reduction_estimate is not None:
            vars_["reduction_estimate"] = (("run",), self.reduction_estimate, {
                "long_name": "change of the disk histories from the next smaller basis (relative)"})
        if self.steps is not None and self.step_estimate is not None:
            vars_["steps"] = (("run",), self.steps, {"long_name": "integration steps (newmark's error control)"})
            vars_["step_estimate"] = (("run",), self.step_estimate, {
                "long_name": "change of the disk histories from the run with half as many steps (relative)"})
        attrs["basis"] = int(self.basis)
        if self.contacts:
            vars_.update(_contact_variables(self.contacts))
        ds = xr.Dataset(vars_, coords={"time": (("run", "sample"), self.time, {"units": "s"}),
                                       "disk": ("disk", np.array(self.disk_nodes), {"long_name": "disk node"}),
                                       "run": ("run", np.arange(self.n_runs))})
        ds.attrs.update({k: (np.asarray(v) if not isinstance(v, str) else v) for k, v in attrs.items()})
        return ds

    def plot(self, ax=None, run: int = 0, **kw):
        """Time history of the fixed-frame z of each disk with the speed on a second axis, into ``ax``
        or a new figure; returns the Figure and saves nothing
        (:func:`~anisorotor.plotting.time_domain.plot_time_history`).
        """
        return plot_time_history(self, ax, run=run, **kw)


# --------------------------------------------------------------------------- driver
def _as_array(x):
    return np.atleast_1d(np.asarray(x, dtype=float))


def simulate(model, operation=None, *, solver=None, saveat=None, events=None, **options) -> SimulationResult:
    """Integrate the forced response in time, composed of pieces or given as keywords.

    Parameters
    ----------
    model : Rotor or LinearSystem
    operation : ConstantSpeed, RunUp or Torque, optional
        How the rotor is driven (:mod:`anisorotor.timedomain.pieces`).
    solver : RK4, Dopri5 or Newmark, optional
        How the equations are integrated (default: Newmark on large rotors where it applies, else RK4).
    saveat : SaveAt, optional
        What a run keeps (default: the disks, every step, at most 200 000 records).
    events : Limit, optional
        The amplitude at which a run stops as diverged (default: each disk's clearance).
    **options
        The keywords of :func:`simulate_keywords` that no piece sets (``initial``, ``start_angle``, ``gravity``,
        ``unbalance``, ``reduce`` and a reduced run's ``accuracy``, ``progress``, ``compiled``); without an
        operation, every keyword there (the interface before the pieces, kept for one release).

    Examples
    --------
    >>> from anisorotor import load_case
    >>> from anisorotor.timedomain.pieces import RK4, RunUp
    >>> r = simulate(load_case("model1"), RunUp(accel=551.0, stop_speed=60.0), solver=RK4())
    >>> r.status, round(float(r.end_speed[0]))
    (['reached stop speed'], 60)
    """
    if operation is None:
        given = [name for name, x in (("solver", solver), ("saveat", saveat), ("events", events)) if x is not None]
        if given:
            raise ValueError(f"{given[0]}: goes with an operation (ConstantSpeed, RunUp or Torque)")
        return simulate_keywords(model, **options)
    pieces = keywords(operation, solver, saveat, events)
    twice = sorted(set(pieces) & set(options))
    if twice:
        raise ValueError(f"{twice[0]}: set by the pieces (operation, solver, saveat, events); give it once")
    return simulate_keywords(model, **pieces, **options)


def simulate_keywords(model, *, speed=None, accel=None, torque=None, start_speed: float = 0.0,
             stop_speed: float | None = None, duration: float | None = None, method: str | None = None,
             dt: float | None = None, points_per_period: float = 40.0, output_dt: float | None = None,
             max_records: int = 200_000, limit: float | None = None, initial="auto", start_angle: float = 0.0,
             gravity: bool = True, unbalance: bool = True, rtol: float | None = None, atol=None,
             record: str = "disks", progress=None, compiled: Compiled | None = None, reduce: bool | None = None,
             accuracy: float | None = None, contact_gap: float = CONTACT_GAP) -> SimulationResult:
    """Integrate the forced response in time, every choice a keyword (:func:`simulate` composes them of pieces).

    Parameters
    ----------
    model : Rotor or LinearSystem
    speed : float or array
        Constant speed(s) in rad/s; an array integrates a batch of runs together.
    accel : float
        Constant angular acceleration alpha (rad/s^2) from ``start_speed``; the run ends
        at ``stop_speed`` (or after ``duration``).
    torque : float or array
        Constant driving torque T_a (N m) from ``start_speed``: the speed is a state.
    duration : float
        Seconds (required for constant speed and torque unless ``stop_speed`` is given).
    method : {"rk4", "dopri5", "newmark"}, optional
        Fixed-step classical Runge-Kutta (the seed's), adaptive Dormand-Prince 5(4), or Newmark's average
        acceleration on the full sparse equations with its steps doubled until the disk histories change by at
        most ``accuracy`` (:mod:`~anisorotor.timedomain.implicit`: constant speed or acceleration, every coordinate with
        mass).  Default: newmark above :data:`~anisorotor.reduction.time_histories.REDUCE_ABOVE` states where it applies
        (a rotor with disks, no torque, ``reduce``, ``compiled``, ``dt``, ``rtol`` or ``atol`` not given), else rk4.
    dt : float
        RK4 step (default :func:`default_step`); the initial step for dopri5.
    output_dt : float
        Sampling of the records (a multiple of the step for RK4); default every step,
        thinned to at most ``max_records`` samples.
    limit : float, optional
        Radial amplitude (m) of any disk at which a run stops as diverged; default: each disk's
        ``clearance`` (its safety bearing), :data:`DIVERGENCE_BOUND` for a disk without one.
    initial : "auto", "rest", "static", "harmonic" or array
        ``auto``: the harmonic steady state at the (start) speed for time-invariant
        systems (steady running before the run starts), else the quasi-static
        deflection at the start speed.
    record : {"disks", "state"}
        Also keep the full state (q, q') with ``"state"``.
    progress : callable(done, total) or None
    reduce : bool, optional
        Integrate on a modal basis with error control (:class:`~anisorotor.reduction.time_histories.Reduction`): the
        basis grows until the disk histories change by at most ``accuracy`` (default
        :data:`~anisorotor.reduction.time_histories.REDUCE_ACCURACY`, relative to their largest amplitude) from those
        of the next smaller basis on the same steps; the result's ``basis`` and ``reduction_estimate`` say
        what it took.  Default: above :data:`~anisorotor.reduction.time_histories.REDUCE_ABOVE` states (a rotor with
        disks, not under a driving torque, not packed already) where the default ``method`` is not newmark;
        False: the equations as they are (rk4 unless ``method`` says otherwise).
    accuracy : float, optional
        The relative change of the disk histories at which a reduced run's basis, or a newmark run's steps,
        stop growing (default 1e-3).
    contact_gap : float
        Seconds after which a stator contact's next touch opens a new contact interval (default
        :data:`CONTACT_GAP`).  Contacts (:mod:`anisorotor.model.contacts`): by rk4 or dopri5, not reduced.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> r = simulate_keywords(load_case("model1"), accel=551.0, start_speed=0.0, stop_speed=60.0)
    >>> r.status, round(float(r.end_speed[0]))
    (['reached stop speed'], 60)
    """
    opts = RunOptions(**{k: v for k, v in locals().items() if k not in ("model", "compiled", "reduce", "accuracy")})
    model = _at_constant_speed(model, speed, accel, torque)
    reduce = _nonlinear_refusals(model, method, reduce, contact_gap)
    fm = _newmark_by_default(model, opts, reduce, compiled) if method is None else None
    if method == "newmark" or fm is not None:
        return _newmark(model, opts, dict(reduce=reduce, compiled=compiled),
                        NEWMARK_ACCURACY if accuracy is None else accuracy, fm)
    opts = replace(opts, method=method or "rk4")
    reduced, eq = reduce_choice(model, reduce, compiled, torque)
    if reduced:
        return _reduced(model, eq, opts, REDUCE_ACCURACY if accuracy is None else accuracy)
    if accuracy is not None:
        raise ValueError(f"accuracy: sets a reduced or newmark run's accuracy, and this run is neither (by default "
                         f"only above {REDUCE_ABOVE} states, with disks and no driving torque; in Python reduce=True "
                         "or method='newmark' forces one)")
    return _run(_compiled(model, compiled, gravity, unbalance, eq), opts)


def _nonlinear_refusals(model, method, reduce, gap):
    """What a rotor with nonlinear parts does not take, as one line naming the key; returns ``reduce`` (False for
    such a rotor: its equations are integrated as they are).  Stator contacts: a modal basis of the linear rotor
    does not bound the contact's error; a crack opened by the response (``breathing = "response"``): the strain at
    the crack is read from its element's coordinates, which a modal basis does not keep; a journal bearing's film
    force needs the journal's own coordinates.  Newmark's route takes linear equations only.
    """
    if not (isinstance(gap, (int, float)) and math.isfinite(gap) and gap > 0):
        raise ValueError(f"contact_gap: must be a positive number of seconds, got {gap!r}")
    cracks = [k for k, c in enumerate(getattr(model, "cracks", None) or []) if c.breathing == "response"]
    journals = [k for k, b in enumerate(getattr(model, "bearings", None) or []) if isinstance(b, JournalBearing)]
    part = ("this rotor has stator contacts" if getattr(model, "contacts", None) else
            f"crack {cracks[0]} opens on the strain of the response (breathing = \"response\")" if cracks else
            f"bearing {journals[0]} is a journal bearing, its film a nonlinear force" if journals else None)
    if part is None:
        return reduce
    if method == "newmark":
        raise ValueError(f"method: newmark integrates linear equations, and {part}; method='rk4' or 'dopri5'")
    if reduce:
        raise ValueError(f"reduce: {part}, integrated on the rotor's own coordinates; reduce=False")
    return False


def _run(comp, o: RunOptions, initial=None, progress=None) -> SimulationResult:
    """One integration of packed equations with the options ``o`` of :func:`simulate` (``initial`` and
    ``progress`` replace theirs where given).
    """
    op = operation(comp, speed=o.speed, accel=o.accel, torque=o.torque, start_speed=o.start_speed,
                   stop_speed=o.stop_speed, duration=o.duration)
    solver = Solver.make(comp, op, o.method, o.dt, o.points_per_period, o.rtol, o.atol)
    y0, init = initial_state(comp, op, o.initial if initial is None else initial, o.start_angle)
    out = Recorder.make(comp, op, solver, o.output_dt, o.max_records, o.record, y0)
    events = Events.make(comp, op, o.limit, y0, o.contact_gap)
    solver.run(comp, op, y0, out, events, o.progress if progress is None else progress)
    return _result(comp, op, solver, out, events, y0, dict(gravity=o.gravity, unbalance=o.unbalance,
                                                           accel=o.accel, torque=o.torque, speed=o.speed,
                                                           init=init))


def _reduced(model, eq, o: RunOptions, accuracy) -> SimulationResult:
    """A run on the smallest basis of a :class:`~anisorotor.reduction.time_histories.Reduction` whose disk histories
    change
    by at most ``accuracy`` (relative to their largest amplitude) from those of the next smaller basis, on the
    same steps.
    """
    if not (np.isfinite(accuracy) and accuracy > 0):
        raise ValueError(f"accuracy: must be a positive relative change, got {accuracy}")
    red = Reduction(model, eq)
    op = operation(None, speed=o.speed, accel=o.accel, torque=None, start_speed=o.start_speed,
                   stop_speed=o.stop_speed, duration=o.duration)
    speeds = np.unique(op.bounds)
    comps, steps, runs = {}, {}, {}

    def comp(lv):
        if lv not in comps:
            comps[lv] = compile_model(model, o.gravity, o.unbalance,
                                      equations=red.equations(red.sizes[lv]))
            steps[lv] = default_step(comps[lv], speeds, o.points_per_period)
        return comps[lv]

    def run(lv, h, quiet):
        if (lv, h) not in runs:
            c = comp(lv)
            start = o.initial if isinstance(o.initial, str) else red.project_state(red.sizes[lv],
                                                                                      o.initial)
            runs[lv, h] = _run(c, replace(o, dt=h), start, (lambda *a: None) if quiet else None)
        return runs[lv, h]

    found: dict = {}

    def settle(lv: int, idx: np.ndarray) -> np.ndarray:
        comp(lv), comp(lv - 1)
        h = o.dt if o.dt is not None else min(steps[lv], steps[lv - 1])
        cur, prev = run(lv, h, False), run(lv - 1, h, True)
        est = _history_change(cur, prev) if red.sizes[lv] < red.space.n else np.zeros(cur.n_runs)
        found.update(level=lv, result=cur, estimate=est)
        return np.array([np.all(est <= accuracy)])

    climb(len(red.sizes) - 1, red.start(float(np.max(speeds))), 1, settle)
    lv, cur, est = found["level"], found["result"], found["estimate"]
    cur.basis, cur.reduction_estimate = comps[lv].n, est
    cur.params["accuracy"] = float(accuracy)
    if cur.state is not None:
        t = red.basis(red.sizes[lv])
        cur.state = np.concatenate([cur.state[..., :t.shape[1]] @ t.T, cur.state[..., t.shape[1]:] @ t.T], axis=-1)
    return cur


def _newmark_refusals(model, o: RunOptions, other, accuracy) -> None:
    """One line naming the key of what ``method="newmark"`` does not take."""
    why = {"torque": "a driving torque makes the speed a state, which the implicit route does not integrate; "
                     "method='rk4'" if o.torque is not None else None,
           "reduce": "newmark integrates the full sparse equations; reduce=True takes method='rk4' or 'dopri5'"
           if other["reduce"] else None,
           "compiled": "a packed model is for the explicit integrators" if other["compiled"] is not None else None,
           "dt": "newmark's step is its error control's (accuracy=...)" if o.dt is not None else None,
           "rtol": "only for method='dopri5'" if o.rtol is not None else None,
           "atol": "only for method='dopri5'" if o.atol is not None else None,
           "record": f"'disks' or 'state', got {o.record!r}" if o.record not in ("disks", "state") else None,
           "accuracy": f"must be a positive relative change, got {accuracy}"
           if not (np.isfinite(accuracy) and accuracy > 0) else None}
    for key, reason in why.items():
        if reason is not None:
            raise ValueError(f"{key}: {reason}")
    if is_equations(model):
        raise ValueError("method: newmark needs a rotor with disks (its error control measures their histories), "
                         "not equations; method='rk4'")


def _newmark_by_default(model, o: RunOptions, reduce, compiled):
    """The full model where ``method`` is not given and newmark is the default: above
    :data:`~anisorotor.reduction.time_histories.REDUCE_ABOVE` states, a rotor with disks, none of ``torque``,
    ``reduce``,
    ``compiled``, ``dt``, ``rtol``, ``atol``, and a rotor the full-model route takes (else None: rk4).
    """
    if (reduce is not None or compiled is not None or is_equations(model) or not getattr(model, "disks", None)
            or any(getattr(o, k) is not None for k in ("torque", "dt", "rtol", "atol"))
            or 2 * len(free_dofs(model)) <= REDUCE_ABOVE):
        return None
    try:
        fm = FullModel(model, o.gravity, o.unbalance)
    except ValueError:  # massless coordinates, a modal reduction asked for, modal damping: the reduced rk4
        return None
    return fm if 2 * fm.n > REDUCE_ABOVE else None


def _newmark(model, o: RunOptions, other, accuracy, fm=None) -> SimulationResult:
    """Runs of the full sparse equations by Newmark's average acceleration, each with its own error control
    (:func:`~anisorotor.timedomain.implicit.newmark_controlled`), as a :class:`SimulationResult`.
    """
    import warnings

    _newmark_refusals(model, o, other, accuracy)
    fm = FullModel(model, o.gravity, o.unbalance) if fm is None else fm
    op = operation(None, speed=o.speed, accel=o.accel, torque=None, start_speed=o.start_speed,
                   stop_speed=o.stop_speed, duration=o.duration)
    clear = np.array([d.clearance if d.clearance is not None else np.inf for d in model.disks], dtype=float)
    if o.limit is not None and not (np.isfinite(o.limit) and o.limit > 0):
        raise ValueError(f"limit: must be a positive length in m, got {o.limit}")
    limit = DIVERGENCE_BOUND if o.limit is None else float(o.limit)
    bounds = np.minimum(clear, DIVERGENCE_BOUND) if o.limit is None else np.full(clear.size, limit)
    init = o.initial
    if isinstance(init, str):
        init = ("harmonic" if fm.time_invariant else "static") if init == "auto" else init
        starts: list = [init] * op.runs
    else:
        x = np.broadcast_to(np.asarray(init, dtype=float), (op.runs, 2 * fm.n))
        starts = [(r[: fm.n], r[fm.n:]) for r in x]
    rec = {"state": o.record == "state", **({"output_dt": float(o.output_dt)} if o.output_dt is not None
                                               else {"max_records": int(o.max_records)})}
    if o.output_dt is not None:
        if not (np.isfinite(o.output_dt) and o.output_dt > 0):
            raise ValueError(f"output_dt: must be positive, got {o.output_dt}")
        cols = 2 * len(clear) + 2 * fm.n * rec["state"]
        check_budget(0, 8.0 * op.runs * (op.duration / o.output_dt + 3) * cols, "output_dt")
    runs = []
    for k in range(op.runs):
        motion = Motion(float(op.w0[k]), float(op.par[k, 2]), float(o.start_angle), float(op.duration),
                        float(op.par[k, 3]))
        runs.append(newmark_controlled(fm, motion, starts[k], accuracy, bounds, rec, o.progress))
        if runs[-1][1] > accuracy:
            warnings.warn(f"accuracy: newmark stopped at {runs[-1][0].steps} steps, its disk histories still "
                          f"changing by {runs[-1][1]:.2e} > {accuracy:g}", RuntimeWarning, stacklevel=3)
    if o.progress is not None:
        o.progress(1, 1)
    return _newmark_result(model, fm, op, runs, bounds, limit, replace(o, initial=init), accuracy)


def _newmark_result(model, fm, op, runs, bounds, limit, o, accuracy) -> SimulationResult:
    """The :class:`SimulationResult` of newmark runs (records padded with NaN to the longest)."""
    nd, b = len(model.disks), op.runs
    s = max(r.rec_t.size for r, _ in runs)
    t, d = np.full((b, s), np.nan), np.full((b, s, 2 * nd), np.nan)
    state = np.full((b, s, 2 * fm.n), np.nan) if runs[0][0].rec_state is not None else None
    ang, spd = np.full((b, s), np.nan), np.full((b, s), np.nan)
    for k, (r, _) in enumerate(runs):
        m = r.rec_t.size
        t[k, :m], d[k, :m] = r.rec_t, r.rec_disks
        w0, al = op.w0[k], op.par[k, 2]
        spd[k, :m], ang[k, :m] = w0 + al * r.rec_t, o.start_angle + w0 * r.rec_t + 0.5 * al * r.rec_t**2
        if state is not None:
            state[k, :m] = r.rec_state
    one = b == 1
    r0 = runs[0][0]
    revs = Motion(float(op.w0[0]), float(op.par[0, 2]), 0.0, op.duration).revolutions
    odt = o.output_dt if o.output_dt is not None else (r0.rec_t[1] if r0.rec_t.size > 1 else None)
    params = {"method": "newmark", "step": r0.h if one else None, "output_dt": odt, "duration": op.duration,
              "start_speed": float(op.w0[0]) if one else None, "accel": o.accel, "gravity": o.gravity,
              "unbalance": o.unbalance, "initial": o.initial if isinstance(o.initial, str) else "given",
              "accuracy": float(accuracy), "steps_per_revolution": r0.steps / revs if one and revs > 0 else None}
    if o.speed is not None:
        params["speed"] = float(op.w0[0]) if one else None
        params["speeds"] = op.w0
    ecc = np.array([d.eccentricity if o.unbalance else 0.0 for d in model.disks], dtype=float)
    peak, peak_w, peak_t = (np.array([getattr(r, x) for r, _ in runs]) for x in ("peak", "peak_w", "peak_t"))
    return SimulationResult(t, d[:, :, 0::2], d[:, :, 1::2], ang, spd, [r.status for r, _ in runs], peak, peak_w,
                            peak_t, np.array([r.t_end for r, _ in runs]), np.array([r.w_end for r, _ in runs]),
                            [dd.node for dd in model.disks], float(np.min(bounds, initial=limit)), op.mode, params,
                            state, ecc, bounds.copy(), steps=np.array([r.steps for r, _ in runs]),
                            step_estimate=np.array([e for _, e in runs]))


def _history_change(cur: SimulationResult, prev: SimulationResult) -> np.ndarray:
    """Largest change of the disks' ``zeta, eta`` from ``prev`` to ``cur`` per run, relative to the largest of
    ``cur`` (over the samples both hold).
    """
    s = min(cur.time.shape[1], prev.time.shape[1])
    a = np.concatenate([cur.zeta[:, :s], cur.eta[:, :s]], axis=-1)
    b = np.concatenate([prev.zeta[:, :s], prev.eta[:, :s]], axis=-1)
    scale = np.maximum(np.nanmax(np.abs(a), axis=(1, 2)), 1e-300)
    return np.nanmax(np.abs(a - b), axis=(1, 2)) / scale


# ------------------------------------------------------------------ the pieces of a simulation
@dataclass(frozen=True)
class RunOptions:
    """What a run is asked for: :func:`simulate_keywords`' keywords but the model, a packed model, ``reduce``
    and ``accuracy`` (which choose the route: :func:`_run`, :func:`_reduced` or :func:`_newmark`).
    """

    speed: object
    accel: object
    torque: object
    start_speed: float
    stop_speed: float | None
    duration: float | None
    method: str | None
    dt: float | None
    points_per_period: float
    output_dt: float | None
    max_records: int
    limit: float | None
    initial: object
    start_angle: float
    gravity: bool
    unbalance: bool
    rtol: float | None
    atol: object
    record: str
    progress: Callable[[int, int], None] | None
    contact_gap: float



def _at_constant_speed(model, speed, accel, torque):
    """A rotor with speed-tabulated coefficients, taken at its one constant speed; a run-up is refused
    (the integrator's matrices are polynomials in Omega, a table is not).
    """
    if hasattr(model, "with_nonlinear_journals"):  # the films are the integration's force, at every speed
        model = model.with_nonlinear_journals()
    if not getattr(model, "is_speed_dependent", False):
        return model
    speeds = np.unique(np.atleast_1d(np.asarray(speed, dtype=float))) if speed is not None else np.zeros(0)
    if accel is not None or torque is not None or speeds.size != 1:
        raise ValueError("speeds: a run-up, a driving torque or a batch of speeds with bearing coefficients "
                         "tabulated over speed is not supported (the time integration needs them as polynomials "
                         "in Omega); simulate one constant speed")
    return model.at_speed(float(speeds[0]))


def _compiled(model, compiled, gravity, unbalance, equations=None) -> Compiled:
    """The packed equations, with the loads asked for (a packed model given must carry the same);
    ``equations``: the model's, where assembled already.
    """
    if compiled is not None and (compiled.gravity, compiled.unbalance) != (bool(gravity), bool(unbalance)):
        raise ValueError(f"compiled: packed with gravity={compiled.gravity}, unbalance={compiled.unbalance}; "
                         f"asked for gravity={bool(gravity)}, unbalance={bool(unbalance)} (compile it again)")
    return compiled or compile_model(model, gravity, unbalance, equations=equations)


@dataclass
class Operation:
    """What the machine does: constant speed, constant acceleration or a driving torque.

    ``par`` (runs, 4) is what the kernels read per run: ``(torque?, T_a, alpha, stop speed)``;
    ``w0`` the start speeds; ``bounds`` the speeds the run can reach (for the step size).
    """

    mode: str
    par: np.ndarray
    w0: np.ndarray
    duration: float
    bounds: np.ndarray

    @property
    def runs(self) -> int:
        return self.w0.size


def operation(comp, *, speed=None, accel=None, torque=None, start_speed=0.0, stop_speed=None,
              duration=None) -> Operation:
    """The :class:`Operation` of exactly one of ``speed``, ``accel`` or ``torque``."""
    if sum(x is not None for x in (speed, accel, torque)) != 1:
        raise ValueError("simulate: give exactly one of speed, accel or torque")
    inf = np.inf
    if speed is not None:
        w0 = _as_array(speed)
        if np.any(w0 < 0) or not np.all(np.isfinite(w0)):
            raise ValueError("speed: must be finite and not negative")
        if duration is None:
            raise ValueError("duration: needed for a constant-speed run")
        zero = np.zeros(w0.size)
        op = Operation("constant speed", np.column_stack([zero, zero, zero, np.full(w0.size, inf)]), w0,
                       duration, np.concatenate([w0, [0.0]]))
    elif accel is not None:
        op = _run_up(accel, start_speed, stop_speed, duration)
    else:
        op = _driving_torque(comp, torque, start_speed, stop_speed, duration)
    if not (np.isfinite(op.duration) and op.duration > 0):
        raise ValueError(f"duration: must be a positive number of seconds, got {op.duration}")
    op.par = np.ascontiguousarray(op.par)
    return op


def _run_up(accel, start_speed, stop_speed, duration) -> Operation:
    """Constant angular acceleration from ``start_speed`` (Eq. 2.1), to ``stop_speed`` or for ``duration``."""
    if not np.isfinite(accel) or accel == 0:
        raise ValueError(f"accel: must be finite and non-zero, got {accel}")
    w0 = _as_array(start_speed)
    if stop_speed is not None:
        if (stop_speed - w0[0]) * accel <= 0:
            raise ValueError("stop_speed: an acceleration run must move towards it")
        dur = float(np.max((stop_speed - w0) / accel)) * (1 + 1e-9)
        duration = dur if duration is None else min(duration, dur)
    if duration is None:
        raise ValueError("duration: give a duration or a stop speed")
    b = w0.size
    wst = stop_speed if (stop_speed is not None and accel > 0) else np.inf
    par = np.column_stack([np.zeros(b), np.zeros(b), np.full(b, float(accel)), np.full(b, wst)])
    return Operation("constant acceleration", par, w0, duration, np.concatenate([w0, w0 + accel * duration, [0.0]]))


def _driving_torque(comp, torque, start_speed, stop_speed, duration) -> Operation:
    """A constant driving torque T_a: the speed is a state (Eqs. 2.79-2.81)."""
    ta = _as_array(torque)
    if not np.all(np.isfinite(ta)):
        raise ValueError("torque: must be finite")
    if duration is None:
        raise ValueError("duration: needed for a driving-torque run")
    b = ta.size
    par = np.column_stack([np.ones(b), ta, np.zeros(b), np.full(b, stop_speed if stop_speed is not None else np.inf)])
    top = stop_speed if stop_speed is not None else max(float(start_speed), 1.0) + float(
        np.max(np.abs(ta))) / comp.theta * duration
    return Operation("driving torque", par, np.full(b, float(start_speed)), duration,
                     np.array([float(start_speed), top, 0.0]))


@dataclass
class Solver:
    """The integrator: fixed-step RK4 (the seed's) or adaptive Dormand-Prince 5(4), and its step."""

    method: str
    h: float
    points_per_period: float
    rtol: float | None = None
    atol: np.ndarray | None = None

    @classmethod
    def make(cls, comp, op, method, dt, points_per_period, rtol, atol) -> "Solver":
        if method not in ("rk4", "dopri5"):
            raise ValueError(f"method: unknown integrator {method!r} (rk4, dopri5 or newmark)")
        if method == "rk4" and (rtol is not None or atol is not None):
            raise ValueError(f"{'rtol' if rtol is not None else 'atol'}: only for method='dopri5' (RK4 takes a "
                             "fixed step, dt)")
        h_auto = default_step(comp, np.unique(op.bounds), points_per_period)
        h = float(dt) if dt is not None else h_auto
        if not (np.isfinite(h) and h > 0):
            raise ValueError(f"dt: must be positive, got {dt}")
        w_max = 2.0 * np.pi / (points_per_period * h_auto)
        if method == "rk4" and h * w_max > RK4_LIMIT:
            raise ValueError(f"dt: {h:g} s is beyond the RK4 stability limit {RK4_LIMIT:g}/omega_max = "
                             f"{RK4_LIMIT / w_max:.3g} s (omega_max = {w_max:.4g} rad/s): the result would be "
                             "numerical blow-up, not the rotor's")
        check_budget(op.runs * op.duration / h, 0, "duration")
        if method == "rk4":  # end exactly on the duration: dt is an upper bound
            # at least one step: a run far shorter than a step (a duration of 1e-300 s) is one shorter step
            return cls(method, op.duration / max(1, math.ceil(op.duration / h - 1e-9)), points_per_period)
        n = comp.n
        if atol is None:
            wscale = max(float(np.max(op.bounds)), 1.0)
            atol = np.concatenate([np.full(n, 1e-12), np.full(n, 1e-12 * 2 * np.pi / h / points_per_period),
                                   [1e-10, 1e-10 * wscale]])
        else:
            atol = np.broadcast_to(np.asarray(atol, dtype=float), (2 * n + 2,)).copy()
        return cls(method, h, points_per_period, 1e-8 if rtol is None else float(rtol), atol)

    def run(self, comp, op, y, out, events, progress) -> None:
        b = op.runs
        hb = np.full(b, self.h)
        if self.method == "rk4":
            integrate_rk4(comp, y, events.t_end, events.status, op.par, hb, np.full(b, out.nsteps, dtype=np.int64),
                           np.full(b, out.stride, dtype=np.int64), events.limit, out.index, out.rec, out.nrec,
                           events.peak, events.peak_w, events.peak_t, progress, events.disk, events)
        else:
            disk = events.disk
            with _threads(b):
                _dopri_loop(comp, y, events.t_end, events.status, hb, np.full(b, float(op.duration)),
                            np.full(b, out.dt), disk, op.par, events.limit, self.rtol, self.atol, out.index,
                            out.rec, out.nrec, events.peak, events.peak_w, events.peak_t, 2000,
                            np.full(b, 1e-14 * op.duration), progress, op.duration, events)
        if progress is not None:
            progress(1, 1)


def initial_state(comp, op, initial, start_angle: float):
    """The start states (runs, 2n + 2): ``(q, q', phi, Omega)``, and the name of the start used.

    ``auto``: the harmonic steady state at the start speed for time-invariant
    systems, else the quasi-static deflection; ``rest``, ``static``, ``harmonic`` or an array.
    """
    n, b = comp.n, op.runs
    y = np.zeros((b, 2 * n + 2))
    y[:, 2 * n] = start_angle
    y[:, 2 * n + 1] = op.w0
    if not isinstance(initial, str):
        y[:, : 2 * n] = np.broadcast_to(np.asarray(initial, dtype=float), (b, 2 * n))
        return y, "given"
    init = ("harmonic" if comp.H == 0 and not comp.journals else "static") if initial == "auto" else initial
    if comp.journals and init == "harmonic":
        raise ValueError("initial: the harmonic start solves linear equations, and the journal bearings' film is "
                         "nonlinear; 'static' (their equilibrium, the default), 'rest' or an array")
    if comp.journals and init == "static":
        for k, (w, a) in enumerate(zip(op.w0, op.par[:, 2])):
            y[k, : 2 * n] = journal_equilibrium(comp, float(w), float(a), float(start_angle))
    elif init == "harmonic":
        if comp.H:
            raise ValueError("initial: the harmonic start needs a time-invariant system")
        for k in range(b):
            y[k, : 2 * n] = harmonic_response(comp, op.w0[k]).state(start_angle)
    elif init == "static":
        f = comp.vecs @ comp.mean.mats["M"].T
        for k, (w, a) in enumerate(zip(op.w0, op.par[:, 2])):
            p = w**2 * f[0] + a * f[1] + w * f[2] + math.cos(start_angle) * f[3] + math.sin(start_angle) * f[4]
            y[k, :n] = _static(comp, w, a, p)
    elif init != "rest":
        raise ValueError(f"initial: unknown {initial!r} (auto, rest, static, harmonic or an array)")
    return y, init


def _static(comp, w: float, a: float, p: np.ndarray) -> np.ndarray:
    """The quasi-static deflection ``C q = p`` of the phase-mean system; with cracks opened by the response, each
    open in ``C`` where the strain at its mouth in ``q`` is tensile (the gates iterated to agree with the
    deflection they give: a consistent start).
    """
    c0 = comp.mean.stiffness(w, a)
    q = np.linalg.solve(c0, p)
    rows = [h for h in range(comp.harm.shape[0]) if comp.harm[h, 3] >= 0]
    if not rows:
        return q
    m = comp.mean.mats["M"]
    nh = comp.harm.shape[0]
    tried = set()
    while True:
        open_ = tuple(h for h in rows if comp.gates[int(comp.harm[h, 3])] @ q > 0.0)
        if open_ in tried:  # the gates agree with the deflection (or cycle: the last one kept)
            return q
        tried.add(open_)
        c = c0 + sum(m @ (comp.mats[nh + h] + w * comp.mats[2 * nh + h]) for h in open_)  # mats hold M^-1 X
        q = np.linalg.solve(c, p)


def journal_equilibrium(comp: Compiled, speed: float, accel: float = 0.0, angle: float = 0.0) -> np.ndarray:
    """The quasi-static state ``(q, q')`` of packed equations with journal films at ``speed`` (rad/s) and
    rotation angle ``angle``: the state at rest in the fixed frame (``q' = -Omega S q``, no fixed-frame
    acceleration: ``q'' = -Omega^2 q - alpha S q``, ``S`` the pairwise skew) where the kernel's own forces
    balance, solved by Newton's method.  The journals start at their closed-form equilibrium under their static
    loads (:meth:`~anisorotor.model.journal.JournalBearing.equilibrium`), the rest of the rotor from the linear
    equations with the journals held there; the film's Jacobian is a central difference.  With two bearings
    (statically determinate loads) that start is the answer up to the shaft's own coupling.
    """
    if not speed > 0:
        raise ValueError(f"start_speed: {speed:g} rad/s: a journal bearing's film carries no load at rest (the "
                         "journal lies on the bearing); start above 0 rad/s, or give initial ('rest' or an array)")
    n = comp.n
    skew = pair_skew(comp.system.dofs)
    work = (np.empty(comp.harm.shape[0]), np.empty(n), np.empty(max(2 * comp.disk.shape[0], 1)), np.empty(n))
    system, _ = _tables(comp, comp.disk, None, (), 1)
    none = system[:10] + (np.zeros((0, 6)),) + system[11:]  # the same equations without the films
    rhs = interpreted(K._rhs)  # the kernel's own right-hand side, without compiling an entry of its own

    def residual(q, tables):
        y = np.r_[q, -speed * (skew @ q), angle, speed]
        dy = np.zeros_like(y)
        rhs(y, dy, tables, 0, 0.0, accel, work)
        return dy[n: 2 * n] + speed**2 * q + accel * (skew @ q)

    base = residual(np.zeros(n), none)
    lin = np.column_stack([residual(e, none) - base for e in np.eye(n)])  # the linear part is exact
    held = np.array([int(i) for row in comp.jour for i in row[:2]])
    q = np.zeros(n)
    c, s = math.cos(angle), math.sin(angle)
    for b, row in zip(comp.journals, comp.jour):
        z, yy = b.equilibrium(speed)
        q[int(row[0])], q[int(row[1])] = z * c + yy * s, -z * s + yy * c
    free = np.setdiff1d(np.arange(n), held)
    q[free] = np.linalg.solve(lin[np.ix_(free, free)], -base[free] - lin[np.ix_(free, held)] @ q[held])
    scale = float(np.min(comp.jour[:, 4]))
    for _ in range(50):
        r = residual(q, system)
        jac = lin.copy()
        for i, cl in zip(held, np.repeat(comp.jour[:, 4], 2)):
            d = 1e-7 * cl
            e = np.zeros(n)
            e[i] = d
            jac[:, i] = (residual(q + e, system) - residual(q - e, system)) / (2.0 * d)
        step = np.linalg.solve(jac, r)
        q -= step
        if np.max(np.abs(step[held])) <= 1e-13 * scale:
            return np.r_[q, -speed * (skew @ q)]
    raise ValueError(f"initial: no static equilibrium on the journal bearings found at {speed:g} rad/s (Newton's "
                     "method did not converge); give initial ('rest' or an array)")


@dataclass
class Recorder:
    """What is kept: the disks' (or the whole) state every ``stride`` steps (``dt`` s), into ``rec``."""

    record: str
    index: np.ndarray
    rec: np.ndarray
    nrec: np.ndarray
    stride: int
    dt: float
    nsteps: int

    @classmethod
    def make(cls, comp, op, solver, output_dt, max_records, record, y0) -> "Recorder":
        n = comp.n
        index = [int(v) for d in comp.disk for v in d[:2]]
        if record == "state":
            index = index + list(range(2 * n))
        elif record != "disks":
            raise ValueError(f"record: 'disks' or 'state', got {record!r}")
        index_arr = np.array(index + [2 * n, 2 * n + 1], dtype=np.int64)
        nsteps = int(math.ceil(op.duration / solver.h - 1e-9))
        if output_dt is None:
            stride = max(1, int(math.ceil(nsteps / max_records)))
            odt = stride * solver.h
        else:
            odt = float(output_dt)
            stride = max(1, int(round(odt / solver.h)))
            if solver.method == "rk4":
                solver.h = odt / stride  # the step divides the sampling interval
                nsteps = int(math.ceil(op.duration / solver.h - 1e-9))
        nrec_max = nsteps // stride + 3 if solver.method == "rk4" else int(math.ceil(op.duration / odt)) + 3
        check_budget(0, 8.0 * op.runs * nrec_max * (index_arr.size + 1), "output_dt")
        rec = np.full((op.runs, nrec_max, index_arr.size + 1), np.nan)
        rec[:, 0, :-1] = y0[:, index_arr]
        rec[:, 0, -1] = 0.0
        return cls(record, index_arr, rec, np.ones(op.runs, dtype=np.int64), stride, odt, nsteps)


@dataclass
class Events:
    """Stop events and their record: divergence (a disk's radial amplitude at the clearance of its safety
    bearing, at ``limit`` when one is given, else past :data:`DIVERGENCE_BOUND`), the stop speed (in the
    operation), the end of the duration; the peak amplitude of every disk on the way.

    ``disk`` is the kernels' disk table with each disk's bound in its last column; ``limits`` the bounds.
    """

    limit: float
    disk: np.ndarray
    limits: np.ndarray
    status: np.ndarray
    t_end: np.ndarray
    peak: np.ndarray
    peak_w: np.ndarray
    peak_t: np.ndarray
    cont: np.ndarray  # the stator contacts (the kernels' cont, with the gap)
    cint: np.ndarray  # (runs, contacts, MAX_CONTACT_INTERVALS, 7): their intervals
    cstate: np.ndarray  # (runs, contacts, 3)

    @classmethod
    def make(cls, comp, op, limit, y0, contact_gap: float = CONTACT_GAP) -> "Events":
        disk = np.ascontiguousarray(comp.disk.copy() if len(comp.disk_nodes) else np.zeros((0, 5)))
        if limit is None:
            limit = DIVERGENCE_BOUND
        else:
            if not (np.isfinite(limit) and limit > 0):
                raise ValueError(f"limit: must be a positive length in m, got {limit}")
            disk[:, 4] = np.inf  # a limit given overrides the safety bearings' clearances
        b, nd = op.runs, max(len(comp.disk_nodes), 1)
        cont = comp.cont.copy()
        cont[:, 8] = contact_gap
        nc = max(cont.shape[0], 1)
        cint = np.full((b, nc, MAX_CONTACT_INTERVALS if len(cont) else 1, 7), np.nan)
        ev = cls(float(limit), disk, np.minimum(disk[:, 4], float(limit)), np.zeros(b, dtype=np.int64), np.zeros(b),
                 np.zeros((b, nd)), np.zeros((b, nd)), np.zeros((b, nd)), cont, cint, np.zeros((b, nc, 3)))
        ev.status[:] = [K.check_state(y0[k], ev.disk, ev.limit, ev.peak, ev.peak_w, ev.peak_t, 0.0, k)
                        for k in range(b)]
        return ev


def _result(comp, op, solver, out, ev, y, given) -> SimulationResult:
    nd, n = len(comp.disk_nodes), comp.n
    rec = out.rec[:, : int(out.nrec.max())]
    state = rec[:, :, 2 * nd: 2 * nd + 2 * n] if out.record == "state" else None
    one = op.runs == 1
    params = {"method": solver.method, "step": solver.h if solver.method == "rk4" else None, "output_dt": out.dt,
              "duration": op.duration, "start_speed": float(op.w0[0]) if one else None, "accel": given["accel"],
              "gravity": given["gravity"], "unbalance": given["unbalance"], "initial": given["init"]}
    if given["torque"] is not None:
        params["torque"] = float(np.asarray(given["torque"]).ravel()[0]) if one else None
    if given["speed"] is not None:
        params["speed"] = float(op.w0[0]) if one else None
        params["speeds"] = op.w0
    ecc = np.hypot(comp.disk[:, 2], comp.disk[:, 3]) if nd else None
    if len(comp.contact_nodes):
        params["contact_gap"] = float(ev.cont[0, 8])
    return SimulationResult(rec[:, :, -1], rec[:, :, 0: 2 * nd: 2], rec[:, :, 1: 2 * nd: 2], rec[:, :, -3],
                            rec[:, :, -2], [STATUS.get(int(s), str(s)) for s in ev.status], ev.peak[:, :nd],
                            ev.peak_w[:, :nd], ev.peak_t[:, :nd], ev.t_end.copy(), y[:, -1].copy(),
                            list(comp.disk_nodes), float(np.min(ev.limits, initial=ev.limit)), op.mode, params,
                            state, ecc, ev.limits.copy(), contacts=_intervals(comp, ev) if comp.contact_nodes else [])


def _intervals(comp, ev) -> list:
    """Each run's contact intervals (:class:`ContactInterval`), in the order of the contacts, then of time."""
    disks = set(comp.disk_nodes)
    out = []
    for b in range(ev.cstate.shape[0]):
        run = []
        for c, node in enumerate(comp.contact_nodes):
            for row in ev.cint[b, c, : int(ev.cstate[b, c, 0])]:
                t0, t1, w0, w1, pen, force, touches = (float(v) for v in row)
                run.append(ContactInterval(node, node in disks, t0, t1, w0, w1, pen, force, int(touches)))
        out.append(run)
    return out


def integrate_rk4(comp, Y, T, status, par, hb, nsteps, strides, limit, rec_idx, rec, nrec, peak, peak_w, peak_t,
                   progress, disk, events=None):
    """Run the compiled RK4 kernel in chunks (a progress report between chunks); ``disk`` the disk table
    with each disk's bound, ``events`` the contacts' record (:class:`Events`; None: the packed contacts, their
    intervals not kept).
    """
    done = np.zeros(Y.shape[0], dtype=np.int64)
    total = int(nsteps.max())
    chunk = max(2000, total // 100)
    with _threads(Y.shape[0]):
        system, kept = _tables(comp, disk, events, (rec, nrec, peak, peak_w, peak_t), Y.shape[0])
        runs = (Y, T, status, hb, np.ascontiguousarray(par))
        while np.any(status == K.RUNNING):
            K.rk4_chunk(runs, (nsteps, strides, done), kept, system, (rec_idx, float(limit), chunk))
            if progress is not None:
                running = status == K.RUNNING
                progress(int(done[running].min()) if np.any(running) else total, total)
    return done


class _threads:
    """One numba thread for fewer runs than threads (a lone run gains nothing from the pool and
    suffers from it on a loaded machine); restored afterwards.
    """

    def __init__(self, runs):
        self.runs = runs
        self.old = None

    def __enter__(self):
        if K.HAVE_NUMBA:
            import numba

            self.old = numba.get_num_threads()
            numba.set_num_threads(max(1, min(self.old, self.runs)))

    def __exit__(self, *exc):
        if self.old is not None:
            import numba

            numba.set_num_threads(self.old)


def _tables(comp, disk, events, kept, runs):
    """The kernels' ``system`` and ``kept`` tuples (:mod:`~anisorotor.numerics.time_kernels`): the packed
    equations with the disk table ``disk`` and the contacts of ``events`` (:class:`Events`, their gap and
    interval records; None: the packed contacts with the default gap, their intervals not kept), and the records
    and peaks ``kept`` with those intervals.
    """
    if events is not None:
        cont, cint, cstate = events.cont, events.cint, events.cstate
    else:
        nc = max(len(comp.cont), 1)
        cont, cint, cstate = comp.cont, np.zeros((runs, nc, 1, 7)), np.zeros((runs, nc, 3))
    system = (comp.n, comp.harm, comp.mats, comp.vecs, comp.smat, disk, float(comp.theta), cont, comp.cmin, comp.gates,
              comp.jour, comp.jmin, comp.jq)
    return system, tuple(kept) + (cint, cstate)


def _dopri_loop(comp, Y, T, status, hb, t_end, dto, disk, par, limit, rtol, atol_v, rec_idx, rec, nrec, peak,
                peak_w, peak_t, chunk, hmin, progress, duration, events):
    system, kept = _tables(comp, disk, events, (rec, nrec, peak, peak_w, peak_t), Y.shape[0])
    how = (rec_idx, float(limit), chunk, float(rtol), atol_v, K._A, K._B5, K._E)
    while np.any(status == K.RUNNING):
        K.dopri_chunk((Y, T, status, hb, par), (t_end, dto, hmin), kept, system, how)
        if progress is not None:
            progress(int(1000 * T.min() / duration), 1000)
