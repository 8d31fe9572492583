"""The old name of :mod:`pm_dhj.core.spatial` (kept for existing imports)."""

from pm_dhj.core.spatial import (  # noqa: F401
    line_wrench,
    moment_about,
    point_velocity,
    point_velocity_matrix,
    point_velocity_rows,
    skew,
)

__all__ = [
    "line_wrench",
    "moment_about",
    "point_velocity",
    "point_velocity_matrix",
    "point_velocity_rows",
    "skew",
]
