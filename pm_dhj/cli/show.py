"""CLI, ``pm-dhj show``: a Meshcat view of the PM at a pose, platform coloured by cond(J_dh)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Callable, Optional

from pm_dhj.cli.arm_options import (
    add_arm_options,
    arm_of,
    parse_q,
    reject_arm_options,
    reject_pm_options,
)
from pm_dhj.cli.jacobian import parse_actuated
from pm_dhj.cli.options import (
    MODEL_HELP,
    add_selection_option,
    add_xacro_option,
    task_of,
    xacro_args_of,
)
from pm_dhj.core.errors import InputError
from pm_dhj.core.units import check_bare_pose, parse_pose, pose_vector
from pm_dhj.engines.generic import ClosedLoopModel
from pm_dhj.formats.robots import is_serial_robot
from pm_dhj.io.atomic import check_output_file
from pm_dhj.model.registry import load
from pm_dhj.viz.colours import COLOR_BY, parse_cond_range
from pm_dhj.viz.drawing import actuated_scene, arm_scene, pose_scene
from pm_dhj.viz.page import RecordingWindow, write_html
from pm_dhj.viz.server import LocalMeshcatServer, serve_until_interrupted

if TYPE_CHECKING:  # annotations only
    from pm_dhj.cli.parser import Subcommands
    from pm_dhj.core.annotations import PathLike


def add_parser(sub: Subcommands) -> None:
    p = sub.add_parser(
        "show", help="Meshcat view of the PM at a pose, platform coloured by cond(J_dh)"
    )
    p.add_argument("--model", default=None, help=MODEL_HELP)
    add_xacro_option(p)
    p.add_argument(
        "--pose",
        default=None,
        help="PM pose (required for a PM), e.g. y=0,z=150mm,rx=20deg,ry=-30deg (bare numbers SI)",
    )
    add_arm_options(p)
    add_selection_option(p)
    p.add_argument("--html", default=None, help="write a self-contained page instead of serving")
    p.add_argument(
        "--cond-range",
        default="1:1000",
        help="colour bar range LOW:HIGH (log scale, default 1:1000)",
    )
    add_color_by_option(p)
    p.set_defaults(func=run)


def add_color_by_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--color-by",
        choices=COLOR_BY,
        default="cond",
        help="cond: colour by cond(J_dh) (default); lti: by the local transmission index, "
        "drawn as 1/LTI on the same scale",
    )


def deliver(
    builder: Callable[..., None], legend: str, html_path: Optional[PathLike], what: str
) -> None:
    """Write ``html_path`` from a recorded scene, or serve it live until interrupted."""
    if html_path is not None:
        window = RecordingWindow()
        builder(window)
        write_html(html_path, window, legend)
        print(
            f"wrote {html_path} (self-contained; open it in a browser, also offline from file://)"
        )
        return
    with LocalMeshcatServer(legend=legend) as server:
        builder(server.window)
        serve_until_interrupted(
            server,
            f"meshcat viewer ({what}): {server.web_url}\n"
            f"meshcat server pid {server.process.pid}; Ctrl-C to stop",
        )


def check_html(path: PathLike) -> None:
    """``--html`` names a new file or a regular one when given (an empty name would silently
    serve instead; a FIFO or a device would be replaced)."""
    if path is not None and not str(path).strip():
        raise InputError("--html: the file name is empty; give e.g. --html view.html")
    if path is not None:
        check_output_file(path, "html")


def run(args: argparse.Namespace) -> None:
    check_html(args.html)
    scale = parse_cond_range(args.cond_range)
    if is_serial_robot(args.model):
        reject_pm_options(args, "pose", "xacro_arg")
        arm = arm_of(args)
        q = parse_q(args.q, arm)
        builder, legend, cond, status = arm_scene(arm, q, args.selection, scale, args.q or "ref")
        print(f"cond(J_dh) = {cond:.6g} ({status})", flush=True)
        return deliver(builder, legend, args.html, "arm")
    reject_arm_options(args, allow_q=True)
    if (args.pose is None) == (args.q is None):
        raise InputError(
            "give --pose or --q for a parallel manipulator (e.g. --pose z=150mm, or --q with "
            "one value per actuated joint)"
        )
    clm = load(args.model, xacro_args=xacro_args_of(args), task=task_of(args))
    assert isinstance(clm, ClosedLoopModel)  # a serial robot is drawn by its own branch
    if args.q is not None:
        builder, legend, cond, status = actuated_scene(
            clm, parse_actuated(args.q, clm), args.selection, scale, args.q, args.color_by
        )
    else:
        check_bare_pose(args.pose, clm.size, clm.length_unit, "--pose")
        builder, legend, cond, status = pose_scene(
            clm,
            pose_vector(parse_pose(args.pose)),
            args.selection,
            scale,
            args.pose,
            args.color_by,
        )
    label = "1/LTI" if args.color_by == "lti" else "cond(J_dh)"
    print(f"{label} = {cond:.6g} ({status})", flush=True)
    deliver(builder, legend, args.html, "pose")
