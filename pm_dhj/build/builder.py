"""Build stage, the steps: a Pinocchio model, its loops and a task -> a :class:`Mechanism`.

Every reader (closed-loop URDF, Gepetto URDF + YAML, xacro, MJCF, SDF) builds only a
``pin.Model``, Pinocchio 4.1 constraint models and a :class:`~pm_dhj.mechanism.task.Task`,
and hands them here (:func:`build_engine`); a new format is one more reader. The mechanism is
built whole, in this order, each step making a new record (:func:`dataclasses.replace`),
never writing onto one:

1. the ``locked`` joints (and, with ``fixed_base``, the root's free joint) are fixed at their
   home values and a copy of the model and of the loops is rescaled to ``length_unit``
   (:mod:`pm_dhj.build.surgery`);
2. the task is resolved: actuated joints, platform frame, motion, points, limbs;
3. the home is assembled from the start configuration (:mod:`pm_dhj.build.home`);
4. actuators whose column of ``J`` is zero at the home are left out, or the home is moved off
   their dead point, and the build starts again (:mod:`pm_dhj.build.dead_point`);
5. the mobility is checked against the declared motion (:mod:`pm_dhj.build.mobility`).
"""

from __future__ import annotations

from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import Optional, Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.build import dead_point, surgery
from pm_dhj.build.home import assemble_home
from pm_dhj.build.inputs import BuildInputs
from pm_dhj.build.mobility import check_task, checked_joint_selection, mobility
from pm_dhj.build.names import body_of, frame_id_of, name_list
from pm_dhj.core.conventions import MotionType
from pm_dhj.core.errors import InputError, ModelError
from pm_dhj.core.units import length_scale
from pm_dhj.engines.generic import ClosedLoopModel
from pm_dhj.kinematics.joint_values import is_unbounded, set_joint_value, wrapped_configuration
from pm_dhj.kinematics.limbs import decompose
from pm_dhj.kinematics.limits import resolve_cones
from pm_dhj.kinematics.revolute_loop import REVOLUTE_ROWS
from pm_dhj.mechanism.coupling import is_coupling
from pm_dhj.mechanism.parts import JointLimit
from pm_dhj.mechanism.record import RANK_RCOND, Mechanism, length_q_mask
from pm_dhj.mechanism.task import Loop, Origin, Task

JOINT_MOTION = "joints"
"""``motion: joints``: a platform whose motion is no set of pose coordinates."""
ATTEMPTS = 3
"""Builds at most: the first, then one per change of the actuators or of the start."""


def build_engine(
    model: pin.Model,
    constraint_models: Sequence[object],
    task: Task,
    origin: Origin,
    length_unit: str = "m",
    name: Optional[str] = None,
) -> ClosedLoopModel:
    """The readers' way in: the generic engine of a model, loops, task and origin.

    Parameters
    ----------
    model : pin.Model
        The kinematic tree, SI (not modified).
    constraint_models : sequence
        Pinocchio 4.1 loop constraints (SI placements) and joint couplings.
    task : Task
    origin : Origin
    length_unit : {"m", "mm"}
    name : str, optional

    Returns
    -------
    ClosedLoopModel
        The engine wrapping :func:`build_mechanism`'s record.
    """
    return ClosedLoopModel(
        build_mechanism(model, constraint_models, task, origin, length_unit, name)
    )


def rebuild(inputs: BuildInputs, unit: str) -> ClosedLoopModel:
    """The engine of ``inputs`` in ``unit`` (the recipe of an engine no reader can reload)."""
    return build_engine(
        inputs.model, inputs.constraint_models(), inputs.task, inputs.origin, unit, inputs.name
    )


