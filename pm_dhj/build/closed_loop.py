"""Model stage, the closed-loop engine: model, loops and task -> engine (:func:`from_pinocchio`).

A Pinocchio model, its loop constraints and a task become a :class:`ClosedLoopModel`.

Every reader (closed-loop URDF, Gepetto URDF + YAML, xacro, MJCF, SDF) builds only a
``pin.Model``, Pinocchio 4.1 constraint models and a :class:`Task`, and hands them here; a new
format is one more reader. The engine is immutable: its constructor builds it whole, in this
order, and no attribute can be set afterwards:

1. the ``locked`` joints (and, with ``fixed_base``, the root's free joint) are fixed at their
   home values (``pin.buildReducedModel``); the loops are re-attached to the joints left;
2. a copy of the model and of the loops is rescaled to ``length_unit``;
3. the task is resolved: actuated joints, platform frame, motion, points, limbs;
4. the home is assembled from the start configuration (:mod:`pm_dhj.kinematics.assembly`);
   loops that are inconsistent by construction are accepted under the rule of
   :func:`accepts_inconsistent` and their anchors moved onto each other at the home;
5. actuators whose column of ``J`` is zero at the home: inferred ones (a gripper's motor in
   an export's ``<actuator>``) are left out with a warning, and the build starts again with
   them held; named ones are kept, and the build starts again from a home moved off the
   dead point (:data:`DEAD_POINT_STEP`), or is refused where that does not help;
6. the mobility is checked against the declared motion.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, Optional, Sequence, Union

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray

from pm_dhj.build import pinocchio_args
from pm_dhj.core.conventions import POSE_COORDS, MotionType, euler_xyz_to_matrix
from pm_dhj.core.errors import ClosureError, InputError, ModelError, UnreachablePoseError
from pm_dhj.core.grammar import SelectionSpec
from pm_dhj.core.readonly import readonly, readonly_cached_property
from pm_dhj.core.units import length_scale
from pm_dhj.core.validate import MAX_SI
from pm_dhj.engines.loop_arm import LoopArm
from pm_dhj.kinematics import closure
from pm_dhj.kinematics.assembly import RESTARTS, assemble, classify, levenberg_marquardt
from pm_dhj.kinematics.assembly_mode import assembly_mode as assembly_mode_of
from pm_dhj.kinematics.continuation import evaluate_poses
from pm_dhj.kinematics.coupling import is_coupling
from pm_dhj.kinematics.joint_values import is_unbounded, set_joint_value, wrapped_configuration
from pm_dhj.kinematics.limbs import decompose
from pm_dhj.kinematics.limits import TOLERANCE as JOINT_LIMIT_TOLERANCE
from pm_dhj.kinematics.limits import JointLimit, resolve_cones
from pm_dhj.kinematics.loop_jacobian import (
    control_ranks,
    home_freedoms,
    perturbed_configurations,
    screw_free_at,
)
from pm_dhj.kinematics.revolute_loop import (
    REVOLUTE_ROWS,
    RevoluteAnchorConstraintModel,
    revolute_from_frame,
)
from pm_dhj.kinematics.screws import screw_reference
from pm_dhj.mechanism.task import DEFAULT_CLOSURE_TOLERANCE, Loop, Origin, PointSpec, Task

if TYPE_CHECKING:  # annotations only
    from pinocchio.pinocchio_pywrap_default import (
        FrameAnchorConstraintModel,
        Model,
        PointAnchorConstraintModel,
    )

    from pm_dhj.kinematics.assembly import Assembly
    from pm_dhj.kinematics.state import KinematicState


INCONSISTENT_LIMIT = 1e-5
"""Largest least-squares residual (model sizes) accepted for loops that are inconsistent by
construction (over-constrained loops whose numbers were rounded, e.g. by CAD export)."""
ZERO_COLUMN = 1e-9
"""An actuator's column of ``J`` (unit-free) below this times the largest column is zero."""
JOINT_MOTION = "joints"
"""``motion: joints``: a platform whose motion is no set of pose coordinates."""

_LENGTH_Q = {"JointModelFreeFlyer": 3, "JointModelPlanar": 2, "JointModelTranslation": 3}


def _length_q_count(joint):
    """How many leading q components of ``joint`` are lengths."""
    name = joint.shortname()
    if name.startswith("JointModelP") and name != "JointModelPlanar" or "Prismatic" in name:
        return joint.nq
    return _LENGTH_Q.get(name, 0)


def _length_mask(model, velocity=False):
    """Bool mask over q (or v): True where the component is a length (prismatic, free-flyer
    position); the lengths lead each joint's q and v alike."""
    mask = np.zeros(model.nv if velocity else model.nq, dtype=bool)
    for joint in model.joints[1:]:
        start = joint.idx_v if velocity else joint.idx_q
        mask[start : start + _length_q_count(joint)] = True
    return mask


def length_q_mask(model: Model) -> NDArray[Any]:
    """Bool mask over q: True where the component is a length (prismatic, free-flyer position)."""
    return _length_mask(model)


def frame_id_of(path: Union[Path, str], model: Model, name: str, what: str) -> int:
    """Frame of a link (preferred) or joint named ``name``; URDF keeps the two namespaces apart."""
    for kind in (
        pin.FrameType.BODY,
        pin.FrameType.JOINT,
        pin.FrameType.FIXED_JOINT,
        pin.FrameType.OP_FRAME,
    ):
        if model.existFrame(name, kind):
            return model.getFrameId(name, kind)
    known = sorted(
        {f.name for f in model.frames if f.type in (pin.FrameType.BODY, pin.FrameType.JOINT)}
    )
    raise ModelError(
        f"{path}: {what} names {name!r}, which is no link or joint of the model "
        f"(known: {_name_list(known)})"
    )


