"""Build stage, the public face: :func:`from_pinocchio`, the engine of a Pinocchio model.

A Pinocchio model, its loop constraints and a :class:`~pm_dhj.mechanism.task.Task` become a
generic engine (:class:`~pm_dhj.engines.generic.ClosedLoopModel`, which wraps the frozen
:class:`~pm_dhj.mechanism.Mechanism` the builder makes, :mod:`pm_dhj.build.builder`). This
module keeps the names callers import from it: the builder's steps live in
:mod:`~pm_dhj.build.builder`, the model surgery in :mod:`~pm_dhj.build.surgery`, the home
policy in :mod:`~pm_dhj.build.home`, the dead points in :mod:`~pm_dhj.build.dead_point`, the
mobility checks in :mod:`~pm_dhj.build.mobility`, the argument checks in
:mod:`~pm_dhj.build.pinocchio_args` and the rebuild recipe in :mod:`~pm_dhj.build.inputs`.
"""

from __future__ import annotations

from typing import Any, Mapping, Optional, Sequence, Union

import pinocchio as pin

from pm_dhj.build import pinocchio_args
from pm_dhj.build.builder import JOINT_MOTION, build_engine, build_mechanism
from pm_dhj.build.dead_point import DEAD_POINT_STEP, ZERO_COLUMN
from pm_dhj.build.home import (
    INCONSISTENT_LIMIT,
    ROUNDING_BAND,
    accepts_inconsistent,
    joints_outside_limits,
)
from pm_dhj.build.mobility import check_joint_control, check_task_mobility, mobility
from pm_dhj.build.names import frame_id_of
from pm_dhj.build.pinocchio_args import PinocchioLoop, masked_loops
from pm_dhj.core.errors import InputError
from pm_dhj.engines.generic import ClosedLoopModel
from pm_dhj.mechanism.record import length_q_mask
from pm_dhj.mechanism.task import DEFAULT_CLOSURE_TOLERANCE, Loop, Origin, Task


class _Missing:
    """The default of a keyword that must be given where no ``task`` is."""

    def __repr__(self) -> str:
        return "<missing>"


_MISSING: Any = _Missing()
_REQUIRED = ("actuated", "platform", "points")


def from_pinocchio(
    model: pin.Model,
    constraint_models: Sequence[PinocchioLoop],
    task: Optional[Task] = None,
    *,
    actuated: Sequence[str] = _MISSING,
    platform: Optional[str] = _MISSING,
    points: Optional[Mapping[str, Union[Sequence[float], tuple]]] = _MISSING,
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
    task : Task, optional
        The one description of the task (:class:`pm_dhj.mechanism.task.Task`, SI). Without
        it, the keywords below (``actuated``, ``platform`` and ``points`` required) build
        one; with it, none of them may be given (``length_unit``, ``name`` and
        ``loop_masks`` may).
    actuated : sequence of str
        (Without ``task``.) Actuated joint names (1-DoF joints).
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
    keywords = {
        "actuated": actuated,
        "platform": platform,
        "points": points,
        "motion": motion,
        "selection": selection,
        "home": home,
        "locked": locked,
        "fixed_base": fixed_base,
        "home_q": home_q,
        "closure_tolerance": closure_tolerance,
    }
    if task is None:  # the compatibility layer: the keywords make the Task
        missing = [k for k in _REQUIRED if keywords[k] is _MISSING]
        if missing:
            raise TypeError(
                "from_pinocchio() missing required keyword-only argument"
                f"{'s' if len(missing) > 1 else ''}: {', '.join(map(repr, missing))} "
                "(or give task=)"
            )
        built, loops, origin = pinocchio_args.task_of_keywords(
            model,
            constraint_models,
            actuated=actuated,
            platform=platform,
            points=points,
            motion=motion,
            selection=selection,
            home=home,
            locked=locked,
            name=name,
            fixed_base=fixed_base,
            home_q=home_q,
            closure_tolerance=closure_tolerance,
            loop_masks=loop_masks,
        )
        return build_engine(model, loops, built, origin, length_unit, name)
    if not isinstance(task, Task):
        raise InputError(
            f"task: a pm_dhj.mechanism.task.Task is needed, got {type(task).__name__}",
            param="task",
        )
    defaults = {"fixed_base": False, "closure_tolerance": DEFAULT_CLOSURE_TOLERANCE}
    given = [
        k
        for k, v in keywords.items()
        if (v is not _MISSING and k in _REQUIRED)
        or (k not in _REQUIRED and v is not defaults.get(k) and v != defaults.get(k))
    ]
    if given:
        raise InputError(
            f"task: a Task is given, and also {', '.join(f'{k}=' for k in given)}: give the "
            "task either as a Task or as keywords, not both",
            param=given[0],
        )
    loops = pinocchio_args.constraint_list(model, constraint_models)
    pinocchio_args.check_placements(model)
    if loop_masks:
        loops = masked_loops(model, loops, loop_masks)
    return build_engine(model, loops, task, Origin(), length_unit, name)


__all__ = [
    "DEAD_POINT_STEP",
    "DEFAULT_CLOSURE_TOLERANCE",
    "INCONSISTENT_LIMIT",
    "JOINT_MOTION",
    "ROUNDING_BAND",
    "ZERO_COLUMN",
    "ClosedLoopModel",
    "Loop",
    "Origin",
    "Task",
    "accepts_inconsistent",
    "build_engine",
    "build_mechanism",
    "check_joint_control",
    "check_task_mobility",
    "frame_id_of",
    "from_pinocchio",
    "joints_outside_limits",
    "length_q_mask",
    "masked_loops",
    "mobility",
]
