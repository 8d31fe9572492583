"""Kinematics stage, joint limits: where a closed pose leaves the mechanism's feasible workspace.

Two kinds, both checked on the solved configuration of every reachable pose:

* the ``<limit lower= upper=>`` of a revolute or prismatic joint of the URDF, actuated or
  passive (a joint whose ``<limit>`` lacks ``lower`` or ``upper``, as in the Gepetto files, has
  none; prismatic bounds are lengths, rescaled with the model);
* a ``<pm:cone>`` of a spherical or universal joint: the angle between a direction fixed in one
  link (``along``, e.g. the rod) and an axis fixed in the other (``axis``, e.g. the platform
  normal) stays within a half-angle.

A pose outside gets the status ``limit`` with the joint (or cone) and the value. Tolerances
are relative (1e-9 of the model size on lengths, 1e-9 rad on angles): the same in every unit.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.errors import ModelError
from pm_dhj.mechanism.parts import Cone, JointLimit
from pm_dhj.mechanism.record import Mechanism
from pm_dhj.mechanism.task import ConeSpec

if TYPE_CHECKING:  # annotations only
    import pinocchio as pin
    from lxml.etree import _ElementTree

TOLERANCE = 1e-9


def urdf_limited_joints(tree: _ElementTree) -> tuple[str, ...]:
    """Names of the revolute and prismatic joints of the URDF ``tree`` (lxml) whose
    ``<limit>`` has both bounds: their Pinocchio bounds are limits (a ``<limit>`` without
    ``lower``, which urdfdom reads as 0, is none)."""
    out = []
    for joint in tree.getroot().iter("joint"):
        limit = joint.find("limit")
        if joint.get("type") not in ("revolute", "prismatic") or limit is None:
            continue
        if limit.get("lower") is None or limit.get("upper") is None:
            continue
        out.append(joint.get("name"))
    return tuple(out)


def resolve_cones(
    path: str,
    model: pin.Model,
    specs: tuple[ConeSpec, ...],
    frame_id: Callable[[str, pin.Model, str, str], int],
) -> list[Cone]:
    """:class:`Cone` objects of ``specs`` (:class:`~pm_dhj.mechanism.task.ConeSpec`); the links
    are looked up with ``frame_id(path, model, name, what)``."""
    cones = []
    for spec in specs:
        ends = []
        for link, vector in ((spec.link1, spec.along), (spec.link2, spec.axis)):
            frame = model.frames[frame_id(path, model, link, f"cone {spec.name!r}")]
            ends.append((frame.parentJoint, frame.placement.rotation @ np.asarray(vector)))
        if ends[0][0] == ends[1][0]:
            raise ModelError(f"{path}: cone {spec.name!r} joins two frames of the same body")
        cones.append(
            Cone(spec.name, ends[0][0], ends[0][1], ends[1][0], ends[1][1], spec.half_angle)
        )
    return cones


def cone_angles(
    cone: Cone, rotation1: NDArray[np.float64], rotation2: NDArray[np.float64]
) -> NDArray[np.float64]:
    """The cone's angle (N,) from the joints' world rotations (N, 3, 3)."""
    a = rotation1 @ cone.along
    b = rotation2 @ cone.axis
    return np.arccos(np.clip(np.sum(a * b, axis=-1), -1.0, 1.0))


def limit_problems(clm: Mechanism, q: NDArray[np.float64], rotation_of: Callable) -> list[str]:
    """Per pose (N,), the first limit a configuration of ``q`` (N, nq) violates, in words
    ("" where none): joint limits, then cones. ``rotation_of(joint_id)`` gives that joint's
    world rotations (N, 3, 3)."""
    out = [""] * len(q)
    unit = clm.length_unit
    for lim in clm.joint_limits:
        value = q[:, lim.idx_q]
        slack = TOLERANCE * (clm.size if lim.length else 1.0)
        bad = (value < lim.lower - slack) | (value > lim.upper + slack)
        for i in np.flatnonzero(bad):
            if not out[i]:
                shown = (
                    f"{value[i]:.6g} {unit}" if lim.length else f"{np.degrees(value[i]):.4g} deg"
                )
                bounds = (
                    f"[{lim.lower:.6g}, {lim.upper:.6g}] {unit}"
                    if lim.length
                    else f"[{np.degrees(lim.lower):.4g}, {np.degrees(lim.upper):.4g}] deg"
                )
                out[i] = f"joint {lim.name} = {shown} is outside its limits {bounds}"
    for cone in clm.cones:
        angle = cone_angles(cone, rotation_of(cone.joint1), rotation_of(cone.joint2))
        for i in np.flatnonzero(angle > cone.half_angle + TOLERANCE):
            if not out[i]:
                out[i] = (
                    f"cone {cone.name}: {np.degrees(angle[i]):.4g} deg is beyond its half-angle "
                    f"{np.degrees(cone.half_angle):.4g} deg"
                )
    return out


__all__ = ["Cone", "JointLimit", "cone_angles", "limit_problems", "resolve_cones"]