class ClosedLoopModel:
    """A loaded parallel manipulator: Pinocchio model, loop constraints and task description.

    It is the URDF :class:`~pm_dhj.engines.protocol.Engine`: loops closed numerically pose
    by pose (``continuation``), ``G^T`` from the generic screw layer. Immutable: built whole
    by the constructor (the module docstring lists the steps); per-evaluation scratch space
    comes from :meth:`new_data`. Lengths are in ``length_unit``. Build it with
    :func:`from_pinocchio` or a reader (:func:`pm_dhj.load`).
    """

    kind = "generic"
    continuation = True
    """Loop closure is numerical: poses are solved in order, each from its neighbour's solution."""

    # What the constructor builds (set once through ``_put``; the instance is then frozen).
    model: pin.Model
    constraint_models: list
    visual_model: Any
    name: str
    path: Path
    origin: "Origin"
    task: "Task"
    inputs: Any
    length_unit: str
    warnings: tuple
    left_out: tuple
    actuated: tuple
    actuated_idx_q: NDArray[np.int_]
    actuated_idx_v: NDArray[np.int_]
    platform: Any
    platform_frame: int
    motion: Any
    point_names: tuple
    point_frames: tuple
    point_offsets: NDArray[np.float64]
    default_selection: Any  # None where the file declares no task (loading and mobility only)
    home_pose: Any
    q_home: NDArray[np.float64]
    limbs: Any  # None where the file declares no task (loading and mobility only)
    limb_note: Any
    loops: list
    mobility: int
    closure_tolerance: float
    assembly_residual: float
    rank_rcond: float
    rounding_band: float
    joint_limits: list
    cones: list
    xacro_args: Any

    def __init__(
        self,
        model: Model,
        constraint_models: list[Union[PointAnchorConstraintModel, FrameAnchorConstraintModel]],
        task: Optional[Task] = None,
        *,
        length_unit: str = "m",
        name: Optional[str] = None,
        origin: Any = None,
    ) -> None:
        task, origin = task or Task(), origin or Origin()
        warnings, left = list(origin.warnings), ()
        build_task, build_origin, moved = task, origin, False
        for _ in range(3):
            self.__dict__.clear()
            builder = _Build(
                self, model, list(constraint_models), build_task, length_unit, name, build_origin
            )
            builder.run(warnings)
            self._put(warnings=tuple(dict.fromkeys(warnings)), task=task, left_out=left)
            self._check_task()
            zero = _zero_columns(self)
            if not zero:
                break
            detached = _detached(self, zero)
            if detached:  # another leg of the robot: it cannot move the platform, named or not
                left += detached
                warnings.append(
                    f"actuated joints {', '.join(detached)} are not connected to the platform "
                    f"{self.platform!r} but through the ground (another leg of the robot): "
                    "left out and held at home"
                )
                task = build_task = _held(task, detached)
                continue
            if not task.inferred:  # a named actuator is never dropped (issue 29, item 12)
                start = None if moved else _off_dead_point(self, builder, zero)
                if start is None and not moved:
                    raise ModelError(
                        f"{self.source}: actuated joints {', '.join(zero)} do not move the "
                        f"platform {self.platform!r} at the home configuration nor "
                        f"{DEAD_POINT_STEP:g} rad (or model sizes) off it (their columns of J "
                        "are zero: they drive something else, a gripper?); leave them out of "
                        "'actuated' and lock them (locked:), or set home_q off a dead point"
                    )
                warnings.append(_dead_point_warning(zero, start is not None))
                self._put(warnings=tuple(dict.fromkeys(warnings)))
                if start is None:
                    break
                moved = True
                build_origin = replace(origin, q_start=start)
                build_task = replace(
                    task, home_q={k: v for k, v in task.home_q.items() if k in task.locked}
                )
                continue
            left += zero
            warnings.append(
                f"actuated joints {', '.join(zero)} do not move the platform at the home "
                "configuration (their columns of J are zero): left out and held at home"
            )
            task = build_task = _held(task, zero)
        if self.motion is None and self.platform is not None:
            self._check_joint_selection()  # once the actuators left out are out
        if origin.reload is None:
            self._put(inputs=_Inputs.of(model, constraint_models, task, origin, name))

    def _check_task(self):
        if self.motion is not None:
            check_task_mobility(self.source, self)
        elif self.platform is not None:
            check_joint_control(self)

    def _check_joint_selection(self):
        """A declared selection of a ``motion: joints`` model has one row per actuated joint:
        a wrong count fails at load, naming the file and the key, not at the first query."""
        if not self.default_selection:
            return
        rows = len(SelectionSpec.parse(self.default_selection, len(self.point_names)).rows)
        if rows == self.n_actuated:
            return
        message = (
            f"{self.source}: selection {self.default_selection!r} has {rows} rows but the "
            f"motion joints has {self.n_actuated} actuated joints ({', '.join(self.actuated)})"
        )
        if self.left_out:  # the file's selection was written for the actuators left out too
            self._put(warnings=(*self.warnings, f"{message}: give a selection of that many rows"))
            return
        raise ModelError(f"{message}; give exactly {self.n_actuated} rows")

    def _put(self, **fields):
        for key, value in fields.items():  # arrays as read-only views (pm_dhj.core.readonly)
            object.__setattr__(self, key, readonly(value))

    def __setattr__(self, key, value):
        raise AttributeError(f"ClosedLoopModel is immutable: {key!r} cannot be set")

    def __delattr__(self, key):
        raise AttributeError(f"ClosedLoopModel is immutable: {key!r} cannot be deleted")

    def __repr__(self):
        return f"ClosedLoopModel({self.name!r}, {self.source}, {self.length_unit})"

    @property
    def source(self) -> str:
        return str(self.path) if self.path is not None else self.name

    @property
    def leak_tolerance(self) -> Optional[float]:
        """The level (unit-free) below which a dependent motion's leak into ``S V_p`` is the
        rounding of loops accepted as inconsistent by construction (1000 times the accepted
        residual or rounding band); None for a model whose loops agree."""
        level = max(self.assembly_residual, self.rounding_band)
        return None if level <= 0 else max(1e-9, 1e3 * level)

    @property
    def n_actuated(self) -> int:
        return len(self.actuated)

    @property
    def joint_space(self) -> bool:
        """True for a platform queried by joint values only (``motion: joints``)."""
        return self.platform is not None and self.motion is None

    @readonly_cached_property
    def loop_rows(self) -> Any:
        rows, start = [], 0
        for cm in self.constraint_models:
            rows.append((start, start + cm.residualSize()))
            start += cm.residualSize()
        return rows

    @readonly_cached_property
    def n_constraint_rows(self) -> Any:
        return sum(cm.residualSize() for cm in self.constraint_models)

    @readonly_cached_property
    def size(self) -> Any:
        """Characteristic length of the model (largest joint offset), for unit-free weighting."""
        offsets = [np.linalg.norm(m.translation) for m in self.model.jointPlacements]
        return max(max(offsets), 1e-300)

    @readonly_cached_property
    def length_q(self) -> Any:
        return length_q_mask(self.model)

    @readonly_cached_property
    def step_weights(self) -> Any:
        """1/size on the tangent (velocity) components that are lengths, 1 on angles."""
        return np.where(_length_mask(self.model, velocity=True), 1 / self.size, 1.0)

    @readonly_cached_property
    def constraint_weights(self) -> Any:
        """1/size on the length rows of the loop residual, 1 on its angle rows."""
        rows = [  # point rows first (spherical 3, revolute 3 + 2 axis rows, rigid 3 + 3)
            np.full(1, 1 / self.size if cm.length_rows(self.model) else 1.0)
            if is_coupling(cm)
            else np.r_[np.full(3, 1 / self.size), np.ones(cm.residualSize() - 3)]
            for cm in self.constraint_models
        ]
        return np.concatenate(rows) if rows else np.zeros(0)

    @property
    def actuated_lengths(self) -> tuple[Any, ...]:
        """Per actuator: True where ``q`` is a length (prismatic)."""
        return tuple(bool(v) for v in self.length_q[self.actuated_idx_q])

    @readonly_cached_property
    def loop_freedoms(self) -> Any:
        """:class:`~pm_dhj.kinematics.loop_jacobian.LoopFreedoms` at the home configuration."""
        return home_freedoms(self)

    @readonly_cached_property
    def keeps_loop_jacobian(self) -> Any:
        """Whether ``G^T`` needs each pose's loop-constraint Jacobian: internal loops, or the
        screw-free path where the limbs do not decompose."""
        return self.limbs is None or any(lb.internal_rows for lb in self.limbs)

    @property
    def jacobian_source(self) -> str:
        """How ``G^T`` is built: ``"screws"`` (limbs) or ``"loop-constraints"`` (screw-free)."""
        return "screws" if self.limbs is not None else "loop-constraints"

    def new_data(self) -> tuple[Any, ...]:
        return self.model.createData(), [cm.createData() for cm in self.constraint_models]

    def limb_of_loop(self, loop_name: str) -> Optional[int]:
        for k, limb in enumerate(self.limbs or ()):
            if limb.loop == loop_name:
                return k + 1
        return None

    def evaluate(
        self,
        poses: NDArray[Any],
        warm_start: Optional[NDArray[Any]] = None,
        progress: Optional[bool] = None,
        segments: Optional[list[int]] = None,
        keep_mode: bool = True,
    ) -> KinematicState:
        """Close the loops at each pose (N, 6), segments side by side, then the generic
        ``G^T`` -> KinematicState (:func:`pm_dhj.kinematics.continuation.evaluate_poses`;
        ``keep_mode=False`` keeps the solution reached from ``warm_start`` in its own
        working mode)."""
        if self.motion is None:
            raise InputError(
                f"{self.source}: the task declares no motion type (motion: joints); query it "
                "by actuated joint values (query(model, actuated=...))"
            )
        return evaluate_poses(self, poses, progress, warm_start, segments, keep_mode=keep_mode)

    def check_actuators(self, q_actuated: ArrayLike) -> NDArray[Any]:
        """``q_actuated`` as a finite array (f,) of sane magnitude; an InputError names it."""
        try:
            values = np.asarray(q_actuated, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"actuated: not numbers: {q_actuated!r}") from None
        if (
            values.shape != (self.n_actuated,)
            or not np.all(np.isfinite(values))
            or (np.abs(values).max(initial=0.0) > MAX_SI * length_scale(self.length_unit))
        ):
            raise InputError(
                f"actuated: {np.ravel(values).tolist()} is not {self.n_actuated} finite values "
                f"of sane magnitude; the model has {self.n_actuated} actuated joints "
                f"({', '.join(self.actuated)})"
            )
        return values

    def configuration_at_actuators(
        self, q_actuated: ArrayLike, start: Optional[NDArray[Any]] = None
    ) -> NDArray[Any]:
        """Forward closure by continuation in actuator space from the home's assembly (or from
        the closed configuration ``start``, (nq,)): the closed configuration (nq,) at
        ``q_actuated`` (f,) (length unit for prismatic joints, rad for revolute ones); an
        UnreachablePoseError where it does not close."""
        values = self.check_actuators(q_actuated)
        origin = self.q_home if start is None else np.asarray(start, dtype=float)
        try:
            return wrapped_configuration(self, closure.close_by_continuation(self, values, origin))
        except ClosureError as exc:
            error = UnreachablePoseError(
                f"actuated joints {values.tolist()}: {exc} (from "
                f"{'the home' if start is None else 'near='}; if these values are reachable, "
                "give near= a guess of the pose)",
                limb=exc.limb,
            )
            error.param = "near"  # type: ignore[attr-defined]  # the CLI names --near
            raise error from None

    def pose_from_actuators(self, q_actuated: ArrayLike) -> Any:
        """The platform pose (6,) at ``q_actuated`` (:meth:`configuration_at_actuators`)."""
        return self.pose_at_configuration(self.configuration_at_actuators(q_actuated))

    def configuration_at_pose(self, pose: ArrayLike) -> NDArray[Any]:
        """The closed configuration (nq,) at ``pose`` (6,) in the home's working mode (the
        pose solver's); an UnreachablePoseError where it does not close."""
        state = self.evaluate(np.asarray(pose, dtype=float)[None])
        if not state.reachable[0]:
            raise UnreachablePoseError(
                f"the pose {np.asarray(pose).tolist()} does not close: {state.problems[0]}"
            )
        assert state.configurations is not None  # the URDF engine returns them
        return np.array(state.configurations[0])

    def assembly_mode(self, q: NDArray[Any], ja: Optional[NDArray[Any]] = None) -> Any:
        """The assembly mode of the closed configuration ``q`` (nq,) against the home's
        (:func:`pm_dhj.kinematics.working_mode.assembly_mode`; ``ja`` its J_a, 6 x f)."""
        return assembly_mode_of(self, q, ja)

    def pose_at_configuration(self, q: NDArray[Any]) -> NDArray[Any]:
        """The platform pose (6,) ``x..rz`` at the configuration ``q`` (nq,)."""
        data, _ = self.new_data()
        pin.framesForwardKinematics(self.model, data, q)
        return closure.pose_coordinates(self, data)

    def joint_arm(self) -> Any:
        """The joint-space view of this model (:class:`~pm_dhj.engines.loop_arm.LoopArm`):
        ``J`` is the platform twist per actuator rate, queried by actuator values."""
        return LoopArm(self)

    def recipe(self) -> Any:
        """A picklable ``unit -> engine``: the reader's (it loads the file again), else a
        rebuild from this engine's own SI inputs."""
        return self.origin.reload or partial(_rebuild, self.inputs)


