"""Model stage, SDFormat: an SDF ``<model>`` with closed loops -> Pinocchio model and loops.

The installed Pinocchio has no SDF parser; this reader is built on lxml.

SDF's pose semantics (SDFormat 1.4 to 1.10):

* a ``<pose>`` is ``x y z roll pitch yaw`` (R = Rz(yaw) Ry(pitch) Rx(roll)), in degrees with
  ``degrees="true"``, or ``x y z qx qy qz qw`` with ``rotation_format="quat_xyzw"``;
* it is relative to the frame named by ``relative_to`` (SDF 1.7+) or ``frame`` (SDF 1.5);
  else a link's to the model frame, a joint's to its child link, a ``<frame>``'s to the
  frame it is ``attached_to`` (default the model frame, which moves with the model's
  ``canonical_link``, by default its first link);
* a joint's ``<axis><xyz>`` is, by the file's ``<sdf version>``: in the **model frame** in
  SDF 1.4 and before (libsdformat's 1.4 -> 1.5 conversion writes ``use_parent_model_frame``
  true on every axis); in SDF 1.5-1.6 in the joint frame, or the model frame with
  ``<use_parent_model_frame>true``; in SDF 1.7+ in the joint frame, or in the frame named by
  ``<xyz expressed_in=...>``. An element of another version's form (``use_parent_model_frame``
  true in 1.7+, ``expressed_in`` before 1.7) is refused, naming the joint: its meaning would
  be guessed;
* names are unique: a second link, joint or frame of one name (or a frame named as a link) is
  refused naming it, and so is a second ``<model>`` of one name.

The file describes the mechanism assembled: every joint value is 0 at the poses written.
Joints are read in file order; a joint whose child already has a parent **closes a loop**:
a ``ball`` becomes a point anchor (``pin.PointAnchorConstraintModel``), a ``fixed`` one a
frame anchor, any other type a joint on the parent side carrying a massless body welded to
the child (a frame anchor). A root link with no joint to ``world`` floats: it gets a
free-flyer joint ``root_joint`` (the task key ``fixed_base: true`` removes it). Joint types:
``revolute``, ``continuous``, ``prismatic``, ``ball``, ``universal`` and ``revolute2`` (two
revolute joints, ``NAME`` about ``<axis>`` on the parent side and ``NAME.axis2`` about
``<axis2>`` after it, through a massless body) and ``fixed``; others are refused with a
one-line error naming the joint. A file that declares entities is refused naming them (an
external one is never fetched, an internal one never expanded).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Optional

import numpy as np
import pinocchio as pin
from lxml import etree

from pm_dhj.core.errors import ModelError
from pm_dhj.formats.files import read_urdf_tree
from pm_dhj.formats.loops import loop_constraint, same_body, unknown_frame
from pm_dhj.formats.sdf_file import (
    MODEL_FRAME,
    axis_frame,
    numbers,
    parse_pose,
    refuse_duplicates,
    refuse_entities,
    scalar,
    sdf_version,
    text_of,
)

if TYPE_CHECKING:  # annotations only
    from lxml.etree import _Element
    from pinocchio.pinocchio_pywrap_default import SE3


JOINT_TYPES = ("revolute", "continuous", "prismatic", "ball", "universal", "revolute2", "fixed")
TWO_AXES = ("universal", "revolute2")
RESERVED = ("world", MODEL_FRAME)
ROOT_JOINT = "root_joint"
SECOND_AXIS = ".axis2"


def is_sdf(path: Path) -> bool:
    """True for a file whose root element is ``<sdf>``."""
    path = Path(path)
    if not path.is_file():
        return False
    try:
        for _, element in etree.iterparse(
            str(path), events=("start",), resolve_entities=False, load_dtd=False, no_network=True
        ):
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
    tree = read_urdf_tree(path)
    refuse_entities(path, tree)
    root = tree.getroot()
    if root.tag != "sdf":
        raise ModelError(f"{path}: root element is <{root.tag}>, not <sdf>")
    version = sdf_version(path, root)
    models = root.findall("model")
    if not models:
        raise ModelError(f"{path}: no <model> in the SDF (a <world> file is not a robot)")
    refuse_duplicates(path, "<sdf>", [("model", m) for m in models])
    element = models[0]
    if element.find("model") is not None or element.find("include") is not None:
        raise ModelError(
            f"{path}: <model {element.get('name')!r}> nests models or includes; "
            "give the SDF of one model"
        )
    return _Reader(path, element, version).build()


class _Reader:
    """One pass over a ``<model>``: frames resolved to world placements, then the tree,
    then the loops."""

    def __init__(self, path: Path, element: _Element, version: tuple[int, int] = (1, 7)) -> None:
        self.path = path
        self.element = element
        self.version = version
        named = [(e.tag, e) for e in element if e.tag in ("link", "joint", "frame")]
        where = f"<model {element.get('name')!r}>"
        refuse_duplicates(path, where, named)
        for kind, item in named:
            if item.get("name") in RESERVED:
                raise ModelError(
                    f"{path}:{item.sourceline}: {where} has a <{kind}> named "
                    f"{item.get('name')!r}, a name SDF reserves"
                )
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

    def placement(self, name: Optional[str]) -> SE3:
        """World placement of the frame ``name`` (link, joint, frame, ``__model__``, world).

        Resolved iteratively (a chain of ``relative_to`` may be as long as the model); a
        cycle is a one-line ModelError naming its frames."""
        chain: list = []  # (name, local pose) from ``name`` down to a resolved frame
        on_chain: set = set()
        current = name
        while True:
            if current in (None, "", MODEL_FRAME):
                base = self.placement_of_model()
                break
            if current == "world":
                base = pin.SE3.Identity()
                break
            if current in self.world:
                base = self.world[current]
                break
            if current in on_chain:
                cycle = [n for n, _ in chain]
                cycle = cycle[cycle.index(current) :] + [current]
                shown = " -> ".join(cycle[:8]) + (" -> ..." if len(cycle) > 8 else "")
                raise ModelError(f"{self.path}: the poses of {shown} form a cycle")
            element = self._named(current)
            local, relative = parse_pose(self.path, element.find("pose"))
            if relative is None:
                relative = self._default_relative(element)
            chain.append((current, local))
            on_chain.add(current)
            current = relative
        for frame, local in reversed(chain):
            base = base * local
            self.world[frame] = base
        return base

    def _named(self, name):
        """The link, joint or frame element named ``name``; a ModelError where none is."""
        for table in (self.links, self.joint_by_name, self.frames):
            if name in table:
                return table[name]
        raise ModelError(
            f"{self.path}: a pose is relative to {name!r}, which is no link, joint or "
            "frame of the model"
        )

    def _default_relative(self, element):
        if element.tag == "joint":
            return text_of(self.path, element, "child")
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
            child = text_of(self.path, joint, "child")
            parent = text_of(self.path, joint, "parent")
            for link in (child, parent):
                if link != "world" and link not in self.links:
                    if child in tree:  # a loop-closing joint: the one wording of every reader
                        raise unknown_frame(self.path, name, link, self.links, "link")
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
            children.setdefault(text_of(self.path, joint, "parent"), []).append(joint)
        order, frontier, reached = [], [*roots, "world"], set(roots)
        while frontier:
            for joint in children.get(frontier.pop(0), []):
                order.append(joint)
                reached.add(text_of(self.path, joint, "child"))
                frontier.append(text_of(self.path, joint, "child"))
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

        def taken(joint):  # no set of every name per root: a file of many roots stays linear
            return joint in self.joint_by_name or self.model.existJointName(joint)

        joint_name = ROOT_JOINT if not taken(ROOT_JOINT) else f"{name}_root"
        if taken(joint_name):
            raise ModelError(
                f"{self.path}: root link {name!r} floats, but the name of its free joint "
                f"{joint_name!r} is taken by a joint of the model"
            )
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
        mass = scalar(self.path, inertial, "mass")
        tensor = inertial.find("inertia")
        values = {}
        for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
            values[key] = scalar(self.path, tensor, key) if tensor is not None else 0.0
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
        """The unit axis of ``joint``'s ``<tag>`` in its joint frame, and the element.

        The frame ``<xyz>`` is written in follows the file's version (module docstring)."""
        name = joint.get("name")
        axis = joint.find(tag)
        xyz_element = axis.find("xyz") if axis is not None else None
        if xyz_element is None:
            raise ModelError(f"{self.path}: joint {name!r} has no <{tag}><xyz>")
        vector = np.array(numbers(self.path, xyz_element, xyz_element.text, (3,)))
        if np.linalg.norm(vector) < 1e-12:
            raise ModelError(f"{self.path}: joint {name!r}: <{tag}><xyz> is the zero vector")
        expressed = axis_frame(self.path, self.version, joint, tag, axis, xyz_element)
        if expressed not in (None, name):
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
        if self.model.existJointName(name) or name in self.links or name in self.frames:
            raise ModelError(
                f"{self.path}: the joint {name!r} this reader makes (of a two-axis joint, or a "
                "floating root) has the name of another element of the model"
            )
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
        if kind in TWO_AXES:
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
        parent, child = text_of(self.path, joint, "parent"), text_of(self.path, joint, "child")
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
        parent, child = text_of(self.path, joint, "parent"), text_of(self.path, joint, "child")
        world = self.placement(name)
        first = 0 if parent == "world" else self.carrier[parent]
        second = self.carrier[child]
        if first == second:
            raise same_body(self.path, name)
        placement1 = self.joint_world[first].inverse() * world
        placement2 = self.joint_world[second].inverse() * world
        if kind in ("ball", "fixed"):
            loop = "spherical" if kind == "ball" else "rigid"
            sides = ((first, placement1), (second, placement2))
            return loop_constraint(self.path, self.model, name, loop, sides)
        jid = self._moving_joint(first, joint, world, name)
        if f"{name}.closure" in self.links or f"{name}.closure" in self.frames:
            raise ModelError(
                f"{self.path}: loop joint {name!r}: the body this reader makes for it, "
                f"{name + '.closure'!r}, has the name of another element of the model"
            )
        self.model.addBodyFrame(f"{name}.closure", jid, pin.SE3.Identity(), self._joint_frame(jid))
        sides = ((jid, pin.SE3.Identity()), (second, placement2))
        return loop_constraint(self.path, self.model, name, "rigid", sides)

    def _add_frame(self, name, element):
        link = element.get("attached_to") or MODEL_FRAME
        chain = [name]
        while link in self.frames:  # a frame attached to a frame
            if link in chain:
                cycle = " -> ".join([*chain[chain.index(link) :], link][:8])
                raise ModelError(f"{self.path}: the frames {cycle} are attached in a cycle")
            chain.append(link)
            link = self.frames[link].get("attached_to") or MODEL_FRAME
        if link in self.joint_by_name:
            link = text_of(self.path, self.joint_by_name[link], "child")
        if link == MODEL_FRAME:  # the model frame is attached to the canonical link
            link = self._canonical_link()
        if link != "world" and link not in self.links:
            raise ModelError(
                f"{self.path}: frame {chain[-1]!r} is attached to {link!r}, which is no link, "
                "joint or frame of the model"
            )
        jid = self.carrier.get(link, 0)
        placement = self.joint_world[jid].inverse() * self.placement(name)
        self.model.addFrame(pin.Frame(name, jid, placement, pin.FrameType.OP_FRAME))

    def _canonical_link(self):
        """The link the model frame is attached to: ``canonical_link``, else the first."""
        name = self.element.get("canonical_link") or next(iter(self.links))
        if name not in self.links:
            raise ModelError(
                f"{self.path}: <model {self.model.name!r}> names canonical_link {name!r}, which "
                "is no link of the model"
            )
        return name


__all__ = ["SdfModel", "is_sdf", "parse_pose", "read_sdf", "refuse_entities", "sdf_version"]
