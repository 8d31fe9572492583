"""Model stage, inspection: what ``pm-dhj info`` reports about a loaded model; mobility."""

from __future__ import annotations

from typing import TYPE_CHECKING, Dict, List, Optional, TypedDict, Union

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.kinematics.closure import rank, unit_free_jacobian

if TYPE_CHECKING:  # annotations only
    from pm_dhj.build.closed_loop import ClosedLoopModel


Topology = Dict[str, Optional[Union[str, List[Dict[str, Union[str, List[str]]]], int]]]
"""What :func:`topology` reports (``G_source``, ``limbs``, ``not_decomposed_because``, ...)."""


class JointRecord(TypedDict):
    """One joint of :func:`describe`: its name, Pinocchio type (without ``JointModel``), nq, nv."""

    name: str
    type: str
    nq: int
    nv: int


class LoopRecord(TypedDict):
    """One loop of :func:`describe`: its name, type and the two frames it joins."""

    name: str
    type: str
    frames: list[str]


class _Description(TypedDict):
    file: str
    name: str
    unit: str
    links: list[str]
    joints: list[JointRecord]
    loops: list[LoopRecord]
    actuated: list[str]
    platform: Optional[str]
    motion: Optional[str]
    points: list[str]
    nv: int
    constraint_rows: int
    mobility: int
    mobility_with_actuators_locked: int
    mobility_check: str
    home_pose: Optional[tuple[float, ...]]
    topology: Optional[Topology]
    warnings: list[str]


class Description(_Description, total=False):
    """What :func:`describe` returns (``pm-dhj info --json``); ``parameters``: the design
    parameters of a bundled mechanism, which ``pm-dhj info`` adds."""

    parameters: list[dict[str, object]]


def locked_mobility(clm: ClosedLoopModel, q: NDArray[np.float64]) -> int:
    """DoF left at ``q`` when the actuated joints are locked: 0 for a well-actuated mechanism
    away from singularities; > 0 at a parallel (type II) singularity or with idle joints.
    Computed on the unit-free constraint Jacobian, so the same in every length unit."""
    selector = np.zeros((clm.n_actuated, clm.model.nv))
    selector[np.arange(clm.n_actuated), clm.actuated_idx_v] = 1.0
    return clm.model.nv - rank(np.vstack([unit_free_jacobian(clm.mechanism, q), selector]))


def mobility_verdict(clm: ClosedLoopModel, locked: int) -> str:
    """One sentence: the mobility against the declared motion, and what stays with the
    actuators locked."""
    if clm.motion is not None:
        idle = clm.loop_freedoms.idle
        verdict = f"ok: mobility {clm.mobility} = {clm.motion.dof} DoF of {clm.motion.name}"
        if idle:
            verdict += f" + {idle} idle (joint motions that move neither platform nor actuator)"
        if clm.n_actuated > clm.motion.dof:
            verdict += (
                f"; redundantly actuated ({clm.n_actuated} actuators for {clm.motion.dof} DoF)"
            )
        locked -= idle
        if locked:
            verdict += (
                f"; the home configuration is a parallel singularity ({locked} DoF remain "
                "with the actuators locked)"
            )
        return verdict
    verdict = f"mobility {clm.mobility} with {clm.n_actuated} actuated joints"
    if locked:
        verdict += f"; {locked} DoF remain with the actuators locked (idle or unactuated motion)"
    return verdict


def describe(clm: ClosedLoopModel) -> Description:
    """A dict describing a loaded model: links, joints, loops, actuation, task and mobility."""
    model = clm.model
    locked = locked_mobility(clm, clm.q_home)
    return {
        "file": str(clm.path),
        "name": clm.name,
        "unit": clm.length_unit,
        "links": [f.name for f in model.frames if f.type == pin.FrameType.BODY],
        "joints": [
            {
                "name": model.names[j],
                "type": model.joints[j].shortname().replace("JointModel", ""),
                "nq": model.joints[j].nq,
                "nv": model.joints[j].nv,
            }
            for j in range(1, model.njoints)
        ],
        "loops": [
            {"name": lp.name, "type": lp.kind, "frames": list(lp.frames)} for lp in clm.loops
        ],
        "actuated": list(clm.actuated),
        "platform": clm.platform,
        "motion": clm.motion.name if clm.motion else ("joints" if clm.joint_space else None),
        "points": list(clm.point_names),
        "nv": model.nv,
        "constraint_rows": clm.n_constraint_rows,
        "mobility": clm.mobility,
        "mobility_with_actuators_locked": locked,
        "mobility_check": mobility_verdict(clm, locked),
        "home_pose": clm.home_pose,
        "topology": topology(clm) if clm.motion is not None else None,
        "warnings": list(dict.fromkeys(clm.warnings)),
    }


def topology(
    clm: ClosedLoopModel,
) -> Topology:
    """How the generic path builds ``G^T`` for this model (README "Topologies"): the limbs of
    the screw layer (joints, closure, internal loops) or why they do not decompose."""
    model = clm.model
    limbs = [
        {
            "actuated": lb.actuated,
            "joints": [model.names[j] for j in lb.joint_ids],
            "closure": lb.loop or "the platform's own tree joint",
            "internal_loops": list(lb.internal_loops),
        }
        for lb in clm.limbs or ()
    ]
    return {
        "G_source": clm.jacobian_source,
        "limbs": limbs,
        "not_decomposed_because": clm.limb_note,
        "platform_dof": clm.loop_freedoms.platform,
        "idle": clm.loop_freedoms.idle,
        "form": "inverse" if clm.n_actuated > clm.motion.dof else "direct",
    }
