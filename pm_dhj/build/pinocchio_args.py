"""Model stage, :func:`~pm_dhj.build.closed_loop.from_pinocchio`'s arguments checked at the door.

A caller's Pinocchio objects and task arguments are checked before anything is built, so a
wrong type or a meaningless number is one :class:`~pm_dhj.core.errors.InputError` whose ``param``
names the argument (and whose message names the joint, loop or coordinate), never a raw
``TypeError`` from deep inside, nor "the solver did not find an assembly" for a NaN.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Optional, Union, cast

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.build.names import name_list
from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.errors import InputError
from pm_dhj.core.validate import MAX_SI
from pm_dhj.kinematics.revolute_loop import RevoluteAnchorConstraintModel, revolute_from_frame
from pm_dhj.mechanism.record import length_q_mask
from pm_dhj.mechanism.task import DEFAULT_CLOSURE_TOLERANCE, Origin, PointSpec, Task

LOOP_TYPES = (pin.PointAnchorConstraintModel, pin.FrameAnchorConstraintModel)
"""The Pinocchio 4.1 loop constraints the engine closes (3D: a point, 6D: a frame)."""
PinocchioLoop = Union[pin.PointAnchorConstraintModel, pin.FrameAnchorConstraintModel]
"""One of :data:`LOOP_TYPES`: what a caller gives ``from_pinocchio`` as ``constraint_models``."""
MaskedLoop = Union[
    pin.PointAnchorConstraintModel, pin.FrameAnchorConstraintModel, RevoluteAnchorConstraintModel
]
"""A loop after ``loop_masks``: a point, a frame, or a revolute pin (a frame less one row)."""
HOME_REACH = 1e3
"""Largest home length (a pose coordinate, a prismatic or free-flyer value), in model sizes:
beyond it a home is no placement of this model (1e300 would only overflow the solver)."""
MAX_ANGLE = 1e3
"""Largest home angle (rad): far beyond any turn, where ``cos`` keeps no digit."""


def _kind(value: object) -> str:
    return type(value).__name__


def constraint_list(model: pin.Model, constraint_models: object) -> list[PinocchioLoop]:
    """``constraint_models`` as a list of Pinocchio 4.1 loop constraints built for ``model``.

    Parameters
    ----------
    model : pin.Model
    constraint_models : sequence of pin.PointAnchorConstraintModel / FrameAnchorConstraintModel

    Returns
    -------
    list

    Raises
    ------
    InputError
        (``param="constraint_models"``) for anything else: not a sequence, an element of
        another type (Pinocchio's legacy ``RigidConstraintModel`` included), joints out of
        the model's range, constraints built for another model, non-finite placements.
    """
    param = "constraint_models"
    if isinstance(constraint_models, (str, bytes, Mapping)) or constraint_models is None:
        raise InputError(
            f"constraint_models: a list of pin.PointAnchorConstraintModel / "
            f"FrameAnchorConstraintModel is needed, got {_kind(constraint_models)}",
            param=param,
        )
    try:
        items = list(cast(Iterable[object], constraint_models))  # else the TypeError below
    except TypeError:
        raise InputError(
            f"constraint_models: a list of loop constraints is needed, got "
            f"{_kind(constraint_models)}",
            param=param,
        ) from None
    for k, cm in enumerate(items):
        where = f"constraint_models[{k}]"
        if isinstance(cm, pin.RigidConstraintModel):
            raise InputError(
                f"{where}: pin.RigidConstraintModel is Pinocchio's legacy constraint; build "
                "pin.PointAnchorConstraintModel (3D) or pin.FrameAnchorConstraintModel (6D) "
                "on the same joints and placements",
                param=param,
            )
        if not isinstance(cm, LOOP_TYPES):
            raise InputError(
                f"{where}: {_kind(cm)} {cm!r:.60} is no pin.PointAnchorConstraintModel / "
                "FrameAnchorConstraintModel",
                param=param,
            )
        where = f"{where} ({cm.name!r})" if cm.name else where
        ids = (cm.joint1_id, cm.joint2_id)
        if max(ids) >= model.njoints:
            raise InputError(
                f"{where}: joints {ids[0]} and {ids[1]}, but the model has joints 0.."
                f"{model.njoints - 1}: the constraint was built for another model",
                param=param,
            )
        depths = (cm.depth_joint1, cm.depth_joint2)
        expected = tuple(len(model.supports[j]) for j in ids)
        if cm.nv != model.nv or depths != expected:
            raise InputError(
                f"{where}: built for another model (nv = {cm.nv}, joint depths {depths}; "
                f"this model has nv = {model.nv}, depths {expected}); build the constraints "
                "on this model",
                param=param,
            )
        for side, placement in (
            ("joint1_placement", cm.joint1_placement),
            ("joint2_placement", cm.joint2_placement),
        ):
            matrix = placement.homogeneous
            if not np.all(np.isfinite(matrix)) or np.abs(matrix[:3, 3]).max() > MAX_SI:
                raise InputError(
                    f"{where}: {side} {matrix[:3, 3].tolist()} is not a finite placement of "
                    f"sane magnitude (at most {MAX_SI:g} m)",
                    param=param,
                )
    return items


def check_placements(model: pin.Model) -> float:
    """Every joint placement and frame placement of ``model`` finite, of magnitude up to
    :data:`~pm_dhj.core.validate.MAX_SI` (m); returns the model size (its largest joint offset).

    Raises
    ------
    InputError
        (``param="model"``) naming the joint or frame.
    """
    placements = [
        (f"joint {model.names[k]!r}", model.jointPlacements[k].homogeneous)
        for k in range(1, model.njoints)
    ] + [(f"frame {frame.name!r}", frame.placement.homogeneous) for frame in model.frames]
    for what, matrix in placements:
        problem = _placement_problem(matrix)
        if problem:
            raise InputError(f"model: {what}: its placement's {problem}", param="model")
    offsets = [float(np.linalg.norm(m.translation)) for m in model.jointPlacements]
    return max(max(offsets, default=0.0), 1e-300)


def _placement_problem(matrix: np.ndarray) -> str:
    """What is wrong with a placement (4, 4), or "": a rotation must be finite and a rotation
    (orthonormal, det +1, to 1e-9), a translation finite and at most MAX_SI m."""
    rotation, translation = matrix[:3, :3], matrix[:3, 3]
    if not np.all(np.isfinite(rotation)):
        return f"rotation is not finite numbers ({rotation.tolist()})"
    if not (
        np.allclose(rotation.T @ rotation, np.eye(3), rtol=0, atol=1e-9)
        and np.linalg.det(rotation) > 0
    ):
        return f"rotation {rotation.tolist()} is not a rotation (orthonormal, det +1)"
    if not np.all(np.isfinite(translation)) or np.abs(translation).max() > MAX_SI:
        return (
            f"translation {translation.tolist()} is not finite numbers of sane magnitude "
            f"(at most {MAX_SI:g} m)"
        )
    return ""


def frame_name(param: str, value: object) -> Optional[str]:
    """``value`` (a frame or link name, or None) checked to be a str."""
    if value is not None and not isinstance(value, str):
        raise InputError(
            f"{param}={value!r}: give the name of a frame or link (a str), not {_kind(value)}",
            param=param,
        )
    return value


def flag(param: str, value: object) -> bool:
    """``value`` a bool (``True``/``False``): a str such as 'no' would read as True."""
    if not isinstance(value, (bool, np.bool_)):
        raise InputError(f"{param}={value!r}: give True or False", param=param)
    return bool(value)


def names(param: str, value: object) -> tuple[str, ...]:
    """``value`` (a list of joint names, or None) as a tuple of str; a str alone is refused
    (it would be read letter by letter)."""
    if value is None:
        return ()
    if isinstance(value, str):
        raise InputError(
            f"{param}: give a list of joint names, e.g. {param}=[{value!r}] (a str alone "
            "would be read letter by letter)",
            param=param,
        )
    if isinstance(value, (set, frozenset, dict)):
        raise InputError(
            f"{param}: give the joint names in a list or tuple (their order is J's column "
            f"order), not {_kind(value)}",
            param=param,
        )
    try:
        out = tuple(cast(Iterable[object], value))  # else the TypeError below
    except TypeError:
        raise InputError(
            f"{param}: a list of joint names is needed, got {_kind(value)}", param=param
        ) from None
    bad = [v for v in out if not isinstance(v, str)]
    if bad:
        raise InputError(
            f"{param}: joint names are str; {bad[0]!r} ({_kind(bad[0])}) is not", param=param
        )
    return tuple(v for v in out if isinstance(v, str))  # all of them (none is bad)


def points_mapping(value: object) -> dict[object, object]:
    """``points`` as a dict (name -> xyz or (frame, xyz)); a list is refused with the form."""
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise InputError(
            f"points: a mapping name -> xyz (or -> (frame, xyz)) is needed, e.g. "
            f"points={{'p1': (0.1, 0, 0)}}; got {_kind(value)}",
            param="points",
        )
    return dict(value)


def _limit(size: float, length: bool) -> float:
    return HOME_REACH * size if length else MAX_ANGLE


def check_home_pose(pose: Optional[tuple], size: float) -> None:
    """The home pose's coordinates finite, lengths within :data:`HOME_REACH` model sizes and
    angles within :data:`MAX_ANGLE` (an InputError, ``param="home"``, names the coordinate)."""
    if pose is None:
        return
    for name, value in zip(POSE_COORDS, pose):
        length = name in ("x", "y", "z")
        if not np.isfinite(value) or abs(value) > _limit(size, length):
            unit = "m" if length else "rad"
            raise InputError(
                f"home: {name} = {float(value)!r} {unit} is not a finite value of sane magnitude "
                f"(at most {_limit(size, length):.3g} {unit}, "
                f"{'1000 model sizes' if length else 'a thousand radians'})",
                param="home",
            )


def check_configuration(
    param: str,
    model: pin.Model,
    q: np.ndarray,
    size: float,
    mask: np.ndarray,
    joint: Optional[str] = None,
) -> None:
    """A start configuration (``home`` of nq values, or one ``home_q`` joint's values when
    ``joint`` is given): finite, lengths (``mask`` over q, True where a component is a
    length) within :data:`HOME_REACH` model sizes, angles within :data:`MAX_ANGLE`; the
    InputError names the joint."""
    joints = [model.getJointId(joint)] if joint is not None else range(1, model.njoints)
    for j in joints:
        jm = model.joints[j]
        start = 0 if joint is not None else jm.idx_q
        values = np.asarray(q[start : start + jm.nq], dtype=float)
        lengths = mask[jm.idx_q : jm.idx_q + jm.nq]
        limits = np.where(lengths, HOME_REACH * size, MAX_ANGLE)
        if not np.all(np.isfinite(values)) or np.any(np.abs(values) > limits):
            raise InputError(
                f"{param}: joint {model.names[j]!r} = {values.tolist()} is not finite values "
                f"of sane magnitude (lengths at most {HOME_REACH * size:.3g} m, 1000 model "
                f"sizes; angles at most {MAX_ANGLE:g} rad)",
                param=param,
            )


def home_q_mapping(
    model: pin.Model, value: object, size: float, mask: NDArray[np.bool_]
) -> dict[str, object]:
    """``home_q`` (joint name -> value) checked: a mapping of existing joints to finite values
    of sane magnitude (an InputError, ``param="home_q"``, names the joint)."""
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise InputError(
            f"home_q: a mapping joint name -> value is needed, got {_kind(value)}",
            param="home_q",
        )
    out = {}
    for joint_name, joint_value in value.items():
        if not isinstance(joint_name, str) or not model.existJointName(joint_name):
            raise InputError(
                f"home_q: {joint_name!r} is no joint of the model (joints: "
                f"{', '.join(model.names[1:][:12])})",
                param="home_q",
            )
        try:
            values = np.atleast_1d(np.asarray(joint_value, dtype=float))
        except (TypeError, ValueError):
            raise InputError(
                f"home_q: joint {joint_name!r} = {joint_value!r} is not numbers", param="home_q"
            ) from None
        nq = model.joints[model.getJointId(joint_name)].nq
        if values.shape != (nq,):
            raise InputError(
                f"home_q: joint {joint_name!r} takes {nq} value(s), got {values.size}",
                param="home_q",
            )
        check_configuration("home_q", model, values, size, mask, joint=joint_name)
        out[joint_name] = joint_value
    return out


def points_of(
    label: str, platform: Optional[str], points: Mapping[object, object]
) -> tuple[PointSpec, ...]:
    """``points`` (name -> xyz in the platform frame, or name -> (frame, xyz)) as PointSpecs."""
    out: list[PointSpec] = []
    for point_name, value in dict(points or {}).items():
        frame = platform
        if isinstance(value, (tuple, list)) and len(value) == 2 and isinstance(value[0], str):
            frame, value = value
        try:
            xyz = tuple(float(v) for v in cast(Iterable[float], value))  # else the except
        except (TypeError, ValueError):
            xyz = ()
        if len(xyz) != 3 or not np.all(np.isfinite(xyz)) or np.max(np.abs(xyz)) > MAX_SI:
            raise InputError(
                f"points[{point_name!r}]: {value!r} is not three finite SI coordinates",
                param="points",
            )
        out.append(PointSpec(str(point_name), str(frame), xyz))
    return tuple(out)


def home_of(
    label: str, model: pin.Model, home: object
) -> tuple[Optional[tuple], Optional[np.ndarray]]:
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


def masked_loops(
    model: pin.Model,
    constraint_models: Sequence[MaskedLoop],
    masks: Mapping[str, Sequence[bool]],
) -> list[MaskedLoop]:
    """``constraint_models`` with the frame loops named in ``masks`` (name -> 6 booleans)
    replaced by the constraint of that mask: a revolute pin (one rotation row dropped) or a
    point (the three rotation rows dropped). An InputError names ``loop_masks`` otherwise."""
    loops = list(constraint_models)
    names = [getattr(cm, "name", "") or f"loop_{k + 1}" for k, cm in enumerate(loops)]
    for name, mask in dict(masks).items():
        if name not in names:
            raise InputError(
                f"loop_masks: {name!r} is no loop (loops: {name_list(names)})", param="loop_masks"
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


def task_of_keywords(
    model: pin.Model,
    constraint_models: object,
    *,
    actuated: object,
    platform: object,
    points: object,
    motion: Optional[str] = None,
    selection: Optional[str] = None,
    home: object = None,
    locked: object = None,
    name: Optional[str] = None,
    fixed_base: object = False,
    home_q: object = None,
    closure_tolerance: float = DEFAULT_CLOSURE_TOLERANCE,
    loop_masks: Optional[Mapping[str, Sequence[bool]]] = None,
) -> tuple[Task, list[MaskedLoop], Origin]:
    """:func:`~pm_dhj.from_pinocchio`'s keyword arguments checked and made one :class:`Task`
    (with the loops, masked, and the :class:`Origin` holding a home configuration); an
    InputError names the keyword.

    Returns
    -------
    (Task, list, Origin)
    """
    label = name or model.name or "model"
    platform = frame_name("platform", platform)
    fixed_base = flag("fixed_base", fixed_base)
    loops = constraint_list(model, constraint_models)
    size = check_placements(model)
    try:
        pose, q_start = home_of(label, model, home)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, InputError):
            raise
        raise InputError(f"home: {home!r:.80} is not numbers ({exc})", param="home") from None
    check_home_pose(pose, size)
    if q_start is not None:
        check_configuration("home", model, q_start, size, length_q_mask(model))
    task = Task(
        actuated=names("actuated", actuated),
        platform=platform,
        points=points_of(label, platform, points_mapping(points)),
        motion=motion,
        selection=selection,
        home_pose=pose,
        home_q=home_q_mapping(model, home_q, size, length_q_mask(model)),
        locked=names("locked", locked),
        fixed_base=bool(fixed_base),
        closure_tolerance=closure_tolerance,
    )
    if loop_masks:
        loops = masked_loops(model, loops, loop_masks)
    return task, loops, Origin(q_start=q_start)


__all__ = [
    "HOME_REACH",
    "LOOP_TYPES",
    "MAX_ANGLE",
    "MaskedLoop",
    "PinocchioLoop",
    "check_configuration",
    "check_home_pose",
    "check_placements",
    "constraint_list",
    "home_q_mapping",
    "names",
    "points_mapping",
]
