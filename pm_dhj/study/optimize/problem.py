"""Design optimization, the problem: what is optimized, its checks, and the scores of a design.

The objective of a design is an index over a *required* workspace (a grid of poses): the GCI,
the mean LCI over **all** its poses, a pose that is unreachable or singular counting 0, so a
design cannot score by reaching less. ``gci_Jdh`` uses ``cond(J_dh)`` (unit-free: the optimum is
the same design in m and in mm); ``gci_G`` the conventional ``cond(G)`` (it moves with the unit,
which is the artefact the project exists to show).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Dict, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.errors import InputError
from pm_dhj.core.validate import MAX_POSES, MAX_SI, check_count
from pm_dhj.study.families import design_family
from pm_dhj.study.grid import Grid, as_grid, default_grid

if TYPE_CHECKING:  # annotations only
    from pm_dhj.dhj.evaluate import Evaluation
    from pm_dhj.engines.protocol import Engine


OBJECTIVES = {
    "gci_Jdh": "GCI of J_dh over the whole required workspace (unit-free)",
    "gci_G": "GCI of the conventional G over the whole workspace (unit-dependent)",
    "worst_lci_Jdh": "worst-case LCI of J_dh over the required workspace (unit-free)",
    "worst_lci_G": "worst-case LCI of the conventional G over the workspace (unit-dependent)",
    "share": "share of the required poses that are reachable and regular (unit-free)",
    "feasible": "share of the required poses that close within the joint limits, singular "
    "ones included (unit-free): the min_feasible constraint bounds it",
    "gti": "global transmission index: mean LTI over the required workspace, a pose that is "
    "not ok counting 0 (unit-free)",
    "min_lti": "worst-case LTI over the required workspace, 0 if a pose is not ok (unit-free)",
    "neg_stroke": "minus the largest actuator stroke (max - min of q) that covers the whole "
    "required workspace, SI: m for linear, rad for rotary actuators (unit-independent; "
    "maximized = the shortest stroke; -inf where a required pose is unreachable or outside "
    "the limits)",
}
"""name -> meaning. Every one is maximized; the indices count a pose that is not ``ok`` as 0.
Every one is written for every design (``designs.csv``); ``--objective`` picks the one."""
ENGINES = ("analytic", "generic")
MAX_BUDGET = 100_000

Entry = Tuple[Dict[str, float], float, str, Dict[str, float]]
"""One evaluated design: ``(params (SI), objective, status, scores)``."""


class Best(TypedDict):
    """The best design of one unit: its parameters (SI), objective and the designs evaluated."""

    params: dict[str, float]
    objective: float
    evaluations: int


@dataclass(frozen=True)
class DesignProblem:
    """What to optimize: ``bounds`` name -> (low, high) in SI over the mechanism's geometry."""

    mechanism: str
    bounds: dict[str, tuple[float, float]]
    grid: Union[Grid, dict[str, Sequence[float]], None]
    objective: str = "gci_Jdh"
    selection: Optional[str] = None
    engine: str = "analytic"
    limits: bool = False
    """Poses outside the limits count 0: the actuator strokes on the closed forms, every
    ``<limit>`` and ``<pm:cone>`` of the design's URDF on the generic engine."""
    min_feasible: float = 0.0
    """Constraint: a design whose ``feasible`` share of the required workspace is below it is
    ``infeasible`` and scores -inf (1: the whole required workspace must be feasible)."""

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.bounds)


@dataclass
class OptimizationResult:
    """Per unit: the best design (SI), its objective, and every evaluated design in order."""

    problem: DesignProblem
    units: tuple[str, ...]
    best: dict[str, Best] = field(default_factory=dict)
    history: dict[str, list[Entry]] = field(default_factory=dict)


