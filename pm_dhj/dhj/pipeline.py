"""DHJ stage, pipeline: from an engine's state to ``J_a``, ``S V_p``, ``J_dh``, indices, statuses.

The inputs are validated once, at the door (:func:`check_poses_at`, :func:`pose_and_given`,
:func:`require_task`, :func:`selection_of`); then a pose engine's
:class:`~pm_dhj.kinematics.state.KinematicState` goes through :func:`evaluate_state`
(``G^T`` -> ``J_a``, seed eq. irk_std) and :func:`project` (``J_dh = S V_p J_a``, seed eq. jdh),
a joint-space engine's :class:`~pm_dhj.engines.states.ArmState` through
:func:`evaluate_joint_state` (``J_a = J``) and :func:`project`.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Optional, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.conventions import POSE_COORDS, MotionType
from pm_dhj.core.errors import InputError, ModelError, Problem, SelectionError, UnreachablePoseError
from pm_dhj.core.grammar import SelectionSpec
from pm_dhj.core.spatial import point_velocity_matrix
from pm_dhj.core.statuses import Singularity
from pm_dhj.core.validate import check_pose_magnitudes, check_poses, real_array
from pm_dhj.dhj.forward_jacobian import (
    forward_jacobian,
    is_singular,
    singular_values,
    unit_free_singular,
)
from pm_dhj.dhj.indices import (
    condition_number,
    dimensionally_homogeneous_jacobian,
    frobenius_condition_number,
    local_conditioning_index,
    manipulability,
)
from pm_dhj.dhj.results import (
    STATUS_BAD_SELECTION,
    STATUS_CONSTRAINT_SINGULAR,
    STATUS_LIMIT,
    STATUS_OK,
    STATUS_SINGULAR,
    STATUS_UNREACHABLE,
    Conventional,
    Evaluation,
)
from pm_dhj.dhj.selection import ZERO_TOL, characteristic_length, compile_selection
from pm_dhj.dhj.transmission import RANK_TOL_DIRECT, Transmission, transmission
from pm_dhj.engines.protocol import Engine, capabilities_of
from pm_dhj.engines.states import ArmState
from pm_dhj.kinematics.state import KinematicState

Selection = Union[str, SelectionSpec]
"""An extended selection spec: its text, or a parsed :class:`~pm_dhj.dhj.grammar.SelectionSpec`."""


# --- validation, once, at the door ----------------------------------------------------------


def require_task(engine: Engine) -> Engine:
    """The engine, if it describes a task (platform, motion, points); else a ModelError: a model
    without a platform loads and reports its mobility, but has no ``J_dh``; a joint-space
    engine is queried by actuated joint values."""
    if capabilities_of(engine).joint_space:
        raise ModelError(
            f"{engine.source}: the task declares motion joints (no pose coordinates): query "
            "it by actuated joint values (query(model, actuated=...))"
        )
    if engine.motion is None or engine.home_pose is None:
        raise ModelError(
            f"{engine.source}: no platform declared; only loading and mobility are "
            "available (declare <pm:parallel_manipulator platform=... motion=...>)"
        )
    return engine


def selection_of(engine: Engine, selection: Optional[Selection] = None) -> Selection:
    """``selection``, else the engine's default; a SelectionError (an InputError naming
    ``selection=`` for a joint-space engine) if neither exists. It does not check the task
    (:func:`require_task` does, once)."""
    if capabilities_of(engine).joint_space:
        chosen = selection or engine.default_selection
        if not chosen:
            raise InputError(
                f"{engine.source}: motion joints: give a selection of {engine.n_actuated} rows "
                "(the task's 'selection', or selection=)",
                param="selection",
            )
        return chosen
    chosen = selection if selection is not None else engine.default_selection
    if not chosen:
        raise SelectionError(
            f"{engine.name}: the model declares no default selection; give one, "
            "e.g. 'y@(1,3); z@1; z@2; z@3'"
        )
    return chosen


def check_poses_at(engine: Engine, poses: ArrayLike) -> NDArray[np.float64]:
    """``poses`` as finite (N, 6) of a sane magnitude for the engine's size and unit."""
    return check_pose_magnitudes(check_poses(poses), engine.size, engine.length_unit)


