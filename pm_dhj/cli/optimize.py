"""CLI, ``pm-dhj optimize``: architecture parameters by a grid study or differential evolution."""

from __future__ import annotations

import argparse
import os
from typing import Mapping, Optional, Sequence, cast

import numpy as np
from numpy.typing import NDArray

from pm_dhj.cli.options import (
    add_grid_options,
    add_progress_option,
    add_selection_option,
    add_units_option,
    grid_from_args,
)
from pm_dhj.core.errors import InputError
from pm_dhj.core.units import parse_quantity, parse_range, parse_units
from pm_dhj.io.atomic import check_output_folder
from pm_dhj.model.registry import MECHANISMS, mechanism
from pm_dhj.reports.design_report import write_outputs
from pm_dhj.reports.optimize_report import DesignLog, write_pareto_outputs
from pm_dhj.reports.optimize_report import write_outputs as write_outputs_de
from pm_dhj.study.designs import design_study
from pm_dhj.study.families import design_family
from pm_dhj.study.grid import Grid, default_grid
from pm_dhj.study.optimize import (
    ENGINES,
    OBJECTIVES,
    DesignProblem,
    check_budget,
    check_problem,
    check_seed,
    design_executor,
    minimize_design,
    optimize_design,
)
from pm_dhj.study.optimize.gradient import (
    DEFAULT_STARTS,
    check_gradient_problem,
    check_starts,
    gradient_cost,
    gradient_design,
)
from pm_dhj.study.pareto import MIN_BUDGET, check_objectives, pareto_design

MODES = {
    "grid": "rank the grid of designs of --param NAME=START:STOP:COUNT (the default mode)",
    "de": "SciPy's differential evolution over the --param bounds",
    "minimize": "SciPy's bounded minimize (Powell): a local search from the bounds' centre",
    "nsga2": "pymoo's NSGA-II: the Pareto front of --objectives over the --param bounds",
    "gradient": "SciPy's SLSQP with exact gradients (gci_Jdh, worst_lci_Jdh, gti) over the "
    "--param bounds, from --starts seeded starts",
}
"""Optimization modes: ``pm-dhj optimize MODE`` shows that mode's options only;
``pm-dhj optimize --method MODE`` (every option in one parser, grouped) keeps working."""

SEARCH_MODES = ("de", "minimize", "nsga2", "gradient")


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "optimize",
        help="design optimization on unit-free indices (modes grid, de, minimize, nsga2, "
        "gradient)",
        description="Design optimization of architecture parameters on unit-free indices. "
        "Give a mode (pm-dhj optimize de --help shows de's options only), or --method.",
    )
    _add_common(p)
    p.add_argument("--method", choices=tuple(MODES), default=None, help="the mode (default grid)")
    _add_grid_mode(p.add_argument_group("grid mode"))
    _add_search(p.add_argument_group("de, minimize and nsga2 modes"))
    _add_objective(p.add_argument_group("de and minimize modes"))
    _add_objectives(p.add_argument_group("nsga2 mode"))
    _add_workers(p.add_argument_group("de and nsga2 modes"))
    _add_starts(p.add_argument_group("gradient mode"))
    modes = p.add_subparsers(dest="mode", metavar="MODE", title="modes")
    for mode, text in MODES.items():
        m = modes.add_parser(mode, help=text, description=text)
        _add_common(m)
        adders = {
            "grid": (_add_grid_mode,),
            "de": (_add_search, _add_objective, _add_workers),
            "minimize": (_add_search, _add_objective),
            "nsga2": (_add_search, _add_objectives, _add_workers),
            "gradient": (_add_search, _add_objective, _add_starts),
        }[mode]
        for add in adders:
            add(m)
        for action in m._actions:  # the parent's values stand unless given after MODE
            if action.dest != "help":
                action.default = argparse.SUPPRESS
        m.set_defaults(func=run)
    p.set_defaults(func=run)


def _add_common(p):
    p.add_argument(
        "--model",
        default="2pus-2prs",
        help="bundled mechanism, or (de/minimize/nsga2) a parametric closed-loop .xacro "
        "(default 2pus-2prs)",
    )
    add_grid_options(p, "-30deg:30deg:13", "-30deg:30deg:13", "0", None, own_default=True)
    add_units_option(p)
    add_selection_option(p)
    p.add_argument(
        "--min-reach",
        type=float,
        default=None,
        help="constraint: the share of the required workspace a design must reach within the "
        "limits (grid: to be ranked, default 1; de/minimize/nsga2: else it is 'infeasible' and "
        "scores -inf, default 0: no constraint; 1 = the whole workspace must be feasible)",
    )
    p.add_argument(
        "--limits",
        choices=("off", "on"),
        default="off",
        help="joint limits: on = a required pose outside the limits counts 0 like an "
        "unreachable one (closed forms: the actuator strokes; --engine generic: every <limit> "
        "and <pm:cone> of the design's URDF); off = ignored (default)",
    )
    p.add_argument("--out", default="designs_out", help="output folder (default ./designs_out)")
    add_progress_option(p)


