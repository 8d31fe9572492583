"""The old name of :mod:`pm_dhj.core.statuses` (kept for existing imports)."""

from pm_dhj.core.statuses import (  # noqa: F401
    Singularity,
    Status,
)

__all__ = [
    "Singularity",
    "Status",
]
