"""Design optimization, gradient-based: SciPy's SLSQP on the exact workspace gradients.

The objective is the one of :func:`~pm_dhj.study.optimize.evaluation.evaluate_design` (an
index over **all** the required poses, a pose that is unreachable, singular or (``limits``)
outside the limits counting 0), maximized within the bounds by SciPy's SLSQP with its gradient
from :func:`pm_dhj.differentiation.sensitivities` (implicit differentiation of the loop
closure on the design's generated URDF: no finite difference):

* ``gci_Jdh``: ``d GCI = sum_i d LCI_i / N`` over the poses that are ``ok`` (the gradient of
  the current reachable set: a pose that turns unreachable or singular under a step is a jump
  the gradient does not see; see the constraint below);
* ``worst_lci_Jdh``: the derivative of the smallest LCI (its pose's; at a tie of two poses a
  one-sided derivative, the minimum's kink), 0 where a pose is not ``ok`` (the value is 0 there);
* ``gti``: ``sum_i d LTI_i / N`` over the poses whose LTI is defined.

Other objectives (``gci_G``, ``share``, ...) have no gradient here and are refused.

**Constraints.** The bounds are SLSQP's bounds (in coordinates scaled to [0, 1] over them).
``min_feasible`` (the share of the required poses that close within the limits) and the limits
are not smooth in the design (a share jumps where a pose leaves), so they are not given to
SLSQP as constraints: every design SLSQP asks for is evaluated in full (limits applied), and
one whose share is below ``min_feasible`` scores :data:`~pm_dhj.study.optimize.drivers.PENALTY`
(a rejected step: the line search backtracks towards the last feasible design); a start that is
infeasible is not searched from; the best design is the best *feasible* one evaluated.

SLSQP minimizes ``-log`` of the objective (the same optimum, where the objective is positive),
scaled so that its first step (its Hessian starts as the identity) spans :data:`FIRST_STEP` of
the bounds' box.

**Starts.** ``starts`` points of a Latin hypercube in the bounds drawn with ``seed``
(deterministic), each searched for at most ``maxiter`` SLSQP iterations.

**Counting.** One design evaluated over the required workspace = 1 index evaluation; one
gradient = :func:`gradient_cost` index evaluations (above its cost measured against the plain
evaluation of the same grid, as ``benchmarks/bench_sensitivity.py`` measures it at a pose).
``budget`` bounds their sum per unit.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Optional, Sequence, Union

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.conventions import scale_poses
from pm_dhj.core.errors import InputError, ModelError, PmDhjError
from pm_dhj.core.progress import progress_bar
from pm_dhj.core.units import length_scale, parse_units
from pm_dhj.dhj.evaluate import evaluate
from pm_dhj.differentiation.api import Sensitivity, sensitivities
from pm_dhj.differentiation.parameters import MECHANISM_PARAMETERS
from pm_dhj.study.grid import as_grid
from pm_dhj.study.optimize.drivers import PENALTY, minimize_design, optimize_design
from pm_dhj.study.optimize.evaluation import OnDesign, design_engine
from pm_dhj.study.optimize.problem import (
    OBJECTIVES,
    Best,
    DesignProblem,
    Entry,
    OptimizationResult,
    check_budget,
    check_problem,
    check_seed,
    design_scores,
)

if TYPE_CHECKING:  # annotations only
    from tqdm.std import tqdm

    from pm_dhj.engines.protocol import Engine

GRADIENT_OBJECTIVES = {"gci_Jdh": "lci_Jdh", "worst_lci_Jdh": "lci_Jdh", "gti": "lti"}
"""The objectives with an exact gradient, and the per-pose index each is made of."""
DEFAULT_STARTS = 1
MAX_STARTS = 64
MAX_ITER = 30
"""SLSQP iterations a start at most (``maxiter``)."""
FTOL = 1e-9
"""SLSQP's ``ftol`` on its scaled objective (``-log`` of the objective over its first slope)."""
FIRST_STEP = 0.1
"""The length of SLSQP's first step, as a share of the bounds' box."""