def _add_grid_mode(p):
    """Grid mode's design values: ``--param NAME=start:stop:count`` (any declared parameter of
    the mechanism: ``pm-dhj info NAME``) and the old ``--ra/--rb/--l/--h``."""
    if isinstance(p, argparse.ArgumentParser):  # ``optimize grid``; else --param is the search's
        p.add_argument(
            "--param",
            action="append",
            default=[],
            metavar="NAME=START:STOP:COUNT",
            help="values of a design parameter of the mechanism (repeatable; its names: "
            "pm-dhj info NAME), e.g. l=600mm:750mm:4 or a value",
        )
    for name, what in (
        ("ra", "platform radius"),
        ("rb", "base radius"),
        ("l", "rod length"),
        ("h", "crank length"),
    ):
        p.add_argument(
            f"--{name}",
            default=None,
            help=f"{what}: start:stop:count or a value (e.g. 150mm:250mm:5); the same as "
            f"--param {name}=...",
        )


def grid_design_values(args: argparse.Namespace, name: str) -> dict[str, NDArray[np.float64]]:
    """Grid mode's design values of mechanism ``name`` in SI: ``--param NAME=START:STOP:COUNT``
    and the old ``--ra/--rb/--l/--h``, each checked against its declared parameters."""
    entry = mechanism(name)
    texts: dict[str, tuple[str, str]] = {}  # name -> (range text, the flag that gave it)
    for item in getattr(args, "param", None) or []:
        key, sep, span = str(item).partition("=")
        key = key.strip()
        if not sep or not key or not span.strip():
            raise InputError(f"--param {item!r}: write NAME=START:STOP:COUNT, e.g. l=0.6:0.75:4")
        if key in texts:
            raise InputError(f"--param {key}: given twice")
        texts[key] = (span, f"--param {key}")
    for key in ("ra", "rb", "l", "h"):
        if getattr(args, key, None) is not None:
            if key in texts:
                raise InputError(f"--{key} and --param {key}=...: give it once")
            texts[key] = (getattr(args, key), f"--{key}")
    values = {}
    for key, (span, flag) in texts.items():
        if key not in entry.parameter_names:
            raise InputError(
                f"{flag}: no design parameter of {name} (its parameters: "
                f"{', '.join(entry.parameter_names)})"
            )
        kind = "angle" if entry.parameter(key).unit == "angle" else "length"
        values[key] = parse_range(span, kind, flag)
    return values


def _add_search(p):
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=LOW:HIGH",
        help="bounds of a design parameter (repeatable), e.g. l=250mm:500mm",
    )
    p.add_argument(
        "--budget",
        type=int,
        default=200,
        help="designs to evaluate at most, per unit (default 200)",
    )
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument(
        "--engine",
        choices=ENGINES,
        default="analytic",
        help="analytic (closed form, batched) or generic (each design generated as a "
        "closed-loop URDF and loaded)",
    )


def _add_objective(p):
    p.add_argument(
        "--objective",
        choices=tuple(OBJECTIVES),
        default="gci_Jdh",
        help="gci_Jdh (mean LCI of J_dh over ALL required poses, a pose unreachable or "
        "singular counting 0; unit-free), gci_G (the same of the conventional G, "
        "unit-dependent), worst_lci_Jdh / worst_lci_G (the smallest LCI), share (the share of "
        "poses reachable and regular), gti / min_lti (transmission); designs.csv has them all",
    )


def _add_objectives(p):
    p.add_argument(
        "--objectives",
        default="gci_Jdh,share",
        help="two or more objectives to maximize together "
        f"(of {', '.join(OBJECTIVES)}; default gci_Jdh,share)",
    )


def _add_workers(p):
    p.add_argument(
        "--jobs",
        type=int,
        default=1,
        help="local worker processes sharing every generation, without --dask (default 1; "
        "they die with this process)",
    )
    p.add_argument(
        "--dask",
        default=None,
        metavar="ADDRESS|local:N",
        help="evaluate designs on a Dask cluster (a scheduler address, or local:N for a "
        "LocalCluster of N workers on this machine)",
    )


