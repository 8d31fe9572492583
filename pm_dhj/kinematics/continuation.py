"""Kinematics stage, continuation: the URDF engine's closure of a sequence of poses, then ``G^T``.

The poses are cut into *segments* (a sweep's grid rows, or the runs of neighbouring poses of
any batch, at most :data:`SEGMENT` poses each). Each segment starts from its own seed — a
continuation from the home configuration, so the result of a segment depends on that segment
alone, however a sweep shares its rows among processes — and then walks its poses in order,
each warm-started from its neighbour's solution with a first-order predictor. The segments
advance in lockstep: step ``j`` of every segment is one batched Newton solve
(:class:`~pm_dhj.kinematics.batched.PoseClosure`), and ``G^T`` of all poses one batched pass of
the screw layer.
"""

from __future__ import annotations

from typing import Callable, Optional

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.errors import ClosureError, InputError, ModelError, Problem
from pm_dhj.kinematics import loop_jacobian
from pm_dhj.kinematics.actuation import generic_actuation
from pm_dhj.kinematics.batched import PoseClosure
from pm_dhj.kinematics.closure import unclosed_error
from pm_dhj.kinematics.joint_values import joint_values, wrapped_configuration
from pm_dhj.kinematics.limits import limit_problems
from pm_dhj.kinematics.screws import (
    characteristic_length,
    internal_loops,
    inverse_jacobian_from_twists,
    limb_twists,
    screw_reference,
)
from pm_dhj.kinematics.state import KinematicState
from pm_dhj.kinematics.working_mode import same_mode
from pm_dhj.mechanism.record import Mechanism

SEGMENT = 12
"""Longest run of poses solved in sequence: longer runs are cut, so that a batch without
explicit segments still has segments to solve side by side (each costs one seed)."""
SEED_STEP_RAD = 0.15
SEED_STEP_SIZES = 0.05
"""Continuation step: poses further apart than two steps are not neighbours (a new segment)."""
SEED_STRIDE = 2
"""A seed's stepping stones are this many continuation steps apart (solved roughly)."""
SEED_MAX_STEPS = 40
SEED_TOLERANCE = 1e-4
"""Unit-free closure tolerance of a seed's intermediate steps: they only carry the working
mode from the home to a segment's first pose, which is then solved to the full tolerance."""


def evaluate_poses(
    clm: Mechanism,
    poses: NDArray[np.float64],
    progress: Optional[Callable[[int], object]] = None,
    warm_start: Optional[NDArray[np.float64]] = None,
    segments: Optional[list[int]] = None,
    compiled: bool = True,
    keep_mode: bool = True,
) -> KinematicState:
    """Close the loops at ``poses`` (N, 6), then ``G^T`` batched -> KinematicState.

    ``segments``: lengths of consecutive runs of poses that continue one another (a sweep's
    rows; they sum to N). Without it, runs are cut wherever a pose is not a neighbour of the
    previous one (more than two continuation steps apart). Every run longer than
    :data:`SEGMENT` is cut again (its pieces seeded each on its own, so that a run's numbers
    still depend on that run alone). ``warm_start`` (nq,), if given, replaces every segment's
    seed ((segments, nq): one each).
    ``compiled=False`` takes the kinematics from Pinocchio pose by pose instead of the compiled
    tree (the reference; same numbers to round-off, slower). ``keep_mode=False`` keeps the
    solution reached from ``warm_start`` whatever its working mode (a forward closure's own
    configuration), instead of solving again in the home's working mode.
    """
    if clm.platform is None:
        raise ModelError(
            f"{clm.path}: no platform declared; only loading and mobility are available"
        )
    poses = np.atleast_2d(np.asarray(poses, dtype=float))
    problem = PoseClosure(clm, compiled=compiled)
    walk = _Walk(problem, poses, _segments(clm, poses, segments), warm_start, keep_mode)
    for j in range(max(len(s) for s in walk.segments)):
        walk.advance(j)
        if progress is not None:
            progress(sum(len(s) > j for s in walk.segments))
    return walk.state()


