"""The old name of :mod:`pm_dhj.core.validate` (kept for existing imports)."""

from pm_dhj.core.validate import (  # noqa: F401
    MAX_ANGLE,
    MAX_COUNT,
    MAX_MODEL_SIZES,
    MAX_POSES,
    MAX_SI,
    check_count,
    check_pose_magnitudes,
    check_poses,
    positive_length,
    real_array,
)

__all__ = [
    "MAX_ANGLE",
    "MAX_COUNT",
    "MAX_MODEL_SIZES",
    "MAX_POSES",
    "MAX_SI",
    "check_count",
    "check_pose_magnitudes",
    "check_poses",
    "positive_length",
    "real_array",
]