def pose_and_given(
    pose: Union[ArrayLike, dict[str, float]],
) -> tuple[NDArray[np.float64], tuple[str, ...]]:
    """A pose (dict or array) -> array (6,) and the names of the coordinates it sets."""
    if isinstance(pose, dict):
        unknown = set(pose) - set(POSE_COORDS)
        if unknown:
            raise InputError(
                f"pose: unknown coordinates {sorted(unknown)}; use {', '.join(POSE_COORDS)}"
            )
        array = np.array([_coordinate(pose.get(c, 0.0), c) for c in POSE_COORDS])
        return check_poses(array)[0], tuple(pose)
    array = check_poses(pose)
    if len(array) != 1:
        raise InputError(
            f"pose: {len(array)} poses given; query takes one (use evaluate for a batch)"
        )
    return array[0], tuple(c for c, v in zip(POSE_COORDS, array[0]) if v != 0.0)


_pose_and_given = pose_and_given  # the name of the first releases (pm_dhj.differentiation)


def _coordinate(value, name):
    value = real_array(value, f"pose {name}")
    if value.ndim:
        raise InputError(f"pose {name}: {value.tolist()} is not one number")
    return float(value)


def check_dependent_coordinates(
    engine: Engine,
    pose: NDArray[np.float64],
    solved: NDArray[np.float64],
    given: tuple[str, ...],
) -> None:
    """A dependent coordinate the user set must equal the value the loops force (relative to the
    model's size for lengths)."""
    motion = engine.motion
    for c in () if motion is None else motion.dependent_coords:
        k = POSE_COORDS.index(c)
        tol = 1e-8 * (1.0 if k >= 3 else engine.size)
        gap = solved[k] - pose[k]
        if k >= 3:  # angles: rx = pi and rx = -pi are the same orientation
            gap = (gap + np.pi) % (2 * np.pi) - np.pi
        if c in given and abs(gap) > tol:
            raise UnreachablePoseError(
                f"pose: {c} is dependent for motion {motion.name}; the loops force "
                f"{c}={solved[k]:.12g}, not {pose[k]:.12g} (leave it out)",
                pose=pose,
            )


def require_valid_selection(ev: Evaluation, where: str) -> None:
    """A SelectionError (naming the row) where pose 0 of ``ev`` has an invalid selection."""
    if ev.status[0] == STATUS_BAD_SELECTION:
        problem = ev.problems[0]
        known = isinstance(problem, Problem)
        raise SelectionError(
            f"selection {str(ev.selection.spec)!r} at this {where}: {problem}",
            row=problem.row if known else None,
            rows=problem.rows if known else None,
        )


# --- the pipeline ---------------------------------------------------------------------------


def evaluate_joint_state(
    state: ArmState,
    motion: MotionType,
    selection: Selection,
    allow_singular: bool = False,
    limits: bool = True,
) -> Evaluation:
    """The pipeline of a joint-space engine's :class:`ArmState`: ``J_a = J`` (6 x n), whose
    conventional ``cond(J)`` is reported as ``cond_G`` (``GT`` None). Singular configurations
    are marked, never raised; ``limits`` False ignores the joint limits."""
    if not limits and state.limits is not None:
        state = replace(state, limits=None)
    ja = state.forward_jacobian
    sv = singular_values(ja)
    conventional = Conventional(None, sv, condition_number(sv))
    singular = np.zeros(len(ja), dtype=bool)  # J always exists; its rank is judged on J_dh
    return project(
        state, state.points, ja, singular, motion, selection, allow_singular, conventional
    )


def evaluate_state(
    state: KinematicState,
    n_actuated: int,
    motion: MotionType,
    selection: Selection,
    allow_singular: bool = False,
    limits: bool = True,
) -> Evaluation:
    """The pipeline of a pose engine's :class:`KinematicState`: ``G^T`` -> ``J_a`` (seed eq.
    irk_std), the transmission indices, then :func:`project`."""
    if not limits:
        state = replace(state, limits=None)
    state = _mark_gimbal_lock(_mark_non_finite(state), motion)
    reach = state.reachable
    gt = np.where(
        reach[:, None, None], state.inverse_jacobian_t, np.eye(*state.inverse_jacobian_t.shape[1:])
    )
    points = np.where(reach[:, None, None], state.points, 0.0)  # finite: _mark_non_finite
    sv_g = singular_values(gt)
    # singular is a property of the mechanism: decided on the unit-free G^T, never on G^T itself
    length = np.where(reach, characteristic_length(points, wrench_arm(gt)), 1.0)
    sing_g = unit_free_singular(gt, length, sv_g) | ~reach
    if state.constraint_singular is not None:  # G_c, hence J_a, undefined there
        sing_g |= state.constraint_singular
    inverse = state.inverse_singular
    if inverse is not None:  # a limb gains a constraint: G_c not unique, J_a loses rank
        sing_g |= inverse & reach
    tr = None
    if state.actuation is not None:
        tr = transmission(gt, n_actuated, state.actuation, length, reach)
        if inverse is not None and (inverse & reach).any():
            tr = _inverse_class(tr, inverse & reach)
        sing_g |= tr.singularity == Singularity.CONSTRAINT  # G_c, hence J_a, undefined
    ja = forward_jacobian(gt, n_actuated, singular=sing_g)
    sv_g[~reach] = np.nan
    cond_g = np.where(reach, np.where(sing_g, np.inf, condition_number(sv_g)), np.nan)
    conventional = Conventional(state.inverse_jacobian_t, sv_g, cond_g)
    return project(state, points, ja, sing_g, motion, selection, allow_singular, conventional, tr)


