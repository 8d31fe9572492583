"""Closed-form kinematics of the 4-DoF 2PUS-2PRS (TyTzRxRy) reference mechanism.

Geometry and conventions are those of ``MODEL_2PUS_2PRS.md``: limb ``i`` at
``phi_i = (i-1) 90 deg``, rails along world z through ``A_i = rb (cos phi_i, sin phi_i, 0)``,
spherical joints at ``B_i = p + R a'_i`` with ``a'_i = ra (cos phi_i, sin phi_i, 0)``, rods of
length ``l`` from ``C_i = A_i + q_i e_z`` to ``B_i``. Limbs 1, 3 are P-U-S, limbs 2, 4 P-R-S.
Lengths are in whatever unit ``ra, rb, l`` are given in; every output is in that unit.
"""
from dataclasses import dataclass, replace

import numpy as np

from ..motion import MotionType
from ..rotations import euler_xyz_to_matrix
from ..screws import force_wrench
from ..state import KinematicState

PAPER_RA, PAPER_RB, PAPER_L = 0.200, 0.450, 0.687
"""Table 1 of the seed paper, in metres."""

_PHI = np.arange(4) * np.pi / 2
_CONSTRAINT_LIMBS = (1, 3)  # 0-based indices of the P-R-S limbs 2 and 4
DEPENDENT_TOL = 1e-9


@dataclass(frozen=True)
class Pm2PUS2PRS:
    """Analytic 2PUS-2PRS model; ``ra, rb, l`` in one length unit (SI by default)."""

    ra: float = PAPER_RA
    rb: float = PAPER_RB
    l: float = PAPER_L
    name: str = "2PUS-2PRS (analytic)"
    motion: MotionType = MotionType.parse("TyTzRxRy")
    n_actuated: int = 4
    point_names: tuple = ("B1", "B2", "B3", "B4")

    def scaled(self, factor):
        """The same mechanism with every length multiplied by ``factor`` (m -> mm: 1000)."""
        return replace(self, ra=self.ra * factor, rb=self.rb * factor, l=self.l * factor)

    @property
    def size(self):
        """Characteristic length of the mechanism (its largest dimension)."""
        return max(self.ra, self.rb, self.l)

    def base_points(self):
        """Rail points ``A_i``, shape (4, 3)."""
        return self.rb * np.stack([np.cos(_PHI), np.sin(_PHI), np.zeros(4)], axis=-1)

    def platform_points_local(self):
        """``a'_i`` in the platform frame, shape (4, 3)."""
        return self.ra * np.stack([np.cos(_PHI), np.sin(_PHI), np.zeros(4)], axis=-1)

    def inverse_kinematics(self, pose):
        """Closed-form IK of a batch of poses (``MODEL_2PUS_2PRS.md``, working mode).

        Parameters
        ----------
        pose : array, shape (N, 6)
            ``x, y, z, rx, ry, rz``; ``x`` and ``rz`` must be 0 (the P-R-S limbs force it).

        Returns
        -------
        dict of arrays: ``q`` (N, 4), ``A`` (4, 3), ``B``, ``C``, ``a`` (N, 4, 3),
        ``reachable`` (N,), ``problems`` (list of str).
        """
        pose = np.atleast_2d(np.asarray(pose, dtype=float))
        rot = euler_xyz_to_matrix(pose[:, 3], pose[:, 4], pose[:, 5])
        a = np.einsum("nij,kj->nki", rot, self.platform_points_local())
        b = pose[:, None, :3] + a
        base = self.base_points()
        horizontal = b[..., :2] - base[:, :2]
        rise_sq = self.l**2 - np.sum(horizontal**2, axis=-1)
        with np.errstate(invalid="ignore"):
            q = b[..., 2] - np.sqrt(rise_sq)
        c = base + q[..., None] * np.array([0.0, 0.0, 1.0])
        dependent = (np.abs(pose[:, 0]) > DEPENDENT_TOL * self.size) | (np.abs(pose[:, 5]) > DEPENDENT_TOL)
        reachable = ~dependent & np.all(rise_sq > 0, axis=-1)
        problems = [""] * len(pose)
        for i in np.flatnonzero(~reachable):
            problems[i] = self._problem(pose[i], rise_sq[i])
        return {"q": q, "A": base, "B": b, "C": c, "a": a, "reachable": reachable, "problems": problems}

    def _problem(self, pose, rise_sq):
        if abs(pose[0]) > DEPENDENT_TOL * self.size or abs(pose[5]) > DEPENDENT_TOL:
            return ("pose: x and rz are dependent and must be 0 (limbs 2 and 4 are P-R-S and keep "
                    f"B2, B4 in the plane x = 0); got x={pose[0]:g}, rz={pose[5]:g}")
        bad = np.flatnonzero(~(rise_sq > 0))
        return (f"limb {bad[0] + 1}: rod of length {self.l:g} cannot reach its spherical joint "
                f"(horizontal distance {np.sqrt(self.l**2 - rise_sq[bad[0]]):g} > l)")

    @staticmethod
    def passive_angles(ik):
        """Passive joint angles from an IK result, each shape (N, 4).

        ``alpha``: first U axis (world x) / R axis; ``beta``: second U axis (0 for P-R-S);
        ``sph``: (N, 4, 3) x-y-z Euler angles of the platform relative to the rod.
        """
        u = (ik["B"] - ik["C"]) / np.linalg.norm(ik["B"] - ik["C"], axis=-1, keepdims=True)
        alpha = np.arctan2(-u[..., 1], u[..., 2])
        beta = np.arcsin(np.clip(u[..., 0], -1, 1))
        beta[:, list(_CONSTRAINT_LIMBS)] = 0.0
        rod = euler_xyz_to_matrix(alpha, beta, 0.0)
        return {"alpha": alpha, "beta": beta, "rod_rotation": rod}

    def inverse_jacobian_t(self, ik):
        """Analytic ``G^T`` (N, 6, 6) at the platform centre (``MODEL_2PUS_2PRS.md``, erratum 1).

        Actuation row of limb i: ``[l_i, a_i x l_i] / (l_i . e_z)`` (force along the rod through
        ``B_i``); constraint rows of limbs 2, 4: ``[e_x, a_i x e_x]``.
        """
        rod = ik["B"] - ik["C"]
        actuation = force_wrench(rod, ik["a"]) / rod[..., 2:3]
        e_x = np.broadcast_to([1.0, 0.0, 0.0], rod[:, list(_CONSTRAINT_LIMBS)].shape)
        constraint = force_wrench(e_x, ik["a"][:, list(_CONSTRAINT_LIMBS)])
        return np.concatenate([actuation, constraint], axis=1)

    def evaluate(self, pose, warm_start=None):
        """Engine interface: IK + ``G^T`` for a batch of poses -> :class:`KinematicState`.

        ``warm_start`` is accepted for interface parity with the generic engine and ignored.
        """
        ik = self.inverse_kinematics(pose)
        pose = np.atleast_2d(np.asarray(pose, dtype=float))
        gt = self.inverse_jacobian_t(ik)
        gt[~ik["reachable"]] = np.nan
        return KinematicState(pose.copy(), ik["reachable"], ik["q"], ik["a"], gt, ik["problems"])
