"""Kinematics stage, limbs: how the mechanism decomposes for the screw layer.

The mechanism is a graph: bodies (Pinocchio joint ids, 0 the base) joined by tree joints and
loops. Taking away the base and the platform leaves connected components; each is a *limb*
when it holds exactly one actuated joint and reaches the platform exactly once (one loop onto
the platform body, or the platform's own tree joint where the platform hangs from it). A
limb's other loops are *internal* (a parallelogram): its joint velocities must keep them
closed, so its twist system is the image of the null space of their constraint Jacobian.

Anything else — a loop joining two limbs, two actuators in one component, a passive
component — does not decompose: :func:`decompose` then says why, and the engine uses the
screw-free ``J_a`` (:mod:`pm_dhj.kinematics.loop_jacobian`) instead.
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np
from numpy.typing import NDArray

from pm_dhj.mechanism.parts import Limb
from pm_dhj.mechanism.record import Mechanism


def decompose(clm: Mechanism) -> tuple[Optional[tuple[Limb, ...]], Optional[str]]:
    """``(limbs, None)`` where the mechanism decomposes into limbs, else ``(None, reason)``."""
    model = clm.model
    platform = model.frames[clm.platform_frame].parentJoint
    components, edges = _components(model, platform, clm)
    by_actuator = {model.getJointId(name): name for name in clm.actuated}
    for e in edges:
        if e["owner"] is None:
            what = (
                f"loop {clm.loops[e['loop']].name!r}"
                if e["joint"] is None
                else (f"joint {model.names[e['joint']]!r}")
            )
            return None, f"{what} joins the base and the platform directly"
    limbs = []
    for nodes in components:
        mine = [e for e in edges if e["owner"] in nodes]
        actuated = [by_actuator[e["joint"]] for e in mine if e["joint"] in by_actuator]
        reaches = [e for e in mine if e["platform"]]
        if not actuated and not reaches:
            continue  # a chain that never touches the platform: nothing to say
        bodies = sorted(model.names[n] for n in nodes)[:3]
        where = f"the chain of joints {', '.join(bodies)}"
        if len(actuated) != 1:
            return None, f"{where} holds {len(actuated)} actuated joints (a limb holds one)"
        if len(reaches) != 1:
            return None, f"{where} reaches the platform {len(reaches)} times (a limb once)"
        if reaches[0]["joint"] is not None and reaches[0]["ends"][0] == platform:
            return None, f"{where} is closed through a body carried by the platform"
        closing = reaches[0]["loop"]
        if closing is not None and clm.loops[closing].kind == "revolute":
            return None, (
                f"loop {clm.loops[closing].name!r} closes {where} on the platform by a "
                "revolute pin (the limbs' screws take spherical or rigid closures)"
            )
        limbs.append(_limb(clm, actuated[0], mine, reaches[0], platform))
    if len(limbs) != clm.n_actuated:
        return None, "an actuated joint lies on no limb reaching the platform"
    order = {name: k for k, name in enumerate(clm.actuated)}
    return tuple(sorted(limbs, key=lambda lb: order[lb.actuated])), None


def component_labels(n: int, pairs: list) -> NDArray[np.int_]:
    """The connected component of each of ``n`` nodes joined by the undirected ``pairs``: the
    smallest node it reaches.

    Reachability is the transitive closure of the adjacency matrix, by repeated squaring (a
    path of length ``2^k`` after ``k`` products; ``ceil(log2 n)`` of them reach every node):
    a few BLAS products for the tens of joints of a mechanism. SciPy's
    ``csgraph.connected_components`` gives the same labels up to numbering (the tests' reference),
    but importing ``scipy.sparse`` costs 0.25 s, a third of a one-pose ``pm-dhj jacobian``.
    """
    reach = np.eye(n)
    if pairs:
        rows, cols = np.array(pairs).T
        reach[rows, cols] = reach[cols, rows] = 1.0
    for _ in range(max(1, int(np.ceil(np.log2(max(n, 2)))))):
        reach = np.minimum(reach @ reach, 1.0)
    return np.argmax(reach > 0, axis=1)


def _components(model, platform, clm):
    """Connected components (sets of body ids, base and platform left out) and the edges: tree
    joints and loops, each owned by the component of an endpoint that is neither."""
    special = {0, platform}
    edges: list[dict[str, Any]] = []
    for j in range(1, model.njoints):
        a = model.parents[j]
        if j == platform and model.joints[j].shortname() == "JointModelFreeFlyer":
            continue  # the platform's floating joint is no physical joint
        edges.append({"ends": (a, j), "joint": j, "loop": None})
    for k, loop in enumerate(clm.loops):
        edges.append({"ends": tuple(loop.joints), "joint": None, "loop": k})
    pairs = [e["ends"] for e in edges if not special & set(e["ends"])]
    labels = component_labels(model.njoints, pairs)
    groups: dict[int, set[int]] = {}
    for n in range(model.njoints):
        if n not in special:
            groups.setdefault(labels[n], set()).add(n)
    for e in edges:
        free = [n for n in e["ends"] if n not in special]
        e["owner"] = free[0] if free else None
        e["platform"] = platform in e["ends"]
    return [groups[r] for r in groups], edges


def _limb(clm, actuated, edges, reach, platform):
    """The :class:`Limb` of one component: the tree path to the closure and the internal loops."""
    model = clm.model
    joints = sorted(e["joint"] for e in edges if e["joint"] is not None)
    if reach["loop"] is None:  # the platform hangs from this limb in the tree
        end, loop, side, kind = platform, None, None, "rigid"
    else:
        k = reach["loop"]
        side = list(clm.loops[k].joints).index(platform)
        end, loop, kind = clm.loops[k].joints[1 - side], clm.loops[k].name, clm.loops[k].kind
    on_path = set(model.supports[end])
    idx_v: list[int] = []
    path: list[int] = []
    for j in joints:
        joint = model.joints[j]
        idx_v += range(joint.idx_v, joint.idx_v + joint.nv)
        path += [j in on_path] * joint.nv
    internal = [e["loop"] for e in edges if e["loop"] is not None and e is not reach]
    rows = tuple(r for k in internal for r in range(*clm.loop_rows[k]))
    act_v = model.joints[model.getJointId(actuated)].idx_v
    return Limb(
        actuated,
        tuple(joints),
        tuple(idx_v),
        idx_v.index(act_v),
        loop,
        reach["loop"],
        side,
        "spherical" if kind == "spherical" else "rigid",
        tuple(path),
        tuple(clm.loops[k].name for k in internal),
        rows,
    )


__all__ = ["Limb", "decompose"]