def _segments(clm, poses, lengths):
    """Index arrays of the segments (explicit lengths, else cut at non-neighbours), each cut
    into pieces of at most :data:`SEGMENT` poses."""
    n = len(poses)
    if lengths is not None:
        lengths = np.asarray(lengths, dtype=int)
        if lengths.min(initial=1) < 1 or lengths.sum() != n:
            raise InputError(f"segments {lengths.tolist()} do not cover the {n} poses")
        runs = np.split(np.arange(n), np.cumsum(lengths)[:-1])
    else:
        breaks = np.flatnonzero(seed_steps(clm, np.diff(poses, axis=0)) > 2) + 1
        runs = np.split(np.arange(n), breaks)
    out: list = []
    for run in runs:
        out.extend(run[a : a + SEGMENT] for a in range(0, len(run), SEGMENT))
    return out


class _Walk:
    """The segments' lockstep continuation and what it collects per pose."""

    def __init__(
        self,
        problem: PoseClosure,
        poses: NDArray[np.float64],
        segments: list[NDArray[np.float64]],
        warm_start: Optional[NDArray[np.float64]],
        keep_mode: bool = True,
    ) -> None:
        self.problem, self.poses, self.segments = problem, poses, segments
        self.keep_mode = keep_mode
        clm = problem.clm
        n = len(poses)
        first = poses[[s[0] for s in segments]]
        if warm_start is None:
            self.guess = seed_configurations(problem, first)
        elif np.ndim(warm_start) == 2:  # one seed per segment
            self.guess = np.array(warm_start, dtype=float)
        else:
            self.guess = np.tile(np.asarray(warm_start, dtype=float), (len(segments), 1))
        # the segment's last two solutions, and how many of its last poses in a row were solved
        self.before_last = np.zeros_like(self.guess)
        self.solved_run = np.zeros(len(segments), dtype=int)
        self.even = _even_steps(poses)
        self.q = np.full((n, clm.model.nq), np.nan)
        self.solved = poses.copy()
        self.reachable = np.zeros(n, dtype=bool)
        self.problems = [Problem("")] * n
        self.kin: Optional[list] = None

    def advance(self, j: int) -> None:
        """Step ``j`` of every segment that long: one batched solve (with retries)."""
        live = np.array([s for s, seg in enumerate(self.segments) if len(seg) > j], dtype=int)
        idx = np.array([self.segments[s][j] for s in live], dtype=int)
        starts = self._predict(live, idx, j)
        solution, failed = _solve_with_retry(
            self.problem, self.poses[idx], starts, self.guess[live]
        )
        if self.keep_mode:
            failed.update(_keep_working_mode(self.problem, self.poses[idx], solution, failed))
        ok = np.ones(len(live), dtype=bool)
        for k, problem in failed.items():
            ok[k] = False
            self.problems[idx[k]] = problem
        self.solved_run[live[~ok]] = 0
        kept, at = live[ok], idx[ok]
        self.solved_run[kept] = np.minimum(self.solved_run[kept] + 1, 2)
        self.before_last[kept] = self.guess[kept]
        self.guess[kept], self.reachable[at], self.q[at] = solution.q[ok], True, solution.q[ok]
        self.solved[at] = solution.pose[ok]
        self._keep(at, solution, ok)

    def _predict(self, live, idx, j):
        """First-order continuation: where a segment's last two poses were solved and the pose
        steps the same way again, extrapolate the joint step on the configuration manifold
        (one batched call); else the last solution. (A quadratic predictor starts some poses
        below the polish threshold, so that they end without a Newton step and carry the
        predictor's error: near singular poses it broke the m-vs-mm agreement, so it is not
        used.)"""
        starts = self.guess[live].copy()
        if j < 2:
            return starts
        ext = (self.solved_run[live] == 2) & self.even[idx]
        if ext.any():
            starts[ext] = self.problem.extrapolate(
                self.before_last[live[ext]], self.guess[live[ext]]
            )
        return starts

    def _keep(self, at, solution, ok):
        """Store what poses ``at`` keep for ``G^T`` (solution entries ``ok``)."""
        kept = _kinematics(self.problem.clm, solution)
        if self.kin is None:
            n = len(self.poses)
            self.kin = [np.full((n,) + a.shape[1:], np.nan) for a in kept]
        for mine, new in zip(self.kin, kept):
            mine[at] = new[ok]

    def state(self) -> KinematicState:
        """The KinematicState: actuated joints, platform points and ``G^T`` of the poses."""
        clm, reach = self.problem.clm, self.reachable
        assert clm.motion is not None  # a pose task (the engine refuses motion: joints)
        n = len(self.poses)
        gt = np.full((n, clm.n_actuated + 6 - clm.motion.dof, 6), np.nan)
        rank_changed = np.zeros(n, dtype=bool)
        inverse = np.zeros(n, dtype=bool)
        points = np.full((n, len(clm.point_frames), 3), np.nan)
        if reach.any():
            assert self.kin is not None  # a reachable pose was solved
            gt_reach, rank_changed[reach], inverse[reach], points[reach] = _inverse_jacobian(
                self.problem, [a[reach] for a in self.kin]
            )
            gt = np.full((n,) + gt_reach.shape[1:], np.nan)
            gt[reach] = gt_reach
        configurations = wrapped_configuration(clm, self.q)
        return KinematicState(
            self.solved,
            reach,
            joint_values(clm, self.q),
            points,
            gt,
            self.problems,
            configurations,
            constraint_singular=rank_changed,
            inverse_singular=inverse,
            limits=self._limits(),
            actuation=generic_actuation(clm, self.q, reach),
            leak_tolerance=clm.leak_tolerance,
        )

    def _limits(self):
        """Per pose, the joint limit or cone its solved configuration violates ("" if none)."""
        clm, reach = self.problem.clm, self.reachable
        out = [""] * len(self.poses)
        if not reach.any() or not (clm.joint_limits or clm.cones):
            return out
        assert self.kin is not None  # a reachable pose was solved
        rot = self.kin[1][reach]
        joints = self.problem.joints
        found = limit_problems(
            clm, wrapped_configuration(clm, self.q[reach]), lambda j: rot[:, joints.index(j)]
        )
        for i, text in zip(np.flatnonzero(reach), found):
            out[i] = text
        return out


