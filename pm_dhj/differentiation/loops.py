"""Sensitivity stage, loops: the closed configuration's and ``J_a``'s first derivatives.

Implicit differentiation of the loop closure (URDF, MJCF, SDF engines).

At a closed configuration ``q`` the loops ``r(q, c) = 0`` and the task (the independent pose
coordinates, or the actuator values) fix ``q``. The implicit function theorem gives the
tangent ``dq`` of every direction ``(dx, dc)``::

    [K; T] dq = [-dr/dc; dx - dT/dc]

Second-order terms (the derivatives of ``K``, of the platform Jacobian ``J_p`` and of the
points) come from Lie brackets of the joints' world screws: a column ``S_a`` moves with the
motion ``X_a`` of the joints before it, ``dS_a = ad(X_a) S_a``; a joint origin's component
acts like a fixed screw inserted at that joint (a translation along the parent's axis, or a
rotation about the parent's axis through the origin). No finite difference is taken.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Mapping, Optional, Protocol, cast

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.errors import InputError, ModelError
from pm_dhj.core.rotations import euler_rate_inverse, matrix_to_euler_xyz
from pm_dhj.kinematics.coupling import is_coupling

if TYPE_CHECKING:  # annotations only
    from pm_dhj.model.closed_loop import ClosedLoopModel

RIGHT_TRIVIALISED = ("JointModelSpherical", "JointModelFreeFlyer", "JointModelPlanar")
"""Multi-DoF joints whose velocity is a body twist: each of their columns moves with all the
others of the same joint (``ad(S_b) S_a`` for every ``b != a``); the other multi-DoF joints
compose their axes in order (a column moves with the columns before it)."""

ORIGIN_PARAMETER = re.compile(r"^(?P<joint>.+)\.(?P<part>xyz|rpy)\[(?P<k>[012])\]$")


def ad(x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
    """Lie bracket ``ad(x) y`` of twists ``[v; w]`` (world axes at the world origin), batched
    over the last axis: ``[w_x × v_y + v_x × w_y; w_x × w_y]``."""
    vx, wx, vy, wy = x[:3], x[3:], y[:3], y[3:]
    return np.concatenate(
        [np.cross(wx, vy, axis=0) + np.cross(vx, wy, axis=0), np.cross(wx, wy, axis=0)], axis=0
    )


def _at(twists: NDArray[np.float64], point: NDArray[np.float64]) -> NDArray[np.float64]:
    """Velocities (3, n) of a point of the bodies moved by twists (6, n)."""
    return twists[:3] + np.cross(twists[3:], point[:, None], axis=0)


@dataclass(frozen=True)
class Direction:
    """A direction of differentiation: the tangent ``dq`` (nv,), design screws ``xi`` (6,) or
    (s, 6) each acting on the joints in its row of ``moved`` (njoints,) or (s, njoints)
    (zeros where none), and ``shifts``: world displacements (3,) of body-fixed points that
    are parameters themselves, keyed ``("loop", c, side)`` (side 1 or 2 of constraint ``c``)
    or ``("point", k)`` (the ``k``-th selected point), and ``("frame", c, side)``: the world
    rotation (3,) of a frame loop's anchor frame about its origin. ``columns`` (as ``moved``,
    default ``moved``) says which joints' own columns each screw moves (a joint axis' turn
    moves the joint's body but, for its second screw, not its column)."""

    dq: NDArray[np.float64]
    xi: NDArray[np.float64]
    moved: NDArray[np.float64]
    shifts: Mapping[tuple, NDArray[np.float64]] = field(default_factory=dict)
    columns: Optional[NDArray[np.float64]] = None