@dataclass(frozen=True)
class _Inputs:
    """A picklable copy of what an engine was built from (Pinocchio's constraint models do
    not pickle: their joints and placements are kept instead)."""

    model: pin.Model
    loops: tuple
    task: Task
    origin: Origin
    name: Optional[str]

    @classmethod
    def of(
        cls,
        model: Model,
        cms: list[PointAnchorConstraintModel],
        task: Task,
        origin: Origin,
        name: Any,
    ) -> _Inputs:
        loops = tuple(
            cm
            if is_coupling(cm)
            else (
                type(cm).__name__,
                cm.joint1_id,
                cm.joint1_placement.homogeneous,
                cm.joint2_id,
                cm.joint2_placement.homogeneous,
                cm.name,
            )
            for cm in cms
        )
        return cls(pin.Model(model), loops, task, replace(origin, visual_model=None), name)

    def constraint_models(self) -> list[PointAnchorConstraintModel]:
        out: list[Any] = []
        for loop in self.loops:
            if is_coupling(loop):
                out.append(loop.on(self.model))
                continue
            kind, j1, p1, j2, p2, loop_name = loop
            ctor = (
                RevoluteAnchorConstraintModel
                if kind == RevoluteAnchorConstraintModel.__name__
                else getattr(pin, kind)
            )
            cm = ctor(self.model, j1, pin.SE3(p1), j2, pin.SE3(p2))
            cm.name = loop_name
            out.append(cm)
        return out


def _rebuild(inputs, unit):
    return ClosedLoopModel(
        inputs.model,
        inputs.constraint_models(),
        inputs.task,
        length_unit=unit,
        name=inputs.name,
        origin=inputs.origin,
    )


