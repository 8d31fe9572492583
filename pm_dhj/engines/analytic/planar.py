"""Closed-form planar n-RRR (TxTyRz in the plane z = 0): the 3-RRR and the redundant 4-RRR.

Limb i at ``phi_i``: actuated revolute about z at ``A_i = rb e_r(phi_i)``, proximal link
``l1`` to the elbow ``C_i``, distal link ``l2`` to the platform revolute ``B_i = p + R a'_i``
(``a'_i = ra e_r(phi_i)``). The elbow is on the counter-clockwise side of ``A_i -> B_i``.

In 3D every limb transmits ``f_z, m_x, m_y``: the mechanism is over-constrained, and the
span of its constraint wrenches is those three, at every pose. ``G^T`` (seed eq. irk):

* actuation rows ``[u_i; a_i x u_i] / (e_z . ((C_i - A_i) x u_i))``: the force along the
  distal link ``u_i = (B_i - C_i) / l2``, scaled to unit reciprocal product with the
  actuated joint's twist;
* constraint rows ``[0,0,1/L,0,0,0], [0,0,0,1,0,0], [0,0,0,0,1,0]`` (``L = ra``): the
  canonical basis of that span, unit norm in ``[L f; m]``, as the generic layer chooses it.

With four limbs ``G^T`` is 7 x 6 (redundant actuation, ``J_dh`` in its inverse form).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.conventions import MotionType
from pm_dhj.core.readonly import readonly
from pm_dhj.engines.analytic.base import (
    AnalyticModel,
    RingLayout,
    actuation_force_rows,
    batched,
    nonzero_lever,
    platform_points,
)

if TYPE_CHECKING:  # annotations only
    from pm_dhj.kinematics.state import ClosedFormIK


@dataclass(frozen=True)
class _PlanarRRR(RingLayout, AnalyticModel):
    linear_actuators = False
    ra: float = 0.15
    rb: float = 0.5
    l1: float = 0.25
    l2: float = 0.25
    name: str = ""
    motion: MotionType = MotionType.parse("TxTyRz")
    n_actuated: int = 3
    point_names: tuple = ("B1", "B2", "B3")
    default_selection: str = "x@1; y@2; x@3"
    length_unit: str = "m"
    ring_angles = readonly(np.radians([90.0, 210.0, 330.0]))

    input_joint = "crank"

    def input_axes(self, ik: ClosedFormIK) -> NDArray[Any]:
        return np.array([0.0, 0.0, 1.0])

    @property
    def home_pose(self) -> NDArray[Any]:
        return readonly(np.zeros(6))

    def _elbows(self, b):
        """Actuated angles (N, m), elbows ``C_i`` (N, m, 3) and out-of-reach mask (N, m)."""
        d = b - self.base_points()
        dist = np.linalg.norm(d[..., :2], axis=-1)
        with np.errstate(invalid="ignore", divide="ignore"):
            cos_beta = (self.l1**2 + dist**2 - self.l2**2) / (2 * self.l1 * dist)
        out = ~(np.abs(cos_beta) < 1.0)
        q = np.arctan2(d[..., 1], d[..., 0]) + np.arccos(np.clip(cos_beta, -1.0, 1.0))
        elbow = self.base_points() + self.l1 * np.stack(
            [np.cos(q), np.sin(q), np.zeros_like(q)], axis=-1
        )
        return q, elbow, out

    def actuator_positions(self, b: NDArray[Any]) -> NDArray[Any]:
        """Actuated angles for platform joint centres ``b`` (N, m, 3)."""
        return self._elbows(b)[0]

    def inverse_kinematics(self, pose: NDArray[Any]) -> ClosedFormIK:
        """Closed-form IK (``z, rx, ry`` are dependent: the loops hold them at 0)."""
        pose = pose.copy()
        pose[:, [2, 3, 4]] = 0.0
        a, b = platform_points(pose, self.platform_points_local())
        q, elbow, out = self._elbows(b)
        return self.limb_geometry(
            pose,
            q,
            self.base_points(),
            b,
            a,
            [out],
            [lambda i, limb: f"limb {limb}: B_{limb} is out of reach of its two links"],
            rod_start=elbow,
        )

    def inverse_jacobian_t(self, ik: ClosedFormIK) -> NDArray[Any]:
        u = (ik.platform - ik.rod_start) / self.l2
        arm = ik.rod_start - batched(self.base_points(), len(u))
        scale = nonzero_lever(arm[..., 0] * u[..., 1] - arm[..., 1] * u[..., 0], self.l1)
        rows_a = actuation_force_rows(u, ik.offsets, scale)
        rows_c = np.zeros((len(u), 3, 6))
        rows_c[:, [0, 1, 2], [2, 3, 4]] = [1.0 / self.ra, 1.0, 1.0]
        return np.concatenate([rows_a, rows_c], axis=1)


@dataclass(frozen=True)
class Pm3RRR(_PlanarRRR):
    """Planar 3-RRR, limbs at 90, 210, 330 deg."""

    name: str = "planar 3-RRR (analytic)"
    registry_name = "3-rrr"


@dataclass(frozen=True)
class Pm4RRR(_PlanarRRR):
    """Redundantly actuated planar 4-RRR, limbs at 45, 135, 225, 315 deg."""

    name: str = "planar 4-RRR, redundant (analytic)"
    n_actuated: int = 4
    point_names: tuple = ("B1", "B2", "B3", "B4")
    ring_angles = readonly(np.radians([45.0, 135.0, 225.0, 315.0]))
    registry_name = "4-rrr"
