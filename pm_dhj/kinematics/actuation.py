"""Kinematics stage, actuation geometry: each actuator's input joint and limb at N poses.

What the transmission indices (:mod:`pm_dhj.dhj.transmission`) need beside ``G^T``: the input
joint's axis ``u_i`` through ``A_i``, the crank tip ``C_i`` of a revolute input (the origin of
the next joint of the limb: where the distal link or rod starts) and the limb's platform joint
``B_i`` (the platform side of the loop that closes the limb onto the platform, or the
platform's own joint for the limb that carries it), from the configurations the closure found.
"""

from __future__ import annotations

from typing import Optional

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.kinematics.cache import once_per_model
from pm_dhj.kinematics.compiled import compile_tree
from pm_dhj.kinematics.state import Actuation
from pm_dhj.mechanism.record import Mechanism


def _local_axis(joint):
    """The unit axis of a 1-DoF joint in its own frame (from its motion subspace)."""
    data = joint.createData()
    joint.calc(data, np.zeros(joint.nq) if joint.nq != 2 else np.array([1.0, 0.0]))
    motion = np.array(data.S).reshape(6)
    axis = motion[:3] if np.linalg.norm(motion[:3]) > 0.5 else motion[3:]
    return axis / np.linalg.norm(axis)


def _layout(clm):
    """Per actuator: joint id, local axis, prismatic, the next joint on its limb (or None), and
    the platform-side ``(joint, placement)`` of its closure."""
    model = clm.model
    platform_joint = model.frames[clm.platform_frame].parentJoint
    out = []
    for limb in clm.limbs:
        jid = model.getJointId(limb.actuated)
        joint = model.joints[jid]
        ids = list(limb.joint_ids)
        path = list(limb.path) if limb.path is not None else [True] * len(ids)
        after = [j for j, on in zip(ids[ids.index(jid) + 1 :], path[ids.index(jid) + 1 :]) if on]
        if limb.loop_index is not None:
            cm = clm.constraint_models[limb.loop_index]
            side = (
                (cm.joint1_id, cm.joint1_placement)
                if limb.platform_side == 0
                else (cm.joint2_id, cm.joint2_placement)
            )
        else:
            side = (platform_joint, pin.SE3.Identity())
        prismatic = "P" in joint.shortname().replace("JointModel", "")[:1]
        out.append((jid, _local_axis(joint), prismatic, after[0] if after else None, side))
    return out


def actuation_layout(clm: Mechanism) -> list:
    """Per actuator (cached on the model): ``(joint id, local axis, prismatic, the next joint
    on its limb or None, (platform-side joint, placement))``, the layout
    :func:`generic_actuation` reads its geometry from."""
    return once_per_model(clm, "actuation_layout", _layout)


def _placements(clm, configurations):
    """Joint placements ``(rotations (nj, N, 3, 3), translations (nj, N, 3))``."""
    tree = once_per_model(clm, "actuation_tree", lambda m: compile_tree(m.model) or None)
    if tree is not None:
        frames = tree.placements(configurations)
        return frames[..., :3], frames[..., 3]
    model, data = clm.model, clm.model.createData()
    rot = np.empty((model.njoints, len(configurations), 3, 3))
    trans = np.empty((model.njoints, len(configurations), 3))
    for k, q in enumerate(configurations):
        pin.forwardKinematics(model, data, q)
        for j in range(model.njoints):
            rot[j, k], trans[j, k] = data.oMi[j].rotation, data.oMi[j].translation
    return rot, trans


def generic_actuation(
    clm: Mechanism, configurations: NDArray[np.float64], reachable: NDArray[np.float64]
) -> Optional[Actuation]:
    """:class:`~pm_dhj.kinematics.state.Actuation` of a loaded model at its solved
    ``configurations`` (N, nq); None where the limbs do not decompose (the screw-free path
    has no limb geometry)."""
    if not clm.limbs or clm.platform_frame is None:
        return None
    layout = actuation_layout(clm)
    q = np.where(reachable[:, None], configurations, clm.q_home[None])
    rot, trans = _placements(clm, q)
    frame = clm.model.frames[clm.platform_frame]
    pj = frame.parentJoint
    centre = trans[pj] + rot[pj] @ frame.placement.translation
    n, n_a = len(q), len(layout)
    axis, origin = np.empty((n, n_a, 3)), np.empty((n, n_a, 3))
    tip, anchor = np.full((n, n_a, 3), np.nan), np.empty((n, n_a, 3))
    for i, (jid, local, prismatic, after, (side_joint, placement)) in enumerate(layout):
        axis[:, i] = rot[jid] @ local
        origin[:, i] = trans[jid]
        if not prismatic and after is not None:
            tip[:, i] = trans[after]
        anchor[:, i] = trans[side_joint] + rot[side_joint] @ placement.translation - centre
    prismatic = np.array([entry[2] for entry in layout], dtype=bool)
    return Actuation(prismatic, axis, origin, tip, anchor, centre=centre)


__all__ = ["actuation_layout", "generic_actuation"]
