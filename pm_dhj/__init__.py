"""pm_dhj: dimensionally homogeneous Jacobians of parallel manipulators.

Floors from the bottom up (docs/guide/overview.md draws them): ``core`` (errors, units,
conventions, validation) -> ``kinematics`` (loop closure, screws ``G_a``/``G_c``) ->
``engines`` (one interface: closed forms, serial arms) -> ``build`` (a Pinocchio model + loops +
task -> a loaded mechanism) -> ``formats`` (every file reader and writer) -> ``model`` (the
bundled mechanisms) -> ``io`` -> ``dhj`` (``J_a``, selection ``S``, ``J_dh``, indices) ->
``differentiation`` -> ``study`` (sweeps, designs) -> ``reports`` and ``viz`` -> ``cli``.
"""

import importlib

__version__ = "0.1.0"

_EXPORTS = {
    "ClosedLoopModel": ".model",
    "ClosureError": ".errors",
    "Engine": ".engines",
    "Evaluation": ".dhj",
    "Grid": ".study",
    "InputError": ".errors",
    "KinematicState": ".kinematics",
    "ModelError": ".errors",
    "MotionType": ".conventions",
    "Pm2PUS2PRS": ".engines",
    "PmDhjError": ".errors",
    "PoseJacobians": ".dhj",
    "SelectionError": ".errors",
    "SelectionSpec": ".dhj",
    "SerialArm": ".engines",
    "SweepResult": ".study",
    "UnreachablePoseError": ".errors",
    "compile_selection": ".dhj",
    "design_study": ".study",
    "evaluate": ".dhj",
    "evaluate_arm": ".dhj",
    "from_pinocchio": ".model",
    "load": ".model",
    "make_engine": ".model",
    "query": ".dhj",
    "query_arm": ".dhj",
    "selections_at": ".dhj",
    "sensitivities": ".differentiation",
    "sensitivity": ".differentiation",
    "Sensitivity": ".differentiation",
    "sweep": ".study",
}
"""Public name -> the module that defines it, imported on first use: ``import pm_dhj`` (and
``pm-dhj --version``) loads neither Pinocchio nor Matplotlib."""


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name], __name__), name)
        globals()[name] = value
        return value
    if name in (
        "build",
        "cli",
        "conventions",
        "core",
        "differentiation",
        "engines",
        "formats",
        "reports",
        "statuses",
        "dhj",
        "errors",
        "io",
        "kinematics",
        "model",
        "study",
        "viz",
        "units",
        "validate",
        "spatial",
        "rotations",
    ):
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'pm_dhj' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))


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
    "sensitivities",
    "sensitivity",
    "Sensitivity",
    "sweep",
]