def _add_starts(p):
    p.add_argument(
        "--starts",
        type=int,
        default=DEFAULT_STARTS,
        help="starting designs of the gradient search: a Latin hypercube in the --param "
        f"bounds drawn with --seed (default {DEFAULT_STARTS}); each costs about as much again",
    )


def workspace_from_args(args: argparse.Namespace) -> Grid:
    """The required workspace of ``--x .. --rz`` for ``--model``: with no workspace flag, the
    design grid of the mechanism's own motion (:func:`~pm_dhj.study.grid.default_grid`,
    ``study="design"``: the 2PUS-2PRS's rx/ry over -30deg:30deg:13); a flag given replaces its
    axis."""
    family = design_family(args.model)
    return grid_from_args(
        args,
        family.home_pose(),
        family.independent(),
        default=default_grid(family, study="design"),
    )


def _mode(args):
    """The mode of ``pm-dhj optimize MODE`` or ``--method MODE`` (default grid)."""
    mode, method = getattr(args, "mode", None), getattr(args, "method", None)
    if mode and method and mode != method:
        raise InputError(f"--method {method} contradicts the mode {mode}: give one")
    return mode or method or "grid"


def run(args: argparse.Namespace) -> None:
    args.method = _mode(args)
    check_output_folder(args.out)
    if not 1 <= args.jobs <= 4 * (os.cpu_count() or 1):
        raise InputError(f"--jobs {args.jobs}: give 1 to {4 * (os.cpu_count() or 1)} processes")
    if args.method in SEARCH_MODES:
        return run_search(args)
    return run_grid(args)


def run_grid(args: argparse.Namespace) -> None:
    """``optimize grid``: every design of the --param (or --ra/--rb/--l/--h) grid, ranked."""
    if args.model not in MECHANISMS:
        raise InputError(
            f"--model {args.model!r}: design studies use the closed forms: {', '.join(MECHANISMS)}"
        )
    min_reach = 1.0 if args.min_reach is None else args.min_reach
    if not 0 < min_reach <= 1:
        raise InputError(f"--min-reach must be in (0, 1], got {min_reach}")
    parameters = grid_design_values(args, args.model)
    grid = workspace_from_args(args)
    study = design_study(
        args.model,
        parameters,
        grid,
        parse_units(args.units),
        args.selection,
        not args.no_progress,
        args.limits == "on",
    )
    summary = write_outputs(study, args.out, min_reach)
    for unit, best in summary["best"].items():
        for index, item in best.items():
            shown = (
                "none reaches the workspace"
                if item is None
                else ", ".join(_design_shown(args.model, k, v) for k, v in item["design"].items())
                + f" (GCI {cast('Mapping[str, float]', item)[index]:.4g})"
            )
            print(f"[{unit}] best by {index}: {shown}")
    dep = summary.get("unit_dependence")
    if dep:
        print(
            "best by GCI(J_dh) the same in both units: "
            f"{dep['best_by_gci_Jdh_same_in_both_units']}; "
            f"best by GCI(G) the same: {dep['best_by_gci_G_same_in_both_units']}"
        )
    print(
        f"wrote {', '.join(summary['files'])} to {args.out} ({summary['n_designs']} designs x "
        f"{summary['n_poses']} poses)"
    )


def _design_shown(model: str, name: str, value: float) -> str:
    """A design value as grid mode prints it: a length in mm, an angle in deg."""
    if mechanism(model).parameter(name).unit == "angle":
        return f"{name}={np.degrees(value):g}deg"
    return f"{name}={value * 1000:g}mm"


def parse_params(
    items: Sequence[str], model: Optional[str] = None
) -> dict[str, tuple[float, float]]:
    """``--param NAME=LOW:HIGH`` options -> {name: (low, high)} in SI. With a bundled
    ``model``, the bounds of a declared angle parameter read as angles (``beta_b=5deg:15deg``);
    the names are checked against its declared parameters by ``check_problem``."""
    entry = MECHANISMS.get(str(model)) if model is not None else None
    bounds: dict[str, tuple[float, float]] = {}
    for item in items:
        name, sep, span = item.partition("=")
        parts = span.split(":")
        if not sep or len(parts) != 2:
            raise InputError(f"--param {item!r}: write NAME=LOW:HIGH, e.g. l=250mm:500mm")
        name = name.strip()
        if name in bounds:
            raise InputError(f"--param {name}: given twice")
        kind = "length"  # an unknown name is refused by check_problem, naming the known ones
        if entry is not None and name in entry.parameter_names:
            kind = "angle" if entry.parameter(name).unit == "angle" else "length"
        low, high = (parse_quantity(p, kind, f"--param {name}") for p in parts)
        bounds[name] = (low, high)
    return bounds


