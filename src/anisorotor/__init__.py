"""anisorotor: dynamics of anisotropic rotors (after Malta 2009).

A shaft of elements with asymmetric cross-sections at different orientations
(massless, or with distributed mass and shear), rigid disks with gyroscopic
moments, internal and external damping, gravity and unbalance, rigid or
anisotropic flexible bearings, in the rotating or the fixed frame; eigenvalues,
Campbell diagrams, stability charts, Floquet stability of periodic equations,
time response at constant speed, in a run-up and under a driving torque,
spectral maps and spectrograms; sweeps of case keys (grids, Monte Carlo) on Dask into Zarr.
"""

from anisorotor.model.damping import Damping
from anisorotor.model.elements import (Disk, FlexibleBearing, Material, PointMass, RigidSupport, ShaftElement,
                                       twisted_shaft)
from anisorotor.model.cracks import Crack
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
from anisorotor.sweeps import sweep

from anisorotor._version import __version__  # noqa: F401  (anisorotor.__version__)

__all__ = [
    "ModelOptions", "LinearSystem", "PeriodicSystem", "as_equations", "default_frame",
    "natural_frequencies", "Damping", "Disk", "FlexibleBearing", "Material", "RigidSupport", "ShaftElement",
    "twisted_shaft", "Rotor", "RotorError", "Circle", "Ellipse", "FlattedCircle",
    "GeneralSection", "Rectangle", "modal", "campbell", "ModalResult", "CampbellResult",
    "stability", "chart", "EigenMethod", "FloquetMethod", "HillMethod",
    "unstable_intervals", "stability_chart", "StabilityResult", "ChartResult",
    "load_case", "save_case", "list_cases", "CaseError", "PointMass", "Crack", "from_ross", "import_ross", "Annulus",
    "floquet", "floquet_chart", "floquet_unstable_intervals", "FloquetResult",
    "simulate", "harmonic_response", "SimulationResult", "ConstantSpeed", "RunUp", "Torque", "RK4", "Dopri5",
    "Newmark", "SaveAt", "Limit", "spectral_map", "spectrogram", "sweep",
]
