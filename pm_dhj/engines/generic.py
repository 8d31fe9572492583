"""Engines, the generic one: a :class:`~pm_dhj.mechanism.Mechanism` queried numerically.

:class:`ClosedLoopModel` wraps one frozen record (:attr:`ClosedLoopModel.mechanism`) and
implements the :class:`~pm_dhj.engines.protocol.Engine` protocol with one door,
:meth:`ClosedLoopModel.evaluate`: poses are closed by continuation, many at once
(:mod:`pm_dhj.kinematics.continuation`), and ``G^T`` comes from the screw layer (or the loop
constraints where the limbs do not decompose); actuator values are closed by forward
continuation from the home (:func:`~pm_dhj.kinematics.closure.close_by_continuation`).
Everything it computes, the kinematics compute on the record. Build one with
:func:`pm_dhj.from_pinocchio` or a reader (:func:`pm_dhj.load`).

The record's fields and derived values are read through the engine as well
(``engine.model``, ``engine.actuated``, ``engine.q_home``, ``engine.size``, ...): an
attribute the engine does not define is the record's. Like the record, the engine is
immutable.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Callable, Optional, Union, cast, overload

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.conventions import JointMotion
from pm_dhj.core.errors import ClosureError, InputError, ModelError, UnreachablePoseError
from pm_dhj.core.readonly import readonly
from pm_dhj.core.units import length_scale
from pm_dhj.core.validate import MAX_SI
from pm_dhj.engines.protocol import Actuators, Capabilities, Engine, Inputs, Poses, as_inputs
from pm_dhj.engines.serial import ArmState
from pm_dhj.kinematics import closure
from pm_dhj.kinematics.assembly_mode import AssemblyMode
from pm_dhj.kinematics.assembly_mode import assembly_mode as assembly_mode_of
from pm_dhj.kinematics.closure import pose_coordinates
from pm_dhj.kinematics.continuation import evaluate_poses
from pm_dhj.kinematics.joint_values import joint_values, wrapped_configuration
from pm_dhj.kinematics.limits import limit_problems
from pm_dhj.kinematics.loop_jacobian import LoopFreedoms, home_freedoms, screw_free_at
from pm_dhj.kinematics.state import KinematicState
from pm_dhj.mechanism.record import Mechanism


class ClosedLoopModel:
    """A loaded parallel manipulator: the generic :class:`~pm_dhj.engines.protocol.Engine`.

    Parameters
    ----------
    mechanism : Mechanism
        The frozen record it queries (built by :mod:`pm_dhj.build`).

    Notes
    -----
    Reading an attribute the engine does not define reads the record's
    (``engine.model is engine.mechanism.model``). Per-evaluation scratch space comes from
    :meth:`new_data`. Lengths are in ``length_unit``.
    """

    kind = "generic"
    continuation = True
    """Loop closure is numerical: poses are solved in order, each from its neighbour's solution."""

    def __init__(self, mechanism: Mechanism) -> None:
        if not isinstance(mechanism, Mechanism):
            raise InputError(
                f"mechanism: a pm_dhj.mechanism.Mechanism is needed, got "
                f"{type(mechanism).__name__} (build an engine with pm_dhj.from_pinocchio)",
                param="mechanism",
            )
        object.__setattr__(self, "mechanism", mechanism)
        joint_space = mechanism.joint_space
        object.__setattr__(
            self,
            "capabilities",
            Capabilities(
                inputs=frozenset({"actuators"} if joint_space else {"poses", "actuators"}),
                joint_space=joint_space,
                configurations=True,
                assembly_mode=True,
                differentiable=True,
                jacobian_source=mechanism.jacobian_source,
            ),
        )

    mechanism: Mechanism
    capabilities: Capabilities

    def __getattr__(self, key: str) -> Any:
        # only reached where the engine has no such attribute: the record's field or value
        if key.startswith("__") or key == "mechanism":
            raise AttributeError(key)
        return getattr(self.__dict__["mechanism"], key)

    def __setattr__(self, key: str, value: object) -> None:
        raise AttributeError(f"ClosedLoopModel is immutable: {key!r} cannot be set")

    def __delattr__(self, key: str) -> None:
        raise AttributeError(f"ClosedLoopModel is immutable: {key!r} cannot be deleted")

    def __repr__(self) -> str:
        return f"ClosedLoopModel({self.name!r}, {self.source}, {self.length_unit})"

    @property
    def actuator_names(self) -> tuple[str, ...]:
        """The actuated joints' names, in the order of ``q``."""
        return tuple(self.mechanism.actuated)

    @property
    def loop_freedoms(self) -> LoopFreedoms:
        """:class:`~pm_dhj.kinematics.loop_jacobian.LoopFreedoms` at the home configuration."""
        return home_freedoms(self.mechanism)

    # --- the one door ----------------------------------------------------------------------

    @overload
    def evaluate(
        self,
        inputs: Union[Poses, NDArray[np.float64]],
        warm_start: Optional[NDArray[np.float64]] = None,
        progress: Optional[Callable[[int], object]] = None,
        segments: Optional[list[int]] = None,
        keep_mode: bool = True,
    ) -> KinematicState: ...

    @overload
    def evaluate(
        self,
        inputs: Union[Inputs, ArrayLike],
        warm_start: Optional[NDArray[np.float64]] = None,
        progress: Optional[Callable[[int], object]] = None,
        segments: Optional[list[int]] = None,
        keep_mode: bool = True,
    ) -> Union[KinematicState, ArmState]: ...

    def evaluate(
        self,
        inputs: Union[Inputs, ArrayLike],
        warm_start: Optional[NDArray[np.float64]] = None,
        progress: Optional[Callable[[int], object]] = None,
        segments: Optional[list[int]] = None,
        keep_mode: bool = True,
    ) -> Union[KinematicState, ArmState]:
        """The kinematic state at ``inputs``: poses or actuator values (the one door).

        Parameters
        ----------
        inputs : Poses, Actuators or array
            :class:`~pm_dhj.engines.protocol.Poses` (N, 6): the loops closed at each pose
            (:meth:`evaluate_poses`); :class:`~pm_dhj.engines.protocol.Actuators` (N, f):
            each row closed by forward continuation from the home (warm-started from the
            row before), then the state at the poses reached (for a ``motion: joints``
            task: the joint-space state, :meth:`LoopArm.evaluate`). A bare array is poses,
            or actuator values for a ``motion: joints`` task.
        warm_start, progress, segments, keep_mode
            Of a pose evaluation (:meth:`evaluate_poses`).

        Returns
        -------
        KinematicState or ArmState
            Never raises for an unreachable pose or actuator row: it is marked unreachable.
        """
        given = as_inputs(inputs, self.capabilities)
        if isinstance(given, Actuators):
            return self._at_actuators(np.asarray(given.values, dtype=float), progress, warm_start)
        return self.evaluate_poses(given.values, warm_start, progress, segments, keep_mode)

    def evaluate_poses(
        self,
        poses: NDArray[np.float64],
        warm_start: Optional[NDArray[np.float64]] = None,
        progress: Optional[Callable[[int], object]] = None,
        segments: Optional[list[int]] = None,
        keep_mode: bool = True,
    ) -> KinematicState:
        """Close the loops at each pose (N, 6), segments side by side, then the generic
        ``G^T`` -> KinematicState (:func:`pm_dhj.kinematics.continuation.evaluate_poses`;
        ``keep_mode=False`` keeps the solution reached from ``warm_start`` in its own
        working mode)."""
        mech = self.mechanism
        if mech.motion is None:
            raise InputError(
                f"{mech.source}: the task declares no motion type (motion: joints); query it "
                "by actuated joint values (query(model, actuated=...))"
            )
        if isinstance(poses, Poses):
            poses = poses.values
        return evaluate_poses(mech, poses, progress, warm_start, segments, keep_mode=keep_mode)

    def _at_actuators(
        self,
        values: NDArray[np.float64],
        progress: Optional[Callable[[int], object]],
        warm_start: Optional[NDArray[np.float64]] = None,
    ) -> Union[KinematicState, ArmState]:
        """The door's actuator branch (:meth:`evaluate`): each row closed by forward
        continuation from the previous row's configuration (the first from ``warm_start``, a
        closed configuration (nq,), else the home's assembly)."""
        if self.mechanism.joint_space:
            return LoopArm(self).evaluate(values)
        rows = np.atleast_2d(values)
        for row in rows:
            self.check_actuators(row)
        mech = self.mechanism
        poses = np.tile(np.asarray(mech.home_pose, dtype=float), (len(rows), 1))
        starts = np.tile(np.asarray(mech.q_home, dtype=float), (len(rows), 1))
        problems = [""] * len(rows)
        previous = None if warm_start is None else np.asarray(warm_start, dtype=float)
        for i, row in enumerate(rows):
            try:
                q = self.configuration_at_actuators(row, previous)
            except UnreachablePoseError as exc:
                problems[i], previous = str(exc), None
                continue
            starts[i], poses[i], previous = q, self.pose_at_configuration(q), q
        state = self.evaluate_poses(
            poses, warm_start=starts, progress=progress, segments=[1] * len(rows), keep_mode=False
        )
        if not any(problems):
            return state
        reached = np.array([not p for p in problems])
        return replace(
            state,
            reachable=np.asarray(state.reachable) & reached,
            problems=[p or mine for p, mine in zip(problems, state.problems)],
        )

    # --- the methods other stages call -----------------------------------------------------

    def check_actuators(self, q_actuated: ArrayLike) -> NDArray[np.float64]:
        """``q_actuated`` as a finite array (f,) of sane magnitude; an InputError names it."""
        try:
            values = np.asarray(q_actuated, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"actuated: not numbers: {q_actuated!r}") from None
        n = self.mechanism.n_actuated
        if (
            values.shape != (n,)
            or not np.all(np.isfinite(values))
            or (np.abs(values).max(initial=0.0) > MAX_SI * length_scale(self.length_unit))
        ):
            raise InputError(
                f"actuated: {np.ravel(values).tolist()} is not {n} finite values "
                f"of sane magnitude; the model has {n} actuated joints "
                f"({', '.join(self.mechanism.actuated)})"
            )
        return values

    def configuration_at_actuators(
        self, q_actuated: ArrayLike, start: Optional[NDArray[np.float64]] = None
    ) -> NDArray[np.float64]:
        """Forward closure by continuation in actuator space from the home's assembly (or from
        the closed configuration ``start``, (nq,)): the closed configuration (nq,) at
        ``q_actuated`` (f,) (length unit for prismatic joints, rad for revolute ones); an
        UnreachablePoseError where it does not close."""
        mech = self.mechanism
        values = self.check_actuators(q_actuated)
        origin = mech.q_home if start is None else np.asarray(start, dtype=float)
        try:
            return wrapped_configuration(mech, closure.close_by_continuation(mech, values, origin))
        except ClosureError as exc:
            error = UnreachablePoseError(
                f"actuated joints {values.tolist()}: {exc} (from "
                f"{'the home' if start is None else 'near='}; if these values are reachable, "
                "give near= a guess of the pose)",
                limb=exc.limb,
            )
            error.param = "near"  # type: ignore[attr-defined]  # the CLI names --near
            raise error from None

    def pose_from_actuators(self, q_actuated: ArrayLike) -> NDArray[np.float64]:
        """The platform pose (6,) at ``q_actuated`` (:meth:`configuration_at_actuators`)."""
        return self.pose_at_configuration(self.configuration_at_actuators(q_actuated))

    def configuration_at_pose(self, pose: ArrayLike) -> NDArray[np.float64]:
        """The closed configuration (nq,) at ``pose`` (6,) in the home's working mode (the
        pose solver's); an UnreachablePoseError where it does not close."""
        state = self.evaluate_poses(np.asarray(pose, dtype=float)[None])
        if not state.reachable[0]:
            raise UnreachablePoseError(
                f"the pose {np.asarray(pose).tolist()} does not close: {state.problems[0]}"
            )
        assert state.configurations is not None  # the URDF engine returns them
        return np.array(state.configurations[0])

    def assembly_mode(
        self, q: NDArray[np.float64], ja: Optional[NDArray[np.float64]] = None
    ) -> AssemblyMode:
        """The assembly mode of the closed configuration ``q`` (nq,) against the home's
        (:func:`pm_dhj.kinematics.assembly_mode.assembly_mode`; ``ja`` its J_a, 6 x f)."""
        return assembly_mode_of(self.mechanism, q, ja)

    def pose_at_configuration(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """The platform pose (6,) ``x..rz`` at the configuration ``q`` (nq,)."""
        data, _ = self.mechanism.new_data()
        pin.framesForwardKinematics(self.mechanism.model, data, q)
        return closure.pose_coordinates(self.mechanism, data)

    def joint_arm(self) -> LoopArm:
        """The joint-space view of this model (:class:`LoopArm`):
        ``J`` is the platform twist per actuator rate, queried by actuator values."""
        return LoopArm(self)

    def recipe(self) -> Callable[[str], Engine]:
        """A picklable ``unit -> engine``: the reader's (it loads the file again), else a
        rebuild from this engine's own SI inputs."""
        recipe = self.mechanism.recipe
        if recipe is None:
            raise InputError(f"{self.source}: this mechanism was built without a recipe")
        return cast(Callable[[str], Engine], recipe)


__all__ = ["ClosedLoopModel"]


class LoopArm:
    """The joint-space view of a :class:`~pm_dhj.engines.generic.ClosedLoopModel` with a
    platform: the interface of :class:`~pm_dhj.engines.serial.SerialArm` that
    :func:`~pm_dhj.dhj.arm.query_arm` and :func:`~pm_dhj.dhj.arm.evaluate_arm` use."""

    kind = "generic"
    jacobian_source = "loop-constraints"
    capabilities = Capabilities(
        inputs=frozenset({"actuators"}), joint_space=True, jacobian_source="loop-constraints"
    )
    """Queried by actuator values only; ``J`` from the loop constraints."""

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
    actuator_names = property(lambda self: tuple(self.clm.actuated))
    point_names = property(lambda self: tuple(self.clm.point_names))
    actuated_lengths = property(lambda self: self.clm.actuated_lengths)

    @property
    def default_selection(self) -> str:
        if not self.clm.default_selection:
            raise InputError(
                f"{self.source}: motion joints: give a selection of {self.n_joints} rows (the "
                "task's 'selection', or selection=)",
                param="selection",
            )
        return self.clm.default_selection

    @property
    def prismatic(self) -> NDArray[np.bool_]:
        return readonly(np.array(self.clm.actuated_lengths, dtype=bool))

    @property
    def q_reference(self) -> NDArray[np.float64]:
        """The home's actuator values, SI."""
        s = length_scale(self.length_unit)
        q = joint_values(self.clm.mechanism, self.clm.q_home)
        return readonly(np.where(self.prismatic, q / s, q))

    @property
    def points_in_frame(self) -> NDArray[np.float64]:
        """The points in the platform frame at home, SI (m, 3)."""
        data = self.clm.model.createData()
        pin.framesForwardKinematics(self.clm.model, data, self.clm.q_home)
        rotation = data.oMf[self.clm.platform_frame].rotation
        return readonly(_offsets(self.clm, data) @ rotation / length_scale(self.length_unit))

    def _home_points(self):
        data = self.clm.model.createData()
        pin.framesForwardKinematics(self.clm.model, data, self.clm.q_home)
        return _offsets(self.clm, data)

    def in_unit(self, unit: str) -> LoopArm:
        length_scale(unit)
        if unit == self.length_unit:
            return self
        rebuild = self.clm.recipe()
        return LoopArm(cast("ClosedLoopModel", rebuild(unit)))

    def check_configurations(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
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

    def evaluate(
        self,
        inputs: Union[Inputs, ArrayLike],
        warm_start: Optional[NDArray[np.float64]] = None,
        progress: Optional[Callable[[int], object]] = None,
        segments: Optional[list[int]] = None,
    ) -> ArmState:
        """The one door: the platform at actuator values (:class:`Actuators` or an array
        (N, n); rad, prismatic in the unit): an :class:`~pm_dhj.engines.serial.ArmState`; a
        pose that does not close is marked unreachable, never raised. Poses are refused."""
        given = as_inputs(inputs, self.capabilities)
        if isinstance(given, Poses):
            raise InputError(
                f"{self.source}: the task declares no motion type (motion: joints); query it "
                "by actuated joint values (query(model, actuated=...))",
                param="pose",
            )
        q = self.check_configurations(np.asarray(given.values, dtype=float))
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
        if progress is not None:
            progress(n)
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
