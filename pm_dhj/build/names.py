"""Build stage, names in messages: frames by name, name lists that never cut silently."""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Union

import pinocchio as pin

from pm_dhj.core.errors import ModelError

NAMES_SHOWN = 12
"""Names a message lists before it says how many more there are."""


def name_list(names: Iterable[str], shown: int = NAMES_SHOWN) -> str:
    """``a, b, c`` of the first ``shown`` names, then ``and N more`` (never cut silently)."""
    names = list(names)
    more = len(names) - shown
    return ", ".join(names[:shown]) + (f", ... and {more} more" if more > 0 else "")


def frame_id_of(path: Union[Path, str], model: pin.Model, name: str, what: str) -> int:
    """Frame of a link (preferred) or joint named ``name``; URDF keeps the two namespaces apart.

    Parameters
    ----------
    path : path or str
        The file (or model name) for the message.
    model : pin.Model
    name : str
        The link or joint.
    what : str
        What names it, for the message (``"the platform"``, ``"point 'A1'"``).

    Returns
    -------
    int
        The frame id; a ModelError lists the known links and joints otherwise.
    """
    for kind in (
        pin.FrameType.BODY,
        pin.FrameType.JOINT,
        pin.FrameType.FIXED_JOINT,
        pin.FrameType.OP_FRAME,
    ):
        if model.existFrame(name, kind):
            return int(model.getFrameId(name, kind))
    known = sorted(
        {f.name for f in model.frames if f.type in (pin.FrameType.BODY, pin.FrameType.JOINT)}
    )
    raise ModelError(
        f"{path}: {what} names {name!r}, which is no link or joint of the model "
        f"(known: {name_list(known)})"
    )


def body_of(model: pin.Model, joint_id: int) -> str:
    """The name of the body a joint carries (its first BODY frame), for messages."""
    if joint_id == 0:
        return "world"
    for frame in model.frames:
        if frame.parentJoint == joint_id and frame.type == pin.FrameType.BODY:
            return str(frame.name)
    return str(model.names[joint_id])


__all__ = ["NAMES_SHOWN", "body_of", "frame_id_of", "name_list"]
