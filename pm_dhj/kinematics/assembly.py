"""Kinematics stage, assembly: the home configuration of a model from a guess far from closed.

Exported models are rarely assembled at their zero configuration, and plain Gauss-Newton (the
pose solver of :mod:`.closure`) diverges from there. :func:`assemble` runs, in this order and
each bounded:

1. damped least squares (Levenberg-Marquardt, Marquardt-scaled damping) with a backtracking
   line search on ``|W r|``, from the guess;
2. the same along a continuation on the residual: ``r(q) - (1 - t) r(q0)`` for
   ``t`` in :data:`HOMOTOPY`, each stage warm-started by the previous one;
3. both again from :data:`RESTARTS` deterministic perturbations of the guess (a fixed seed:
   the same file always gives the same home);
4. where none closes, the best point polished by truncated Gauss-Newton steps
   (:func:`polished`: rounded-away zeros of the loop Jacobian stop damped least squares short
   of the least-squares optimum).

The weighted residual ``W r`` is unit-free (lengths / model size), so the same file closes
(or not) in m and in mm. The result says which case it is: ``closed``; ``inconsistent`` (the
least-squares residual stalls at a stationary point where the loop Jacobian is rank-deficient:
over-constrained loops whose numbers do not agree, such as CAD-rounded ones); or ``not found``
(the solver did not find an assembly).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.readonly import freeze_fields
from pm_dhj.kinematics.newton import POLISH, SANE

LM_ITERATIONS = 150
"""Levenberg-Marquardt iterations of one run (each with at most :data:`LM_TRIES` trial steps)."""
LM_TRIES = 12
HOMOTOPY = (0.25, 0.5, 0.75, 1.0)
"""Continuation stages on the residual (fractions of the initial residual removed)."""
RESTARTS = 4
"""Perturbed restarts after the guess itself."""
RESTART_SEED = 2026
RESTART_ANGLE = 0.3
"""Restart perturbation: normal, standard deviation 0.3 rad on angles, 0.3 model sizes on
lengths."""
MAX_STEP = 0.5
"""Largest scaled step of one iteration (half a model size, half a radian)."""
STATIONARY = 1e-6
"""A least-squares point is stationary where ``|A^T b| <= STATIONARY |A| |b|`` (the residual
is orthogonal to every direction the joints can move it in)."""
RANK_RCOND = 1e-9


class AssemblyProblem(Protocol):
    """What the assembly solves: the loops' residual and its Jacobian at a configuration, a
    way to move on the configuration manifold, and the unit-free weights of both."""

    weights: NDArray[np.float64]
    """Per residual row: 1 / model size for a length, 1 for an angle (``W``)."""
    step_weights: NDArray[np.float64]
    """Per tangent direction: 1 / model size for a length, 1 for an angle (``S``)."""

    def evaluate(self, q: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
        """``(r, jac)``: the raw residual (m,) and its Jacobian (m, nv) at ``q`` (nq,)."""
        ...

    def integrate(self, q: NDArray[np.float64], dq: NDArray[np.float64]) -> NDArray[np.float64]:
        """The configuration ``q`` moved by the tangent step ``dq`` (nv,)."""
        ...


@dataclass(frozen=True)
class Assembly:
    """An assembly attempt's outcome: ``q``, the raw residual ``r`` and Jacobian ``jac`` at
    ``q``, the unit-free size ``max |W r|``, and ``status`` (``closed``, ``inconsistent``,
    ``not found``) with the numerical ``rank`` of the unit-free Jacobian and its ``rows``."""

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    q: np.ndarray
    r: np.ndarray
    jac: np.ndarray
    size: float
    status: str
    rank: int
    rows: int
    stationary: bool


def _scaled(r, jac, weights, step_weights, offset):
    """``W (r - offset)`` and ``W J S^-1``; an overflow gives inf, which :func:`_sane` stops
    before LAPACK (no warning)."""
    with np.errstate(over="ignore", invalid="ignore"):
        b = weights * (r - offset)
        a = weights[:, None] * jac / step_weights[None, :]
    return b, a


def _sane(*arrays):
    return all(np.abs(x).max(initial=0.0) <= SANE for x in arrays)


def levenberg_marquardt(
    problem: AssemblyProblem,
    q0: NDArray[np.float64],
    offset: NDArray[np.float64],
    tolerance: float,
    max_iterations: int = LM_ITERATIONS,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], bool]:
    """Minimise ``|W (r(q) - offset)|`` from ``q0``; returns ``(q, r, jac)`` at the best point.

    ``problem`` has ``evaluate(q) -> (r, jac)``, ``integrate(q, dq)``, ``weights`` and
    ``step_weights``. Stops at ``max |W (r - offset)| <= tolerance`` (then takes Newton-like
    steps down to :data:`~pm_dhj.kinematics.newton.POLISH`), when no trial step lowers the
    merit (``stalled``: even a short, heavily damped gradient step does not, so the point is
    a stationary point of the least-squares merit), or after ``max_iterations``. Returns
    ``(q, r, jac, stalled)``."""
    q = q0
    r, jac = problem.evaluate(q)
    lam = 1e-3
    for _ in range(max_iterations):
        b, a = _scaled(r, jac, problem.weights, problem.step_weights, offset)
        if not _sane(b, a) or np.abs(b).max(initial=0.0) <= min(tolerance, POLISH):
            break
        moved = _trial_steps(problem, q, b, a, offset, lam)
        if moved is None:
            return q, r, jac, True
        q, r, jac, lam = moved
    return q, r, jac, False


def _trial_steps(problem, q, b, a, offset, lam):
    """One LM iteration: damped steps with a line search, the damping raised until the merit
    falls. ``(q, r, jac, damping)`` of the accepted step, or None (stalled)."""
    merit = float(b @ b)
    gradient = a.T @ b
    hessian = a.T @ a
    scale = np.maximum(np.diag(hessian), 1e-12 * max(np.trace(hessian), 1e-300))
    for _ in range(LM_TRIES):
        try:
            x = np.linalg.solve(hessian + lam * np.diag(scale), -gradient)
        except np.linalg.LinAlgError:
            lam *= 10.0
            continue
        largest = np.abs(x).max(initial=0.0)
        if not np.isfinite(largest):
            lam *= 10.0
            continue
        if largest > MAX_STEP:
            x *= MAX_STEP / largest
        for alpha in (1.0, 0.5, 0.25):
            q_new = problem.integrate(q, alpha * x / problem.step_weights)
            r_new, jac_new = problem.evaluate(q_new)
            with np.errstate(over="ignore", invalid="ignore"):
                b_new = problem.weights * (r_new - offset)
            if _sane(b_new, jac_new) and float(b_new @ b_new) < merit * (1 - 1e-14):
                return q_new, r_new, jac_new, max(lam / 3.0, 1e-12)
        lam *= 10.0
    return None


def _continuation(problem, q0, tolerance):
    """The loops closed along ``r(q) - (1 - t) r(q0)``, ``t`` = :data:`HOMOTOPY`; returns
    ``(q, r, jac, stalled)`` of the last stage (its offset is 0: ``r`` is the residual)."""
    r0, jac0 = problem.evaluate(q0)
    if not _sane(r0):
        return q0, r0, jac0, False
    q = q0
    for t in HOMOTOPY:
        stage = tolerance if t == 1.0 else max(tolerance, 1e-6)
        q, r, jac, stalled = levenberg_marquardt(problem, q, (1.0 - t) * r0, stage)
    return q, r, jac, stalled


def _starts(problem, q0):
    """The guess, then :data:`RESTARTS` deterministic perturbations of it."""
    yield q0
    rng = np.random.default_rng(RESTART_SEED)
    for _ in range(RESTARTS):
        dq = rng.normal(0.0, RESTART_ANGLE, size=len(problem.step_weights))
        yield problem.integrate(q0, dq / problem.step_weights)


def assemble(problem: AssemblyProblem, q0: NDArray[np.float64], tolerance: float) -> Assembly:
    """Close the loops from ``q0`` (see the module docstring) -> :class:`Assembly`.

    ``tolerance`` is unit-free (max of ``|W r|``). The first start that closes is returned;
    else the best least-squares point found, classified ``inconsistent`` or ``not found``."""
    best, stalls = None, []
    zero = np.zeros(len(problem.weights))
    for start in _starts(problem, q0):
        for attempt in (
            lambda s: levenberg_marquardt(problem, s, zero, tolerance),
            lambda s: _continuation(problem, s, tolerance),
        ):
            q, r, jac, stalled = attempt(start)  # r, jac at q: no second evaluation
            with np.errstate(over="ignore", invalid="ignore"):
                size = np.abs(problem.weights * r).max(initial=0.0)
            if not np.isfinite(size):
                continue
            if stalled:
                stalls.append(size)
            if best is None or size < best[0]:
                best = (size, q, r, jac)
            if size <= tolerance:
                return classify(problem, q, r, jac, tolerance)
    if best is None:
        r, jac = problem.evaluate(q0)
        return Assembly(q0, r, jac, np.inf, "not found", 0, len(problem.weights), False)
    # the same least-squares residual from different starts: a minimum, not bad luck
    repeated = sum(abs(s - best[0]) <= SAME_MINIMUM * best[0] for s in stalls) >= 2
    return classify(problem, *polished(problem, *best[1:]), tolerance, stalled=repeated)


POLISH_RCOND = 1e-4
"""Singular values of the unit-free loop Jacobian below this (relative) are left out of the
polishing steps of :func:`polished`: the rounded-away zeros of CAD-rounded over-constrained
loops (the same band as the builder's ``ROUNDING_BAND``)."""
POLISH_STEPS = 3


def polished(
    problem: AssemblyProblem,
    q: NDArray[np.float64],
    r: NDArray[np.float64],
    jac: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The least-squares point near ``q`` where the rounding of over-constrained loops hides it.

    Where CAD rounded an over-constrained loop set, the loop Jacobian keeps, in place of its
    exact zeros, singular values of 1e-7 relative (the PlaCo SPM's): damped least squares
    crawls along them and stops before the least-squares optimum (issue 29, item 11: its
    residual 2.9e-6 model sizes, 'not found'). A few Gauss-Newton steps truncated to the
    singular values above :data:`POLISH_RCOND` reach the optimum in the directions the
    joints really move; each is kept only if the residual does not grow. Returns
    ``(q, r, jac)``."""
    b, a = _scaled(r, jac, problem.weights, problem.step_weights, 0.0)
    for _ in range(POLISH_STEPS):
        if not _sane(b, a):
            break
        u, sv, vt = np.linalg.svd(a, full_matrices=False)
        keep = sv > POLISH_RCOND * (sv[0] if sv.size else 0.0)
        if not keep.any():
            break
        x = -vt[keep].T @ ((u[:, keep].T @ b) / sv[keep])
        largest = np.abs(x).max(initial=0.0)
        if not np.isfinite(largest):
            break
        if largest > MAX_STEP:
            x *= MAX_STEP / largest
        q_new = problem.integrate(q, x / problem.step_weights)
        r_new, jac_new = problem.evaluate(q_new)
        b_new, a_new = _scaled(r_new, jac_new, problem.weights, problem.step_weights, 0.0)
        if not _sane(b_new, a_new) or float(b_new @ b_new) > float(b @ b) * (1 + 1e-9):
            break
        q, r, jac, b, a = q_new, r_new, jac_new, b_new, a_new
    return q, r, jac


SAME_MINIMUM = 0.02
"""Stalled runs whose residuals agree within 2 % reached the same least-squares minimum."""


def classify(
    problem: AssemblyProblem,
    q: NDArray[np.float64],
    r: NDArray[np.float64],
    jac: NDArray[np.float64],
    tolerance: float,
    stalled: bool = False,
) -> Assembly:
    """The :class:`Assembly` at ``q``: closed within ``tolerance``, else inconsistent (a
    stationary least-squares point with a rank-deficient loop Jacobian) or not found.
    ``stalled``: several starts stalled at this residual (a stationary point)."""
    b, a = _scaled(r, jac, problem.weights, problem.step_weights, 0.0)
    size = float(np.abs(b).max(initial=0.0))
    if not _sane(b, a):
        return Assembly(q, r, jac, np.inf, "not found", 0, len(b), False)
    sv = np.linalg.svd(a, compute_uv=False)
    top = sv[0] if sv.size else 0.0
    rank = int(np.sum(sv > RANK_RCOND * top))
    gradient = np.linalg.norm(a.T @ b)
    stationary = stalled or bool(gradient <= STATIONARY * max(top, 1e-300) * np.linalg.norm(b))
    if size <= tolerance:
        status = "closed"
    elif stationary and rank < len(b):
        status = "inconsistent"
    else:
        status = "not found"
    return Assembly(q, r, jac, size, status, rank, len(b), stationary)


__all__ = ["Assembly", "AssemblyProblem", "assemble", "classify", "levenberg_marquardt"]
