"""Design optimization, single-objective drivers: SciPy's differential evolution and Powell.

Designs are evaluated a generation at a time (``vectorized`` DE with deferred updating; Powell
one design at a time) on the :class:`concurrent.futures.Executor` of
:func:`~pm_dhj.study.optimize.executors.design_executor`: in this process, on local worker
processes or on a Dask cluster; the numbers are the same either way, for the same seed.
"""

from __future__ import annotations

from concurrent.futures import Executor
from typing import TYPE_CHECKING, Optional, Sequence

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.progress import progress_bar
from pm_dhj.core.units import parse_units
from pm_dhj.study.optimize.evaluation import (
    OnDesign,
    Runner,
    evaluate_generation,
    generation_runner,
)
from pm_dhj.study.optimize.executors import design_executor
from pm_dhj.study.optimize.problem import (
    Best,
    DesignProblem,
    OptimizationResult,
    check_budget,
    check_problem,
    check_seed,
)

if TYPE_CHECKING:  # annotations only
    from distributed import Client
    from tqdm.std import tqdm


PENALTY = 1e3
"""What a local search minimizes for a design that scores -inf (infeasible, no stroke)."""


def population_plan(budget: int, n_params: int) -> tuple[int, int]:
    """DE population size multiplier and generations that fit ``budget`` evaluations."""
    size = int(np.clip(budget // 4, 5, 15 * n_params))
    popsize = max(1, size // n_params)
    generations = max(0, budget // (popsize * n_params) - 1)
    return popsize, generations


def optimize_design(
    problem: DesignProblem,
    units: Sequence[str] = ("m", "mm"),
    budget: int = 200,
    seed: int = 0,
    client: Optional[Client] = None,
    chunks: int = 2,
    progress: bool = True,
    on_design: Optional[OnDesign] = None,
    jobs: int = 1,
    executor: Optional[Executor] = None,
) -> OptimizationResult:
    """Differential evolution of ``problem`` in every unit (the same seed in each).

    ``executor`` (any :class:`concurrent.futures.Executor`, ``chunks`` tasks a generation)
    evaluates every generation; else ``jobs`` > 1 shares it among that many local worker
    processes (they die with this one), or ``client`` (Dask) sends it to a cluster
    (:func:`~pm_dhj.study.optimize.executors.design_executor`). Each gives the numbers of the
    in-process run: the designs of a generation are fixed before it is evaluated.

    ``on_design(unit, k, params, objective, status, scores)`` is called for every design as
    soon as it is evaluated (``scores``: every objective of
    :data:`~pm_dhj.study.optimize.problem.OBJECTIVES`), so that an interrupted run keeps them.
    Returns an :class:`~pm_dhj.study.optimize.problem.OptimizationResult`.
    """
    problem, units = check_problem(problem), parse_units(units)
    check_budget(budget)
    check_seed(seed)
    result = OptimizationResult(problem, units)
    plan = population_plan(int(budget), len(problem.names))
    with design_executor(jobs, client=client, executor=executor, chunks=chunks) as (pool, parts):
        for unit in units:
            run = generation_runner(problem, unit, pool, parts)
            with progress_bar(
                total=int(budget),
                desc=f"optimize [{unit}]",
                unit="design",
                disable=not progress,
                leave=False,
            ) as bar:
                result.best[unit] = _evolve(problem, unit, result, plan, seed, run, bar, on_design)
    return result


def _evolve(
    problem: DesignProblem,
    unit: str,
    result: OptimizationResult,
    plan: tuple[int, int],
    seed: int,
    run: Runner,
    bar: tqdm,
    on_design: Optional[OnDesign],
) -> Best:
    """One unit's SciPy differential evolution (vectorized, deferred updating): its best."""
    from scipy.optimize import differential_evolution  # heavy (0.4 s): only when it runs

    popsize, generations = plan
    result.history[unit] = []

    def objective(x: NDArray[np.float64]) -> NDArray[np.float64]:
        designs = np.atleast_2d(np.asarray(x, dtype=float).T)
        history = result.history[unit]
        scored = evaluate_generation(problem, designs, run, history, bar, on_design, unit)
        bar.set_postfix(best=f"{max(h[1] for h in history):.5g}")
        return -np.array([s[0] for s in scored])

    found = differential_evolution(
        objective,
        [problem.bounds[n] for n in problem.names],
        popsize=popsize,
        maxiter=generations,
        rng=np.random.default_rng(seed),
        polish=False,
        vectorized=True,
        updating="deferred",
        tol=0.0,
    )
    return {
        "params": dict(zip(problem.names, np.asarray(found.x, dtype=float).tolist())),
        "objective": float(-found.fun),
        "evaluations": len(result.history[unit]),
    }


class _Spent(Exception):
    """The budget of a local search is used up."""


def minimize_design(
    problem: DesignProblem,
    units: Sequence[str] = ("m", "mm"),
    budget: int = 200,
    seed: int = 0,
    progress: bool = True,
    on_design: Optional[OnDesign] = None,
    executor: Optional[Executor] = None,
) -> OptimizationResult:
    """SciPy's bounded ``minimize`` (Powell, derivative-free: the indices are not smooth where a
    pose turns singular or unreachable) of ``problem`` in every unit, from the centre of the
    bounds (``seed`` is not used: the search is deterministic), at most ``budget`` designs a
    unit, each one task of ``executor`` (default: in this process). Returns an
    :class:`~pm_dhj.study.optimize.problem.OptimizationResult` like :func:`optimize_design`."""
    problem, units = check_problem(problem), parse_units(units)
    budget = check_budget(budget)
    result = OptimizationResult(problem, units)
    bounds = [problem.bounds[n] for n in problem.names]
    start = np.array([(low + high) / 2 for low, high in bounds])
    with design_executor(executor=executor, chunks=1) as (pool, parts):
        for unit in units:
            result.history[unit] = []
            with progress_bar(
                total=budget,
                desc=f"minimize [{unit}]",
                unit="design",
                disable=not progress,
                leave=False,
            ) as bar:
                run = generation_runner(problem, unit, pool, parts)
                _local_search(problem, unit, result, run, bar, on_design, start, budget)
            history = result.history[unit]
            k = int(np.argmax([h[1] for h in history]))
            result.best[unit] = {
                "params": history[k][0],
                "objective": float(history[k][1]),
                "evaluations": len(history),
            }
    return result


def _local_search(
    problem: DesignProblem,
    unit: str,
    result: OptimizationResult,
    run: Runner,
    bar: tqdm,
    on_design: Optional[OnDesign],
    start: NDArray[np.float64],
    budget: int,
) -> None:
    """Powell within the bounds until it converges or ``budget`` designs are spent."""
    from scipy.optimize import minimize  # heavy (0.4 s): only when it runs

    history = result.history[unit]

    def objective(x: NDArray[np.float64]) -> float:
        if len(history) >= budget:
            raise _Spent
        scored = evaluate_generation(problem, np.atleast_2d(x), run, history, bar, on_design, unit)
        bar.set_postfix(best=f"{max(h[1] for h in history):.5g}")
        value = -scored[0][0]
        return value if np.isfinite(value) else PENALTY

    try:
        minimize(
            objective,
            start,
            method="Powell",
            bounds=[problem.bounds[n] for n in problem.names],
            options={"maxfev": budget, "xtol": 1e-6, "ftol": 1e-10},
        )
    except _Spent:
        pass
