"""DHJ stage, the one front door: :func:`evaluate` and :func:`query` of every engine.

:func:`evaluate` takes a batch, :func:`query` one configuration, by poses or by actuator values.

Both validate their inputs once and hand them to :func:`evaluate_checked`, the one way into
the pipeline (:mod:`pm_dhj.dhj.pipeline`) that the sweep, the joint sweep, compare and
optimize also take with inputs they validated themselves. What differs between engines is
read from their declared :class:`~pm_dhj.engines.protocol.Capabilities`, never asked.
:func:`evaluate_arm` and :func:`query_arm` are the first releases' names for serial arms,
kept as thin aliases of the same door.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Optional, Union, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.errors import InputError
from pm_dhj.core.units import length_scale
from pm_dhj.dhj.forward_jacobian import singular_values
from pm_dhj.dhj.indices import condition_number
from pm_dhj.dhj.pipeline import (
    Selection,
    check_dependent_coordinates,
    check_poses_at,
    evaluate_joint_state,
    evaluate_state,
    pose_and_given,
    require_task,
    require_valid_selection,
    selection_of,
)
from pm_dhj.dhj.results import Evaluation, PoseJacobians, motion_of
from pm_dhj.engines.protocol import (
    Actuators,
    AssemblyModes,
    Engine,
    Inputs,
    Poses,
    capabilities_of,
)
from pm_dhj.engines.serial import SerialArm
from pm_dhj.engines.states import ArmState

PoseLike = Union[ArrayLike, dict[str, float]]
"""A pose: ``x, y, z, rx, ry, rz`` (6,), or a dict of some of them (the others 0)."""


def evaluate_checked(
    engine: Engine,
    inputs: Inputs,
    selection: Selection,
    allow_singular: bool = False,
    limits: bool = True,
    segments: Optional[list[int]] = None,
    warm_start: Optional[NDArray[np.float64]] = None,
) -> Evaluation:
    """The pipeline at inputs already validated (the one way in, for the front doors and the
    studies): ``inputs`` checked (poses finite and of a sane magnitude,
    :func:`~pm_dhj.dhj.pipeline.check_poses_at`), ``selection`` resolved
    (:func:`~pm_dhj.dhj.pipeline.selection_of`), the task required once
    (:func:`~pm_dhj.dhj.pipeline.require_task`) by the caller.

    ``segments``: runs of poses that continue one another (a sweep's rows); ``warm_start``: the
    configuration an actuator query's forward closure starts from."""
    state = engine.evaluate(inputs, warm_start=warm_start, segments=segments)
    motion = motion_of(engine)
    if isinstance(state, ArmState):
        return evaluate_joint_state(state, motion, selection, allow_singular, limits)
    return evaluate_state(state, engine.n_actuated, motion, selection, allow_singular, limits)


def evaluate(
    engine: Engine,
    inputs: Union[Inputs, ArrayLike],
    selection: Optional[Selection] = None,
    allow_singular: bool = False,
    limits: bool = True,
) -> Evaluation:
    """Evaluate ``engine`` at a batch of poses or actuator values with an extended selection
    spec (default: the model's).

    Parameters
    ----------
    engine : Engine
    inputs : Poses, Actuators or array
        :class:`~pm_dhj.engines.protocol.Poses` (N, 6) ``x, y, z, rx, ry, rz`` in the
        engine's length unit and rad, :class:`~pm_dhj.engines.protocol.Actuators` (N, f), or a
        bare array of the engine's own kind (actuator values of a joint-space engine, a serial
        arm's joint values; poses otherwise).
    selection : str, optional
    allow_singular : bool
        An invalid selection is not a status of its own.
    limits : bool
        A pose outside the model's joint limits or cones gets the status ``limit`` (False:
        they are ignored).

    Never raises for a bad pose: unreachable or singular poses are marked in ``status``.
    Raises :class:`~pm_dhj.core.errors.SelectionError` only for a malformed spec or one with the
    wrong number of rows, :class:`~pm_dhj.core.errors.InputError` for poses that are not (N, 6)
    finite numbers, :class:`~pm_dhj.core.errors.ModelError` for poses of a model without a
    platform motion.
    """
    capabilities = capabilities_of(engine)
    if capabilities.joint_space and not isinstance(inputs, Poses):
        given: Inputs = inputs if isinstance(inputs, Actuators) else Actuators(inputs)
        chosen = selection_of(engine, selection)
    else:
        require_task(engine)
        chosen = selection_of(engine, selection)
        if isinstance(inputs, Actuators):
            given = inputs
        else:
            raw = inputs.values if isinstance(inputs, Poses) else inputs
            given = Poses(check_poses_at(engine, raw))
    return evaluate_checked(engine, given, chosen, allow_singular, limits)


def query(
    engine: Engine,
    pose: Optional[PoseLike] = None,
    actuated: Optional[Union[ArrayLike, Actuators]] = None,
    selection: Optional[Selection] = None,
    allow_singular: bool = False,
    limits: bool = True,
    near: Optional[PoseLike] = None,
) -> PoseJacobians:
    """``J_dh`` (and ``G``, ``J_a``, indices) at one configuration -> :class:`PoseJacobians`.

    Parameters
    ----------
    pose : array (6,) or dict, optional
        ``x, y, z, rx, ry, rz`` (engine's length unit, rad), or a dict of some of them (the
        others 0). Dependent coordinates are solved by the loops; one that is given (a dict key,
        or a non-zero entry of the array) must agree with the solution.
    actuated : array (f,), optional
        Actuated joint values instead of a pose (forward closure, by continuation from the
        home's assembly mode, or from ``near``'s); the only query of a joint-space engine (a
        serial arm's joint values, a ``motion: joints`` platform).
    selection : str, optional
        Default: the model's.
    near : array (6,) or dict, optional
        With ``actuated``: a guess of the pose (as ``pose``). The forward closure starts from
        the configuration closed at that pose, so it returns the assembly nearest to the
        guess instead of the one the home's continues to. The result's ``assembly_mode``
        says which mode it is, and whether it is the home's.

    Raises :class:`~pm_dhj.core.errors.UnreachablePoseError` if the pose cannot be reached or a
    given dependent coordinate disagrees with the loops.
    """
    if (pose is None) == (actuated is None):
        raise InputError("query: give exactly one of pose= and actuated=")
    if near is not None and actuated is None:
        raise InputError(
            "near=: a guess of the pose goes with actuated= (it picks the forward closure's "
            "assembly); a pose query solves the pose itself",
            param="near",
        )
    capabilities = capabilities_of(engine)
    if capabilities.joint_space:
        if near is not None:
            raise InputError(
                f"near=: {engine.source} declares motion joints (no pose coordinates)",
                param="near",
            )
        return _joint_space_query(engine, actuated, selection, allow_singular, limits)
    if actuated is not None:
        return _actuated_query(
            engine, capabilities, actuated, selection, allow_singular, limits, near
        )
    array, given = pose_and_given(pose)  # type: ignore[arg-type]  # not None: checked above
    chosen = selection_of(require_task(engine), selection)
    poses = check_poses_at(engine, array[None])
    ev = evaluate_checked(engine, Poses(poses), chosen, allow_singular, limits)
    ev.require_reachable()
    check_dependent_coordinates(engine, poses[0], ev.state.pose[0], given)
    require_valid_selection(ev, "pose")
    return _with_mode(engine, capabilities, ev, ev.at(0))


def _one_configuration(actuated: Union[ArrayLike, Actuators]) -> Actuators:
    """``actuated`` as :class:`Actuators` of one configuration; an InputError for a batch."""
    given = actuated if isinstance(actuated, Actuators) else Actuators(actuated)
    if len(given.values) != 1:
        raise InputError(
            f"actuated: {len(given.values)} configurations given; query takes one (use "
            "evaluate for a batch)",
            param="actuated",
        )
    return given


def _actuated_query(engine, capabilities, actuated, selection, allow_singular, limits, near):
    """:func:`query` by actuated joint values: the forward closure's pose, evaluated from the
    forward closure's own configuration, in its own working mode (a pose can be reached in
    several working modes, with other actuator values: the one of ``actuated`` is kept).
    ``near``: the closure starts from the configuration closed at that pose."""
    chosen = selection_of(require_task(engine), selection)
    start = None
    if near is not None:
        if not capabilities.configurations:
            raise InputError(
                f"near=: the {engine.kind} engine of {engine.source} has one forward solution; "
                "near= needs the URDF engine",
                param="near",
            )
        start = _configuration_near(engine, near)
    ev = evaluate_checked(
        engine,
        _one_configuration(actuated),
        chosen,
        allow_singular,
        limits,
        warm_start=start,
    )
    ev.require_reachable()
    require_valid_selection(ev, "pose")
    return _with_mode(engine, capabilities, ev, ev.at(0))


def _configuration_near(engine, near):
    """The closed configuration (nq,) at the guessed pose ``near`` (home's working mode); an
    InputError (``near=``) where it does not close."""
    guess, _ = pose_and_given(near)
    poses = check_poses_at(engine, guess[None])
    state = engine.evaluate(Poses(poses))
    if not state.reachable[0] or state.configurations is None:
        raise InputError(
            f"near=: the pose {poses[0].tolist()} does not close: {state.problems[0]}",
            param="near",
        )
    return np.array(state.configurations[0])


def _joint_space_query(engine, actuated, selection, allow_singular, limits=True):
    """:func:`query` of a joint-space engine (a serial arm, ``motion: joints``); a
    configuration outside the joint limits is ``limit`` (as a pose is), unless ``limits`` is
    False."""
    if actuated is None:
        raise InputError(
            f"query: {engine.source} declares motion joints: query it by actuated joint "
            "values (actuated=...), not by a pose"
        )
    chosen = selection_of(engine, selection)
    ev = evaluate_checked(engine, _one_configuration(actuated), chosen, allow_singular, limits)
    ev.require_reachable()
    require_valid_selection(ev, "configuration")
    return ev.at(0)


def _with_mode(engine, capabilities, ev, result):
    """``result`` with the assembly mode of its configuration (engines that declare one)."""
    configurations = ev.state.configurations
    if configurations is None or not capabilities.assembly_mode:
        return result
    mode = cast(AssemblyModes, engine).assembly_mode(configurations[0], result.Ja)
    return replace(result, assembly_mode=mode.as_record())


# --- the first releases' names for serial arms: aliases of the one door ----------------------

CONVENTIONAL_UNITS = ("m", "mm")


def evaluate_arm(
    arm: Engine,
    q: ArrayLike,
    selection: Optional[Selection] = None,
    allow_singular: bool = False,
    limits: bool = True,
) -> Evaluation:
    """Deprecated alias of :func:`evaluate` (``evaluate(arm, Actuators(q), ...)``): a serial
    arm (:class:`~pm_dhj.engines.serial.SerialArm`) or a closed-loop model's joint-space view
    at joint values ``q`` (N, n).

    ``selection`` defaults to the arm's (three points, Kim & Ryu). The
    :class:`~pm_dhj.dhj.results.Evaluation`'s ``GT`` is None and its ``cond_G`` /
    ``singular_values_G`` hold the conventional ``cond(J)`` in the arm's unit.
    """
    return evaluate(arm, Actuators(q), selection, allow_singular, limits)


def conventional_conds(arm: SerialArm, q_si: NDArray[np.float64]) -> dict[str, NDArray[np.float64]]:
    """``cond(J)`` at ``q_si`` (N, n) (SI joint values) in every unit of
    :data:`CONVENTIONAL_UNITS`: unit -> array (N,). It mixes m/rad and rad/rad entries and
    changes with the unit, where ``cond(J_dh)`` does not."""
    out = {}
    for unit in CONVENTIONAL_UNITS:
        q = np.where(arm.prismatic, q_si * length_scale(unit), q_si)
        jacobian = arm.in_unit(unit).evaluate(Actuators(q)).forward_jacobian
        out[unit] = condition_number(singular_values(jacobian))
    return out


def query_arm(
    arm: SerialArm,
    q: ArrayLike,
    selection: Optional[Selection] = None,
    allow_singular: bool = False,
) -> dict[str, object]:
    """Deprecated alias of :func:`query` (``query(arm, actuated=q, ...)``) that returns its
    JSON record: the same keys as a PM's ``pm-dhj jacobian --json`` (``cond_Jdh``, ``Jdh``,
    ``unit``, ``q``, ...) with ``J`` for ``J_a``, ``cond_J`` (in the arm's unit) and
    ``cond_J_by_unit`` (m and mm; seed: ``J_dh = S V_p J`` with ``J_a = J``).

    Raises :class:`~pm_dhj.core.errors.SelectionError` where the selection is invalid at this
    configuration.
    """
    result = query(arm, actuated=q, selection=selection, allow_singular=allow_singular)
    scale = length_scale(arm.length_unit)
    q_si = np.where(arm.prismatic, result.q / scale, result.q)[None]
    record = result.as_record(arm)
    for key in ("GT", "cond_G", "singular_values_G"):
        record.pop(key)
    record.update(
        engine=arm.kind,
        J=result.Ja,
        cond_J=result.cond_G,
        cond_J_by_unit={u: float(v[0]) for u, v in conventional_conds(arm, q_si).items()},
        singular_values_J=result.singular_values_G,
        frame=arm.frame,
        joints=list(arm.joint_names),
        point_names=list(arm.point_names),
        points_in_frame=arm.points_in_frame * scale,
    )
    return record


__all__ = [
    "CONVENTIONAL_UNITS",
    "conventional_conds",
    "evaluate",
    "evaluate_arm",
    "evaluate_checked",
    "query",
    "query_arm",
]
