"""Model stage, serial arms: the robots shipped by the installed ``example-robot-data`` package.

``erd:NAME`` names a URDF of that package's installed data (found through the package's own
file list, no network): ``erd:ur5`` is ``ur_description/urdf/ur5_robot.urdf``. The end-effector
frame defaults to the SRDF's ``<end_effector parent_link=...>`` (else the model's last frame);
the arm's joints are those of the SRDF group of that end effector, else every joint that moves
the frame; the other joints (fingers, grippers) are locked at the SRDF reference configuration
(``default`` / ``home`` group state, else the neutral one) with ``pin.buildReducedModel``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache, partial
from pathlib import Path
from typing import Optional

import numpy as np
import pinocchio as pin
from lxml import etree

from pm_dhj.build.closed_loop import frame_id_of
from pm_dhj.core.errors import InputError, ModelError
from pm_dhj.engines.serial import SerialArm
from pm_dhj.formats.native import captured_native_stderr

PREFIX = "erd:"
DISTRIBUTION = "example-robot-data"
ROBOTS_FOLDER = ("share", "example-robot-data", "robots")
POINT_SHARE = 0.1
"""The default points ``p1 = (d, 0, 0)``, ``p2 = (0, d, 0)``, ``p3 = (0, 0, d)`` in the
end-effector frame lie at ``d = POINT_SHARE * reach`` (reach: the summed joint-to-joint
distances of the chain at the reference configuration): a triangle scaled to the robot."""
DEFAULT_ARM_SELECTION = "x@1; y@1; z@1; y@2; z@2; x@3"
"""Kim & Ryu's 3-point choice: all of point 1, two components of point 2, one of point 3."""
REFERENCE_STATES = ("default", "home", "ready", "neutral")


CLOSED_LOOP_ROBOTS = {"cassie": ("cassie_description", "robots", "cassie_v2.sdf")}
"""``erd:NAME`` of example-robot-data's closed-loop robots -> their file (SDF) in the data."""


def closed_loop_path(model: object) -> Optional[Path]:
    """The file of a closed-loop ``erd:NAME`` (``erd:cassie``: its ``cassie_v2.sdf``; any
    ``erd:STEM`` of an SDF under ``*/robots/``), or None for a serial arm."""
    if not is_robot_name(model):
        return None
    name = str(model)[len(PREFIX) :]
    if name in CLOSED_LOOP_ROBOTS:
        return robots_folder().joinpath(*CLOSED_LOOP_ROBOTS[name])
    if name in available_robots():
        return None
    matches = sorted(robots_folder().glob(f"*/robots/{name}.sdf"))
    return matches[0] if matches else None


def is_serial_robot(model: object) -> bool:
    """True for ``erd:NAME`` naming a serial arm (not a closed-loop robot)."""
    return is_robot_name(model) and closed_loop_path(model) is None


def is_robot_name(model: object) -> bool:
    """True for ``erd:NAME`` (a serial arm of example-robot-data), the CLI's and API's switch."""
    return str(model or "").startswith(PREFIX)


@dataclass(frozen=True)
class RobotFile:
    """One URDF of example-robot-data: its ``erd:`` name, path and SRDF (or None)."""

    name: str
    urdf: Path
    srdf: Optional[Path] = None


@lru_cache(maxsize=1)
def robots_folder() -> Path:
    """The installed ``.../share/example-robot-data/robots`` folder (ModelError if absent)."""
    import importlib.metadata  # 20 ms: only where an erd: robot is looked up

    try:
        dist = importlib.metadata.distribution(DISTRIBUTION)
    except importlib.metadata.PackageNotFoundError:
        raise ModelError(f"erd: the {DISTRIBUTION} package is not installed") from None
    for file in dist.files or ():
        parts = Path(file).parts
        for k in range(len(parts) - len(ROBOTS_FOLDER)):
            if parts[k : k + len(ROBOTS_FOLDER)] == ROBOTS_FOLDER:
                return Path(str(dist.locate_file(Path(*parts[: k + len(ROBOTS_FOLDER)]))))
    raise ModelError(f"erd: {DISTRIBUTION} is installed but ships no robots folder")


def _robot_name(urdf):
    stem = urdf.stem
    return stem[: -len("_robot")] if stem.endswith("_robot") else stem


def _srdf_of(urdf, name):
    srdfs = sorted((urdf.parent.parent / "srdf").glob("*.srdf"))
    for srdf in srdfs:
        if srdf.stem in (urdf.stem, name):
            return srdf
    return srdfs[0] if len(srdfs) == 1 else None


@lru_cache(maxsize=1)
def available_robots() -> dict[str, RobotFile]:
    """name -> :class:`RobotFile` of every URDF the installed package ships."""
    out = {}
    for urdf in sorted(robots_folder().glob("*/urdf/*.urdf")):
        name = _robot_name(urdf)
        if name not in out:
            out[name] = RobotFile(name, urdf, _srdf_of(urdf, name))
    return out


def robot_file(model: object) -> RobotFile:
    """The :class:`RobotFile` of ``erd:NAME``; an InputError listing the known names."""
    name = str(model)[len(PREFIX) :] if is_robot_name(model) else str(model)
    robots = available_robots()
    if name not in robots:
        raise InputError(
            f"model='erd:{name}': example-robot-data has no robot of that name; "
            f"known: {', '.join(robots)}",
            param="model",
        )
    return robots[name]