def _even_steps(poses):
    """Per pose ``i``, whether it steps from pose ``i-1`` as pose ``i-1`` from ``i-2`` (a
    segment's poses are consecutive, so this is the predictor's test at every position >= 2)."""
    even = np.zeros(len(poses), dtype=bool)
    if len(poses) > 2:
        step, last = poses[2:] - poses[1:-1], poses[1:-1] - poses[:-2]
        scale = np.abs(last).max(axis=-1) + 1e-300
        even[2:] = np.abs(step - last).max(axis=-1) <= 1e-9 * scale
    return even


def _kinematics(clm, solution):
    """What a pose keeps for ``G^T``: joint Jacobians and placements, and the loop-constraint
    Jacobian where internal loops or the screw-free path need it (else an empty array)."""
    loops = solution.loop_jacobian
    if not clm.keeps_loop_jacobian:
        loops = loops[:, :0]
    return solution.joint_jacobian, solution.rotations, solution.translations, loops


def _inverse_jacobian(problem, kin):
    """``G^T``, the constraint-singular flags and the platform points of closed poses: from the
    limbs' screws, or screw-free where the mechanism does not decompose into limbs."""
    clm = problem.clm
    jw, rot, trans, loops = kin
    centre, closures, points = _platform_geometry(problem, rot, trans)
    length = np.full(len(jw), characteristic_length(clm))
    if clm.limbs is None:
        freedoms = loop_jacobian.home_freedoms(clm).freedoms
        result = loop_jacobian.screw_free(clm, loops, jw, centre, freedoms)
        reference = loop_jacobian.home_reference(clm)
        gt = loop_jacobian.inverse_jacobian(result, length, reference)
        return gt, result.changed, np.zeros_like(result.changed), points
    ref = screw_reference(clm)
    internal = internal_loops(clm, loops, ref.freedoms)
    systems = limb_twists(jw, centre, closures, clm.limbs, internal)
    gt, changed, inverse = inverse_jacobian_from_twists(
        systems, ref.counts, length, ref.basis, with_inverse=True
    )
    return gt, changed, inverse, points


