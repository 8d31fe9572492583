"""Closed-form translational PMs (TxTyTz): Clavel's Delta and Tsai's 3-UPU, limbs 120 deg apart.

* **Delta** — limb i at ``phi_i``: actuated revolute at ``A_i = rb e_r`` about
  ``s_i = e_r x e_z``, arm ``l1`` to the elbow ``C_i = A_i + l1 (cos q_i e_r + sin q_i e_z)``,
  then a parallelogram of four revolutes (rods ``l2``, bars ``w``) between two revolutes about
  ``s_i`` (at the elbow bar and at the platform), ending at ``B_i = p + ra e_r``. Each limb
  transmits the two couples perpendicular to ``s_i``: six couples spanning all three
  (over-constrained). Actuation rows: the force along the rods ``u_i = (B_i - C_i) / l2``
  with the moment part kept along ``s_i`` (orthogonal to the limb's couples),
  ``[u_i; ((a_i x u_i) . s_i) s_i] / (s_i . ((C_i - A_i) x u_i))``; constraint rows the unit
  couples ``m_x, m_y, m_z``.
* **3-UPU** (Tsai) — universal joints at ``A_i = rb e_r`` (first axis the tangent ``t_i``) and
  at ``B_i`` (axes parallel to the base ones, in reverse order), actuated leg
  ``q_i = |B_i - A_i|``. Each limb transmits one couple along ``s1 x s2``, i.e. along the
  leg's component ``m_i`` normal to ``t_i``; actuation rows ``[u_i; a_i x u_i - ((a_i x u_i) .
  m_i) m_i]`` (unit leg force, moment orthogonal to the limb's couple); constraint rows
  ``[0; m_i]``, largest component positive as the generic layer signs them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.conventions import MotionType
from pm_dhj.engines.analytic.base import (
    AnalyticModel,
    RingLayout,
    batched,
    nonzero_lever,
    platform_points,
    ring,
    tangents,
)

if TYPE_CHECKING:  # annotations only
    from pm_dhj.kinematics.state import ClosedFormIK


@dataclass(frozen=True)
class _Translational(RingLayout, AnalyticModel):
    motion: MotionType = MotionType.parse("TxTyTz")
    n_actuated: int = 3
    point_names: tuple = ("B1", "B2", "B3")
    default_selection: str = "x@(1,2,3); y@(1,2,3); z@(1,2,3)"
    length_unit: str = "m"

    def radial(self) -> NDArray[Any]:
        """The limbs' radial unit vectors ``e_r`` (3, 3)."""
        return ring(1.0, self.ring_angles)

    def _platform(self, pose):
        pose = pose.copy()
        pose[:, 3:] = 0.0  # the limbs hold the platform's orientation
        return (pose, *platform_points(pose, self.platform_points_local()))


STRETCHED = 1e-12
"""Relative round-off of the reach test: an arm exactly stretched (its inverse singularity)
is reachable, as the URDF path closes it."""


@dataclass(frozen=True)
class Delta(_Translational):
    """Clavel's Delta with revolute parallelograms; lengths ``ra, rb, l1, l2, w``."""

    linear_actuators = False

    ra: float = 0.05
    rb: float = 0.2
    l1: float = 0.2
    l2: float = 0.45
    w: float = 0.06
    home_z: float = 0.35
    name: str = "Delta, revolute parallelograms (analytic)"
    registry_name = "delta"

    input_joint = "crank"

    def input_axes(self, ik: ClosedFormIK) -> NDArray[Any]:
        """``s_i = e_r x e_z``: the arms' revolute axes."""
        return np.cross(self.radial(), [0.0, 0.0, 1.0])

    def _arms(self, b):
        """Actuated angles (N, 3), elbows (N, 3, 3) and out-of-reach mask (N, 3)."""
        d = b - self.base_points()
        d_r, d_z = np.sum(d * self.radial(), axis=-1), d[..., 2]
        k = (np.sum(d**2, axis=-1) + self.l1**2 - self.l2**2) / (2 * self.l1)
        ratio = k / np.hypot(d_r, d_z)
        out = ~(np.abs(ratio) <= 1.0 + STRETCHED)  # an arm stretched straight is reached
        q = np.arctan2(d_z, d_r) - np.arccos(np.clip(ratio, -1.0, 1.0))
        elbow = self.base_points() + self.l1 * (
            np.cos(q)[..., None] * self.radial() + np.sin(q)[..., None] * np.array([0.0, 0.0, 1.0])
        )
        return q, elbow, out

    def actuator_positions(self, b: NDArray[Any]) -> NDArray[Any]:
        return self._arms(b)[0]

    def inverse_kinematics(self, pose: NDArray[Any]) -> ClosedFormIK:
        pose, a, b = self._platform(pose)
        q, elbow, out = self._arms(b)
        return self.limb_geometry(
            pose,
            q,
            self.base_points(),
            b,
            a,
            [out],
            [lambda i, limb: f"limb {limb}: B_{limb} is out of reach of its arm and forearm"],
            rod_start=elbow,
        )

    def inverse_jacobian_t(self, ik: ClosedFormIK) -> NDArray[Any]:
        n = len(ik.pose)
        u = (ik.platform - ik.rod_start) / self.l2
        s = batched(np.cross(self.radial(), [0.0, 0.0, 1.0]), n)  # s_i = e_r x e_z
        arm = ik.rod_start - batched(self.base_points(), n)
        scale = nonzero_lever(np.sum(s * np.cross(arm, u), axis=-1), self.l1)
        along = np.sum(np.cross(ik.offsets, u) * s, axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):  # singular poses: marked later
            rows_a = np.concatenate([u, along[..., None] * s], axis=-1) / scale[..., None]
        rows_c = np.zeros((n, 3, 6))
        rows_c[:, [0, 1, 2], [3, 4, 5]] = 1.0
        return np.concatenate([rows_a, rows_c], axis=1)


@dataclass(frozen=True)
class Pm3UPU(_Translational):
    """Tsai's translational 3-UPU; lengths ``ra, rb``."""

    ra: float = 0.15
    rb: float = 0.3
    home_z: float = 0.4
    name: str = "Tsai 3-UPU translational (analytic)"
    registry_name = "3-upu"

    def actuator_positions(self, b: NDArray[Any]) -> NDArray[Any]:
        return np.linalg.norm(b - self.base_points(), axis=-1)

    def inverse_kinematics(self, pose: NDArray[Any]) -> ClosedFormIK:
        pose, a, b = self._platform(pose)
        low = (b - self.base_points())[..., 2] <= 0
        return self.limb_geometry(
            pose,
            self.actuator_positions(b),
            self.base_points(),
            b,
            a,
            [low],
            [lambda i, limb: f"limb {limb}: a leg would pass below its base joint (B_z <= 0)"],
        )

    def inverse_jacobian_t(self, ik: ClosedFormIK) -> NDArray[Any]:
        leg = ik.platform - ik.base
        u = leg / np.linalg.norm(leg, axis=-1, keepdims=True)
        t = batched(tangents(self.ring_angles), len(u))
        m = u - np.sum(u * t, axis=-1, keepdims=True) * t
        m /= np.linalg.norm(m, axis=-1, keepdims=True)
        m *= np.sign(np.take_along_axis(m, np.argmax(np.abs(m), axis=-1)[..., None], axis=-1))
        moment = np.cross(ik.offsets, u)
        moment -= np.sum(moment * m, axis=-1, keepdims=True) * m
        rows_a = np.concatenate([u, moment], axis=-1)
        rows_c = np.concatenate([np.zeros_like(m), m], axis=-1)
        return np.concatenate([rows_a, rows_c], axis=1)
