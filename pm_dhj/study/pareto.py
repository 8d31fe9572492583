"""Study stage, Pareto fronts: several design objectives at once, by pymoo's NSGA-II.

The objectives are those of :data:`pm_dhj.study.optimize.OBJECTIVES` (each maximized), e.g.
``gci_Jdh`` against ``share`` (dexterity against the share of the required workspace that is
reachable and regular). Designs are evaluated a generation at a time like the single-objective
optimizer, in this process or on a Dask cluster, with the same numbers either way.
"""

from __future__ import annotations

from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Dict, Optional, Sequence, Union

import numpy as np

from pm_dhj.core.errors import InputError
from pm_dhj.core.progress import progress_bar
from pm_dhj.core.units import parse_units
from pm_dhj.study.optimize.evaluation import (
    OnDesign,
    evaluate_generation,
    generation_runner,
)
from pm_dhj.study.optimize.executors import design_executor
from pm_dhj.study.optimize.problem import (
    OBJECTIVES,
    DesignProblem,
    Entry,
    check_budget,
    check_problem,
    check_seed,
)

if TYPE_CHECKING:  # annotations only
    from distributed import Client


BIG = 1e300
"""Stands for an infinite objective in pymoo's sorting (JSON and CSV keep the -inf)."""
MIN_BUDGET = 8
"""Fewest evaluations NSGA-II is run with (two generations of the smallest population)."""


FrontDesign = Dict[str, Dict[str, float]]
"""A design of a Pareto front: ``{"params": {name: SI value}, "scores": {objective: value}}``."""


@dataclass
class ParetoResult:
    """Per unit: every evaluated design ``(params, objective, status, scores)`` in order, and
    the non-dominated front (list of ``{"params", "scores"}``, best first objective first)."""

    problem: DesignProblem
    objectives: tuple[str, ...]
    units: tuple[str, ...]
    history: dict[str, list[Entry]] = field(default_factory=dict)
    front: dict[str, list[FrontDesign]] = field(default_factory=dict)


def check_objectives(objectives: Union[str, tuple[str, ...]]) -> tuple[str, ...]:
    """At least two distinct known objectives, as a tuple."""
    given = objectives.split(",") if isinstance(objectives, str) else list(objectives)
    items = tuple(str(o).strip() for o in given if str(o).strip())
    unknown = [o for o in items if o not in OBJECTIVES]
    if unknown or len(items) < 2 or len(set(items)) != len(items):
        raise InputError(
            f"objectives={','.join(items)!r}: give two or more distinct ones of "
            f"{', '.join(OBJECTIVES)}, e.g. gci_Jdh,share",
            param="objectives",
        )
    return items


def pareto_design(
    problem: DesignProblem,
    objectives: Union[str, tuple[str, ...]] = ("gci_Jdh", "share"),
    units: Sequence[str] = ("m", "mm"),
    budget: int = 200,
    seed: int = 0,
    client: Optional[Client] = None,
    chunks: int = 2,
    progress: bool = True,
    on_design: Optional[OnDesign] = None,
    jobs: int = 1,
    executor: Optional[Executor] = None,
) -> ParetoResult:
    """NSGA-II (pymoo) on ``objectives`` of ``problem`` in every unit, the same seed in each.

    At most ``budget`` designs a unit (the population is a fifth of it, 4 to 40). Returns a
    :class:`ParetoResult`; ``on_design``, ``executor``, ``jobs``, ``client`` and ``chunks`` as
    for :func:`~pm_dhj.study.optimize.optimize_design`.
    """
    objectives = check_objectives(objectives)
    problem = check_problem(problem)
    units = parse_units(units)
    budget = check_budget(budget, low=MIN_BUDGET)
    check_seed(seed)
    result = ParetoResult(problem, objectives, units)
    pop = int(np.clip(budget // 5, 4, 40))
    with design_executor(jobs, client=client, executor=executor, chunks=chunks) as (pool, parts):
        for unit in units:
            run = generation_runner(problem, unit, pool, parts)
            _nsga2(problem, objectives, unit, result, (pop, budget, seed), run, progress, on_design)
    return result


def _nsga2(problem, objectives, unit, result, plan, run, progress, on_design):
    """One unit's pymoo NSGA-II: its Pareto front into ``result.front[unit]``."""
    from pymoo.algorithms.moo.nsga2 import NSGA2  # heavy (0.6 s): imported on demand
    from pymoo.optimize import minimize
    from pymoo.termination import get_termination

    pop, budget, seed = plan
    result.history[unit] = []
    with progress_bar(
        total=int(budget), desc=f"nsga2 [{unit}]", unit="design", disable=not progress, leave=False
    ) as bar:
        task = _pymoo_problem(problem, objectives, unit, run, result, bar, on_design)
        found = minimize(
            task,
            NSGA2(pop_size=pop),
            get_termination("n_eval", int(budget)),
            seed=int(seed),
            verbose=False,
        )
    result.front[unit] = _front(problem, objectives, found)


def _pymoo_problem(problem, objectives, unit, run, result, bar, on_design):
    """The pymoo ``Problem``: vectorized evaluation of a generation, each design recorded."""
    from pymoo.core.problem import Problem

    bounds = np.array([problem.bounds[n] for n in problem.names], dtype=float)

    class DesignObjectives(Problem):
        def __init__(self):
            super().__init__(
                n_var=len(bounds),
                n_obj=len(objectives),
                n_ieq_constr=1,
                xl=bounds[:, 0],
                xu=bounds[:, 1],
            )

        def _evaluate(self, x, out, *args, **kwargs):
            history = result.history[unit]
            designs = np.atleast_2d(x)
            scored = evaluate_generation(problem, designs, run, history, bar, on_design, unit)
            f = -np.array([[every[o] for o in objectives] for _, _, every in scored])
            out["F"] = np.nan_to_num(f, nan=BIG, posinf=BIG, neginf=-BIG)  # -inf stroke: worst
            # the --min-reach constraint, G <= 0 where the design satisfies it
            out["G"] = np.array([[problem.min_feasible - e["feasible"]] for _, _, e in scored])

    return DesignObjectives()


def _front(problem, objectives, found):
    """The non-dominated designs pymoo returns, best first objective first (none where no
    evaluated design meets the --min-reach constraint)."""
    if found.X is None:
        return []
    x, f = np.atleast_2d(found.X), -np.atleast_2d(found.F)
    order = np.lexsort(tuple(-f[:, k] for k in reversed(range(f.shape[1]))))
    return [
        {
            "params": dict(zip(problem.names, x[i].tolist())),
            "scores": {
                o: (v if abs(v) < BIG else np.copysign(np.inf, v))
                for o, v in zip(objectives, f[i].tolist())
            },
        }
        for i in order
    ]


__all__ = ["ParetoResult", "check_objectives", "pareto_design"]
