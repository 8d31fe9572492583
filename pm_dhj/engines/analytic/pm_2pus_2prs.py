"""Closed-form kinematics of the 4-DoF TyTzRxRy reference mechanism and its rotary variant.

Geometry and conventions are those of the reference mechanism (docs): limb ``i`` at
``phi_i = (i-1) 90 deg``, ``A_i = rb (cos phi_i, sin phi_i, 0)``, spherical joints at
``B_i = p + R a'_i`` with ``a'_i = ra (cos phi_i, sin phi_i, 0)``, rods of length ``l`` from
``C_i`` to ``B_i``. Limbs 1, 3 carry a universal joint at ``C_i``, limbs 2, 4 a revolute along
world x (so ``B_2``, ``B_4`` stay in the plane x = 0: x and rz are dependent and 0).

* :class:`Pm2PUS2PRS` — the paper's mechanism: sliders along z, ``C_i = A_i + q_i e_z``.
* :class:`Pm2RUS2RRS` — the paper's case 2 (rotary actuators): a crank of length ``h`` turns
  about the tangent at ``A_i``, ``C_i = A_i + h (cos q_i e_r + sin q_i e_z)``; ``J_dh`` then has
  units of length, and its condition number is still unit-free.

Lengths are in whatever unit the fields are given in (``length_unit`` names it); every
output is in that unit.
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
    actuation_force_rows,
    nonzero_lever,
    platform_points,
    ring,
)

if TYPE_CHECKING:  # annotations only
    from pm_dhj.kinematics.state import ClosedFormIK


PAPER_RA, PAPER_RB, PAPER_L = 0.200, 0.450, 0.687
"""Table 1 of the seed paper, in metres."""

_PHI = np.arange(4) * np.pi / 2
_CONSTRAINT_LIMBS = [1, 3]  # 0-based indices of the limbs 2 and 4 (revolute along x at C_i)
DEPENDENT_TOL = 1e-9
_E_Z = np.array([0.0, 0.0, 1.0])


class _TyTzRxRyFamily(AnalyticModel):
    """What the two variants share: points, the x = rz = 0 check, the constraint rows."""

    def base_points(self) -> NDArray[Any]:
        """``A_i``, shape (4, 3)."""
        return ring(self.rb, _PHI)

    def platform_points_local(self) -> NDArray[Any]:
        """``a'_i`` in the platform frame, shape (4, 3)."""
        return ring(self.ra, _PHI)

    def _dependent_problem(self, pose):
        return (np.abs(pose[:, 0]) > DEPENDENT_TOL * self.size) | (
            np.abs(pose[:, 5]) > DEPENDENT_TOL
        )

    @staticmethod
    def _dependent_message(pose):
        return lambda i, limb: (
            "pose: x and rz are dependent and must be 0 (limbs 2 and 4 keep B2, B4 in the "
            f"plane x = 0); got x={pose[i, 0]:g}, rz={pose[i, 5]:g}"
        )

    @staticmethod
    def constraint_rows(a: NDArray[Any]) -> NDArray[Any]:
        """Unit forces along x through ``B_2``, ``B_4``: ``[e_x, a_i x e_x]`` (N, 2, 6)."""
        e_x = np.broadcast_to([1.0, 0.0, 0.0], a[:, _CONSTRAINT_LIMBS].shape)
        return line_wrench(e_x, a[:, _CONSTRAINT_LIMBS])


@dataclass(frozen=True)
class Pm2PUS2PRS(_TyTzRxRyFamily):
    """Analytic 2PUS-2PRS model; ``ra, rb, l`` in one length unit (SI by default)."""

    ra: float = PAPER_RA
    rb: float = PAPER_RB
    l: float = PAPER_L
    home_z: float = 0.15
    name: str = "2PUS-2PRS (analytic)"
    motion: MotionType = MotionType.parse("TyTzRxRy")
    n_actuated: int = 4
    point_names: tuple = ("B1", "B2", "B3", "B4")
    default_selection: str = "y@(1,3); z@1; z@2; z@3"
    length_unit: str = "m"
    registry_name = "2pus-2prs"

    input_joint = "slider"

    def input_axes(self, ik: ClosedFormIK) -> NDArray[Any]:
        return _E_Z

    def inverse_kinematics(self, pose: NDArray[Any]) -> ClosedFormIK:
        """Closed-form IK (reference mechanism, working mode: sliders below the platform).

        Parameters
        ----------
        pose : array, shape (N, 6)
            ``x, y, z, rx, ry, rz`` (length unit, rad); ``x`` and ``rz`` must be 0.

        Returns
        -------
        ClosedFormIK with ``q`` (N, 4) and ``rod_start`` = ``C_i`` (N, 4, 3).
        """
        a, b = platform_points(pose, self.platform_points_local())
        base = self.base_points()
        q, rise_sq = self.actuator_positions(b)
        short = ~(rise_sq > 0)
        return self.limb_geometry(
            pose.copy(),
            q,
            base,
            b,
            a,
            [self._dependent_problem(pose), short],
            [
                self._dependent_message(pose),
                lambda i, limb: (
                    f"limb {limb}: rod of length {self.l:g} cannot reach its spherical joint "
                    f"(horizontal distance {np.sqrt(self.l**2 - rise_sq[i, limb - 1]):g} > l)"
                ),
            ],
            rod_start=base + q[..., None] * _E_Z,
        )

    def actuator_positions(self, b: NDArray[Any]) -> tuple[NDArray[Any], ...]:
        """Slider positions that put the rods' ends at the points ``b`` (N, 4, 3), and the
        squared rise ``l^2 - horizontal^2`` (negative where a rod cannot reach)."""
        rise_sq = self.l**2 - np.sum((b[..., :2] - self.base_points()[:, :2]) ** 2, axis=-1)
        with np.errstate(invalid="ignore"):
            return b[..., 2] - np.sqrt(rise_sq), rise_sq

    def inverse_jacobian_t(self, ik: ClosedFormIK) -> NDArray[Any]:
        """Analytic ``G^T`` (N, 6, 6) at the platform centre (reference mechanism, erratum 1).

        Actuation row of limb i: ``[l_i, a_i x l_i] / (l_i . e_z)`` (force along the rod through
        ``B_i``); constraint rows of limbs 2, 4: ``[e_x, a_i x e_x]``.
        """
        rod = ik.platform - ik.rod_start
        return np.concatenate(
            [actuation_force_rows(rod, ik.offsets, rod[..., 2]), self.constraint_rows(ik.offsets)],
            axis=1,
        )


