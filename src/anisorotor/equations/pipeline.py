"""From a rotor to its equations: assemble in a frame, condense, damp, reduce if asked.

:func:`equations` is the pipeline; :func:`as_equations` is what every analysis
calls with "a rotor or equations"; :func:`require_time_invariant` is the one
check that an analysis needing time invariance makes.
"""

from __future__ import annotations

import numpy as np

from anisorotor.equations.assembly import SpeedAssembly, assemble, disk_damping_terms, is_time_invariant, scatter
from anisorotor.equations.damping import damping_terms
from anisorotor.equations.frames import FRAMES, check_frame
from anisorotor.equations.periodic import PeriodicSystem
from anisorotor.equations.reduction import massless_sets, modal_reduction, needs_phase_condensation, static_condensation
from anisorotor.equations.system import COEFFICIENTS, LinearSystem, PeriodicError
from anisorotor.equations.protocol import Equations
from anisorotor.equations.tabulated import TabulatedSystem
from anisorotor.equations.damping import external_coefficient

__all__ = ["time_invariant_frame", "equations", "sparse_equations", "as_equations", "default_frame",
           "is_time_invariant", "require_time_invariant", "is_equations", "rest_matrices", "add_damping",
           "external_damping_coefficient"]

def time_invariant_frame(rotor) -> str | None:
    """The frame in which the rotor's equations are time-invariant (rotating first), or None (Table 1.1)."""
    return next((f for f in FRAMES if is_time_invariant(rotor, f)), None)


def default_frame(rotor) -> str:
    """The frame in which the rotor is time-invariant, if there is one; else the rotating frame.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> default_frame(load_case("model3")), default_frame(load_case("flexible3-mu03"))
    ('rotating', 'rotating')
    """
    return time_invariant_frame(rotor) or "rotating"


def rest_matrices(eq) -> tuple[np.ndarray, np.ndarray]:
    """``(M, K)`` of condensed equations at rest, phase 0: the matrices of the natural frequencies
    (tabulated coefficients taken at speed 0, which the table must hold).
    """
    eq = eq.at_speed(0.0)
    rest = eq.rest() if isinstance(eq, PeriodicSystem) else eq
    return rest.mass(0.0), rest.stiffness(0.0, 0.0, 0.0)


def add_damping(eq, spec, disk_terms):
    """Condensed equations with a :class:`~anisorotor.model.damping.Damping` added (module notes of
    :mod:`anisorotor.equations.damping`).
    """
    if not (spec.has_internal or spec.has_external):
        return eq
    if isinstance(eq, PeriodicSystem):
        if eq.at_phase([0.0]).first_order.size:
            raise ValueError("damping: modal (internal/external) damping with damped massless bearings is not "
                             "supported; give the bearings a mass")
        m, k = rest_matrices(eq)
        mats, loads = damping_terms(spec, m, k, eq.dofs, eq.frame, disk_terms)
        return PeriodicSystem(eq.full, mats, loads, eq.basis)
    m, k = rest_matrices(eq)
    mats, loads = damping_terms(spec, m, k, eq.dofs, eq.frame, disk_terms)
    out = dict(eq.mats)
    for key, v in mats.items():
        out[key] = out[key] + v if key in out else v
    forces = {key: v + loads[key] if key in loads else v for key, v in eq.forces.items()}
    return LinearSystem(out, forces, eq.dofs, eq.expand, eq.frame, eq.all_dofs)


def equations(rotor, frame: str | None = None, *, condense: bool = True, damping: bool = True,
              modes: int | None | str = "model", speed: float | None = None):
    """The equations of motion of ``rotor`` in ``frame``: the one pipeline.

    Parameters
    ----------
    rotor : Rotor
    frame : {"rotating", "fixed"}, optional
        Default: :func:`default_frame` (the time-invariant one if there is one).
    condense : bool
        Remove the massless DOFs (Sec. 2.8), at each phase where they vary.
    damping : bool
        Add the rotor's internal and external damping (bearing damping is a part's
        and always there).
    modes : int, None or "model"
        Modal reduction to this many modes; ``"model"`` (default): the case's
        ``[model] modes``; None: none.
    speed : float, optional
        For a rotor with coefficients tabulated over speed
        (:attr:`~anisorotor.model.rotor.Rotor.is_speed_dependent`): the equations at this
        speed.  Without it such a rotor gives a
        :class:`~anisorotor.equations.tabulated.TabulatedSystem`, which builds them
        at each speed asked for.  Ignored for other rotors (nothing depends on it).

    Returns
    -------
    LinearSystem, PeriodicSystem or TabulatedSystem

    Examples
    --------
    >>> from anisorotor import load_case
    >>> eq = equations(load_case("model3"))
    >>> eq.frame, eq.n, eq.is_periodic
    ('rotating', 4, False)
    >>> equations(load_case("model3"), "fixed").is_periodic
    True
    """
    frame = check_frame(frame or default_frame(rotor))
    if rotor.is_speed_dependent:
        if speed is None:
            parts = SpeedAssembly(rotor, frame)  # the parts not tabulated over speed placed once
            return TabulatedSystem(rotor, frame, lambda r: _pipeline(r, frame, condense, damping, modes, parts(r)),
                                   not is_time_invariant(rotor, frame), parts.tabulated)
        rotor = rotor.at_speed(speed)
    return _pipeline(rotor, frame, condense, damping, modes, assemble(rotor, frame))