def _inverse_class(tr: Transmission, inverse: NDArray[np.float64]) -> Transmission:
    """The class ``inverse`` where a limb's twists say so (its actuated twist in the span of its
    passive ones), whatever the indices computed from a ``G_c`` that is not unique there."""
    singularity = tr.singularity.copy()
    singularity[inverse & (singularity != Singularity.CONSTRAINT)] = Singularity.INVERSE
    return replace(tr, singularity=singularity)


def project(
    state: Union[KinematicState, ArmState],
    points: NDArray[np.float64],
    ja: NDArray[np.float64],
    sing_g: NDArray[np.bool_],
    motion: MotionType,
    selection: Selection,
    allow_singular: bool,
    conventional: Conventional,
    tr: Optional[Transmission] = None,
) -> Evaluation:
    """``J_dh = S V_p J_a`` (seed eq. jdh) and its indices from the forward Jacobian ``J_a``
    (N, 6, f), where ``sing_g`` marks the poses where ``J_a`` does not exist."""
    reach = state.reachable
    leak = state.leak_tolerance
    compiled = compile_selection(
        selection, points, motion, allow_singular=True, zero_tol=leak or ZERO_TOL
    )
    vp = point_velocity_matrix(points)
    jdh = dimensionally_homogeneous_jacobian(
        compiled.matrix, vp, np.where(sing_g[:, None, None], 0.0, ja)
    )
    sv_j = singular_values(jdh)
    sing = sing_g | is_singular(sv_j)
    if tr is not None:  # an ITI at round-off: J_a's column is noise, so is any cond of J_dh
        with np.errstate(invalid="ignore"):
            lowest = np.min(np.where(np.isnan(tr.iti), np.inf, tr.iti), axis=-1, initial=np.inf)
        sing = sing | (lowest < RANK_TOL_DIRECT)
    cond_j = np.where(sing, np.inf, condition_number(sv_j))
    status, problems = _status(state, compiled, sing, allow_singular, tr)
    # Where G^T is singular J_a does not exist: J_dh and its singular values are undefined.
    sv_j[sing_g], jdh[sing_g] = np.nan, np.nan
    return Evaluation(
        state=state,
        selection=compiled,
        GT=conventional.matrix,
        Ja=ja,
        Vp=vp,
        S=compiled.matrix,
        Jdh=jdh,
        singular_values_G=conventional.singular_values,
        singular_values_Jdh=sv_j,
        cond_G=conventional.cond,
        cond_Jdh=np.where(reach, cond_j, np.nan),
        cond_fro_Jdh=np.where(
            reach, np.where(sing, np.inf, frobenius_condition_number(sv_j)), np.nan
        ),
        lci_Jdh=np.where(reach, local_conditioning_index(cond_j), np.nan),
        manipulability_Jdh=np.where(reach, np.where(sing, 0.0, manipulability(sv_j)), np.nan),
        status=status,
        problems=problems,
        transmission=tr,
    )


def _mark_non_finite(state):
    """A reachable pose whose ``G^T`` or points are not finite (an engine's overflow) becomes
    unreachable with a reason, instead of reaching LAPACK."""
    finite = np.all(np.isfinite(state.inverse_jacobian_t), axis=(1, 2)) & np.all(
        np.isfinite(state.points), axis=(1, 2)
    )
    bad = state.reachable & ~finite
    if not bad.any():
        return state
    problems = [
        Problem("G^T or the platform points are not finite at this pose") if b else p
        for b, p in zip(bad, state.problems)
    ]
    return replace(state, reachable=state.reachable & finite, problems=problems)


GIMBAL_LOCK_PROBLEM = (
    "gimbal lock: at ry = ±90° the x-y'-z'' angles do not tell rx from rz, so the pose has no "
    "coordinates there (take |ry| < 90°)"
)


