"""Closed-form 3-PRS and 3-RPS (TzRxRy; dependent x, y, rz), 120 deg apart.

* 3-PRS — limb i at ``phi_i = (i-1) 120 deg``: actuated prismatic along world z through
  ``A_i = rb e_r``, revolute at ``C_i = A_i + q_i e_z`` with its axis along the tangent
  ``t_i``, rod of length ``l`` to the spherical joint ``B_i`` (platform radius ``ra``). The
  case of Nigatu & Kim's earlier "usual" 0/1 selection (z of the three S centres).
* 3-RPS — Lee & Shah's architecture (IEEE J. Robotics and Automation 4(3), 1988): revolute at
  ``A_i`` with tangential axis, actuated prismatic leg ``q_i = |B_i - A_i|``, spherical at ``B_i``.

Both keep each leg in the radial plane of its limb, so ``B_i . t_i = 0`` gives the parasitic
motion (solved by batched Newton). ``G^T``: actuation rows are forces along the rod/leg through
``B_i`` scaled to unit rate; constraint rows unit forces along ``t_i`` through ``B_i``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.conventions import MotionType
from pm_dhj.core.spatial import line_wrench
from pm_dhj.engines.analytic.base import (
    AnalyticModel,
    RingLayout,
    actuation_force_rows,
    platform_points,
    solve_planar_legs,
    tangents,
)

if TYPE_CHECKING:  # annotations only
    from pm_dhj.kinematics.state import ClosedFormIK


_PHI = np.radians([0.0, 120.0, 240.0])


def _constraint_rows(tangent, a):
    """Unit forces along the revolute axes ``t_i`` through ``B_i``, signed like the generic
    layer does it (largest force component positive)."""
    sign = np.sign(
        np.take_along_axis(tangent, np.argmax(np.abs(tangent), axis=-1)[:, None], axis=-1)
    )
    t = np.broadcast_to(tangent * sign, a.shape)
    return line_wrench(t, a)


@dataclass(frozen=True)
class _ThreeLegs(RingLayout, AnalyticModel):
    """What the 3-PRS and 3-RPS share: rings 120 deg apart, legs in the radial planes."""

    ra: float = 0.2
    rb: float = 0.4
    home_z: float = 0.45
    name: str = ""
    motion: MotionType = MotionType.parse("TzRxRy")
    n_actuated: int = 3
    point_names: tuple = ("B1", "B2", "B3")
    default_selection: str = "z@1; z@2; z@3"
    length_unit: str = "m"

    def _platform(self, pose):
        """Solved pose (parasitic x, y, rz) and ``a_i``, ``B_i``."""
        pose = solve_planar_legs(pose, self.platform_points_local(), tangents(_PHI))
        return (pose, *platform_points(pose, self.platform_points_local()))


@dataclass(frozen=True)
class Pm3PRS(_ThreeLegs):
    """Analytic 3-PRS; ``ra, rb, l`` in one length unit (SI by default)."""

    name: str = "3-PRS (analytic)"
    l: float = 0.6
    registry_name = "3-prs"

    input_joint = "slider"

    def input_axes(self, ik: ClosedFormIK) -> NDArray[Any]:
        return np.array([0.0, 0.0, 1.0])

    def inverse_kinematics(self, pose: NDArray[Any]) -> ClosedFormIK:
        """Closed-form IK of poses (N, 6) -> ClosedFormIK (``rod_start`` = revolute centres)."""
        pose, a, b = self._platform(pose)
        q, rise_sq = self.actuator_positions(b)
        c = self.base_points() + q[..., None] * np.array([0.0, 0.0, 1.0])
        return self.limb_geometry(
            pose,
            q,
            self.base_points(),
            b,
            a,
            [~(rise_sq > 0)],
            [
                lambda i, limb: (
                    f"limb {limb}: rod of length {self.l:g} cannot reach its spherical joint"
                )
            ],
            rod_start=c,
        )

    def actuator_positions(self, b: NDArray[Any]) -> tuple[NDArray[Any], ...]:
        """Slider positions putting the rods' ends at ``b`` (N, 3, 3), and the squared rise."""
        rise_sq = self.l**2 - np.sum((b[..., :2] - self.base_points()[:, :2]) ** 2, axis=-1)
        with np.errstate(invalid="ignore"):
            return b[..., 2] - np.sqrt(rise_sq), rise_sq

    def inverse_jacobian_t(self, ik: ClosedFormIK) -> NDArray[Any]:
        rod = ik.platform - ik.rod_start
        actuation = actuation_force_rows(rod, ik.offsets, rod[..., 2])
        return np.concatenate([actuation, _constraint_rows(tangents(_PHI), ik.offsets)], axis=1)


@dataclass(frozen=True)
class Pm3RPS(_ThreeLegs):
    """Analytic 3-RPS (Lee & Shah 1988 architecture); ``ra, rb`` in one length unit."""

    rb: float = 0.35
    home_z: float = 0.35
    name: str = "3-RPS (analytic)"
    registry_name = "3-rps"

    def inverse_kinematics(self, pose: NDArray[Any]) -> ClosedFormIK:
        """Closed-form IK of poses (N, 6) -> ClosedFormIK (``q`` = leg lengths)."""
        pose, a, b = self._platform(pose)
        q = self.actuator_positions(b)
        low = (b - self.base_points())[..., 2] <= 0
        return self.limb_geometry(
            pose,
            q,
            self.base_points(),
            b,
            a,
            [low],
            [lambda i, limb: f"limb {limb}: a leg would pass below its base revolute (B_z <= 0)"],
        )

    def actuator_positions(self, b: NDArray[Any]) -> NDArray[Any]:
        """Leg lengths ``|B_i - A_i|`` for points ``b`` (N, 3, 3)."""
        return np.linalg.norm(b - self.base_points(), axis=-1)

    def inverse_jacobian_t(self, ik: ClosedFormIK) -> NDArray[Any]:
        leg = ik.platform - ik.base
        actuation = actuation_force_rows(leg, ik.offsets, np.linalg.norm(leg, axis=-1))
        return np.concatenate([actuation, _constraint_rows(tangents(_PHI), ik.offsets)], axis=1)
