"""The old name of :mod:`pm_dhj.core.rotations` (kept for existing imports)."""

from pm_dhj.core.rotations import (  # noqa: F401
    GIMBAL_LOCK_COS,
    SMALL_ANGLE,
    euler_rate_inverse,
    euler_rate_matrix,
    euler_xyz_to_matrix,
    log3,
    matrix_to_euler_xyz,
    quaternion_conjugate,
    quaternion_log,
    quaternion_matrix,
    quaternion_product,
    quaternion_step,
)

__all__ = [
    "GIMBAL_LOCK_COS",
    "SMALL_ANGLE",
    "euler_rate_inverse",
    "euler_rate_matrix",
    "euler_xyz_to_matrix",
    "log3",
    "matrix_to_euler_xyz",
    "quaternion_conjugate",
    "quaternion_log",
    "quaternion_matrix",
    "quaternion_product",
    "quaternion_step",
]