def gradient_cost(k: int, poses: int) -> float:
    """Index evaluations one workspace gradient with respect to ``k`` parameters over ``poses``
    required poses counts: ``3 + 0.5 k + poses / 20``, rounded up to a half.

    ``pm_dhj.sensitivities`` over the grid (it closes the loops itself, then differentiates
    pose by pose) timed against the plain evaluation of the same grid on the same URDF, as
    ``benchmarks/bench_sensitivity.py`` times one pose (1.4 there, k = 1): on the 2PUS-2PRS
    (shared 2-core machine) 2.5 to 3.5 for k = 1 over 9 poses, 4.0 to 4.2 for k = 3, 3.3 over
    25 poses and 9.8 over 169 (the plain evaluation is batched over the poses, the derivatives
    are not). The count is above every measured cost; ``benchmarks/bench_optimize.py``
    measures it again on its grid.
    """
    return float(np.ceil(2 * (3.0 + 0.5 * k + poses / 20)) / 2)


@dataclass
class GradientResult(OptimizationResult):
    """An :class:`OptimizationResult` with, per unit, the index evaluations counted (designs +
    gradients x :func:`gradient_cost`), the gradients taken and each start's outcome."""

    index_evaluations: dict[str, float] = field(default_factory=dict)
    gradient_evaluations: dict[str, int] = field(default_factory=dict)
    starts: dict[str, list[dict[str, object]]] = field(default_factory=dict)


def check_gradient_problem(problem: DesignProblem) -> DesignProblem:
    """``problem`` checked (:func:`check_problem`) and with an exact gradient: a bundled
    mechanism whose own parameters are differentiated, an objective of
    :data:`GRADIENT_OBJECTIVES`; else an :class:`~pm_dhj.core.errors.InputError` naming it."""
    check_problem(problem)
    if problem.objective not in GRADIENT_OBJECTIVES:
        raise InputError(
            f"objective={problem.objective!r}: no exact gradient; method='gradient' maximizes "
            f"{', '.join(GRADIENT_OBJECTIVES)}",
            param="objective",
        )
    own = MECHANISM_PARAMETERS.get(problem.mechanism, ())
    for name in problem.names:
        if name not in own:
            where = ", ".join(own) if own else "none"
            raise InputError(
                f"bounds=: {name}: no exact derivative with respect to it on "
                f"{problem.mechanism} (differentiated: {where})",
                param="bounds",
            )
    return problem


def check_starts(starts: int) -> int:
    """``starts`` is a whole number from 1 to :data:`MAX_STARTS`; returns it."""
    if isinstance(starts, bool) or not isinstance(starts, (int, np.integer)) or not (
        1 <= starts <= MAX_STARTS
    ):
        raise InputError(
            f"starts={starts!r}: give a whole number of starts from 1 to {MAX_STARTS}",
            param="starts",
        )
    return int(starts)


def start_points(problem: DesignProblem, starts: int, seed: int) -> NDArray[np.float64]:
    """``starts`` designs (S, P) in SI: a Latin hypercube in the bounds drawn with ``seed``
    (each parameter's range cut into ``starts`` equal strata, one design in each, the strata
    of the parameters paired at random)."""
    rng = np.random.default_rng(seed)
    k = len(problem.names)
    strata = np.array([rng.permutation(starts) for _ in range(k)]).T
    unit = (strata + rng.random((starts, k))) / starts
    low, high = _bounds(problem)
    return np.asarray(low + unit * (high - low), dtype=float)


def _bounds(problem: DesignProblem) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    low = np.array([problem.bounds[n][0] for n in problem.names], dtype=float)
    high = np.array([problem.bounds[n][1] for n in problem.names], dtype=float)
    return low, high


class _Spent(Exception):
    """The budget of index evaluations is used up."""


class _NoGradient(Exception):
    """The objective has no derivative at the design (a kink): the start stops there."""


@dataclass
class _Design:
    """One evaluated design: its history entry, the ``ok`` poses (limits applied), the engine."""

    entry: Entry
    ok: NDArray[np.bool_]
    engine: Optional[Engine]
    gradient: Optional[NDArray[np.float64]] = None


