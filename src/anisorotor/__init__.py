"""anisorotor: dynamics of anisotropic rotors (after Malta 2009).

A shaft of elements with asymmetric cross-sections at different orientations
(massless, or with distributed mass and shear), rigid disks with gyroscopic
moments, internal and external damping, gravity and unbalance, rigid or
anisotropic flexible bearings, in the rotating or the fixed frame; eigenvalues,
Campbell diagrams, stability charts, Floquet stability of periodic equations,
time response at constant speed, in a run-up and under a driving torque,
spectral maps and spectrograms; sweeps of case keys (grids, Monte Carlo) on Dask into Zarr.

Loading is lazy (SPEC 1): ``import anisorotor`` binds only the names; the module that defines one is
imported when the name is first used (module ``__getattr__``), so a script or command that needs the
modal analysis does not load numba, scipy.integrate, xarray or the compiled kernels.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the eager imports, for type checkers and editors
    from anisorotor.model.damping import Damping
    from anisorotor.model.elements import (Disk, FlexibleBearing, Material, PointMass, RigidSupport, ShaftElement,
                                           twisted_shaft)
    from anisorotor.model.cracks import Crack
    from anisorotor.model.contacts import Contact
    from anisorotor.model.rotor import Rotor, RotorError
    from anisorotor.model.sections import Annulus, Circle, Ellipse, FlattedCircle, GeneralSection, Rectangle
    from anisorotor.model.options import ModelOptions
    from anisorotor.equations import LinearSystem, PeriodicSystem, as_equations, default_frame
    from anisorotor.analysis.modal import modal, campbell, natural_frequencies, ModalResult, CampbellResult
    from anisorotor.analysis.eigen_stability import unstable_intervals, stability_chart
    from anisorotor.analysis.stability_results import StabilityResult, ChartResult
    from anisorotor.analysis.stability import stability, chart, EigenMethod, FloquetMethod, HillMethod
    from anisorotor.cases.files import load_case, save_case, list_cases, CaseError
    from anisorotor.cases.ross import from_ross, import_ross
    from anisorotor.analysis.floquet import floquet, floquet_chart, floquet_unstable_intervals, FloquetResult
    from anisorotor.timedomain.simulate import simulate, harmonic_response, SimulationResult
    from anisorotor.timedomain.pieces import ConstantSpeed, RunUp, Torque, RK4, Dopri5, Newmark, SaveAt, Limit
    from anisorotor.timedomain.spectral import spectral_map, spectrogram
    from anisorotor.analysis.periodic_orbits import periodic_orbit, orbit_branch
    from anisorotor.sweeps import sweep
    from anisorotor._version import __version__  # noqa: F401  (anisorotor.__version__)

#: the module that defines each public name
_SOURCES: dict[str, tuple[str, ...]] = {
    "anisorotor.model.damping": ("Damping",),
    "anisorotor.model.elements": ("Disk", "FlexibleBearing", "Material", "PointMass", "RigidSupport", "ShaftElement",
                                  "twisted_shaft"),
    "anisorotor.model.cracks": ("Crack",),
    "anisorotor.model.contacts": ("Contact",),
    "anisorotor.model.rotor": ("Rotor", "RotorError"),
    "anisorotor.model.sections": ("Annulus", "Circle", "Ellipse", "FlattedCircle", "GeneralSection", "Rectangle"),
    "anisorotor.model.options": ("ModelOptions",),
    "anisorotor.equations": ("LinearSystem", "PeriodicSystem", "as_equations", "default_frame"),
    "anisorotor.analysis.modal": ("modal", "campbell", "natural_frequencies", "ModalResult", "CampbellResult"),
    "anisorotor.analysis.eigen_stability": ("unstable_intervals", "stability_chart"),
    "anisorotor.analysis.stability_results": ("StabilityResult", "ChartResult"),
    "anisorotor.analysis.stability": ("stability", "chart", "EigenMethod", "FloquetMethod", "HillMethod"),
    "anisorotor.cases.files": ("load_case", "save_case", "list_cases", "CaseError"),
    "anisorotor.cases.ross": ("from_ross", "import_ross"),
    "anisorotor.analysis.floquet": ("floquet", "floquet_chart", "floquet_unstable_intervals", "FloquetResult"),
    "anisorotor.timedomain.simulate": ("simulate", "harmonic_response", "SimulationResult"),
    "anisorotor.timedomain.pieces": ("ConstantSpeed", "RunUp", "Torque", "RK4", "Dopri5", "Newmark", "SaveAt",
                                     "Limit"),
    "anisorotor.timedomain.spectral": ("spectral_map", "spectrogram"),
    "anisorotor.analysis.periodic_orbits": ("periodic_orbit", "orbit_branch"),
    "anisorotor.sweeps": ("sweep",),
}
_WHERE = {name: module for module, names in _SOURCES.items() for name in names}
_WHERE["__version__"] = "anisorotor._version"  # from the installed metadata (importlib.metadata: 0.1 s)
#: the subpackages, reachable as attributes (``anisorotor.model``) as after an eager import
_SUBPACKAGES = ("analysis", "app", "cases", "cli", "equations", "model", "numerics", "plotting", "reduction",
                "report", "sweeps", "timedomain")

__all__ = [
    "ModelOptions", "LinearSystem", "PeriodicSystem", "as_equations", "default_frame",
    "natural_frequencies", "Damping", "Disk", "FlexibleBearing", "Material", "RigidSupport", "ShaftElement",
    "twisted_shaft", "Rotor", "RotorError", "Circle", "Ellipse", "FlattedCircle",
    "GeneralSection", "Rectangle", "modal", "campbell", "ModalResult", "CampbellResult",
    "stability", "chart", "EigenMethod", "FloquetMethod", "HillMethod",
    "unstable_intervals", "stability_chart", "StabilityResult", "ChartResult",
    "load_case", "save_case", "list_cases", "CaseError", "PointMass", "Crack", "Contact", "from_ross", "import_ross",
    "Annulus",
    "floquet", "floquet_chart", "floquet_unstable_intervals", "FloquetResult",
    "simulate", "harmonic_response", "SimulationResult", "ConstantSpeed", "RunUp", "Torque", "RK4", "Dopri5",
    "Newmark", "SaveAt", "Limit", "spectral_map", "spectrogram", "periodic_orbit", "orbit_branch", "sweep",
]


def __getattr__(name: str):
    """A public name or subpackage, imported on first use and then bound in the package."""
    module = _WHERE.get(name)
    if module is not None:
        value = getattr(importlib.import_module(module), name)
    elif name in _SUBPACKAGES:
        value = importlib.import_module(f"{__name__}.{name}")
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_WHERE) | set(_SUBPACKAGES))
