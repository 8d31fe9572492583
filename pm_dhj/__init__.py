"""pm_dhj: dimensionally homogeneous Jacobians of parallel manipulators.

Floors from the bottom up (docs/guide/overview.md draws them): ``core`` (errors, units,
conventions, validation) -> ``mechanism`` (the mechanism as data) -> ``kinematics`` (loop
closure, screws ``G_a``/``G_c``) -> ``engines`` (one interface: the generic engine, closed
forms, serial arms) -> ``build`` (a Pinocchio model + loops + task -> a mechanism) ->
``formats`` (every file reader and writer) -> ``model`` (the bundled mechanisms) -> ``io`` ->
``dhj`` (``J_a``, selection ``S``, ``J_dh``, indices) -> ``differentiation`` -> ``study``
(sweeps, designs) -> ``reports`` -> ``viz`` -> ``cli``.

The public names below and the sub-packages are imported on first use (``lazy_loader``; the
list is ``__init__.pyi`` beside this file): ``import pm_dhj`` (and ``pm-dhj --version``) loads
neither Pinocchio nor Matplotlib.
"""

import lazy_loader

__version__ = "0.1.0"

__getattr__, _lazy_dir, _lazy_names = lazy_loader.attach_stub(__name__, __file__)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_lazy_dir()))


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