def check_problem(problem: DesignProblem) -> DesignProblem:
    """Bounds, objective and engine of ``problem``, checked; returns it."""
    family = design_family(problem.mechanism)
    allowed = family.parameters()
    if problem.engine == "analytic" and not family.has_closed_form:
        raise InputError(
            f"{problem.mechanism}: a xacro has no closed form; use engine='generic'", param="engine"
        )
    if not problem.bounds:
        raise InputError(
            f"bounds=: give at least one NAME: (LOW, HIGH); {problem.mechanism} has "
            f"{', '.join(allowed)}",
            param="bounds",
        )
    for name, (low, high) in problem.bounds.items():
        if name not in allowed:
            raise InputError(
                f"bounds=: {name}: no design parameter of {problem.mechanism} "
                f"({', '.join(allowed)})",
                param="bounds",
            )
        if not (np.isfinite(low) and np.isfinite(high) and 0 < low < high <= MAX_SI):
            raise InputError(
                f"bounds=: {name}: need 0 < LOW < HIGH <= {MAX_SI:g} m, got {low:g}:{high:g}",
                param="bounds",
            )
    if not 0.0 <= problem.min_feasible <= 1.0:
        raise InputError(
            f"min_feasible={problem.min_feasible!r}: give a share from 0 to 1", param="min_feasible"
        )
    if problem.objective not in OBJECTIVES:
        raise InputError(
            f"objective={problem.objective!r}: use one of {', '.join(OBJECTIVES)}",
            param="objective",
        )
    if problem.engine not in ENGINES:
        raise InputError(
            f"engine={problem.engine!r}: use one of {', '.join(ENGINES)}", param="engine"
        )
    check_count(as_grid(problem.grid).size, MAX_POSES, "workspace poses")
    return problem


def check_budget(budget: int, low: int = 1) -> int:
    """``budget`` is a whole number of evaluations from ``low`` to :data:`MAX_BUDGET`; else an
    InputError naming it."""
    if (
        isinstance(budget, bool)
        or not isinstance(budget, (int, np.integer))
        or not (low <= budget <= MAX_BUDGET)
    ):
        raise InputError(
            f"budget={budget!r}: give a whole number of evaluations from {low} to {MAX_BUDGET:,}",
            param="budget",
        )
    return int(budget)


def check_seed(seed: int) -> int:
    """``seed`` is a whole number from 0 to 2**32 - 1 (NumPy's and pymoo's seeds); else an
    :class:`~pm_dhj.core.errors.InputError`. Returns it as an int."""
    if (
        isinstance(seed, bool)
        or not isinstance(seed, (int, np.integer))
        or not 0 <= int(seed) < 2**32
    ):
        raise InputError(
            f"seed={seed!r}: give a whole number from 0 to {2**32 - 1:,}", param="seed"
        )
    return int(seed)


def design_scores(
    ev: Evaluation, lengths: Optional[Sequence[bool]] = None, scale: float = 1.0
) -> dict[str, float]:
    """Every objective of :data:`OBJECTIVES` over the batch of required poses ``ev``: GCI =
    mean LCI over all poses (seed's GCI), worst LCI = the smallest (a pose that is not ``ok``
    counts 0 in both, so a design cannot score by reaching less), share = the fraction of poses
    that are ``ok``; GTI and worst LTI likewise of the local transmission index."""
    ok = ev.status == "ok"
    with np.errstate(divide="ignore"):
        lci = {"Jdh": np.where(ok, ev.lci_Jdh, 0.0), "G": np.where(ok, 1.0 / ev.cond_G, 0.0)}
    scores = {f"gci_{k}": float(np.mean(v)) for k, v in lci.items()}
    scores.update({f"worst_lci_{k}": float(v.min()) for k, v in lci.items()})
    scores["share"] = float(np.mean(ok))
    lti = np.where(ok, np.nan_to_num(ev.lti, nan=0.0), 0.0)
    scores["gti"], scores["min_lti"] = float(np.mean(lti)), float(lti.min())
    feasible = (ev.status != "unreachable") & (ev.status != "limit")
    scores["feasible"] = float(np.mean(feasible))
    # the stroke that covers the whole required workspace: none (-inf) if a pose is infeasible
    reach_all = bool(np.all(feasible))
    scores["neg_stroke"] = -stroke_used(ev.state.q, lengths, scale) if reach_all else -np.inf
    return scores


def stroke_used(
    q: NDArray[np.float64], lengths: Optional[Sequence[bool]], scale: float
) -> float:
    """The largest actuator stroke (max - min of ``q`` (k, n_a), model unit) in SI: lengths
    (``lengths`` per actuator) divided by ``scale``; inf where ``q`` is empty."""
    if not len(q):
        return np.inf
    span = q.max(axis=0) - q.min(axis=0)
    if lengths is not None:
        span = np.where(np.asarray(lengths, bool), span / scale, span)
    return float(span.max())


def reference_engine(model: str) -> Engine:
    """The engine of ``model``'s default design (a bundled mechanism's closed form, or the
    user's xacro loaded with its default args): its motion, home pose and size."""
    return design_family(model).reference()  # a xacro: the file loaded once by the family


def default_workspace(model: str) -> Grid:
    """The required workspace a design optimization of ``model`` takes when none is given:
    the design grid of the mechanism's own motion (:func:`pm_dhj.study.grid.default_grid`)."""
    return default_grid(reference_engine(model), study="design")
