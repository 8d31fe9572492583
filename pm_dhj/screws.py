"""Screw math used by every stage: twists, wrenches and the point-velocity matrix.

Conventions (``MODEL_2PUS_2PRS.md``): a twist is ``[v; w]`` with ``v`` the velocity of the
reference point and ``w`` the angular velocity; a wrench is ``[f; m]`` with ``m`` the moment
about the same reference point; both in world axes. Their reciprocal product is
``f.v + m.w``. All functions broadcast over leading dimensions: vectors have shape ``(..., 3)``,
screws ``(..., 6)``.
"""
import numpy as np


def skew(a):
    """Cross-product matrix ``[a]x`` with ``[a]x @ b == a x b``.

    Parameters
    ----------
    a : array, shape (..., 3)

    Returns
    -------
    array, shape (..., 3, 3)

    >>> skew([1.0, 2.0, 3.0]) @ np.array([0.0, 0.0, 1.0])
    array([ 2., -1.,  0.])
    """
    a = np.asarray(a, dtype=float)
    out = np.zeros(a.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -a[..., 2], a[..., 1]
    out[..., 1, 0], out[..., 1, 2] = a[..., 2], -a[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -a[..., 1], a[..., 0]
    return out


def point_velocity_rows(a):
    """Rows ``[I, -[a]x]`` mapping the twist at the reference point to the velocity of the
    point at offset ``a`` (seed eq. pts_vel: ``v_i = v + w x a_i``).

    Parameters
    ----------
    a : array, shape (..., 3)
        Offset of the point from the twist's reference point, world axes.

    Returns
    -------
    array, shape (..., 3, 6)

    >>> point_velocity_rows([0.0, 0.0, 1.0]) @ np.array([0, 0, 0, 1.0, 0, 0])
    array([ 0., -1.,  0.])
    """
    a = np.asarray(a, dtype=float)
    eye = np.broadcast_to(np.eye(3), a.shape[:-1] + (3, 3))
    return np.concatenate([eye, -skew(a)], axis=-1)


def point_velocity_matrix(points):
    """The point-velocity matrix ``V_p`` (seed eq. vp), stacking ``[I, -[a_i]x]`` for each point.

    Parameters
    ----------
    points : array, shape (..., m, 3)
        Offsets ``a_i`` of the m points from the platform centre, world axes.

    Returns
    -------
    array, shape (..., 3m, 6)
        Rows ``3i, 3i+1, 3i+2`` give the x, y, z velocity of point ``i``.
    """
    rows = point_velocity_rows(points)
    return rows.reshape(rows.shape[:-3] + (-1, 6))


def reciprocal_product(wrench, twist):
    """Reciprocal (virtual power) product ``f.v + m.w`` of a wrench and a twist at one point.

    >>> float(reciprocal_product([1, 0, 0, 0, 0, 0], [2, 0, 0, 0, 0, 5]))
    2.0
    """
    return np.sum(np.asarray(wrench, float) * np.asarray(twist, float), axis=-1)


def force_wrench(force, offset):
    """Wrench ``[f; a x f]`` of a pure force ``f`` whose line passes through the point at
    offset ``a`` from the reference point.

    >>> force_wrench([0.0, 0.0, 1.0], [1.0, 0.0, 0.0])
    array([ 0.,  0.,  1.,  0., -1.,  0.])
    """
    force = np.asarray(force, dtype=float)
    return np.concatenate([force, np.cross(offset, force)], axis=-1)


def rotation_twist(axis, offset):
    """Unit twist ``[a x s; s]`` of a rotation about an axis ``s`` through the point at offset
    ``a`` from the reference point (the velocity of the reference point is ``s x (-a)``).

    >>> rotation_twist([0.0, 0.0, 1.0], [1.0, 0.0, 0.0])
    array([ 0., -1.,  0.,  0.,  0.,  1.])
    """
    axis = np.asarray(axis, dtype=float)
    return np.concatenate([np.cross(offset, axis), axis], axis=-1)


def shift_twist(twist, r):
    """Refer a twist given at point O to point P, ``r = P - O``: ``v_P = v_O + w x r``."""
    twist = np.asarray(twist, dtype=float)
    v, w = twist[..., :3], twist[..., 3:]
    return np.concatenate([v + np.cross(w, r), w], axis=-1)


def shift_wrench(wrench, r):
    """Refer a wrench given about point O to point P, ``r = P - O``: ``m_P = m_O - r x f``."""
    wrench = np.asarray(wrench, dtype=float)
    f, m = wrench[..., :3], wrench[..., 3:]
    return np.concatenate([f, m - np.cross(r, f)], axis=-1)