def build_mechanism(
    model: pin.Model,
    constraint_models: Sequence[object],
    task: Optional[Task] = None,
    origin: Optional[Origin] = None,
    length_unit: str = "m",
    name: Optional[str] = None,
) -> Mechanism:
    """The :class:`Mechanism` of a model, loops, task and origin (the module's steps)."""
    task, origin = task or Task(), origin or Origin()
    warnings: list[str] = list(origin.warnings)
    left: tuple[str, ...] = ()
    build_task, build_origin, moved = task, origin, False
    for _ in range(ATTEMPTS):
        steps = _Steps(model, list(constraint_models), build_task, length_unit, name, build_origin)
        mech = steps.run(warnings)
        recipe = origin.reload or partial(
            rebuild, BuildInputs.of(model, constraint_models, task, origin, name)
        )
        mech = replace(
            mech,
            warnings=tuple(dict.fromkeys(warnings)),
            task=task,
            left_out=left,
            recipe=recipe,
        )
        check_task(mech)  # on the record returned, so what it derives is kept
        zero = dead_point.zero_columns(mech)
        if not zero:
            break
        detached = dead_point.detached(mech, zero)
        if detached:  # another leg of the robot: it cannot move the platform, named or not
            left += detached
            warnings.append(
                f"actuated joints {', '.join(detached)} are not connected to the platform "
                f"{mech.platform!r} but through the ground (another leg of the robot): "
                "left out and held at home"
            )
            task = build_task = dead_point.held(task, detached)
            continue
        if not task.inferred:  # a named actuator is never dropped (issue 29, item 12)
            start = None if moved else dead_point.off_dead_point(mech, zero, steps.full)
            if start is None and not moved:
                raise ModelError(
                    f"{mech.source}: actuated joints {', '.join(zero)} do not move the "
                    f"platform {mech.platform!r} at the home configuration nor "
                    f"{dead_point.DEAD_POINT_STEP:g} rad (or model sizes) off it (their columns "
                    "of J are zero: they drive something else, a gripper?); leave them out of "
                    "'actuated' and lock them (locked:), or set home_q off a dead point"
                )
            warnings.append(dead_point.dead_point_warning(zero, start is not None))
            mech = replace(mech, warnings=tuple(dict.fromkeys(warnings)))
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
        task = build_task = dead_point.held(task, zero)
    if mech.motion is None and mech.platform is not None:
        mech = checked_joint_selection(mech)  # once the actuators left out are out
    return mech


