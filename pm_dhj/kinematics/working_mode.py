"""Kinematics stage, working mode: which assembly branch a closed configuration is in.

A limb's inverse kinematics has discrete solutions (a crank's elbow out or in, a slider below
or above the rod's other end). They meet at the limb's inverse (type I) singularity, where the
actuated joint's twist is reciprocal to the limb's transmission wrench. So the *sign* of that
reciprocal product tells the branch, and it is the definition both engines share:

    s_i = sign( f_i . v_a,i(B_i) )

* ``B_i`` — the limb's closure point on the platform (its spherical joint's centre, or the
  origin of its rigid loop's platform frame);
* ``f_i`` — the unit vector from ``C_i`` to ``B_i``, ``C_i`` the first joint after the
  actuated one on the limb's path that is not at ``B_i`` (the rod's or distal link's start),
  else the actuated joint itself: the line of the limb's transmission force;
* ``v_a,i(B_i)`` — the velocity at ``B_i`` of the actuated joint's unit twist.

For a crank (revolute input about ``u`` at ``A``) this is the sign of ``u . ((C - A) x f)``,
the closed forms' "elbow" sign; for a slider along ``u`` the sign of ``f . u``. A pose keeps
the home's working mode when every limb's sign equals its sign at the home configuration; a
limb at (or within round-off of) its singularity has sign 0 and matches either side.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, Optional

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.core.readonly import freeze_fields
from pm_dhj.core.spatial import point_velocity
from pm_dhj.kinematics.cache import once_per_model
from pm_dhj.mechanism.record import Mechanism

SINGULAR_COS = 1e-9
"""Below this ``|cos|`` of the angle between ``f_i`` and ``v_a,i(B_i)`` a limb is taken as
singular (sign 0): there the branches meet."""


@dataclass(frozen=True)
class ModeGeometry:
    """Per limb (``None`` entries mark limbs without a sign): the actuated velocity index, the
    joint ``C_i`` is the origin of, and the joint and offset that place ``B_i`` on the
    platform side of its loop; and the signs of the home configuration, the mode every pose
    keeps."""

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    actuated_v: tuple
    rod_joint: tuple
    closure_joint: tuple
    closure_offset: tuple
    home_signs: Optional[np.ndarray] = None

    @property
    def joints(self) -> tuple[int, ...]:
        """The joints whose placements the signs need."""
        return tuple(j for pair in zip(self.rod_joint, self.closure_joint) for j in pair if j)


def mode_geometry(clm: Mechanism) -> ModeGeometry:
    """The :class:`ModeGeometry` of a loaded model (read at its closed home configuration),
    built once per model."""
    return once_per_model(clm, "mode_geometry", _mode_geometry)


def _mode_geometry(clm):
    model, data = clm.model, clm.model.createData()
    pin.computeJointJacobians(model, data, clm.q_home)
    actuated: list = []
    rods: list = []
    joints: list = []
    offsets: list = []
    for limb in clm.limbs or ():
        if limb.loop_index is None:
            for column in (actuated, rods, joints, offsets):
                column.append(None)
            continue
        cm = clm.constraint_models[limb.loop_index]
        joint, placement = (
            (cm.joint1_id, cm.joint1_placement)
            if limb.platform_side == 0
            else (cm.joint2_id, cm.joint2_placement)
        )
        b = data.oMi[joint].act(placement.translation)
        a_v = limb.idx_v[limb.actuated_column]
        a_joint = next(j for j in limb.joint_ids if _owns_velocity(model, j, a_v))
        after = [j for j in limb.joint_ids if j > a_joint and _on_path(model, limb, j)]
        far = [
            j
            for j in after + [a_joint]
            if np.linalg.norm(data.oMi[j].translation - b) > 1e-6 * clm.size
        ]
        actuated.append(a_v)
        rods.append(far[0] if far else None)
        joints.append(joint)
        offsets.append(placement.translation.copy())
    geometry = ModeGeometry(tuple(actuated), tuple(rods), tuple(joints), tuple(offsets))
    home = branch_signs(
        geometry,
        data.J[None],
        lambda j: (data.oMi[j].rotation[None], data.oMi[j].translation[None]),
    )[0]
    return replace(geometry, home_signs=home)


def _owns_velocity(model, joint, v):
    return model.joints[joint].idx_v <= v < model.joints[joint].idx_v + model.joints[joint].nv


def _on_path(model, limb, joint):
    mask = limb.path_mask
    return any(mask[k] > 0 for k, v in enumerate(limb.idx_v) if _owns_velocity(model, joint, v))


def branch_signs(
    geometry: ModeGeometry, joint_jacobian: NDArray[np.float64], placement_of: Callable
) -> NDArray[np.float64]:
    """Per pose and limb, the working-mode sign ``s_i`` in {-1, 0, 1} (module docstring).

    Parameters
    ----------
    geometry : ModeGeometry
    joint_jacobian : array (N, 6, nv)
        Pinocchio's ``data.J`` (WORLD: twists at the world origin).
    placement_of : callable
        ``joint id -> (rotations (N, 3, 3), translations (N, 3))`` of the closed poses.

    Returns
    -------
    array (N, n_limbs) of int
    """
    out = np.zeros((len(joint_jacobian), len(geometry.actuated_v)), dtype=int)
    limbs = zip(geometry.actuated_v, geometry.rod_joint, geometry.closure_joint)
    for k, (a_v, rod, joint) in enumerate(limbs):
        if rod is None:
            continue
        rot, trans = placement_of(joint)
        b = trans + rot @ geometry.closure_offset[k]
        f = b - placement_of(rod)[1]
        twist = joint_jacobian[:, :, a_v]
        v_b = point_velocity(twist[:, :3], twist[:, 3:], b)
        dot = np.einsum("ni,ni->n", f, v_b)
        scale = np.linalg.norm(f, axis=-1) * np.linalg.norm(v_b, axis=-1)
        with np.errstate(invalid="ignore", divide="ignore"):
            cos = np.where(scale > 0, dot / scale, 0.0)
        out[:, k] = np.where(np.abs(cos) > SINGULAR_COS, np.sign(cos), 0).astype(int)
    return out


def same_mode(
    signs: NDArray[np.float64], home_signs: NDArray[np.float64]
) -> tuple[NDArray[np.bool_], NDArray[np.int_]]:
    """Per pose, whether ``signs`` (N, n_limbs) keep the home's working mode (a 0 on either
    side matches), and the 1-based limb of the first that does not (0 where all do)."""
    clash = signs * np.asarray(home_signs)[None, :] < 0
    first = np.where(clash.any(axis=1), clash.argmax(axis=1) + 1, 0)
    return np.asarray(~clash.any(axis=1)), np.asarray(first, dtype=int)


__all__ = ["ModeGeometry", "branch_signs", "mode_geometry", "same_mode"]
