"""Model stage: the closed-loop URDF format, loading it into an engine, generating the bundled
mechanisms, and the registry that maps names and options to engines."""
from .describe import describe, locked_mobility
from .generator import UrdfBuilder
from .loader import ClosedLoopModel, load, mobility
from .registry import (BUNDLED_MODEL, MECHANISMS, MODELS_DIR, Mechanism, geometry_values,
                       make_engine, mechanism, resolve_model)

__all__ = ["BUNDLED_MODEL", "ClosedLoopModel", "MECHANISMS", "MODELS_DIR", "Mechanism", "UrdfBuilder",
           "describe", "geometry_values", "load", "locked_mobility", "make_engine", "mechanism",
           "mobility", "resolve_model"]
