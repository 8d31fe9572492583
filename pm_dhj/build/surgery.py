"""Build stage, model surgery: locked joints out, the loops re-attached, lengths rescaled.

1. The ``locked`` joints (and, with ``fixed_base``, the root's free joint) are fixed at their
   home values by Pinocchio's reduction (``pin.buildReducedModel``, the overload that reduces
   the visual geometry model along with the kinematic one); the loops are re-attached to the
   joints left (same world placements at the reference configuration), a loop made rigid by
   the locks is dropped.
2. A copy of the model and of the loops is rescaled to the length unit (joint and frame
   placements, inertias, prismatic bounds, the loops' anchors, couplings' ratios).
"""

from __future__ import annotations

from typing import Any, Optional, Sequence

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.build.names import name_list
from pm_dhj.core.errors import ModelError
from pm_dhj.mechanism.coupling import is_coupling
from pm_dhj.mechanism.record import length_q_mask
from pm_dhj.mechanism.task import Task

_UNIQUE = "#pm_dhj#"


def lock_ids(label: str, model: pin.Model, task: Task, warnings: list[str]) -> list[int]:
    """Joint ids of ``model`` to lock: ``task.locked`` and, with ``task.fixed_base``, the
    floating root; a ModelError names a joint that does not exist or is also actuated."""
    ids = []
    for joint_name in task.locked:
        if not model.existJointName(joint_name):
            raise ModelError(
                f"{label}: locked joint {joint_name!r} does not exist "
                f"(joints: {name_list(model.names[1:])})"
            )
        ids.append(model.getJointId(joint_name))
    if task.fixed_base:
        ids += floating_root(model, warnings)
    overlap = set(model.names[j] for j in ids) & set(task.actuated)
    if overlap:
        raise ModelError(f"{label}: joints {sorted(overlap)} are both actuated and locked")
    return sorted(set(ids))


def floating_root(model: pin.Model, warnings: list[str]) -> list[int]:
    """``[id]`` of the root's free joint: ``root_joint`` (Pinocchio's and the SDF reader's
    name), else of the free joints on the world the one carrying the most joints. A free
    joint that carries no joint (a floating platform closed by loops) is never the root."""
    free = [
        j
        for j in range(1, model.njoints)
        if model.parents[j] == 0
        and model.joints[j].shortname() == "JointModelFreeFlyer"
        and len(model.subtrees[j]) > 1
    ]
    if not free:
        warnings.append("fixed_base: the model has no floating root joint")
        return []
    named = [j for j in free if model.names[j] == "root_joint"]
    return named or [max(free, key=lambda j: (len(model.subtrees[j]), -j))]


def reduce(
    label: str,
    model: pin.Model,
    cms: list[object],
    visual: Optional[pin.GeometryModel],
    ids: Sequence[int],
    q_full: NDArray[np.float64],
    warnings: list[str],
) -> tuple[pin.Model, list[object], Optional[pin.GeometryModel], NDArray[np.float64]]:
    """``(model, loops, visual, q)`` with the joints ``ids`` locked at ``q_full`` (all four
    as given where there is none to lock)."""
    if not ids:
        return model, cms, visual, q_full
    try:
        reduced, visual = reduced_model(model, visual, ids, q_full)
    except (RuntimeError, ValueError) as exc:
        raise ModelError(f"{label}: cannot lock joints: {exc}") from None
    q_red = reduced_configuration(model, reduced, q_full)
    kept = reattached(model, reduced, cms, q_full, q_red, warnings)
    return reduced, kept, visual, q_red