class _Build:
    """The constructor's steps (module docstring), writing onto the engine being built."""

    def __init__(
        self,
        clm: ClosedLoopModel,
        model: Model,
        cms: list[Union[PointAnchorConstraintModel, FrameAnchorConstraintModel]],
        task: Task,
        length_unit: str,
        name: Optional[str],
        origin: Origin,
    ) -> None:
        self.clm, self.task, self.origin = clm, task, origin
        self.warnings: list[str] = []
        self.model_in, self.cms_in, self.unit = model, cms, length_unit
        self.label = (
            str(origin.path) if origin.path is not None else (name or model.name or "model")
        )
        self.name = name or model.name or (Path(origin.path).stem if origin.path else "model")

    def run(self, warnings: list[str]) -> None:
        """Build; the warnings go to ``warnings``; returns the actuators with a zero column."""
        self.warnings = warnings
        clm, task = self.clm, self.task
        scale = length_scale(self.unit)
        _check_tolerance(self.label, task.closure_tolerance)
        q_start = self._start_configuration()
        self.q_full, self.scale = q_start.copy(), scale
        model, cms, visual, q_start = self._reduce(q_start)
        model, cms, q_start = _scaled(model, cms, q_start, scale)
        loops = [_loop(self.label, model, cm, k) for k, cm in enumerate(cms)]
        if not loops:
            raise ModelError(f"{self.label}: declares no loop closure")
        act_q, act_v = _actuated(self.label, model, task.actuated)
        clm._put(
            path=self.origin.path,
            name=self.name,
            length_unit=self.unit,
            model=model,
            visual_model=visual,
            loops=loops,
            constraint_models=cms,
            actuated=task.actuated,
            actuated_idx_q=act_q,
            actuated_idx_v=act_v,
            origin=self.origin,
            xacro_args=self.origin.xacro_args,
            closure_tolerance=task.closure_tolerance,
            rank_rcond=closure.RANK_RCOND,
            assembly_residual=0.0,
            rounding_band=0.0,
        )
        self._describe_task(scale)
        clm._put(joint_limits=_joint_limits(model, self.origin.limited))
        self._home(q_start, scale)
        clm._put(cones=resolve_cones(self.label, model, task.cones, frame_id_of))
        clm._put(q_home=wrapped_configuration(clm, clm.q_home))
        clm._put(mobility=mobility(clm, clm.q_home))

    def full_configuration(self, q: NDArray[Any]) -> NDArray[Any]:
        """``q`` of the built (reduced, scaled) model as a configuration of the input model
        (SI), the locked joints at the values they are held at."""
        full, reduced = self.model_in, self.clm.model
        out = self.q_full.copy()
        lengths = length_q_mask(reduced)
        q = np.where(lengths, q / self.scale, q)
        for j in range(1, reduced.njoints):
            src = full.joints[full.getJointId(reduced.names[j])]
            dst = reduced.joints[j]
            out[src.idx_q : src.idx_q + src.nq] = q[dst.idx_q : dst.idx_q + dst.nq]
        return out

    # --- step 1: locked joints ------------------------------------------------------------

    def _start_configuration(self):
        model = self.model_in
        q = (
            pin.neutral(model)
            if self.origin.q_start is None
            else np.array(self.origin.q_start, dtype=float)
        )
        if q.shape != (model.nq,):
            raise ModelError(
                f"{self.label}: the start configuration has {q.size} values, "
                f"the model nq = {model.nq}"
            )
        for joint_name, value in dict(self.task.home_q).items():
            if not model.existJointName(joint_name):
                raise ModelError(
                    f"{self.label}: home_q sets joint {joint_name!r}, which does not exist"
                )
            joint = model.joints[model.getJointId(joint_name)]
            values = np.atleast_1d(np.asarray(value, dtype=float))
            if is_unbounded(joint):  # continuous: one angle, Pinocchio's [cos, sin] inside
                if values.size != 1 or not np.all(np.isfinite(values)):
                    raise ModelError(
                        f"{self.label}: home_q {joint_name!r} = {value!r}: a continuous joint "
                        "takes one finite angle (rad)"
                    )
                set_joint_value(joint, q, float(values[0]))
                continue
            if values.size != joint.nq or not np.all(np.isfinite(values)):
                raise ModelError(
                    f"{self.label}: home_q {joint_name!r} = {value!r}: the joint "
                    f"takes {joint.nq} finite value(s)"
                )
            q[joint.idx_q : joint.idx_q + joint.nq] = values
        return q

    def _lock_ids(self):
        model, task = self.model_in, self.task
        ids = []
        for joint_name in task.locked:
            if not model.existJointName(joint_name):
                raise ModelError(
                    f"{self.label}: locked joint {joint_name!r} does not exist "
                    f"(joints: {_name_list(model.names[1:])})"
                )
            ids.append(model.getJointId(joint_name))
        if task.fixed_base:
            ids += _floating_root(model, self.warnings)
        overlap = set(model.names[j] for j in ids) & set(task.actuated)
        if overlap:
            raise ModelError(f"{self.label}: joints {sorted(overlap)} are both actuated and locked")
        return sorted(set(ids))

    def _reduce(self, q_full):
        model, cms, visual = self.model_in, self.cms_in, self.origin.visual_model
        ids = self._lock_ids()
        if not ids:
            return model, cms, visual, q_full
        try:
            reduced, visual = _reduced_model(model, visual, ids, q_full)
        except (RuntimeError, ValueError) as exc:
            raise ModelError(f"{self.label}: cannot lock joints: {exc}") from None
        q_red = _reduced_configuration(model, reduced, q_full)
        kept = _reattached(self.label, model, reduced, cms, q_full, q_red, self.warnings)
        return reduced, kept, visual, q_red

    # --- step 3: the task ------------------------------------------------------------------

    def _describe_task(self, scale):
        clm, task = self.clm, self.task
        clm._put(
            platform=task.platform,
            platform_frame=None,
            motion=None,
            point_names=(),
            point_frames=(),
            point_offsets=np.zeros((0, 3)),
            default_selection=task.selection,
            limbs=[],
            limb_note=None,
        )
        if task.platform is None:
            return
        clm._put(platform_frame=frame_id_of(self.label, clm.model, task.platform, "the platform"))
        motion = None if task.motion in (None, "", JOINT_MOTION) else task.motion
        if motion is not None:
            try:
                clm._put(motion=MotionType.parse(motion))
            except InputError as exc:
                raise ModelError(f"{self.label}: motion: {exc}") from None
            if clm.motion.dof > clm.n_actuated:
                raise ModelError(
                    f"{self.label}: motion {clm.motion.name} has {clm.motion.dof} DoF but only "
                    f"{clm.n_actuated} joints are actuated"
                )
        if not task.points:
            raise ModelError(f"{self.label}: declares no platform points for V_p")
        clm._put(
            point_names=tuple(p.name for p in task.points),
            point_frames=tuple(
                frame_id_of(self.label, clm.model, p.frame, f"point {p.name!r}")
                for p in task.points
            ),
            point_offsets=np.array([p.xyz for p in task.points], dtype=float) * scale,
        )
        couplings = [cm.name for cm in clm.constraint_models if is_coupling(cm)]
        if clm.motion is not None and couplings:  # a joint-space row joins limbs: screw-free
            clm._put(limbs=None, limb_note=f"joint couplings ({', '.join(couplings)})")
        elif clm.motion is not None:
            limbs, note = decompose(clm)
            clm._put(limbs=limbs, limb_note=note)
        else:
            clm._put(limbs=None, limb_note="motion: joints (queried by joint values)")

    # --- step 4: the home ------------------------------------------------------------------

    def _home(self, q, scale):
        clm, task = self.clm, self.task
        clm._put(home_pose=None)
        if task.home_pose is not None and clm.platform is not None:
            pose = np.array(task.home_pose, dtype=float)
            pose[:3] *= scale
            clm._put(home_pose=pose)
            _place_platform(clm, q, pose)
        q = self._points_first(q)
        result = assemble(_Problem(clm), q, clm.closure_tolerance)
        if result.status == "closed":
            result = self._within_limits(result, q)
        else:
            self._accept_inconsistent(result)
        clm._put(q_home=result.q)
        if result.status != "closed":
            _move_anchors(clm, result.q)
        _rounded_overconstraint(clm, self.warnings)
        if clm.home_pose is None and clm.platform is not None:
            clm._put(home_pose=clm.pose_at_configuration(clm.q_home))

    def _points_first(self, q):
        """With revolute loops: the start moved to where every loop's point closes (their
        axis rows left out; a point closure is the easier problem, far from closed), so that
        the full assembly only has to turn the pins' axes; ``q`` where that does not close."""
        clm = self.clm
        if not any(lp.kind == "revolute" for lp in clm.loops):
            return q
        points = _PointRows(clm)
        result = assemble(points, q, clm.closure_tolerance)
        return result.q if result.status == "closed" else q

    def _within_limits(self, result, q_start):
        """``result`` (closed) if its configuration is within the joint limits; else an
        assembly within them where one is found from the limits-clamped result or start
        (:class:`_LimitedProblem`), else ``result`` with a warning naming the joint."""
        clm = self.clm
        outside = joints_outside_limits(clm, result.q)
        if not outside:
            return result
        plain, limited = _Problem(clm), _LimitedProblem(clm)
        zero = np.zeros(len(limited.weights))
        on_a_limit = None  # an assembly held at the end of a range: only if none is inside
        for start in _starts_within_limits(clm, result.q, q_start):
            q = levenberg_marquardt(limited, start, zero, clm.closure_tolerance)[0]
            r, jac = plain.evaluate(q)
            closed = classify(plain, q, r, jac, clm.closure_tolerance)
            if closed.status != "closed" or joints_outside_limits(clm, closed.q):
                continue
            if not joints_outside_limits(clm, closed.q, 2 * LIMIT_MARGIN):
                return closed
            on_a_limit = on_a_limit or closed
        if on_a_limit is not None:
            return on_a_limit
        self.warnings.append(
            f"the home configuration is outside the joint limits ({'; '.join(outside)}): no "
            "assembly within them was found from the start configuration; queries near the "
            "home will be 'limit': set home_q near an assembly within the limits"
        )
        return result

    def _accept_inconsistent(self, result):
        clm = self.clm
        per_loop = closure.loop_residuals(clm, result.r)
        worst = int(np.argmax(per_loop))
        loop, value = clm.loops[worst].name, per_loop[worst]
        number = f"residual {value:.3g} {clm.length_unit} ({result.size:.3g} model sizes)"
        if accepts_inconsistent(result, clm.closure_tolerance):
            self.warnings.append(
                f"the loops are inconsistent by construction (over-constrained, numbers that "
                f"do not agree): they close in the least-squares sense, loop {loop} keeps "
                f"{number}; its anchors are moved onto each other at the home"
            )
            clm._put(
                assembly_residual=result.size,
                closure_tolerance=max(
                    clm.closure_tolerance, min(INCONSISTENT_LIMIT, 10 * result.size)
                ),
            )
            return
        if result.status == "inconsistent":
            raise ModelError(
                f"{self.label}: the loops are inconsistent: loop {loop} keeps {number} at the "
                f"least-squares optimum (rank {result.rank} of {result.rows} loop rows), above "
                f"closure_tolerance {clm.closure_tolerance:g} and {INCONSISTENT_LIMIT:g} model "
                "sizes; check the loop frames, or set home_q near an assembly"
            )
        raise ModelError(
            f"{self.label}: the solver did not find an assembly: loop {loop} keeps {number} "
            f"from the start configuration and {RESTARTS} restarts; set home_q near an "
            "assembly"
        )


class _Problem:
    """The assembly problem of a model being built: its loop residuals, unit-free."""

    def __init__(self, clm: ClosedLoopModel) -> None:
        self.clm = clm
        self.data, self.cdatas = clm.new_data()
        self.weights = clm.constraint_weights
        self.step_weights = clm.step_weights

    def evaluate(self, q: NDArray[Any]) -> Any:
        return closure.constraint_residual(self.clm, self.data, self.cdatas, q)

    def integrate(self, q: NDArray[Any], dq: NDArray[Any]) -> NDArray[Any]:
        return pin.integrate(self.clm.model, q, dq)


class _PointRows(_Problem):
    """The assembly problem without the revolute loops' axis rows (their points only)."""

    def __init__(self, clm: ClosedLoopModel) -> None:
        super().__init__(clm)
        keep = np.ones(clm.n_constraint_rows, dtype=bool)
        for loop, (a, b) in zip(clm.loops, clm.loop_rows):
            if loop.kind == "revolute":
                keep[a + 3 : b] = False
        self.keep = np.flatnonzero(keep)
        self.weights = clm.constraint_weights[self.keep]

    def evaluate(self, q: NDArray[Any]) -> Any:
        r, jac = super().evaluate(q)
        return r[self.keep], jac[self.keep]


LIMIT_MARGIN = 1e-3
"""An assembly held within the joint limits keeps this fraction of each range from its ends."""


