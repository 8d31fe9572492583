"""Kinematics stage, joint space: a closed-loop model queried by actuated joint values.

A mechanism whose motion is no set of pose coordinates (a 5-motor leg's foot, a gripper pad
moving on a curve) declares ``motion: joints``. It is queried as a serial arm is
(:mod:`pm_dhj.dhj.arm`): at actuator values ``q_a`` the loops are closed by continuation in
actuator space from the home's assembly (:func:`~pm_dhj.kinematics.closure.close_by_continuation`)
and ``J`` is the platform twist ``[v; w]`` (platform frame origin, world axes) per actuator
rate, ``J = J_p N (E N)^+`` of the screw-free layer (6 x n, :mod:`.loop_jacobian`). Then
``J_dh = S V_p J`` with an n-row selection.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, cast

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.core.conventions import JointMotion
from pm_dhj.core.errors import InputError, ModelError, UnreachablePoseError
from pm_dhj.core.readonly import readonly
from pm_dhj.core.units import length_scale
from pm_dhj.engines.serial import ArmState
from pm_dhj.kinematics.closure import pose_coordinates
from pm_dhj.kinematics.joint_values import joint_values
from pm_dhj.kinematics.limits import limit_problems
from pm_dhj.kinematics.loop_jacobian import screw_free_at

if TYPE_CHECKING:  # annotations only
    from pm_dhj.engines.generic import ClosedLoopModel


class LoopArm:
    """The joint-space view of a :class:`~pm_dhj.engines.generic.ClosedLoopModel` with a
    platform: the interface of :class:`~pm_dhj.engines.serial.SerialArm` that
    :func:`~pm_dhj.dhj.arm.query_arm` and :func:`~pm_dhj.dhj.arm.evaluate_arm` use."""

    kind = "generic"
    jacobian_source = "loop-constraints"

    def __init__(self, clm: ClosedLoopModel) -> None:
        if clm.platform_frame is None:
            raise ModelError(f"{clm.source}: no platform declared; nothing to query")
        self.clm = clm
        self.motion = JointMotion.of(clm.n_actuated)
        self.frame = clm.platform

    def __repr__(self):
        return f"LoopArm({self.clm!r})"

    name = property(lambda self: self.clm.name)
    source = property(lambda self: self.clm.source)
    length_unit = property(lambda self: self.clm.length_unit)
    joint_names = property(lambda self: tuple(self.clm.actuated))
    n_joints = property(lambda self: self.clm.n_actuated)
    n_actuated = property(lambda self: self.clm.n_actuated)
    point_names = property(lambda self: tuple(self.clm.point_names))
    actuated_lengths = property(lambda self: self.clm.actuated_lengths)

    @property
    def default_selection(self) -> Any:
        if not self.clm.default_selection:
            raise InputError(
                f"{self.source}: motion joints: give a selection of {self.n_joints} rows (the "
                "task's 'selection', or selection=)",
                param="selection",
            )
        return self.clm.default_selection

    @property
    def prismatic(self) -> Any:
        return readonly(np.array(self.clm.actuated_lengths, dtype=bool))

    @property
    def q_reference(self) -> Any:
        """The home's actuator values, SI."""
        s = length_scale(self.length_unit)
        q = joint_values(self.clm.mechanism, self.clm.q_home)
        return readonly(np.where(self.prismatic, q / s, q))

    @property
    def points_in_frame(self) -> Any:
        """The points in the platform frame at home, SI (m, 3)."""
        data = self.clm.model.createData()
        pin.framesForwardKinematics(self.clm.model, data, self.clm.q_home)
        rotation = data.oMf[self.clm.platform_frame].rotation
        return readonly(_offsets(self.clm, data) @ rotation / length_scale(self.length_unit))

    def _home_points(self):
        data = self.clm.model.createData()
        pin.framesForwardKinematics(self.clm.model, data, self.clm.q_home)
        return _offsets(self.clm, data)

    def in_unit(self, unit: str) -> Any:
        length_scale(unit)
        if unit == self.length_unit:
            return self
        rebuild = self.clm.recipe()
        return LoopArm(cast("ClosedLoopModel", rebuild(unit)))

    def check_configurations(self, q: NDArray[np.float64]) -> Any:
        """``q`` as a finite array (N, n); an InputError names the shape or the joint."""
        try:
            q = np.atleast_2d(np.array(q, dtype=float))
        except (TypeError, ValueError):
            raise InputError(f"actuated: not numbers: {q!r}") from None
        if q.ndim != 2 or q.shape[1] != self.n_joints:
            raise InputError(
                f"actuated: {q.shape[-1]} values given; {self.source} has {self.n_joints} "
                f"actuated joints: {', '.join(self.joint_names)}"
            )
        for row in q:
            self.clm.check_actuators(row)
        return q

    def evaluate(self, q: NDArray[np.float64]) -> Any:
        """The platform at actuator values ``q`` (N, n) (rad; prismatic in the unit): an
        :class:`~pm_dhj.engines.serial.ArmState`; a pose that does not close is marked
        unreachable, never raised."""
        q = self.check_configurations(q)
        clm, n = self.clm, len(q)
        poses = np.full((n, 6), np.nan)
        jac = np.zeros((n, 6, self.n_joints))  # unreachable: zero (singular), never NaN
        points = np.tile(self._home_points(), (n, 1, 1))
        configurations = np.tile(clm.q_home, (n, 1))
        reachable = np.zeros(n, dtype=bool)
        problems = [""] * n
        data = clm.model.createData()
        for i, row in enumerate(q):
            try:
                configuration = clm.configuration_at_actuators(row)
            except UnreachablePoseError as exc:
                problems[i] = str(exc)
                continue
            pin.framesForwardKinematics(clm.model, data, configuration)
            poses[i] = pose_coordinates(clm.mechanism, data)
            points[i] = _offsets(clm, data)
            jac[i] = screw_free_at(clm.mechanism, configuration[None]).Ja[0]
            configurations[i], reachable[i] = configuration, True
        return ArmState(
            pose=poses,
            q=q,
            points=points,
            forward_jacobian=jac,
            configurations=configurations,
            reachable=reachable,
            problems=problems,
            limits=_limits(clm.mechanism, configurations, reachable),
        )


def _limits(clm, configurations, reachable):
    """Per configuration, the joint limit or cone the closed configuration violates ("" where
    none or unreachable), as the pose engine checks it (:func:`~.limits.limit_problems`)."""
    out = [""] * len(configurations)
    if not reachable.any() or not (clm.joint_limits or clm.cones):
        return out
    closed = configurations[reachable]
    data = clm.model.createData()
    rotations: dict[int, Any] = {}
    for k, q in enumerate(closed):
        pin.forwardKinematics(clm.model, data, q)
        for joint in {c.joint1 for c in clm.cones} | {c.joint2 for c in clm.cones}:
            rotations.setdefault(joint, np.empty((len(closed), 3, 3)))[k] = data.oMi[joint].rotation
    found = limit_problems(clm, closed, lambda j: rotations[j])
    for i, text in zip(np.flatnonzero(reachable), found):
        out[i] = text
    return out


def _offsets(clm, data):
    """The model's points from the platform frame's origin (m, 3), world axes (after frame
    placements are updated)."""
    world = np.array(
        [data.oMf[f].act(np.asarray(p)) for f, p in zip(clm.point_frames, clm.point_offsets)]
    ).reshape(-1, 3)
    return world - data.oMf[clm.platform_frame].translation


__all__ = ["LoopArm"]
