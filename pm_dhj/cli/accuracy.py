"""CLI, ``pm-dhj accuracy``: the first-order accuracy budget at one pose or over a grid.

Library: :func:`pm_dhj.differentiation.budget.accuracy`. With ``--out FOLDER`` it writes
``accuracy.csv`` (per pose: worst case and RMS per point and pose coordinate),
``accuracy_summary.json`` (the worst pose, and which source dominates there) and, over a
grid, ``accuracy_worst.png`` (maps of the worst-case displacement).
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional

import numpy as np

from pm_dhj.cli.jacobian import add_pose_option
from pm_dhj.cli.options import (
    add_engine_options,
    add_json_option,
    add_limits_option,
    add_selection_option,
    geometry_of,
    limits_of,
    task_of,
    xacro_args_of,
)
from pm_dhj.cli.sweep import SWEEP_AXES, add_sweep_grid_options, check_bare_grid, grid_overrides
from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.errors import InputError
from pm_dhj.core.units import LENGTH_SCALE, check_bare_pose, parse_pose, pose_vector
from pm_dhj.differentiation.budget import AccuracyBudget, BudgetSummary, accuracy
from pm_dhj.io.atomic import atomic_folder, check_output_folder
from pm_dhj.io.jsonable import dumps, print_json
from pm_dhj.model.registry import make_engine
from pm_dhj.study.sweep import as_grid, model_grid

if TYPE_CHECKING:  # annotations only
    from pm_dhj.cli.parser import Subcommands
    from pm_dhj.study.grid import Grid

CSV_NAME, SUMMARY_NAME, MAP_NAME = "accuracy.csv", "accuracy_summary.json", "accuracy_worst.png"
MAX_PANELS = 12
"""Maps drawn at most (one per value of the grid's two outer axes)."""


def add_parser(sub: Subcommands) -> None:
    p = sub.add_parser(
        "accuracy",
        help="accuracy budget: worst-case and RMS platform displacement for actuator "
        "resolutions and geometric tolerances",
    )
    p.add_argument("model_file", nargs="?", default=None, metavar="MODEL",
                   help="the model (as --model)")
    add_engine_options(p)
    add_pose_option(p)
    add_sweep_grid_options(p)
    p.add_argument(
        "--resolution",
        default=None,
        help="actuator resolution (half-width of a uniform error): 1um or 0.01deg applies to "
        "every actuator of that type (prismatic, revolute), 1um,0.01deg to both, a comma list "
        "one per actuator, or NAME=VALUE,...",
    )
    p.add_argument(
        "--tolerance",
        default=None,
        help="geometric tolerances (half-widths), e.g. ra=0.05mm,l=0.1mm or "
        "JOINT.xyz[0]=0.05mm,JOINT.rpy[2]=0.01deg (design parameters as --gradient names them)",
    )
    p.add_argument(
        "--units",
        choices=tuple(LENGTH_SCALE),
        default="m",
        help="length unit of the model, the inputs and every output (default m)",
    )
    add_selection_option(p, "; the budget of its rows too")
    add_limits_option(p)
    add_json_option(p)
    p.add_argument("--out", default=None,
                   help=f"write {CSV_NAME}, {SUMMARY_NAME} and (grid) {MAP_NAME} there")
    p.set_defaults(func=run)


def _engine(args: argparse.Namespace) -> Any:
    if args.model_file is not None and args.model is not None and args.model_file != args.model:
        raise InputError(f"two models given: {args.model_file!r} and --model {args.model!r}")
    args.model = args.model_file or args.model
    return make_engine(args.engine, args.units, args.model, xacro_args_of(args), task_of(args),
                       **geometry_of(args))


def _target(args: argparse.Namespace, engine: Any) -> dict[str, Any]:
    grid_flags = [c for c in SWEEP_AXES if getattr(args, c, None) is not None]
    if args.pose is not None:
        if grid_flags:
            raise InputError(f"give --pose or a grid (--{', --'.join(grid_flags)}), not both")
        check_bare_pose(args.pose, engine.size, engine.length_unit, "--pose")
        given = parse_pose(args.pose)
        vector = pose_vector(given, args.units)
        return {"pose": {c: vector[POSE_COORDS.index(c)] for c in given}}
    check_bare_grid(args)
    return {"grid": as_grid(grid_overrides(args), model_grid(engine))}


def run(args: argparse.Namespace) -> int:
    if args.out is not None:
        check_output_folder(args.out)
    if args.resolution is None and args.tolerance is None:
        raise InputError("give --resolution (actuators) or --tolerance (design parameters)")
    engine = _engine(args)
    target = _target(args, engine)
    budget = accuracy(engine, resolution=args.resolution, tolerance=args.tolerance,
                      selection=args.selection, limits=limits_of(args), **target)
    summary = budget.summary()
    files = write_outputs(budget, target.get("grid"), args.out) if args.out else []
    if files:
        summary["files"] = files
    if args.json:
        print_json(summary)
    else:
        print(format_summary(budget, summary))
        if files:
            print(f"wrote {', '.join(files)} to {args.out}")
    if summary["worst_pose"] is None:
        print("pm-dhj: warning: no pose has a budget (none is regular): see the statuses",
              file=sys.stderr)
    return 0


def _g(value: float) -> str:
    return f"{value:.4g}"


def format_summary(budget: AccuracyBudget, summary: BudgetSummary) -> str:
    """The text report: the sources, and at the worst pose each point's and pose
    coordinate's worst case and RMS, and the dominant source."""
    unit = budget.unit
    lines = [f"accuracy budget, first order, {summary['n_ok']}/{summary['n_poses']} poses "
             f"regular (lengths in {unit}, angles in rad)"]
    lines.append("sources (half-widths): " + ", ".join(
        f"{s['name']} {_g(s['half_width'])} {s['unit']}" for s in summary["sources"]))
    worst = summary["worst_pose"]
    if worst is None:
        return "\n".join(lines)
    tiny = 1e-12 * max(abs(v) for v in worst["pose"].values())
    pose = ", ".join(f"{c}={_g(v if abs(v) > tiny else 0.0)}" for c, v in worst["pose"].items())
    lines.append(f"worst pose{'' if summary['n_poses'] == 1 else ' of the grid'}: {pose}")
    lines.append(f"  {'':<8}{'worst':>12}{'rms':>12}")
    for name, v in worst["points"].items():
        lines.append(f"  {name:<8}{_g(v['worst']):>12}{_g(v['rms']):>12}  {unit}")
    for name, v in worst["pose_coordinates"].items():
        kind = unit if POSE_COORDS.index(name) < 3 else "rad"
        lines.append(f"  {name:<8}{_g(v['worst']):>12}{_g(v['rms']):>12}  {kind}")
    for name, v in worst.get("rows", {}).items():
        lines.append(f"  {name:<8}{_g(v['worst']):>12}{_g(v['rms']):>12}  (selection)")
    d = worst["dominant"]
    lines.append(f"dominant: {d['source']} ({100 * d['share']:.1f} % of the worst case of "
                 f"{d['component']}, {_g(d['term'])} of {_g(d['worst'])} {unit})")
    return "\n".join(lines)


def csv_text(budget: AccuracyBudget) -> str:
    """``accuracy.csv``: per pose its coordinates, status, the worst case and RMS of each
    point (3-D) and pose coordinate, and of the selection's rows where given."""
    header = list(POSE_COORDS) + ["status", "worst"]
    for p in budget.point_names:
        header += [f"{p}_worst", f"{p}_rms"]
    for c in POSE_COORDS:
        header += [f"d{c}_worst", f"d{c}_rms"]
    rows = list(budget.rows or ())
    for r in range(len(rows)):
        header += [f"row{r + 1}_worst", f"row{r + 1}_rms"]
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(header)
    worst = budget.worst
    for i in range(len(budget.status)):
        line: list[Any] = [repr(float(v)) for v in budget.poses[i]] + [budget.status[i],
                                                                         repr(float(worst[i]))]
        for k in range(len(budget.point_names)):
            line += [repr(float(budget.point_worst_norm[i, k])),
                     repr(float(budget.point_rms_norm[i, k]))]
        for j in range(6):
            line += [repr(float(budget.pose_worst[i, j])), repr(float(budget.pose_rms[i, j]))]
        if rows and budget.row_worst is not None and budget.row_rms is not None:
            for r in range(len(rows)):
                line += [repr(float(budget.row_worst[i, r])), repr(float(budget.row_rms[i, r]))]
        writer.writerow(line)
    return text.getvalue()


def _plot(budget: AccuracyBudget, grid: Grid, path: Path) -> None:
    """Maps of the worst-case displacement over the grid's two inner axes, one panel per
    value of its outer axes (at most :data:`MAX_PANELS`)."""
    from matplotlib.figure import Figure  # heavy: only where a map is drawn

    shape = grid.shape
    values = budget.worst.reshape(shape)
    outer = [(a, b) for a in range(shape[0]) for b in range(shape[1])][:MAX_PANELS]
    cols = min(len(outer), 3)
    rows = -(-len(outer) // cols)
    fig = Figure(figsize=(4.2 * cols, 3.6 * rows), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    finite = values[np.isfinite(values)]
    vmax = float(finite.max()) if finite.size else 1.0
    coords = grid.coords
    scale = [LENGTH_SCALE[budget.unit] if c in ("x", "y", "z") else 180 / np.pi
             for c in coords]
    label = [f"{c} ({budget.unit if c in ('x', 'y', 'z') else 'deg'})" for c in coords]
    mesh = None
    for ax, (a, b) in zip(axes.ravel(), outer):
        x, y = grid.axis(3) * scale[3], grid.axis(2) * scale[2]
        data = np.ma.masked_invalid(values[a, b])
        if len(x) > 1 and len(y) > 1:
            mesh = ax.pcolormesh(x, y, data, shading="nearest", vmin=0.0, vmax=vmax,
                                 cmap="viridis")
        else:
            ax.plot(x if len(x) > 1 else y, data.ravel(), ".-")
        ax.set_xlabel(label[3])
        ax.set_ylabel(label[2])
        ax.set_title(f"{coords[0]}={grid.axis(0)[a] * scale[0]:.4g}, "
                     f"{coords[1]}={grid.axis(1)[b] * scale[1]:.4g}", fontsize=9)
    for ax in axes.ravel()[len(outer):]:
        ax.set_visible(False)
    if mesh is not None:
        fig.colorbar(mesh, ax=axes.ravel().tolist(),
                     label=f"worst case ({budget.unit}; blank: none)")
    fig.savefig(path)


def write_outputs(budget: AccuracyBudget, grid: Optional[Grid], out: str) -> list[str]:
    """Write the CSV, the summary and (over a grid) the maps into ``out`` atomically."""
    files = [CSV_NAME, SUMMARY_NAME]
    with atomic_folder(out, prefix=".accuracy-") as tmp:
        (tmp / CSV_NAME).write_text(csv_text(budget))
        (tmp / SUMMARY_NAME).write_text(dumps(budget.summary()) + "\n")
        if grid is not None:
            _plot(budget, grid, tmp / MAP_NAME)
            files.append(MAP_NAME)
    return files