def joints_outside_limits(clm: ClosedLoopModel, q: NDArray[Any], margin: float = 0.0) -> list[str]:
    """The joint limits configuration ``q`` (nq,) violates, in words (``p_1 = -0.565 m,
    limits [0, 2]``): revolute angles on their nearest turn to the limits. ``margin``: a
    fraction of each range its ends are moved in by."""
    out = []
    values = wrapped_configuration(clm, q)
    for lim in clm.joint_limits:
        value = float(values[lim.idx_q])
        slack = JOINT_LIMIT_TOLERANCE * (clm.size if lim.length else 1.0)
        slack -= margin * (lim.upper - lim.lower)
        if lim.lower - slack <= value <= lim.upper + slack:
            continue
        unit = clm.length_unit if lim.length else "rad"
        out.append(f"{lim.name} = {value:.6g} {unit}, limits [{lim.lower:.6g}, {lim.upper:.6g}]")
    return out


def _clamped(clm, q):
    """``q`` with each limited joint moved into its range (a margin of 5 % from the ends)."""
    out = wrapped_configuration(clm, q)
    for lim in clm.joint_limits:
        margin = 0.05 * (lim.upper - lim.lower)
        out[lim.idx_q] = np.clip(out[lim.idx_q], lim.lower + margin, lim.upper - margin)
    return out


LIMIT_STARTS = 6
LIMIT_SEED = 2026


def _starts_within_limits(clm, q_result, q_start):
    """Starts of an assembly within the joint limits: the closed result and the start
    configuration clamped into the limits, then :data:`LIMIT_STARTS` deterministic draws of
    the limited joints uniform in their ranges (the others as in the result); each is one
    bounded Levenberg-Marquardt run."""
    yield _clamped(clm, q_result)
    yield _clamped(clm, q_start)
    rng = np.random.default_rng(LIMIT_SEED)
    for _ in range(LIMIT_STARTS):
        q = _clamped(clm, q_result)
        for lim in clm.joint_limits:
            q[lim.idx_q] = rng.uniform(lim.lower, lim.upper)
        yield q


class _LimitedProblem(_Problem):
    """The assembly problem with one more row per limited joint: how far it is beyond its
    range (less :data:`LIMIT_MARGIN`), 0 inside; so a closed point of it is within limits."""

    def __init__(self, clm: ClosedLoopModel) -> None:
        super().__init__(clm)
        self.limits = list(clm.joint_limits)
        self.columns = [
            next(j.idx_v for j in clm.model.joints[1:] if j.nq == 1 and j.idx_q == lim.idx_q)
            for lim in self.limits
        ]
        extra = np.array([1 / clm.size if lim.length else 1.0 for lim in self.limits])
        self.weights = np.concatenate([clm.constraint_weights, extra])

    def evaluate(self, q: NDArray[Any]) -> Any:
        r, jac = super().evaluate(q)
        rows = np.zeros(len(self.limits))
        band = np.zeros((len(self.limits), jac.shape[1]))
        values = wrapped_configuration(self.clm, q)
        for k, (lim, column) in enumerate(zip(self.limits, self.columns)):
            margin = LIMIT_MARGIN * (lim.upper - lim.lower)
            value = values[lim.idx_q]
            rows[k] = min(0.0, value - (lim.lower + margin)) + max(
                0.0, value - (lim.upper - margin)
            )
            band[k, column] = 1.0 if rows[k] != 0.0 else 0.0
        return np.concatenate([r, rows]), np.vstack([jac, band])


def accepts_inconsistent(result: Assembly, tolerance: float) -> bool:
    """The rule for loops that are inconsistent by construction: accepted where the
    least-squares residual is within ``tolerance``, or within :data:`INCONSISTENT_LIMIT`
    model sizes at a stationary point where the loop Jacobian is rank-deficient (the residual
    lies in over-constrained directions only: no joint motion can reduce it)."""
    if result.size <= tolerance:
        return True
    return result.status == "inconsistent" and result.size <= INCONSISTENT_LIMIT


def _move_anchors(clm, q):
    """Re-place each loop's second anchor where the first is at ``q`` (a residual that lies
    in over-constrained directions, left by rounding), so the model closes exactly there."""
    data = clm.model.createData()
    pin.forwardKinematics(clm.model, data, q)
    moved = []
    for cm in clm.constraint_models:
        if is_coupling(cm):  # a joint-space row: nothing to move
            moved.append(cm)
            continue
        world1 = data.oMi[cm.joint1_id] * cm.joint1_placement
        local = data.oMi[cm.joint2_id].inverse() * world1
        p2 = cm.joint2_placement
        placement2 = local if cm.residualSize() == 6 else pin.SE3(p2.rotation, local.translation)
        moved.append(
            _loop_like(
                cm, clm.model, (cm.joint1_id, cm.joint1_placement), (cm.joint2_id, placement2)
            )
        )
    clm._put(constraint_models=moved)


ROUNDING_BAND = 1e-4
"""Singular values of the unit-free loop Jacobian below this (relative), separated by a gap
of at least :data:`ROUNDING_GAP` from the next, are rounded-away zeros of over-constrained
loops (exact parallel axes written with 5 digits), not freedoms the loops remove."""
ROUNDING_GAP = 1e2


def _rounded_overconstraint(clm, warnings):
    """Raise the model's rank threshold into the gap above rounded-away zero singular values
    (see :data:`ROUNDING_BAND`), with a warning; nothing where there is none."""
    sv = np.linalg.svd(closure.unit_free_jacobian(clm, clm.q_home), compute_uv=False)
    if not sv.size or sv[0] <= 0:
        return
    rel = sv / sv[0]
    small = np.flatnonzero((rel <= ROUNDING_BAND) & (rel > closure.RANK_RCOND))
    if not small.size:
        return
    k = small[0]
    if k == 0 or rel[k - 1] < ROUNDING_GAP * rel[k]:
        return
    threshold = float(np.sqrt(rel[k - 1] * rel[k]))
    warnings.append(
        f"over-constrained loops written to limited precision: {len(small)} singular values "
        f"of the loop Jacobian ({rel[k]:.2g} relative and below) are taken as zero; poses "
        f"close to {max(clm.closure_tolerance, rel[k]):.2g} model sizes"
    )
    clm._put(
        rounding_band=float(rel[k]),
        rank_rcond=threshold,
        closure_tolerance=max(clm.closure_tolerance, min(INCONSISTENT_LIMIT, float(rel[k]))),
    )


def _zero_columns(clm):
    """Actuated joints whose column of ``J`` (platform twist per actuator rate) is zero at the
    home: they drive something that does not move the platform (a gripper)."""
    if clm.platform_frame is None or clm.n_actuated < 2:
        return ()
    try:
        ja = screw_free_at(clm, clm.q_home[None]).Ja[0]
    except (ClosureError, np.linalg.LinAlgError):
        return ()
    d = np.r_[np.full(3, 1 / clm.size), np.ones(3)]
    cols = np.where(np.array(clm.actuated_lengths), clm.size, 1.0)
    norms = np.linalg.norm(d[:, None] * ja * cols[None, :], axis=0)
    if not np.all(np.isfinite(norms)) or norms.max(initial=0.0) <= 0:
        return ()
    return tuple(a for a, n in zip(clm.actuated, norms) if n <= ZERO_COLUMN * norms.max())


def _held(task, names):
    """``task`` with the actuated joints ``names`` left out and held at home (locked)."""
    return replace(
        task,
        actuated=tuple(a for a in task.actuated if a not in names),
        locked=(*task.locked, *names),
    )


def _detached(clm, names):
    """The joints of ``names`` that reach the platform only through the ground (joint 0): the
    tree's edges to the universe removed, and each loop an edge between its two joints. Such a
    joint drives another, independent chain (a quadruped's other legs); a zero column of a
    connected joint is a dead point instead."""
    model = clm.model
    edges: dict[int, set[int]] = {j: set() for j in range(model.njoints)}
    for j in range(1, model.njoints):
        if model.parents[j] != 0:
            edges[j].add(model.parents[j])
            edges[model.parents[j]].add(j)
    for cm in clm.constraint_models:
        a, b = int(getattr(cm, "joint1_id", 0)), int(getattr(cm, "joint2_id", 0))
        if a and b:
            edges[a].add(b)
            edges[b].add(a)
    start = model.frames[clm.platform_frame].parentJoint
    seen, todo = {start}, [start]
    while todo:
        for k in edges[todo.pop()] - seen:
            seen.add(k)
            todo.append(k)
    if start == 0:
        return ()
    return tuple(n for n in names if model.getJointId(n) not in seen)


