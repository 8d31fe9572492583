"""CLI, ``pm-dhj compare``: every Jacobian formulation at a pose or over a grid, in m and mm."""

from __future__ import annotations

import argparse
from typing import Optional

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
    add_grid_options,
    add_json_option,
    add_selection_option,
    add_set_option,
    design_texts,
    grid_from_args,
    task_of,
    xacro_args_of,
)
from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.units import check_bare_pose, check_bare_range, parse_pose
from pm_dhj.dhj.evaluate import require_task
from pm_dhj.formats.robots import is_serial_robot
from pm_dhj.io.jsonable import print_json
from pm_dhj.study.formulation_tables import (
    arm_formulations_table,
    formulations_table,
    summarize_formulations,
)
from pm_dhj.study.sweep import engine_recipe


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "compare", help="conventional vs dimensionally homogeneous formulations, m vs mm"
    )
    add_engine_options(p, geometry=False)
    add_set_option(p)
    p.add_argument(
        "--pose",
        default=None,
        help="one pose (z defaults to the home's); without it a grid "
        "over --rx/--ry around the home",
    )
    add_grid_options(p, rx="-30deg:30deg:7", ry="-30deg:30deg:7", y=None, z=None)
    add_selection_option(p)
    add_arm_options(p)
    add_json_option(p)
    p.set_defaults(func=run)


def poses_from_args(
    args: argparse.Namespace, home_si: NDArray[np.float64], size_si: Optional[float] = None
) -> NDArray[np.float64]:
    """SI poses (N, 6): ``--pose`` (missing z from the home) or the ``--rx/--ry/--y/--z`` grid;
    bare lengths (m) far from the model size ``size_si`` (m) are refused."""
    if size_si is not None:
        if args.pose:
            check_bare_pose(args.pose, size_si, "m", "--pose")
        for name in ("y", "z"):
            if getattr(args, name, None) is not None:
                check_bare_range(getattr(args, name), size_si, "m", f"--{name}")
    if args.pose:
        given = parse_pose(args.pose)
        return np.array(
            [[given.get(c, home_si[k] if c == "z" else 0.0) for k, c in enumerate(POSE_COORDS)]]
        )
    return grid_from_args(args, home_si).poses().reshape(-1, 6)


def _arm_table(args):
    reject_pm_options(args, "pose", "xacro_arg", "set")
    arm = arm_of(args)
    q = parse_q(args.q, arm)[None]
    return arm_formulations_table(arm, q, args.selection), q


def run(args: argparse.Namespace) -> None:
    if is_serial_robot(args.model):
        (table, selection, status), poses = _arm_table(args)
        args.pose = args.q or "reference"  # one configuration: reported like one pose
        args.engine = "serial"
    else:
        reject_arm_options(args)
        recipe = engine_recipe(
            args.model,
            args.engine,
            xacro_args_of(args),
            task_of(args),
            design=design_texts(args, legacy=False),
        )
        probe = require_task(recipe("m"))
        poses = poses_from_args(args, np.asarray(probe.home_pose, float), probe.size)
        table, selection, status = formulations_table(recipe, poses, args.selection)
    rows = summarize_formulations(table, status, arm=is_serial_robot(args.model))
    name = str(args.model or "2pus-2prs")
    if args.json:
        print_json(
            {
                "model": name,
                "engine": args.engine,
                "selection": selection,
                "n_poses": len(poses),
                "n_ok": int((status == "ok").sum()),
                "formulations": rows,
            }
        )
        return
    what = (
        "at the pose"
        if args.pose
        else f"over {len(poses)} poses ({int((status == 'ok').sum())} regular)"
    )
    value = "cond" if args.pose else "median cond"
    print(f"{name} ({args.engine}), selection {selection}, {what}")
    print(
        f"{'formulation':18s} {value + ' (m)':>16s} {value + ' (mm)':>16s}  unit-invariant  formula"
    )
    for r in rows:
        measured = r["unit_invariant_measured"]
        undefined = not np.isfinite(r["median_m"]) and not np.isfinite(r["median_mm"])
        verdict = (
            ("n/a (undefined)" if undefined else "n/a (singular)")
            if measured is None
            else "yes"
            if measured
            else f"NO ({r['max_rel_diff_mm_vs_m']:.2g})"
        )
        print(
            f"{r['formulation']:18s} {r['median_m']:16.6g} {r['median_mm']:16.6g}  {verdict:14s}  "
            f"{r['formula']}"
        )
