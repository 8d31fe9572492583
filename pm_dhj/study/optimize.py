"""Study stage, design optimization: architecture parameters by SciPy's differential evolution.

The objective of a design is an index over a *required* workspace (a grid of poses): the GCI,
the mean LCI over **all** its poses, a pose that is unreachable or singular counting 0, so a
design cannot score by reaching less. ``gci_Jdh`` uses ``cond(J_dh)`` (unit-free: the optimum is
the same design in m and in mm); ``gci_G`` the conventional ``cond(G)`` (it moves with the unit,
which is the artefact the project exists to show).

Designs are evaluated a generation at a time (``vectorized`` DE with deferred updating), in
this process or on a Dask cluster; the numbers are the same either way, for the same seed.
"""

from __future__ import annotations

import contextlib
import logging
import tempfile
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Callable, Iterator, Optional, Sequence, Union

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.conventions import scale_poses
from pm_dhj.core.errors import InputError, PmDhjError
from pm_dhj.core.processes import worker_pool
from pm_dhj.core.progress import progress_bar
from pm_dhj.core.units import length_scale, parse_units
from pm_dhj.core.validate import MAX_POSES, MAX_SI, check_count
from pm_dhj.dhj.evaluate import evaluate
from pm_dhj.study.families import design_family
from pm_dhj.study.grid import as_grid

if TYPE_CHECKING:  # annotations only
    from tqdm.std import tqdm

    from pm_dhj.dhj.evaluate import Evaluation
    from pm_dhj.engines.protocol import Engine
    from pm_dhj.reports.optimize_report import DesignLog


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


@dataclass(frozen=True)
class DesignProblem:
    """What to optimize: ``bounds`` name -> (low, high) in SI over the mechanism's geometry."""

    mechanism: str
    bounds: dict
    grid: object
    objective: str = "gci_Jdh"
    selection: Optional[str] = None
    engine: str = "analytic"
    limits: bool = False
    min_feasible: float = 0.0
    """Constraint: a design whose ``feasible`` share of the required workspace is below it is
    ``infeasible`` and scores -inf (1: the whole required workspace must be feasible)."""
    """Poses outside the limits count 0: the actuator strokes on the closed forms, every
    ``<limit>`` and ``<pm:cone>`` of the design's URDF on the generic engine."""

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.bounds)


@dataclass
class OptimizationResult:
    """Per unit: the best design (SI), its objective, and every evaluated design in order."""

    problem: DesignProblem
    units: tuple
    best: dict = field(default_factory=dict)
    history: dict = field(default_factory=dict)


def check_problem(problem: Any) -> DesignProblem:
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


def design_scores(
    ev: Evaluation, lengths: Optional[tuple[bool, ...]] = None, scale: Any = 1.0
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


def stroke_used(q: NDArray[Any], lengths: Any, scale: Any) -> float:
    """The largest actuator stroke (max - min of ``q`` (k, n_a), model unit) in SI: lengths
    (``lengths`` per actuator) divided by ``scale``; inf where ``q`` is empty."""
    if not len(q):
        return np.inf
    span = q.max(axis=0) - q.min(axis=0)
    if lengths is not None:
        span = np.where(np.asarray(lengths, bool), span / scale, span)
    return float(span.max())


def design_engine(problem: Any, params: dict[str, float], unit: str, folder: str) -> Engine:
    """The engine of one design (SI parameters) in ``unit``: the closed form, or the URDF the
    generator (or the user's xacro) gives for it, loaded (:mod:`pm_dhj.study.families`)."""
    return design_family(problem.mechanism).engine(params, unit, problem.engine, folder)


def evaluate_design(
    problem: Any, values: Any, unit: str, folder: str
) -> tuple[float, str, dict[str, float]]:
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
    problem: Any, designs: NDArray[Any], unit: str
) -> list[tuple[float, str, dict[str, float]]]:
    """Objectives and statuses of designs (S, P): the unit of work of a Dask task."""
    with tempfile.TemporaryDirectory(prefix="pm_dhj-design-") as folder:
        return [evaluate_design(problem, d, unit, folder) for d in designs]


def _generation_evaluator(problem, unit, client, chunks, pool=None):
    """``designs (S, P) -> [(objective, status, scores)]``: in this process, on a local process
    pool (``pool``, ``chunks`` parts) or on a Dask cluster (``client``)."""
    if pool is not None:

        def on_pool(designs):
            parts = [p for p in np.array_split(designs, chunks) if len(p)]
            jobs = [(problem, part, unit) for part in parts]
            return [item for part in pool.starmap(evaluate_chunk, jobs) for item in part]

        return on_pool
    if client is None:
        return lambda designs: evaluate_chunk(problem, designs, unit)

    def on_cluster(designs):
        parts = [p for p in np.array_split(designs, chunks) if len(p)]
        futures = client.map(
            evaluate_chunk, [problem] * len(parts), parts, [unit] * len(parts), pure=False
        )
        return [item for part in client.gather(futures) for item in part]

    return on_cluster


