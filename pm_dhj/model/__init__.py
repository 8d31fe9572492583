"""Model stage: the closed-loop URDF format, loading, generation and the registry of mechanisms.

``format`` reads the loop declarations, ``loader`` turns a file into an engine, ``generator``
writes the bundled mechanisms, ``registry`` maps names and options to engines.
"""

from pm_dhj.build.closed_loop import ClosedLoopModel, Task, from_pinocchio, mobility
from pm_dhj.model.describe import describe, locked_mobility
from pm_dhj.model.generator import UrdfBuilder
from pm_dhj.model.registry import (
    BUNDLED_MODEL,
    MECHANISMS,
    MODELS_DIR,
    BundledMechanism,
    DesignParameter,
    Mechanism,
    design_values,
    geometry_values,
    load,
    make_engine,
    mechanism,
    resolve_model,
)

__all__ = [
    "BUNDLED_MODEL",
    "BundledMechanism",
    "ClosedLoopModel",
    "DesignParameter",
    "MECHANISMS",
    "MODELS_DIR",
    "Mechanism",
    "UrdfBuilder",
    "describe",
    "design_values",
    "from_pinocchio",
    "geometry_values",
    "load",
    "locked_mobility",
    "make_engine",
    "mechanism",
    "mobility",
    "resolve_model",
    "Task",
]
