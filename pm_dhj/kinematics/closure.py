"""Kinematics stage, loop closure: damped Gauss-Newton on Pinocchio's constraint residuals.

Two problems share one solver (:func:`~pm_dhj.kinematics.newton.solve_batch`, batched; a
single closure is a batch of one through :func:`gauss_newton`):

* inverse (:func:`pm_dhj.kinematics.batched.close_at_pose`, batched over poses there): the
  platform's independent pose coordinates are given; every joint and the dependent
  coordinates are solved so that all loops close;
* forward (:func:`close_at_actuators`): the actuated joints are given; the platform pose
  and every passive joint are solved.

The working mode is the one of the initial guess (warm start from a neighbouring solution).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable, Optional, Union

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.core.conventions import matrix_to_euler_xyz
from pm_dhj.core.errors import ClosureError
from pm_dhj.kinematics.joint_values import is_unbounded, joint_value, wrap_angle
from pm_dhj.kinematics.newton import MAX_ITERATIONS, SANE, solve_batch
from pm_dhj.mechanism.record import RANK_RCOND, ConstraintData, Mechanism
from pm_dhj.mechanism.task import CLOSURE_TOLERANCE

if TYPE_CHECKING:  # annotations only
    from pinocchio.pinocchio_pywrap_default import (
        Data,
        FrameAnchorConstraintData,
        PointAnchorConstraintData,
    )


TOLERANCE = CLOSURE_TOLERANCE
"""Closure tolerance, unit-free (:data:`pm_dhj.mechanism.task.CLOSURE_TOLERANCE`)."""


def constraint_residual(
    clm: Mechanism,
    data: Data,
    cdatas: list[Union[PointAnchorConstraintData, FrameAnchorConstraintData]],
    q: NDArray[np.float64],
    extra_rows: int = 0,
) -> tuple[NDArray[np.float64], ...]:
    """Stacked loop residuals and their Jacobian (rows: loops in order; columns: nv).

    Runs the kinematics that the constraint calls need (joint placements, joint Jacobians,
    frame placements) on ``data``. ``extra_rows`` leaves room below for a caller's own rows.
    """
    pin.computeJointJacobians(clm.model, data, q)
    pin.updateFramePlacements(clm.model, data)
    rows = clm.n_constraint_rows
    res = np.empty(rows + extra_rows)
    jac = np.empty((rows + extra_rows, clm.model.nv))
    for cm, cd, (a, b) in zip(clm.constraint_models, cdatas, clm.loop_rows):
        cm.calc(clm.model, data, cd)
        res[a:b] = cd.constraint_position_error
        jac[a:b] = cm.jacobian(clm.model, data, cd)
    return res, jac


def unit_free_jacobian(clm: Mechanism, q: NDArray[np.float64]) -> NDArray[np.float64]:
    """The loop-constraint Jacobian at ``q`` made unit-free, ``W_r J_c W_q^-1`` (length rows and
    length columns divided by / multiplied by the model size): its rank and singular values
    are the same in every length unit. An InputError-free ClosureError if it is not finite."""
    data, cdatas = clm.new_data()
    _, jac = constraint_residual(clm, data, cdatas, q)
    free = clm.constraint_weights[:, None] * jac / clm.step_weights[None, :]
    if not _sane(free):
        raise ClosureError("the loop-constraint Jacobian is not finite at this configuration")
    return free


def rank(matrix: NDArray[np.float64], rcond: float = RANK_RCOND) -> int:
    """Numerical rank: singular values above ``rcond`` times the largest."""
    sv = np.linalg.svd(matrix, compute_uv=False)
    return int(np.sum(sv > rcond * max(sv[0], 1e-300))) if sv.size else 0


def loop_residuals(clm: Mechanism, residual: NDArray[np.float64]) -> list[float]:
    """Split a stacked residual into one norm per loop."""
    with np.errstate(over="ignore", invalid="ignore"):  # an insane residual: inf, no warning
        return [float(np.linalg.norm(residual[a:b])) for a, b in clm.loop_rows]


def gauss_newton(
    evaluate: Callable[[NDArray[np.float64]], tuple[NDArray[np.float64], ...]],
    q0: NDArray[np.float64],
    integrate: Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]],
    weights: NDArray[np.float64],
    step_weights: NDArray[np.float64],
    square: bool = False,
    max_iterations: int = MAX_ITERATIONS,
    tolerance: float = TOLERANCE,
    rcond: float = RANK_RCOND,
) -> tuple[NDArray[np.float64], NDArray[np.float64], bool]:
    """Minimise ``|W r(q)|`` from ``q0`` by least-squares steps with backtracking: the batched
    solver (:func:`~pm_dhj.kinematics.newton.solve_batch`) on a batch of one.

    ``evaluate(q) -> (r, J)``; ``integrate(q, dq) -> q'``; ``weights`` makes the residual
    unit-free (1/L on length rows, 1 on angle rows) so that mm and m models take the same steps
    and meet the same :data:`TOLERANCE`. ``step_weights`` likewise over the tangent space (1/L
    on lengths). ``square``: the problem is well-posed (as many independent rows as unknowns),
    so plain Newton solves are used; otherwise minimum-norm least-squares steps (redundant
    loops). ``tolerance`` and ``rcond`` (the least-squares cutoff) are the model's
    (:func:`tolerance_of`).

    Returns ``(q, r, converged)``. A residual or Jacobian that is not finite or beyond
    :data:`SANE` ends the solve unconverged before it reaches LAPACK.
    """
    problem = _OnePose(evaluate, integrate, weights, step_weights, tolerance, rcond)
    q = np.asarray(q0, dtype=float)[None]
    state = solve_batch(problem, q, np.zeros((1, 0)), max_iterations, square=square)
    return state.q[0], state.r[0], bool(state.converged[0])


class _OnePose:
    """One configuration's closure problem as a :class:`~pm_dhj.kinematics.newton.BatchProblem`
    of one."""

    def __init__(
        self,
        evaluate: Callable[[NDArray[np.float64]], tuple[NDArray[np.float64], ...]],
        integrate: Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]],
        weights: NDArray[np.float64],
        step_weights: NDArray[np.float64],
        tolerance: float,
        rcond: float,
    ) -> None:
        self.one, self.move = evaluate, integrate
        self.weights, self.step_weights = weights, step_weights
        self.tolerance, self.rcond = tolerance, rcond

    def evaluate(
        self, q: NDArray[np.float64], targets: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], tuple[NDArray[np.float64], ...]]:
        r, jac = self.one(q[0])
        return np.asarray(r)[None], np.asarray(jac)[None], ()

    def integrate(self, q: NDArray[np.float64], dq: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.asarray(self.move(q[0], dq[0]), dtype=float)[None]


def _sane(*arrays):
    """True if every entry is finite and within :data:`SANE` (NaN fails the comparison)."""
    return all(np.abs(a).max(initial=0.0) <= SANE for a in arrays)


def tolerance_of(clm: Mechanism) -> tuple[float, ...]:
    """``(closure tolerance, rank cutoff)`` of a model: 1e-10 model sizes and 1e-9 unless
    the model's loops are over-constrained with rounded numbers (then looser, see
    the build stage's home policy)."""
    return clm.closure_tolerance, clm.rank_rcond