def _search_problem(args, objectives):
    """The :class:`DesignProblem` of a search mode's options, checked."""
    if args.model not in MECHANISMS and not str(args.model).endswith(".xacro"):
        raise InputError(
            f"--model {args.model!r}: use a bundled mechanism ({', '.join(MECHANISMS)}) or a "
            "parametric closed-loop .xacro (its <xacro:arg> are the parameters)"
        )
    problem = DesignProblem(
        args.model,
        parse_params(args.param, args.model),
        workspace_from_args(args),
        objectives[0] if objectives else args.objective,
        args.selection,
        args.engine,
        args.limits == "on",
        0.0 if args.min_reach is None else args.min_reach,
    )
    check_problem(problem)
    check_budget(args.budget, low=MIN_BUDGET if objectives else 1)
    check_seed(args.seed)
    if args.method in ("minimize", "gradient") and (args.dask or args.jobs > 1):
        raise InputError(f"--method {args.method} is a sequential local search: no --dask/--jobs")
    if args.method == "gradient":
        check_gradient_problem(problem)
        check_starts(args.starts)
    return problem


def run_search(args: argparse.Namespace) -> None:
    """``optimize de|minimize|nsga2``: a search over the --param bounds, every design logged."""
    objectives = check_objectives(args.objectives) if args.method == "nsga2" else None
    problem = _search_problem(args, objectives)
    units = parse_units(args.units)
    check_output_folder(args.out)  # every option is checked before the folder is touched
    with design_executor(args.jobs, args.dask) as (executor, chunks):
        log = DesignLog(args.out, problem.names)
        result = _optimize(args, problem, objectives, units, executor, chunks, log)
    if objectives:
        return _report_pareto(args, result, log)
    return _report_search(args, result, log)


def _run_facts(args):
    return {"method": args.method, "budget": args.budget, "seed": args.seed, "dask": args.dask}


def _report_search(args, result, log):
    summary = write_outputs_de(result, args.out, _run_facts(args), log)
    for unit, best in summary["best"].items():
        shown = ", ".join(f"{k}={v * 1000:.6g}mm" for k, v in best["params"].items())
        print(
            f"[{unit}] best by {args.objective}: {shown} ({args.objective} "
            f"{best['objective']:.6g}, {best['evaluations']} designs)"
        )
    for unit, count in summary["index_evaluations"].items():
        if args.method == "gradient":
            print(
                f"[{unit}] index evaluations: {count:g} ({len(result.history[unit])} designs + "
                f"{summary['gradient_evaluations'][unit]} gradients x "
                f"{gradient_cost(len(result.problem.names), summary['n_poses']):g})"
            )
    for unit, verdict in summary["workspace"].items():
        if verdict["verdict"] != "ok":
            print(f"[{unit}] {verdict['verdict']}")
    ui = summary.get("unit_independence")
    if ui:
        print(
            f"same design in {ui['units'][0]} and {ui['units'][1]}: {ui['same_design']} (largest "
            f"relative parameter difference {ui['max_rel_param_diff']:.3g})"
        )
    print(f"wrote {', '.join(summary['files'])} to {args.out}")


def _optimize(args, problem, objectives, units, executor, chunks, log):
    """The run of the mode ``de|minimize|nsga2`` on ``executor`` (of :func:`design_executor`:
    --jobs or --dask), every design appended to ``log``."""
    how = dict(
        units=units,
        budget=args.budget,
        seed=args.seed,
        progress=not args.no_progress,
        on_design=log,
        executor=executor,
    )
    if objectives:
        return pareto_design(problem, objectives, chunks=chunks, **how)
    if args.method == "minimize":
        return minimize_design(problem, **how)
    if args.method == "gradient":
        how.pop("executor")
        return gradient_design(problem, starts=args.starts, **how)
    return optimize_design(problem, chunks=chunks, **how)


def _report_pareto(args, result, log):
    summary = write_pareto_outputs(result, args.out, _run_facts(args), log)
    for unit, front in result.front.items():
        print(f"[{unit}] Pareto front of {', '.join(result.objectives)}: {len(front)} designs")
        for item in front[:5]:
            design = ", ".join(f"{k}={v * 1000:.6g}mm" for k, v in item["params"].items())
            scores = ", ".join(f"{k} {v:.4g}" for k, v in item["scores"].items())
            print(f"    {design}: {scores}")
    print(f"wrote {', '.join(summary['files'])} to {args.out}")