def evaluate_generation(
    problem: Any,
    designs: NDArray[Any],
    run: Callable,
    history: list[Union[tuple[dict[str, float], float, str, dict[str, float]], Any]],
    bar: tqdm,
    on_design: Optional[DesignLog] = None,
    unit: Optional[str] = None,
) -> list[tuple[float, str, dict[str, float]]]:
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


def population_plan(budget: int, n_params: int) -> tuple[int, ...]:
    """DE population size multiplier and generations that fit ``budget`` evaluations."""
    size = int(np.clip(budget // 4, 5, 15 * n_params))
    popsize = max(1, size // n_params)
    generations = max(0, budget // (popsize * n_params) - 1)
    return popsize, generations


def optimize_design(
    problem: Any,
    units: Sequence[str] = ("m", "mm"),
    budget: int = 200,
    seed: int = 0,
    client: Any = None,
    chunks: int = 2,
    progress: bool = True,
    on_design: Optional[DesignLog] = None,
    jobs: int = 1,
) -> OptimizationResult:
    """Differential evolution of ``problem`` in every unit (the same seed in each).

    ``jobs`` > 1 shares every generation among that many local worker processes (they die
    with this one); ``client`` (Dask) instead sends it to a cluster. Either gives the numbers
    of the in-process run: the designs of a generation are fixed before it is evaluated.

    ``on_design(unit, k, params, objective, status, scores)`` is called for every design as
    soon as it is evaluated (``scores``: every objective of :data:`OBJECTIVES`), so that
    an interrupted run keeps them. Returns an :class:`OptimizationResult`.
    """
    problem, units = check_problem(problem), parse_units(units)
    check_budget(budget)
    check_seed(seed)
    result = OptimizationResult(problem, units)
    plan = population_plan(int(budget), len(problem.names))
    with local_pool(jobs, client) as pool:
        for unit in units:
            run = _generation_evaluator(problem, unit, client, jobs if pool else chunks, pool)
            with progress_bar(
                total=int(budget),
                desc=f"optimize [{unit}]",
                unit="design",
                disable=not progress,
                leave=False,
            ) as bar:
                result.best[unit] = _evolve(problem, unit, result, plan, seed, run, bar, on_design)
    return result


@contextlib.contextmanager
def local_pool(jobs: int, client: Any = None) -> Iterator[Any]:
    """A pool of ``jobs`` worker processes that die with this one (None for 1 job or Dask)."""
    if client is not None or jobs <= 1:
        yield None
        return
    with worker_pool(jobs) as pool:
        yield pool


def _evolve(problem, unit, result, plan, seed, run, bar, on_design):
    """One unit's SciPy differential evolution (vectorized, deferred updating): its best."""
    from scipy.optimize import differential_evolution  # heavy (0.4 s): only when it runs

    popsize, generations = plan
    result.history[unit] = []

    def objective(x):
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


PENALTY = 1e3
"""What a local search minimizes for a design that scores -inf (infeasible, no stroke)."""


class _Spent(Exception):
    """The budget of a local search is used up."""


def minimize_design(
    problem: Any,
    units: Sequence[str] = ("m", "mm"),
    budget: int = 200,
    seed: int = 0,
    progress: bool = True,
    on_design: Any = None,
) -> Any:
    """SciPy's bounded ``minimize`` (Powell, derivative-free: the indices are not smooth where a
    pose turns singular or unreachable) of ``problem`` in every unit, from the centre of the
    bounds (``seed`` is not used: the search is deterministic), at most ``budget`` designs a
    unit. Returns an :class:`OptimizationResult` like :func:`optimize_design`."""
    problem, units = check_problem(problem), parse_units(units)
    budget = check_budget(budget)
    result = OptimizationResult(problem, units)
    bounds = [problem.bounds[n] for n in problem.names]
    start = np.array([(low + high) / 2 for low, high in bounds])
    for unit in units:
        result.history[unit] = []
        with progress_bar(
            total=budget,
            desc=f"minimize [{unit}]",
            unit="design",
            disable=not progress,
            leave=False,
        ) as bar:
            run = _generation_evaluator(problem, unit, None, 1)
            _local_search(problem, unit, result, run, bar, on_design, start, budget)
        history = result.history[unit]
        k = int(np.argmax([h[1] for h in history]))
        result.best[unit] = {
            "params": history[k][0],
            "objective": float(history[k][1]),
            "evaluations": len(history),
        }
    return result


def _local_search(problem, unit, result, run, bar, on_design, start, budget):
    """Powell within the bounds until it converges or ``budget`` designs are spent."""
    from scipy.optimize import minimize  # heavy (0.4 s): only when it runs

    history = result.history[unit]

    def objective(x):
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


class _DropAllExit(logging.Filter):
    """Drops asyncio's "Task exception was never retrieved ... AllExit" records: the gathers a
    Dask client cancels when it closes on Ctrl-C or SIGTERM, which are no error of the run."""

    def filter(self, record: Any) -> Any:
        exc = record.exc_info[1] if record.exc_info else None
        return type(exc).__name__ != "AllExit"


_ALL_EXIT_FILTER = _DropAllExit()


def dask_client(address: str, workers: Any = 2) -> Any:
    """A Dask client: ``local:N`` starts a LocalCluster of N single-threaded worker processes
    on this machine; anything else is a scheduler address.

    A local cluster listens on 127.0.0.1 over TLS with mutual authentication: its scheduler,
    workers and this client share a key and self-signed certificate made for this run and held
    in memory only (:meth:`distributed.security.Security.temporary`), so another local process
    (another user's, or this user's) can neither connect nor run code in the workers. A
    scheduler at a user-given address is used as it is: that cluster must be trusted, for any
    client of it runs code in its workers.
    """
    import dask  # optional heavy dependency: on demand
    from dask.distributed import Client, LocalCluster
    from distributed.security import Security

    logging.getLogger("asyncio").addFilter(_ALL_EXIT_FILTER)

    if str(address).startswith("local"):
        _, _, count = str(address).partition(":")
        try:
            n = int(count or workers)
        except ValueError:
            raise InputError(
                f"address={address!r}: write local:N, e.g. local:2", param="address"
            ) from None
        if not 1 <= n <= 64:
            raise InputError(f"address={address!r}: N must be from 1 to 64", param="address")
        security = Security.temporary()  # needs `cryptography` (a runtime dependency)
        # The scheduler's HTTP server (plain HTTP, no TLS) serves only /health, on a free
        # loopback port: no worker list, logs or call stacks, and no clash on 8787.
        with dask.config.set({"distributed.scheduler.http.routes": ["distributed.http.health"]}):
            cluster = LocalCluster(
                n_workers=n,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                protocol="tls://",
                security=security,
                scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"},
                dashboard_address=None,
                silence_logs=logging.ERROR,  # a cancelled chunk on Ctrl-C/SIGTERM is no warning
            )
        return Client(cluster, security=security), n
    try:
        client = Client(str(address), timeout="10s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(
            f"address={address!r}: cannot reach the scheduler ({exc})", param="address"
        ) from None
    return client, max(1, len(client.scheduler_info().get("workers", {})))


def close_dask(client: Any) -> None:
    """Close a client from :func:`dask_client`, and the LocalCluster it started (its worker
    processes end with it)."""
    cluster = client.cluster  # None for a client of a remote scheduler
    client.close()
    if cluster is not None:
        cluster.close()


def urdf_check(result: Any) -> Optional[dict[str, dict[str, Union[str, float, bool]]]]:
    """The best design of every unit re-evaluated on the other engine (the closed form's optimum
    through generator -> URDF -> generic engine, or the reverse): its objective on both and
    their relative difference, which must stay within 1e-8 (seed's pipeline, two engines)."""
    problem = result.problem
    if not design_family(problem.mechanism).has_closed_form:
        return None  # a user's xacro: one engine only
    other = "generic" if problem.engine == "analytic" else "analytic"
    twin = replace(problem, engine=other)
    out = {}
    with tempfile.TemporaryDirectory(prefix="pm_dhj-check-") as folder:
        for unit, best in result.best.items():
            if not np.isfinite(best["objective"]):
                continue  # an infeasible optimum: nothing to compare
            values = [best["params"][n] for n in problem.names]
            again = evaluate_design(twin, values, unit, folder)[0]
            rel = abs(again - best["objective"]) / max(abs(best["objective"]), 1e-300)
            out[unit] = {
                "engine": other,
                "objective": again,
                "rel_diff": rel,
                "agrees": bool(rel <= 1e-8),
            }
    return out


def unit_independence(result: Any) -> Any:
    """Whether the best design is the same in the first two units, in numbers."""
    if len(result.units) < 2:
        return None
    a, b = (result.best[u] for u in result.units[:2])
    rel = max(abs(a["params"][n] - b["params"][n]) / abs(a["params"][n]) for n in a["params"])
    return {
        "units": list(result.units[:2]),
        "max_rel_param_diff": rel,
        "objective_rel_diff": abs(a["objective"] - b["objective"])
        / max(abs(a["objective"]), 1e-300),
        "same_design": bool(rel <= 1e-6),
    }
