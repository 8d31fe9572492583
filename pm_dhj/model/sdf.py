"""Model stage, SDFormat: an SDF ``<model>`` with closed loops -> Pinocchio model and loops.

The installed Pinocchio has no SDF parser; this reader is built on lxml.

SDF's pose semantics (SDFormat 1.4 to 1.10):

* a ``<pose>`` is ``x y z roll pitch yaw`` (R = Rz(yaw) Ry(pitch) Rx(roll)), in degrees with
  ``degrees="true"``, or ``x y z qx qy qz qw`` with ``rotation_format="quat_xyzw"``;
* it is relative to the frame named by ``relative_to`` (SDF 1.7+) or ``frame`` (SDF 1.5);
  else a link's to the model frame, a joint's to its child link, a ``<frame>``'s to the
  frame it is ``attached_to`` (default the model frame);
* a joint's ``<axis><xyz>`` is in the joint frame, or in the model frame with
  ``<use_parent_model_frame>1`` (SDF 1.5-1.6), or in the frame named by ``expressed_in``.

The file describes the mechanism assembled: every joint value is 0 at the poses written.
Joints are read in file order; a joint whose child already has a parent **closes a loop**:
a ``ball`` becomes a point anchor (``pin.PointAnchorConstraintModel``), a ``fixed`` one a
frame anchor, any other type a joint on the parent side carrying a massless body welded to
the child (a frame anchor). A root link with no joint to ``world`` floats: it gets a
free-flyer joint ``root_joint`` (the task key ``fixed_base: true`` removes it). Joint types:
``revolute``, ``continuous``, ``prismatic``, ``ball``, ``universal`` (two revolute joints,
``NAME`` and ``NAME.axis2``, through a massless body) and ``fixed``; others are refused with
a one-line error naming the joint.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional

import numpy as np
import pinocchio as pin
from lxml import etree

from ..errors import ModelError
from ..validate import MAX_SI
from .format import read_urdf_tree

if TYPE_CHECKING:  # annotations only
    from lxml.etree import _Element
    from pinocchio.pinocchio_pywrap_default import SE3

    from pm_dhj.annotations import PathLike


MODEL_FRAME = "__model__"
JOINT_TYPES = ("revolute", "continuous", "prismatic", "ball", "universal", "fixed")
ROOT_JOINT = "root_joint"
SECOND_AXIS = ".axis2"


def is_sdf(path: Path) -> bool:
    """True for a file whose root element is ``<sdf>``."""
    path = Path(path)
    if not path.is_file():
        return False
    try:
        for _, element in etree.iterparse(str(path), events=("start",)):
            return element.tag == "sdf"
    except etree.XMLSyntaxError:
        return False
    return False


@dataclass
class SdfModel:
    """What the reader hands to :func:`pm_dhj.from_pinocchio`: the SI Pinocchio model, its
    loop constraints (named after the closing joints) and facts for messages."""

    name: str
    model: pin.Model
    constraint_models: list
    floating: bool
    limited: tuple = ()
    """Names of the joints with both position bounds."""
    notes: list = field(default_factory=list)


def read_sdf(path: Path) -> SdfModel:
    """The :class:`SdfModel` of the SDF file at ``path`` (its first ``<model>``); a
    ModelError names the file and the element for anything it cannot take."""
    path = Path(path)
    root = read_urdf_tree(path).getroot()
    if root.tag != "sdf":
        raise ModelError(f"{path}: root element is <{root.tag}>, not <sdf>")
    models = root.findall("model")
    if not models:
        raise ModelError(f"{path}: no <model> in the SDF (a <world> file is not a robot)")
    element = models[0]
    if element.find("model") is not None or element.find("include") is not None:
        raise ModelError(
            f"{path}: <model {element.get('name')!r}> nests models or includes; "
            "give the SDF of one model"
        )
    return _Reader(path, element).build()


def _numbers(path, element, text, count):
    try:
        values = [float(v) for v in (text or "").split()]
    except ValueError:
        values = None
    if values is None or len(values) not in count or not np.all(np.isfinite(values)):
        raise ModelError(
            f"{path}:{element.sourceline}: <{element.tag}> {text!r} is not "
            f"{' or '.join(map(str, count))} finite numbers"
        )
    return values


def parse_pose(path: PathLike, element: Optional[_Element]) -> tuple[Any, ...]:
    """An SE3 of a ``<pose>`` element (None: identity) and the frame it is relative to."""
    if element is None:
        return pin.SE3.Identity(), None
    quat = element.get("rotation_format") == "quat_xyzw"
    values = _numbers(path, element, element.text, (7,) if quat else (0, 6))
    if not values:
        return pin.SE3.Identity(), element.get("relative_to") or element.get("frame") or None
    xyz = np.array(values[:3])
    if np.max(np.abs(xyz)) > MAX_SI:
        raise ModelError(f"{path}:{element.sourceline}: <pose> beyond {MAX_SI:g} m: {values}")
    if quat:
        rotation = pin.Quaternion(values[6], *values[3:6]).normalized().matrix()
    else:
        angles = np.array(values[3:])
        if element.get("degrees") == "true":
            angles = np.deg2rad(angles)
        rotation = pin.rpy.rpyToMatrix(*angles)
    frame = element.get("relative_to") or element.get("frame") or None
    return pin.SE3(rotation, xyz), frame


class _Reader:
    """One pass over a ``<model>``: frames resolved to world placements, then the tree,
    then the loops."""

    def __init__(self, path: Path, element: _Element) -> None:
        self.path = path
        self.element = element
        self.links = {e.get("name"): e for e in element.findall("link")}
        self.joints = [e for e in element.findall("joint")]
        self.frames = {e.get("name"): e for e in element.findall("frame")}
        self.joint_by_name = {e.get("name"): e for e in self.joints}
        self.world: dict = {}
        self.model = pin.Model()
        self.model.name = element.get("name") or path.stem
        self.carrier: dict = {}  # link -> Pinocchio joint id carrying it
        self.joint_world = {0: pin.SE3.Identity()}  # Pinocchio joint id -> its world placement
        self.limited: list = []
        if not self.links:
            raise ModelError(f"{path}: <model {self.model.name!r}> has no <link>")

    # --- frames ------------------------------------------------------------------------------

    def placement(self, name: Any, stack: tuple[Any, ...] = ()) -> SE3:
        """World placement of the frame ``name`` (link, joint, frame, ``__model__``, world)."""
        if name in (None, "", MODEL_FRAME):
            return self.placement_of_model()
        if name == "world":
            return pin.SE3.Identity()
        if name in self.world:
            return self.world[name]
        if name in stack:
            raise ModelError(f"{self.path}: the poses of {' -> '.join(stack)} form a cycle")
        element = next(
            (
                table[name]
                for table in (self.links, self.joint_by_name, self.frames)
                if name in table
            ),
            None,
        )
        if element is None:
            raise ModelError(
                f"{self.path}: a pose is relative to {name!r}, which is no link, joint or "
                "frame of the model"
            )
        local, relative = parse_pose(self.path, element.find("pose"))
        if relative is None:
            relative = self._default_relative(element)
        self.world[name] = self.placement(relative, (*stack, name)) * local
        return self.world[name]

    def _default_relative(self, element):
        if element.tag == "joint":
            return _text(self.path, element, "child")
        if element.tag == "frame":
            return element.get("attached_to") or MODEL_FRAME
        return MODEL_FRAME

    def placement_of_model(self) -> SE3:
        local, _ = parse_pose(self.path, self.element.find("pose"))
        return local

    # --- tree ----------------------------------------------------------------------------------

    def build(self) -> SdfModel:
        tree, loops = self._split()
        roots = [name for name in self.links if name not in tree]
        floating = False
        for name in roots:
            floating |= self._attach_root(name)
        for joint in self._ordered(tree, roots):
            self._attach(joint)
        constraints = [self._close(joint) for joint in loops]
        for name, element in self.frames.items():
            self._add_frame(name, element)
        return SdfModel(self.model.name, self.model, constraints, floating, tuple(self.limited))

    def _split(self):
        """Tree joints by child link, and the loop-closing joints (file order)."""
        tree: dict = {}
        loops: list = []
        for joint in self.joints:
            name = joint.get("name")
            kind = joint.get("type")
            if not name:
                raise ModelError(f"{self.path}:{joint.sourceline}: a <joint> has no name")
            if kind not in JOINT_TYPES:
                raise ModelError(
                    f"{self.path}: joint {name!r} of type {kind!r}: this reader takes "
                    f"{', '.join(JOINT_TYPES)}"
                )
            child = _text(self.path, joint, "child")
            parent = _text(self.path, joint, "parent")
            for link in (child, parent):
                if link != "world" and link not in self.links:
                    raise ModelError(
                        f"{self.path}: joint {name!r} names link {link!r}, which does not exist"
                    )
            if child == "world":
                raise ModelError(f"{self.path}: joint {name!r} has world as its child")
            (loops.append(joint) if child in tree else tree.__setitem__(child, joint))
        return tree, loops

    def _ordered(self, tree, roots):
        """Tree joints parent-first from the roots; a link no root reaches is an error."""
        children: dict = {}
        for child, joint in tree.items():
            children.setdefault(_text(self.path, joint, "parent"), []).append(joint)
        order, frontier, reached = [], [*roots, "world"], set(roots)
        while frontier:
            for joint in children.get(frontier.pop(0), []):
                order.append(joint)
                reached.add(_text(self.path, joint, "child"))
                frontier.append(_text(self.path, joint, "child"))
        lost = [name for name in self.links if name not in reached]
        if lost:
            raise ModelError(
                f"{self.path}: links {', '.join(lost[:5])} are not connected to a root link "
                "(their parent joints form a cycle)"
            )
        return order

    def _attach_root(self, name):
        """A root link: on a free flyer (it floats) unless the model is static. Returns
        whether it floats."""
        static = (self.element.findtext("static") or "").strip() in ("1", "true")
        world = self.placement(name)
        if static:
            self._append_body(name, 0)
            return False
        joint_name = ROOT_JOINT if ROOT_JOINT not in self.joint_by_name else f"{name}_root"
        jid = self.model.addJoint(0, pin.JointModelFreeFlyer(), world, joint_name)
        self.joint_world[jid] = world
        self.model.addJointFrame(jid, 0)
        self._append_body(name, jid)
        return True

    def _append_body(self, link, jid):
        self.carrier[link] = jid
        placement = self.joint_world[jid].inverse() * self.placement(link)
        self.model.appendBodyToJoint(jid, self._inertia(link), placement)
        self.model.addBodyFrame(link, jid, placement, self._joint_frame(jid))

    def _inertia(self, link):
        inertial = self.links[link].find("inertial")
        if inertial is None:
            return pin.Inertia.Zero()
        local, relative = parse_pose(self.path, inertial.find("pose"))
        mass = _scalar(self.path, inertial, "mass")
        tensor = inertial.find("inertia")
        values = {}
        for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            values[key] = _scalar(self.path, tensor, key) if tensor is not None else 0.0
        inertia = np.array(
            [
                [values["ixx"], values["ixy"], values["ixz"]],
                [values["ixy"], values["iyy"], values["iyz"]],
                [values["ixz"], values["iyz"], values["izz"]],
            ]
        )
        if relative not in (None, link):
            local = self.placement(link).inverse() * self.placement(relative) * local
        rotated = local.rotation @ inertia @ local.rotation.T
        if mass < 0 or np.linalg.eigvalsh(rotated).min() < -1e-12 * max(np.abs(rotated).max(), 1):
            raise ModelError(
                f"{self.path}: link {link!r}: its <inertial> is not physical (mass {mass:g}, "
                "inertia not positive semi-definite)"
            )
        return pin.Inertia(mass, local.translation, rotated)

    def _axis(self, joint, tag="axis"):
        name = joint.get("name")
        axis = joint.find(tag)
        xyz_element = axis.find("xyz") if axis is not None else None
        if xyz_element is None:
            raise ModelError(f"{self.path}: joint {name!r} has no <{tag}><xyz>")
        vector = np.array(_numbers(self.path, xyz_element, xyz_element.text, (3,)))
        if np.linalg.norm(vector) < 1e-12:
            raise ModelError(f"{self.path}: joint {name!r}: <{tag}><xyz> is the zero vector")
        expressed = xyz_element.get("expressed_in")
        if (axis.findtext("use_parent_model_frame") or "").strip() in ("1", "true"):
            expressed = MODEL_FRAME
        if expressed:
            rotation = self.placement(name).rotation.T @ self.placement(expressed).rotation
            vector = rotation @ vector
        return vector / np.linalg.norm(vector), axis

    def _limits(self, joint, axis_element, kind):
        """``(lower, upper)`` of the joint's ``<limit>`` (None where it has none)."""
        limit = axis_element.find("limit") if axis_element is not None else None
        if limit is None or kind == "continuous":
            return None
        try:
            lower, upper = float(limit.findtext("lower")), float(limit.findtext("upper"))
        except (TypeError, ValueError):
            return None
        if not (np.isfinite(lower) and np.isfinite(upper)) or lower > upper:
            return None
        return lower, upper

    def _add_joint(self, parent_jid, model_joint, placement_world, name, bounds=None):
        placement = self.joint_world[parent_jid].inverse() * placement_world
        if bounds is None:
            jid = self.model.addJoint(parent_jid, model_joint, placement, name)
        else:
            big = np.array([1e3])
            jid = self.model.addJoint(
                parent_jid,
                model_joint,
                placement,
                name,
                big,
                big,
                np.array([bounds[0]]),
                np.array([bounds[1]]),
            )
            self.limited.append(name)
        self.joint_world[jid] = placement_world
        self.model.addJointFrame(jid, self._joint_frame(parent_jid))
        return jid

    def _joint_frame(self, jid):
        """The frame of Pinocchio joint ``jid`` (the universe's for 0)."""
        return self.model.getFrameId(self.model.names[jid], pin.FrameType.JOINT) if jid else 0

    def _moving_joint(self, parent_jid, joint, world, name):
        """The Pinocchio joint(s) of an SDF joint at ``world``; returns the id of the last."""
        kind = joint.get("type")
        if kind == "ball":
            return self._add_joint(parent_jid, pin.JointModelSpherical(), world, name)
        axis, axis_element = self._axis(joint)
        bounds = self._limits(joint, axis_element, kind)
        if kind == "prismatic":
            model_joint = pin.JointModelPrismaticUnaligned(axis)
        else:
            model_joint = pin.JointModelRevoluteUnaligned(axis)
        jid = self._add_joint(parent_jid, model_joint, world, name, bounds)
        if kind == "universal":
            axis2, axis2_element = self._axis(joint, "axis2")
            second = pin.JointModelRevoluteUnaligned(axis2)
            jid = self._add_joint(
                jid,
                second,
                world,
                name + SECOND_AXIS,
                self._limits(joint, axis2_element, kind),
            )
        return jid

    def _attach(self, joint):
        name, kind = joint.get("name"), joint.get("type")
        parent, child = _text(self.path, joint, "parent"), _text(self.path, joint, "child")
        parent_jid = 0 if parent == "world" else self.carrier[parent]
        world = self.placement(name)
        if kind == "fixed":
            placement = self.joint_world[parent_jid].inverse() * world
            self.model.addFrame(pin.Frame(name, parent_jid, placement, pin.FrameType.FIXED_JOINT))
            self._append_body(child, parent_jid)
            return
        jid = self._moving_joint(parent_jid, joint, world, name)
        self._append_body(child, jid)

    def _close(self, joint):
        """The constraint model of a loop-closing joint (named after it)."""
        name, kind = joint.get("name"), joint.get("type")
        parent, child = _text(self.path, joint, "parent"), _text(self.path, joint, "child")
        world = self.placement(name)
        first = 0 if parent == "world" else self.carrier[parent]
        second = self.carrier[child]
        if first == second:
            raise ModelError(f"{self.path}: loop joint {name!r} joins two links of one body")
        placement1 = self.joint_world[first].inverse() * world
        placement2 = self.joint_world[second].inverse() * world
        if kind == "ball":
            cm = pin.PointAnchorConstraintModel(self.model, first, placement1, second, placement2)
        elif kind == "fixed":
            cm = pin.FrameAnchorConstraintModel(self.model, first, placement1, second, placement2)
        else:
            jid = self._moving_joint(first, joint, world, name)
            self.model.addBodyFrame(
                f"{name}.closure", jid, pin.SE3.Identity(), self._joint_frame(jid)
            )
            cm = pin.FrameAnchorConstraintModel(
                self.model, jid, pin.SE3.Identity(), second, placement2
            )
        cm.name = name
        return cm

    def _add_frame(self, name, element):
        attached = element.get("attached_to") or MODEL_FRAME
        link = attached
        seen = set()
        while link in self.frames and link not in seen:  # a frame attached to a frame
            seen.add(link)
            link = self.frames[link].get("attached_to") or MODEL_FRAME
        if link in self.joint_by_name:
            link = _text(self.path, self.joint_by_name[link], "child")
        jid = self.carrier.get(link, 0)
        placement = self.joint_world[jid].inverse() * self.placement(name)
        self.model.addFrame(pin.Frame(name, jid, placement, pin.FrameType.OP_FRAME))


def _scalar(path, parent, tag):
    """The number in ``parent``'s child ``tag`` (0 where absent); a ModelError names it."""
    element = parent.find(tag)
    if element is None:
        return 0.0
    values = _numbers(path, element, element.text, (1,))
    if abs(values[0]) > MAX_SI**2:
        raise ModelError(f"{path}:{element.sourceline}: <{tag}> {values[0]:g} is not sane")
    return values[0]


def _text(path, element, tag):
    value = (element.findtext(tag) or "").strip()
    if not value:
        raise ModelError(f"{path}: joint {element.get('name')!r} has no <{tag}>")
    return value


__all__ = ["SdfModel", "is_sdf", "parse_pose", "read_sdf"]
