"""CLI, ``pm-dhj selections``: valid selection rows and square selections at a pose."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from pm_dhj.cli.arm_options import add_arm_options, arm_of, parse_q, reject_pm_options
from pm_dhj.cli.jacobian import add_pose_option, engine_and_pose, parse_actuated
from pm_dhj.cli.options import add_engine_options, add_json_option, add_unit_option
from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.errors import InputError
from pm_dhj.dhj.enumerate import arm_selections_at, selections_at
from pm_dhj.formats.robots import is_serial_robot
from pm_dhj.io.jsonable import print_json

if TYPE_CHECKING:  # annotations only
    from pm_dhj.cli.parser import Subcommands


def add_parser(sub: Subcommands) -> None:
    p = sub.add_parser("selections", help="valid selection rows and square selections at a pose")
    add_engine_options(p)
    add_unit_option(p)
    add_pose_option(p)
    add_arm_options(p)
    add_json_option(p)
    p.add_argument("--top", type=int, default=None, help="list only the N best selections")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> None:
    if args.top is not None and args.top < 1:
        raise InputError(f"--top must be at least 1, got {args.top}")
    if is_serial_robot(args.model):
        reject_pm_options(args, "pose", "xacro_arg", "ra", "rb", "l", "h")
        arm = arm_of(args, args.unit)
        found = arm_selections_at(arm, parse_q(args.q, arm))
    else:
        engine, pose = engine_and_pose(args)
        if pose is None:
            solved = engine.pose_from_actuators(parse_actuated(args.q, engine))
            pose = dict(zip(POSE_COORDS, solved))
        found = selections_at(engine, pose)
    selections, total = found["selections"], len(found["selections"])
    if args.top:
        selections = selections[: args.top]
    if args.json:
        print_json(
            {
                "pose": dict(zip(POSE_COORDS, found["pose"])),
                "unit": args.unit,
                "rows": found["rows"],
                "note": found["note"],
                "selections": [{k: v for k, v in s.items() if k != "rows"} for s in selections],
            }
        )
        return
    print(f"valid rows ({len(found['rows'])}): " + "; ".join(found["rows"]))
    if found["note"]:
        print(found["note"])
    shown = f", best {len(selections)} by cond(J_dh)" if len(selections) < total else ""
    print(
        f"valid square selections: {total}{shown}"
        + (" (pose is singular: no cond)" if found["singular"] else "")
    )
    for s in selections:
        cond = f"{s['cond_Jdh']:12.6g}" if "cond_Jdh" in s else ""
        print(f"{cond}  {s['selection']}")