def _pipeline(rotor, frame, condense, damping, modes, full):
    """:func:`equations` from the rotor's full assembled equations ``full`` on: condensation, damping, reduction."""
    spec = rotor.damping if damping and (rotor.damping.has_internal or rotor.damping.has_external) else None
    disk_terms = disk_damping_terms(rotor) if spec else []
    if not condense:
        return add_damping(full, spec, disk_terms) if spec else full
    sets = massless_sets(full)
    eq = PeriodicSystem(full) if needs_phase_condensation(full, sets) else static_condensation(full, sets)
    if spec:
        eq = add_damping(eq, spec, disk_terms)
    n_modes = rotor.options.modes if modes == "model" else modes
    if n_modes:
        eq = modal_reduction(eq, int(n_modes))
    return eq


def sparse_equations(rotor, frame: str | None = None, speed: float | None = None) -> LinearSystem | TabulatedSystem:
    """The rotor's equations with scipy.sparse CSR matrices, for the few-modes eigensolver.

    The same assembly as :func:`equations`, kept sparse and not condensed: for a time-invariant
    rotor.  Massless coordinates (a massless shaft's nodes, a massless bearing housing or pedestal,
    with or without damping) stay as they are: their rows are the constraints that condensation
    would solve, and the few-modes solver takes them as part of the quadratic eigenproblem
    (:mod:`anisorotor.numerics.few_modes`), so the condensed modes come out with nothing dense formed.
    Bearing damping is a part's; the rotor's damping may be an external coefficient ``d_a``
    (sparse, on the disks).  Modal internal damping, ``D_a`` and periodic equations are refused
    with the reason: the dense :func:`equations` takes them.  ``speed``, as for :func:`equations`: a rotor with
    coefficients tabulated over speed gives the equations at that speed, or without it a
    :class:`~anisorotor.equations.tabulated.TabulatedSystem` that builds them at each speed asked for.

    Examples
    --------
    >>> from anisorotor import load_case
    >>> eq = sparse_equations(load_case("model3"))
    >>> eq.n, int((abs(eq.mats["M"]).sum(axis=1) == 0).sum())  # 4 massless shaft coordinates of 8
    (8, 4)
    """
    frame = check_frame(frame or default_frame(rotor))
    if rotor.is_speed_dependent:
        if speed is None:  # built at each speed asked for, as equations() does
            return TabulatedSystem(rotor, frame, lambda r: sparse_equations(r, frame),
                                   not is_time_invariant(rotor, frame))
        rotor = rotor.at_speed(speed)
    full = assemble(rotor, frame, sparse=True)
    if full.is_periodic:
        raise PeriodicError(f"modes: the equations are periodic in the {frame} frame; the few-modes solver needs "
                            "time-invariant ones")
    spec = rotor.damping
    if spec.has_internal or spec.external_ratio:
        raise ValueError("modes: the few-modes solver takes bearing damping and damping.external_coefficient only "
                         "(internal damping and D_a are built on dense modes at rest)")
    if spec.external_coefficient:
        mats, _ = scatter(disk_damping_terms(rotor), full.dofs, frame, sparse=True)
        full.mats["D0"] = full.mats["D0"] + spec.external_coefficient * mats["D0"]
    return full


def external_damping_coefficient(rotor) -> float:
    """The rotor's external damping coefficient d_a in N s/m (converted from D_a if given that way)."""
    if not rotor.damping.has_external:
        return 0.0
    eq = equations(rotor, "rotating", damping=False, modes=None)
    m, k = rest_matrices(eq)
    return external_coefficient(rotor.damping, m, k, disk_damping_terms(rotor),
                                eq.dofs)


#: whether a type answers the protocol: the check is structural, and a type answers it for all its instances
#: (a runtime check of a protocol with properties evaluates them, ~4 ms for a LinearSystem's is_periodic)
_EQUATION_TYPES: dict[type, bool] = {}


def is_equations(obj) -> bool:
    """Whether ``obj`` answers the equations' protocol (:class:`~anisorotor.equations.protocol.Equations`)."""
    kind = type(obj)
    if kind not in _EQUATION_TYPES:
        _EQUATION_TYPES[kind] = isinstance(obj, Equations)
    return _EQUATION_TYPES[kind]


def as_equations(model, frame: str | None = None):
    """Equations from "a rotor or equations": a Rotor goes through :func:`equations` (in ``frame``,
    default :func:`default_frame`); equations are returned as they are (``frame``, if given, must be theirs).
    """
    if is_equations(model):
        if frame is not None and check_frame(frame) != model.frame:
            raise ValueError(f"frame: these equations are in the {model.frame} frame, not {frame}; "
                             "pass the rotor to change frames")
        return model
    if not hasattr(model, "mesh"):
        raise TypeError(f"expected a Rotor or equations, got {type(model).__name__}")
    return equations(model, frame)


def require_time_invariant(eq, what: str, speeds=None):
    """``eq`` as time-invariant :class:`LinearSystem`, or a :class:`PeriodicError` naming ``what``.

    Periodic equations are time-invariant at rest only (the phase stands still):
    with ``speeds`` all zero they are frozen at phase 0.
    """
    if not eq.is_periodic:
        return eq
    if speeds is not None and np.all(np.asarray(speeds, dtype=float) == 0.0):
        eq = eq.at_speed(0.0)
        return eq.rest() if isinstance(eq, PeriodicSystem) else _frozen(eq)
    raise PeriodicError(f"{what}: the equations are periodic in the {eq.frame} frame (anisotropic bearings in "
                        "the rotating frame, an asymmetric shaft or disk in the fixed frame), so eigenvalues at speed "
                        "mean nothing; use floquet (or the frame where the rotor is time-invariant, if any)")


def _frozen(eq: LinearSystem) -> LinearSystem:
    pm = eq.at_phase([0.0])
    m = pm.M if pm.M.ndim == 2 else pm.M[0]
    mats = {"M": m, **{k: getattr(pm, k)[0] for k in COEFFICIENTS[1:]}}
    return LinearSystem(mats, dict(eq.forces), list(eq.dofs), eq.expand, eq.frame, eq.all_dofs)
