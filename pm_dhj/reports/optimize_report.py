"""Output stage, optimization report: designs, summary, the optimum's URDF, figures, report.md.

``designs.partial.csv`` is appended to while the optimizer runs (every design as it is
evaluated, flushed), so an interrupted run keeps them; at the end the files below are written
atomically and the partial file goes.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import TYPE_CHECKING, Optional, Sequence, TypedDict, Union, cast

import numpy as np

from pm_dhj.io.atomic import (
    append_line_file,
    atomic_folder,
    check_output_folder,
    exclusive_file,
    output_folder,
)
from pm_dhj.io.jsonable import dumps
from pm_dhj.reports.figures import subplots
from pm_dhj.study.families import design_family
from pm_dhj.study.grid import as_grid
from pm_dhj.study.optimize import (
    OBJECTIVES,
    OptimizationResult,
    unit_independence,
    urdf_check,
)
from pm_dhj.study.optimize.checks import EngineCheck, UnitIndependence
from pm_dhj.study.optimize.problem import Best
from pm_dhj.study.pareto import FrontDesign, ParetoResult

if TYPE_CHECKING:  # annotations only
    from pm_dhj.core.annotations import PathLike

PARTIAL = "designs.partial.csv"
FILES = ("designs.csv", "design_summary.json", "best.urdf", "convergence.png", "report.md")


class WorkspaceVerdict(TypedDict):
    """Per unit of :func:`workspace_verdict`."""

    best_share: float
    best_feasible: float
    min_reach: float
    verdict: str


class _OptimizeSummary(TypedDict):
    mechanism: str
    engine: str
    objective: str
    objective_means: str
    parameters: dict[str, list[float]]
    n_poses: int
    best: dict[str, Best]
    unit_independence: Optional[UnitIndependence]
    engine_check: Optional[dict[str, EngineCheck]]
    workspace: dict[str, WorkspaceVerdict]
    index_evaluations: dict[str, float]
    """Per unit: designs evaluated over the workspace (1 each) plus gradients times their
    cost in evaluations (method gradient)."""
    gradient_evaluations: dict[str, int]


class OptimizeSummary(_OptimizeSummary, total=False):
    """What :func:`summarize` returns (``design_summary.json``), then the keys of ``extra``
    (the run's facts) and, once written, ``files``."""

    files: list[str]


class ParetoSummary(TypedDict):
    """What :func:`write_pareto_outputs` returns (``design_summary.json``); the keys of
    ``extra`` (the run's facts) come before ``files``."""

    mechanism: str
    engine: str
    objectives: list[str]
    objectives_mean: dict[str, str]
    parameters: dict[str, list[float]]
    n_poses: int
    pareto: dict[str, list[FrontDesign]]
    evaluations: dict[str, int]
    files: list[str]


class DesignLog:
    """Appends every evaluated design to this run's own partial file in ``out`` as it
    completes: ``designs.partial.csv``, or ``designs.partial-2.csv`` ... when an earlier
    (interrupted or concurrent) run's file is there, which is never truncated. It is the
    ``on_design`` of :func:`pm_dhj.study.optimize.optimize_design` (an
    :class:`~pm_dhj.study.optimize.OnDesign`)."""

    def __init__(self, out: PathLike, names: Sequence[str]) -> None:
        out = check_output_folder(out, keep=True)
        self.names = tuple(names)
        with exclusive_file(out, PARTIAL) as fh:
            csv.writer(fh).writerow(design_header(self.names))
            self.path = Path(fh.name)

    def __call__(
        self,
        unit: str,
        k: int,
        params: dict[str, float],
        objective: float,
        status: str,
        scores: dict[str, float],
    ) -> None:
        """Append the design ``k`` of ``unit`` as one row of ``designs.csv``'s columns."""
        with append_line_file(self.path) as fh:
            csv.writer(fh).writerow(
                design_row(self.names, unit, k, params, objective, status, scores)
            )

    def remove(self) -> None:
        """Remove this run's partial file (its designs are in ``designs.csv`` now)."""
        self.path.unlink(missing_ok=True)


def design_header(names: Sequence[str]) -> list[str]:
    """Columns of ``designs.csv``: parameters (SI), the optimized objective, every objective."""
    return ["unit", "evaluation", *(f"{n}_m" for n in names), "objective", "status", *OBJECTIVES]


def design_row(
    names: Sequence[str],
    unit: str,
    k: int,
    params: dict[str, float],
    objective: float,
    status: str,
    scores: dict[str, float],
) -> list[Union[str, int]]:
    """One row of ``designs.csv`` (:func:`design_header`): numbers as ``repr`` (round trip)."""
    head: list[Union[str, int]] = [unit, k, *(repr(params[n]) for n in names)]
    return head + [repr(float(objective)), status] + [
        repr(float(scores[name])) for name in OBJECTIVES
    ]


def summarize(
    result: OptimizationResult, extra: Optional[dict[str, object]] = None
) -> OptimizeSummary:
    """The numbers of ``design_summary.json``: the best design per unit (SI) and whether the
    unit changed it."""
    problem = result.problem
    summary: OptimizeSummary = {
        "mechanism": problem.mechanism,
        "engine": problem.engine,
        "objective": problem.objective,
        "objective_means": OBJECTIVES[problem.objective],
        "parameters": {n: list(b) for n, b in problem.bounds.items()},
        "n_poses": as_grid(problem.grid).size,
        "best": result.best,
        "unit_independence": unit_independence(result),
        "engine_check": urdf_check(result),
        "workspace": workspace_verdict(result),
        # designs evaluated + gradients x their cost (method gradient), else the designs
        "index_evaluations": getattr(result, "index_evaluations", None)
        or {u: float(len(h)) for u, h in result.history.items()},
        "gradient_evaluations": getattr(result, "gradient_evaluations", None)
        or dict.fromkeys(result.history, 0),
    }
    # the run's facts after the numbers (keys of their own: the summary's keys stay as typed)
    return cast(OptimizeSummary, {**summary, **(extra or {})})


def workspace_verdict(
    result: Union[OptimizationResult, ParetoResult],
) -> dict[str, WorkspaceVerdict]:
    """Per unit: the best ``share`` and ``feasible`` share any design reached, the constraint,
    and a sentence where no design reaches the required workspace or meets the constraint."""
    out: dict[str, WorkspaceVerdict] = {}
    need = result.problem.min_feasible
    for unit, history in result.history.items():
        share = max((h[3].get("share", 0.0) for h in history), default=0.0)
        feasible = max((h[3].get("feasible", 0.0) for h in history), default=0.0)
        verdict = "ok"
        if feasible <= 0.0:
            verdict = "no design of the bounds reaches any required pose within the limits"
        elif feasible < need - 1e-12:
            verdict = (
                f"no design meets min_reach {need:g}; the best feasible share found is "
                f"{feasible:.4g}"
            )
        out[unit] = {
            "best_share": share,
            "best_feasible": feasible,
            "min_reach": need,
            "verdict": verdict,
        }
    return out


def write_outputs(
    result: OptimizationResult,
    out: PathLike,
    extra: Optional[dict[str, object]] = None,
    log: Optional[DesignLog] = None,
) -> OptimizeSummary:
    """Write the optimization's files into ``out`` atomically, then remove the partial file of
    ``log`` (the run's :class:`DesignLog`, if any). Returns the summary."""
    out = output_folder(out)
    with atomic_folder(out, prefix=".optimize-") as tmp:
        _write_designs(result, tmp / "designs.csv")
        summary = summarize(result, extra)
        summary["files"] = list(FILES)
        (tmp / "design_summary.json").write_text(dumps(summary))
        first = result.best[result.units[0]]["params"]
        (tmp / "best.urdf").write_text(design_family(result.problem.mechanism).urdf_text(first))
        _plot_convergence(result, tmp / "convergence.png")
        (tmp / "report.md").write_text(report_markdown(summary))
    if log is not None:
        log.remove()
    return summary


def _write_designs(result, path):
    names = result.problem.names
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(design_header(names))
        for unit, history in result.history.items():
            for k, entry in enumerate(history):
                writer.writerow(design_row(names, unit, k, *entry))


def _plot_convergence(result, path):
    fig, ax = subplots(figsize=(6.4, 4.2), dpi=100)
    for unit, history in result.history.items():
        scores = np.array([entry[1] for entry in history])
        ax.plot(np.maximum.accumulate(scores), label=f"best so far, lengths in {unit}")
        ax.scatter(np.arange(len(scores)), scores, s=4, alpha=0.4)
    ax.set_xlabel("design evaluated")
    ax.set_ylabel(result.problem.objective)
    ax.set_title(f"{Path(result.problem.mechanism).name}: {result.problem.objective} by design")
    ax.legend(fontsize=8)
    fig.savefig(path)


def report_markdown(summary: OptimizeSummary) -> str:
    """``report.md`` of a summary of :func:`summarize`."""
    lines = [
        f"# Design optimization of {summary['mechanism']} ({summary['engine']} engine)",
        "",
        f"Objective `{summary['objective']}`: {summary['objective_means']}; a pose that is "
        "unreachable or singular counts 0. Bounds (m): "
        + ", ".join(f"{n} {lo:g}..{hi:g}" for n, (lo, hi) in summary["parameters"].items())
        + f"; {summary['n_poses']} required poses.",
        "",
        "| unit | best design (m) | objective | evaluations |",
        "|---|---|---|---|",
    ]
    for unit, best in summary["best"].items():
        design = ", ".join(f"{n}={v:.6g}" for n, v in best["params"].items())
        lines.append(f"| {unit} | {design} | {best['objective']:.6g} | {best['evaluations']} |")
    counts = summary.get("index_evaluations") or {}
    if counts:
        lines += ["", "Index evaluations (a design over the workspace = 1, a gradient = its cost): "
                  + ", ".join(f"{u} {n:g} ({summary['gradient_evaluations'][u]} gradients)"
                              for u, n in counts.items()) + "."]
    ui = summary.get("unit_independence")
    if ui:
        lines += [
            "",
            f"Same design in {ui['units'][0]} and {ui['units'][1]}: **{ui['same_design']}** "
            f"(largest relative parameter difference {ui['max_rel_param_diff']:.3g}).",
        ]
    for unit, verdict in (summary.get("workspace") or {}).items():
        if verdict["verdict"] != "ok":
            lines += ["", f"[{unit}] **{verdict['verdict']}**."]
    for unit, check in (summary.get("engine_check") or {}).items():
        lines += [
            "",
            f"[{unit}] the optimum re-evaluated on the {check['engine']} engine: "
            f"{check['objective']:.10g} (relative difference {check['rel_diff']:.2g}; agrees "
            f"within 1e-8: **{check['agrees']}**).",
        ]
    lines += ["", "![convergence](convergence.png)", ""]
    return "\n".join(lines)


PARETO_FILES = (
    "designs.csv",
    "pareto.csv",
    "design_summary.json",
    "best.urdf",
    "pareto.png",
    "report.md",
)


def write_pareto_outputs(
    result: ParetoResult,
    out: PathLike,
    extra: Optional[dict[str, object]] = None,
    log: Optional[DesignLog] = None,
) -> ParetoSummary:
    """The files of an NSGA-II run, atomically: every design, the front per unit
    (``pareto.csv``), the summary (``pareto.<unit>``), the front design best in the first
    objective as ``best.urdf``, the front plot and the report. Returns the summary."""
    out = output_folder(out)
    problem = result.problem
    # the keys of extra are the run's facts, their own (not those of ParetoSummary)
    summary = cast(
        ParetoSummary,
        {
            "mechanism": problem.mechanism,
            "engine": problem.engine,
            "objectives": list(result.objectives),
            "objectives_mean": {o: OBJECTIVES[o] for o in result.objectives},
            "parameters": {n: list(b) for n, b in problem.bounds.items()},
            "n_poses": as_grid(problem.grid).size,
            "pareto": result.front,
            "evaluations": {u: len(h) for u, h in result.history.items()},
            **(extra or {}),
            "files": list(PARETO_FILES),
        },
    )
    with atomic_folder(out, prefix=".optimize-") as tmp:
        _write_designs(result, tmp / "designs.csv")
        _write_pareto(result, tmp / "pareto.csv")
        (tmp / "design_summary.json").write_text(dumps(summary))
        first = result.front[result.units[0]][0]["params"]
        (tmp / "best.urdf").write_text(design_family(problem.mechanism).urdf_text(first))
        _plot_pareto(result, tmp / "pareto.png")
        (tmp / "report.md").write_text(_pareto_markdown(summary))
    if log is not None:
        log.remove()
    return summary


def _write_pareto(result, path):
    names = result.problem.names
    with open(path, "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["unit", "rank", *(f"{n}_m" for n in names), *result.objectives])
        for unit, front in result.front.items():
            for k, item in enumerate(front):
                writer.writerow(
                    [unit, k, *(repr(item["params"][n]) for n in names)]
                    + [repr(item["scores"][o]) for o in result.objectives]
                )


def _plot_pareto(result, path):
    """Every design (small) and the front (large) in the plane of the first two objectives."""
    a, b = result.objectives[:2]
    fig, ax = subplots(figsize=(6.4, 4.6), dpi=100)
    for unit, history in result.history.items():
        ax.scatter([h[3][a] for h in history], [h[3][b] for h in history], s=5, alpha=0.35)
        front = result.front[unit]
        ax.plot(
            [f["scores"][a] for f in front],
            [f["scores"][b] for f in front],
            "o-",
            label=f"Pareto front, lengths in {unit}",
        )
    ax.set_xlabel(a)
    ax.set_ylabel(b)
    ax.set_title(f"{result.problem.mechanism}: NSGA-II, {a} vs {b}")
    ax.legend(fontsize=8)
    fig.savefig(path)


def _pareto_markdown(summary):
    objectives = summary["objectives"]
    lines = [
        f"# Pareto front of {summary['mechanism']} ({summary['engine']} engine)",
        "",
        "Objectives (all maximized; a pose that is not ok counts 0): "
        + "; ".join(f"`{o}`: {summary['objectives_mean'][o]}" for o in objectives),
        "",
        "| unit | design (m) | " + " | ".join(objectives) + " |",
        "|---|---|" + "---|" * len(objectives),
    ]
    for unit, front in summary["pareto"].items():
        for item in front:
            design = ", ".join(f"{n}={v:.6g}" for n, v in item["params"].items())
            scores = " | ".join(f"{item['scores'][o]:.6g}" for o in objectives)
            lines.append(f"| {unit} | {design} | {scores} |")
    lines += ["", "![Pareto front](pareto.png)", ""]
    return "\n".join(lines)


__all__ = [
    "DesignLog",
    "FILES",
    "PARETO_FILES",
    "summarize",
    "write_outputs",
    "write_pareto_outputs",
]