def reduced_model(
    model: pin.Model,
    visual: Optional[pin.GeometryModel],
    ids: Sequence[int],
    q_full: NDArray[np.float64],
) -> tuple[pin.Model, Optional[pin.GeometryModel]]:
    """``pin.buildReducedModel`` of ``model`` (and of ``visual`` with it: the overload that
    takes a geometry model) with joints ``ids`` locked at ``q_full``. Pinocchio 4.1's
    reduction looks frames up by name and fails where a link and a joint share one (URDF
    allows it); renaming the joint's frame instead makes it fail now and then (it looks the
    joint frame up by the joint's name). The links' frames are made unique for the call and
    restored after."""
    work = pin.Model(model)
    names = [f.name for f in model.frames]
    duplicated = [  # the links: the reduction finds each joint's own frame by the joint's name
        k
        for k in range(model.nframes)
        if names.count(names[k]) > 1 and model.frames[k].type == pin.FrameType.BODY
    ]
    for k in duplicated:  # a fresh Frame per assignment: no reference into the container
        frame = pin.Frame(model.frames[k])
        frame.name = f"{names[k]}{_UNIQUE}{k}"
        work.frames[k] = frame
    q = np.array(q_full, dtype=float)
    if visual is None:
        reduced, geometry = pin.buildReducedModel(work, list(ids), q), None
    else:
        reduced, geometry = pin.buildReducedModel(work, visual, list(ids), q)
    for k in range(reduced.nframes):
        if _UNIQUE in reduced.frames[k].name:
            frame = pin.Frame(reduced.frames[k])
            frame.name = frame.name.split(_UNIQUE)[0]
            reduced.frames[k] = frame
    return reduced, geometry


