"""Kinematics stage: the one damped Gauss-Newton of every loop closure, batched.

Every closure solves ``min |W r(q)|`` from a guess by damped Gauss-Newton steps with
backtracking (at most 11 halvings, :data:`MAX_ITERATIONS` steps): the inverse closure of a
batch of poses (:class:`~pm_dhj.kinematics.batched.PoseClosure`), the forward closure at
actuator values and the plain loop closure (:func:`~pm_dhj.kinematics.closure.gauss_newton`,
one pose: a batch of one). :func:`solve_batch` is that solver; a problem gives it the
residual and Jacobian of a batch (:class:`BatchProblem`). Every pose follows exactly the
iterations it would follow alone (its own convergence test, step and halvings), so a result
does not depend on which other poses share the batch. The weights make the residual and the
step unit-free (1/L on length rows and components), so mm and m models take the same steps
and meet the same tolerance. The assembly from far (:mod:`.assembly`) is Levenberg-Marquardt.
"""

from __future__ import annotations

from typing import Optional, Protocol

import numpy as np
from numpy.typing import NDArray

from pm_dhj.mechanism.record import RANK_RCOND

MAX_ITERATIONS = 50
POLISH = 1e-12
"""A solve that meets its tolerance but not this takes one more Newton step."""
SANE = 1e150
"""Largest magnitude of a weighted residual or Jacobian entry handed to LAPACK (beyond it, or
non-finite, the solve stops: LAPACK does not return on non-finite input)."""


class BatchProblem(Protocol):
    """What :func:`solve_batch` needs of a closure problem over a batch of k configurations.

    ``weights`` (m,) make the residual unit-free, ``step_weights`` (nv,) the step;
    ``tolerance`` is met on ``max |W r|``; ``rcond`` is the least-squares cutoff.
    ``evaluate(q (k, nq), targets (k, t)) -> (r (k, m), J (k, m, nv), kin)`` with ``kin`` a
    tuple of per-pose arrays (k, ...) kept along with the iterate; ``integrate(q, dq)``
    moves each configuration on the manifold.
    """

    weights: NDArray[np.float64]
    step_weights: NDArray[np.float64]
    tolerance: float
    rcond: float

    def evaluate(
        self, q: NDArray[np.float64], targets: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], tuple[NDArray[np.float64], ...]]: ...

    def integrate(self, q: NDArray[np.float64], dq: NDArray[np.float64]) -> NDArray[np.float64]: ...


def solve_batch(
    problem: BatchProblem,
    q0: NDArray[np.float64],
    targets: NDArray[np.float64],
    max_iterations: int = MAX_ITERATIONS,
    rough: Optional[float] = None,
    square: bool = True,
) -> _State:
    """Damped Gauss-Newton on every configuration of ``q0`` (k, nq) at once.

    Parameters
    ----------
    problem : BatchProblem
        Residuals, Jacobians, weights and tolerance.
    q0 : ndarray (k, nq)
        The guesses (copied).
    targets : ndarray (k, t)
        Per-pose data handed to ``problem.evaluate`` (the target poses; (k, 0) for none).
    max_iterations : int
        Steps at most.
    rough : float, optional
        A looser unit-free tolerance, met without the polish step (a continuation's
        stepping stones).
    square : bool
        The systems are well-posed where square: plain Newton solves are tried first;
        otherwise minimum-norm least-squares steps (redundant loops).

    Returns
    -------
    _State
        ``q`` (k, nq), ``r`` (k, m), ``jac`` (k, m, nv), ``kin`` and ``converged`` (k,).
        A residual or Jacobian that is not finite or beyond :data:`SANE` ends that pose's
        solve unconverged before it reaches LAPACK.
    """
    state = _State(problem, np.array(q0, dtype=float), np.asarray(targets, float), rough, square)
    for _ in range(max_iterations):
        active = state.check()
        if not active.size:
            break
        state.step(active)
    state.finish()
    return state