def _integrate(clm):
    return lambda q, dq: pin.integrate(clm.model, q, dq)


def _fail(clm, r, what):
    raise unclosed_error(clm, r, what)


def unclosed_error(clm: Mechanism, r: NDArray[np.float64], what: str) -> ClosureError:
    """The :class:`ClosureError` of a solve that ended with residual ``r``, naming the worst
    loop and its limb."""
    if not _sane(r):
        return ClosureError(
            f"{what} does not close: the loop residual is not finite (a joint value "
            "or length out of range)",
            residual=r,
        )
    per_loop = loop_residuals(clm, r[: clm.n_constraint_rows])
    worst = int(np.argmax(per_loop)) if per_loop else None
    loop = clm.loops[worst].name if worst is not None else None
    limb = clm.limb_of_loop(loop) if loop else None
    where = f"limb {limb} (loop {loop})" if limb else f"loop {loop}"
    return ClosureError(
        f"{where}: {what} does not close: residual {max(per_loop or [0]):.3g} "
        f"{clm.length_unit} after {MAX_ITERATIONS} iterations",
        residual=r,
        loop=loop,
        limb=limb,
    )


def close_loops(clm: Mechanism, q0: NDArray[np.float64]) -> NDArray[np.float64]:
    """Close every loop from ``q0`` with nothing else imposed (minimum-norm steps)."""
    data, cdatas = clm.new_data()
    tolerance, rcond = tolerance_of(clm)
    q, r, converged = gauss_newton(
        lambda q: constraint_residual(clm, data, cdatas, q),
        q0,
        _integrate(clm),
        clm.constraint_weights,
        clm.step_weights,
        tolerance=tolerance,
        rcond=rcond,
    )
    if not converged:
        _fail(clm, r, "the home configuration")
    return q