def reduced_configuration(
    full: pin.Model, reduced: pin.Model, q_full: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``q_full`` of ``full`` as a configuration of ``reduced`` (the joints it kept)."""
    q = pin.neutral(reduced)
    for j in range(1, reduced.njoints):
        src = full.joints[full.getJointId(reduced.names[j])]
        dst = reduced.joints[j]
        q[dst.idx_q : dst.idx_q + dst.nq] = q_full[src.idx_q : src.idx_q + src.nq]
    return q


def full_configuration(
    full: pin.Model,
    reduced: pin.Model,
    q_full: NDArray[np.float64],
    q: NDArray[np.float64],
    scale: float,
) -> NDArray[np.float64]:
    """``q`` of the built (reduced, scaled by ``scale``) model as a configuration of the input
    model ``full`` (SI), the locked joints at their values in ``q_full``."""
    out = np.array(q_full, dtype=float)
    q = np.where(length_q_mask(reduced), q / scale, q)
    for j in range(1, reduced.njoints):
        src = full.joints[full.getJointId(reduced.names[j])]
        dst = reduced.joints[j]
        out[src.idx_q : src.idx_q + src.nq] = q[dst.idx_q : dst.idx_q + dst.nq]
    return out


def kept_ancestor(full: pin.Model, reduced: pin.Model, joint_id: int) -> int:
    """The reduced model's joint that carries what joint ``joint_id`` of the full model did."""
    while joint_id > 0 and not reduced.existJointName(full.names[joint_id]):
        joint_id = full.parents[joint_id]
    return reduced.getJointId(full.names[joint_id]) if joint_id > 0 else 0


def reattached(
    full: pin.Model,
    reduced: pin.Model,
    cms: list[object],
    q_full: NDArray[np.float64],
    q_red: NDArray[np.float64],
    warnings: list[str],
) -> list[object]:
    """The loops of ``full`` on the joints of ``reduced`` (same world placements at the
    reference); a loop whose two sides end on one body is now rigid: dropped if closed there."""
    data, rdata = full.createData(), reduced.createData()
    pin.forwardKinematics(full, data, q_full)
    pin.forwardKinematics(reduced, rdata, q_red)
    out: list[object] = []
    for k, cm in enumerate(cms):
        name = loop_name(cm, k)
        if is_coupling(cm):
            held = [n for n in cm.joint_names if not reduced.existJointName(n)]  # type: ignore[attr-defined]
            if held:
                warnings.append(
                    f"coupling {name} involves the locked joint {held[0]}: left out (the "
                    "lock holds the joint)"
                )
            else:
                out.append(cm.on(reduced))  # type: ignore[attr-defined]
            continue
        sides = []
        for joint, placement in (
            (cm.joint1_id, cm.joint1_placement),  # type: ignore[attr-defined]
            (cm.joint2_id, cm.joint2_placement),  # type: ignore[attr-defined]
        ):
            world = data.oMi[joint] * placement
            new = kept_ancestor(full, reduced, joint)
            sides.append((new, rdata.oMi[new].inverse() * world))
        if sides[0][0] == sides[1][0]:
            gap = np.linalg.norm((sides[0][1].inverse() * sides[1][1]).translation)
            warnings.append(
                f"loop {name} is rigid with the locked joints held (gap {gap:.3g} m): dropped"
            )
            continue
        out.append(loop_like(cm, reduced, sides[0], sides[1], name))
    return out


def scaled(
    model: pin.Model, cms: list[object], q: NDArray[np.float64], s: float
) -> tuple[pin.Model, list[object], NDArray[np.float64]]:
    """Copies of the model, its loops and ``q`` with every length times ``s``."""
    model = pin.Model(model)
    q = np.array(q, dtype=float)
    if s != 1.0:
        scale_model(model, s)
        q[length_q_mask(model)] *= s
    lengths = length_q_mask(model)

    def scale_of(joint_id: int) -> float:
        return s if lengths[model.joints[joint_id].idx_q] else 1.0

    out = [
        cm.on(model, scale_of(cm.joint1_id), scale_of(cm.joint2_id))  # type: ignore[attr-defined]
        if is_coupling(cm)
        else loop_like(
            cm,
            model,
            (cm.joint1_id, scaled_placement(cm.joint1_placement, s)),  # type: ignore[attr-defined]
            (cm.joint2_id, scaled_placement(cm.joint2_placement, s)),  # type: ignore[attr-defined]
            loop_name(cm, k),
        )
        for k, cm in enumerate(cms)
    ]
    return model, out, q


def scaled_placement(placement: pin.SE3, s: float) -> pin.SE3:
    """``placement`` with its translation times ``s``."""
    return pin.SE3(placement.rotation, placement.translation * s)


def scale_model(model: pin.Model, s: float) -> None:
    """Every length of ``model`` times ``s``, in place (placements, inertias, prismatic bounds)."""
    for i in range(model.njoints):
        model.jointPlacements[i] = scaled_placement(model.jointPlacements[i], s)
        inertia = model.inertias[i]
        model.inertias[i] = pin.Inertia(inertia.mass, inertia.lever * s, inertia.inertia * s**2)
    for i in range(model.nframes):
        frame = model.frames[i]
        frame.placement = scaled_placement(frame.placement, s)
        model.frames[i] = frame
    mask = length_q_mask(model)
    lower, upper = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    # a free joint's "no limit" is +-max float: it stays so (scaled, it would overflow to inf)
    for bound in (lower, upper):
        scaled_bound = mask & (np.abs(bound) < 1e300)
        bound[scaled_bound] *= s
    model.lowerPositionLimit, model.upperPositionLimit = lower, upper


def loop_name(cm: object, k: int) -> str:
    """A loop's name: its constraint model's, else ``loop_<k+1>``."""
    return getattr(cm, "name", "") or f"loop_{k + 1}"


def loop_like(
    cm: object,
    model: pin.Model,
    side1: tuple[int, pin.SE3],
    side2: tuple[int, pin.SE3],
    name: Optional[str] = None,
) -> object:
    """A constraint model of ``cm``'s kind on ``model`` between ``side1`` and ``side2``
    (``(joint id, placement)`` each), named ``name`` (default ``cm``'s)."""
    kind: Any = type(cm)
    new = kind(model, *side1, *side2)
    new.name = getattr(cm, "name", "") if name is None else name
    return new


__all__ = [
    "floating_root",
    "full_configuration",
    "lock_ids",
    "loop_like",
    "loop_name",
    "reduce",
    "reduced_model",
    "scaled",
]
