"""The old name of :mod:`pm_dhj.core.conventions` (kept for existing imports)."""

from pm_dhj.core.conventions import (  # noqa: F401
    ANGLE_COORDS,
    LENGTH_COORDS,
    POSE_COORDS,
    TWIST_NAMES,
    JointMotion,
    MotionType,
    length_weights,
    scale_poses,
)

__all__ = [
    "ANGLE_COORDS",
    "JointMotion",
    "LENGTH_COORDS",
    "MotionType",
    "POSE_COORDS",
    "TWIST_NAMES",
    "length_weights",
    "scale_poses",
]
