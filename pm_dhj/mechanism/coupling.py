"""Mechanism: a linear joint coupling as one more row of the loop constraints.

MuJoCo couples two joints by ``<equality><joint joint1 joint2 polycoef>``; with a linear
polynomial (only ``c0``, ``c1``) it is ``q1 = c0 + c1 q2``, a joint-space constraint of the
closure. :class:`JointCoupling` gives it the interface of Pinocchio 4.1's constraint models
(``residualSize``, ``createData``, ``calc``, ``jacobian``, ``joint1_id``, ``joint2_id``, a
``name``), so that the closure, the assembly and the loop-constraint Jacobian take it as a
1-row loop: residual ``q1 - c0 - c1 q2``, Jacobian row ``e_1 - c1 e_2`` over ``v``.

Pinocchio's own mimic joints (``pin.transformJointIntoMimic``) were tried first: its frame
Jacobians are right, but 4.1's constraint-model Jacobians are wrong on a loop that passes a
mimic joint (0.03 off central finite differences on the 2F-85's left four-bar), so the
coupling is a constraint row instead.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray


class CouplingData:
    """Scratch space of a :class:`JointCoupling` (Pinocchio's ``ConstraintData`` role)."""

    def __init__(self) -> None:
        self.constraint_position_error = np.zeros(1)


class JointCoupling:
    """``q1 = c0 + c1 q2`` between two 1-DoF joints (``joint1_id``, ``joint2_id``) of ``model``.

    Parameters
    ----------
    model : pin.Model
        The model whose joint ids are given.
    joint1_id, joint2_id : int
        The coupled joints (1 value of q and of v each).
    c0, c1 : float
        Offset (in joint 1's unit) and ratio (joint 1's unit per joint 2's).
    name : str
        The coupling's name in messages (the equality's, else its two joints).
    """

    joint1_placement = pin.SE3.Identity()
    joint2_placement = pin.SE3.Identity()

    def __init__(
        self, model: pin.Model, joint1_id: int, joint2_id: int, c0: float, c1: float, name: str
    ) -> None:
        self.joint1_id, self.joint2_id = int(joint1_id), int(joint2_id)
        self.c0, self.c1, self.name = float(c0), float(c1), name
        self.joint_names = (model.names[self.joint1_id], model.names[self.joint2_id])
        self._v = (model.joints[self.joint1_id].idx_v, model.joints[self.joint2_id].idx_v)

    def residualSize(self) -> int:  # noqa: N802 - Pinocchio's constraint-model interface
        return 1

    def createData(self) -> CouplingData:  # noqa: N802 - Pinocchio's constraint-model interface
        return CouplingData()

    def calc(self, model: pin.Model, data: pin.Data, cdata: CouplingData) -> None:
        """The residual ``q1 - c0 - c1 q2`` from the joint values kinematics left in ``data``."""
        q1 = float(data.joints[self.joint1_id].joint_q[0])
        q2 = float(data.joints[self.joint2_id].joint_q[0])
        cdata.constraint_position_error = np.array([q1 - self.c0 - self.c1 * q2])

    def jacobian(
        self, model: pin.Model, data: pin.Data, cdata: CouplingData
    ) -> NDArray[np.float64]:
        """The residual's row over ``v`` (1, nv)."""
        row = np.zeros((1, model.nv))
        row[0, self._v[0]] += 1.0
        row[0, self._v[1]] -= self.c1
        return row

    def on(self, model: pin.Model, scale1: float = 1.0, scale2: float = 1.0) -> JointCoupling:
        """The same coupling on ``model`` (joints found by name), with joint 1's lengths times
        ``scale1`` and joint 2's times ``scale2``; a KeyError names a joint ``model`` lacks."""
        ids = []
        for joint_name in self.joint_names:
            if not model.existJointName(joint_name):
                raise KeyError(joint_name)
            ids.append(model.getJointId(joint_name))
        return JointCoupling(
            model, ids[0], ids[1], self.c0 * scale1, self.c1 * scale1 / scale2, self.name
        )

    def length_rows(self, model: pin.Model) -> bool:
        """Whether the residual is a length (joint 1 prismatic)."""
        name = model.joints[self.joint1_id].shortname()
        return "Prismatic" in name or name.startswith("JointModelP") and "Planar" not in name


def is_coupling(cm: object) -> bool:
    """True for a :class:`JointCoupling` among constraint models."""
    return isinstance(cm, JointCoupling)


__all__ = ["CouplingData", "JointCoupling", "is_coupling"]