def _platform_geometry(problem, rot, trans):
    """Platform centre (k, 3), spherical closure centres (k, n_limbs, 3) and platform points
    (k, m, 3, offsets from the centre) from the placements of :attr:`PoseClosure.joints`."""
    clm = problem.clm
    frame = problem.frame
    centre = trans[:, 0] + rot[:, 0] @ frame.translation
    closures = np.zeros((len(rot), len(clm.limbs or ()), 3))
    for k, limb in enumerate(clm.limbs or ()):
        if limb.n_closure_twists:
            cm = clm.constraint_models[limb.loop_index]
            placement = cm.joint1_placement if limb.platform_side == 0 else cm.joint2_placement
            closures[:, k] = trans[:, 0] + rot[:, 0] @ placement.translation
    points = np.empty((len(rot), len(clm.point_frames), 3))
    for k, (f, offset) in enumerate(zip(clm.point_frames, clm.point_offsets)):
        frame_k = clm.model.frames[f]
        n = problem.joints.index(frame_k.parentJoint)
        local = frame_k.placement.rotation @ offset + frame_k.placement.translation
        points[:, k] = trans[:, n] + rot[:, n] @ local - centre
    return centre, closures, points


def _solve_with_retry(problem, targets, starts, guesses):
    """Solve from the predicted starts; poses that fail retry from the last solution, then from
    home. Returns the Solution (entries of failed poses unused) and index -> Problem."""
    solution = problem.solve(targets, starts)
    home = problem.clm.q_home
    tried = [starts]
    for fallback in (guesses, np.tile(home, (len(targets), 1))):
        left = [
            k
            for k in np.flatnonzero(~solution.converged)
            if not any(np.array_equal(fallback[k], t[k]) for t in tried)
        ]
        tried.append(fallback)
        if not left:
            continue
        retry = problem.solve(targets[left], fallback[left])
        took = np.flatnonzero(retry.converged)
        _copy_entries(solution, retry, np.asarray(left)[took], took)
    failed = {
        int(k): _problem(problem.clm, solution.residual[k])
        for k in np.flatnonzero(~solution.converged)
    }
    return solution, failed


def _keep_working_mode(problem, targets, solution, failed):
    """Poses whose solution left the home's working mode (a continuation step that jumped
    branch, a retry from the home that converged to another assembly) are solved again from
    fresh seeds of the home along deterministic paths (:func:`seed_configurations`), as a
    pose alone would be; where none keeps the mode they fail, naming the limb. Updates
    ``solution`` in place; returns index -> Problem of the poses that fail now."""
    if not problem.mode.joints:
        return {}
    home = problem.mode.home_signs
    check = np.array([k for k in range(len(targets)) if k not in failed], dtype=int)
    if not check.size:
        return {}
    keep, _ = same_mode(problem.branch_signs(solution, check), home)
    wrong = check[~keep]
    for path in range(3):
        if not wrong.size:
            break
        via = _seed_via(problem, targets[wrong], path)
        retry = problem.solve(targets[wrong], seed_configurations(problem, targets[wrong], via))
        good, _ = same_mode(problem.branch_signs(retry), home)
        good &= retry.converged
        _copy_entries(solution, retry, wrong[good], np.flatnonzero(good))
        wrong = wrong[~good]
    _, limb = same_mode(problem.branch_signs(solution, wrong), home)
    return {
        int(k): Problem(
            f"limb {int(i)}: the loops close here only in another working mode than the home's",
            limb=int(i),
        )
        for k, i in zip(wrong, limb)
    }


