"""Formats, loops: the one way every reader turns a declared loop into a constraint.

Besides its task (:class:`~pm_dhj.mechanism.task.Task`) a file declares loops
(:class:`ClosedLoopSpec`); this module also holds the messages every reader gives about them.

Every reader (``pm:`` URDF, Gepetto YAML, MJCF, SDF) ends a loop the same way:
:func:`loop_constraint` takes the two joints carrying its sides, the closure frames' placements
in them, its kind (``spherical``: a point, 3 rows; ``revolute``: a point and an axis, 5 rows,
:class:`~pm_dhj.kinematics.revolute_loop.RevoluteAnchorConstraintModel`; ``rigid``: a weld, 6
rows) and its name. A loop whose side names a frame the file lacks is the ModelError of
:func:`unknown_frame`, in one wording for every format::

    robot.urdf: loop 'sph_2' names 'rod_9', which is no link or joint of the model (known: ...)
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Union

import numpy as np
import pinocchio as pin

from pm_dhj.build.names import name_list
from pm_dhj.core.errors import ModelError
from pm_dhj.kinematics.revolute_loop import REVOLUTE_ROWS, RevoluteAnchorConstraintModel, axis_frame

if TYPE_CHECKING:  # annotations only
    from pinocchio.pinocchio_pywrap_default import (
        SE3,
        FrameAnchorConstraintModel,
        Model,
        PointAnchorConstraintModel,
    )

    from pm_dhj.core.annotations import PathLike

    Constraint = Union[
        PointAnchorConstraintModel, FrameAnchorConstraintModel, RevoluteAnchorConstraintModel
    ]


LOOP_TYPES = {"spherical": 3, "rigid": 6, "revolute": REVOLUTE_ROWS, "3d": 3, "6d": 6}
"""Loop type -> residual rows: a point (spherical joint), a point and an axis (a revolute
pin, :mod:`pm_dhj.kinematics.revolute_loop`), a frame (a weld)."""

LOOKUP_ORDER = (
    pin.FrameType.BODY,
    pin.FrameType.JOINT,
    pin.FrameType.FIXED_JOINT,
    pin.FrameType.OP_FRAME,
)
"""Where a loop's frame name is looked up: a link first (URDF keeps links and joints apart)."""


@dataclass(frozen=True)
class LoopSide:
    """One side of a loop: a frame and the closure point's placement in it (SI; ``rpy`` is
    URDF's fixed-axis roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll))."""

    frame: str
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class LoopSpec:
    """A loop a file declares on its frames (``pm:loop``, a Gepetto ``closed_loop`` pair)."""

    name: str
    kind: str  # "spherical", "revolute" or "rigid"
    sides: tuple[LoopSide, LoopSide]
    axis: tuple[float, ...] = (0.0, 0.0, 1.0)
    """A revolute loop's pin axis, in each side's closure frame (they coincide at assembly up
    to the turn about it)."""


@dataclass(frozen=True)
class ClosedLoopSpec:
    """What a URDF (or the Gepetto YAML beside it) declares besides its task
    (:class:`~pm_dhj.mechanism.task.Task`): its loops and a Gepetto YAML's joint changes."""

    source: str
    """The file that declares them (the URDF, or the YAML)."""
    loops: tuple[LoopSpec, ...] = ()
    joint_changes: tuple[tuple[str, str], ...] = ()
    """Gepetto ``joint_name`` / ``joint_type`` pairs (SPHERICAL, FIXED, UJOINT_XY, ...)."""


def unknown_frame(
    path: PathLike, loop: str, frame: str, known: Iterable[str], nouns: str = "link or joint"
) -> ModelError:
    """The one error of every reader for a loop that names a frame the file lacks.

    Parameters
    ----------
    path : path-like
        The file.
    loop : str
        The loop's name (a ``pm:loop``'s, a Gepetto pair's ``loop_K``, an MJCF equality's, an
        SDF loop-closing joint's).
    frame : str
        The name it gives.
    known : iterable of str
        The names it could give (listed sorted, the first :data:`NAMES_SHOWN`).
    nouns : str
        What those names are in the format's words (``"link or joint"``, ``"body"``).
    """
    return ModelError(
        f"{path}: loop {loop!r} names {frame!r}, which is no {nouns} of the model "
        f"(known: {name_list(sorted(set(known)))})"
    )


