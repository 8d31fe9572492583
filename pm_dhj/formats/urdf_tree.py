"""Model stage, the URDF tree: the reading and validation of a file's standard part.

:func:`check_standard_part` applies yourdfpy's rules to the lxml tree without importing
yourdfpy (and trimesh and SciPy with it): what ``load`` runs on a user's file.
:func:`read_standard_part` is yourdfpy's own reading, for the MJCF path and the tests.

Before Pinocchio builds a model, the standard URDF part is parsed and validated by yourdfpy
(``URDF.validate``: required names, joint types, limits), then its links and joints are checked
as a tree: every joint names a parent and a child that are links, no link is the child of two
joints, and there is exactly one root. Each problem is a one-line :class:`ModelError` naming the
file and the joint or links, instead of urdfdom's message on stderr.
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING, Any

import numpy as np

from pm_dhj.core.errors import ModelError

if TYPE_CHECKING:  # annotations only
    from pathlib import Path

    from lxml.etree import _ElementTree
    from yourdfpy import URDF
    from yourdfpy.urdf import Robot


def _required_links(path, tree):
    """yourdfpy's parser fails with an AttributeError on a joint without ``<parent>`` or
    ``<child>``: name that joint first."""
    for joint in tree.getroot().findall("joint"):
        for tag in ("parent", "child"):
            element = joint.find(tag)
            if element is None or not element.get("link"):
                raise ModelError(
                    f"{path}:{joint.sourceline}: joint {joint.get('name')!r} has no <{tag} "
                    "link=...>"
                )


def read_standard_part(path: Path, tree: _ElementTree) -> tuple[URDF, list[str]]:
    """The yourdfpy :class:`~yourdfpy.URDF` of the file, validated, and the warnings of its
    validation; a ModelError for a broken file.

    yourdfpy's incomplete-element findings (e.g. a ``<limit>`` without ``upper``, which
    urdfdom reads as 0 and real files such as Gepetto's contain) are warnings; malformed,
    broken-reference and unsupported ones are errors.
    """
    import yourdfpy  # heavy (trimesh, networkx): only where a file is validated

    _required_links(path, tree)
    try:
        # non-finite numbers make trimesh warn while parsing; they are refused by name later
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore", RuntimeWarning)
            urdf = yourdfpy.URDF.load(
                str(path), build_scene_graph=False, load_meshes=False, load_collision_meshes=False
            )
    except Exception as exc:  # yourdfpy's parser raises IndexError, ValueError, ... on bad text
        detail = str(exc) or type(exc).__name__
        raise ModelError(f"{path}: yourdfpy cannot read the URDF: {detail}") from None
    found: list = []

    def collect(errors):
        found.extend(errors)
        return not errors

    urdf.validate(validation_fn=collect)
    errors = [e for e in found if not isinstance(e, yourdfpy.URDFIncompleteError)]
    if errors:
        raise ModelError(f"{path}: invalid URDF (yourdfpy): {errors[0]}")
    check_tree(path, urdf.robot)
    return urdf, [f"yourdfpy: {e}" for e in found if e not in errors]


JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
"""The joint types of the URDF specification (and of yourdfpy's validation)."""

GEOMETRIES = ("box", "cylinder", "sphere", "mesh")


class _Names:
    """What :func:`check_tree` reads of a robot: its links' and joints' names and ends."""

    def __init__(self, links: list[Any], joints: list[Any]) -> None:
        self.links = links
        self.joints = joints


class _Named:
    def __init__(self, name: Any, parent: Any = None, child: Any = None) -> None:
        self.name, self.parent, self.child = name, parent, child


def check_standard_part(path: Path, tree: _ElementTree) -> list[str]:
    """Validate the standard URDF part of ``tree`` (the file's lxml tree) as
    :func:`read_standard_part` does, without importing yourdfpy (which imports trimesh and
    SciPy: about 1 s of every query on a user's file). Returns the warnings.

    yourdfpy's rules (``URDF.load`` then ``URDF.validate``): every number it reads parses
    (origins, axes, limits, inertials, geometry, colours, mimic, calibration, safety
    controller), the robot, links and joints have names, a visual or collision has one
    geometry of box/cylinder/sphere/mesh, a joint's type is one of :data:`JOINT_TYPES`; a
    missing ``<limit>`` (or its ``lower``/``upper``/``effort``/``velocity``) of a joint is a
    warning, as yourdfpy's incomplete-element findings are. Then :func:`check_tree`. The tests
    check that this agrees with yourdfpy file by file (``tests/model/test_tree.py``).
    """
    _required_links(path, tree)
    root = tree.getroot()
    warnings: list[str] = []

    def fail(element, detail):
        raise ModelError(f"{path}:{element.sourceline}: invalid URDF: {detail}")

    def numbers(element, attribute, default=None, count=None, commas=False):
        text = element.get(attribute, default)
        if text is None:
            return None
        items = str(text).replace(",", " ").split() if commas else str(text).split()
        try:
            values = [float(v) for v in items]
        except ValueError:
            fail(element, f"<{element.tag} {attribute}={text!r}>: not a number")
        if count is not None and len(values) != count:
            fail(element, f"<{element.tag} {attribute}={text!r}>: {count} numbers expected")
        return values

    def origin(parent):
        element = parent.find("origin")
        if element is not None:
            numbers(element, "xyz", "0 0 0", 3)
            numbers(element, "rpy", "0 0 0", 3)

    def required_name(element, what):
        name = element.get("name")
        if name is None:
            fail(element, f"a <{what}> without a name")
        if not name:
            warnings.append(f"The <{what}> tag misses a 'name' attribute.")
        return name

    def geometry(parent):
        element = parent.find("geometry")
        shapes = [] if element is None else [c for c in element if isinstance(c.tag, str)]
        if not shapes:
            fail(parent, f"<{parent.tag}> has no <geometry> shape (box, cylinder, sphere, mesh)")
        shape = shapes[0]
        if shape.tag not in GEOMETRIES:
            fail(shape, f"unknown geometry <{shape.tag}> (box, cylinder, sphere, mesh)")
        needed = {"box": ("size",), "cylinder": ("radius", "length"), "sphere": ("radius",)}
        for attribute in needed.get(shape.tag, ()):
            if shape.get(attribute) is None:
                fail(shape, f"<{shape.tag}> without {attribute}=")
            numbers(shape, attribute, commas=shape.tag == "box")
        if shape.tag == "mesh":
            numbers(shape, "scale", commas=True)

    def material(element):
        if element is not None and element.find("color") is not None:
            numbers(element.find("color"), "rgba", "1 1 1 1")

    if root.get("name") is None:
        fail(root, "<robot> without a name")
    if not root.get("name"):
        warnings.append("The <robot> tag misses a 'name' attribute.")
    links = []
    for link in root.findall("link"):
        links.append(_Named(required_name(link, "link")))
        inertial = link.find("inertial")
        if inertial is not None:
            origin(inertial)
            inertia = inertial.find("inertia")
            for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                if inertia is not None:
                    numbers(inertia, key, count=1)
            if inertial.find("mass") is not None:
                numbers(inertial.find("mass"), "value", count=1)
        for part in link.findall("visual") + link.findall("collision"):
            geometry(part)
            origin(part)
            material(part.find("material"))
    joints = []
    for joint in root.findall("joint"):
        name = required_name(joint, "joint")
        kind = joint.get("type")
        if kind is None or kind == "":
            warnings.append(
                "The <joint> tag misses a 'type' attribute or value is not part of allowed "
                f"values [{', '.join(JOINT_TYPES)}]."
            )
        if kind is not None and kind not in JOINT_TYPES:
            fail(joint, f"joint {name!r}: type {kind!r} is not one of {', '.join(JOINT_TYPES)}")
        origin(joint)
        for tag, attributes in (
            ("axis", ("xyz",)),
            ("limit", ("effort", "velocity", "lower", "upper")),
            ("mimic", ("multiplier", "offset")),
            ("calibration", ("rising", "falling")),
            ("safety_controller", ("soft_lower_limit", "soft_upper_limit", "k_position",
                                   "k_velocity")),
        ):  # fmt: skip
            element = joint.find(tag)
            for attribute in attributes if element is not None else ():
                numbers(element, attribute, count=None if tag == "axis" else 1)
        limit = joint.find("limit")
        if kind in ("revolute", "prismatic"):
            if limit is None:
                warnings.append("The <limit> of a (prismatic, revolute) joint is missing.")
            else:
                for bound in ("upper", "lower"):
                    if limit.get(bound) is None:
                        warnings.append(f"Tag <limit> of joint is missing attribute '{bound}'.")
        if limit is not None:
            for key in ("effort", "velocity"):
                if limit.get(key) is None:
                    warnings.append(f"Tag <limit> of joint is missing attribute '{key}'.")
        joints.append(
            _Named(name, joint.find("parent").get("link"), joint.find("child").get("link"))
        )
    for element in root.findall("material"):
        material(element)
    check_tree(path, _Names(links, joints))
    return [f"URDF: {w}" for w in warnings]


def check_tree(path: Path, robot: Robot) -> None:
    """Links and joints of a yourdfpy ``Robot`` form one tree; else a ModelError naming them."""
    links = {link.name for link in robot.links}
    parents: dict[str, str] = {}
    for joint in robot.joints:
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in links:
                raise ModelError(
                    f"{path}: joint {joint.name!r} names {role} link {link!r}, which is not "
                    "defined (a dangling joint)"
                )
        if joint.child in parents:
            raise ModelError(
                f"{path}: link {joint.child!r} is the child of two joints "
                f"({parents[joint.child]!r} and {joint.name!r}); close loops with pm:loop"
            )
        parents[joint.child] = joint.name
    roots = sorted(links - set(parents))
    if len(roots) != 1:
        raise ModelError(
            f"{path}: the links form {len(roots)} trees, not one (roots: "
            f"{', '.join(roots) or 'none: a cycle'}); join them with joints"
        )


__all__ = ["JOINT_TYPES", "check_standard_part", "check_tree", "read_standard_part"]
