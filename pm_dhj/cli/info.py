"""CLI, ``pm-dhj info``: links, joints, loops, motion and mobility; a bundled one's parameters."""

from __future__ import annotations

import argparse
from typing import Any

from pm_dhj.cli.arm_options import reject_task
from pm_dhj.cli.options import (
    add_json_option,
    add_unit_option,
    add_xacro_option,
    task_of,
    xacro_args_of,
)
from pm_dhj.engines.generic import ClosedLoopModel
from pm_dhj.formats.robots import is_serial_robot, load_robot
from pm_dhj.io.jsonable import print_json
from pm_dhj.model.describe import describe
from pm_dhj.model.registry import MECHANISMS, BundledMechanism, load


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "info", help="links, joints, loops, actuation, motion and mobility of a URDF"
    )
    p.add_argument(
        "path", help="closed-loop URDF, xacro, MJCF (or Gepetto URDF + YAML), or erd:NAME"
    )
    add_unit_option(p)
    add_xacro_option(p)
    add_json_option(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> None:
    if is_serial_robot(args.path):
        return _run_arm(args)
    model = load(args.path, args.unit, xacro_args_of(args), task_of(args))
    assert isinstance(model, ClosedLoopModel)  # a serial robot took the branch above
    info = describe(model)
    entry = MECHANISMS.get(str(args.path))
    if entry is not None:  # a bundled name: its design parameters (pm-dhj model NAME --set)
        info["parameters"] = [
            {"name": p.name, "unit": p.unit, "default": p.default, "meaning": p.meaning}
            for p in entry.parameters
        ]
    if args.json:
        print_json(info)
        return
    print(f"{info['file']}: robot {info['name']!r}, lengths in {info['unit']}")
    print(f"links ({len(info['links'])}): {', '.join(info['links'])}")
    print(
        f"joints ({len(info['joints'])}, nv={info['nv']}): "
        + ", ".join(f"{j['name']} [{j['type']}]" for j in info["joints"])
    )
    for lp in info["loops"]:
        print(f"loop {lp['name']}: {lp['type']} between {lp['frames'][0]} and {lp['frames'][1]}")
    print(f"actuated: {', '.join(info['actuated'])}")
    if info["platform"]:
        print(
            f"platform: {info['platform']}, motion {info['motion']}, points "
            f"{', '.join(info['points'])}"
        )
    print(
        f"mobility: {info['mobility_check']} (nv {info['nv']} - rank of {info['constraint_rows']} "
        f"loop-constraint rows at the closed home configuration)"
    )
    _print_topology(info["topology"])
    if entry is not None:
        _print_parameters(entry)
    for w in info["warnings"]:
        print(f"warning: {w}")


def _print_parameters(entry: BundledMechanism) -> None:
    """The design parameters of a bundled mechanism (SI defaults), one a line."""
    print(f"design parameters (pm-dhj model {entry.name} --set NAME=VALUE):")
    width = max(len(p.name) for p in entry.parameters)
    for p in entry.parameters:
        print(f"  {p.name:{width}s}  {p.unit:6s}  {p.shown():12s}  {p.meaning}")


def _print_topology(topo):
    if topo is None:
        return
    if topo["G_source"] == "screws":
        for lb in topo["limbs"]:
            inner = f", internal loops {', '.join(lb['internal_loops'])}" * bool(
                lb["internal_loops"]
            )
            print(f"limb of {lb['actuated']}: closed by {lb['closure']}{inner}")
    else:
        print(
            f"G^T from the loop constraints (screw-free): the limbs do not decompose "
            f"({topo['not_decomposed_because']})"
        )
    if topo["form"] == "inverse":
        print("J_dh: inverse form (redundant actuation)")


def _run_arm(args):
    """``info erd:NAME``: the serial arm's file, frame, joints, points and selection."""
    reject_task(args, args.path)
    arm = load_robot(args.path, length_unit=args.unit)
    info: dict[str, Any] = {
        "model": arm.source,
        "urdf": str(arm.urdf),
        "unit": arm.length_unit,
        "frame": arm.frame,
        "joints": list(arm.joint_names),
        "reference_q": arm.q_reference,
        "points": dict(zip(arm.point_names, arm.points_in_frame)),
        "reach_m": arm.reach,
        "default_selection": arm.default_selection,
        "note": arm.usability,
    }
    if args.json:
        print_json(info)
        return
    print(f"{arm.source}: {arm.urdf}")
    print(f"end-effector frame {arm.frame}; joints ({arm.n_joints}): {', '.join(arm.joint_names)}")
    print(
        "points (frame axes, m): "
        + "; ".join(
            f"{n}={tuple(round(float(v), 6) for v in p)}" for n, p in info["points"].items()
        )
        + f"; reach {arm.reach:.4g} m; selection {arm.default_selection}; {arm.usability}"
    )
