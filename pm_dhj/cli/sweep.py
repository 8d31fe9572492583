"""CLI, ``pm-dhj sweep``: the paper's workspace study as one command."""

from __future__ import annotations

import argparse
import re
import sys
from typing import TYPE_CHECKING, Optional, Sequence

import numpy as np
from numpy.typing import NDArray

from pm_dhj.cli.arm_options import (
    add_arm_options,
    arm_of,
    parse_q,
    reject_arm_options,
    reject_pm_options,
)
from pm_dhj.cli.options import (
    add_engine_options,
    add_limits_option,
    add_progress_option,
    add_selection_option,
    add_set_option,
    add_units_option,
    design_texts,
    limits_of,
    task_of,
    xacro_args_of,
)
from pm_dhj.cli.show import add_color_by_option, check_html, deliver
from pm_dhj.core.conventions import LENGTH_COORDS
from pm_dhj.core.errors import InputError
from pm_dhj.core.units import check_bare_range, parse_range, parse_units
from pm_dhj.engines.generic import ClosedLoopModel
from pm_dhj.formats.robots import is_serial_robot
from pm_dhj.io.atomic import check_output_folder
from pm_dhj.model.registry import load, make_engine
from pm_dhj.reports.joint_sweep_report import write_joint_outputs
from pm_dhj.reports.sweep_report import fmt, write_outputs
from pm_dhj.study.joint_sweep import joint_sweep
from pm_dhj.study.sweep import add_selection_study, sweep
from pm_dhj.viz.scenes import sweep_scene

if TYPE_CHECKING:  # annotations only
    from pm_dhj.engines.serial import SerialArm


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "sweep", help="workspace sweep: condition-number maps, mm vs m, selections, report"
    )
    add_engine_options(p, geometry=False)
    add_set_option(p)
    add_sweep_grid_options(p)
    add_units_option(p)
    add_selection_option(p, "; 'all' studies every valid square selection")
    add_limits_option(p)
    add_arm_options(p)
    p.add_argument(
        "--joint",
        action="append",
        default=[],
        metavar="NAME=LOW:HIGH:COUNT",
        help="serial arm (erd:NAME): sweep this joint (name or 1-based index; repeatable; "
        "the others stay at --q); bare numbers rad / m",
    )
    p.add_argument(
        "--jobs", type=int, default=1, help="worker processes sharing the rows (default 1)"
    )
    p.add_argument("--out", default="sweep_out", help="output folder (default ./sweep_out)")
    p.add_argument(
        "--format",
        choices=("csv", "parquet"),
        default="csv",
        help="the table: sweep.csv (default) or a Parquet dataset sweep.parquet/",
    )
    p.add_argument(
        "--dask",
        default=None,
        metavar="ADDRESS|local:N",
        help="send chunks of poses to a Dask cluster (a scheduler address, or local:N workers)",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="keep the chunks an interrupted run of this sweep wrote in --out; compute the rest",
    )
    p.add_argument(
        "--chunk-size",
        type=int,
        default=None,
        help="poses a chunk holds (whole rows; default 4096)",
    )
    add_progress_option(p)
    p.add_argument(
        "--meshcat",
        action="store_true",
        help="show the sweep as a Meshcat animation + point cloud (live viewer, or --html)",
    )
    p.add_argument(
        "--html",
        default=None,
        help="with --meshcat: write a self-contained page instead of serving",
    )
    p.add_argument(
        "--meshcat-frames", type=int, default=300, help="animation frames at most (default 300)"
    )
    add_color_by_option(p)
    p.set_defaults(func=run)


SWEEP_AXES = ("x", "y", "z", "rx", "ry", "rz")


def add_sweep_grid_options(parser: argparse.ArgumentParser) -> None:
    """``--x .. --rz``: ranges of the pose coordinates the model's grid drives. The default grid
    is the paper's (y 0, z 100mm:200mm:3, rx and ry -50deg:50deg:101) for a mechanism that
    drives z, rx and ry, else maps over its independent coordinates (README)."""
    for coord in SWEEP_AXES:
        kind = "angle, e.g. -50deg:50deg:101" if coord.startswith("r") else "length, e.g. 0:0.1:11"
        parser.add_argument(
            f"--{coord}",
            default=None,
            help=f"{coord} range start:stop:count or a value ({kind}); default: the model's grid",
        )


