"""Kinematics stage, batched inverse closure: Gauss-Newton on many poses at once.

The solver is the one damped Gauss-Newton of every closure (:mod:`.newton`).

The kinematics of a batch — joint placements, the world joint Jacobian, the loop residuals and
their Jacobian — come from the model's compiled tree (:mod:`.compiled`: a few NumPy calls per
tree level for all poses, no Python call per pose). For a joint type the tree does not compile,
they come from Pinocchio on one configuration at a time (:meth:`PoseClosure._pinocchio_pass`,
six calls for four loops). The rest — platform pose and Euler angles, the pose rows of the
residual, weights, convergence tests, the Newton solves (one batched LAPACK call), the line
search (:func:`~pm_dhj.kinematics.newton.solve_batch`) — runs on arrays over the poses.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any, Optional, Union

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.core.conventions import euler_rate_inverse, matrix_to_euler_xyz
from pm_dhj.core.spatial import skew
from pm_dhj.kinematics.cache import once_per_model
from pm_dhj.kinematics.closure import tolerance_of, unclosed_error
from pm_dhj.kinematics.compiled import CompiledLoops, compile_tree
from pm_dhj.kinematics.newton import MAX_ITERATIONS, newton_steps, solve_batch
from pm_dhj.kinematics.working_mode import branch_signs, mode_geometry
from pm_dhj.mechanism.record import ConstraintData, Mechanism


@dataclass(frozen=True)
class Solution:
    """Batched closure results for k poses: ``q`` (k, nq), ``pose`` (k, 6) solved, ``residual``
    (k, m), ``converged`` (k,), and at ``q`` the world joint Jacobians ``joint_jacobian``
    (k, 6, nv), the placements of :attr:`PoseClosure.joints` (``rotations`` (k, nj, 3, 3),
    ``translations`` (k, nj, 3)) and the loop-constraint Jacobian ``loop_jacobian``
    (k, rows, nv)."""

    q: np.ndarray
    pose: np.ndarray
    residual: np.ndarray
    converged: np.ndarray
    joint_jacobian: np.ndarray
    rotations: np.ndarray
    translations: np.ndarray
    loop_jacobian: Optional[np.ndarray] = None


class PoseClosure:
    """The inverse closure problem of one loaded model: loops plus the platform's independent
    pose coordinates (seed eq. irk's configuration), solved for batches of poses.

    ``compiled``: use the compiled tree where the model's joints and loops allow it (default);
    ``False`` forces Pinocchio's per-pose pass (the reference; tests and benchmarks)."""

    def __init__(self, clm: Mechanism, compiled: bool = True) -> None:
        self.clm = clm
        self.tolerance, self.rcond = tolerance_of(clm)
        self.tree: Any
        self.loops: Any
        self.tree, self.loops = _compiled(clm) if compiled else (None, None)
        model = clm.model
        self.platform_joint = model.frames[clm.platform_frame].parentJoint
        cones = [j for cone in clm.cones for j in (cone.joint1, cone.joint2)]
        self.mode = mode_geometry(clm)
        self.joints = tuple(
            dict.fromkeys(
                [
                    self.platform_joint,
                    *(model.frames[f].parentJoint for f in clm.point_frames),
                    *cones,
                    *self.mode.joints,
                ]
            )
        )
        self.frame = model.frames[clm.platform_frame].placement
        assert clm.motion is not None  # a pose task (the engine refuses motion: joints)
        self.indices = np.array(clm.motion.independent)
        self.angular = self.indices >= 3
        self.rows = clm.n_constraint_rows
        support = set(model.supports[self.platform_joint])
        self.columns = np.zeros(model.nv, dtype=bool)
        for j in support - {0}:
            joint = model.joints[j]
            self.columns[joint.idx_v : joint.idx_v + joint.nv] = True
        sign = self.loops.row_sign if self.loops is not None else np.zeros((0, model.nv))
        self.column_sign = np.concatenate(
            [sign, np.tile(self.columns.astype(float), (len(self.indices), 1))]
        )
        self.weights = np.concatenate(
            [clm.constraint_weights, np.where(self.indices < 3, 1 / clm.size, 1.0)]
        )
        self.step_weights = clm.step_weights

    @cached_property
    def work(self) -> tuple[pin.Data, list[ConstraintData]]:
        return self.clm.new_data()

    def branch_signs(
        self, solution: Solution, which: Union[slice, NDArray[np.float64]] = slice(None)
    ) -> NDArray[np.float64]:
        """The working-mode signs (k, n_limbs) of ``solution``'s poses ``which``
        (:func:`~pm_dhj.kinematics.working_mode.branch_signs`)."""
        rot, trans = solution.rotations[which], solution.translations[which]
        return branch_signs(
            self.mode,
            solution.joint_jacobian[which],
            lambda j: (rot[:, self.joints.index(j)], trans[:, self.joints.index(j)]),
        )

    def evaluate(
        self, q: NDArray[np.float64], target: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], tuple[NDArray[np.float64], ...]]:
        """Residuals (k, m), Jacobians (k, m, nv) and the kinematics at configurations ``q``
        (k, nq) for target poses ``target`` (k, 6)."""
        if self.tree is not None:
            res, rows, jw, rot, trans = self._compiled_pass(q)
        else:
            res, loop_jac, jw, rot, trans = self._pinocchio_passes(q)
        coords, platform_rows = self._platform(rot[:, 0], trans[:, 0])
        err = coords[:, self.indices] - target[:, self.indices]
        err[:, self.angular] = (err[:, self.angular] + np.pi) % (2 * np.pi) - np.pi
        res[:, self.rows :] = err
        if self.tree is None:  # Pinocchio gave the loops' Jacobian itself
            jac = np.concatenate([loop_jac, (platform_rows @ jw) * self.columns], axis=1)
        else:
            jac = (np.concatenate([rows, platform_rows], axis=1) @ jw) * self.column_sign
        return res, jac, (coords, jw, rot, trans)

    def _compiled_pass(self, q):
        """The kinematics of all poses at once from the compiled tree: residuals (k, m) with
        the loops' rows filled, the rows mapping ``data.J`` to the loops' Jacobian (k, rows,
        6), ``data.J``, and the placements of :attr:`joints`."""
        with np.errstate(all="ignore"):  # non-finite poses are caught by the sanity test
            frames = self.tree.placements(q)
            jw = self.tree.jacobians(frames)
            res = np.empty((len(q), self.rows + len(self.indices)))
            res[:, : self.rows], rows = self.loops.evaluate(frames)
        picked = frames[list(self.joints)].swapaxes(0, 1)
        return res, rows, jw, picked[..., :3], picked[..., 3]

    def _pinocchio_passes(self, q):
        """The kinematics pose by pose from Pinocchio: residuals (k, m) with the loops' rows
        filled, the loops' Jacobian (k, rows, nv), ``data.J`` and the placements."""
        k, nv = len(q), self.clm.model.nv
        res = np.empty((k, self.rows + len(self.indices)))
        loop_jac = np.empty((k, self.rows, nv))
        jw = np.empty((k, 6, nv))
        rot = np.empty((k, len(self.joints), 3, 3))
        trans = np.empty((k, len(self.joints), 3))
        for i in range(k):
            self._pinocchio_pass(q[i], res[i], loop_jac[i], jw[i], rot[i], trans[i])
        return res, loop_jac, jw, rot, trans

    def _pinocchio_pass(self, q, res, jac, jw, rot, trans):
        """The per-pose part: Pinocchio's joint kinematics and loop constraints at ``q``,
        copied out of Pinocchio's views with one call per array (a hot path)."""
        clm, (data, cdatas) = self.clm, self.work
        pin.computeJointJacobians(clm.model, data, q)
        for cm, cd in zip(clm.constraint_models, cdatas):
            cm.calc(clm.model, data, cd)
        rows = self.rows
        np.concatenate([cd.constraint_position_error for cd in cdatas], out=res[:rows])
        np.concatenate(
            [cm.jacobian(clm.model, data, cd) for cm, cd in zip(clm.constraint_models, cdatas)],
            out=jac,
        )
        jw[:] = data.J
        for n, j in enumerate(self.joints):
            placement = data.oMi[j]
            rot[n], trans[n] = placement.rotation, placement.translation

    def _platform(self, rot, trans):
        """Platform pose ``(x, y, z, rx, ry, rz)`` (k, 6) and the rows (k, len(indices), 6)
        that turn the world joint Jacobian (restricted to the platform's support columns) into
        the rates of its independent coordinates: the centre's velocity ``v - c x w`` and the
        Euler-angle rates ``E^-1 w`` (LOCAL_WORLD_ALIGNED, then Euler rates)."""
        r_frame = rot @ self.frame.rotation
        centre = trans + rot @ self.frame.translation
        angles = matrix_to_euler_xyz(r_frame)
        rows = np.zeros((len(rot), 6, 6))
        rows[:, :3, :3] = np.eye(3)
        rows[:, :3, 3:] = -skew(centre)
        rows[:, 3:, 3:] = euler_rate_inverse(angles[:, 0], angles[:, 1])
        return np.concatenate([centre, angles], axis=-1), rows[:, self.indices]

    def integrate(self, q: NDArray[np.float64], dq: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.tree is not None:
            with np.errstate(all="ignore"):
                return self.tree.integrate(q, dq)
        return np.array([pin.integrate(self.clm.model, a, b) for a, b in zip(q, dq)])

    def extrapolate(self, q0: NDArray[np.float64], q1: NDArray[np.float64]) -> NDArray[np.float64]:
        """First-order predictor over a batch: ``q1 + (q1 - q0)`` on the configuration manifold."""
        if self.tree is not None:
            with np.errstate(all="ignore"):
                return self.tree.integrate(q1, self.tree.difference(q0, q1))
        model = self.clm.model
        return np.array(
            [pin.integrate(model, b, pin.difference(model, a, b)) for a, b in zip(q0, q1)]
        )

    def solve(
        self,
        targets: NDArray[np.float64],
        q0: NDArray[np.float64],
        max_iterations: int = MAX_ITERATIONS,
        rough: Optional[float] = None,
    ) -> Solution:
        """Close the loops at ``targets`` (k, 6) from ``q0`` (k, nq) -> :class:`Solution`.

        ``rough``: a looser unit-free tolerance, met without the polish step (the stepping
        stones of a continuation, whose only job is to stay in the working mode)."""
        state = solve_batch(self, q0, targets, max_iterations, rough)
        coords, jw, rot, trans = state.kin
        loops = state.jac[:, : self.rows]
        return Solution(state.q, coords, state.r, state.converged, jw, rot, trans, loops)


def _compiled(clm):
    """The model's compiled tree and loops, or ``(None, None)`` where they do not compile;
    compiled once per loaded model."""
    return once_per_model(clm, "compiled_kinematics", _compile)


def _compile(clm):
    tree = compile_tree(clm.model)
    if tree is None or not CompiledLoops.supported(clm.constraint_models):
        return (None, None)
    return (tree, CompiledLoops(tree, clm.constraint_models))


def close_at_pose(
    clm: Mechanism, pose: NDArray[np.float64], q0: NDArray[np.float64]
) -> tuple[NDArray[np.float64], ...]:
    """Inverse closure of one pose: joints ``q`` with the platform at ``pose``'s independent
    coordinates (model units, rad; the dependent ones are solved), from the guess ``q0``
    (which sets the working mode). Returns ``(q, pose)`` with the full solved pose; raises
    :class:`~pm_dhj.core.errors.ClosureError`. The same solver as a batch of many poses."""
    solution = PoseClosure(clm).solve(np.asarray(pose, float)[None], np.asarray(q0, float)[None])
    if not solution.converged[0]:
        raise unclosed_error(clm, solution.residual[0], "the pose")
    return solution.q[0], solution.pose[0]


__all__ = ["PoseClosure", "Solution", "close_at_pose", "newton_steps"]