def _srdf_tree(srdf):
    if srdf is None:
        return None
    try:
        return etree.parse(str(srdf))
    except (OSError, etree.XMLSyntaxError) as exc:
        raise ModelError(f"{srdf}: cannot read the SRDF ({exc})") from None


def _end_effector(tree):
    """``(parent_link, group)`` of the SRDF's first ``<end_effector>``, or ``(None, None)``."""
    element = None if tree is None else tree.find("end_effector")
    if element is None:
        return None, None
    return element.get("parent_link"), element.get("group")


def _group_joints(tree, group):
    """The joint names an SRDF group lists directly or through its sub-groups."""
    if tree is None or group is None:
        return []
    element = tree.find(f"group[@name='{group}']")
    if element is None:
        return []
    names = [j.get("name") for j in element.findall("joint")]
    for sub in element.findall("group"):
        names += _group_joints(tree, sub.get("name"))
    return names


def _reference_configuration(robot, model):
    """The SRDF's reference configuration (``default`` / ``home`` / ...), else neutral."""
    if robot.srdf is not None:
        pin.loadReferenceConfigurations(model, str(robot.srdf), False)
        states = {entry.key(): entry.data() for entry in model.referenceConfigurations}
        for name in (*REFERENCE_STATES, *sorted(states)):
            if name in states:
                return np.array(states[name])
    return pin.neutral(model)


def _arm_joints(model, frame, listed):
    """Joint ids that move ``frame``: those of the SRDF group where it lists any, else all."""
    support = [j for j in model.supports[model.frames[frame].parentJoint] if j > 0]
    chosen = [j for j in support if model.names[j] in set(listed)] if listed else support
    return [j for j in chosen if model.joints[j].nv == 1]


def load_robot(
    model: object,
    frame: Optional[str] = None,
    points: Optional[dict[str, tuple[float, ...]]] = None,
    length_unit: str = "m",
) -> SerialArm:
    """The :class:`~pm_dhj.engines.serial.SerialArm` of ``erd:NAME``.

    Parameters
    ----------
    model : str
        ``erd:ur5``, ``erd:panda``, ... (``pm-dhj robots`` lists them).
    frame : str, optional
        End-effector frame (default: the SRDF end effector, else the last frame).
    points : dict name -> (3,), optional
        Points in that frame, SI (default: the scaled triangle, see :data:`POINT_SHARE`).
    length_unit : str
    """
    robot = robot_file(model)
    full = _build(robot)
    tree = _srdf_tree(robot.srdf)
    ee_link, group = _end_effector(tree)
    frame = frame or ee_link or full.frames[full.nframes - 1].name
    reference = _reference_configuration(robot, full)
    frame_id = frame_id_of(f"erd:{robot.name}", full, frame, "the end-effector frame")
    arm = _arm_joints(full, frame_id, _group_joints(tree, group))
    locked = [j for j in range(1, full.njoints) if j not in arm]
    try:
        reduced = pin.buildReducedModel(full, locked, reference) if locked else full
    except (RuntimeError, ValueError) as exc:
        raise ModelError(f"erd:{robot.name}: cannot lock the joints off the arm: {exc}") from None
    q_ref = np.array([reference[full.joints[j].idx_q] for j in arm])
    source = f"{PREFIX}{robot.name}"
    return SerialArm.build(
        name=robot.name,
        source=source,
        model=reduced,
        frame=frame,
        frame_id=frame_id_of(source, reduced, frame, "the end-effector frame"),
        points=points,
        q_reference=q_ref,
        full_reference=reference,
        point_share=POINT_SHARE,
        default_selection=DEFAULT_ARM_SELECTION,
        length_unit=length_unit,
        package_dirs=(str(robots_folder().parents[1]),),
        urdf=robot.urdf,
        rebuild=partial(_rebuild, source, frame, points),
    )


def _rebuild(model, frame, points, length_unit):
    return load_robot(model, frame, points, length_unit)


def _build(robot):
    with captured_native_stderr() as messages:
        try:
            return pin.buildModelFromUrdf(str(robot.urdf))
        except (RuntimeError, ValueError) as exc:
            error = exc
    detail = next((m for m in messages if m.startswith("Error:")), str(error))
    raise ModelError(f"erd:{robot.name}: Pinocchio cannot read {robot.urdf.name}: {detail}")


def robot_rows() -> list[tuple[str, str, int, str, Path]]:
    """One row per example-robot-data URDF: name, file, default frame, arm DoF, a note."""
    rows = []
    for robot in available_robots().values():
        try:
            arm = load_robot(PREFIX + robot.name)
            rows.append((robot.name, arm.frame, arm.n_joints, arm.usability, robot.urdf))
        except (ModelError, InputError, RuntimeError, ValueError) as exc:
            rows.append((robot.name, "-", 0, f"not loadable: {str(exc)[:60]}", robot.urdf))
    return rows


__all__ = [
    "CLOSED_LOOP_ROBOTS",
    "DEFAULT_ARM_SELECTION",
    "closed_loop_path",
    "is_serial_robot",
    "POINT_SHARE",
    "RobotFile",
    "available_robots",
    "is_robot_name",
    "load_robot",
    "robot_file",
    "robot_rows",
]