class _Search:
    """The designs of one unit, evaluated once each, with their counts (module docstring)."""

    def __init__(
        self,
        problem: DesignProblem,
        unit: str,
        folder: str,
        budget: int,
        bar: tqdm,
        on_design: Optional[OnDesign],
    ) -> None:
        self.problem, self.unit, self.folder, self.budget = problem, unit, folder, budget
        self.bar, self.on_design = bar, on_design
        self.scale = length_scale(unit)
        self.poses = scale_poses(as_grid(problem.grid).poses().reshape(-1, 6), self.scale)
        self.history: list[Entry] = []
        self.cost = gradient_cost(len(problem.names), len(self.poses))
        self.evaluations = 0.0
        self.gradients = 0
        self._seen: dict[tuple[float, ...], _Design] = {}

    def _spend(self, amount: float) -> None:
        if self.evaluations + amount > self.budget + 1e-9:
            raise _Spent
        self.evaluations += amount

    def design(self, x: NDArray[np.float64]) -> _Design:
        """The design ``x`` (SI), evaluated over the required workspace (once)."""
        key = tuple(float(v) for v in x)
        if key in self._seen:
            return self._seen[key]
        self._spend(1.0)
        problem = self.problem
        params = dict(zip(problem.names, key))
        ok = np.zeros(len(self.poses), dtype=bool)
        engine: Optional[Engine] = None
        try:
            engine = design_engine(problem, params, self.unit, self.folder)
            ev = evaluate(engine, self.poses, problem.selection, limits=problem.limits)
        except PmDhjError as exc:
            entry: Entry = (params, 0.0, f"invalid: {exc}", dict.fromkeys(OBJECTIVES, 0.0))
        else:
            ok = np.asarray(ev.status == "ok")
            scores = design_scores(ev, engine.actuated_lengths, self.scale)
            if scores["feasible"] < problem.min_feasible - 1e-12:
                status = (
                    f"infeasible: {scores['feasible']:.4g} of the required workspace is "
                    f"feasible (the constraint asks {problem.min_feasible:g})"
                )
                entry = (params, -np.inf, status, scores)
            else:
                entry = (params, scores[problem.objective], "ok", scores)
        found = _Design(entry, ok, engine if problem.engine == "generic" else None)
        self._seen[key] = found
        self.history.append(entry)
        if self.on_design is not None:
            self.on_design(self.unit, len(self.history) - 1, *entry)
        self.bar.update(1)
        return found

    def gradient(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """The objective's exact gradient (SI: per m) at the design ``x``."""
        found = self.design(x)
        if found.gradient is not None:
            return found.gradient
        k = len(self.problem.names)
        if found.entry[2] != "ok":
            found.gradient = np.zeros(k)  # a rejected design: no step from it
            return found.gradient
        self._spend(self.cost)
        self.gradients += 1
        problem = self.problem
        engine = found.engine
        index = GRADIENT_OBJECTIVES[problem.objective]
        try:
            if engine is None:  # the closed forms have no design derivatives: the URDF's
                generic = replace(problem, engine="generic")
                engine = design_engine(generic, found.entry[0], self.unit, self.folder)
            records = sensitivities(engine, self.poses, problem.names, indices=(index,),
                                    selection=problem.selection)
        except PmDhjError as exc:
            raise _NoGradient(f"no gradient of {problem.objective} here ({exc})") from None
        found.gradient = self.scale * _objective_gradient(problem.objective, records, found.ok)
        return found.gradient


def _objective_gradient(
    objective: str, records: Sequence[Sensitivity], ok: NDArray[np.bool_]
) -> NDArray[np.float64]:
    """The gradient (per model unit) of ``objective`` over the records of every required pose;
    ``ok`` the poses that count (limits applied). Raises :class:`_NoGradient` at a kink."""
    index = GRADIENT_OBJECTIVES[objective]
    n = len(records)
    k = len(records[0].wrt) if n else 0
    use = [r for r, good in zip(records, ok) if good and r.status == "ok"]
    values = np.array([r.values[index] for r in use], dtype=float)
    grads = np.array([r.gradient[index] for r in use], dtype=float).reshape(-1, k)
    if objective == "worst_lci_Jdh":
        if len(use) < n or not use:
            return np.zeros(k)  # a pose counts 0: the minimum is flat there
        out = grads[int(np.argmin(values))]
    else:
        out = grads[np.isfinite(values)].sum(axis=0) / max(n, 1)
    if not np.all(np.isfinite(out)):
        why = next((r.reasons.get(index, "") for r in use
                    if not np.all(np.isfinite(r.gradient[index]))), "")
        raise _NoGradient(f"no derivative of {objective} here ({why})")
    return np.asarray(out, dtype=float)


def objective_gradient(
    problem: DesignProblem, params: dict[str, float], unit: str = "m"
) -> tuple[float, NDArray[np.float64]]:
    """The objective of the design ``params`` (SI) of ``problem`` in ``unit`` and its exact
    gradient per SI unit (per m of each length), as :func:`gradient_design` steps on them.

    Raises
    ------
    InputError
        A problem without exact gradient (:func:`check_gradient_problem`).
    ModelError
        The gradient is undefined there (a kink), or the design cannot be differentiated.
    """
    check_gradient_problem(problem)
    x = np.array([float(params[n]) for n in problem.names])
    with tempfile.TemporaryDirectory(prefix="pm_dhj-gradient-") as folder:
        bar = progress_bar(total=1, disable=True)
        search = _Search(problem, parse_units(unit)[0], folder, 10**9, bar, None)
        value = float(search.design(x).entry[1])
        try:
            return value, search.gradient(x).copy()
        except _NoGradient as exc:
            raise ModelError(f"{problem.mechanism}: {exc}") from None


def gradient_design(
    problem: DesignProblem,
    units: Sequence[str] = ("m", "mm"),
    budget: int = 200,
    seed: int = 0,
    starts: int = DEFAULT_STARTS,
    maxiter: int = MAX_ITER,
    progress: bool = True,
    on_design: Optional[OnDesign] = None,
) -> GradientResult:
    """SLSQP with exact gradients of ``problem`` in every unit (module docstring).

    Parameters
    ----------
    problem : DesignProblem
        Its objective one of :data:`GRADIENT_OBJECTIVES`, its bounds the mechanism's own
        differentiated parameters (the 2PUS-2PRS's ``ra``, ``rb``, ``l``).
    units : sequence of str
        Every unit runs the same starts.
    budget : int
        Index evaluations a unit at most (designs + gradients x :func:`gradient_cost`).
    seed : int
        Seeds the Latin hypercube of the starts (the run is deterministic).
    starts : int
        Starting designs (1 to :data:`MAX_STARTS`).
    maxiter : int
        SLSQP iterations a start at most (1 to 1000).
    progress : bool
        A progress bar of the designs evaluated.
    on_design : OnDesign, optional
        Told of every design as soon as it is evaluated.

    Returns
    -------
    GradientResult
        ``best[unit]``: the best feasible design evaluated; ``index_evaluations[unit]``,
        ``gradient_evaluations[unit]`` and ``starts[unit]`` (each start's design, end, SLSQP
        iterations and message).
    """
    problem, units = check_gradient_problem(problem), parse_units(units)
    budget, seed, starts = check_budget(budget), check_seed(seed), check_starts(starts)
    if isinstance(maxiter, bool) or not isinstance(maxiter, (int, np.integer)) or not (
        1 <= maxiter <= 1000
    ):
        raise InputError(f"maxiter={maxiter!r}: give 1 to 1000 iterations", param="maxiter")
    first = start_points(problem, starts, seed)
    if not np.all(np.isfinite(first)):
        raise InputError(f"bounds=: the starts are not finite ({first.tolist()})", param="bounds")
    result = GradientResult(problem, units)
    with tempfile.TemporaryDirectory(prefix="pm_dhj-gradient-") as folder:
        for unit in units:
            with progress_bar(total=budget, desc=f"gradient [{unit}]", unit="design",
                              disable=not progress, leave=False) as bar:
                search = _Search(problem, unit, folder, budget, bar, on_design)
                result.starts[unit] = [_run_start(search, x0, int(maxiter)) for x0 in first]
            result.history[unit] = search.history
            result.index_evaluations[unit] = search.evaluations
            result.gradient_evaluations[unit] = search.gradients
            result.best[unit] = _best(search.history)
    return result


def _run_start(search: _Search, x0: NDArray[np.float64], maxiter: int) -> dict[str, object]:
    """One SLSQP search from ``x0`` (SI) in coordinates scaled to [0, 1] over the bounds."""
    from scipy.optimize import minimize  # heavy (0.4 s): only when it runs

    low, high = _bounds(search.problem)
    span = high - low
    outcome: dict[str, object] = {"start": dict(zip(search.problem.names, x0.tolist()))}

    def design_at(u: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.clip(low + np.asarray(u, dtype=float) * span, low, high)

    try:
        start = search.design(x0)
        reference = start.entry[1]
        if start.entry[2] != "ok" or not np.isfinite(reference):
            outcome["message"] = f"not searched: the start is {start.entry[2]}"
            return outcome
        if reference <= 0.0:
            outcome["message"] = "not searched: the start scores 0 (the objective is flat there)"
            return outcome
        # SLSQP minimizes -log(objective) (the same optimum; GCI falls like 1/l^2 on the
        # long-rod side, convex, where its log is concave), scaled so that its first step (its
        # Hessian starts as I) moves FIRST_STEP of the bounds' box
        slope = float(np.linalg.norm(search.gradient(x0) * span)) / float(reference)
        ref = max(slope / FIRST_STEP, 1e-12)

        def fun(u: NDArray[np.float64]) -> float:
            value = search.design(design_at(u)).entry[1]
            if not (np.isfinite(value) and value > 0.0):
                return PENALTY
            return -float(np.log(value)) / ref

        def jac(u: NDArray[np.float64]) -> NDArray[np.float64]:
            x = design_at(u)
            value = float(search.design(x).entry[1])
            if not (np.isfinite(value) and value > 0.0):
                return np.zeros(len(span))
            return -search.gradient(x) * span / (value * ref)

        found = minimize(fun, (x0 - low) / span, jac=jac, method="SLSQP",
                         bounds=[(0.0, 1.0)] * len(span),
                         options={"maxiter": maxiter, "ftol": FTOL})
        outcome.update(end=dict(zip(search.problem.names, design_at(found.x).tolist())),
                       iterations=int(found.nit), message=str(found.message))
    except _Spent:
        outcome["message"] = "stopped: the budget of index evaluations is used up"
    except _NoGradient as exc:
        outcome["message"] = f"stopped: {exc}"
    return outcome


def _best(history: list[Entry]) -> Best:
    """The best feasible design of ``history`` (else the best of all)."""
    good = [h for h in history if h[2] == "ok" and np.isfinite(h[1])] or history
    k = int(np.argmax([h[1] for h in good]))
    return {"params": good[k][0], "objective": float(good[k][1]), "evaluations": len(history)}


def optimize(
    problem: DesignProblem,
    method: str = "de",
    **options: Union[int, float, bool, str, Sequence[str], object],
) -> OptimizationResult:
    """The design optimization of ``problem`` by ``method``: ``"de"``
    (:func:`~pm_dhj.study.optimize.drivers.optimize_design`), ``"minimize"`` (Powell,
    :func:`~pm_dhj.study.optimize.drivers.minimize_design`) or ``"gradient"``
    (:func:`gradient_design`); ``options`` are that driver's keywords."""
    drivers = {"de": optimize_design, "minimize": minimize_design, "gradient": gradient_design}
    if method not in drivers:
        raise InputError(f"method={method!r}: use one of {', '.join(drivers)}", param="method")
    driver = drivers[method]
    return driver(problem, **options)  # type: ignore[operator]


__all__ = [
    "DEFAULT_STARTS",
    "GRADIENT_OBJECTIVES",
    "MAX_ITER",
    "MAX_STARTS",
    "GradientResult",
    "check_gradient_problem",
    "check_starts",
    "gradient_cost",
    "gradient_design",
    "objective_gradient",
    "optimize",
    "start_points",
]
