"""Kinematics stage, revolute loops: a loop closed by a pin (a point and one axis, 5 rows).

Pinocchio 4.1 has point anchors (``PointAnchorConstraintModel``, 3 rows: a spherical joint)
and frame anchors (``FrameAnchorConstraintModel``, 6 rows: a weld), but no constraint that
leaves one rotation free, and no row mask on its frame anchors (the installed bindings expose
``residualSize``, ``calc``, ``jacobian`` and the placements only; users ask for it in
pinocchio#2729). A pin declared as a weld is over-constrained: its six rows disagree with the
rest of the mechanism ("inconsistent"); declared as a point, the axis is left free.

:class:`RevoluteAnchorConstraintModel` is that constraint, with the interface of Pinocchio's
anchors that pm_dhj uses (constructor, ``name``, ``joint1_id`` / ``joint1_placement``,
``joint2_id`` / ``joint2_placement``, ``residualSize``, ``createData``, ``calc``,
``jacobian``). The pin's axis is the z axis of both anchor frames ``c1 = oMi[j1] P1`` and
``c2 = oMi[j2] P2``. The residual (5,), zero exactly when the pin is closed:

* rows 0-2: ``p2 - p1``, the anchors' origins, world axes (a length);
* rows 3-4: ``x1 . z2`` and ``y1 . z2`` (unit-free), zero where ``z2 = ±z1``.

Its Jacobian (5, nv) is exact: ``J_p2 - J_p1`` for the point (world-aligned point
velocities), and ``(z2 x x1)^T (J_w2 - J_w1)``, ``(z2 x y1)^T (J_w2 - J_w1)`` for the axis.
It needs ``pin.computeJointJacobians`` at the configuration (as every caller here runs).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

REVOLUTE_ROWS = 5


class RevoluteAnchorData:
    """The per-evaluation data of a :class:`RevoluteAnchorConstraintModel`."""

    def __init__(self) -> None:
        self.constraint_position_error = np.zeros(REVOLUTE_ROWS)
        self.normals = np.zeros((2, 3))


class RevoluteAnchorConstraintModel:
    """A revolute (pin) loop between two joints' frames, about the frames' common z axis.

    Parameters
    ----------
    model : pin.Model
    joint1_id, joint2_id : int
        The joints carrying the two sides (0: the world).
    joint1_placement, joint2_placement : pin.SE3
        Each anchor frame in its joint's frame: origins on the pin's axis, z along it.
    """

    def __init__(
        self,
        model: pin.Model,
        joint1_id: int,
        joint1_placement: pin.SE3,
        joint2_id: int,
        joint2_placement: pin.SE3,
    ) -> None:
        self.joint1_id, self.joint2_id = int(joint1_id), int(joint2_id)
        self.joint1_placement = pin.SE3(joint1_placement)
        self.joint2_placement = pin.SE3(joint2_placement)
        self.name = ""
        self.nv = model.nv

    def __repr__(self):
        return f"RevoluteAnchorConstraintModel({self.name!r}, {self.joint1_id}, {self.joint2_id})"

    @staticmethod
    def residualSize() -> int:  # noqa: N802  (Pinocchio's spelling)
        """5: three point rows, two axis rows."""
        return REVOLUTE_ROWS

    def createData(self) -> RevoluteAnchorData:  # noqa: N802
        return RevoluteAnchorData()

    def _frames(self, data):
        c1 = data.oMi[self.joint1_id] * self.joint1_placement
        c2 = data.oMi[self.joint2_id] * self.joint2_placement
        return c1, c2

    def calc(self, model: pin.Model, data: pin.Data, cdata: RevoluteAnchorData) -> None:
        """The residual at the placements in ``data`` (``data.oMi`` up to date)."""
        c1, c2 = self._frames(data)
        r1, z2 = c1.rotation, c2.rotation[:, 2]
        err = cdata.constraint_position_error
        err[:3] = c2.translation - c1.translation
        err[3] = r1[:, 0] @ z2
        err[4] = r1[:, 1] @ z2
        cdata.normals[0] = np.cross(z2, r1[:, 0])
        cdata.normals[1] = np.cross(z2, r1[:, 1])

    def jacobian(
        self, model: pin.Model, data: pin.Data, cdata: RevoluteAnchorData
    ) -> NDArray[np.float64]:
        """The residual's Jacobian (5, nv) (after :meth:`calc`, ``data.J`` up to date)."""
        c1, c2 = self._frames(data)
        out = np.zeros((REVOLUTE_ROWS, model.nv))
        for sign, joint, point in (
            (-1.0, self.joint1_id, c1.translation),
            (1.0, self.joint2_id, c2.translation),
        ):
            if joint == 0:
                continue
            jac = pin.getJointJacobian(model, data, joint, pin.ReferenceFrame.WORLD)
            linear, angular = jac[:3], jac[3:]
            # velocity of the anchor point: v + w x p = v - [p]x w
            out[:3] += sign * (linear - _skew(point) @ angular)
            out[3:] += sign * (cdata.normals @ angular)
        return out


def _skew(p):
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


def axis_frame(axis: ArrayLike) -> NDArray[np.float64]:
    """A rotation (3, 3) whose z column is the unit ``axis`` (its x, y any completion): the
    anchor frame of a pin about ``axis`` given in a link's frame."""
    z = np.asarray(axis, dtype=float)
    z = z / np.linalg.norm(z)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def revolute_from_frame(
    model: pin.Model, frame_loop: pin.FrameAnchorConstraintModel, axis: int
) -> RevoluteAnchorConstraintModel:
    """The revolute loop of a frame (weld) loop with its rotation about the anchors' local
    axis ``axis`` (0, 1, 2: x, y, z) left free (the weld's mask without that row)."""
    turn = pin.SE3(axis_frame(np.eye(3)[axis]), np.zeros(3))
    out = RevoluteAnchorConstraintModel(
        model,
        frame_loop.joint1_id,
        frame_loop.joint1_placement * turn,
        frame_loop.joint2_id,
        frame_loop.joint2_placement * turn,
    )
    out.name = frame_loop.name
    return out


__all__ = [
    "REVOLUTE_ROWS",
    "RevoluteAnchorConstraintModel",
    "RevoluteAnchorData",
    "axis_frame",
    "revolute_from_frame",
]
