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
from typing import Any, Callable, Mapping, Optional, Union

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.conventions import MotionType, matrix_to_euler_xyz
from pm_dhj.core.errors import InputError, ModelError
from pm_dhj.core.readonly import freeze_fields, readonly
from pm_dhj.core.units import length_scale
from pm_dhj.core.validate import MAX_SI
from pm_dhj.engines.protocol import Actuators, Capabilities, Inputs, Poses
from pm_dhj.engines.states import ArmState

FULL_MOTION = MotionType.parse("TxTyTzRxRyRz")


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
    rebuild: Optional[Callable[[str], SerialArm]] = None

    kind = "serial"
    motion = FULL_MOTION
    continuation = False

    @classmethod
    def build(
        cls,
        model: pin.Model,
        frame: str,
        frame_id: int,
        points: Optional[Mapping[str, ArrayLike]],
        point_share: float,
        *,
        name: str,
        source: str,
        q_reference: NDArray[np.float64],
        full_reference: NDArray[np.float64],
        default_selection: str,
        length_unit: str,
        package_dirs: tuple[str, ...],
        urdf: object,
        rebuild: Optional[Callable[[str], SerialArm]] = None,
    ) -> SerialArm:
        """Check the points, then the arm (``points`` None: the scaled triangle); the
        keywords are the dataclass's fields."""
        reach = _reach(model, frame_id, q_reference)
        named = points if points else _triangle(point_share * reach)
        names, xyz = _check_points(source, frame, named)
        return cls(
            name=name,
            source=source,
            model=model,
            frame=frame,
            frame_id=frame_id,
            point_names=names,
            points_in_frame=xyz,
            q_reference=q_reference,
            full_reference=full_reference,
            default_selection=default_selection,
            length_unit=length_unit,
            package_dirs=package_dirs,
            urdf=urdf,
            reach=reach,
            rebuild=rebuild,
        )

    @property
    def n_joints(self) -> int:
        return self.model.nv

    @property
    def n_actuated(self) -> int:
        return self.model.nv

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(self.model.names[1:])

    @property
    def actuator_names(self) -> tuple[str, ...]:
        """Every joint of the arm is driven: its joint names."""
        return self.joint_names

    @property
    def size(self) -> float:
        """Characteristic length (the reach) in the arm's unit: makes tolerances unit-free."""
        return self.reach * length_scale(self.length_unit)

    @property
    def usability(self) -> str:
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

    @property
    def home_pose(self) -> NDArray[np.float64]:
        """The end-effector pose (6,) at the reference configuration (the arm's unit)."""
        s = length_scale(self.length_unit)
        return self.pose_from_actuators(
            np.where(self.prismatic, self.q_reference * s, self.q_reference)
        )

    def pose_from_actuators(self, q_actuated: ArrayLike) -> NDArray[np.float64]:
        """Forward kinematics: the end-effector pose (6,) at joint values ``q_actuated`` (n,)."""
        return self.evaluate(Actuators(q_actuated)).pose[0]

    def recipe(self) -> Callable[[str], SerialArm]:
        """A picklable ``unit -> SerialArm`` (the loader's, with this arm's frame and points)."""
        if self.rebuild is None:  # only an arm built by hand, not by the loader
            raise ModelError(f"{self.source}: an arm built without rebuild= has no recipe")
        return self.rebuild

    capabilities = Capabilities(
        inputs=frozenset({"actuators"}), joint_space=True, jacobian_source="closed form"
    )
    """Queried by joint values only; ``J`` is Pinocchio's frame Jacobian."""

    def evaluate(
        self,
        inputs: Union[Inputs, ArrayLike],
        warm_start: Optional[NDArray[np.float64]] = None,
        progress: Optional[Callable[[int], object]] = None,
        segments: Optional[list[int]] = None,
    ) -> ArmState:
        """The arm at joint values (:class:`Actuators` or a bare array (N, n); rad, prismatic
        in the unit): an ArmState. :class:`Poses` are an InputError (an arm is queried by its
        joints); ``warm_start`` and ``segments`` are not needed."""
        if isinstance(inputs, Poses):
            raise InputError(
                f"{self.source}: a serial arm is queried by joint values (q=), not by poses",
                param="q",
            )
        q = self.check_configurations(inputs.values if isinstance(inputs, Actuators) else inputs)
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
        state = ArmState(
            pose=np.array(poses).reshape(n, 6) * np.r_[np.full(3, s), np.ones(3)],
            q=q,
            points=np.array(offsets).reshape(n, -1, 3) * s,
            forward_jacobian=self._in_unit(np.array(jacobians).reshape(n, 6, self.n_joints), s),
            configurations=q_si,
            reachable=np.ones(n, dtype=bool),
            problems=[""] * n,
        )
        if progress is not None:
            progress(n)
        return state

    def _in_unit(self, jacobian, s):
        """``diag(s I, I) J diag(c)``, ``c = 1/s`` on prismatic joints: ``J`` in the unit."""
        rows = np.r_[np.full(3, s), np.ones(3)]
        cols = np.where(self.prismatic, 1.0 / s, 1.0)
        return rows[:, None] * jacobian * cols

    def check_configurations(self, q: ArrayLike) -> NDArray[np.float64]:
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
