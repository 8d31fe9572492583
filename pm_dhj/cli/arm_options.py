"""CLI, serial-arm options: ``--q``, ``--frame`` and ``--point`` for ``--model erd:NAME``."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Optional, Sequence

import numpy as np

from pm_dhj.core.errors import InputError
from pm_dhj.core.units import length_scale, parse_quantity
from pm_dhj.formats.robots import load_robot

if TYPE_CHECKING:  # annotations only
    from numpy.typing import NDArray

    from pm_dhj.engines.serial import SerialArm


def add_arm_options(
    parser: argparse.ArgumentParser, q_required_text: str = "the SRDF reference configuration"
) -> None:
    """The options of a serial arm (``--model erd:NAME``)."""
    parser.add_argument(
        "--q",
        default=None,
        help="joint values, comma-separated (bare numbers rad and m; units allowed, e.g. "
        "10deg): a serial arm's joints (erd:NAME; default "
        f"{q_required_text}), or a closed-loop model's actuated joints instead of --pose",
    )
    parser.add_argument(
        "--frame",
        default=None,
        help="serial arm: end-effector frame (default: the SRDF end effector, else the last frame)",
    )
    parser.add_argument(
        "--point",
        action="append",
        default=[],
        metavar="NAME=X,Y,Z",
        help="serial arm: a point in the end-effector frame (repeatable; bare numbers m, units "
        "allowed); default a triangle at 10%% of the reach on the frame's axes",
    )


def parse_points(
    items: Optional[Sequence[str]],
) -> Optional[dict[str, tuple[float, ...]]]:
    """``["p1=0.1,0,0", ...]`` -> dict name -> (x, y, z) SI; an InputError names a bad one."""
    points = {}
    for item in items or ():
        name, sep, value = str(item).partition("=")
        name = name.strip()
        parts = value.split(",")
        if not sep or not name or len(parts) != 3:
            raise InputError(f"--point {item!r}: write NAME=X,Y,Z, e.g. p1=0.1,0,0")
        if name in points:
            raise InputError(f"--point {name}: given twice")
        points[name] = tuple(parse_quantity(p, "length", f"--point {name}") for p in parts)
    return points or None


def arm_of(args: argparse.Namespace, unit: str = "m") -> SerialArm:
    """The :class:`~pm_dhj.engines.serial.SerialArm` of ``--model/--frame/--point``."""
    if getattr(args, "engine", "generic") != "generic":
        raise InputError(f"--model {args.model}: a serial arm has no closed form; drop --engine")
    reject_task(args, args.model)
    return load_robot(args.model, args.frame, parse_points(args.point), unit)


def reject_task(args: argparse.Namespace, model: str) -> None:
    """``--task`` (or ``--xacro-arg``) given with a serial arm is an InputError in one line,
    as the closed-form engine refuses it, never silently ignored."""
    task = getattr(args, "task", None)
    if task is not None:
        raise InputError(
            f"--task {task}: {model} is a serial arm; a task file is for closed-loop models"
        )
    if getattr(args, "xacro_arg", None):
        raise InputError(f"--xacro-arg applies to a .xacro model; {model} is a serial arm")


def parse_q(text: Optional[str], arm: SerialArm) -> NDArray[np.float64]:
    """``--q`` -> joint values (n,) in the arm's unit (rad for revolute joints); None: the
    arm's reference configuration."""
    if text is None:
        return np.where(
            arm.prismatic, arm.q_reference * length_scale(arm.length_unit), arm.q_reference
        )
    parts = [p for p in str(text).split(",") if p.strip()]
    if len(parts) != arm.n_joints:
        raise InputError(
            f"--q: {len(parts)} values given; {arm.source} (frame {arm.frame}) has "
            f"{arm.n_joints} joints: {', '.join(arm.joint_names)}"
        )
    values = [
        parse_quantity(p, "length" if prismatic else "angle", f"--q {name}")
        for p, name, prismatic in zip(parts, arm.joint_names, arm.prismatic)
    ]
    return np.where(arm.prismatic, np.array(values) * length_scale(arm.length_unit), values)


def reject_pm_options(args: argparse.Namespace, *names: str) -> None:
    """A PM-only option given with a serial arm is an InputError, not silently ignored."""
    for name in names:
        if getattr(args, name, None) not in (None, [], False):
            raise InputError(
                f"--{name.replace('_', '-')} applies to a parallel manipulator; "
                f"{args.model} is a serial arm: give --q"
            )


def reject_arm_options(args: argparse.Namespace, allow_q: bool = False) -> None:
    """``--q/--frame/--point`` given with a PM model is an InputError (``allow_q``: a
    command where ``--q`` gives a PM's actuated joint values)."""
    for name in ("frame", "point") if allow_q else ("q", "frame", "point"):
        if getattr(args, name, None) not in (None, []):
            raise InputError(
                f"--{name} applies to a serial arm (--model erd:NAME); "
                f"{args.model or 'the default model'} is a parallel manipulator"
            )
