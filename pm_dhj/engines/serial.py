"""Kinematics stage, serial arms: the forward Jacobian ``J`` of an end-effector frame.

The point-based DHJ is not only for PMs: Kim & Ryu's 3-point method was made for 6-DoF arms. A
serial arm has no loops, so its ``J_a`` is the geometric Jacobian itself: the twist ``[v; w]``
of the end-effector frame's origin in world axes (Pinocchio's ``LOCAL_WORLD_ALIGNED`` frame
Jacobian), ``t = J q_dot``, of shape ``(6, n)`` (``n = 7`` on a Panda: ``J_dh`` is then ``6 x 7``
and its index comes from its six singular values). Pinocchio computes it on the SI model;
:meth:`SerialArm.evaluate` rescales it to the arm's length unit.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Callable, Optional

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.core.conventions import MotionType, matrix_to_euler_xyz
from pm_dhj.core.errors import InputError
from pm_dhj.core.readonly import freeze_fields, readonly
from pm_dhj.core.units import length_scale
from pm_dhj.core.validate import MAX_SI

if TYPE_CHECKING:  # annotations only
    pass


FULL_MOTION = MotionType.parse("TxTyTzRxRyRz")


@dataclass(frozen=True)
class ArmState:
    """A serial arm at N configurations (lengths in the arm's unit, world axes).

    Attributes
    ----------
    pose : array (N, 6)
        End-effector frame ``x, y, z, rx, ry, rz`` (SciPy ``"XYZ"`` Euler angles, rad).
    q : array (N, n)
        Joint values (rad; prismatic joints in the length unit).
    points : array (N, m, 3)
        Offsets of the points from the frame origin, world axes.
    forward_jacobian : array (N, 6, n)
        ``J``: twist ``[v; w]`` of the frame origin, world axes, per joint rate.
    configurations : array (N, nq)
        Pinocchio configurations of the (SI) model, to draw the arm.
    limits : list of str, optional
        Per configuration, the joint limit or cone it violates ("" where none; None: not
        checked). A closed-loop model's joint-space view fills it.
    """

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    pose: np.ndarray
    q: np.ndarray
    points: np.ndarray
    forward_jacobian: np.ndarray
    configurations: np.ndarray
    reachable: np.ndarray
    problems: list
    constraint_singular: Optional[np.ndarray] = None
    limits: Optional[list] = None


@dataclass(frozen=True)
class SerialArm:
    """A serial arm, its end-effector frame and the points ``p_i`` on it (an immutable
    description; evaluations allocate their own Pinocchio ``Data``).

    ``model`` is SI and holds only the arm's joints (the others locked at ``full_reference``,
    the configuration of the file's whole model); ``points_in_frame`` are SI, in the
    end-effector frame.
    """

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    name: str
    source: str
    model: pin.Model
    frame: str
    frame_id: int
    point_names: tuple
    points_in_frame: np.ndarray
    q_reference: np.ndarray
    full_reference: np.ndarray
    default_selection: str
    length_unit: str
    package_dirs: tuple
    urdf: object
    reach: float
    rebuild: Optional[Callable] = None

    kind = "serial"
    motion = FULL_MOTION

    @classmethod
    def build(
        cls,
        model: Any,
        frame: str,
        frame_id: int,
        points: Optional[dict[str, tuple[Any, ...]]],
        point_share: float,
        **fields: Any,
    ) -> SerialArm:
        """Check the points, then the arm (``points`` None: the scaled triangle)."""
        reach = _reach(model, frame_id, fields["q_reference"])
        named = points if points else _triangle(point_share * reach)
        names, xyz = _check_points(fields["source"], frame, named)
        return cls(
            model=model,
            frame=frame,
            frame_id=frame_id,
            point_names=names,
            points_in_frame=xyz,
            reach=reach,
            **fields,
        )

    @property
    def n_joints(self) -> int:
        return self.model.nv

    @property
    def n_actuated(self) -> Any:
        return self.model.nv

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self.model.names[1:])

    @property
    def size(self) -> Any:
        """Characteristic length (the reach) in the arm's unit: makes tolerances unit-free."""
        return self.reach * length_scale(self.length_unit)

    @property
    def usability(self) -> Any:
        n = self.n_joints
        return "ok" if n >= 6 else f"{n} joints: fewer than the 6 of a full end-effector twist"

    @property
    def prismatic(self) -> NDArray[Any]:
        """Bool mask over the joints: True where the joint value is a length."""
        names = (j.shortname().replace("JointModel", "") for j in self.model.joints[1:])
        return readonly(np.array(["P" in name for name in names]))

    @property
    def actuated_lengths(self) -> tuple[bool, ...]:
        """Per joint (every joint of an arm is actuated): True where its value is a length."""
        return tuple(bool(v) for v in self.prismatic)

    def in_unit(self, unit: str) -> SerialArm:
        """The same arm with every length in and out in ``unit``."""
        length_scale(unit)
        return replace(self, length_unit=unit)

    def recipe(self) -> Any:
        """A picklable ``unit -> SerialArm`` (the loader's, with this arm's frame and points)."""
        return self.rebuild

    def evaluate(self, q: NDArray[Any]) -> ArmState:
        """The arm at joint values ``q`` (N, n) (rad; prismatic in the unit): an ArmState."""
        q = self.check_configurations(q)
        s = length_scale(self.length_unit)
        q_si = np.where(self.prismatic, q / s, q)
        data = self.model.createData()
        poses, jacobians, offsets = [], [], []
        for row in q_si:
            pin.computeJointJacobians(self.model, data, row)
            pin.updateFramePlacements(self.model, data)
            placement = data.oMf[self.frame_id]
            jacobians.append(
                pin.getFrameJacobian(
                    self.model, data, self.frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
                )
            )
            poses.append(np.r_[placement.translation, matrix_to_euler_xyz(placement.rotation)])
            offsets.append(self.points_in_frame @ placement.rotation.T)
        n = len(q)
        return ArmState(
            pose=np.array(poses).reshape(n, 6) * np.r_[np.full(3, s), np.ones(3)],
            q=q,
            points=np.array(offsets).reshape(n, -1, 3) * s,
            forward_jacobian=self._in_unit(np.array(jacobians).reshape(n, 6, self.n_joints), s),
            configurations=q_si,
            reachable=np.ones(n, dtype=bool),
            problems=[""] * n,
        )

    def _in_unit(self, jacobian, s):
        """``diag(s I, I) J diag(c)``, ``c = 1/s`` on prismatic joints: ``J`` in the unit."""
        rows = np.r_[np.full(3, s), np.ones(3)]
        cols = np.where(self.prismatic, 1.0 / s, 1.0)
        return rows[:, None] * jacobian * cols

    def check_configurations(self, q: NDArray[Any]) -> NDArray[Any]:
        """``q`` as a finite array (N, n); an InputError names the shape or the joint."""
        try:
            q = np.array(q, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"q={q!r}: not numbers", param="q") from None
        q = np.atleast_2d(q)
        if q.ndim != 2 or q.shape[1] != self.n_joints:
            raise InputError(
                f"q=: {q.shape[-1]} values given; {self.source} (frame {self.frame}) has "
                f"{self.n_joints} joints: {', '.join(self.joint_names)}",
                param="q",
            )
        bad = ~np.isfinite(q) | (np.abs(q) > MAX_SI)
        if bad.any():
            k = int(np.flatnonzero(bad.any(axis=0))[0])
            raise InputError(
                f"q=: joint {self.joint_names[k]!r} is not a finite value of sane magnitude "
                f"({q[:, k][bad[:, k]][0]})",
                param="q",
            )
        return q


def _triangle(d):
    return {"p1": (d, 0.0, 0.0), "p2": (0.0, d, 0.0), "p3": (0.0, 0.0, d)}


def _reach(model, frame_id, q_reference):
    """Summed joint-to-joint distances from the root to the frame (SI)."""
    joints = [j for j in model.supports[model.frames[frame_id].parentJoint] if j > 0]
    total = sum(float(np.linalg.norm(model.jointPlacements[j].translation)) for j in joints)
    total += float(np.linalg.norm(model.frames[frame_id].placement.translation))
    return total if total > 0 else 1.0


def _check_points(source, frame, points):
    """Names and SI coordinates (m, 3) of the points; an InputError names a bad one."""
    names, xyz = [], []
    for name, value in dict(points).items():
        value = np.asarray(value, dtype=float)
        if value.shape != (3,) or not np.all(np.isfinite(value)) or np.abs(value).max() > MAX_SI:
            raise InputError(
                f"points=: {name}: {value.tolist()} is not three finite coordinates in {frame}",
                param="points",
            )
        names.append(str(name))
        xyz.append(value)
    if len(xyz) < 2:
        raise InputError(f"{source}: give at least two points on {frame} (got {len(xyz)})")
    return tuple(names), np.array(xyz)


__all__ = ["ArmState", "FULL_MOTION", "SerialArm"]
