"""Conventions: pose and twist names, motion types, Euler angles and the length scaling of poses.

Binding project-wide (docs: the reference mechanism):

* pose ``(x, y, z, rx, ry, rz)``: position of the platform centre (world axes, model length
  unit) and orientation ``R = Rx(rx) @ Ry(ry) @ Rz(rz)`` (intrinsic x-y'-z'', rad);
* twist ``[v; w]`` (``v_x v_y v_z w_x w_y w_z``): velocity of the platform centre and angular
  velocity, world axes; a *motion type* such as ``TyTzRxRy`` lists the independent components,
  the others are dependent (parasitic);
* a length unit only scales the length coordinates: ``[L, L, L, 1, 1, 1]``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.errors import InputError
from pm_dhj.core.rotations import (  # noqa: F401 (re-exported: the pose convention's angles)
    GIMBAL_LOCK_COS,
    euler_rate_inverse,
    euler_rate_matrix,
    euler_xyz_to_matrix,
    matrix_to_euler_xyz,
)

LENGTH_COORDS = ("x", "y", "z")
ANGLE_COORDS = ("rx", "ry", "rz")
POSE_COORDS = LENGTH_COORDS + ANGLE_COORDS
"""Names of the six pose coordinates, in array order."""

TWIST_NAMES = ("v_x", "v_y", "v_z", "w_x", "w_y", "w_z")
"""Names of the six twist components, in array order."""

_TOKEN = re.compile(r"([TR])([xyz])")


def length_weights(scale: float) -> NDArray[np.float64]:
    """``[s, s, s, 1, 1, 1]``: multiplies a pose (or a twist) to express its lengths ``s``-fold.

    >>> length_weights(1000.0).tolist()
    [1000.0, 1000.0, 1000.0, 1.0, 1.0, 1.0]
    """
    return np.array([scale, scale, scale, 1.0, 1.0, 1.0])


def scale_poses(poses: ArrayLike, scale: float) -> NDArray[np.float64]:
    """Poses ``(..., 6)`` with their length coordinates multiplied by ``scale`` (m -> mm: 1000)."""
    return np.asarray(poses, dtype=float) * length_weights(scale)


@dataclass(frozen=True)
class MotionType:
    """Independent and dependent twist components of a mechanism.

    >>> m = MotionType.parse("TyTzRxRy")
    >>> m.independent, m.dependent
    ((1, 2, 3, 4), (0, 5))
    """

    name: str
    independent: tuple

    @classmethod
    def parse(cls, text: str) -> MotionType:
        """``"TyTzRxRy"`` -> MotionType; an :class:`InputError` names a malformed text."""
        text = str(text).strip()
        tokens = _TOKEN.findall(text)
        if not tokens or "".join(a + b for a, b in tokens) != text:
            raise InputError(
                f"motion type {text!r}: write it as e.g. TyTzRxRy (T/R followed by x/y/z)"
            )
        indices = [(0 if kind == "T" else 3) + "xyz".index(axis) for kind, axis in tokens]
        if len(set(indices)) != len(indices):
            raise InputError(f"motion type {text!r}: a component is listed twice")
        return cls(text, tuple(sorted(indices)))

    @property
    def dof(self) -> int:
        return len(self.independent)

    @property
    def dependent(self) -> tuple[int, ...]:
        return tuple(i for i in range(6) if i not in self.independent)

    @property
    def dependent_coords(self) -> tuple[str, ...]:
        """Pose coordinates (of x, y, z, rx, ry, rz) that the loops fix."""
        return tuple(POSE_COORDS[i] for i in self.dependent)


@dataclass(frozen=True)
class JointMotion(MotionType):
    """The motion of a platform queried by joint values (``motion: joints``): ``J`` is its
    twist per actuator rate (6 x n), every twist component may move, and an extended
    selection has one row per actuator (``dof = n``).

    >>> m = JointMotion("joints", (0, 1, 2, 3, 4, 5), 5)
    >>> m.dof, m.dependent
    (5, ())
    """

    count: int = 6

    @property
    def dof(self) -> int:
        return self.count

    @classmethod
    def of(cls, count: int) -> JointMotion:
        """The joint-space motion of ``count`` actuators."""
        return cls("joints", tuple(range(6)), int(count))
