"""The old name of :mod:`pm_dhj.core.errors` (kept for existing imports)."""

from pm_dhj.core.errors import (  # noqa: F401
    MAX_MESSAGE,
    ClosureError,
    InputError,
    ModelError,
    OutputWarning,
    PmDhjError,
    PmDhjWarning,
    Problem,
    SelectionError,
    UnreachablePoseError,
)

__all__ = [
    "ClosureError",
    "InputError",
    "MAX_MESSAGE",
    "ModelError",
    "OutputWarning",
    "PmDhjError",
    "PmDhjWarning",
    "Problem",
    "SelectionError",
    "UnreachablePoseError",
]