@dataclass(frozen=True)
class Pm2RUS2RRS(_TyTzRxRyFamily):
    """The 2PUS-2PRS with rotary actuators (paper's case 2): cranks of length ``h``."""

    linear_actuators = False

    ra: float = 0.2
    rb: float = 0.45
    h: float = 0.2
    l: float = 0.5
    home_z: float = 0.3
    name: str = "2RUS-2RRS (analytic)"
    motion: MotionType = MotionType.parse("TyTzRxRy")
    n_actuated: int = 4
    point_names: tuple = ("B1", "B2", "B3", "B4")
    default_selection: str = "y@(1,3); z@1; z@2; z@3"
    length_unit: str = "m"
    registry_name = "2rus-2rrs"

    input_joint = "crank"

    def input_axes(self, ik: ClosedFormIK) -> NDArray[Any]:
        return self.crank_axes()

    def crank_axes(self) -> NDArray[Any]:
        """Unit axes ``-t_i`` of the actuated revolutes (a positive angle lifts the crank)."""
        return -np.stack([-np.sin(_PHI), np.cos(_PHI), np.zeros(4)], axis=-1)

    def inverse_kinematics(self, pose: NDArray[Any]) -> ClosedFormIK:
        """Closed-form IK, crank "elbow out": ``q = atan2(d_z, d_r) - acos(K / rho)``."""
        a, b = platform_points(pose, self.platform_points_local())
        base, radial = self.base_points(), ring(1.0, _PHI)
        q, margin = self.actuator_positions(b)
        c = base + self.h * (np.cos(q)[..., None] * radial + np.sin(q)[..., None] * _E_Z)
        return self.limb_geometry(
            pose.copy(),
            q,
            base,
            b,
            a,
            [self._dependent_problem(pose), ~(margin > 0)],
            [
                self._dependent_message(pose),
                lambda i, limb: (
                    f"limb {limb}: crank {self.h:g} and rod {self.l:g} cannot reach the spherical "
                    "joint"
                ),
            ],
            rod_start=c,
        )

    def actuator_positions(self, b: NDArray[Any]) -> tuple[NDArray[Any], ...]:
        """Crank angles putting the rods' ends at ``b`` (N, 4, 3), and ``rho - |K|`` (negative
        where crank and rod cannot reach)."""
        radial = ring(1.0, _PHI)
        d = b - self.base_points()
        d_r, d_z = np.einsum("nki,ki->nk", d, radial), d[..., 2]
        k = (np.sum(d**2, axis=-1) + self.h**2 - self.l**2) / (2 * self.h)
        rho = np.hypot(d_r, d_z)
        with np.errstate(invalid="ignore"):
            angle = np.arctan2(d_z, d_r) - np.arccos(k / rho)
        return (angle + np.pi) % (2 * np.pi) - np.pi, rho - np.abs(k)  # in [-pi, pi)

    def inverse_jacobian_t(self, ik: ClosedFormIK) -> NDArray[Any]:
        """Actuation row: the rod force ``[l_i, a_i x l_i]`` over its moment about the crank
        axis, ``k_i . ((C_i - A_i) x l_i)``; constraint rows as for the 2PUS-2PRS."""
        rod = ik.platform - ik.rod_start
        lever = np.einsum("ki,nki->nk", self.crank_axes(), np.cross(ik.rod_start - ik.base, rod))
        lever = nonzero_lever(lever, self.h)
        return np.concatenate(
            [actuation_force_rows(rod, ik.offsets, lever), self.constraint_rows(ik.offsets)], axis=1
        )
