"""Closed-form 6-UPS Gough-Stewart platform (6 DoF, no dependent motion).

Base joints ``A_i`` (universal) and platform joints ``B_i`` (spherical) on circles of radii
``rb`` and ``ra``, in pairs: pair k of the base at ``120k ± beta_b``, of the platform at
``120k + 60 ± beta_p``; leg 2k joins base ``120k + beta_b`` to platform ``120k + 60 - beta_p``,
leg 2k+1 joins base ``120(k+1) - beta_b`` to platform ``120k + 60 + beta_p``. The actuated
prismatic legs give ``q_i = |B_i - A_i|`` and the actuation rows ``[u_i, a_i x u_i]``.
Kim & Ryu's 3-point DHJ selects 6 of the 9 components of three platform points.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.conventions import MotionType
from pm_dhj.engines.analytic.base import (
    AnalyticModel,
    actuation_force_rows,
    platform_points,
    ring,
)

if TYPE_CHECKING:  # annotations only
    from pm_dhj.kinematics.state import ClosedFormIK


def leg_angles(beta_b: float, beta_p: float) -> tuple[NDArray[Any], ...]:
    """Base and platform joint angles (rad) of the six legs, in leg order."""
    base, plat = [], []
    for k in range(3):
        base += [np.radians(120 * k) + beta_b, np.radians(120 * (k + 1)) - beta_b]
        plat += [np.radians(120 * k + 60) - beta_p, np.radians(120 * k + 60) + beta_p]
    return np.array(base), np.array(plat)


@dataclass(frozen=True)
class GoughStewart6UPS(AnalyticModel):
    """Analytic 6-UPS; ``ra, rb`` lengths, ``beta_b, beta_p`` half-angles of the joint pairs
    (rad)."""

    ra: float = 0.3
    rb: float = 0.5
    home_z: float = 0.5
    beta_b: float = np.radians(10.0)
    beta_p: float = np.radians(10.0)
    name: str = "6-UPS Gough-Stewart (analytic)"
    motion: MotionType = MotionType.parse("TxTyTzRxRyRz")
    n_actuated: int = 6
    point_names: tuple = ("B1", "B2", "B3", "B4", "B5", "B6")
    default_selection: str = "x@3; y@1; y@3; z@1; z@3; z@5"
    length_unit: str = "m"
    _not_lengths = ("beta_b", "beta_p")
    registry_name = "6-ups"

    def base_points(self) -> NDArray[Any]:
        return ring(self.rb, leg_angles(self.beta_b, self.beta_p)[0])

    def platform_points_local(self) -> NDArray[Any]:
        return ring(self.ra, leg_angles(self.beta_b, self.beta_p)[1])

    def inverse_kinematics(self, pose: NDArray[Any]) -> ClosedFormIK:
        """Closed-form IK of poses (N, 6) -> ClosedFormIK (``q`` = leg lengths)."""
        a, b = platform_points(pose, self.platform_points_local())
        low = (b - self.base_points())[..., 2] <= 0
        return self.limb_geometry(
            pose.copy(),
            self.actuator_positions(b),
            self.base_points(),
            b,
            a,
            [low],
            [lambda i, limb: f"limb {limb}: a leg would pass below its base joint (B_z <= 0)"],
        )

    def actuator_positions(self, b: NDArray[Any]) -> NDArray[Any]:
        """Leg lengths ``|B_i - A_i|`` for points ``b`` (N, 6, 3)."""
        return np.linalg.norm(b - self.base_points(), axis=-1)

    def inverse_jacobian_t(self, ik: ClosedFormIK) -> NDArray[Any]:
        leg = ik.platform - ik.base
        return actuation_force_rows(leg, ik.offsets, np.linalg.norm(leg, axis=-1))
