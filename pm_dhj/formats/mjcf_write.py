"""Formats, MJCF writer: a loaded closed-loop URDF as an MJCF (``pm-dhj model --format mjcf``).

:func:`mjcf_text` places every body at the home configuration and makes every joint's ``ref``
its home value, so that MuJoCo's (and Pinocchio's) ``qpos0`` is the home and the loops'
anchors match the URDF's; the task goes into ``<custom>`` as
:mod:`pm_dhj.formats.mjcf_read` reads it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from lxml import etree

from pm_dhj.core.errors import ModelError
from pm_dhj.formats.files import format_numbers, read_urdf_tree
from pm_dhj.formats.mjcf_read import PM
from pm_dhj.formats.task_file import with_task_sidecar
from pm_dhj.formats.urdf_loops import read_spec
from pm_dhj.formats.urdf_tree import read_standard_part

if TYPE_CHECKING:  # annotations only
    from pm_dhj.build.closed_loop import ClosedLoopModel


def _quat(rotation):
    x, y, z, w = pin.Quaternion(np.asarray(rotation)).coeffs()
    return format_numbers((w, x, y, z))


def mjcf_text(clm: ClosedLoopModel) -> str:
    """The MJCF of a loaded (SI) closed-loop URDF model with spherical loops.

    Bodies are nested like the URDF's links and placed at the home configuration; hinge and
    slide joints get ``ref`` = their home value, so ``qpos0`` is the home and MuJoCo's (and
    Pinocchio's) loop anchors match the URDF's. Raises ModelError for what MJCF cannot take
    here (rigid loops, joints other than revolute, prismatic, fixed and floating).
    """
    urdf, _ = read_standard_part(clm.path, read_urdf_tree(clm.path))
    declared, spec = read_spec(clm.path, read_urdf_tree(clm.path))
    task, loops = with_task_sidecar(clm.path, declared, spec.loops, clm.origin.task_file)
    root = etree.Element("mujoco", model=clm.name)
    etree.SubElement(root, "compiler", angle="radian", autolimits="true")
    world = etree.SubElement(root, "worldbody")
    children: dict = {}
    for joint in urdf.robot.joints:
        children.setdefault(joint.parent, []).append(joint)
    base = _root_link(clm, urdf)
    _body(world, urdf, clm, base, np.eye(4), None, children)
    _equality(root, clm, loops)
    actuators = etree.SubElement(root, "actuator")
    for name in clm.actuated:
        etree.SubElement(actuators, "position", name=f"act_{name}", joint=name)
    _custom_data(root, clm, task)
    return etree.tostring(root, pretty_print=True, encoding="unicode")


def _root_link(clm, urdf):
    childs = {j.child for j in urdf.robot.joints}
    roots = [link.name for link in urdf.robot.links if link.name not in childs]
    if len(roots) != 1:
        raise ModelError(f"{clm.path}: the tree has {len(roots)} roots ({', '.join(roots)})")
    return roots[0]


def _joint_motion(clm, joint):
    """The joint's own motion at the home configuration, as a 4x4 matrix."""
    if joint.type == "fixed":
        return np.eye(4)
    jid = clm.model.getJointId(joint.name)
    q = clm.q_home[clm.model.joints[jid].idx_q]
    axis = np.asarray(joint.axis if joint.axis is not None else (1.0, 0, 0), dtype=float)
    out = np.eye(4)
    if joint.type in ("revolute", "continuous"):
        out[:3, :3] = pin.exp3(axis / np.linalg.norm(axis) * q)
    elif joint.type == "prismatic":
        out[:3, 3] = axis / np.linalg.norm(axis) * q
    return out


def _body(parent, urdf, clm, link_name, placement, joint, children):
    body = etree.SubElement(parent, "body", name=link_name)
    body.set("pos", format_numbers(placement[:3, 3]))
    body.set("quat", _quat(placement[:3, :3]))
    if joint is not None:
        _joint(body, clm, joint)
    link = urdf.link_map[link_name]
    _inertial(body, link)
    for visual in link.visuals:
        _geom(body, visual)
    for child in children.get(link_name, []):
        motion = (
            _floating_motion(clm, child) if child.type == "floating" else _joint_motion(clm, child)
        )
        _body(body, urdf, clm, child.child, child.origin @ motion, child, children)


