"""Kinematics stage, compiled tree: a loaded Pinocchio model evaluated on N configurations.

Pinocchio is the loader and the reference; this module reads a model's constant description
(parents, joint placements, joint types and axes) once and then evaluates, for a batch of
configurations ``q`` (N, nq) in a handful of NumPy calls per tree level:

* the joint placements ``oMi`` as joint-major frames ``[R | t]`` (njoints, N, 3, 4), as
  ``pin.forwardKinematics``;
* the world joint Jacobian ``data.J`` (N, 6, nv), as ``pin.computeJointJacobians`` (columns
  ``[v; w]``, ``v`` the velocity of the point at the world origin);
* ``integrate`` and ``difference`` on the configuration manifold, as ``pin.integrate`` /
  ``pin.difference``;
* the residuals and Jacobians of the loop-closure constraints (:class:`CompiledLoops`), as
  ``calc`` / ``jacobian`` of Pinocchio 4.1's ``PointAnchorConstraintModel`` (residual
  ``c1Mc2.translation``, Jacobian ``R1^T (v2 - v1)`` at the second anchor) and
  ``FrameAnchorConstraintModel`` (residual ``log6(c1Mc2)``, Jacobian ``Ad(c1Mo) (J2 - J1)``).

The closure then runs batched without a Python call per pose. Joint types it does not know
(composite, mimic, planar, ...) make :func:`compile_tree` return ``None``: the caller keeps
Pinocchio's per-pose pass. ``tests/kinematics/test_compiled.py`` checks every bundled model
against Pinocchio to 1e-12.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any, Optional, Union

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.core.rotations import (
    SMALL_ANGLE,
    log3,
    quaternion_conjugate,
    quaternion_log,
    quaternion_matrix,
    quaternion_product,
    quaternion_step,
)
from pm_dhj.core.spatial import skew

"""Below this rotation angle (rad) the exp/log coefficients use their Taylor series (their
closed forms lose digits to cancellation there; the series' error is below 1e-17)."""


@dataclass(frozen=True)
class _Group:
    """Joints of one kind: ids, their q and v indices, axes (1-DoF kinds)."""

    ids: np.ndarray
    iq: np.ndarray
    iv: np.ndarray
    axes: Any = None  # (joints, 3) for the 1-DoF kinds


_ONE_DOF = {
    "JointModelRX": "revolute",
    "JointModelRY": "revolute",
    "JointModelRZ": "revolute",
    "JointModelRevoluteUnaligned": "revolute",
    "JointModelRUBX": "unbounded",
    "JointModelRUBY": "unbounded",
    "JointModelRUBZ": "unbounded",
    "JointModelRevoluteUnboundedUnaligned": "unbounded",
    "JointModelPX": "prismatic",
    "JointModelPY": "prismatic",
    "JointModelPZ": "prismatic",
    "JointModelPrismaticUnaligned": "prismatic",
}
_MULTI_DOF = {"JointModelFreeFlyer": ("free", 6), "JointModelSpherical": ("spherical", 3)}


def _joint_kind(joint, neutral):
    """``(kind, axis)`` of a Pinocchio joint model, or ``(None, None)`` if not compiled. The
    axis of a 1-DoF joint is read from its motion subspace (the bindings do not expose every
    joint type's axis)."""
    name = joint.shortname()
    if name in _ONE_DOF:
        jdata = joint.createData()
        joint.calc(jdata, neutral)
        motion = np.array(jdata.S).reshape(6)
        kind = _ONE_DOF[name]
        return kind, motion[:3] if kind == "prismatic" else motion[3:]
    multi = _MULTI_DOF.get(name)
    return (multi[0], None) if multi and joint.nv == multi[1] else (None, None)


class CompiledTree:
    """The kinematic tree of one Pinocchio model, batched over configurations.

    Placements are *joint-major* frames ``[R | t]``, shape (njoints, N, 3, 4): one matrix
    product per joint and tree level composes a whole batch (the cost of NumPy's stacked 3x3
    products, not of a Python call per pose)."""

    def __init__(
        self,
        model: pin.Model,
        groups: dict[str, _Group],
        levels: list[tuple[NDArray[np.int_], NDArray[np.int_]]],
    ) -> None:
        self.nq, self.nv, self.njoints = model.nq, model.nv, model.njoints
        self.parents = np.array(model.parents)
        self.levels = levels
        self.groups = groups
        self.placement = np.array(
            [np.column_stack([m.rotation, m.translation]) for m in model.jointPlacements]
        )
        self.supports = np.zeros((model.njoints, model.nv))
        for j in range(1, model.njoints):
            for i in model.supports[j][1:]:
                joint = model.joints[i]
                self.supports[j, joint.idx_v : joint.idx_v + joint.nv] = 1.0
        if "prismatic" in groups:  # each prismatic joint's direction in its parent's frame
            ids = groups["prismatic"].ids
            self.slides = _apply(self.placement[ids, :, :3], groups["prismatic"].axes)
        linear = [k for k in ("revolute", "prismatic") if k in groups]
        self.linear_q = np.concatenate([groups[k].iq for k in linear] or [np.zeros(0, int)])
        self.linear_v = np.concatenate([groups[k].iv for k in linear] or [np.zeros(0, int)])
        self.turns = {
            kind: _rodrigues_terms(self.placement[g.ids, :, :3], g.axes)
            for kind, g in groups.items()
            if kind in ("revolute", "unbounded")
        }

    def placements(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        """Joint placements ``oMi`` at ``q`` (N, nq) as joint-major frames (njoints, N, 3, 4),
        ``[..., :3]`` the rotation and ``[..., 3]`` the translation; joint 0 (the universe)
        is the identity."""
        frames = self._local(np.asarray(q, dtype=float))
        for ids, parent in self.levels:
            up = frames[parent]
            local = frames[ids]
            frames[ids] = up[..., :3] @ local
            frames[ids, ..., 3] += up[..., 3]
        return frames

    def _local(self, q):
        """Each joint's placement in its parent's frame, ``jointPlacement * M_j(q)``."""
        n = len(q)
        frames = np.empty((self.njoints, n, 3, 4))
        frames[:] = self.placement[:, None]
        g = self.groups
        if "revolute" in g:
            angle = q[:, g["revolute"].iq].T
            self._rotate(frames, "revolute", np.cos(angle), np.sin(angle))
        if "unbounded" in g:
            iq = g["unbounded"].iq
            self._rotate(frames, "unbounded", q[:, iq].T, q[:, iq + 1].T)
        if "prismatic" in g:
            ids = g["prismatic"].ids
            frames[ids, :, :, 3] += self.slides[:, None] * q[:, g["prismatic"].iq].T[..., None]
        for kind in ("free", "spherical"):
            if kind in g:
                ids, iq = g[kind].ids, g[kind].iq
                rot = self.placement[ids, None, :, :3]
                if kind == "free":
                    frames[ids, :, :, 3] += _apply(rot, _take(q, iq, 3).swapaxes(0, 1))
                    iq = iq + 3
                frames[ids, :, :, :3] = rot @ quaternion_matrix(_take(q, iq, 4).swapaxes(0, 1))
        return frames

    def _rotate(self, frames, kind, cos, sin):
        """Local rotations ``Rp Rot(a, theta) = Rp + sin Rp[a]x + (1 - cos) Rp[a]x^2``
        (Rodrigues) for the joints of ``kind``, angles given by ``cos``, ``sin`` (joints, N)."""
        ids = self.groups[kind].ids
        coefficients = np.stack([np.ones_like(cos), sin, 1.0 - cos], axis=-1)  # (joints, N, 3)
        turned = coefficients @ self.turns[kind]  # one product: (joints, N, 3) x (joints, 3, 9)
        frames[ids, :, :, :3] = turned.reshape(cos.shape + (3, 3))

    def jacobians(self, frames: NDArray[np.float64]) -> NDArray[np.float64]:
        """World joint Jacobian ``data.J`` (N, 6, nv) from the placements: the column of a
        joint's DoF is its motion subspace moved to world axes and the world origin."""
        n = frames.shape[1]
        jac = np.zeros((n, 6, self.nv))
        g = self.groups
        for kind in ("revolute", "unbounded", "prismatic"):
            if kind not in g:
                continue
            ids = g[kind].ids
            axis = np.einsum("nkij,nj->nki", frames[ids][..., :3], g[kind].axes)  # (joints, N, 3)
            if kind == "prismatic":
                jac[:, :3, g[kind].iv] = axis.transpose(1, 2, 0)
                continue
            jac[:, :3, g[kind].iv] = np.cross(frames[ids, :, :, 3], axis).transpose(1, 2, 0)
            jac[:, 3:, g[kind].iv] = axis.transpose(1, 2, 0)
        for kind in ("free", "spherical"):
            if kind not in g:
                continue
            for j, iv in zip(g[kind].ids, g[kind].iv):
                r, p = frames[j, :, :, :3], frames[j, :, :, 3]
                angular = slice(iv + 3, iv + 6) if kind == "free" else slice(iv, iv + 3)
                if kind == "free":
                    jac[:, :3, iv : iv + 3] = r
                jac[:, :3, angular] = skew(p) @ r
                jac[:, 3:, angular] = r
        return jac

    def integrate(self, q: NDArray[np.float64], dq: NDArray[np.float64]) -> NDArray[np.float64]:
        """``pin.integrate`` over a batch: ``q`` (N, nq) moved by the tangent ``dq`` (N, nv)."""
        q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
        out = q.copy()
        g = self.groups
        out[:, self.linear_q] += dq[:, self.linear_v]
        if "unbounded" in g:
            iq, step = g["unbounded"].iq, dq[:, g["unbounded"].iv]
            c, s, cs, sn = q[:, iq], q[:, iq + 1], np.cos(step), np.sin(step)
            c2, s2 = c * cs - s * sn, s * cs + c * sn
            norm = np.hypot(c2, s2)
            out[:, iq], out[:, iq + 1] = c2 / norm, s2 / norm
        for iq, iv in zip(g["free"].iq, g["free"].iv) if "free" in g else ():
            v, w, quat = dq[:, iv : iv + 3], dq[:, iv + 3 : iv + 6], q[:, iq + 3 : iq + 7]
            shift = _apply(quaternion_matrix(quat), _exp_translation(w, v))
            out[:, iq : iq + 3] += shift
            out[:, iq + 3 : iq + 7] = quaternion_step(quat, w)
        for iq, iv in zip(g["spherical"].iq, g["spherical"].iv) if "spherical" in g else ():
            out[:, iq : iq + 4] = quaternion_step(q[:, iq : iq + 4], dq[:, iv : iv + 3])
        return out

    def difference(self, q0: NDArray[np.float64], q1: NDArray[np.float64]) -> NDArray[np.float64]:
        """``pin.difference`` over a batch: the tangent (N, nv) from ``q0`` to ``q1``."""
        q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
        out = np.zeros((len(q0), self.nv))
        g = self.groups
        out[:, self.linear_v] = q1[:, self.linear_q] - q0[:, self.linear_q]
        if "unbounded" in g:
            iq = g["unbounded"].iq
            c0, s0, c1, s1 = q0[:, iq], q0[:, iq + 1], q1[:, iq], q1[:, iq + 1]
            out[:, g["unbounded"].iv] = np.arctan2(c0 * s1 - s0 * c1, c0 * c1 + s0 * s1)
        for iq, iv in zip(g["free"].iq, g["free"].iv) if "free" in g else ():
            quat0, quat1 = q0[:, iq + 3 : iq + 7], q1[:, iq + 3 : iq + 7]
            w = quaternion_log(quaternion_product(quaternion_conjugate(quat0), quat1))
            shift = _apply(
                quaternion_matrix(quat0).swapaxes(-1, -2), q1[:, iq : iq + 3] - q0[:, iq : iq + 3]
            )
            out[:, iv : iv + 3], out[:, iv + 3 : iv + 6] = _log_translation(w, shift), w
        for iq, iv in zip(g["spherical"].iq, g["spherical"].iv) if "spherical" in g else ():
            start, end = q0[:, iq : iq + 4], q1[:, iq : iq + 4]
            relative = quaternion_product(quaternion_conjugate(start), end)
            out[:, iv : iv + 3] = quaternion_log(relative)
        return out


def compile_tree(model: pin.Model) -> Optional[CompiledTree]:
    """A :class:`CompiledTree` of ``model``, or ``None`` if a joint type is not compiled."""
    members: dict = {}
    neutral = pin.neutral(model)
    for j in range(1, model.njoints):
        joint = model.joints[j]
        kind, axis = _joint_kind(joint, neutral)
        if kind is None:
            return None
        members.setdefault(kind, []).append((j, joint.idx_q, joint.idx_v, axis))
    groups = {
        kind: _Group(
            np.array([m[0] for m in rows]),
            np.array([m[1] for m in rows]),
            np.array([m[2] for m in rows]),
            None if rows[0][3] is None else np.array([m[3] for m in rows]),
        )
        for kind, rows in members.items()
    }
    depth = np.zeros(model.njoints, dtype=int)
    for j in range(1, model.njoints):
        depth[j] = depth[model.parents[j]] + 1
    # joints whose parent is the universe keep their local placement: no product
    levels = [
        (ids, np.array(model.parents)[ids])
        for d in range(2, depth.max(initial=0) + 1)
        for ids in [np.flatnonzero(depth == d)]
    ]
    return CompiledTree(model, groups, levels)


class CompiledLoops:
    """The loop-closure constraints of a loaded model (Pinocchio 4.1 anchor constraints),
    batched over configurations: residuals (N, rows) and Jacobians (N, rows, nv)."""

    def __init__(
        self,
        tree: CompiledTree,
        constraint_models: Sequence[
            Union[pin.PointAnchorConstraintModel, pin.FrameAnchorConstraintModel]
        ],
    ) -> None:
        self.tree = tree
        self.kinds = []
        start = 0
        for cm in constraint_models:
            rows = 3 if type(cm).__name__ == "PointAnchorConstraintModel" else 6
            self.kinds.append((rows, start))
            start += rows
        self.rows = start
        self.joint1 = np.array([cm.joint1_id for cm in constraint_models])
        self.joint2 = np.array([cm.joint2_id for cm in constraint_models])
        self.rot1 = np.array([cm.joint1_placement.rotation for cm in constraint_models])
        self.trans1 = np.array([cm.joint1_placement.translation for cm in constraint_models])
        self.rot2 = np.array([cm.joint2_placement.rotation for cm in constraint_models])
        self.trans2 = np.array([cm.joint2_placement.translation for cm in constraint_models])
        self.sign = tree.supports[self.joint2] - tree.supports[self.joint1]
        point = np.array([rows == 3 for rows, _ in self.kinds], dtype=bool)
        self.point, self.frame = np.flatnonzero(point), np.flatnonzero(~point)
        self.point_rows = _row_index(self.kinds, self.point)
        self.frame_rows = _row_index(self.kinds, self.frame)
        self.row_sign = np.repeat(self.sign, [rows for rows, _ in self.kinds], axis=0)

    @classmethod
    def supported(cls, constraint_models: Iterable[object]) -> bool:
        """Whether every loop is an anchor constraint this class evaluates."""
        names = {"PointAnchorConstraintModel", "FrameAnchorConstraintModel"}
        return all(type(cm).__name__ in names for cm in constraint_models)

    def evaluate(self, frames: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """Residuals (N, rows) and the rows ``X`` (N, rows, 6) at the placements ``frames``
        (:meth:`CompiledTree.placements`): the loops' Jacobian is ``(X @ data.J) *
        row_sign``, ``row_sign`` (rows, nv) the +1 / -1 of each column on the second / first
        side of a loop (``J2 - J1``)."""
        f1, f2 = frames[self.joint1], frames[self.joint2]  # (loops, N, 3, 4)
        r1 = f1[..., :3] @ self.rot1[:, None]
        p1 = f1[..., 3] + np.einsum("lkij,lj->lki", f1[..., :3], self.trans1)
        p2 = f2[..., 3] + np.einsum("lkij,lj->lki", f2[..., :3], self.trans2)
        r1t = np.swapaxes(r1, -1, -2)
        err_t = np.einsum("lkji,lkj->lki", r1, p2 - p1)  # R1^T (p2 - p1)
        n = frames.shape[1]
        res = np.empty((n, self.rows))
        rows = np.zeros((n, self.rows, 6))
        if self.point.size:
            k = self.point
            block = np.concatenate([r1t[k], -r1t[k] @ skew(p2[k])], axis=-1)  # (L, N, 3, 6)
            res[:, self.point_rows] = err_t[k].swapaxes(0, 1).reshape(n, -1)
            rows[:, self.point_rows] = block.swapaxes(0, 1).reshape(n, -1, 6)
        if self.frame.size:
            k = self.frame
            r2 = f2[k, ..., :3] @ self.rot2[k, None]
            v, w = log6(r1t[k] @ r2, err_t[k])
            res[:, self.frame_rows] = np.concatenate([v, w], axis=-1).swapaxes(0, 1).reshape(n, -1)
            block = np.zeros(r1t[k].shape[:2] + (6, 6))
            block[..., :3, :3], block[..., 3:, 3:] = r1t[k], r1t[k]
            block[..., :3, 3:] = -r1t[k] @ skew(p1[k])
            rows[:, self.frame_rows] = block.swapaxes(0, 1).reshape(n, -1, 6)
        return res, rows

    def jacobian(
        self, frames: NDArray[np.float64], jac: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], ...]:
        """Residuals (N, rows) and Jacobians (N, rows, nv), as Pinocchio's ``calc`` and
        ``jacobian`` of each loop, from the placements and ``data.J`` (N, 6, nv)."""
        res, rows = self.evaluate(frames)
        return res, (rows @ jac) * self.row_sign


def _row_index(kinds, which):
    """The stacked residual's rows of the loops ``which``."""
    rows = [np.arange(kinds[i][1], kinds[i][1] + kinds[i][0]) for i in which]
    return np.concatenate(rows) if rows else np.zeros(0, dtype=int)


def _rodrigues_terms(rot, axes):
    """``(Rp, Rp [a]x, Rp [a]x^2)`` per joint, stacked (joints, 3, 9): its local rotation is
    their combination with ``1, sin, 1 - cos``."""
    k = skew(axes)
    return np.stack([rot, rot @ k, rot @ k @ k], axis=1).reshape(len(rot), 3, 9)


def _apply(rot, vec):
    """``rot @ vec`` over leading dimensions: (..., 3, 3) times (..., 3) -> (..., 3)."""
    return np.einsum("...ij,...j->...i", rot, vec)


def _take(q, start, width):
    """Columns ``start + 0 .. width-1`` of ``q`` (N, n) per joint: (N, joints, width)."""
    return q[:, start[:, None] + np.arange(width)]


def _exp_translation(w, v):
    """Translation of ``exp6([v; w])``: ``V(w) v`` with ``V = I + b [w]x + c [w]x^2``."""
    theta2 = np.einsum("...i,...i->...", w, w)
    theta = np.sqrt(theta2)
    small = theta < SMALL_ANGLE
    safe = np.where(small, 1.0, theta)
    b = np.where(small, 0.5 - theta2 / 24, (1 - np.cos(theta)) / safe**2)
    c = np.where(small, 1 / 6 - theta2 / 120, (theta - np.sin(theta)) / safe**3)
    wv = np.cross(w, v)
    return v + b[..., None] * wv + c[..., None] * np.cross(w, wv)


def log6(rot: NDArray[np.float64], trans: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    """``pin.log6`` of placements (rotations (..., 3, 3), translations (..., 3)): the twist
    ``(v, w)`` with ``exp6([v; w])`` the placement, ``v = V(w)^-1 t``."""
    w = log3(rot)
    return _log_translation(w, trans), w


def _log_translation(w, trans):
    """``V(w)^-1 trans``, the translational part of ``log6`` of ``(exp3(w), trans)``."""
    theta2 = np.einsum("...i,...i->...", w, w)
    theta = np.sqrt(theta2)
    small = theta < SMALL_ANGLE
    safe = np.where(small, 1.0, theta)
    half = 0.5 * safe
    # V^-1 = I - [w]x / 2 + c [w]x^2, c = (1 - (theta/2) cot(theta/2)) / theta^2
    c = np.where(small, 1 / 12 + theta2 / 720, (1 - half / np.tan(half)) / safe**2)
    wt = np.cross(w, trans)
    return trans - 0.5 * wt + c[..., None] * np.cross(w, wt)


__all__ = ["CompiledLoops", "CompiledTree", "compile_tree", "log6"]
