"""Spatial math shared by every stage: cross-product matrices and the point-velocity matrix.

Conventions (docs: the reference mechanism): a twist is ``[v; w]`` with ``v`` the velocity of the
reference point and ``w`` the angular velocity; a wrench is ``[f; m]`` with ``m`` the moment
about the same reference point; both in world axes. Their reciprocal product is
``f.v + m.w``. All functions broadcast over leading dimensions: vectors have shape ``(..., 3)``,
screws ``(..., 6)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def skew(a: NDArray[np.float64]) -> NDArray[np.float64]:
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


def point_velocity_rows(a: NDArray[np.float64]) -> NDArray[np.float64]:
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


def point_velocity_matrix(points: NDArray[np.float64]) -> NDArray[np.float64]:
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


def line_wrench(force: NDArray[np.float64], point: NDArray[np.float64]) -> NDArray[np.float64]:
    """The wrench ``[f; p x f]`` of a force ``f`` acting along a line through ``point``, about
    the reference point (a leg's or a rod's force, a constraint force).

    Parameters
    ----------
    force : array, shape (..., 3)
    point : array, shape (..., 3)
        A point of the line, offset from the reference point.

    Returns
    -------
    array, shape (..., 6)

    >>> line_wrench([0.0, 0.0, 1.0], [1.0, 0.0, 0.0])
    array([ 0.,  0.,  1.,  0., -1.,  0.])
    """
    force, point = np.broadcast_arrays(np.asarray(force, float), np.asarray(point, float))
    return np.concatenate([force, np.cross(point, force)], axis=-1)


def point_velocity(
    v: NDArray[np.float64], w: NDArray[np.float64], point: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The velocity ``v + w x p`` of the point at offset ``point`` from a twist's reference
    point (the twist ``[v; w]`` moved to that point; seed eq. pts_vel).

    Parameters
    ----------
    v, w : array, shape (..., 3)
        The twist's linear and angular parts.
    point : array, shape (..., 3)

    Returns
    -------
    array, shape (..., 3)

    >>> point_velocity([0.0, 0, 0], [0.0, 0, 1], [1.0, 0, 0])
    array([0., 1., 0.])
    """
    return np.asarray(v, float) + np.cross(w, point)


def moment_about(
    force: NDArray[np.float64], moment: NDArray[np.float64], point: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The moment ``m - p x f`` of the wrench ``[f; m]`` about the point at offset ``point``
    (zero exactly when the wrench is a pure force through that point).

    Parameters
    ----------
    force, moment : array, shape (..., 3)
    point : array, shape (..., 3)

    Returns
    -------
    array, shape (..., 3)

    >>> moment_about([0.0, 0, 1], [0.0, -1, 0], [1.0, 0, 0])
    array([0., 0., 0.])
    """
    return np.asarray(moment, float) - np.cross(point, force)
