"""Design optimization, evaluation: one design, a chunk of designs, a whole generation.

A generation (designs fixed before any is scored) is split into parts, each part one task of an
:class:`concurrent.futures.Executor` (:mod:`pm_dhj.study.optimize.executors`): in this process,
on local worker processes or on a Dask cluster, with the same numbers for the same seed.
"""

from __future__ import annotations

import tempfile
from concurrent.futures import Executor
from typing import TYPE_CHECKING, Callable, Dict, Optional, Protocol, Sequence, Tuple

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.conventions import scale_poses
from pm_dhj.core.errors import PmDhjError
from pm_dhj.core.units import length_scale
from pm_dhj.dhj.evaluate import evaluate
from pm_dhj.study.families import design_family
from pm_dhj.study.grid import as_grid
from pm_dhj.study.optimize.problem import OBJECTIVES, DesignProblem, Entry, design_scores

if TYPE_CHECKING:  # annotations only
    from tqdm.std import tqdm

    from pm_dhj.core.annotations import PathLike
    from pm_dhj.engines.protocol import Engine


Scored = Tuple[float, str, Dict[str, float]]
"""What a design scores: ``(objective, status, scores)`` (``scores``: every objective)."""
Runner = Callable[[NDArray[np.float64]], list[Scored]]
"""``designs (S, P) -> [(objective, status, scores)]``: how a generation is scored."""


class OnDesign(Protocol):
    """What is told of every design as soon as it is evaluated (so that an interrupted run
    keeps it): ``on_design(unit, k, params, objective, status, scores)``. The report's
    ``DesignLog`` (``pm_dhj.reports.optimize_report``) writes them to a partial CSV file."""

    def __call__(
        self,
        unit: str,
        k: int,
        params: dict[str, float],
        objective: float,
        status: str,
        scores: dict[str, float],
    ) -> object: ...


def design_engine(
    problem: DesignProblem, params: dict[str, float], unit: str, folder: PathLike
) -> Engine:
    """The engine of one design (SI parameters) in ``unit``: the closed form, or the URDF the
    generator (or the user's xacro) gives for it, loaded (:mod:`pm_dhj.study.families`)."""
    return design_family(problem.mechanism).engine(params, unit, problem.engine, folder)


def evaluate_design(
    problem: DesignProblem, values: Sequence[float], unit: str, folder: PathLike
) -> Scored:
    """``(objective, status, scores)`` of one design (``scores``: every objective); a design
    that cannot be built scores 0 in all."""
    params = dict(zip(problem.names, (float(v) for v in values)))
    try:
        engine = design_engine(problem, params, unit, folder)
        poses = scale_poses(as_grid(problem.grid).poses().reshape(-1, 6), length_scale(unit))
        ev = evaluate(engine, poses, problem.selection, limits=problem.limits)
    except PmDhjError as exc:
        return 0.0, f"invalid: {exc}", dict.fromkeys(OBJECTIVES, 0.0)
    scores = design_scores(ev, engine.actuated_lengths, length_scale(unit))
    if scores["feasible"] < problem.min_feasible - 1e-12:
        status = (
            f"infeasible: {scores['feasible']:.4g} of the required workspace is feasible "
            f"(the constraint asks {problem.min_feasible:g})"
        )
        return -np.inf, status, scores
    return scores[problem.objective], "ok", scores


def evaluate_chunk(
    problem: DesignProblem, designs: NDArray[np.float64], unit: str
) -> list[Scored]:
    """Objectives and statuses of designs (S, P): the unit of work of one executor task."""
    with tempfile.TemporaryDirectory(prefix="pm_dhj-design-") as folder:
        return [evaluate_design(problem, d, unit, folder) for d in designs]


def generation_runner(
    problem: DesignProblem, unit: str, executor: Executor, chunks: int = 1
) -> Runner:
    """``designs (S, P) -> [(objective, status, scores)]`` in order: the generation split into
    ``chunks`` parts, each one :func:`evaluate_chunk` task of ``executor``."""

    def run(designs: NDArray[np.float64]) -> list[Scored]:
        parts = [p for p in np.array_split(designs, max(1, chunks)) if len(p)]
        done = executor.map(evaluate_chunk, [problem] * len(parts), parts, [unit] * len(parts))
        return [item for part in done for item in part]

    return run


def evaluate_generation(
    problem: DesignProblem,
    designs: NDArray[np.float64],
    run: Runner,
    history: list[Entry],
    bar: tqdm,
    on_design: Optional[OnDesign] = None,
    unit: str = "",
) -> list[Scored]:
    """Score a generation of designs (S, P) with ``run`` and append each to ``history`` as
    ``(params, objective, status, scores)``, telling ``on_design(unit, k, *entry)`` as it is
    recorded (so an interrupted run keeps it); returns the ``run`` results."""
    scored = run(designs)
    for values, (score, status, every) in zip(designs, scored):
        history.append((dict(zip(problem.names, values.tolist())), score, status, every))
        if on_design is not None:
            on_design(unit, len(history) - 1, *history[-1])
    bar.update(len(designs))
    return scored
