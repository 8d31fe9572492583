"""``pm-dhj optimize``: a design study over architecture parameters, ranked by GCI(J_dh)."""
import numpy as np

from .commands import subcommand
from .units import parse_range


def add_parsers(sub):
    opt = sub.add_parser("optimize", help="rank designs (grids of ra, rb, l, h) by the GCI of J_dh, in m and mm")
    opt.add_argument("--model", default="2pus-2prs", help="bundled mechanism with a closed form (default 2pus-2prs)")
    for name, what in (("ra", "platform radius"), ("rb", "base radius"), ("l", "rod length"), ("h", "crank length")):
        opt.add_argument(f"--{name}", default=None, help=f"{what}: start:stop:count or a value (e.g. 150mm:250mm:5)")
    opt.add_argument("--rx", default="-30deg:30deg:13")
    opt.add_argument("--ry", default="-30deg:30deg:13")
    opt.add_argument("--y", default="0")
    opt.add_argument("--z", default=None, help="default: the mechanism's home height")
    opt.add_argument("--units", default="m,mm")
    opt.add_argument("--selection", default=None)
    opt.add_argument("--min-reach", type=float, default=1.0,
                     help="share of the workspace a design must reach to be ranked (default 1: all of it)")
    opt.add_argument("--out", default="designs_out")
    opt.add_argument("--no-progress", action="store_true")


@subcommand("optimize")
def run_optimize(args):
    from .cli_sweep import units_from_args
    from .engines import ANALYTIC
    from .errors import InputError
    from .optimize import design_study, write_outputs
    from .sweep import Grid

    if args.model not in ANALYTIC:
        raise InputError(f"--model: design studies use the closed forms: {', '.join(ANALYTIC)}")
    if not 0 < args.min_reach <= 1:
        raise InputError(f"--min-reach must be in (0, 1], got {args.min_reach}")
    parameters = {k: parse_range(getattr(args, k), "length", f"--{k}") for k in ("ra", "rb", "l", "h")
                  if getattr(args, k) is not None}
    home_z = ANALYTIC[args.model]().home_z
    grid = Grid(y=parse_range(args.y, "length", "--y"),
                z=parse_range(args.z, "length", "--z") if args.z else np.array([home_z]),
                rx=parse_range(args.rx, "angle", "--rx"), ry=parse_range(args.ry, "angle", "--ry"))
    study = design_study(args.model, parameters, grid, units_from_args(args.units), args.selection,
                         not args.no_progress)
    summary = write_outputs(study, args.out, args.min_reach)
    for unit, best in summary["best"].items():
        for index, item in best.items():
            shown = "none reaches the workspace" if item is None else ", ".join(
                f"{k}={v * 1000:g}mm" for k, v in item["design"].items()) + f" (GCI {item[index]:.4g})"
            print(f"[{unit}] best by {index}: {shown}")
    dep = summary.get("unit_dependence")
    if dep:
        print(f"best by GCI(J_dh) the same in both units: {dep['best_by_gci_Jdh_same_in_both_units']}; "
              f"best by GCI(G) the same: {dep['best_by_gci_G_same_in_both_units']}")
    print(f"wrote {', '.join(summary['files'])} to {args.out} ({summary['n_designs']} designs x "
          f"{summary['n_poses']} poses)")
