"""CLI, ``pm-dhj robots``: the serial arms of the installed example-robot-data, by ``erd:`` name."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from pm_dhj.cli.options import add_json_option
from pm_dhj.formats.robots import robot_rows
from pm_dhj.io.jsonable import print_json

if TYPE_CHECKING:  # annotations only
    from pm_dhj.cli.parser import Subcommands


def add_parser(sub: Subcommands) -> None:
    p = sub.add_parser(
        "robots", help="list the robots of example-robot-data usable as --model erd:NAME"
    )
    add_json_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> None:
    rows = robot_rows()
    if args.json:
        print_json(
            [
                {"model": f"erd:{n}", "frame": f, "joints": k, "note": note, "urdf": str(u)}
                for n, f, k, note, u in rows
            ]
        )
        return
    print(f"{'model':34s} {'end-effector frame':26s} {'joints':>6s}  note")
    for name, frame, joints, note, _ in rows:
        print(f"{'erd:' + name:34s} {frame:26s} {joints:6d}  {note}")
    usable = sum(note == "ok" for *_, note, _ in rows)
    print(f"{usable} of {len(rows)} give a full 6-DoF end-effector twist (note 'ok')")
