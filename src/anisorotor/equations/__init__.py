"""The equations layer: the only code between a rotor's parts and the analyses.

* :func:`assemble` (:mod:`.assembly`): every part, once, in either frame;
* :mod:`.frames`: the exact change of frame every part goes through;
* :mod:`.damping`: internal and external damping as functions of matrices;
* :mod:`.reduction`: reductors (condensation, modal reduction);
* :class:`Equations` (:mod:`.protocol`): the one protocol every set of equations answers (``at_speed``,
  ``at_phase``, ``state_matrix``);
* :class:`LinearSystem` and :class:`PeriodicSystem`: the two kinds of equations;
* :class:`TabulatedSystem` (:mod:`.tabulated`): equations built at each speed, for speed-tabulated parts;
* :func:`equations` and :func:`as_equations` (:mod:`.pipeline`): rotor -> equations.
"""

from anisorotor.equations.assembly import assemble
from anisorotor.equations.frames import FRAMES, to_frame
from anisorotor.equations.periodic import PeriodicSystem
from anisorotor.equations.pipeline import (add_damping, as_equations, default_frame, equations,
                                           external_damping_coefficient, is_equations, is_time_invariant,
                                           require_time_invariant, rest_matrices, sparse_equations,
                                           time_invariant_frame)
from anisorotor.equations.reduction import condense, modal_reduction, static_condensation, truncation_error
from anisorotor.equations.system import COEFFICIENTS, FORCES, LinearSystem, PeriodicError, PhaseMatrices
from anisorotor.equations.tabulated import TabulatedSystem
from anisorotor.equations.protocol import Equations

__all__ = ["assemble", "FRAMES", "to_frame", "PeriodicSystem", "as_equations", "default_frame", "equations",
           "is_equations", "is_time_invariant", "time_invariant_frame", "external_damping_coefficient",
           "require_time_invariant", "rest_matrices", "add_damping", "condense", "modal_reduction",
           "static_condensation", "truncation_error", "COEFFICIENTS", "FORCES", "LinearSystem",
           "PeriodicError", "PhaseMatrices", "TabulatedSystem", "sparse_equations", "Equations"]