def pose_coordinates(clm: Mechanism, data: Data) -> NDArray[np.float64]:
    """``(x, y, z, rx, ry, rz)`` of the platform frame (after frame placements are updated)."""
    placement = data.oMf[clm.platform_frame]
    return np.concatenate([placement.translation, matrix_to_euler_xyz(placement.rotation)])


def close_at_actuators(
    clm: Mechanism,
    q_actuated: NDArray[np.float64],
    q0: NDArray[np.float64],
    work: Optional[tuple[Data, list[ConstraintData]]] = None,
) -> tuple[NDArray[np.float64], ...]:
    """Forward closure: platform pose and passive joints for given actuated joint values."""
    data, cdatas = work or clm.new_data()
    q0 = np.array(q0, dtype=float)
    selector = np.zeros((clm.n_actuated, clm.model.nv))
    selector[np.arange(clm.n_actuated), clm.actuated_idx_v] = 1.0
    target = np.asarray(q_actuated, float)
    values = actuator_reader(clm)

    rows = clm.n_constraint_rows

    def evaluate(q):
        res, jac = constraint_residual(clm, data, cdatas, q, extra_rows=clm.n_actuated)
        res[rows:], jac[rows:] = values(q, target), selector
        return res, jac

    act_weights = np.where(clm.length_q[clm.actuated_idx_q], 1 / clm.size, 1.0)
    weights = np.concatenate([clm.constraint_weights, act_weights])
    tolerance, rcond = tolerance_of(clm)
    q, r, converged = gauss_newton(
        evaluate,
        q0,
        _integrate(clm),
        weights,
        clm.step_weights,
        square=True,
        tolerance=tolerance,
        rcond=rcond,
    )
    if not converged:
        _fail(clm, r, "the actuator position")
    return q, pose_coordinates(clm, data)


ACTUATOR_STEP = 0.1
"""Largest actuator change of one continuation step: 0.1 rad, or 0.1 model sizes."""
MAX_CONTINUATION_STEPS = 200


def actuator_reader(clm: Mechanism) -> Callable:
    """``(q, target) -> q_a(q) - target`` (f,): the actuators' values minus ``target``, an
    unbounded revolute (``continuous``) joint's angle from its ``[cos, sin]`` and its difference
    wrapped to (-π, π] (it has no other turn)."""
    joints = [clm.model.joints[clm.model.getJointId(n)] for n in clm.actuated]
    unbounded = [k for k, j in enumerate(joints) if is_unbounded(j)]
    if not unbounded:
        return lambda q, target: q[clm.actuated_idx_q] - target

    def difference(q, target):
        out = q[clm.actuated_idx_q] - target
        for k in unbounded:
            out[k] = wrap_angle(joint_value(joints[k], q) - target[k])
        return out

    return difference


def actuator_values(clm: Mechanism, q: NDArray[np.float64]) -> NDArray[np.float64]:
    """The actuated joints' values (f,) in configuration ``q`` (nq,), unwrapped (an unbounded
    joint's angle in (-π, π])."""
    return actuator_reader(clm)(np.asarray(q, dtype=float), np.zeros(clm.n_actuated))


def close_by_continuation(
    clm: Mechanism, q_actuated: NDArray[np.float64], q_start: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Forward closure from the closed configuration ``q_start`` to the actuator values
    ``q_actuated`` (f,): the actuators move along a straight line in steps of at most
    :data:`ACTUATOR_STEP` (at most :data:`MAX_CONTINUATION_STEPS`), each closed from the last,
    so the result stays in ``q_start``'s assembly mode. Where a step does not close (a start
    at a parallel singularity, such as the 2PUS-2PRS's home, has unreachable neighbours) the
    target is solved directly from ``q_start``. Returns the configuration (nq,)."""
    target = np.asarray(q_actuated, float)
    start = actuator_values(clm, q_start)
    turns = np.array(
        [is_unbounded(clm.model.joints[clm.model.getJointId(n)]) for n in clm.actuated], bool
    )
    # an unbounded joint goes the short way round (its value has no other turn)
    target = np.where(turns, start + wrap_angle(target - start), target)
    unit = np.where(clm.length_q[clm.actuated_idx_q], clm.size, 1.0)
    distance = np.abs((target - start) / unit).max(initial=0.0)
    steps = int(min(MAX_CONTINUATION_STEPS, max(1, np.ceil(distance / ACTUATOR_STEP))))
    q, work = q_start, clm.new_data()
    try:
        for k in range(1, steps + 1):
            q, _ = close_at_actuators(clm, start + (target - start) * (k / steps), q, work)
        return q
    except ClosureError:
        if steps == 1:
            raise
    return close_at_actuators(clm, target, q_start, work)[0]
