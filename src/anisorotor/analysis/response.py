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

Large models (above :data:`~anisorotor.equations.reduction.REDUCE_ABOVE` states, equations with exact phase parts)
solve the same balance on a modal basis (:class:`ReducedBalance`; ``reduce=False`` or ``--no-reduce``: the full
equations).  The sparse balance of the full equations is one LU of ``n (2H + 1)`` unknowns per truncation.  On a
basis of ``r`` coordinates (the lowest modes of the phase-mean equations at rest with static vectors
at the bearings and of the loads, :class:`~anisorotor.reduction.modal_space.ModalSpace`; not the least damped high
modes a Floquet basis holds: at 48 elements they changed no result and cost 4 coordinates of 30) the blocks are
dense and small, and each chain of harmonics is one banded LU (:func:`banded_balance`).  The loads
need static vectors of their own: the unbalance is harmonic 0 and gravity harmonics +-1 in the rotating frame, far
below the modes a basis leaves out, whose quasi-static share of the response the modes miss.  On the 48-element
flatted rotor of ``benchmarks/reduced_response.py``, with the modes and the bearings' static vectors only (the
Floquet ladder's bases, least damped modes included), bases of 41, 56 and 87 coordinates left the disks 1e-8, 7e-10
and 7e-11 from the full balance at 60 rad/s (relative to the largest coefficient, the sag); with the loads'
``K^-1 f`` on the modes left out, 15 coordinates gave 1.8e-6 at 50 rad/s and 1.4e-5 at 117; with the next term of
its series in ``(w / omega_j)^2`` too, ``K^-1 M K^-1 f`` (:data:`LOAD_MOMENTS`), 17 coordinates gave 1.2e-7 to
1.2e-6 at 50, 117, 250 and 350 rad/s.  The basis grows at each speed (:func:`~anisorotor.reduction.ladder.climb`,
the one ladder) until the disk coefficients change by at most ``accuracy`` (default :data:`REDUCE_ACCURACY`, relative to
the largest) from both of the next two smaller bases at the same truncation; that change is the estimate.  One
smaller basis is not enough: adding modes that the loads hardly move changes little while the error stays (at
50 rad/s a 21-coordinate basis lay 2.2e-7 from the full balance and 1.2e-7 from the next smaller one).  The result is
checked on the full equations at :data:`CHECK_SPEEDS` speeds, and the speeds climb on where it is farther than the
accuracy (:meth:`ReducedBalance.solve`).  The truncation on a basis doubles until its change is at most ``rtol`` or
:data:`TRUNCATION_SHARE` of the accuracy, whichever is larger.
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
from anisorotor.equations.reduction import REDUCE_ABOVE, project
from anisorotor.reduction.growth import growth_basis, reduces
from anisorotor.reduction.ladder import basis_ladder, climb, first_level
from anisorotor.reduction.modal_space import ModalSpace

__all__ = ["steady_state", "SteadyStateResult", "H_START", "harmonic_balance", "banded_balance", "ReducedBalance",
           "REDUCE_ACCURACY", "CHECK_SPEEDS"]