DEAD_POINT_STEP = 0.05
"""How far (rad, or model sizes for a prismatic actuator) the home is moved off a dead point of
a named actuator: the first of +step, -step, +2 step, -2 step where the loops close and the
actuator's column of ``J`` is no longer zero."""


def _off_dead_point(clm, builder, zero):
    """A start configuration of the input model (SI, full) off the dead point of the named
    actuators ``zero`` (:data:`DEAD_POINT_STEP`), or None where none closes."""
    unit = np.where(np.array(clm.actuated_lengths), clm.size, 1.0)
    mask = np.array([a in zero for a in clm.actuated], dtype=float)
    home = clm.q_home[clm.actuated_idx_q]
    for factor in (1.0, -1.0, 2.0, -2.0):
        target = home + factor * DEAD_POINT_STEP * unit * mask
        try:
            q = closure.close_by_continuation(clm, target, clm.q_home)
        except ClosureError:
            continue
        if _columns_at(clm, q, zero):
            return builder.full_configuration(q)
    return None


def _columns_at(clm, q, names):
    """True where every actuator of ``names`` moves the platform at ``q``."""
    try:
        ja = screw_free_at(clm, q[None]).Ja[0]
    except (ClosureError, np.linalg.LinAlgError):
        return False
    d = np.r_[np.full(3, 1 / clm.size), np.ones(3)]
    cols = np.where(np.array(clm.actuated_lengths), clm.size, 1.0)
    norms = np.linalg.norm(d[:, None] * ja * cols[None, :], axis=0)
    if not np.all(np.isfinite(norms)) or norms.max(initial=0.0) <= 0:
        return False
    floor = 1e3 * ZERO_COLUMN * norms.max()
    return all(n > floor for a, n in zip(clm.actuated, norms) if a in names)


def _dead_point_warning(zero, moved_now):
    names = ", ".join(zero)
    head = (
        f"the home configuration is a dead point of the actuated joints {names} (their "
        "columns of J are zero there: the home is singular for them)"
    )
    if moved_now:
        return (
            f"{head}: the home is moved {DEAD_POINT_STEP:g} rad (or model sizes) off it along "
            "them and assembled there; set home_q to choose the home"
        )
    return f"{head}, and still where the home was moved off it: set home_q off the dead point"


def _floating_root(model, warnings):
    """``[id]`` of the root's free joint: ``root_joint`` (Pinocchio's and the SDF reader's
    name), else of the free joints on the world the one carrying the most joints. A free
    joint that carries no joint (a floating platform closed by loops) is never the root."""
    free = [
        j
        for j in range(1, model.njoints)
        if model.parents[j] == 0
        and model.joints[j].shortname() == "JointModelFreeFlyer"
        and len(model.subtrees[j]) > 1
    ]
    if not free:
        warnings.append("fixed_base: the model has no floating root joint")
        return []
    named = [j for j in free if model.names[j] == "root_joint"]
    return named or [max(free, key=lambda j: (len(model.subtrees[j]), -j))]


def _check_tolerance(label, tolerance):
    if not (
        isinstance(tolerance, (int, float)) and np.isfinite(tolerance) and 0 < tolerance <= 1e-3
    ):
        raise ModelError(
            f"{label}: closure_tolerance {tolerance!r}: give a number in (0, 1e-3] (model sizes)"
        )


_UNIQUE = "#pm_dhj#"


def _reduced_model(model, visual, ids, q_full):
    """``pin.buildReducedModel`` of ``model`` (and ``visual``) with joints ``ids`` locked at
    ``q_full``. Pinocchio 4.1's reduction looks frames up by name and fails where a link and
    a joint share one (URDF allows it); renaming the joint's frame instead makes it fail now
    and then (it looks the joint frame up by the joint's name). The links' frames are made
    unique for the call and restored after."""
    work = pin.Model(model)
    names = [f.name for f in model.frames]
    duplicated = [  # the links: the reduction finds each joint's own frame by the joint's name
        k
        for k in range(model.nframes)
        if names.count(names[k]) > 1 and model.frames[k].type == pin.FrameType.BODY
    ]
    for k in duplicated:  # a fresh Frame per assignment: no reference into the container
        frame = pin.Frame(model.frames[k])
        frame.name = f"{names[k]}{_UNIQUE}{k}"
        work.frames[k] = frame
    reduced = pin.buildReducedModel(work, list(ids), np.array(q_full, dtype=float))
    for k in range(reduced.nframes):
        if _UNIQUE in reduced.frames[k].name:
            frame = pin.Frame(reduced.frames[k])
            frame.name = frame.name.split(_UNIQUE)[0]
            reduced.frames[k] = frame
    return reduced, _reduced_geometry(model, reduced, visual, q_full)


def _reduced_geometry(full, reduced, visual, q_full):
    """``visual`` re-attached to the joints of ``reduced`` (same world placements at
    ``q_full``), or None."""
    if visual is None:
        return None
    data, rdata = full.createData(), reduced.createData()
    pin.forwardKinematics(full, data, q_full)
    pin.forwardKinematics(reduced, rdata, _reduced_configuration(full, reduced, q_full))
    out = visual.copy()
    for obj in out.geometryObjects:
        world = data.oMi[obj.parentJoint] * obj.placement
        joint = _kept_ancestor(full, reduced, obj.parentJoint)
        obj.parentJoint = joint
        obj.parentFrame = 0
        obj.placement = rdata.oMi[joint].inverse() * world
    return out


def _reduced_configuration(full, reduced, q_full):
    q = pin.neutral(reduced)
    for j in range(1, reduced.njoints):
        src = full.joints[full.getJointId(reduced.names[j])]
        dst = reduced.joints[j]
        q[dst.idx_q : dst.idx_q + dst.nq] = q_full[src.idx_q : src.idx_q + src.nq]
    return q


def _kept_ancestor(full, reduced, joint_id):
    """The reduced model's joint that carries what joint ``joint_id`` of the full model did."""
    while joint_id > 0 and not reduced.existJointName(full.names[joint_id]):
        joint_id = full.parents[joint_id]
    return reduced.getJointId(full.names[joint_id]) if joint_id > 0 else 0


def _reattached(label, full, reduced, cms, q_full, q_red, warnings):
    """The loops of ``full`` on the joints of ``reduced`` (same world placements at the
    reference); a loop whose two sides end on one body is now rigid: dropped if closed there."""
    data, rdata = full.createData(), reduced.createData()
    pin.forwardKinematics(full, data, q_full)
    pin.forwardKinematics(reduced, rdata, q_red)
    out = []
    for k, cm in enumerate(cms):
        name = _loop_name(cm, k)
        if is_coupling(cm):
            held = [n for n in cm.joint_names if not reduced.existJointName(n)]
            if held:
                warnings.append(
                    f"coupling {name} involves the locked joint {held[0]}: left out (the "
                    "lock holds the joint)"
                )
            else:
                out.append(cm.on(reduced))
            continue
        sides = []
        for joint, placement in (
            (cm.joint1_id, cm.joint1_placement),
            (cm.joint2_id, cm.joint2_placement),
        ):
            world = data.oMi[joint] * placement
            new = _kept_ancestor(full, reduced, joint)
            sides.append((new, rdata.oMi[new].inverse() * world))
        if sides[0][0] == sides[1][0]:
            gap = np.linalg.norm((sides[0][1].inverse() * sides[1][1]).translation)
            warnings.append(
                f"loop {name} is rigid with the locked joints held (gap {gap:.3g} m): dropped"
            )
            continue
        out.append(_loop_like(cm, reduced, sides[0], sides[1], name))
    return out


def _scaled(model, cms, q, s):
    """Copies of the model, its loops and ``q`` with every length times ``s``."""
    model = pin.Model(model)
    q = np.array(q, dtype=float)
    if s != 1.0:
        _scale_model(model, s)
        q[length_q_mask(model)] *= s
    lengths = length_q_mask(model)

    def scale_of(joint_id):
        return s if lengths[model.joints[joint_id].idx_q] else 1.0

    out = [
        cm.on(model, scale_of(cm.joint1_id), scale_of(cm.joint2_id))
        if is_coupling(cm)
        else _loop_like(
            cm,
            model,
            (cm.joint1_id, _scaled_placement(cm.joint1_placement, s)),
            (cm.joint2_id, _scaled_placement(cm.joint2_placement, s)),
            _loop_name(cm, k),
        )
        for k, cm in enumerate(cms)
    ]
    return model, out, q


def _scaled_placement(placement, s):
    return pin.SE3(placement.rotation, placement.translation * s)


def _loop_name(cm, k):
    """A loop's name: its constraint model's, else ``loop_<k+1>``."""
    return cm.name or f"loop_{k + 1}"