def same_body(path: PathLike, loop: str) -> ModelError:
    """The one error of every reader for a loop whose two sides are on one body."""
    return ModelError(f"{path}: loop {loop!r} joins two frames on the same body; it closes nothing")


def loop_frame(path: PathLike, model: Model, loop: str, frame: str) -> int:
    """The id of the frame ``frame`` of ``model`` that a side of ``loop`` names (a link first,
    then a joint, a fixed joint, an operational frame); else :func:`unknown_frame`."""
    for kind in LOOKUP_ORDER:
        if model.existFrame(frame, kind):
            return int(model.getFrameId(frame, kind))
    known = [f.name for f in model.frames if f.type in (pin.FrameType.BODY, pin.FrameType.JOINT)]
    raise unknown_frame(path, loop, frame, known)


def loop_constraint(
    path: PathLike,
    model: Model,
    name: str,
    kind: str,
    sides: tuple[tuple[int, SE3], tuple[int, SE3]],
    axis: Sequence[float] = (0.0, 0.0, 1.0),
) -> Constraint:
    """The Pinocchio constraint of one loop, named ``name``.

    Parameters
    ----------
    path : path-like
        The file, for messages.
    model : pin.Model
        The tree (SI).
    name : str
        The loop's name (its constraint's ``name``).
    kind : str
        A key of :data:`LOOP_TYPES`: ``spherical`` (``pin.PointAnchorConstraintModel``),
        ``revolute`` (:class:`RevoluteAnchorConstraintModel`, the pin about ``axis``) or
        ``rigid`` (``pin.FrameAnchorConstraintModel``).
    sides : two (joint id, pin.SE3)
        The joint carrying each side (0: the world) and the closure frame in that joint's
        frame.
    axis : 3 floats
        A revolute loop's pin axis in both closure frames.

    Raises
    ------
    ModelError
        Where both sides are on one body (the loop closes nothing).
    """
    (joint1, placement1), (joint2, placement2) = sides
    if joint1 == joint2:
        raise same_body(path, name)
    rows = LOOP_TYPES[kind]
    if rows == REVOLUTE_ROWS:  # a pin about ``axis`` of the closure frames
        turn = pin.SE3(axis_frame(axis), np.zeros(3))
        cm: Constraint = RevoluteAnchorConstraintModel(
            model, joint1, placement1 * turn, joint2, placement2 * turn
        )
    elif rows == 3:
        cm = pin.PointAnchorConstraintModel(model, joint1, placement1, joint2, placement2)
    else:
        cm = pin.FrameAnchorConstraintModel(model, joint1, placement1, joint2, placement2)
    cm.name = name
    return cm


def side_placement(side: LoopSide) -> SE3:
    """A loop side's placement in its frame; ``rpy`` as URDF reads it (R = Rz Ry Rx)."""
    return pin.SE3(pin.rpy.rpyToMatrix(*side.rpy), np.array(side.xyz))


def declared_constraints(
    path: PathLike, model: Model, loops: Sequence[LoopSpec]
) -> list[Constraint]:
    """The constraints (SI) of the loops a file declares on ``model``'s frames (``pm:loop``, a
    Gepetto YAML's pairs); a file that declares none is a ModelError naming it."""
    out = []
    for lp in loops:
        ends = []
        for side in lp.sides:
            frame = model.frames[loop_frame(path, model, lp.name, side.frame)]
            ends.append((frame.parentJoint, frame.placement * side_placement(side)))
        out.append(loop_constraint(path, model, lp.name, lp.kind, (ends[0], ends[1]), lp.axis))
    if not out:
        raise ModelError(f"{path}: declares no loop closure")
    return out


__all__ = [
    "LOOP_TYPES",
    "ClosedLoopSpec",
    "LoopSide",
    "LoopSpec",
    "declared_constraints",
    "loop_constraint",
    "loop_frame",
    "same_body",
    "side_placement",
    "unknown_frame",
]
