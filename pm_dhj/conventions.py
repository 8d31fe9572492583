"""Conventions: pose and twist names, motion types, Euler angles and the length scaling of poses.

Binding project-wide (``MODEL_2PUS_2PRS.md``):

* pose ``(x, y, z, rx, ry, rz)``: position of the platform centre (world axes, model length
  unit) and orientation ``R = Rx(rx) @ Ry(ry) @ Rz(rz)`` (intrinsic x-y'-z'', rad);
* twist ``[v; w]`` (``v_x v_y v_z w_x w_y w_z``): velocity of the platform centre and angular
  velocity, world axes; a *motion type* such as ``TyTzRxRy`` lists the independent components,
  the others are dependent (parasitic);
* a length unit only scales the length coordinates: ``[L, L, L, 1, 1, 1]``.
"""

import re
from dataclasses import dataclass

import numpy as np

from .errors import InputError

LENGTH_COORDS = ("x", "y", "z")
ANGLE_COORDS = ("rx", "ry", "rz")
POSE_COORDS = LENGTH_COORDS + ANGLE_COORDS
"""Names of the six pose coordinates, in array order."""

TWIST_NAMES = ("v_x", "v_y", "v_z", "w_x", "w_y", "w_z")
"""Names of the six twist components, in array order."""

_TOKEN = re.compile(r"([TR])([xyz])")


def length_weights(scale):
    """``[s, s, s, 1, 1, 1]``: multiplies a pose (or a twist) to express its lengths ``s``-fold.

    >>> length_weights(1000.0).tolist()
    [1000.0, 1000.0, 1000.0, 1.0, 1.0, 1.0]
    """
    return np.array([scale, scale, scale, 1.0, 1.0, 1.0])


def scale_poses(poses, scale):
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
    def parse(cls, text):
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
    def dof(self):
        return len(self.independent)

    @property
    def dependent(self):
        return tuple(i for i in range(6) if i not in self.independent)

    @property
    def dependent_coords(self):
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
    def dof(self):
        return self.count

    @classmethod
    def of(cls, count):
        """The joint-space motion of ``count`` actuators."""
        return cls("joints", tuple(range(6)), int(count))


def euler_xyz_to_matrix(rx, ry, rz):
    """Rotation matrix ``Rx(rx) @ Ry(ry) @ Rz(rz)`` (intrinsic x-y'-z'', SciPy's ``"XYZ"``).

    Parameters
    ----------
    rx, ry, rz : array_like, broadcastable shapes (...), rad

    Returns
    -------
    array, shape (..., 3, 3)

    >>> np.round(euler_xyz_to_matrix(0.0, 0.0, np.pi / 2) @ [1.0, 0, 0], 12)
    array([0., 1., 0.])
    """
    rx, ry, rz = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (rx, ry, rz)))
    (cx, sx), (cy, sy), (cz, sz) = ((np.cos(a), np.sin(a)) for a in (rx, ry, rz))
    # the product Rx Ry Rz written out (SciPy's from_euler("XYZ") is the tests' reference; the
    # closed form is ~20x faster on the large batches of sweeps and design studies)
    rows = [
        [cy * cz, -cy * sz, sy],
        [cx * sz + sx * sy * cz, cx * cz - sx * sy * sz, -sx * cy],
        [sx * sz - cx * sy * cz, sx * cz + cx * sy * sz, cx * cy],
    ]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


GIMBAL_LOCK_COS = 1e-12
"""Below this ``cos(ry)`` a rotation is at gimbal lock for :func:`matrix_to_euler_xyz`."""


def matrix_to_euler_xyz(rot):
    """Inverse of :func:`euler_xyz_to_matrix` on the branch ``|ry| <= pi/2``.

    Parameters
    ----------
    rot : array, shape (..., 3, 3) or (3, 3)

    Returns
    -------
    array, shape (..., 3): ``(rx, ry, rz)``, rad

    One closed form of ``R = Rx Ry Rz`` serves one matrix and a batch alike (one matrix is a
    batch of one, so a query and a sweep report the same angles): ``rx = atan2(-R12, R22)``,
    ``ry = atan2(R02, |(R12, R22)|)``, ``rz = atan2(-R01, R00)``.

    Gimbal lock: where ``cos ry = |(R12, R22)|`` is below :data:`GIMBAL_LOCK_COS` only
    ``rx + rz`` (at ``ry = pi/2``) or ``rx - rz`` (at ``ry = -pi/2``) is defined. Then
    ``rz = 0`` and ``rx = atan2(R21, R11)`` carries the whole turn about x, as SciPy's
    ``Rotation.as_euler("XYZ")`` does; the angles still map back to ``rot``.

    >>> np.round(matrix_to_euler_xyz(euler_xyz_to_matrix(0.1, -0.2, 0.3)), 12).tolist()
    [0.1, -0.2, 0.3]
    >>> np.round(matrix_to_euler_xyz(euler_xyz_to_matrix(0.3, np.pi / 2, 0.2)), 12).tolist()
    [0.5, 1.570796326795, 0.0]
    """
    rot = np.asarray(rot, dtype=float)
    cos_ry = np.hypot(rot[..., 1, 2], rot[..., 2, 2])
    locked = cos_ry < GIMBAL_LOCK_COS
    rx = np.where(
        locked,
        np.arctan2(rot[..., 2, 1], rot[..., 1, 1]),
        np.arctan2(-rot[..., 1, 2], rot[..., 2, 2]),
    )
    ry = np.arctan2(rot[..., 0, 2], cos_ry)
    rz = np.where(locked, 0.0, np.arctan2(-rot[..., 0, 1], rot[..., 0, 0]))
    return np.stack([rx, ry, rz], axis=-1)


def euler_rate_matrix(rx, ry):
    """Matrix ``E`` with ``w = E @ (rx_dot, ry_dot, rz_dot)``, ``w`` in world axes.

    For ``R = Rx Ry Rz`` the columns are ``e_x``, ``Rx e_y`` and ``Rx Ry e_z``.

    Returns
    -------
    array, shape (..., 3, 3)
    """
    rx, ry = np.broadcast_arrays(np.asarray(rx, float), np.asarray(ry, float))
    out = np.zeros(rx.shape + (3, 3))
    out[..., 0, 0] = 1.0
    out[..., 1, 1], out[..., 2, 1] = np.cos(rx), np.sin(rx)
    out[..., 0, 2] = np.sin(ry)
    out[..., 1, 2] = -np.sin(rx) * np.cos(ry)
    out[..., 2, 2] = np.cos(rx) * np.cos(ry)
    return out


def euler_rate_inverse(rx, ry):
    """``E^-1`` of :func:`euler_rate_matrix`: ``w -> angle rates``, shape ``(..., 3, 3)`` for
    ``rx``, ``ry`` of shape ``(...)``.

    Closed form (the lower 2x2 block of ``E`` has determinant ``cos(ry)``).

    >>> e = euler_rate_matrix(0.3, -0.4)
    >>> np.allclose(euler_rate_inverse(0.3, -0.4) @ e, np.eye(3))
    True
    """
    rx, ry = np.broadcast_arrays(np.asarray(rx, float), np.asarray(ry, float))
    sx, cx, sy, cy = np.sin(rx), np.cos(rx), np.sin(ry), np.cos(ry)
    out = np.zeros(rx.shape + (3, 3))
    out[..., 0, 0] = 1.0
    out[..., 0, 1], out[..., 0, 2] = sy * sx / cy, -sy * cx / cy
    out[..., 1, 1], out[..., 1, 2] = cx, sx
    out[..., 2, 1], out[..., 2, 2] = -sx / cy, cx / cy
    return out