class _State:
    """The iterate of a batched solve: configurations, residuals, Jacobians, flags."""

    def __init__(
        self,
        problem: BatchProblem,
        q: NDArray[np.float64],
        targets: NDArray[np.float64],
        rough: Optional[float] = None,
        square: bool = True,
    ) -> None:
        self.p, self.q, self.targets, self.rough = problem, q, targets, rough
        self.square = square
        self.r, self.jac, self.kin = problem.evaluate(q, targets)
        n = len(q)
        self.done = np.zeros(n, dtype=bool)
        self.converged = np.zeros(n, dtype=bool)
        self.polished = np.zeros(n, dtype=bool)

    def check(self) -> NDArray[np.int_]:
        """Mark converged and insane poses done; return the indices that take another step."""
        active = np.flatnonzero(~self.done)
        w = self.p.weights
        wr, wj = w * self.r[active], w[:, None] * self.jac[active]
        size = np.abs(wr).max(axis=-1)
        sane = (size <= SANE) & (np.abs(wj).max(axis=(-2, -1)) <= SANE)
        if self.rough is not None:
            conv = sane & (size <= self.rough)
        else:
            conv = sane & ((size <= POLISH) | ((size <= self.p.tolerance) & self.polished[active]))
        self.done[active[~sane | conv]] = True
        self.converged[active[conv]] = True
        self.polished[active] = size <= self.p.tolerance
        going = sane & ~conv
        self.weighted = wr[going], wj[going]  # the next step's system
        return active[going]

    def step(self, active: NDArray[np.int_]) -> None:
        """One damped Newton step for the poses ``active`` (those :meth:`check` returned),
        with backtracking."""
        w = self.p.weights
        wr, wj = self.weighted
        step = newton_steps(wj, -wr, self.p.step_weights, self.p.rcond, self.square)
        merit = np.linalg.norm(wr, axis=-1)
        alpha = np.ones(len(active))
        pending = np.arange(len(active))
        while pending.size:
            idx = active[pending]
            q_new = self.p.integrate(self.q[idx], alpha[pending, None] * step[pending])
            r_new, jac_new, kin_new = self.p.evaluate(q_new, self.targets[idx])
            accept = (_merit(w * r_new) < merit[pending]) | (alpha[pending] < 1e-3)
            took = idx[accept]
            self.q[took], self.r[took], self.jac[took] = (
                q_new[accept],
                r_new[accept],
                jac_new[accept],
            )
            for mine, new in zip(self.kin, kin_new):
                mine[took] = new[accept]
            alpha[pending[~accept]] *= 0.5
            pending = pending[~accept]

    def finish(self) -> None:
        """Poses still iterating after the last step converged if within tolerance."""
        left = np.flatnonzero(~self.done)
        size = np.abs(self.p.weights * self.r[left]).max(axis=-1)
        sane = np.abs(self.jac[left]).max(axis=(-2, -1)) <= SANE
        self.converged[left] = (size <= self.p.tolerance) & sane


def _merit(weighted):
    """``|W r|`` per pose, inf where not sane (never chosen)."""
    sane = np.abs(weighted).max(axis=-1) <= SANE
    return np.where(sane, np.linalg.norm(np.where(sane[:, None], weighted, 0.0), axis=-1), np.inf)


def newton_steps(
    jac: NDArray[np.float64],
    rhs: NDArray[np.float64],
    step_weights: NDArray[np.float64],
    rcond: float = RANK_RCOND,
    square: bool = True,
) -> NDArray[np.float64]:
    """Plain Newton steps of square systems (k, m, m), one batched LAPACK solve; a truncated
    minimum-norm least-squares step (relative cutoff 1e-9, one batched SVD for all such
    poses) where the system is not square (redundant loops, or ``square`` False), singular,
    or the plain step would move more than one model size or one radian (a singular start)."""
    k, m, n = jac.shape
    steps: NDArray[np.float64] = np.zeros((k, n))
    fallback = np.ones(k, dtype=bool)
    if square and m == n and rcond <= RANK_RCOND:
        try:
            steps = np.asarray(np.linalg.solve(jac, rhs[..., None])[..., 0], dtype=np.float64)
        except np.linalg.LinAlgError:
            steps = np.array([_solve_one(a, b) for a, b in zip(jac, rhs)])
        fallback = ~(np.max(np.abs(step_weights * steps), axis=-1) <= 1.0)
    idx = np.flatnonzero(fallback)
    if idx.size:
        steps[idx] = _least_squares(jac[idx], rhs[idx], rcond)
    return steps


def _least_squares(jac, rhs, rcond=RANK_RCOND):
    """Minimum-norm least-squares solutions (k, n) with singular values below 1e-9 of the
    largest dropped (``lstsq(rcond=1e-9)``), batched through ``pinv``; zero where not finite."""
    try:
        steps = (np.linalg.pinv(jac, rcond=rcond) @ rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return np.array([_lstsq_one(a, b, rcond) for a, b in zip(jac, rhs)])
    steps[~np.all(np.isfinite(steps), axis=-1)] = 0.0
    return steps


def _solve_one(jac, rhs):
    try:
        return np.linalg.solve(jac, rhs)
    except np.linalg.LinAlgError:
        return np.full(len(rhs), np.nan)


def _lstsq_one(jac, rhs, rcond=RANK_RCOND):
    try:
        step = np.linalg.lstsq(jac, rhs, rcond=rcond)[0]
    except np.linalg.LinAlgError:
        return np.zeros(jac.shape[1])
    return step if np.all(np.isfinite(step)) else np.zeros(jac.shape[1])


__all__ = ["MAX_ITERATIONS", "POLISH", "SANE", "BatchProblem", "newton_steps", "solve_batch"]