#: first truncation (harmonics of phi, -H..H)
H_START = 4
#: default accuracy of a reduced harmonic balance: the change of the disk coefficients from the next smaller basis,
#: relative to the largest
REDUCE_ACCURACY = 1e-6
#: speeds at which a reduced harmonic balance is checked on the unreduced equations (:meth:`ReducedBalance.solve`)
CHECK_SPEEDS = 3
#: orders of the loads' static vectors in a reduced balance's basis (``moments`` of
#: :class:`~anisorotor.reduction.modal_space.ModalSpace`: ``K^-1 f`` and ``K^-1 M K^-1 f``, of the modes left out)
LOAD_MOMENTS = 2
#: on a reduced basis the truncation doubles until its change is at most ``rtol`` or this share of the accuracy,
#: whichever is larger (a tighter truncation than the basis's own error buys nothing)
TRUNCATION_SHARE = 0.1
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
                     unbalance: bool = True, dense: bool = False) -> np.ndarray:
    """Rotating-frame coefficients ``Q`` (2H + 1, n) of ``e^(i m phi)``, ``m = -H..H`` (module notes).

    Parameters
    ----------
    hs : HillSystem
        The equations' harmonics (:class:`~anisorotor.analysis.hill.HillSystem`).
    forces : dict
        Their loads ``f2, f1, g_c, g_s``.
    speed : float
        rad/s.
    harmonics : int
        The truncation ``H``.
    gravity, unbalance : bool
        The loads taken.
    dense : bool
        Solve on the dense harmonic blocks (:func:`banded_balance`) even where the harmonics are exact and sparse
        (``hs.sparse``: one sparse LU of the whole balance, the route for the full equations): the route for
        small dense blocks, the equations on a modal basis.  Sampled harmonics always take it.
    """
    import scipy.sparse.linalg as sla

    n, h = hs.n, int(harmonics)
    rhs = _loads(forces, speed, n, h, gravity, unbalance)
    if hs.sparse is not None and not dense:
        return np.asarray(sla.spsolve(hs.sparse.balance(speed, h), rhs.ravel())).reshape(2 * h + 1, n)
    return banded_balance(hs, speed, h, rhs)


def banded_balance(hs, speed: float, harmonics: int, rhs: np.ndarray) -> np.ndarray:
    """The harmonic balance ``sum_k A_(m, m - rk) Q_(m - rk) = F_m`` (module notes) solved on dense blocks.

    Harmonic ``m`` couples only to ``m - r k``, ``|k| <= B`` (``r = hs.order``, ``B = hs.bandwidth``): the
    coefficients fall into ``r`` chains ``m = m0, m0 + r, ...`` (the unbalance's even and gravity's odd harmonics),
    each block-banded with ``B`` blocks on either side of the diagonal, one banded LU each (LAPACK ``gbsv``:
    ``(B + 1) n - 1`` diagonals either side).  ``rhs`` (2H + 1, n); returns ``Q`` (2H + 1, n).
    """
    import scipy.linalg

    m_k, d_k, c_k = hs.blocks(speed)
    n, b, r, h = hs.n, hs.bandwidth, hs.order, int(harmonics)
    rhs = np.asarray(rhs, dtype=complex).reshape(2 * h + 1, n)
    q = np.zeros((2 * h + 1, n), complex)
    ii, jj = np.indices((n, n))
    for first in range(-h, min(h, -h + r - 1) + 1):
        ms = np.arange(first, h + 1, r)
        c = ms.size
        band = min((b + 1) * n - 1, c * n - 1)
        ab = np.zeros((2 * band + 1, c * n), complex)
        w = (ms * speed)[:, None, None]
        for k in range(max(-b, 1 - c), min(b, c - 1) + 1):
            cols = np.arange(max(0, -k), min(c, c - k))  # column blocks j' of block row j' + k (harmonic ms[j'])
            blocks = -(w[cols] ** 2) * m_k[k + b] + 1j * w[cols] * d_k[k + b] + c_k[k + b]  # (blocks, n, n)
            ab[band + k * n + ii - jj, cols[:, None, None] * n + jj] = blocks
        q[ms + h] = scipy.linalg.solve_banded((band, band), ab, rhs[ms + h].ravel(), overwrite_ab=True,
                                              check_finite=False).reshape(c, n)
    return q


