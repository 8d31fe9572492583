"""Platform orientation: intrinsic x-y'-z'' Euler angles ``R = Rx(rx) @ Ry(ry) @ Rz(rz)``.

This is the project convention (``MODEL_2PUS_2PRS.md``); in the paper's notation
``theta = rx`` and ``psi = ry``. Functions broadcast over leading dimensions.
"""
import numpy as np


def _axis_rotation(angle, axis):
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(np.shape(angle) + (3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    out[..., axis, axis] = 1.0
    out[..., i, i], out[..., j, j] = c, c
    out[..., i, j], out[..., j, i] = -s, s
    return out


def euler_xyz_to_matrix(rx, ry, rz):
    """Rotation matrix ``Rx(rx) @ Ry(ry) @ Rz(rz)`` (intrinsic x-y'-z'').

    Parameters
    ----------
    rx, ry, rz : array_like, broadcastable shapes (...)

    Returns
    -------
    array, shape (..., 3, 3)

    >>> np.round(euler_xyz_to_matrix(0.0, 0.0, np.pi / 2) @ [1.0, 0, 0], 12)
    array([0., 1., 0.])
    """
    rx, ry, rz = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (rx, ry, rz)))
    return _axis_rotation(rx, 0) @ _axis_rotation(ry, 1) @ _axis_rotation(rz, 2)


def matrix_to_euler_xyz(rot):
    """Inverse of :func:`euler_xyz_to_matrix` on the branch ``|ry| <= pi/2``.

    Returns
    -------
    array, shape (..., 3)
        ``(rx, ry, rz)``.
    """
    rot = np.asarray(rot, dtype=float)
    ry = np.arcsin(np.clip(rot[..., 0, 2], -1.0, 1.0))
    rx = np.arctan2(-rot[..., 1, 2], rot[..., 2, 2])
    rz = np.arctan2(-rot[..., 0, 1], rot[..., 0, 0])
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
