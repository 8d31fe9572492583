"""Study stage, design optimization: architecture parameters over a required workspace.

Differential evolution, Powell or (:mod:`pm_dhj.study.pareto`) NSGA-II maximize an index of a
required workspace.

One concept a module:

* :mod:`~pm_dhj.study.optimize.problem`: :class:`DesignProblem`, its checks, the objectives
  (:data:`OBJECTIVES`) and the scores of a design;
* :mod:`~pm_dhj.study.optimize.evaluation`: one design, a chunk, a generation;
* :mod:`~pm_dhj.study.optimize.executors`: the one :class:`concurrent.futures.Executor` the
  drivers evaluate on (in this process, local worker processes or a Dask cluster);
* :mod:`~pm_dhj.study.optimize.drivers`: SciPy's differential evolution and Powell;
* :mod:`~pm_dhj.study.optimize.gradient`: SciPy's SLSQP on the exact workspace gradients
  (:func:`gradient_design`), and :func:`optimize` (``method="de" | "minimize" | "gradient"``);
* :mod:`~pm_dhj.study.optimize.checks`: the optimum on the other engine and in two units.
"""

from pm_dhj.study.optimize.checks import unit_independence, urdf_check
from pm_dhj.study.optimize.drivers import (
    PENALTY,
    minimize_design,
    optimize_design,
    population_plan,
)
from pm_dhj.study.optimize.evaluation import (
    OnDesign,
    design_engine,
    evaluate_chunk,
    evaluate_design,
    evaluate_generation,
    generation_runner,
)
from pm_dhj.study.optimize.executors import (
    InlineExecutor,
    close_dask,
    dask_client,
    design_executor,
    local_pool,
)
from pm_dhj.study.optimize.gradient import (
    GRADIENT_OBJECTIVES,
    GradientResult,
    gradient_cost,
    gradient_design,
    objective_gradient,
    optimize,
)
from pm_dhj.study.optimize.problem import (
    ENGINES,
    MAX_BUDGET,
    OBJECTIVES,
    Best,
    DesignProblem,
    OptimizationResult,
    check_budget,
    check_problem,
    check_seed,
    default_workspace,
    design_scores,
    stroke_used,
)

__all__ = [
    "ENGINES",
    "GRADIENT_OBJECTIVES",
    "GradientResult",
    "MAX_BUDGET",
    "OBJECTIVES",
    "PENALTY",
    "Best",
    "OnDesign",
    "DesignProblem",
    "InlineExecutor",
    "OptimizationResult",
    "check_budget",
    "check_problem",
    "check_seed",
    "close_dask",
    "dask_client",
    "default_workspace",
    "design_engine",
    "design_executor",
    "design_scores",
    "evaluate_chunk",
    "evaluate_design",
    "evaluate_generation",
    "generation_runner",
    "gradient_cost",
    "gradient_design",
    "local_pool",
    "objective_gradient",
    "minimize_design",
    "optimize",
    "optimize_design",
    "population_plan",
    "stroke_used",
    "unit_independence",
    "urdf_check",
]