class PointMotion(Protocol):
    """``motion(j, p)``: the velocity of a point ``p`` fixed to joint ``j``'s body along one
    direction (:meth:`LoopDifferential.motion_of`)."""

    def __call__(self, j: int, p: NDArray[np.float64]) -> NDArray[np.float64]:
        """The velocity (3,) of the point ``p`` (world, SI) of joint ``j``'s body."""

    def body(self, j: int) -> NDArray[np.float64]:
        """The twist (6,) of joint ``j``'s body."""

    def shift(self, key: tuple) -> NDArray[np.float64]:
        """The displacement (3,) of a point that is a parameter itself (``Direction.shifts``)."""


class LoopDifferential:
    """Everything at one closed configuration needed by the first derivatives."""

    def __init__(self, clm: ClosedLoopModel, q: NDArray[np.float64]) -> None:
        model = clm.model
        for j in range(1, model.njoints):
            name = model.joints[j].shortname()
            if "Mimic" in name or "Composite" in name:
                raise ModelError(
                    f"{clm.source}: joint {model.names[j]!r} ({name}): sensitivities do not "
                    "differentiate mimic or composite joints"
                )
        self.clm, self.model, self.q = clm, model, np.array(q, dtype=float)
        data = model.createData()
        pin.computeJointJacobians(model, data, self.q)
        pin.updateFramePlacements(model, data)
        self.data = data
        nv = model.nv
        self.J = data.J.copy()
        owner = np.zeros(nv, dtype=int)
        for j in range(1, model.njoints):
            jm = model.joints[j]
            owner[jm.idx_v : jm.idx_v + jm.nv] = j
        self.owner = owner
        # support[j, b]: column b belongs to a joint on the path from the root to joint j
        support = np.zeros((model.njoints, nv), dtype=bool)
        for j in range(1, model.njoints):
            support[j] = np.isin(owner, list(model.supports[j])[1:])
        self.support = support
        influence = support[owner].copy()  # joints strictly before, and the column's own joint
        for j in range(1, model.njoints):
            jm = model.joints[j]
            cols = np.arange(jm.idx_v, jm.idx_v + jm.nv)
            right = jm.shortname() in RIGHT_TRIVIALISED
            for a in cols:
                influence[a, cols] = (cols != a) if right else (cols < a)
        self.influence = influence
        self.subtrees = [set(model.subtrees[j]) for j in range(model.njoints)]
        pf = clm.platform_frame
        self.platform_joint = model.frames[pf].parentJoint
        placement = data.oMf[pf]
        self.centre = placement.translation.copy()
        self.rotation = placement.rotation.copy()
        self.angles = matrix_to_euler_xyz(self.rotation)
        self.points = np.array(
            [
                data.oMf[f].act(np.asarray(o, dtype=float))
                for f, o in zip(clm.point_frames, clm.point_offsets)
            ]
        ).reshape(-1, 3)
        self.point_joints = [model.frames[f].parentJoint for f in clm.point_frames]
        self.selector = np.zeros((clm.n_actuated, nv))
        self.selector[np.arange(clm.n_actuated), clm.actuated_idx_v] = 1.0
        self.euler_inverse = euler_rate_inverse(self.angles[0], self.angles[1])
        self.dof = clm.motion.dof
        self.independent = list(clm.motion.independent)
        self.K = self._loop_rows(self.J, None)
        self.Jp = self._platform_jacobian(self.J, None)
        self.weights = np.asarray(clm.step_weights, dtype=float)

    # --- kinematic quantities and their directional derivatives ---------------------------

    def _anchors(self, cm: Any) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        d = self.data
        p1 = d.oMi[cm.joint1_id].act(cm.joint1_placement.translation)
        p2 = d.oMi[cm.joint2_id].act(cm.joint2_placement.translation)
        return p1, p2

    def _loop_rows(self, J: NDArray[np.float64], dirn: Optional[tuple]) -> NDArray[np.float64]:
        """``K`` (rows, nv) in world form (a point loop: the anchors' velocity difference; a
        frame loop: the world twist difference), or its derivative along ``dirn`` =
        ``(dS, motion)`` where ``motion(j, p)`` is the velocity of point ``p`` on joint ``j``."""
        rows = []
        for c, cm in enumerate(self.clm.constraint_models):
            if is_coupling(cm):
                row = np.zeros((1, self.model.nv))
                if dirn is None:
                    jm1, jm2 = self.model.joints[cm.joint1_id], self.model.joints[cm.joint2_id]
                    row[0, jm1.idx_v] += 1.0
                    row[0, jm2.idx_v] -= cm.c1
                rows.append(row)
                continue
            s1, s2 = self.support[cm.joint1_id], self.support[cm.joint2_id]
            if cm.residualSize() == 3:
                p1, p2 = self._anchors(cm)
                if dirn is None:
                    rows.append(np.where(s1, _at(J, p1), 0.0) - np.where(s2, _at(J, p2), 0.0))
                else:
                    dS, motion = dirn
                    d1 = motion(cm.joint1_id, p1) + motion.shift(("loop", c, 1))
                    d2 = motion(cm.joint2_id, p2) + motion.shift(("loop", c, 2))
                    r1 = _at(dS, p1) + np.cross(J[3:], d1[:, None], axis=0)
                    r2 = _at(dS, p2) + np.cross(J[3:], d2[:, None], axis=0)
                    rows.append(np.where(s1, r1, 0.0) - np.where(s2, r2, 0.0))
            elif cm.residualSize() == 6:  # world twists: independent of the anchors
                src = J if dirn is None else dirn[0]
                rows.append(np.where(s1, src, 0.0) - np.where(s2, src, 0.0))
            else:
                raise ModelError(
                    f"{self.clm.source}: loop {cm.name!r}: a constraint of "
                    f"{cm.residualSize()} rows is not differentiated"
                )
        return np.concatenate(rows, axis=0)

    def _platform_jacobian(
        self, J: NDArray[np.float64], dirn: Optional[tuple]
    ) -> NDArray[np.float64]:
        s = self.support[self.platform_joint]
        if dirn is None:
            return np.where(s, np.concatenate([_at(J, self.centre), J[3:]]), 0.0)
        dS, motion = dirn
        dc = motion(self.platform_joint, self.centre)
        lin = _at(dS, self.centre) + np.cross(self.J[3:], dc[:, None], axis=0)
        return np.where(s, np.concatenate([lin, dS[3:]]), 0.0)

    def motion_of(
        self, d: Direction
    ) -> tuple[NDArray[np.float64], PointMotion]:
        """``(dS (6, nv), motion)``: the columns' derivative and ``motion(j, p)``, the velocity
        of a point ``p`` fixed to joint ``j``'s body, along direction ``d``."""
        xi, moved = np.atleast_2d(d.xi), np.atleast_2d(d.moved)  # (s, 6), (s, njoints)
        columns = moved if d.columns is None else np.atleast_2d(d.columns)
        X = self.J @ (self.influence * d.dq[None, :]).T  # (6, nv): motion before each column
        X = X + xi.T @ columns[:, self.owner]
        dS = ad(X, self.J)

        def body(j: int) -> NDArray[np.float64]:
            return self.J @ np.where(self.support[j], d.dq, 0.0) + xi.T @ moved[:, j]

        def motion(j: int, p: NDArray[np.float64]) -> NDArray[np.float64]:
            t = body(j)
            return t[:3] + np.cross(t[3:], p)

        def shift(key: tuple) -> NDArray[np.float64]:
            return np.asarray(d.shifts.get(key, np.zeros(3)), dtype=float)

        motion.body = body  # type: ignore[attr-defined]
        motion.shift = shift  # type: ignore[attr-defined]
        return dS, cast(PointMotion, motion)

    # --- design screws -------------------------------------------------------------------

    def design_direction(self, name: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(xi, moved)`` of the joint-origin parameter ``JOINT.xyz[k]`` / ``JOINT.rpy[k]``."""
        m = ORIGIN_PARAMETER.match(name)
        if m is None:
            raise InputError(
                f"wrt={name!r}: no independent pose coordinate, actuated joint, joint-origin "
                f"component (JOINT.xyz[k], JOINT.rpy[k]) or mechanism parameter of "
                f"{self.clm.source}",
                param="wrt",
            )
        joint, part, k = m["joint"], m["part"], int(m["k"])
        model = self.model
        if not model.existJointName(joint):
            movable = [model.names[j] for j in range(1, model.njoints)]
            raise InputError(
                f"wrt={name!r}: {joint!r} is no movable joint of {self.clm.source} "
                f"(known: {', '.join(movable[:12])}{', ...' if len(movable) > 12 else ''}); "
                "a fixed joint's origin is not differentiated",
                param="wrt",
            )
        j = model.getJointId(joint)
        parent = self.data.oMi[model.parents[j]]
        origin = model.jointPlacements[j]
        moved = np.zeros(model.njoints)
        moved[list(self.subtrees[j])] = 1.0
        if part == "xyz":
            return np.concatenate([parent.rotation[:, k], np.zeros(3)]), moved
        r, p, _ = _rpy(origin.rotation)
        rz = _rot(2, _rpy(origin.rotation)[2])
        local = [rz @ _rot(1, p) @ np.eye(3)[0], rz @ np.eye(3)[1], np.eye(3)[2]][k]
        w = parent.rotation @ local
        o = parent.act(origin.translation)
        return np.concatenate([np.cross(o, w), w]), moved

    # --- the implicit function theorem ---------------------------------------------------

    def task_rows(self) -> NDArray[np.float64]:
        """Rows of the independent pose coordinates' rates per joint velocity."""
        return (self._pose_rates(self.Jp))[self.independent]

    def _pose_rates(self, twists: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.concatenate([twists[:3], self.euler_inverse @ twists[3:]])

    def solve(
        self, matrix: NDArray[np.float64], rhs: NDArray[np.float64], floor: float = 1e-300
    ) -> tuple[NDArray[np.float64], float]:
        """Least-norm (unit-free) solution of ``matrix @ x = rhs`` and its residual relative
        to ``max(|rhs|, floor)``."""
        scaled = matrix / self.weights[None, :]
        z, *_ = np.linalg.lstsq(scaled, rhs, rcond=1e-10)
        x = z / (self.weights[:, None] if z.ndim == 2 else self.weights)
        res = np.linalg.norm(matrix @ x - rhs) / max(np.linalg.norm(rhs), floor)
        return x, float(res)

    def tangent(
        self,
        kind: str,
        index: int,
        xi: NDArray[np.float64],
        moved: NDArray[np.float64],
        shifts: Optional[Mapping[tuple, NDArray[np.float64]]] = None,
        columns: Optional[NDArray[np.float64]] = None,
    ) -> tuple:
        """``(dq, residual)`` of one direction: ``kind`` "pose" (independent coordinate
        ``index``), "actuator" (actuator ``index``) or "design" (``xi``, ``moved``, ``shifts``
        as in :class:`Direction`: the pose held)."""
        nk = self.K.shape[0]
        if kind == "actuator":
            matrix = np.concatenate([self.K, self.selector])
            rhs = np.zeros(len(matrix))
            rhs[nk + index] = 1.0
        else:
            matrix = np.concatenate([self.K, self.task_rows()])
            rhs = np.zeros(len(matrix))
            if kind == "pose":
                rhs[nk + self.independent.index(index)] = 1.0
            else:
                zero = Direction(np.zeros(self.model.nv), xi, moved, dict(shifts or {}), columns)
                dS, motion = self.motion_of(zero)
                rhs[:nk] = -self._loop_residual_change(motion)
                t = motion.body(self.platform_joint)
                twist = np.concatenate([t[:3] + np.cross(t[3:], self.centre), t[3:]])
                rhs[nk:] = -self._pose_rates(twist[:, None])[self.independent, 0]
                # a design change the loops absorb (rhs ~ 0): relative to the change's size
                size = max([float(np.abs(xi).max(initial=0.0))] +
                           [float(np.abs(v).max()) for v in (shifts or {}).values()])
                return self.solve(matrix, rhs, 1e-6 * max(size, 1e-300))
        return self.solve(matrix, rhs)

    def _loop_residual_change(self, motion: PointMotion) -> NDArray[np.float64]:
        out = []
        for c, cm in enumerate(self.clm.constraint_models):
            if is_coupling(cm):
                out.append(np.zeros(1))
            elif cm.residualSize() == 3:
                p1, p2 = self._anchors(cm)
                out.append(motion(cm.joint1_id, p1) + motion.shift(("loop", c, 1))
                           - motion(cm.joint2_id, p2) - motion.shift(("loop", c, 2)))
            else:
                b = motion.body
                p1, p2 = self._anchors(cm)
                out.append(b(cm.joint1_id) + _frame_shift(motion, c, 1, p1)
                           - b(cm.joint2_id) - _frame_shift(motion, c, 2, p2))
        return np.concatenate(out)

    def forward_jacobian(self) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
        """``J_a = J_p Q`` with ``[K; E] Q = [0; I]`` (the screw-free ``J_a``), ``Q``, residual."""
        matrix = np.concatenate([self.K, self.selector])
        rhs = np.zeros((len(matrix), self.clm.n_actuated))
        rhs[self.K.shape[0] :] = np.eye(self.clm.n_actuated)
        Q, res = self.solve(matrix, rhs)
        return self.Jp @ Q, Q, res

    def derivatives(self, d: Direction, Q: NDArray[np.float64]) -> dict[str, NDArray[np.float64]]:
        """Along ``d``: ``dJa`` (6, f), the points' ``da`` (m, 3), ``dpose`` (6,)."""
        dS, motion = self.motion_of(d)
        dirn = (dS, motion)
        dK = self._loop_rows(self.J, dirn)
        dJp = self._platform_jacobian(self.J, dirn)
        matrix = np.concatenate([self.K, self.selector])
        rhs = np.concatenate([-dK @ Q, np.zeros((self.clm.n_actuated, Q.shape[1]))])
        dQ, _ = self.solve(matrix, rhs)
        dJa = dJp @ Q + self.Jp @ dQ
        dc = motion(self.platform_joint, self.centre)
        dw = motion.body(self.platform_joint)[3:]
        dB = np.array([motion(j, p) + motion.shift(("point", k)) for k, (j, p) in
                       enumerate(zip(self.point_joints, self.points))])
        dpose = np.concatenate([dc, self.euler_inverse @ dw])
        return {"Ja": dJa, "a": dB.reshape(-1, 3) - dc, "pose": dpose}


def _frame_shift(motion: PointMotion, c: int, side: int, p: NDArray[np.float64]
                 ) -> NDArray[np.float64]:
    """The world twist (6,) of a frame loop's anchor frame moved on its body (its origin
    ``p`` displaced by ``("loop", c, side)``, turned by ``("frame", c, side)``)."""
    d, w = motion.shift(("loop", c, side)), motion.shift(("frame", c, side))
    return np.concatenate([d + np.cross(p, w), w])


def _rot(axis: int, angle: float) -> NDArray[np.float64]:
    c, s = np.cos(angle), np.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    out = np.eye(3)
    out[i, i], out[i, j], out[j, i], out[j, j] = c, -s, s, c
    return out


def _rpy(rotation: NDArray[np.float64]) -> NDArray[np.float64]:
    """URDF roll, pitch, yaw (``R = Rz(y) Ry(p) Rx(r)``) of a rotation matrix."""
    return np.asarray(pin.rpy.matrixToRpy(np.asarray(rotation, dtype=float)))


def pose_index(name: str) -> Optional[int]:
    """The index of a pose coordinate name (``x`` to ``rz``), else None."""
    return POSE_COORDS.index(name) if name in POSE_COORDS else None


__all__ = ["Direction", "LoopDifferential", "ad", "pose_index"]
