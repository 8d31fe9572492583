# The public names of pm_dhj, imported on first use: lazy_loader.attach_stub reads the imports
# below at `import pm_dhj`, type checkers and IDEs read this stub as the package's interface.
# lazy_loader takes relative imports only: the stubs are the one place in pm_dhj that writes
# them (every .py module imports absolutely).
from . import build as build
from . import cli as cli
from . import conventions as conventions
from . import core as core
from . import dhj as dhj
from . import differentiation as differentiation
from . import engines as engines
from . import errors as errors
from . import formats as formats
from . import io as io
from . import kinematics as kinematics
from . import mechanism as mechanism
from . import model as model
from . import reports as reports
from . import rotations as rotations
from . import spatial as spatial
from . import statuses as statuses
from . import study as study
from . import units as units
from . import validate as validate
from . import viz as viz
from .core.conventions import MotionType
from .core.errors import (
    ClosureError,
    InputError,
    ModelError,
    PmDhjError,
    SelectionError,
    UnreachablePoseError,
)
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
from .differentiation import AccuracyBudget, Sensitivity, accuracy, sensitivities, sensitivity
from .engines import Engine, Pm2PUS2PRS, SerialArm
from .kinematics import KinematicState
from .model import ClosedLoopModel, from_pinocchio, load, make_engine
from .study import Grid, SweepResult, design_study, sweep

__version__: str

__all__ = [
    "AccuracyBudget",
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
    "accuracy",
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
    "sensitivities",
    "sensitivity",
    "Sensitivity",
    "sweep",
]