def _loop_like(cm, model, side1, side2, name=None):
    """A constraint model of ``cm``'s kind on ``model`` between ``side1`` and ``side2``
    (``(joint id, placement)`` each), named ``name`` (default ``cm``'s)."""
    new = type(cm)(model, *side1, *side2)
    new.name = cm.name if name is None else name
    return new


def _scale_model(model, s):
    for i in range(model.njoints):
        model.jointPlacements[i] = _scaled_placement(model.jointPlacements[i], s)
        inertia = model.inertias[i]
        model.inertias[i] = pin.Inertia(inertia.mass, inertia.lever * s, inertia.inertia * s**2)
    for i in range(model.nframes):
        frame = model.frames[i]
        frame.placement = _scaled_placement(frame.placement, s)
        model.frames[i] = frame
    mask = length_q_mask(model)
    lower, upper = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    # a free joint's "no limit" is +-max float: it stays so (scaled, it would overflow to inf)
    for bound in (lower, upper):
        scaled = mask & (np.abs(bound) < 1e300)
        bound[scaled] *= s
    model.lowerPositionLimit, model.upperPositionLimit = lower, upper


def _loop(label, model, cm, k):
    name = _loop_name(cm, k)
    if cm.joint1_id == cm.joint2_id:
        raise ModelError(
            f"{label}: loop {name!r} joins two frames on the same body; it closes nothing"
        )
    kind = (
        "coupling"
        if is_coupling(cm)
        else {3: "spherical", REVOLUTE_ROWS: "revolute"}.get(cm.residualSize(), "rigid")
    )
    bodies = tuple(_body_of(model, j) for j in (cm.joint1_id, cm.joint2_id))
    return Loop(name, kind, bodies, (cm.joint1_id, cm.joint2_id))


NAMES_SHOWN = 12
"""Names a message lists before it says how many more there are."""


def _name_list(names, shown=NAMES_SHOWN):
    """``a, b, c`` of the first ``shown`` names, then ``... and N more`` (never cut silently)."""
    names = list(names)
    more = len(names) - shown
    return ", ".join(names[:shown]) + (f", ... and {more} more" if more > 0 else "")


def _body_of(model, joint_id):
    """The name of the body a joint carries (its first BODY frame), for messages."""
    if joint_id == 0:
        return "world"
    for frame in model.frames:
        if frame.parentJoint == joint_id and frame.type == pin.FrameType.BODY:
            return frame.name
    return model.names[joint_id]


def _actuated(label, model, names):
    if not names:
        raise ModelError(f"{label}: declares no actuated joint")
    q_idx, v_idx = [], []
    for joint_name in names:
        if not model.existJointName(joint_name):
            raise ModelError(
                f"{label}: actuated joint {joint_name!r} does not exist (joints: "
                f"{_name_list(model.names[1:])})"
            )
        joint = model.joints[model.getJointId(joint_name)]
        if joint.nv != 1:
            raise ModelError(
                f"{label}: actuated joint {joint_name!r} has {joint.nv} DoF; only 1-DoF actuators"
            )
        q_idx.append(joint.idx_q)
        v_idx.append(joint.idx_v)
    if len(set(names)) != len(names):
        raise ModelError(f"{label}: an actuated joint is listed twice ({', '.join(names)})")
    return np.array(q_idx, dtype=int), np.array(v_idx, dtype=int)


def _joint_limits(model, limited):
    """:class:`JointLimit` of the named 1-DoF joints still in the model (Pinocchio's bounds,
    already in the model's unit)."""
    mask = length_q_mask(model)
    out = []
    for joint_name in limited:
        if not model.existJointName(joint_name):
            continue
        joint = model.joints[model.getJointId(joint_name)]
        if joint.nq != 1:
            continue
        idx = joint.idx_q
        lower, upper = model.lowerPositionLimit[idx], model.upperPositionLimit[idx]
        if np.isfinite(lower) and np.isfinite(upper) and lower <= upper:
            out.append(JointLimit(joint_name, idx, float(lower), float(upper), bool(mask[idx])))
    return out


def _place_platform(clm, q, pose):
    """Set the platform's floating joint (if it has one) from a pose; other trees are left as is."""
    joint_id = clm.model.frames[clm.platform_frame].parentJoint
    joint = clm.model.joints[joint_id]
    if joint.shortname() != "JointModelFreeFlyer":
        return
    target = pin.SE3(euler_xyz_to_matrix(*pose[3:]), pose[:3])
    # oMf = jointPlacement * M(q) * framePlacement, solved for the joint's own motion M(q).
    motion = (
        clm.model.jointPlacements[joint_id].inverse()
        * target
        * clm.model.frames[clm.platform_frame].placement.inverse()
    )
    q[joint.idx_q : joint.idx_q + 7] = pin.SE3ToXYZQUAT(motion)


def mobility(clm: ClosedLoopModel, q: NDArray[Any]) -> int:
    """``nv - rank(J_c)`` of the unit-free loop-constraint Jacobian at ``q`` (the same in every
    length unit)."""
    return clm.model.nv - closure.rank(closure.unit_free_jacobian(clm, q), clm.rank_rcond)


def check_task_mobility(path: str, clm: ClosedLoopModel) -> None:
    """The declared motion against the loops at home, by the ranks the evaluation uses: the
    platform's freedoms (rank of the permitted twists ``J_p N``), the motion's independent
    components able to parametrize them, the actuators controlling them, and (screw layer)
    the span of the limbs' constraint wrenches. Each failure is one ModelError with numbers."""
    fr, motion = clm.loop_freedoms, clm.motion
    where = f"{path}: at the home configuration"
    if fr.platform != motion.dof:
        raise ModelError(
            f"{path}: mobility at the home configuration is {clm.mobility} (the platform "
            f"{clm.platform!r} has {fr.platform} DoF, {fr.idle} idle) but the declared motion "
            f"{motion.name} has {motion.dof}{_suggest(fr)}"
        )
    independent = fr.twists[list(motion.independent)]
    if closure.rank(independent, clm.rank_rcond) < motion.dof:
        raise ModelError(
            f"{where} the platform's permitted twists have no independent "
            f"{motion.name} components (rank {closure.rank(independent)} of {motion.dof}): "
            f"the limbs do not allow this motion{_suggest(fr)}"
        )
    check_joint_control(clm)
    if clm.limbs is not None:
        screw_reference(clm)  # the limbs' constraint wrench span: ModelError if its rank differs


def check_joint_control(clm: ClosedLoopModel) -> None:
    """The actuators control every freedom that moves the platform or an actuator (at home or
    close to it); else a ModelError with the counts."""
    fr = clm.loop_freedoms
    if fr.moving != fr.actuated and not _controlled_nearby(clm):
        raise ModelError(
            f"{clm.source}: the actuated joints ({', '.join(clm.actuated)}) do not control the "
            f"motion: with them locked {fr.moving - fr.actuated} DoF still move, at the home "
            f"configuration and near it (rank of the actuator rates {fr.actuated}, platform "
            f"{fr.platform}); lock the joints that must not move (locked:)"
        )


def _controlled_nearby(clm):
    """True if the actuators control the motion at a closed configuration near home (a home at
    a type II singularity, like the 2PUS-2PRS's, must not fail the check)."""
    for q in perturbed_configurations(clm):
        moving, actuated = control_ranks(clm, q)
        if moving == actuated:
            return True
    return False


def _suggest(fr):
    """``" (the twists suggest TxTyRz)"``: the motion type of the best-pivoted components."""
    if not fr.platform:
        return ""
    import scipy.linalg  # heavy (0.25 s): only for this error's suggestion

    pivots = scipy.linalg.qr(fr.twists.T, pivoting=True)[2][: fr.platform]
    name = "".join(("T" if k < 3 else "R") + "xyz"[k % 3] for k in sorted(pivots))
    return f" (the permitted twists suggest {name})"


# --- the public entry point --------------------------------------------------------------------


def _points(label, platform, points):
    """``points`` (name -> xyz in the platform frame, or name -> (frame, xyz)) as PointSpecs."""
    out = []
    for point_name, value in dict(points or {}).items():
        frame = platform
        if isinstance(value, (tuple, list)) and len(value) == 2 and isinstance(value[0], str):
            frame, value = value
        try:
            xyz = tuple(float(v) for v in value)
        except (TypeError, ValueError):
            xyz = ()
        if len(xyz) != 3 or not np.all(np.isfinite(xyz)) or np.max(np.abs(xyz)) > MAX_SI:
            raise InputError(
                f"points[{point_name!r}]: {value!r} is not three finite SI coordinates",
                param="points",
            )
        out.append(PointSpec(str(point_name), str(frame), xyz))
    return tuple(out)


