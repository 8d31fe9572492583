"""Rotations: Euler angles x-y'-z'', their rates, quaternions and the rotation log, in NumPy.

The project's one home of SO(3) formulas, written out in closed form so that a batch of a
sweep is one vectorised expression (no Python loop, no SciPy object per call). SciPy's
:class:`scipy.spatial.transform.Rotation` is the tests' reference for every function here
(``tests/test_rotations.py``). Conventions: ``R = Rx(rx) @ Ry(ry) @ Rz(rz)`` (SciPy's
``"XYZ"``); quaternions ``(x, y, z, w)``, scalar last (Pinocchio's and SciPy's order).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

SMALL_ANGLE = 1e-4
"""Below this angle (rad) the rotation formulas switch to their Taylor series."""


def euler_xyz_to_matrix(rx: ArrayLike, ry: ArrayLike, rz: ArrayLike) -> NDArray[np.float64]:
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


def matrix_to_euler_xyz(rot: NDArray[np.float64]) -> NDArray[np.float64]:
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


def euler_rate_matrix(rx: ArrayLike, ry: ArrayLike) -> NDArray[np.float64]:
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


def euler_rate_inverse(rx: ArrayLike, ry: ArrayLike) -> NDArray[np.float64]:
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


def quaternion_matrix(quat: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrices (..., 3, 3) of unit quaternions ``(x, y, z, w)`` (..., 4) (Pinocchio's
    order, SciPy's scalar-last), normalised first (a no-op to round-off on configurations). A
    quaternion that is not finite or of zero norm gives NaN (the closure's sanity test then
    stops that pose), not an error.

    >>> np.round(quaternion_matrix([0.0, 0.0, np.sin(np.pi / 4), np.cos(np.pi / 4)]), 12)
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    x, y, z, w = np.moveaxis(np.asarray(quat, dtype=float), -1, 0)
    norm = np.sqrt(x * x + y * y + z * z + w * w)  # elementwise: the same bits in any batch
    good = np.isfinite(norm) & (norm > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        x, y, z, w = (np.where(good, c / norm, np.nan) for c in (x, y, z, w))
    rows = [
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


def quaternion_step(quat: NDArray[np.float64], w: NDArray[np.float64]) -> NDArray[np.float64]:
    """``quat * exp(w)`` (body-frame rotation vector ``w``), renormalised, sign kept."""
    theta = np.linalg.norm(w, axis=-1)
    half = 0.5 * theta
    small = theta < SMALL_ANGLE
    scale = np.where(small, 0.5 - theta**2 / 48, np.sin(half) / np.where(small, 1.0, theta))
    dq = np.concatenate([w * scale[..., None], np.cos(half)[..., None]], axis=-1)
    out = quaternion_product(quat, dq)
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def quaternion_product(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    ax, ay, az, aw = np.moveaxis(a, -1, 0)
    bx, by, bz, bw = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def quaternion_conjugate(quat: NDArray[np.float64]) -> NDArray[np.float64]:
    return quat * np.array([-1.0, -1.0, -1.0, 1.0])


def quaternion_log(quat: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation vector of unit quaternions ``(x, y, z, w)``, angle in [0, pi]: ``theta n``
    with ``(x, y, z) = sin(theta / 2) n`` (sign of ``w`` taken out)."""
    vec, w = quat[..., :3], quat[..., 3]
    half_sin = np.sqrt(np.einsum("...i,...i->...", vec, vec))
    theta = 2.0 * np.arctan2(half_sin, np.abs(w))
    small = theta < SMALL_ANGLE
    factor = np.where(small, 2.0 + theta**2 / 12, theta / np.where(small, 1.0, half_sin))
    return vec * (np.where(w < 0, -1.0, 1.0) * factor)[..., None]


def log3(rot: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotation vectors (..., 3) of rotation matrices (..., 3, 3), angle in [0, pi] (as
    ``pin.log3``): the angle from ``atan2(|axis|, cos)`` keeps full precision near 0."""
    axis = 0.5 * np.stack(
        [
            rot[..., 2, 1] - rot[..., 1, 2],
            rot[..., 0, 2] - rot[..., 2, 0],
            rot[..., 1, 0] - rot[..., 0, 1],
        ],
        axis=-1,
    )
    sin = np.linalg.norm(axis, axis=-1)
    cos = 0.5 * (np.trace(rot, axis1=-2, axis2=-1) - 1.0)
    theta = np.arctan2(sin, cos)
    small = theta < SMALL_ANGLE
    factor = np.where(small, 1 + theta**2 / 6, theta / np.where(small, 1.0, sin))
    out = axis * factor[..., None]
    near_pi = cos < -0.99
    if near_pi.any():
        out[near_pi] = _log3_near_pi(rot[near_pi], theta[near_pi], axis[near_pi])
    return out


def _log3_near_pi(rot, theta, axis):
    """Rotation vectors near a half turn, from the symmetric part ``(1 - cos) n n^T``."""
    sym = 0.5 * (rot + np.swapaxes(rot, -1, -2)) - np.cos(theta)[:, None, None] * np.eye(3)
    col = np.argmax(np.diagonal(sym, axis1=-2, axis2=-1), axis=-1)
    n = sym[np.arange(len(sym)), :, col]
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    sign = np.where(np.einsum("ki,ki->k", n, axis) < 0, -1.0, 1.0)
    return (sign * theta)[:, None] * n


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