def wrench_arm(gt: NDArray[np.float64]) -> NDArray[np.float64]:
    """Per pose, the largest moment arm ``|m| / |f|`` of the rows of ``G^T`` (N, r, 6) about the
    platform centre: a length of the mechanism where its points give none (one point at the
    platform origin); 0 where no row has a force."""
    force = np.linalg.norm(gt[..., :3], axis=-1)
    moment = np.linalg.norm(gt[..., 3:], axis=-1)
    # rows with a real force only: a couple's round-off force would give an absurd arm
    real = force > 1e-6 * force.max(axis=-1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        arm = np.where(real, moment / np.where(real, force, 1.0), 0.0)
    return arm.max(axis=-1)


GIMBAL_LOCK_POSE_COS = 1e-4
"""A pose closer to ``ry = ±90°`` than this ``|cos ry|`` (0.0057°) is at gimbal lock, on every
engine, in every unit and whichever command asks. The Euler-rate map has ``1/cos ry`` in it, so
Newton's basin on the angles shrinks like ``cos ry``: closed from the home, the 2PUS-2PRS's
poses close everywhere at ``|cos ry| >= 1e-4`` and stall (residual 1e-7 model sizes after 50
iterations) from ``1.7e-5`` on, while a sweep's continuation from a neighbour closes them:
one pose got ``ok`` from the sweep and an error from ``jacobian``. The band is wider than
:data:`~pm_dhj.core.conventions.GIMBAL_LOCK_COS`, where the angles themselves are lost."""


def _mark_gimbal_lock(state, motion=None):
    """A pose at ``|cos ry| <`` :data:`GIMBAL_LOCK_POSE_COS` has no x-y'-z'' coordinates (only
    ``rx ± rz`` is defined): it is unreachable with that reason on every engine and in every
    unit, instead of a closure that stalls there on one engine and a selection that fails on
    the other. Only where ``rx`` or ``rz`` is a coordinate of the ``motion`` (independent):
    a motion with neither (a TyTz five-bar whose effector frame sits at ry = 90°) is described
    by its coordinates there, and the loops fix its orientation whatever its angles."""
    if motion is not None and not {3, 5} & set(motion.independent):
        return state
    locked = np.abs(np.cos(state.pose[:, 4])) < GIMBAL_LOCK_POSE_COS
    if not locked.any():
        return state
    problems = [Problem(GIMBAL_LOCK_PROBLEM) if b else p for b, p in zip(locked, state.problems)]
    return replace(state, reachable=state.reachable & ~locked, problems=problems)


CONSTRAINT_SINGULAR_PROBLEM = (
    "constraint singularity: the constraint wrench system changes rank here (G_c undefined)"
)


def _singular_problem(classes, i):
    kind = None if classes is None else classes[i]
    if kind == Singularity.INVERSE:
        return (
            "singular: inverse (type I) singularity: an actuator's transmission wrench is "
            "reciprocal to its input twist (ITI < 1e-4)"
        )
    return "singular: G^T or J_dh loses rank (parallel singularity)"


def _status(state, compiled, singular, allow_singular, tr=None):
    """Per-pose status; an invalid selection counts as such unless ``allow_singular``. A pose
    of a singularity class (:mod:`~pm_dhj.dhj.transmission`) is ``singular`` (``inverse``,
    ``direct``) or ``constraint-singular``, whatever the unit."""
    bad_sel = ~compiled.valid & ~np.asarray(allow_singular, dtype=bool)
    rank_changed = state.constraint_singular
    rank_changed = np.zeros(len(bad_sel), bool) if rank_changed is None else rank_changed
    classes = None if tr is None else tr.singularity
    if classes is not None:
        rank_changed = rank_changed | (classes == Singularity.CONSTRAINT)
        singular = singular | (classes == Singularity.INVERSE) | (classes == Singularity.DIRECT)
    limit = state.limits or [""] * len(bad_sel)
    outside = np.array([bool(t) for t in limit], dtype=bool)
    status = np.select(
        [~state.reachable, outside, rank_changed, bad_sel, singular],
        [
            STATUS_UNREACHABLE,
            STATUS_LIMIT,
            STATUS_CONSTRAINT_SINGULAR,
            STATUS_BAD_SELECTION,
            STATUS_SINGULAR,
        ],
        STATUS_OK,
    )
    problems = [
        state.problems[i]
        if not state.reachable[i]
        else limit[i]
        or (CONSTRAINT_SINGULAR_PROBLEM if rank_changed[i] else "")
        or compiled.problems[i]
        or (_singular_problem(classes, i) if singular[i] else "")
        for i in range(len(status))
    ]
    return status, problems


__all__ = [
    "GIMBAL_LOCK_POSE_COS",
    "check_dependent_coordinates",
    "check_poses_at",
    "evaluate_joint_state",
    "evaluate_state",
    "pose_and_given",
    "project",
    "require_task",
    "require_valid_selection",
    "selection_of",
    "wrench_arm",
]