def check_bare_grid(args: argparse.Namespace) -> None:
    """A bare length of ``--x/--y/--z`` (m) beyond 100 model sizes, or under 1e-4 and not 0,
    is refused (``--x 300:600:31`` meant mm): the model is loaded for its size only where a
    bare length is given."""
    texts = {c: getattr(args, c, None) for c in LENGTH_COORDS}
    bare = {c: t for c, t in texts.items() if t is not None and re.search(r"\d\s*(:|$)", t)}
    if not bare:
        return
    size = load(args.model, xacro_args=xacro_args_of(args), task=task_of(args)).size
    for coord, text in bare.items():
        check_bare_range(text, size, "m", f"--{coord}")


def grid_overrides(args: argparse.Namespace) -> Optional[dict[str, NDArray[np.float64]]]:
    """The SI arrays of the grid flags given (coordinate -> values), None if none is."""
    given = {
        c: parse_range(getattr(args, c), "angle" if c.startswith("r") else "length", f"--{c}")
        for c in SWEEP_AXES
        if getattr(args, c, None) is not None
    }
    return given or None


def _check(args):
    check_output_folder(args.out)
    check_html(args.html)
    if args.jobs < 1:
        raise InputError(f"--jobs must be at least 1, got {args.jobs}")
    if args.html is not None and not args.meshcat:
        raise InputError("--html writes the Meshcat view of the sweep: give --meshcat too")
    if args.chunk_size is not None and args.chunk_size < 1:
        raise InputError(f"--chunk-size must be at least 1, got {args.chunk_size}")
    if _chunked(args) and (args.meshcat or args.selection == "all"):
        raise InputError(
            "--format parquet, --dask, --resume and --chunk-size stream the table to --out: "
            "--meshcat and --selection all need the whole sweep in memory"
        )
    if args.meshcat_frames < 1:
        raise InputError(f"--meshcat-frames must be at least 1, got {args.meshcat_frames}")


def _chunked(args: argparse.Namespace) -> bool:
    """The sweep runs in chunks written where they run: any of the streaming flags, or
    ``--jobs`` above 1 (the workers write their own parts)."""
    streaming = args.format != "csv" or args.dask or args.resume or args.chunk_size
    return bool(streaming) or (args.jobs > 1 and not args.meshcat and args.selection != "all")


def _first_problem(result, unit):
    problems = result.problems[unit]
    return next(iter(problems.values()), "see sweep.csv") if problems else "see sweep.csv"


def _print_summary(summary, result, out):
    for unit, pu in summary["per_unit"].items():
        c = pu["cond_Jdh"]
        skipped = f" ({pu['n_skipped']} skipped, not computed)" if pu["n_skipped"] else ""
        print(
            f"[{unit}] {pu['n_ok']}/{pu['n_finished']} finished poses ok of {pu['n_poses']}"
            f"{skipped}, {100 * pu['share_singular']:.2f} % singular; "
            f"cond(J_dh) min {fmt(c['min'])} median {fmt(c['median'])}; GCI {fmt(pu['gci'])}; "
            f"cond(G) median {fmt(pu['cond_G']['median'])}"
        )
        if not pu["n_ok"] and pu["n_finished"]:
            print(f"[{unit}] no regular pose: {_first_problem(result, unit)}", file=sys.stderr)
    ui = summary.get("unit_invariance")
    if ui:
        ratio = ui["cond_G_ratio_mm_over_m"]
        print(
            "unit invariance: cond(J_dh) max rel diff mm vs m "
            f"{fmt(ui['cond_Jdh_max_rel_diff_mm_vs_m'], 3)}; "
            f"cond(G) mm/m ratio {fmt(ratio['min'])}..{fmt(ratio['max'])}"
        )
    sel = summary.get("selection_study")
    if sel:
        print(
            f"selection study: {sel['n_valid_selections']} valid selections; GCI "
            f"{fmt(sel['gci']['min'])}..{fmt(sel['gci']['max'])}, median cond(J_dh) "
            f"{fmt(sel['median_cond_Jdh']['min'])}..{fmt(sel['median_cond_Jdh']['max'])}; "
            f"best {sel['best']}; 'same result' claim holds: {sel['same_result_claim_holds']}"
        )
    print(f"wrote {', '.join(summary['files'])} to {out}")


