"""CLI, ``pm-dhj optimize``: a design study over architecture parameters, ranked by GCI(J_dh)."""

from ..errors import InputError
from ..io.atomic import output_folder
from ..io.design_report import write_outputs
from ..model.registry import MECHANISMS, mechanism
from ..study.designs import design_study
from ..units import parse_range, parse_units
from .options import (
    add_grid_options,
    add_progress_option,
    add_selection_option,
    add_units_option,
    grid_from_args,
)


def add_parser(sub):
    p = sub.add_parser(
        "optimize", help="rank designs (grids of ra, rb, l, h) by the GCI of J_dh, in m and mm"
    )
    p.add_argument(
        "--model",
        default="2pus-2prs",
        help="bundled mechanism (its closed form; default 2pus-2prs)",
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
            help=f"{what}: start:stop:count or a value (e.g. 150mm:250mm:5)",
        )
    add_grid_options(p, rx="-30deg:30deg:13", ry="-30deg:30deg:13", y="0", z=None)
    add_units_option(p)
    add_selection_option(p)
    p.add_argument(
        "--min-reach",
        type=float,
        default=1.0,
        help="share of the workspace a design must reach to be ranked (default 1: all of it)",
    )
    p.add_argument("--out", default="designs_out", help="output folder (default ./designs_out)")
    add_progress_option(p)
    p.set_defaults(func=run)


def run(args):
    output_folder(args.out)
    if args.model not in MECHANISMS:
        raise InputError(
            f"--model {args.model!r}: design studies use the closed forms: {', '.join(MECHANISMS)}"
        )
    closed_form = mechanism(args.model).closed_form
    if not 0 < args.min_reach <= 1:
        raise InputError(f"--min-reach must be in (0, 1], got {args.min_reach}")
    parameters = {
        k: parse_range(getattr(args, k), "length", f"--{k}")
        for k in ("ra", "rb", "l", "h")
        if getattr(args, k) is not None
    }
    grid = grid_from_args(args, closed_form().home_pose)
    study = design_study(
        args.model, parameters, grid, parse_units(args.units), args.selection, not args.no_progress
    )
    summary = write_outputs(study, args.out, args.min_reach)
    for unit, best in summary["best"].items():
        for index, item in best.items():
            shown = (
                "none reaches the workspace"
                if item is None
                else ", ".join(f"{k}={v * 1000:g}mm" for k, v in item["design"].items())
                + f" (GCI {item[index]:.4g})"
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