class _Steps:
    """One build of the steps 1-3 and 5 (module docstring) from fixed inputs."""

    def __init__(
        self,
        model: pin.Model,
        cms: list[object],
        task: Task,
        length_unit: str,
        name: Optional[str],
        origin: Origin,
    ) -> None:
        self.task, self.origin = task, origin
        self.model_in, self.cms_in, self.unit = model, cms, length_unit
        self.label = (
            str(origin.path) if origin.path is not None else (name or model.name or "model")
        )
        self.name = name or model.name or (Path(origin.path).stem if origin.path else "model")
        self.scale = length_scale(length_unit)
        self.q_full = np.zeros(model.nq)
        self.reduced = model

    def run(self, warnings: list[str]) -> Mechanism:
        """The mechanism of these inputs; the warnings go to ``warnings``."""
        task, label, scale = self.task, self.label, self.scale
        check_tolerance(label, task.closure_tolerance)
        q_start = self._start_configuration()
        self.q_full = q_start.copy()
        ids = surgery.lock_ids(label, self.model_in, task, warnings)
        model, cms, visual, q_start = surgery.reduce(
            label, self.model_in, self.cms_in, self.origin.visual_model, ids, q_start, warnings
        )
        model, cms, q_start = surgery.scaled(model, cms, q_start, scale)
        self.reduced = model
        loops = [_loop(label, model, cm, k) for k, cm in enumerate(cms)]
        if not loops:
            raise ModelError(f"{label}: declares no loop closure")
        act_q, act_v = _actuated(label, model, task.actuated)
        mech = Mechanism(
            model=model,
            constraint_models=tuple(cms),
            name=self.name,
            path=self.origin.path,
            origin=self.origin,
            task=task,
            length_unit=self.unit,
            visual_model=visual,
            actuated=tuple(task.actuated),
            actuated_idx_q=act_q,
            actuated_idx_v=act_v,
            loops=tuple(loops),
            xacro_args=self.origin.xacro_args,
            closure_tolerance=task.closure_tolerance,
            rank_rcond=RANK_RCOND,
            default_selection=task.selection,
            joint_limits=tuple(_joint_limits(model, self.origin.limited)),
        )
        mech = self._describe_task(mech)
        home_pose = None
        if task.home_pose is not None and mech.platform is not None:
            home_pose = np.array(task.home_pose, dtype=float)
            home_pose[:3] *= scale
        mech = assemble_home(mech, q_start, home_pose, label, warnings)
        mech = replace(mech, cones=tuple(resolve_cones(label, model, task.cones, frame_id_of)))
        mech = replace(mech, q_home=wrapped_configuration(mech, mech.q_home))
        return replace(mech, mobility=mobility(mech, mech.q_home))

    def full(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """``q`` of the built (reduced, scaled) model as a configuration of the input model
        (SI), the locked joints at the values they are held at."""
        return surgery.full_configuration(self.model_in, self.reduced, self.q_full, q, self.scale)

    def _start_configuration(self) -> NDArray[np.float64]:
        """The start of the assembly: the origin's (else neutral), with ``home_q`` set."""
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

    def _describe_task(self, mech: Mechanism) -> Mechanism:
        """``mech`` with the task resolved: platform frame, motion, points and limbs."""
        task, label = self.task, self.label
        mech = replace(mech, platform=task.platform, limbs=(), limb_note=None)
        if task.platform is None:
            return mech
        mech = replace(
            mech, platform_frame=frame_id_of(label, mech.model, task.platform, "the platform")
        )
        motion = None if task.motion in (None, "", JOINT_MOTION) else task.motion
        if motion is not None:
            try:
                parsed = MotionType.parse(motion)
            except InputError as exc:
                raise ModelError(f"{label}: motion: {exc}") from None
            if parsed.dof > mech.n_actuated:
                raise ModelError(
                    f"{label}: motion {parsed.name} has {parsed.dof} DoF but only "
                    f"{mech.n_actuated} joints are actuated"
                )
            mech = replace(mech, motion=parsed)
        if not task.points:
            raise ModelError(f"{label}: declares no platform points for V_p")
        mech = replace(
            mech,
            point_names=tuple(p.name for p in task.points),
            point_frames=tuple(
                frame_id_of(label, mech.model, p.frame, f"point {p.name!r}") for p in task.points
            ),
            point_offsets=np.array([p.xyz for p in task.points], dtype=float) * self.scale,
        )
        couplings = [getattr(cm, "name", "") for cm in mech.constraint_models if is_coupling(cm)]
        if mech.motion is not None and couplings:  # a joint-space row joins limbs: screw-free
            return replace(mech, limbs=None, limb_note=f"joint couplings ({', '.join(couplings)})")
        if mech.motion is not None:
            limbs, note = decompose(mech)
            return replace(mech, limbs=limbs, limb_note=note)
        return replace(mech, limbs=None, limb_note="motion: joints (queried by joint values)")


def check_tolerance(label: str, tolerance: float) -> None:
    """A ModelError unless ``tolerance`` is a number in (0, 1e-3] (model sizes)."""
    if not (
        isinstance(tolerance, (int, float)) and np.isfinite(tolerance) and 0 < tolerance <= 1e-3
    ):
        raise ModelError(
            f"{label}: closure_tolerance {tolerance!r}: give a number in (0, 1e-3] (model sizes)"
        )


def _loop(label: str, model: pin.Model, cm: object, k: int) -> Loop:
    """The :class:`Loop` description of constraint model ``cm`` (the ``k``-th)."""
    name = surgery.loop_name(cm, k)
    j1, j2 = cm.joint1_id, cm.joint2_id  # type: ignore[attr-defined]
    if j1 == j2:
        raise ModelError(
            f"{label}: loop {name!r} joins two frames on the same body; it closes nothing"
        )
    kind = (
        "coupling"
        if is_coupling(cm)
        else {3: "spherical", REVOLUTE_ROWS: "revolute"}.get(cm.residualSize(), "rigid")  # type: ignore[attr-defined]
    )
    bodies = tuple(body_of(model, j) for j in (j1, j2))
    return Loop(name, kind, bodies, (j1, j2))


def _actuated(
    label: str, model: pin.Model, names: Sequence[str]
) -> tuple[NDArray[np.int_], NDArray[np.int_]]:
    """The q and v indices of the actuated joints ``names``; a ModelError names a bad one."""
    if not names:
        raise ModelError(f"{label}: declares no actuated joint")
    q_idx, v_idx = [], []
    for joint_name in names:
        if not model.existJointName(joint_name):
            raise ModelError(
                f"{label}: actuated joint {joint_name!r} does not exist (joints: "
                f"{name_list(model.names[1:])})"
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


def _joint_limits(model: pin.Model, limited: Sequence[str]) -> list[JointLimit]:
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


__all__ = ["JOINT_MOTION", "build_engine", "build_mechanism", "check_tolerance", "rebuild"]