def _seed_via(problem, targets, path):
    """The intermediate poses of seed path ``path`` from the home: 0 none (the straight
    line), 1 the translations first, 2 the rotations first."""
    if path == 0:
        return None
    via = np.tile(np.asarray(problem.clm.home_pose, dtype=float), (len(targets), 1))
    moved = slice(0, 3) if path == 1 else slice(3, 6)
    via[:, moved] = targets[:, moved]
    return via


def _copy_entries(solution, other, into, take):
    """``solution``'s entries ``into`` replaced by ``other``'s entries ``take``."""
    for name in ("q", "pose", "residual", "converged", "joint_jacobian", "loop_jacobian"):
        getattr(solution, name)[into] = getattr(other, name)[take]
    solution.rotations[into], solution.translations[into] = (
        other.rotations[take],
        other.translations[take],
    )


def _problem(clm, residual):
    try:
        raise unclosed_error(clm, residual, "the pose")
    except ClosureError as exc:
        return exc.problem()


def seed_steps(clm: Mechanism, delta: NDArray[np.float64]) -> NDArray[np.float64]:
    """How many continuation steps pose changes ``delta`` (..., 6) span (independent
    coordinates; 0.15 rad or 0.05 model sizes a step), shape (...)."""
    step = np.array([SEED_STEP_SIZES * clm.size] * 3 + [SEED_STEP_RAD] * 3)
    spans = np.abs(np.asarray(delta, dtype=float)) / step
    assert clm.motion is not None  # a pose task (the engine refuses motion: joints)
    return spans[..., list(clm.motion.independent)].max(axis=-1, initial=0.0)


def seed_configurations(
    problem: PoseClosure, targets: NDArray[np.float64], via: Optional[NDArray[np.float64]] = None
) -> NDArray[np.float64]:
    """Closed configurations (k, nq) near ``targets`` (k, 6), each reached from the home by
    continuation along the straight line of poses (or the two lines home -> ``via`` ->
    target, ``via`` (k, 6)), stepping stones at most 0.3 rad and 0.1 model sizes apart,
    closed to :data:`SEED_TOLERANCE`: deterministic, in the home's working mode. Where a
    step fails, the last closed configuration. The last step (the target itself) is left to
    the caller."""
    clm = problem.clm
    targets = np.asarray(targets, dtype=float)
    home = np.tile(np.asarray(clm.home_pose, dtype=float), (len(targets), 1))
    q = np.tile(clm.q_home, (len(targets), 1))
    alive = np.ones(len(targets), dtype=bool)
    if via is not None:
        q, alive = _stepping_stones(problem, home, np.asarray(via, dtype=float), q, alive, True)
        home = np.asarray(via, dtype=float)
    return _stepping_stones(problem, home, targets, q, alive, False)[0]


def _stepping_stones(problem, start, end, q, alive, to_the_end):
    """Continue ``q`` (closed at ``start``) along the line to ``end`` by rough stones; with
    ``to_the_end`` the last stone is ``end`` itself. Returns ``(q, alive)``."""
    delta = end - start
    steps = np.clip(np.ceil(seed_steps(problem.clm, delta) / SEED_STRIDE), 1, SEED_MAX_STEPS)
    steps = steps.astype(int)
    last = int(steps.max(initial=1)) + (1 if to_the_end else 0)
    for k in range(1, last):
        sel = np.flatnonzero(alive & ((steps >= k) if to_the_end else (steps > k)))
        if not sel.size:
            break
        t = np.minimum(k / steps[sel], 1.0)[:, None]
        solution = problem.solve(start[sel] + t * delta[sel], q[sel], rough=SEED_TOLERANCE)
        q[sel[solution.converged]] = solution.q[solution.converged]
        alive[sel[~solution.converged]] = False
    return q, alive


__all__ = ["SEGMENT", "evaluate_poses", "seed_configurations", "seed_steps"]
