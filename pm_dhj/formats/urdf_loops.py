"""Formats, ``pm:`` URDF: the closed-loop declarations that ride along in a URDF.

Two layouts are read (the second by :mod:`pm_dhj.formats.gepetto`):

* **pm_dhj format** — inside the URDF, in the namespace :data:`NS` that ordinary URDF tools
  ignore::

      <pm:parallel_manipulator platform="platform" motion="TyTzRxRy"
                               selection="y@(1,3); z@1; z@2; z@3">
        <pm:actuated joint="slider_1"/>
        <pm:loop name="sph_1" type="spherical">        <!-- or "rigid" (6D weld), or
                                                            "revolute" axis="0 0 1" (a pin) -->
          <pm:frame link="rod_1" xyz="0.25 0 0.64"/>   <!-- closure point on each side -->
          <pm:frame link="platform" xyz="0.2 0 0"/>    <!-- link= or frame= (any frame) -->
        </pm:loop>
        <pm:point name="B1" link="platform" xyz="0.2 0 0"/>
        <pm:home x="0" y="0" z="0.15" rx="0" ry="0" rz="0">
          <pm:joint name="slider_1" value="-0.49"/>
        </pm:home>
      </pm:parallel_manipulator>

* **Gepetto "URDF + YAML"** (``robot.yaml`` beside ``robot.urdf``): ``closed_loop`` (pairs of
  frame names), ``type`` (``6d`` rigid / ``3d`` spherical) and ``name_mot`` (actuated joints).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from lxml import etree

from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.errors import ModelError
from pm_dhj.core.validate import MAX_SI
from pm_dhj.formats.files import (
    format_number,
    format_numbers,
    numbers_at_stated_precision,
    read_urdf_tree,
)
from pm_dhj.formats.gepetto import read_gepetto_yaml
from pm_dhj.formats.loops import ClosedLoopSpec, LoopSide, LoopSpec
from pm_dhj.mechanism.task import CLOSURE_TOLERANCE, ConeSpec, PointSpec, Task

if TYPE_CHECKING:  # annotations only
    from lxml.etree import _ElementTree


NS = "https://github.com/pm-dhj/closed-loop-urdf"
NSMAP = {"pm": NS}


def read_spec(path: Path, tree: _ElementTree) -> tuple[Task, ClosedLoopSpec]:
    """The task and the loops the URDF at ``path`` declares: in-file, else a Gepetto YAML
    beside it (a task file completes them:
    :func:`~pm_dhj.formats.task_file.with_task_sidecar`)."""
    path = Path(path)
    root = tree.getroot()
    if root.tag != "robot":
        raise ModelError(f"{path}: root element is <{root.tag}>, not <robot>")
    ext = root.findall(f"{{{NS}}}parallel_manipulator")
    if len(ext) > 1:
        raise ModelError(f"{path}: more than one <pm:parallel_manipulator> element")
    if ext:
        return _read_pm(path, ext[0])
    for yaml_path in (path.with_suffix(".yaml"), path.with_name("robot.yaml")):
        if yaml_path.exists():
            return read_gepetto_yaml(yaml_path)
    raise ModelError(
        f"{path}: no closed-loop declaration (<pm:parallel_manipulator> in the file, or a "
        f"Gepetto {path.with_suffix('.yaml').name} beside it)"
    )


def _where(path, element):
    return f"{path}:{element.sourceline}: <{etree.QName(element).localname}>"


def _floats(path, element, name, count, default=None):
    text = element.get(name)
    if text is None:
        if default is None:
            raise ModelError(f"{_where(path, element)} lacks the attribute {name!r}")
        return default
    try:
        values = tuple(float(v) for v in text.split())
    except ValueError:
        raise ModelError(
            f"{_where(path, element)}: {name}={text!r} is not {count} numbers"
        ) from None
    if len(values) != count or not np.all(np.isfinite(values)):
        raise ModelError(f"{_where(path, element)}: {name}={text!r} is not {count} finite numbers")
    if np.max(np.abs(values)) > MAX_SI:
        raise ModelError(
            f"{_where(path, element)}: {name}={text!r} is beyond {MAX_SI:g} (SI units)"
        )
    return values


def _required(path, element, name):
    value = element.get(name)
    if not value:
        raise ModelError(f"{_where(path, element)} lacks the attribute {name!r}")
    return value


def _side(path, element):
    frame = element.get("link") or element.get("frame")
    if not frame:
        raise ModelError(f"{_where(path, element)} needs link= or frame=")
    return LoopSide(
        frame,
        _floats(path, element, "xyz", 3, (0.0, 0.0, 0.0)),
        _floats(path, element, "rpy", 3, (0.0, 0.0, 0.0)),
    )


def _read_loop(path, element):
    name = _required(path, element, "name")
    kind = element.get("type", "spherical")
    if kind not in ("spherical", "rigid", "revolute"):
        raise ModelError(
            f"{_where(path, element)} {name!r}: type {kind!r} is not spherical, revolute or rigid"
        )
    sides = element.findall(f"{{{NS}}}frame")
    if len(sides) != 2:
        raise ModelError(
            f"{_where(path, element)} {name!r}: needs exactly two <pm:frame>, has {len(sides)}"
        )
    axis = _floats(path, element, "axis", 3, (0.0, 0.0, 1.0))
    if kind != "revolute" and element.get("axis") is not None:
        raise ModelError(f'{_where(path, element)} {name!r}: axis= is for type="revolute"')
    if not np.linalg.norm(axis) > 0:
        raise ModelError(f"{_where(path, element)} {name!r}: axis is the zero vector")
    return LoopSpec(name, kind, tuple(_side(path, s) for s in sides), axis)


def _read_cone(path, element):
    """``<pm:cone name= link1= along= link2= axis= half_angle=>`` (half-angle in rad, or with
    a ``deg`` suffix) -> :class:`ConeSpec`."""
    name = _required(path, element, "name")
    text = _required(path, element, "half_angle").strip()
    try:
        half = np.radians(float(text[:-3])) if text.endswith("deg") else float(text)
    except ValueError:
        half = np.nan
    if not 0.0 < half <= np.pi:
        raise ModelError(
            f"{_where(path, element)} {name!r}: half_angle={text!r} is not an angle in (0, 180deg]"
        )
    vectors = []
    for key in ("along", "axis"):
        v = np.array(_floats(path, element, key, 3, (0.0, 0.0, 1.0)))
        if not np.linalg.norm(v) > 0:
            raise ModelError(f"{_where(path, element)} {name!r}: {key} is the zero vector")
        vectors.append(tuple(v / np.linalg.norm(v)))
    return ConeSpec(
        name,
        _required(path, element, "link1"),
        vectors[0],
        _required(path, element, "link2"),
        vectors[1],
        float(half),
    )


def _read_home(path, ext):
    home = ext.find(f"{{{NS}}}home")
    if home is None:
        return None, {}
    pose = tuple(_floats(path, home, k, 1, (0.0,))[0] for k in POSE_COORDS)
    joints = {}
    for j in home.findall(f"{{{NS}}}joint"):
        joints[_required(path, j, "name")] = _floats(path, j, "value", 1)[0]
    return pose, joints


def _read_pm(path, ext):
    loops = tuple(_read_loop(path, e) for e in ext.findall(f"{{{NS}}}loop"))
    names = [lp.name for lp in loops]
    if len(set(names)) != len(names):
        raise ModelError(f"{_where(path, ext)}: two loops share a name")
    actuated = tuple(_required(path, e, "joint") for e in ext.findall(f"{{{NS}}}actuated"))
    points = tuple(
        PointSpec(
            _required(path, e, "name"),
            e.get("link") or _required(path, e, "frame"),
            _floats(path, e, "xyz", 3),
        )
        for e in ext.findall(f"{{{NS}}}point")
    )
    home_pose, home_joints = _read_home(path, ext)
    cones = tuple(_read_cone(path, e) for e in ext.findall(f"{{{NS}}}cone"))
    locked = tuple(_required(path, e, "joint") for e in ext.findall(f"{{{NS}}}locked"))
    tolerance = ext.get("closure_tolerance")
    task = Task(
        actuated=actuated,
        platform=ext.get("platform"),
        points=points,
        motion=ext.get("motion"),
        selection=ext.get("selection"),
        home_pose=home_pose,
        home_q=home_joints,
        locked=locked,
        fixed_base=_flag(path, ext, "fixed_base"),
        closure_tolerance=(
            _floats(path, ext, "closure_tolerance", 1)[0] if tolerance is not None else 0.0
        )
        or CLOSURE_TOLERANCE,
        cones=cones,
    )
    return task, ClosedLoopSpec(source=str(path), loops=loops)


def _flag(path, element, name):
    text = (element.get(name) or "false").strip().lower()
    if text not in ("true", "false", "1", "0"):
        raise ModelError(f"{_where(path, element)}: {name}={text!r} is not true or false")
    return text in ("true", "1")


__all__ = [
    "NS",
    "NSMAP",
    "format_number",
    "format_numbers",
    "numbers_at_stated_precision",
    "read_spec",
    "read_urdf_tree",
]
