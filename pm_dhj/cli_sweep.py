"""``pm-dhj sweep``: the paper's study as one command."""
import sys

from .commands import subcommand
from .errors import InputError
from .units import parse_range


def add_parsers(sub):
    sw = sub.add_parser("sweep", help="workspace sweep: condition-number maps, mm vs m, selections, report")
    sw.add_argument("--model", default=None, help="closed-loop URDF (default: bundled 2PUS-2PRS)")
    sw.add_argument("--engine", choices=("generic", "analytic"), default="generic")
    sw.add_argument("--rx", default="-50deg:50deg:101", help="start:stop:count or a value (default paper)")
    sw.add_argument("--ry", default="-50deg:50deg:101")
    sw.add_argument("--y", default="0")
    sw.add_argument("--z", default="100mm:200mm:3")
    sw.add_argument("--units", default="m,mm", help="comma-separated length units (m, mm)")
    sw.add_argument("--selection", default=None, help="selection spec, or 'all' to study every valid one")
    sw.add_argument("--jobs", type=int, default=1, help="worker processes")
    sw.add_argument("--out", default="sweep_out", help="output folder (default ./sweep_out)")
    sw.add_argument("--no-progress", action="store_true")
    sw.add_argument("--meshcat", action="store_true",
                    help="show the sweep as a Meshcat animation + point cloud (live viewer, or --html)")
    sw.add_argument("--html", default=None, help="with --meshcat: write a self-contained page instead of serving")
    sw.add_argument("--meshcat-frames", type=int, default=300, help="animation frames at most (default 300)")


def grid_from_args(args):
    from .sweep import Grid

    return Grid(y=parse_range(args.y, "length", "--y"), z=parse_range(args.z, "length", "--z"),
                rx=parse_range(args.rx, "angle", "--rx"), ry=parse_range(args.ry, "angle", "--ry"))


def units_from_args(text):
    units = tuple(u.strip() for u in text.split(",") if u.strip())
    bad = [u for u in units if u not in ("m", "mm")]
    if bad or not units or len(set(units)) != len(units):
        raise InputError(f"--units: {text!r}; give m, mm or m,mm")
    return units


def _first_problem(result, unit):
    problems = result.problems[unit]
    return next(iter(problems.values()), "see sweep.csv") if problems else "see sweep.csv"


@subcommand("sweep")
def run_sweep(args):
    from .report import fmt, write_outputs
    from .sweep import sweep

    if args.jobs < 1:
        raise InputError(f"--jobs must be at least 1, got {args.jobs}")
    if args.html and not args.meshcat:
        raise InputError("--html writes the Meshcat view of the sweep: give --meshcat too")
    if args.meshcat_frames < 1:
        raise InputError(f"--meshcat-frames must be at least 1, got {args.meshcat_frames}")
    study = args.selection == "all"
    result = sweep(args.model, grid_from_args(args), units_from_args(args.units),
                   None if study else args.selection, args.engine, args.jobs, not args.no_progress, study)
    summary = write_outputs(result, args.out)
    for unit, pu in summary["per_unit"].items():
        c = pu["cond_Jdh"]
        print(f"[{unit}] {pu['n_ok']}/{pu['n_poses']} poses ok, {100 * pu['share_singular']:.2f} % singular; "
              f"cond(J_dh) min {fmt(c['min'])} median {fmt(c['median'])}; GCI {fmt(pu['gci'])}; "
              f"cond(G) median {fmt(pu['cond_G']['median'])}")
        if not pu["n_ok"] and pu["n_poses"]:
            print(f"[{unit}] no regular pose: {_first_problem(result, unit)}", file=sys.stderr)
    ui = summary.get("unit_invariance")
    if ui:
        ratio = ui["cond_G_ratio_mm_over_m"]
        print(f"unit invariance: cond(J_dh) max rel diff mm vs m {fmt(ui['cond_Jdh_max_rel_diff_mm_vs_m'], 3)}; "
              f"cond(G) mm/m ratio {fmt(ratio['min'])}..{fmt(ratio['max'])}")
    print(f"wrote {', '.join(summary['files'])} to {args.out}")
    if args.meshcat and not result.interrupted:
        from .cli_view import show_sweep

        show_sweep(result, args)
    if result.interrupted:
        print("interrupted: partial results written (poses not computed are marked 'skipped')", file=sys.stderr)
        return 130
    return 0
