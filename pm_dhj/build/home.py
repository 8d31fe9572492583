"""Build stage, the home: the policy that assembles the home configuration.

From the start configuration (:mod:`pm_dhj.kinematics.assembly` does the solving):

* with revolute loops, the points are closed first (their axis rows left out);
* a closed home outside the joint limits is moved within them where an assembly there is
  found (bounded Levenberg-Marquardt runs from deterministic starts), else kept with a warning;
* loops that are inconsistent by construction (over-constrained, CAD-rounded numbers) are
  accepted under the rule of :func:`accepts_inconsistent`, the tolerance loosened to their
  residual and their anchors moved onto each other at the home;
* singular values of the loop Jacobian rounded away by limited precision raise the rank
  threshold (:data:`ROUNDING_BAND`), with a warning.

Each step returns a new :class:`~pm_dhj.mechanism.Mechanism` (:func:`dataclasses.replace`);
nothing is written onto a record.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Iterator, Optional

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.build.surgery import loop_like
from pm_dhj.core.conventions import euler_xyz_to_matrix
from pm_dhj.core.errors import ModelError
from pm_dhj.kinematics import closure
from pm_dhj.kinematics.assembly import RESTARTS, Assembly, assemble, classify, levenberg_marquardt
from pm_dhj.kinematics.joint_values import wrapped_configuration
from pm_dhj.kinematics.limits import TOLERANCE as JOINT_LIMIT_TOLERANCE
from pm_dhj.mechanism.coupling import is_coupling
from pm_dhj.mechanism.record import Mechanism

INCONSISTENT_LIMIT = 1e-5
"""Largest least-squares residual (model sizes) accepted for loops that are inconsistent by
construction (over-constrained loops whose numbers were rounded, e.g. by CAD export)."""
LIMIT_MARGIN = 1e-3
"""An assembly held within the joint limits keeps this fraction of each range from its ends."""
LIMIT_STARTS = 6
LIMIT_SEED = 2026
ROUNDING_BAND = 1e-4
"""Singular values of the unit-free loop Jacobian below this (relative), separated by a gap
of at least :data:`ROUNDING_GAP` from the next, are rounded-away zeros of over-constrained
loops (exact parallel axes written with 5 digits), not freedoms the loops remove."""
ROUNDING_GAP = 1e2


class Problem:
    """The assembly problem of a mechanism being built: its loop residuals, unit-free."""

    def __init__(self, mech: Mechanism) -> None:
        self.mech = mech
        self.data, self.cdatas = mech.new_data()
        self.weights = mech.constraint_weights
        self.step_weights = mech.step_weights

    def evaluate(self, q: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """Residual and Jacobian at ``q``."""
        return closure.constraint_residual(self.mech, self.data, self.cdatas, q)

    def integrate(self, q: NDArray[np.float64], dq: NDArray[np.float64]) -> NDArray[np.float64]:
        """``q`` moved by ``dq`` on the configuration manifold."""
        return pin.integrate(self.mech.model, q, dq)


class PointRows(Problem):
    """The assembly problem without the revolute loops' axis rows (their points only)."""

    def __init__(self, mech: Mechanism) -> None:
        super().__init__(mech)
        keep = np.ones(mech.n_constraint_rows, dtype=bool)
        for loop, (a, b) in zip(mech.loops, mech.loop_rows):
            if loop.kind == "revolute":
                keep[a + 3 : b] = False
        self.keep = np.flatnonzero(keep)
        self.weights = mech.constraint_weights[self.keep]

    def evaluate(self, q: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        r, jac = super().evaluate(q)
        return r[self.keep], jac[self.keep]


class LimitedProblem(Problem):
    """The assembly problem with one more row per limited joint: how far it is beyond its
    range (less :data:`LIMIT_MARGIN`), 0 inside; so a closed point of it is within limits."""

    def __init__(self, mech: Mechanism) -> None:
        super().__init__(mech)
        self.limits = list(mech.joint_limits)
        self.columns = [
            next(j.idx_v for j in mech.model.joints[1:] if j.nq == 1 and j.idx_q == lim.idx_q)
            for lim in self.limits
        ]
        extra = np.array([1 / mech.size if lim.length else 1.0 for lim in self.limits])
        self.weights = np.concatenate([mech.constraint_weights, extra])

    def evaluate(self, q: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        r, jac = super().evaluate(q)
        rows = np.zeros(len(self.limits))
        band = np.zeros((len(self.limits), jac.shape[1]))
        values = wrapped_configuration(self.mech, q)
        for k, (lim, column) in enumerate(zip(self.limits, self.columns)):
            margin = LIMIT_MARGIN * (lim.upper - lim.lower)
            value = values[lim.idx_q]
            rows[k] = min(0.0, value - (lim.lower + margin)) + max(
                0.0, value - (lim.upper - margin)
            )
            band[k, column] = 1.0 if rows[k] != 0.0 else 0.0
        return np.concatenate([r, rows]), np.vstack([jac, band])


def assemble_home(
    mech: Mechanism,
    q: NDArray[np.float64],
    home_pose: Optional[NDArray[np.float64]],
    label: str,
    warnings: list[str],
) -> Mechanism:
    """``mech`` with its home: ``q_home`` assembled from ``q`` (with the platform placed at
    ``home_pose``, model units, where it has a free joint), ``home_pose`` (the given one, or
    the pose reached), and the tolerances loosened for inconsistent or rounded loops."""
    mech = replace(mech, home_pose=home_pose)
    if home_pose is not None and mech.platform is not None:
        q = place_platform(mech, q, home_pose)
    q = _points_first(mech, q)
    result = assemble(Problem(mech), q, mech.closure_tolerance)
    if result.status == "closed":
        result = _within_limits(mech, result, q, warnings)
    else:
        mech = _accept_inconsistent(mech, result, label, warnings)
    mech = replace(mech, q_home=result.q)
    if result.status != "closed":
        mech = _move_anchors(mech, result.q)
    mech = _rounded_overconstraint(mech, warnings)
    if mech.home_pose is None and mech.platform is not None:
        data = mech.model.createData()
        pin.framesForwardKinematics(mech.model, data, mech.q_home)
        mech = replace(mech, home_pose=closure.pose_coordinates(mech, data))
    return mech


def _points_first(mech: Mechanism, q: NDArray[np.float64]) -> NDArray[np.float64]:
    """With revolute loops: the start moved to where every loop's point closes (their axis
    rows left out; a point closure is the easier problem, far from closed), so that the full
    assembly only has to turn the pins' axes; ``q`` where that does not close."""
    if not any(lp.kind == "revolute" for lp in mech.loops):
        return q
    result = assemble(PointRows(mech), q, mech.closure_tolerance)
    return result.q if result.status == "closed" else q


def _within_limits(
    mech: Mechanism, result: Assembly, q_start: NDArray[np.float64], warnings: list[str]
) -> Assembly:
    """``result`` (closed) if its configuration is within the joint limits; else an assembly
    within them where one is found from the limits-clamped result or start
    (:class:`LimitedProblem`), else ``result`` with a warning naming the joint."""
    outside = joints_outside_limits(mech, result.q)
    if not outside:
        return result
    plain, limited = Problem(mech), LimitedProblem(mech)
    zero = np.zeros(len(limited.weights))
    on_a_limit = None  # an assembly held at the end of a range: only if none is inside
    for start in _starts_within_limits(mech, result.q, q_start):
        q = levenberg_marquardt(limited, start, zero, mech.closure_tolerance)[0]
        r, jac = plain.evaluate(q)
        closed = classify(plain, q, r, jac, mech.closure_tolerance)
        if closed.status != "closed" or joints_outside_limits(mech, closed.q):
            continue
        if not joints_outside_limits(mech, closed.q, 2 * LIMIT_MARGIN):
            return closed
        on_a_limit = on_a_limit or closed
    if on_a_limit is not None:
        return on_a_limit
    warnings.append(
        f"the home configuration is outside the joint limits ({'; '.join(outside)}): no "
        "assembly within them was found from the start configuration; queries near the "
        "home will be 'limit': set home_q near an assembly within the limits"
    )
    return result


def _accept_inconsistent(
    mech: Mechanism, result: Assembly, label: str, warnings: list[str]
) -> Mechanism:
    """``mech`` with its tolerance loosened to accept ``result`` (loops inconsistent by
    construction), or a ModelError naming the worst loop and its residual."""
    per_loop = closure.loop_residuals(mech, result.r)
    worst = int(np.argmax(per_loop))
    loop, value = mech.loops[worst].name, per_loop[worst]
    number = f"residual {value:.3g} {mech.length_unit} ({result.size:.3g} model sizes)"
    if accepts_inconsistent(result, mech.closure_tolerance):
        warnings.append(
            f"the loops are inconsistent by construction (over-constrained, numbers that "
            f"do not agree): they close in the least-squares sense, loop {loop} keeps "
            f"{number}; its anchors are moved onto each other at the home"
        )
        return replace(
            mech,
            assembly_residual=result.size,
            closure_tolerance=max(
                mech.closure_tolerance, min(INCONSISTENT_LIMIT, 10 * result.size)
            ),
        )
    if result.status == "inconsistent":
        raise ModelError(
            f"{label}: the loops are inconsistent: loop {loop} keeps {number} at the "
            f"least-squares optimum (rank {result.rank} of {result.rows} loop rows), above "
            f"closure_tolerance {mech.closure_tolerance:g} and {INCONSISTENT_LIMIT:g} model "
            "sizes; check the loop frames, or set home_q near an assembly"
        )
    raise ModelError(
        f"{label}: the solver did not find an assembly: loop {loop} keeps {number} "
        f"from the start configuration and {RESTARTS} restarts; set home_q near an "
        "assembly"
    )


def joints_outside_limits(
    mech: Mechanism, q: NDArray[np.float64], margin: float = 0.0
) -> list[str]:
    """The joint limits configuration ``q`` (nq,) violates, in words (``p_1 = -0.565 m,
    limits [0, 2]``): revolute angles on their nearest turn to the limits. ``margin``: a
    fraction of each range its ends are moved in by."""
    out = []
    values = wrapped_configuration(mech, q)
    for lim in mech.joint_limits:
        value = float(values[lim.idx_q])
        slack = JOINT_LIMIT_TOLERANCE * (mech.size if lim.length else 1.0)
        slack -= margin * (lim.upper - lim.lower)
        if lim.lower - slack <= value <= lim.upper + slack:
            continue
        unit = mech.length_unit if lim.length else "rad"
        out.append(f"{lim.name} = {value:.6g} {unit}, limits [{lim.lower:.6g}, {lim.upper:.6g}]")
    return out


def _clamped(mech: Mechanism, q: NDArray[np.float64]) -> NDArray[np.float64]:
    """``q`` with each limited joint moved into its range (a margin of 5 % from the ends)."""
    out = wrapped_configuration(mech, q)
    for lim in mech.joint_limits:
        margin = 0.05 * (lim.upper - lim.lower)
        out[lim.idx_q] = np.clip(out[lim.idx_q], lim.lower + margin, lim.upper - margin)
    return out


def _starts_within_limits(
    mech: Mechanism, q_result: NDArray[np.float64], q_start: NDArray[np.float64]
) -> Iterator[NDArray[np.float64]]:
    """Starts of an assembly within the joint limits: the closed result and the start
    configuration clamped into the limits, then :data:`LIMIT_STARTS` deterministic draws of
    the limited joints uniform in their ranges (the others as in the result); each is one
    bounded Levenberg-Marquardt run."""
    yield _clamped(mech, q_result)
    yield _clamped(mech, q_start)
    rng = np.random.default_rng(LIMIT_SEED)
    for _ in range(LIMIT_STARTS):
        q = _clamped(mech, q_result)
        for lim in mech.joint_limits:
            q[lim.idx_q] = rng.uniform(lim.lower, lim.upper)
        yield q


def accepts_inconsistent(result: Assembly, tolerance: float) -> bool:
    """The rule for loops that are inconsistent by construction: accepted where the
    least-squares residual is within ``tolerance``, or within :data:`INCONSISTENT_LIMIT`
    model sizes at a stationary point where the loop Jacobian is rank-deficient (the residual
    lies in over-constrained directions only: no joint motion can reduce it)."""
    if result.size <= tolerance:
        return True
    return result.status == "inconsistent" and result.size <= INCONSISTENT_LIMIT


def _move_anchors(mech: Mechanism, q: NDArray[np.float64]) -> Mechanism:
    """Re-place each loop's second anchor where the first is at ``q`` (a residual that lies
    in over-constrained directions, left by rounding), so the model closes exactly there."""
    data = mech.model.createData()
    pin.forwardKinematics(mech.model, data, q)
    moved: list[object] = []
    for cm in mech.constraint_models:
        if is_coupling(cm):  # a joint-space row: nothing to move
            moved.append(cm)
            continue
        world1 = data.oMi[cm.joint1_id] * cm.joint1_placement
        local = data.oMi[cm.joint2_id].inverse() * world1
        p2 = cm.joint2_placement
        placement2 = local if cm.residualSize() == 6 else pin.SE3(p2.rotation, local.translation)
        moved.append(
            loop_like(
                cm, mech.model, (cm.joint1_id, cm.joint1_placement), (cm.joint2_id, placement2)
            )
        )
    return replace(mech, constraint_models=tuple(moved))


def _rounded_overconstraint(mech: Mechanism, warnings: list[str]) -> Mechanism:
    """``mech`` with its rank threshold raised into the gap above rounded-away zero singular
    values (see :data:`ROUNDING_BAND`), with a warning; ``mech`` where there is none."""
    sv = np.linalg.svd(closure.unit_free_jacobian(mech, mech.q_home), compute_uv=False)
    if not sv.size or sv[0] <= 0:
        return mech
    rel = sv / sv[0]
    small = np.flatnonzero((rel <= ROUNDING_BAND) & (rel > closure.RANK_RCOND))
    if not small.size:
        return mech
    k = small[0]
    if k == 0 or rel[k - 1] < ROUNDING_GAP * rel[k]:
        return mech
    threshold = float(np.sqrt(rel[k - 1] * rel[k]))
    warnings.append(
        f"over-constrained loops written to limited precision: {len(small)} singular values "
        f"of the loop Jacobian ({rel[k]:.2g} relative and below) are taken as zero; poses "
        f"close to {max(mech.closure_tolerance, rel[k]):.2g} model sizes"
    )
    return replace(
        mech,
        rounding_band=float(rel[k]),
        rank_rcond=threshold,
        closure_tolerance=max(mech.closure_tolerance, min(INCONSISTENT_LIMIT, float(rel[k]))),
    )


def place_platform(
    mech: Mechanism, q: NDArray[np.float64], pose: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``q`` with the platform's floating joint (if it has one) set from ``pose``; other trees
    are left as is."""
    assert mech.platform_frame is not None  # a platform is declared (assemble_home)
    joint_id = mech.model.frames[mech.platform_frame].parentJoint
    joint = mech.model.joints[joint_id]
    if joint.shortname() != "JointModelFreeFlyer":
        return q
    q = np.array(q, dtype=float)
    target = pin.SE3(euler_xyz_to_matrix(*pose[3:]), pose[:3])
    # oMf = jointPlacement * M(q) * framePlacement, solved for the joint's own motion M(q).
    motion = (
        mech.model.jointPlacements[joint_id].inverse()
        * target
        * mech.model.frames[mech.platform_frame].placement.inverse()
    )
    q[joint.idx_q : joint.idx_q + 7] = pin.SE3ToXYZQUAT(motion)
    return q


__all__ = [
    "INCONSISTENT_LIMIT",
    "LIMIT_MARGIN",
    "ROUNDING_BAND",
    "LimitedProblem",
    "PointRows",
    "Problem",
    "accepts_inconsistent",
    "assemble_home",
    "joints_outside_limits",
    "place_platform",
]