def _floating_motion(clm, joint):
    """The floating joint's motion at home (from the configuration of the URDF model)."""
    jid = clm.model.getJointId(joint.name)
    idx = clm.model.joints[jid].idx_q
    return pin.XYZQUATToSE3(clm.q_home[idx : idx + 7]).homogeneous


def _joint(body, clm, joint):
    if joint.type == "fixed":
        return
    if joint.type == "floating":
        etree.SubElement(body, "joint", name=joint.name, type="free")
        return
    if joint.type not in ("revolute", "continuous", "prismatic"):
        raise ModelError(
            f"{clm.path}: joint {joint.name!r} of type {joint.type} has no MJCF form here"
        )
    jid = clm.model.getJointId(joint.name)
    home = clm.q_home[clm.model.joints[jid].idx_q]
    kind = "slide" if joint.type == "prismatic" else "hinge"
    element = etree.SubElement(
        body,
        "joint",
        name=joint.name,
        type=kind,
        axis=format_numbers(joint.axis),
        ref=format_numbers(home),
    )
    if joint.limit is not None and joint.type != "continuous" and joint.limit.lower is not None:
        element.set("range", format_numbers((joint.limit.lower, joint.limit.upper)))


def _inertial(body, link):
    inertial = link.inertial
    if inertial is None:
        etree.SubElement(body, "inertial", pos="0 0 0", mass="1e-3", diaginertia="1e-6 1e-6 1e-6")
        return
    i = inertial.inertia
    etree.SubElement(
        body,
        "inertial",
        pos=format_numbers(inertial.origin[:3, 3]),
        mass=format_numbers(inertial.mass),
        fullinertia=format_numbers((i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2])),
    )


def _geom(body, visual):
    g = visual.geometry
    size: object
    if g.cylinder is not None:
        kind, size = "cylinder", (g.cylinder.radius, g.cylinder.length / 2)
    elif g.sphere is not None:
        kind, size = "sphere", (g.sphere.radius,)
    elif g.box is not None:
        kind, size = "box", np.asarray(g.box.size) / 2
    else:
        return  # meshes stay with the URDF: the MJCF copy draws the primitive shapes
    origin = visual.origin if visual.origin is not None else np.eye(4)
    color = visual.material.color.rgba if visual.material and visual.material.color else None
    geom = etree.SubElement(
        body,
        "geom",
        type=kind,
        size=format_numbers(size),
        pos=format_numbers(origin[:3, 3]),
        quat=_quat(origin[:3, :3]),
        contype="0",
        conaffinity="0",
        mass="0",
    )
    if color is not None:
        geom.set("rgba", format_numbers(color))


def _equality(root, clm, loops):
    equality = etree.SubElement(root, "equality")
    for loop in loops:
        if loop.kind != "spherical":
            raise ModelError(
                f"{clm.path}: loop {loop.name!r} is {loop.kind}; the MJCF export takes "
                "spherical loops (Pinocchio 4.1's MJCF reader makes no loop of a <weld>)"
            )
        first, second = loop.sides
        etree.SubElement(
            equality,
            "connect",
            name=loop.name,
            body1=first.frame,
            body2=second.frame,
            anchor=format_numbers(first.xyz),
        )


def _custom_data(root, clm, task):
    custom = etree.SubElement(root, "custom")
    for name, value in (
        ("platform", task.platform),
        ("motion", task.motion),
        ("selection", task.selection),
    ):
        if value:
            etree.SubElement(custom, "text", name=PM + name, data=value)
    for point in task.points:
        if point.frame != task.platform:
            raise ModelError(
                f"{clm.path}: point {point.name!r} is on {point.frame!r}; the MJCF export "
                "takes points on the platform"
            )
        etree.SubElement(
            custom, "numeric", name=f"{PM}point:{point.name}", data=format_numbers(point.xyz)
        )
    etree.SubElement(custom, "numeric", name=PM + "home", data=format_numbers(clm.home_pose))


__all__ = ["mjcf_text"]
