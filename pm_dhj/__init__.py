"""pm_dhj: dimensionally homogeneous Jacobians of parallel manipulators.

The pipeline a pose travels through, one sub-package per stage: ``model`` (URDF + loops,
registry) -> ``kinematics`` (engines: loop closure, screws ``G_a``/``G_c``, closed forms) ->
``dhj`` (``J_a``, selection ``S``, ``J_dh``, indices) -> ``study`` (sweeps, designs) -> ``io``
(tables, reports) and ``viz`` (Meshcat); ``cli`` is the command line. See README.md for the
conventions.
"""

from .conventions import MotionType
from .dhj import (
    Evaluation,
    PoseJacobians,
    SelectionSpec,
    compile_selection,
    evaluate,
    evaluate_arm,
    query,
    query_arm,
    selections_at,
)
from .errors import (
    ClosureError,
    InputError,
    ModelError,
    PmDhjError,
    SelectionError,
    UnreachablePoseError,
)
from .kinematics import Engine, KinematicState, Pm2PUS2PRS, SerialArm
from .model import ClosedLoopModel, from_pinocchio, load, make_engine
from .study import Grid, SweepResult, design_study, sweep

__version__ = "0.1.0"

__all__ = [
    "ClosedLoopModel",
    "ClosureError",
    "Engine",
    "Evaluation",
    "Grid",
    "InputError",
    "KinematicState",
    "ModelError",
    "MotionType",
    "PmDhjError",
    "Pm2PUS2PRS",
    "PoseJacobians",
    "SelectionError",
    "SelectionSpec",
    "SerialArm",
    "SweepResult",
    "UnreachablePoseError",
    "compile_selection",
    "design_study",
    "evaluate",
    "evaluate_arm",
    "from_pinocchio",
    "load",
    "make_engine",
    "query",
    "query_arm",
    "selections_at",
    "sweep",
]
