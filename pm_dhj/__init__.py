"""pm_dhj: dimensionally homogeneous Jacobians of parallel manipulators.

Pipeline: model (URDF + loops) -> closure -> screws (G_a, G_c) -> J_a -> selection (S) ->
dhj (J_dh, indices) -> sweep -> report. See README.md for the conventions.
"""
from .analytic import Pm2PUS2PRS
from .errors import (ClosureError, InputError, ModelError, PmDhjError, SelectionError,
                     UnreachablePoseError)
from .motion import MotionType
from .pipeline import Evaluation, PoseJacobians, evaluate, query
from .selection import SelectionSpec, compile_selection
from .sweep import Grid, SweepResult, sweep
from .loader import ClosedLoopModel, load

__all__ = [
    "Pm2PUS2PRS", "ClosureError", "InputError", "ModelError", "PmDhjError", "SelectionError",
    "UnreachablePoseError", "MotionType", "Evaluation", "evaluate", "SelectionSpec",
    "compile_selection", "PoseJacobians", "query", "Grid", "SweepResult", "sweep", "ClosedLoopModel", "load",
]
__version__ = "0.1.0"
