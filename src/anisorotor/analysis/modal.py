"""Eigen-analysis at a speed and the Campbell diagram (seed Sec. 2.9.1, Eqs. 2.121-2.132, 2.144-2.146).

In the rotating frame an eigenvalue ``lambda = sigma + i omega*`` (Eq. 2.144)
gives the decay rate ``sigma`` and the whirl speed ``omega*`` relative to the
shaft; the fixed-frame whirl speed is ``omega = omega* + Omega`` (Eq. 2.145).
The seed's Campbell diagram plots ``(Im(lambda) + Omega) / omega_1`` for the
eigenvalues with positive (forward, ``omega'``) and negative (backward)
imaginary part, Eq. 2.146.

Each mode's whirl direction is also read from its eigenvector: the
translational motion ``zeta + i eta`` of a mode with ``Im(lambda) > 0`` splits
into a forward circle ``|a + i b|`` and a backward one ``|a - i b|``; the larger
names the direction.  The fixed-frame frequency of a mode is then
``|omega* + Omega|`` (forward) or ``|omega* - Omega|`` (backward); this is exact
for a round shaft and the dominant component otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from anisorotor.equations import (LinearSystem, as_equations, equations, is_equations,
                                  require_time_invariant, rest_matrices, sparse_equations)
from anisorotor.equations.assembly import free_dofs, is_time_invariant
from anisorotor.equations.damping import rest_modes
from anisorotor.numerics.few_modes import DENSE_LIMIT, finite_count, quadratic_modes, static_coordinates
from anisorotor.numerics.scanning import growing
from anisorotor.model.speed_table import SpeedTableError
from anisorotor.plotting.modal import plot_campbell, plot_modes

__all__ = ["modal", "campbell", "ModalResult", "CampbellResult", "natural_frequencies",
           "time_invariant_equations", "rest_frequency_summary",
           "rest_frequencies"]


def time_invariant_equations(model, speeds, what: str, frame: str | None = None):
    """Time-invariant equations for eigen-analysis from "a rotor or equations".

    A Rotor gives its equations in :func:`~anisorotor.equations.default_frame`,
    the frame where it is time-invariant if there is one (Table 1.1: a round
    shaft on anisotropic bearings in the fixed frame).  Periodic equations, by
    whatever route they come, are refused at a speed (eigenvalues of a frozen
    phase do not decide a periodic system's stability) and frozen at phase 0 at
    rest, where the seed reads its natural frequencies.
    """
    return require_time_invariant(as_equations(model, frame), what, speeds)


def natural_frequencies(model) -> np.ndarray:
    """Undamped natural circular frequencies at rest (rad/s), ascending: ``(K - w^2 M) phi = 0``
    of the condensed equations at phase 0 (the seed's omega_k, Sec. 2.10.2).

    Not to be confused with :attr:`ModalResult.damped_frequencies` (``|Im lambda|``, damping included).

    Examples
    --------
    >>> from anisorotor import load_case
    >>> [round(float(w), 2) for w in natural_frequencies(load_case("model3"))[:2]]
    [105.93, 138.16]
    """
    eq = model if is_equations(model) else equations(model, "rotating", damping=False)
    return rest_modes(*rest_matrices(eq))[0]


def _whirl(sys: LinearSystem, vecs: np.ndarray) -> np.ndarray:
    """+1 forward, -1 backward (rotating frame), from the translational DOFs of eigenvectors."""
    dofs = sys.dofs
    kept = set(dofs)
    planes = [node for node, name in dofs if name == "zeta" and (node, "eta") in kept]
    if sys.expand is not None and (not planes or len(planes) < sum(name == "zeta" for _, name in dofs)):
        # modal coordinates, or a node with one plane kept (a massless bearing damped in z alone: its eta
        # condensed): read the node DOFs the coordinates expand to
        vecs, dofs = sys.expand @ vecs, sys.all_dofs
    return _whirl_on(dofs, vecs)


def _whirl_on(dofs: list, vecs: np.ndarray) -> np.ndarray:
    """:func:`_whirl` on coordinates ``dofs`` (rows of ``vecs``)."""
    index = {d: i for i, d in enumerate(dofs)}
    iz = [i for i, (node, name) in enumerate(dofs) if name == "zeta" and (node, "eta") in index]
    ie = [index[(node, "eta")] for (node, name) in (dofs[i] for i in iz)]
    a, b = vecs[..., iz, :], vecs[..., ie, :]
    fwd = np.sum(np.abs(a + 1j * b) ** 2, axis=-2)
    bwd = np.sum(np.abs(a - 1j * b) ** 2, axis=-2)
    return np.where(fwd >= bwd, 1, -1)


def node_planes(q: np.ndarray, labels: list):
    """The (zeta, eta) components at every node of coordinates ``q`` labelled ``labels`` (``(node, name)``
    each): ``(nodes, zeta, eta)``, nodes ascending, 0 for a plane a node does not have.
    """
    nodes = sorted({node for node, _ in labels})
    amp = {lab: q[k] for k, lab in enumerate(labels)}
    zeta = np.array([amp.get((n, "zeta"), 0.0) for n in nodes])
    eta = np.array([amp.get((n, "eta"), 0.0) for n in nodes])
    return np.array(nodes), zeta, eta


@dataclass
class ModalResult:
    """Eigenvalues and eigenvectors of the rotor at one speed.

    Attributes
    ----------
    speed : float
        Omega in rad/s.
    eigenvalues : ndarray (2n,)
        lambda in 1/s, sorted by imaginary part's magnitude, positive first in each pair.
    right, left : ndarray (2n, 2n)
        Right and left eigenvectors of the state matrix (columns, unit norm), state (q, q'); the left ones
        biorthogonal to the right ones (``left^H right`` diagonal) unless an eigenvalue is defective.
    whirl : ndarray (2n,)
        +1 forward / -1 backward whirl in the rotating frame (from the eigenvectors).
    dofs : list
        Labels of the coordinates q.
    frame : str
        The frame of the equations ("rotating").
    """

    speed: float
    eigenvalues: np.ndarray
    right: np.ndarray
    left: np.ndarray | None  # None from the sparse few-modes solver
    whirl: np.ndarray
    dofs: list
    frame: str = "rotating"
    expand: np.ndarray | None = None
    all_dofs: list | None = None
    positions: np.ndarray | None = None
    displacement: np.ndarray | None = None  # the coordinates q of each eigenvector (None: right[:n])

    def shape(self, index: int):
        """Mode ``index``'s complex (zeta, eta) amplitudes at every node, expanded from the
        condensed coordinates (Eq. 2.118); returns (nodes, zeta, eta).
        """
        q = (self.right[: len(self.dofs)] if self.displacement is None else self.displacement)[:, index]
        labels = list(self.dofs)
        if self.expand is not None:
            q, labels = self.expand @ q, list(self.all_dofs or [])
        return node_planes(q, labels)

    def plot(self, ax=None, modes: int = 4, **kw):
        """Mode shapes: |zeta| and |eta| along the shaft for the first ``modes`` eigenvalue pairs.

        One panel per mode, into the sequence of Axes ``ax`` or a new figure; returns the Figure
        and saves nothing (see :func:`anisorotor.plotting.modal.plot_modes`).
        """
        return plot_modes(self, ax, modes, **kw)

    @property
    def decay_rates(self) -> np.ndarray:
        """Real parts sigma of the eigenvalues (1/s); positive means growth."""
        return self.eigenvalues.real

    @property
    def whirl_speeds(self) -> np.ndarray:
        """omega* = Im(lambda), the whirl speeds in the rotating frame (rad/s), Eq. 2.144."""
        return self.eigenvalues.imag

    @property
    def fixed_frame_whirl_speeds(self) -> np.ndarray:
        """Omega = omega* + Omega for every eigenvalue (Eq. 2.145), signed; Im(lambda) itself for
        fixed-frame equations.
        """
        return self.eigenvalues.imag + (0.0 if self.frame == "fixed" else self.speed)

    @property
    def pairs(self) -> np.ndarray:
        """Indices of one eigenvalue per conjugate pair (Im >= 0), ascending Im."""
        idx = np.flatnonzero(self.eigenvalues.imag >= 0)
        # real pairs (Im = 0 for both): keep one per pair, the larger real part
        reals = idx[self.eigenvalues.imag[idx] == 0]
        chosen = [i for i in idx if self.eigenvalues.imag[i] > 0]
        reals = reals[np.argsort(-self.eigenvalues.real[reals])]
        chosen += list(reals[: len(reals) // 2 + len(reals) % 2])
        keep = np.array(sorted(chosen, key=lambda i: (self.eigenvalues.imag[i], -self.eigenvalues.real[i])),
                        dtype=int)
        return keep[: len(self.eigenvalues) // 2]

    @property
    def damped_frequencies(self) -> np.ndarray:
        """|Im(lambda)| of one eigenvalue per pair, ascending (rad/s), in the frame of the equations;
        damping included (the undamped ones: :func:`natural_frequencies`).
        """
        return np.sort(np.abs(self.eigenvalues.imag[self.pairs]))

    @property
    def fixed_frame_frequencies(self) -> np.ndarray:
        """Absolute fixed-frame whirl frequency of each pair, ascending (rad/s).

        ``|omega* + Omega|`` for a forward mode, ``|omega* - Omega|`` for a
        backward one, ``omega* = Im(lambda) > 0`` (see the module notes).
        """
        p = self.pairs
        w = np.abs(self.eigenvalues.imag[p])
        if self.frame == "fixed":
            return np.sort(w)
        return np.sort(np.abs(w + self.whirl[p] * self.speed))

    @property
    def is_stable(self) -> bool:
        return not bool(growing(self.max_growth, np.max(np.abs(self.eigenvalues))))

    @property
    def max_growth(self) -> float:
        return float(np.max(self.eigenvalues.real))

    def _fixed_pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """(sigma, fixed-frame whirl frequency) of each pair, in ascending fixed-frame frequency."""
        p = self.pairs
        w = np.abs(self.eigenvalues.imag[p])
        if self.frame != "fixed":
            w = np.abs(w + self.whirl[p] * self.speed)
        order = np.argsort(w, kind="stable")
        return self.eigenvalues.real[p][order], w[order]

    @property
    def damping_ratios(self) -> np.ndarray:
        """Zeta = -sigma / |lambda| of each pair in the fixed frame, in the order of
        :attr:`fixed_frame_frequencies` (positive: decaying).
        """
        sigma, w = self._fixed_pairs()
        return -sigma / np.hypot(sigma, w)

    @property
    def log_decrements(self) -> np.ndarray:
        """Delta = -2 pi sigma / omega of each pair, omega its fixed-frame whirl frequency (the decay
        per cycle a probe on the casing sees, ``2 pi zeta / sqrt(1 - zeta^2)``), in the order of
        :attr:`fixed_frame_frequencies`; positive: decaying; infinite for a non-oscillating mode.
        """
        sigma, w = self._fixed_pairs()
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(w > 0, -2.0 * np.pi * sigma / np.where(w > 0, w, 1.0), -np.sign(sigma) * np.inf)

    def to_dict(self) -> dict:
        """Plain data (what ``anisorotor modal --json`` prints): one entry per eigenvalue pair."""
        p = self.pairs
        return {"speed": self.speed, "frame": self.frame,
                "damped_frequencies": self.damped_frequencies.tolist(),
                "fixed_frame_frequencies": self.fixed_frame_frequencies.tolist(),
                "log_decrements": self.log_decrements.tolist(), "damping_ratios": self.damping_ratios.tolist(),
                "eigenvalues": [[float(lam.real), float(lam.imag)] for lam in self.eigenvalues],
                "whirl": ["forward" if self.whirl[i] > 0 else "backward" for i in p],
                "stable": self.is_stable}

    def to_xarray(self):
        import xarray as xr

        k = np.arange(self.eigenvalues.size)
        return xr.Dataset(
            {"eigenvalue_real": ("mode", self.eigenvalues.real, {"units": "1/s"}),
             "eigenvalue_imag": ("mode", self.eigenvalues.imag, {"units": "rad/s"}),
             "whirl": ("mode", self.whirl, {"description": "+1 forward, -1 backward (rotating frame)"})},
            coords={"mode": k}, attrs={"speed": self.speed, "speed_units": "rad/s", "frame": self.frame})


def modal(model, speed: float = 0.0, accel: float = 0.0, frame: str | None = None, modes: int | None = None,
          near: float = 0.0, solver: str = "auto") -> ModalResult:
    """Eigenvalues, right and left eigenvectors at speed ``speed`` (rad/s).

    ``model`` is a Rotor (its equations in ``frame``, default the frame where it
    is time-invariant) or time-invariant equations; periodic equations are refused
    at a speed (:func:`time_invariant_equations`).

    ``modes``: only the ``modes`` eigenvalue pairs whose frequencies are nearest ``near``
    (rad/s; 0: the lowest), by ``solver`` "dense" (every eigenvalue, then the nearest),
    "sparse" (shift-invert Arnoldi on the sparse equations, :mod:`anisorotor.numerics.few_modes`; no
    left eigenvectors) or "auto" (sparse above :data:`~anisorotor.numerics.few_modes.DENSE_LIMIT`
    states).  Both give the same modes.  Where the rotor is time-invariant in the fixed frame
    that is the default frame here: its lowest modes are what a probe sees, the same modes
    at every speed.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> res = modal(load_case("model1"), speed=0.0)
    >>> [round(float(w), 2) for w in res.damped_frequencies[:2]]
    [104.29, 142.12]
    """
    if modes is not None:
        if not np.isfinite(near) or near < 0:
            raise ValueError(f"near: must be a frequency >= 0 rad/s, got {near}")
        return _few_modes(model, speed, accel, frame, _pairs_asked(modes), float(near), solver)
    sys = time_invariant_equations(model, speed, "modal", frame)
    sys = sys.at_speed(speed)  # one speed: the equations with any tabulated coefficient there
    lam, vl, vr = _eig(sys.state_matrix(speed, accel))
    order = _modal_order(lam)
    lam, vl, vr = lam[order], vl[:, order], vr[:, order]
    q = sys.displacements(vr)  # first-order bearing states included where there are any
    whirl = _whirl(sys, q)
    positions = getattr(model, "node_positions", None)
    return ModalResult(float(speed), lam, vr, vl, whirl, sys.dofs, sys.frame, sys.expand, sys.all_dofs, positions,
                       q)


def _eig(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eigenvalues and right and left eigenvectors (columns, unit 2-norm) of a real square matrix.

    numpy's ``eig`` (LAPACK's geev, as ``scipy.linalg.eig``) gives the eigenvalues and the right
    vectors ``V``; the left ones are the rows of ``V^-1`` (``V^-1 A = Lambda V^-1``), conjugated, so that
    ``left[:, i]^H A = lambda_i left[:, i]^H`` and ``left^H right`` is diagonal.

    Examples
    --------
    >>> a = np.array([[0.0, 1.0], [-4.0, -0.2]])
    >>> lam, left, right = _eig(a)
    >>> bool(np.allclose(left.conj().T @ a, lam[:, None] * left.conj().T))
    True
    """
    lam, right = np.linalg.eig(a)
    lam, right = lam.astype(complex), right.astype(complex)  # complex even where every eigenvalue is real
    try:
        inverse = np.linalg.inv(right)
    except np.linalg.LinAlgError:
        inverse = None
    if inverse is None or not np.all(np.isfinite(inverse)):
        import scipy.linalg  # a defective eigenvalue (V singular): geev's left vectors; 0.35 s to import, so only here

        return scipy.linalg.eig(a, left=True, right=True)
    left = inverse.conj().T
    left = left / np.max(np.abs(left), axis=0, initial=0.0)  # then unit norm: no overflow from a near-singular V
    return lam, left / np.linalg.norm(left, axis=0), right


def _modal_order(lam) -> np.ndarray:
    """ModalResult's order: ascending |Im|, the positive one of a pair first."""
    return np.lexsort((-lam.imag, np.round(np.abs(lam.imag), 9)))


def _pairs_asked(modes) -> int:
    if int(modes) != modes or modes < 1:
        raise ValueError(f"modes: need a positive whole number of modes (eigenvalue pairs), got {modes}")
    return int(modes)


def _route(model, solver: str) -> str:
    """"dense" or "sparse" for the few-modes eigensolver (``solver`` "auto": by the model's size)."""
    if solver not in ("auto", "dense", "sparse"):
        raise ValueError(f"solver: must be 'auto', 'dense' or 'sparse', got {solver!r}")
    if solver != "auto":
        return solver
    if is_equations(model):
        return "dense"
    return "dense" if 2 * len(free_dofs(model)) <= DENSE_LIMIT else "sparse"


def _few_frame(model, frame):
    """The frame of a few-modes analysis: the fixed frame where the rotor is time-invariant there (its
    lowest modes are the lowest whirl frequencies a probe sees, and they stay the same modes over speed),
    else the default.
    """
    if frame is None and not is_equations(model) and is_time_invariant(model, "fixed"):
        return "fixed"
    return frame


def _pair_distance(lam, near: float) -> np.ndarray:
    """How far each eigenvalue's pair is from the frequency ``near``: ``|Re + i (|Im| - near)|``."""
    return np.abs(lam.real + 1j * (np.abs(lam.imag) - near))


def _nearest(lam, k: int, near: float) -> np.ndarray:
    """The ``k`` eigenvalues (whole pairs) whose frequencies are nearest ``near``.

    Ties in distance (a double eigenvalue of an isotropic rotor at rest) are broken by the exact
    ``|Im|`` and ``Re``, which a conjugate pair shares: each pair stays together.
    """
    return np.lexsort((-lam.imag, lam.real, np.abs(lam.imag), np.round(_pair_distance(lam, near), 9)))[:k]


def _sparse_at(sys, speed: float, accel: float = 0.0):
    """(M, D, C) of sparse equations at a speed."""
    x = sys.mats
    return x["M"], x["D0"] + speed * x["D1"], x["K0"] + speed * x["K1"] + speed * speed * x["K2"] + accel * x["K3"]


def _few_modes(model, speed, accel, frame, pairs: int, near: float, solver: str) -> ModalResult:
    """The ``pairs`` eigenvalue pairs whose frequency is nearest ``near`` (see :func:`modal`)."""
    frame = _few_frame(model, frame)
    if _route(model, solver) == "dense":
        full = modal(model, speed, accel, frame)
        idx = _nearest(full.eigenvalues, 2 * pairs, near)
        idx = idx[_modal_order(full.eigenvalues[idx])]
        q = full.displacement if full.displacement is not None else full.right[: len(full.dofs)]
        left = None if full.left is None else full.left[:, idx]
        return replace(full, eigenvalues=full.eigenvalues[idx], right=full.right[:, idx], left=left,
                       whirl=full.whirl[idx], displacement=q[:, idx])
    if is_equations(model):
        raise ValueError("solver: the sparse few-modes solver takes a Rotor (it assembles sparse equations)")
    sys = sparse_equations(model, frame, speed)
    m, d, c = _sparse_at(sys, speed, accel)
    most = min(finite_count(m, d), 2 * sys.n - 2) // 2  # pairs there are (the dense route: every one)
    if near == 0.0:  # a real shift at 0: real arithmetic, the pairs come together
        lam, z = quadratic_modes(m, d, c, 2 * min(pairs, most), 0.0)
    else:  # shift i near; each pair's conjugate completes it (real matrices)
        lam, z = quadratic_modes(m, d, c, 2 * min(pairs, most), 1j * near)
        up = lam.imag >= 0
        lam, z = np.where(up, lam, lam.conj()), np.where(up, z, z.conj())
        keep = np.unique(np.round(lam, 8), return_index=True)[1]
        keep = keep[np.argsort(_pair_distance(lam[keep], near), kind="stable")][:pairs]
        lam, z = np.concatenate([lam[keep], lam[keep].conj()]), np.concatenate([z[:, keep], z[:, keep].conj()], 1)
    order = _modal_order(lam)
    lam, z = lam[order], z[:, order]
    q = z[: sys.n]
    return ModalResult(float(speed), lam, z, None, _sparse_whirl(sys, m, d, q), sys.dofs, sys.frame, None,
                       sys.all_dofs, getattr(model, "node_positions", None), q)


def _sparse_whirl(sys, m, d, q) -> np.ndarray:
    """:func:`_whirl` of the sparse route's vectors, read on the coordinates the condensed (dense)
    equations keep: both routes name the same whirl.
    """
    kept = np.flatnonzero(~static_coordinates(m, d))
    return _whirl_on([sys.dofs[i] for i in kept], q[kept])


@dataclass
class CampbellResult:
    """Eigenvalues over speed, each column one mode followed across speeds.

    Attributes
    ----------
    speeds : ndarray (S,)
    eigenvalues : ndarray (S, 2n)  (tracked: column j is the same mode at every speed)
    whirl : ndarray (S, 2n)
    omega1 : float  (first natural frequency at rest, for normalisation)
    """

    speeds: np.ndarray
    eigenvalues: np.ndarray
    whirl: np.ndarray
    omega1: float
    frame: str = "rotating"

    @property
    def decay_rates(self):
        return self.eigenvalues.real

    @property
    def whirl_speeds(self):
        """Fixed-frame whirl speeds: Im(lambda) + Omega of rotating-frame eigenvalues (Eq. 2.146, not
        normalised), Im(lambda) itself for a fixed-frame analysis.
        """
        return self.eigenvalues.imag + self.frame_shift[:, None]

    @property
    def log_decrements(self):
        """-2 pi sigma / |omega| of every tracked eigenvalue, omega its fixed-frame whirl speed
        (as :attr:`ModalResult.log_decrements`; infinite where omega = 0).
        """
        w = np.abs(self.whirl_speeds)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(w > 0, -2.0 * np.pi * self.decay_rates / np.where(w > 0, w, 1.0),
                            -np.sign(self.decay_rates) * np.inf)

    @property
    def damping_ratios(self):
        """-sigma / |lambda| of every tracked eigenvalue in the fixed frame."""
        return -self.decay_rates / np.hypot(self.decay_rates, self.whirl_speeds)

    @property
    def frame_shift(self):
        """What turns Im(lambda) into a fixed-frame whirl speed: Omega (rotating frame) or 0 (fixed)."""
        return self.speeds if self.frame == "rotating" else np.zeros_like(self.speeds)

    def to_dict(self) -> dict:
        """Plain data (what ``anisorotor campbell --json`` prints)."""
        return {"speeds": self.speeds.tolist(), "frame": self.frame, "omega1": self.omega1,
                "eigenvalues_real": self.eigenvalues.real.tolist(), "eigenvalues_imag": self.eigenvalues.imag.tolist(),
                "log_decrements": self.log_decrements.tolist()}

    def to_xarray(self):
        import xarray as xr

        return xr.Dataset(
            {"decay_rate": (("speed", "mode"), self.eigenvalues.real, {"units": "1/s"}),
             "whirl_speed_rotating": (("speed", "mode"), self.eigenvalues.imag, {"units": "rad/s"}),
             "whirl_speed_fixed": (("speed", "mode"), self.whirl_speeds, {"units": "rad/s"}),
             "log_decrement": (("speed", "mode"), self.log_decrements, {"units": "1"}),
             "damping_ratio": (("speed", "mode"), self.damping_ratios, {"units": "1"}),
             "whirl": (("speed", "mode"), self.whirl)},
            coords={"speed": ("speed", self.speeds, {"units": "rad/s"}), "mode": np.arange(self.eigenvalues.shape[1])},
            attrs={"omega1": self.omega1, "frame": self.frame})

    def plot(self, ax=None, **kw):
        """Campbell diagram into ``ax`` (one Axes, or two with the decay rates) or a new figure.

        Returns the Figure and saves nothing; keywords as :func:`anisorotor.plotting.modal.plot_campbell`.

        Examples
        --------
        >>> import matplotlib.pyplot as plt
        >>> import numpy as np
        >>> from anisorotor import load_case
        >>> fig, ax = plt.subplots()
        >>> campbell(load_case("model3"), np.linspace(0, 300, 31)).plot(ax=ax) is fig
        True
        >>> plt.close(fig)
        """
        return plot_campbell(self, ax, **kw)


def campbell(model, speeds, frame: str | None = None, modes: int | None = None, below: float | None = None,
             solver: str = "auto") -> CampbellResult:
    """Campbell diagram: eigenvalues at each speed, modes tracked across speeds.

    Modes are followed by matching eigenvectors of neighbouring speeds (modal
    assurance criterion weighted by eigenvalue distance, optimal assignment),
    not by sorting, so crossing and veering curves keep their identity.

    Eigenvalues are computed in chunks of 32 speeds, so a large rotor does not
    hold every speed's state matrix and eigenvectors in memory at once.

    ``modes`` (and/or ``below``, rad/s): only the lowest ``modes`` eigenvalue pairs, or as many
    as have ``|lambda| < below`` at the first speed, at every speed (``solver`` as in
    :func:`modal`; the sparse route starts each speed's Arnoldi from the last speed's modes).

    Examples
    --------
    >>> import numpy as np
    >>> from anisorotor import load_case
    >>> c = campbell(load_case("model3"), np.linspace(0, 300, 31))
    >>> c.eigenvalues.shape
    (31, 8)
    """
    speeds = np.asarray(speeds, dtype=float)
    if modes is None and below is None:
        sys = time_invariant_equations(model, speeds, "campbell", frame)
        lam, q = _dense_sweep(sys, speeds)
        w1 = _omega1(sys)
    elif _route(model, solver) == "dense":
        sys = time_invariant_equations(model, speeds, "campbell", _few_frame(model, frame))
        lam, q = _dense_sweep(sys, speeds)
        idx = np.array([_nearest(row, 2 * _sweep_pairs(modes, below, lam[0]), 0.0) for row in lam])
        lam, q = np.take_along_axis(lam, idx, 1), np.take_along_axis(q, idx[:, None, :], 2)
        w1 = _omega1(sys)
    else:
        sys, lam, whirl = _sparse_sweep(model, speeds, _few_frame(model, frame), modes, below)
        return CampbellResult(speeds, lam, whirl, _sparse_omega1(model, sys), sys.frame)
    out, outq = _track(lam, q / np.linalg.norm(q, axis=1, keepdims=True).clip(1e-300))
    return CampbellResult(speeds, out, _whirl(sys, outq), w1, sys.frame)


def _dense_sweep(sys, speeds):
    """Every eigenvalue and the coordinates q of every eigenvector at each speed (chunks of 32)."""
    n = sys.n
    size = sys.state_matrix(speeds[:1]).shape[-1]  # 2n, less the first-order bearing states' n
    lam = np.empty((speeds.size, size), complex)
    q = np.empty((speeds.size, n, size), complex)
    for c in range(0, speeds.size, 32):
        lam[c:c + 32], vecs = np.linalg.eig(sys.state_matrix(speeds[c:c + 32]))
        q[c:c + 32] = np.moveaxis(sys.displacements(np.moveaxis(vecs, 1, 0)), 0, 1)
    return lam, q


def _sweep_pairs(modes, below, lam0) -> int:
    """Pairs to follow: ``modes``, or those with |lambda| < ``below`` in ``lam0`` (the first speed's)."""
    if below is None:
        return _pairs_asked(modes)
    if not (np.isfinite(below) and below > 0):
        raise ValueError(f"below: must be a positive frequency in rad/s, got {below}")
    count = int(np.ceil(np.sum(np.abs(lam0) < below) / 2))
    if count == 0:
        raise ValueError(f"below: no mode below {below:g} rad/s at the first speed")
    return count if modes is None else min(count, _pairs_asked(modes))


def _sparse_sweep(model, speeds, frame, modes, below):
    """Few modes at each speed by shift-invert Arnoldi, each started from the last speed's modes and
    matched to them as it comes (:func:`_match`): tracked eigenvalues and whirl, and nothing of the
    model's size kept but the last speed's vectors.
    """
    every = sparse_equations(model, frame)  # the equations' protocol: at_speed, itself unless tabulated
    sys = every.at_speed(speeds[0])
    pairs = _sparse_pairs(sys, speeds[0], modes, below)
    lam = np.empty((speeds.size, 2 * pairs), complex)
    whirl = np.empty((speeds.size, 2 * pairs), int)
    v0 = last = None
    for i, w in enumerate(speeds):
        sys = every.at_speed(w)
        m, d, c = _sparse_at(sys, w)
        now, z = quadratic_modes(m, d, c, 2 * pairs, 0.0, v0=v0)
        q = z[: sys.n] / np.linalg.norm(z[: sys.n], axis=0).clip(1e-300)
        if last is not None:
            cols = _match(*last, now, q)
            now, q, z = now[cols], q[:, cols], z[:, cols]
        lam[i], whirl[i] = now, _sparse_whirl(sys, m, d, q)
        last, v0 = (now, q), np.real(z.sum(axis=1))
    return sys, lam, whirl


def _sparse_pairs(sys, speed, modes, below) -> int:
    """The pairs a sparse sweep follows: ``modes``, or as many as lie below ``below`` at ``speed`` (the count
    grown until the farthest mode found is above it), at most as many as the equations have.
    """
    m, d, c = _sparse_at(sys, speed)
    most = min(finite_count(m, d), 2 * sys.n - 2) // 2
    if below is None:
        return min(_pairs_asked(modes), most)
    pairs = 4 if modes is None else _pairs_asked(modes)
    while True:
        lam0, _ = quadratic_modes(m, d, c, 2 * min(pairs, most), 0.0)
        if np.max(np.abs(lam0)) >= below or pairs >= most:
            break
        pairs *= 2
    return _sweep_pairs(modes, below, lam0)


def _match(last_lam, last_q, lam, q) -> np.ndarray:
    """The order of ``lam`` (and the columns ``q``, unit norm) that follows the modes ``last_lam``, ``last_q``
    of the neighbouring speed: modal assurance criterion and eigenvalue distance, optimal assignment.
    """
    # scipy.optimize (a quarter of a second to import) only for the Campbell diagram's mode tracking, not
    # for every modal analysis
    from scipy.optimize import linear_sum_assignment

    mac = np.abs(last_q.conj().T @ q) ** 2
    scale = max(1.0, np.max(np.abs(lam)))
    dist = np.abs(last_lam[:, None] - lam[None, :]) / scale
    return linear_sum_assignment((1.0 - mac) + dist)[1]  # rows come back as 0..m-1


def _track(lam, q):
    """Columns reordered so that each follows one mode across speeds (MAC and eigenvalue distance)."""
    out = np.empty_like(lam)
    outq = np.empty_like(q)
    out[0], outq[0] = lam[0], q[0]
    for k in range(1, lam.shape[0]):
        cols = _match(out[k - 1], outq[k - 1], lam[k], q[k])
        out[k] = lam[k, cols]
        outq[k] = q[k][:, cols]
    return out, outq


def _sparse_omega1(model, sys) -> float:
    """:func:`_omega1` by the sparse route: the undamped quadratic problem at rest (coefficients tabulated
    over speed taken at speed 0; NaN where the table does not reach it).
    """
    try:
        sys = sparse_equations(model, sys.frame).at_speed(0.0)
    except SpeedTableError:
        return float("nan")
    m, k0 = sys.mats["M"], sys.mats["K0"]
    return float(np.min(np.abs(quadratic_modes(m, 0.0 * m, k0, 2)[0])))


def _omega1(sys) -> float:
    """The first natural frequency at rest; NaN where a coefficient table does not reach speed 0."""
    try:
        return float(natural_frequencies(sys)[0])
    except SpeedTableError:
        return float("nan")


def rest_frequencies(sys: LinearSystem, count: int | None = None) -> np.ndarray:
    """Natural frequencies as the seed reads them: Im(lambda) > 0 at rest, damping included, ascending
    (empty where a coefficient table does not reach speed 0).  ``count``: only the lowest so many, by
    shift-invert Arnoldi at 0 (:func:`anisorotor.numerics.few_modes.quadratic_modes`: nothing of the state's size is
    formed).
    """
    if count is not None:
        sys = getattr(sys, "full", sys)  # condensed periodic equations: at rest, the uncondensed have the same modes
        k = min(2 * count, finite_count(sys.mass(), sys.damping(0.0)) - 1)
        lam, _ = quadratic_modes(sys.mass(), sys.damping(0.0), sys.stiffness(0.0), k)
        return np.sort(lam.imag[lam.imag > 0])[:count]
    try:
        w = modal(sys, 0.0).damped_frequencies
    except SpeedTableError:
        return np.zeros(0)
    return w[w > 0]  # not the first-order states of damped massless bearings (real eigenvalues)


def rest_frequency_summary(rotor) -> tuple[list[float], str]:
    """The natural frequencies at rest (rad/s) for a case summary, and a note where there are none:
    a bearing table that does not reach speed 0 has no coefficients at rest.
    """
    try:
        return [float(w) for w in natural_frequencies(rotor)], ""
    except SpeedTableError as exc:
        return [], f"no natural frequencies at rest: {exc}"