def _forces(eq) -> dict:
    """The loads ``f2, f1, g_c, g_s`` of equations (the same at every phase)."""
    return eq.forces if isinstance(eq, LinearSystem) else eq.at_phase([0.0]).forces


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
    """Spectral radius of the multipliers at each speed, the basis size (0: not reduced), its estimate, and the
    reduced Floquet analysis's modal space of ``eq`` where it made one (else None: the balance's reduction makes its
    own):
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
            return (np.exp(g * eq.phase_period / speeds), *none, None)
        red = growth_basis(ti, speeds)
        g, est = red.checked(speeds, red.growth)  # the estimate of max Re(lambda) turned into one of rho
        rho = np.exp(g * eq.phase_period / speeds)
        return rho, np.full(speeds.size, red.basis), rho * np.expm1(est * eq.phase_period / speeds), None
    try:
        fq = prepare(eq, reduce=reduce)
        res = fq.multipliers(speeds, accuracy=1e-6)
        space = getattr(fq, "space", None)  # a ReducedFloquet's
        return (res.spectral_radius, res.basis.astype(int), np.where(res.basis > 0, res.reduction_estimate, np.nan),
                space if space is not None and space.equations is eq else None)
    except ValueError:
        hs = HillSystem(eq)
        return (np.array([hill(hs, float(w), tol=tol).spectral_radius for w in speeds]), *none, None)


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
        distance to the unreduced equations' nearest eigenvalue (NaN: not reduced).
    balance_basis, balance_estimate, balance_check : ndarray (S,)
        The harmonic balance's modal basis (coordinates; the full count where it took the unreduced equations,
        0: not reduced), its estimate (the largest change of the disk coefficients from the next two smaller bases,
        relative to the largest coefficient; 0 on the unreduced equations, NaN: not reduced or unstable) and, at
        the few speeds where the result was checked on the unreduced equations (:class:`ReducedBalance`), its
        distance from their balance at the same truncation, relative to the largest coefficient (NaN elsewhere).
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
    balance_basis: np.ndarray | None = None
    balance_estimate: np.ndarray | None = None
    balance_check: np.ndarray | None = None

    @property
    def orders(self) -> np.ndarray:
        return np.arange(self.z.shape[-1])

    def at(self, s: int) -> dict:
        """Speed ``s`` as ``{"speed", "stable", "disks": [{"node", "peak", "harmonics": [...]}]}``; where the
        stability check was reduced also ``"basis"`` and ``"reduction_estimate"`` (of the spectral radius), where
        the harmonic balance was ``"balance_basis"`` and ``"balance_estimate"``, and ``"balance_check"`` where it
        was checked on the unreduced equations.
        """
        out = {"speed": float(self.speeds[s]), "stable": bool(self.stable[s]), "disks": []}
        est = self.reduction_estimate
        if self.basis is not None and est is not None and self.basis[s] > 0:
            out.update(basis=int(self.basis[s]), reduction_estimate=float(est[s]))
        bb, be, bc = self.balance_basis, self.balance_estimate, self.balance_check
        if bb is not None and be is not None and bb[s] > 0:
            out.update(balance_basis=int(bb[s]), balance_estimate=float(be[s]))
            if bc is not None and np.isfinite(bc[s]):
                out["balance_check"] = float(bc[s])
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
                                        {"long_name": "estimated error of the spectral radius from the reduction"})}),
             **({} if self.balance_basis is None else {
                 "balance_basis": ("speed", self.balance_basis,
                                   {"long_name": "harmonic balance's modal basis (0: not reduced)"}),
                 "balance_estimate": ("speed", self.balance_estimate,
                                      {"long_name": "estimated relative error of the disk coefficients from the "
                                                    "reduction (largest change from the next two smaller bases)"}),
                 "balance_check": ("speed", self.balance_check,
                                   {"long_name": "relative distance from the unreduced equations' balance where "
                                                 "checked"})})},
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
                 progress=None, reduce: bool | None = None, accuracy: float | None = None) -> SteadyStateResult:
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
    rtol : float
        The truncation's tolerance: ``H`` doubles until the disk coefficients change by at most ``rtol`` of the
        largest (on a reduced basis by at most the larger of ``rtol`` and :data:`TRUNCATION_SHARE` ``accuracy``).
    tol : float
        The stability classification's tolerance on the spectral radius.  ``progress(done, total)``: optional.
    reduce : bool, optional
        Modal reduction with error control, of the stability check (:func:`anisorotor.analysis.floquet.prepare`,
        or :func:`anisorotor.reduction.growth.growth_basis` where a frame is time-invariant) and of the harmonic
        balance (:class:`ReducedBalance`); default: above :data:`~anisorotor.equations.reduction.REDUCE_ABOVE` states
        (the balance where the phase parts are exact, :func:`~anisorotor.reduction.growth.reduces`).  False: the
        unreduced monodromy or every eigenvalue, and the sparse balance of the full equations.
    accuracy : float, optional
        A reduced balance's accuracy: the basis grows until the disk coefficients change by at most this, relative
        to the largest, from the next two smaller bases (default :data:`REDUCE_ACCURACY`).  Refused with
        ``reduce=False`` and wherever the balance is not reduced.

    Returns
    -------
    SteadyStateResult
        With the balance's basis, estimate and check per speed beside the stability check's.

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
    speeds, accuracy = _checked(speeds, orders, harmonics, reduce, accuracy)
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
    forces = _forces(eq)
    rows = _disk_rows(eq, nodes)
    full = _Balance(hs, forces, rows, gravity, unbalance)
    reduced = reduces(eq, reduce)
    if accuracy is not None and not reduced:
        why = ("reduce=False" if reduce is False else
               f"by default only above {REDUCE_ABOVE} states with exact phase parts; reduce=True")
        raise ValueError(f"accuracy: sets a reduced harmonic balance's accuracy, and this one solves the full "
                         f"equations ({why})")
    rho, basis, estimate, space = _stability(model, eq, speeds, tol, reduce)
    stable = ~outside_unit_circle(rho, tol)
    sols, balance = _balances(eq, full, nodes, speeds, stable, (reduced, space), harmonics, rtol,
                              REDUCE_ACCURACY if accuracy is None else accuracy, progress)
    res = _assemble(speeds, stable, rho, nodes, sols, orders, hs.bandwidth, gravity, unbalance)
    res.basis, res.reduction_estimate = basis, estimate
    res.balance_basis, res.balance_estimate, res.balance_check = balance
    return res


def _checked(speeds, orders, harmonics, reduce, accuracy):
    """The speeds as an array and the accuracy asked for (None: the default), each refused in one line."""
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    if speeds.size == 0 or not (np.all(np.isfinite(speeds)) and np.all(speeds > 0)):
        raise ValueError("speed: the steady state needs finite speeds > 0 rad/s")
    if orders < 0:
        raise ValueError(f"orders: must be >= 0, got {orders}")
    if harmonics is not None and harmonics < 1:
        raise ValueError(f"harmonics: need at least 1, got {harmonics}")
    if reduce is not None and not isinstance(reduce, (bool, np.bool_)):
        raise ValueError(f"reduce: True, False or None (by size), got {reduce!r}")
    if accuracy is not None and not (isinstance(accuracy, (int, float, np.floating))
                                     and not isinstance(accuracy, bool) and np.isfinite(accuracy) and 0 < accuracy < 1):
        raise ValueError(f"accuracy: a relative change in (0, 1), got {accuracy!r}")
    return speeds, accuracy


def _balances(eq, full, nodes, speeds, stable, reduction, harmonics, rtol, accuracy, progress):
    """The disk coefficients, ``H`` and its convergence at each stable speed (None elsewhere), and the balance's
    basis, estimate and check per speed: on the full equations, or reduced (:class:`ReducedBalance`).
    ``reduction``: whether, and the stability check's modal space of ``eq`` (or None).
    """
    reduced, space = reduction
    sols: list = [None] * speeds.size
    on = np.flatnonzero(stable)
    basis, est, check = np.zeros(speeds.size, dtype=int), np.full(speeds.size, np.nan), np.full(speeds.size, np.nan)
    if reduced:
        red = ReducedBalance(eq, full, nodes, space)
        sol, basis[on], est[on], check[on] = red.solve(
            speeds[on], harmonics, rtol, accuracy, None if progress is None else lambda done, _: progress(done,
                                                                                                         speeds.size))
        for j, i in enumerate(on):
            sols[i] = sol[j]
    else:
        for i in on:
            sols[i] = _truncated(lambda h, w=float(speeds[i]): full.disks(w, h), harmonics, rtol)
            if progress is not None:
                progress(int(i) + 1, speeds.size)
    if progress is not None:
        progress(speeds.size, speeds.size)
    return sols, (basis, est, check)


def _truncated(disks, harmonics, rtol, start=H_START):
    """Disk coefficients (D, 2, 2H + 1) at one speed, with ``H`` and its convergence: ``disks(h)`` the balance
    truncated at ``h``, ``H`` given (``harmonics``) or doubled from ``start`` until the change from ``H / 2`` is at most
    ``rtol``.
    """
    if harmonics is not None:
        h = int(harmonics)
        x = disks(h)
        prev = disks(max(1, h // 2)) if h >= 2 else None
    else:
        h, prev = start, disks(max(1, start // 2))
        while True:
            x = disks(h)
            if _change(x, prev) <= rtol or 2 * h > _H_MAX:
                break
            prev, h = x, 2 * h
    return x, h, (_change(x, prev) if prev is not None else float("nan"))


class _Balance:
    """The harmonic balance of one set of equations at the disks: ``disks(speed, h)`` (D, 2, 2h + 1), each kept."""

    def __init__(self, hs, forces, rows, gravity, unbalance, dense=False):
        self.hs, self.forces, self.rows, self.dense = hs, forces, rows, dense
        self.gravity, self.unbalance = gravity, unbalance
        self.n = hs.n
        self._kept: dict = {}

    def disks(self, speed: float, h: int) -> np.ndarray:
        key = (float(speed), int(h))
        if key not in self._kept:
            q = harmonic_balance(self.hs, self.forces, speed, h, self.gravity, self.unbalance, self.dense)
            self._kept[key] = np.einsum("dcn,mn->dcm", self.rows, q)
        return self._kept[key]


class ReducedBalance:
    """The harmonic balance on a modal basis grown at each speed until the disks' harmonics settle.

    The bases are those of a :class:`~anisorotor.reduction.modal_space.ModalSpace` of the equations, on the one
    ladder (:func:`~anisorotor.reduction.ladder.basis_ladder`), with the residual static responses to the loads
    (``f2, f1, g_c, g_s``: the parts of ``K^-1 f`` and ``K^-1 M K^-1 f`` on the modes a basis leaves out) among its
    static vectors beside those at the bearings: the unbalance (harmonic 0 in the rotating frame) and gravity
    (harmonics +-1) load the rotor nearly statically, and without them a basis of 14 coordinates left the sag of the
    48-element rotor 6e-5 off (module notes).  On each
    basis the balance is the same (:func:`harmonic_balance` of the projected equations, on their dense blocks,
    :func:`banded_balance`); :func:`~anisorotor.reduction.ladder.climb` grows each speed's basis until its disk
    coefficients change by at most ``accuracy`` of the largest from those of each of the next two smaller bases at
    the same truncation (the estimate, module notes); the last rung is the unreduced equations themselves (their
    sparse balance, exact).
    :meth:`solve` then checks the result on the unreduced equations at :data:`CHECK_SPEEDS` speeds.

    Parameters
    ----------
    eq : LinearSystem or PeriodicSystem
        The rotating-frame equations.
    full : _Balance
        Their own (unreduced) balance at the disks.
    nodes : list of int
        The disk nodes.
    space : ModalSpace, optional
        A modal space of ``eq`` made already (the reduced Floquet stability check's): its modes are taken, with the
        loads' static vectors added (:meth:`~anisorotor.reduction.modal_space.ModalSpace.with_loads`), and not
        solved for again.
    """

    def __init__(self, eq, full: _Balance, nodes, space: ModalSpace | None = None):
        self.equations, self.full, self.nodes = eq, full, list(nodes)
        forces = full.forces
        given = [np.asarray(forces[k], dtype=float) for k in ("f2", "f1", "g_c", "g_s") if k in forces]
        loads = np.column_stack([f for f in given if np.any(f)] or [np.zeros(eq.n)])
        self.space = (ModalSpace(eq, loads, LOAD_MOMENTS, least_damped=False) if space is None
                      or space.equations is not eq else space.with_loads(loads, LOAD_MOMENTS, least_damped=False))
        self.sizes = basis_ladder(self.space.size, self.space.n)  # the last: every mode, the equations themselves
        self._balances: dict[int, _Balance] = {}

    @property
    def top(self) -> int:
        return len(self.sizes) - 1

    def balance(self, level: int) -> _Balance:
        """The balance on the ladder's basis ``level`` (the unreduced one on the last)."""
        if level == self.top:
            return self.full
        if level not in self._balances:
            red = project(self.equations, self.space.basis(self.sizes[level]))
            f = self.full
            self._balances[level] = _Balance(HillSystem(red), _forces(red), _disk_rows(red, self.nodes), f.gravity,
                                             f.unbalance, dense=True)
        return self._balances[level]

    def solve(self, speeds, harmonics, rtol: float, accuracy: float, progress=None):
        """At each of ``speeds`` the disk coefficients, ``H``, its convergence, and the basis (coordinates), the
        estimate (the larger change from the next two smaller bases, relative to the largest coefficient; 0 on the
        unreduced equations) and the distance from the unreduced equations' balance at the same ``H`` where checked (NaN
        elsewhere).

        The check: at the :data:`CHECK_SPEEDS` speeds of largest estimate, highest speed and largest response
        not checked yet, the unreduced balance at the same truncation.  Where it lies farther than ``accuracy``
        from the reduced one, the bases miss something that every one of them misses alike (the nested estimate
        cannot see it): every speed on that basis or a smaller one climbs on from the next, and the check is made
        again.
        """
        speeds = np.asarray(speeds, dtype=float)
        count = speeds.size
        sols: list = [None] * count
        est = np.full(count, np.nan)
        hstart = np.full(count, H_START if harmonics is None else int(harmonics))

        # the truncation's own tolerance on a basis: rtol, or a share of the accuracy the basis is held to
        tol_h = max(rtol, TRUNCATION_SHARE * accuracy)
        seen: set = set()

        def settle(level: int, idx: np.ndarray) -> np.ndarray:
            bal = self.balance(level)
            for i in idx:
                w = float(speeds[i])
                x, h, conv = sols[i] = _truncated(lambda h, w=w: bal.disks(w, h), harmonics,
                                                  rtol if level == self.top else tol_h, int(hstart[i]))
                hstart[i] = h
                est[i] = 0.0 if level == self.top else max(_change(x, self.balance(lower).disks(w, h))
                                                           for lower in (level - 1, level - 2) if lower >= 0)
                if progress is not None and i not in seen:  # each speed once, on its first basis: monotonic
                    seen.add(i)
                    progress(len(seen), count)
            return est[idx] <= accuracy

        levels = np.zeros(count, dtype=int)
        if count:
            start = first_level(self.sizes, self.space.frequencies, float(speeds.max()))
            levels = climb(self.top, min(self.top, max(2, start)), count, settle)  # two smaller bases to compare
        check = np.full(count, np.nan)
        while True:
            todo = np.flatnonzero(np.isnan(check) & (levels < self.top))
            picks = [] if not todo.size else list(dict.fromkeys(int(todo[j]) for j in (
                np.argmax(est[todo]), np.argmax(speeds[todo]), np.argmax([np.abs(sols[i][0]).max() for i in todo]))))
            bad = []
            for i in picks:
                x, h, _ = sols[i]
                check[i] = _change(self.full.disks(float(speeds[i]), h), x)
                if check[i] > accuracy:
                    bad.append(i)
            if not bad:
                break
            up = np.flatnonzero(levels <= levels[bad].max())
            check[up] = np.nan
            est[up] = np.nan

            def settle_up(level: int, idx: np.ndarray, up: np.ndarray = up) -> np.ndarray:
                return settle(level, up[idx])

            levels[up] = climb(self.top, int(levels[bad].max()) + 1, up.size, settle_up)
        basis = np.array([self.balance(int(lv)).n for lv in levels], dtype=int)
        return sols, basis, est, check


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
