"""Pieces shared by the closed-form models: ring geometry, batched Newton for parasitic motion,
and the engine interface (``evaluate`` -> :class:`~pm_dhj.state.KinematicState`)."""
from dataclasses import fields, replace

import numpy as np

from ..rotations import euler_xyz_to_matrix
from ..screws import skew
from ..state import KinematicState


def ring(radius, angles):
    """Points ``radius (cos a, sin a, 0)``, shape (len(angles), 3)."""
    angles = np.asarray(angles, dtype=float)
    return radius * np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=-1)


def tangents(angles):
    """Unit tangents ``(-sin a, cos a, 0)`` of a ring, shape (len(angles), 3)."""
    angles = np.asarray(angles, dtype=float)
    return np.stack([-np.sin(angles), np.cos(angles), np.zeros_like(angles)], axis=-1)


def platform_points(pose, local):
    """``a_i = R a'_i`` (N, m, 3) and ``B_i = p + a_i`` for poses (N, 6)."""
    rot = euler_xyz_to_matrix(pose[:, 3], pose[:, 4], pose[:, 5])
    a = np.einsum("nij,kj->nki", rot, local)
    return a, pose[:, None, :3] + a


def solve_planar_legs(pose, local, tangent, iterations=30, tol=1e-14):
    """Parasitic ``x, y, rz`` of a 3-leg TzRxRy mechanism whose legs stay in the radial planes:
    ``(p + R a'_i) . t_i = 0`` for i = 1..3 (batched Newton from 0; R = Rx Ry Rz).

    Returns the full poses (N, 6).
    """
    pose = np.array(pose, dtype=float)
    pose[:, [0, 1, 5]] = 0.0
    for _ in range(iterations):
        a, b = platform_points(pose, local)
        residual = np.einsum("nki,ki->nk", b, tangent)
        if np.max(np.abs(residual)) < tol:
            break
        # d a_i / d rz = R (e_z x a'_i) = (R e_z) x a_i
        rz_axis = euler_xyz_to_matrix(pose[:, 3], pose[:, 4], pose[:, 5])[:, :, 2]
        d_rz = np.einsum("nki,ki->nk", np.cross(rz_axis[:, None, :], a), tangent)
        jac = np.stack([np.broadcast_to(tangent[:, 0], d_rz.shape), np.broadcast_to(tangent[:, 1], d_rz.shape),
                        d_rz], axis=-1)
        step = np.linalg.solve(jac, -residual[..., None])[..., 0]
        pose[:, [0, 1, 5]] += step
    return pose


def actuation_force_rows(force, a, scale):
    """``[f, a x f] / scale`` per limb (seed eq. irk): (N, k, 6)."""
    return np.concatenate([force, np.cross(a, force)], axis=-1) / scale[..., None]


class AnalyticModel:
    """Mixin for frozen dataclasses whose fields are lengths (except those in ``_not_lengths``)."""

    _not_lengths = ()
    needs_warm_start = False

    @classmethod
    def length_fields(cls):
        """Names of the fields that are lengths (geometry and ``home_z``)."""
        return tuple(f.name for f in fields(cls) if f.type in (float, "float") and f.name not in cls._not_lengths)

    @classmethod
    def geometry_fields(cls):
        """The architecture lengths (``ra``, ``rb``, ``l``, ``h`` where present): what options
        and design studies may set."""
        return tuple(name for name in cls.length_fields() if name != "home_z")

    def scaled(self, factor):
        """The same mechanism with every length multiplied by ``factor`` (m -> mm: 1000)."""
        return replace(self, **{name: getattr(self, name) * factor for name in self.length_fields()})

    @property
    def home_pose(self):
        """The symmetric reference pose ``(0, 0, home_z, 0, 0, 0)`` (also the URDF's home)."""
        return np.array([0.0, 0.0, self.home_z, 0.0, 0.0, 0.0])

    @property
    def size(self):
        return max(getattr(self, name) for name in self.geometry_fields())

    def evaluate(self, pose, warm_start=None):
        """Engine interface: closed-form IK + ``G^T`` -> :class:`KinematicState`.

        ``warm_start`` is accepted for parity with the generic engine and ignored.
        """
        ik = self.inverse_kinematics(np.atleast_2d(np.asarray(pose, dtype=float)))
        gt = self.inverse_jacobian_t(ik)
        gt[~ik["reachable"]] = np.nan
        return KinematicState(ik["pose"], ik["reachable"], ik["q"], ik["a"], gt, ik["problems"])

    @staticmethod
    def problems_from(masks, messages):
        """Per pose: the first message whose mask is true there ("" if none)."""
        n = len(masks[0])
        out = [""] * n
        for mask, message in zip(masks, messages):
            for i in np.flatnonzero(mask):
                out[i] = out[i] or message(i)
        return out


__all__ = ["ring", "tangents", "platform_points", "solve_planar_legs", "actuation_force_rows", "AnalyticModel",
           "skew"]