def run_arm(args: argparse.Namespace) -> int:
    """``sweep --model erd:NAME --joint ...``: cond(J_dh) and cond(J) over joint ranges."""
    reject_pm_options(args, "xacro_arg", "set", "meshcat", "html")
    if args.selection == "all":
        raise InputError("--selection all: the selection study is for parallel manipulators")
    arm = arm_of(args)
    axes = parse_joint_ranges(args.joint, arm)
    result = joint_sweep(
        arm,
        axes,
        parse_q(args.q, arm),
        parse_units(args.units),
        args.selection,
        not args.no_progress,
    )
    summary = write_joint_outputs(result, args.out)
    for unit, pu in summary["per_unit"].items():
        skipped = f" ({pu['n_skipped']} skipped, not computed)" if pu["n_skipped"] else ""
        print(
            f"[{unit}] {pu['n_ok']}/{pu['n_configurations']} configurations ok{skipped}; "
            "cond(J_dh) "
            f"median {fmt(pu['cond_Jdh']['median'])}, GCI {fmt(pu['gci'])}; cond(J) median "
            f"{fmt(pu['cond_J']['median'])}"
        )
    ui = summary.get("unit_invariance")
    if ui and ui["cond_J_ratio_mm_over_m"]:
        ratio = ui["cond_J_ratio_mm_over_m"]
        print(
            "unit invariance: cond(J_dh) max rel diff mm vs m "
            f"{fmt(ui['cond_Jdh_max_rel_diff_mm_vs_m'], 3)}; cond(J) mm/m ratio "
            f"{fmt(ratio['min'])}..{fmt(ratio['max'])}"
        )
    print(f"wrote {', '.join(summary['files'])} to {args.out}")
    if result.interrupted:
        print(
            "interrupted: partial results written (configurations not computed are marked "
            "'skipped')",
            file=sys.stderr,
        )
        return 143 if result.interrupted == "SIGTERM" else 130
    return 0


def parse_joint_ranges(items: Sequence[str], arm: SerialArm) -> dict[str, NDArray[np.float64]]:
    """``["shoulder_lift_joint=-2:0:41", "3=0.5:2.5:41"]`` -> name or index -> SI values."""
    axes = {}
    for item in items:
        key, sep, text = str(item).partition("=")
        if not sep or not key.strip():
            raise InputError(f"--joint {item!r}: write NAME=LOW:HIGH:COUNT")
        key = key.strip()
        name = (
            arm.joint_names[int(key) - 1] if key.isdigit() and 0 < int(key) <= arm.n_joints else key
        )
        kind = (
            "length"
            if name in arm.joint_names and arm.prismatic[arm.joint_names.index(name)]
            else "angle"
        )
        axes[key] = parse_range(text, kind, f"--joint {key}")
    return axes


def run(args: argparse.Namespace) -> int:
    _check(args)
    if is_serial_robot(args.model):
        return run_arm(args)
    reject_arm_options(args)
    if args.joint:
        raise InputError("--joint sweeps a serial arm's joints (--model erd:NAME)")
    check_bare_grid(args)
    design = design_texts(args, legacy=False)
    study = args.selection == "all"
    result = sweep(
        args.model,
        grid_overrides(args),
        parse_units(args.units),
        None if study else args.selection,
        args.engine,
        args.jobs,
        not args.no_progress,
        design=design,
        xacro_args=xacro_args_of(args),
        limits=limits_of(args),
        task=task_of(args),
        study_after=study,
        out=args.out if _chunked(args) else None,
        format=args.format,
        dask=args.dask,
        resume=args.resume,
        chunk_size=args.chunk_size,
    )
    summary = write_outputs(result, args.out)
    swept = not result.interrupted
    if study and swept:
        # the sweep's files are on disk before the selection study starts: a Ctrl-C there
        # keeps them
        add_selection_study(result, not args.no_progress)
        if not result.interrupted:
            summary = write_outputs(result, args.out)
    _print_summary(summary, result, args.out)
    if args.meshcat and not result.interrupted:
        clm = make_engine(  # the design's URDF where --set changes it
            "generic", "m", args.model, xacro_args_of(args), task_of(args), design=design
        )
        assert isinstance(clm, ClosedLoopModel)  # the generic engine, as asked
        builder, legend = sweep_scene(result, clm, args.meshcat_frames, args.color_by)
        deliver(builder, legend, args.html, "sweep")
    if result.interrupted:
        print(
            "interrupted during the selection study: the sweep's files are complete, the "
            "selection study was not written"
            if swept
            else "interrupted: partial results written (poses not computed are marked 'skipped')",
            file=sys.stderr,
        )
        return 143 if result.interrupted == "SIGTERM" else 130
    return 0