def _home(label, model, home):
    """``home`` -> (home pose or None, start configuration or None)."""
    if home is None:
        return None, None
    if isinstance(home, Mapping):
        unknown = set(home) - set(POSE_COORDS)
        if unknown:
            raise InputError(
                f"home: unknown coordinates {sorted(map(str, unknown))}; use "
                f"{', '.join(POSE_COORDS)}, or give a configuration of nq values",
                param="home",
            )
        return tuple(float(home.get(c, 0.0)) for c in POSE_COORDS), None
    values = np.asarray(home, dtype=float).ravel()
    if not np.all(np.isfinite(values)):
        raise InputError(f"home: {values.tolist()} is not finite", param="home")
    if values.size == 6:
        return tuple(values), None
    if values.size == model.nq:
        return None, values
    raise InputError(
        f"home: {values.size} values; give a pose x..rz (6) or a configuration of nq = {model.nq}",
        param="home",
    )


def from_pinocchio(
    model: pin.Model,
    constraint_models: Sequence,
    *,
    actuated: Sequence[str],
    platform: Optional[str],
    points: Optional[Mapping[str, Union[Sequence[float], tuple]]],
    motion: Optional[str] = None,
    selection: Optional[str] = None,
    home: Optional[Union[Mapping[str, float], Sequence[float]]] = None,
    locked: Optional[Sequence[str]] = None,
    length_unit: str = "m",
    name: Optional[str] = None,
    fixed_base: bool = False,
    home_q: Optional[Mapping[str, float]] = None,
    closure_tolerance: float = DEFAULT_CLOSURE_TOLERANCE,
    loop_masks: Optional[Mapping[str, Sequence[bool]]] = None,
) -> ClosedLoopModel:
    """The engine of a Pinocchio model with loop constraints (the entry point of every reader).

    Parameters
    ----------
    model : pin.Model
        The kinematic tree, SI (m). It is not modified: the engine works on a copy.
    constraint_models : sequence of pin.PointAnchorConstraintModel / FrameAnchorConstraintModel
        Pinocchio 4.1 loop constraints, as ``pin.buildModelAndConstraintsFromMJCF`` returns
        them (SI placements). Their ``name`` names the loop in messages.
    actuated : sequence of str
        Actuated joint names (1-DoF joints).
    platform : str or None
        Link or frame of the platform; None builds a model that is only inspected.
    points : mapping
        Point name -> xyz in the platform frame, SI (or -> ``(frame, xyz)``).
    motion : str, optional
        Motion type, e.g. ``"TyTzRxRy"``; ``"joints"`` or None: query by joint values only.
    selection : str, optional
        Default extended selection, e.g. ``"y@(1,3); z@1; z@2; z@3"``.
    home : mapping or sequence, optional
        Home pose (``{"z": 0.15}`` or 6 values ``x..rz``, SI) or a configuration of ``nq``
        values (the start of the assembly).
    locked : sequence of str, optional
        Joints held at their home values.
    length_unit : {"m", "mm"}
        Unit of every length of the engine (inputs and outputs).
    name : str, optional
        Model name for messages (default ``model.name``).
    fixed_base : bool
        Remove the root's free joint.
    home_q : mapping, optional
        Joint name -> value: the assembly's starting guess (and locked joints' values).
    closure_tolerance : float
        Loop closure tolerance in model sizes (default 1e-10).
    loop_masks : mapping, optional
        Loop name -> 6 booleans over a frame loop's rows (``v_x v_y v_z w_x w_y w_z`` in its
        anchor frames): which it constrains. Pinocchio 4.1's ``FrameAnchorConstraintModel``
        has no mask; the one a revolute pin needs (all but one rotation, e.g.
        ``[1, 1, 1, 1, 1, 0]``: free about the anchors' z) makes the loop a
        :class:`~pm_dhj.kinematics.revolute_loop.RevoluteAnchorConstraintModel` (5 rows);
        ``[1, 1, 1, 0, 0, 0]`` a point loop. (A ``RevoluteAnchorConstraintModel`` may also be
        given among ``constraint_models`` directly.)

    Returns
    -------
    ClosedLoopModel

    Raises
    ------
    ModelError
        For anything unusable, in one line naming the joint, frame or loop and the number.
    """
    if not isinstance(model, pin.Model):
        raise InputError(f"model: a pin.Model is needed, got {type(model).__name__}", param="model")
    label = name or model.name or "model"
    platform = pinocchio_args.frame_name("platform", platform)
    fixed_base = pinocchio_args.flag("fixed_base", fixed_base)
    constraint_models = pinocchio_args.constraint_list(model, constraint_models)
    size = pinocchio_args.check_placements(model)
    try:
        pose, q_start = _home(label, model, home)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"home: {home!r:.80} is not numbers ({exc})", param="home") from None
    pinocchio_args.check_home_pose(pose, size)
    if q_start is not None:
        pinocchio_args.check_configuration("home", model, q_start, size, length_q_mask(model))
    task = Task(
        actuated=pinocchio_args.names("actuated", actuated),
        platform=platform,
        points=_points(label, platform, pinocchio_args.points_mapping(points)),
        motion=motion,
        selection=selection,
        home_pose=pose,
        home_q=pinocchio_args.home_q_mapping(model, home_q, size, length_q_mask(model)),
        locked=pinocchio_args.names("locked", locked),
        fixed_base=bool(fixed_base),
        closure_tolerance=closure_tolerance,
    )
    if loop_masks:
        constraint_models = masked_loops(model, constraint_models, loop_masks)
    return build_engine(model, constraint_models, task, Origin(q_start=q_start), length_unit, name)


def masked_loops(model: Model, constraint_models: Sequence, masks: Mapping) -> list[Any]:
    """``constraint_models`` with the frame loops named in ``masks`` (name -> 6 booleans)
    replaced by the constraint of that mask: a revolute pin (one rotation row dropped) or a
    point (the three rotation rows dropped). An InputError names ``loop_masks`` otherwise."""
    loops = list(constraint_models)
    names = [getattr(cm, "name", "") or f"loop_{k + 1}" for k, cm in enumerate(loops)]
    for name, mask in dict(masks).items():
        if name not in names:
            raise InputError(
                f"loop_masks: {name!r} is no loop (loops: {_name_list(names)})", param="loop_masks"
            )
        k = names.index(name)
        cm = loops[k]
        try:
            keep = [bool(v) for v in mask]
        except TypeError:
            keep = []
        if type(cm).__name__ != "FrameAnchorConstraintModel" or len(keep) != 6:
            raise InputError(
                f"loop_masks[{name!r}]: a mask is 6 booleans over a frame loop's rows "
                f"(v_x v_y v_z w_x w_y w_z); got {mask!r} for a {type(cm).__name__}",
                param="loop_masks",
            )
        dropped = [r for r in range(6) if not keep[r]]
        if not dropped:
            continue
        if dropped == [3, 4, 5]:
            new = pin.PointAnchorConstraintModel(
                model, cm.joint1_id, cm.joint1_placement, cm.joint2_id, cm.joint2_placement
            )
            new.name = cm.name or name
        elif len(dropped) == 1 and dropped[0] >= 3:
            new = revolute_from_frame(model, cm, dropped[0] - 3)
            new.name = cm.name or name
        else:
            raise InputError(
                f"loop_masks[{name!r}] = {keep}: the masks a loop can have keep the point "
                "(v rows) and all rotations (a weld), two of them (a revolute pin about the "
                "third) or none (a point)",
                param="loop_masks",
            )
        loops[k] = new
    return loops


def build_engine(
    model: Model,
    constraint_models: Any,
    task: Task,
    origin: Origin,
    length_unit: str = "m",
    name: Optional[str] = None,
) -> ClosedLoopModel:
    """The readers' way in: :class:`ClosedLoopModel` of a model, loops, :class:`Task` and
    :class:`Origin` (what :func:`from_pinocchio` builds from its arguments)."""
    return ClosedLoopModel(
        model, constraint_models, task, length_unit=length_unit, name=name, origin=origin
    )


__all__ = [
    "ClosedLoopModel",
    "DEFAULT_CLOSURE_TOLERANCE",
    "INCONSISTENT_LIMIT",
    "Loop",
    "Origin",
    "Task",
    "accepts_inconsistent",
    "build_engine",
    "check_task_mobility",
    "frame_id_of",
    "from_pinocchio",
    "length_q_mask",
    "mobility",
]
