"""CLI, shared options: the parser class and every option more than one subcommand takes."""

from __future__ import annotations

import argparse
from typing import Any, Optional

import numpy as np

from ..errors import InputError
from ..model.registry import DEFAULT_MECHANISM, ENGINE_KINDS, MECHANISMS
from ..study.grid import Grid
from ..units import LENGTH_SCALE, parse_range
from .parser import Parser  # noqa: F401  (the parser class, re-exported)

MODEL_HELP = (
    f"closed-loop URDF or xacro, or a bundled mechanism ({', '.join(MECHANISMS)}); "
    f"default {DEFAULT_MECHANISM}"
)


def add_engine_options(parser: argparse.ArgumentParser, geometry: Any = True) -> None:
    """``--engine``, ``--model`` and (closed forms only) ``--ra/--rb/--l/--h``."""
    parser.add_argument(
        "--engine",
        choices=ENGINE_KINDS,
        default="generic",
        help="generic: the URDF through Pinocchio (default); analytic: the closed form of "
        "a bundled mechanism",
    )
    parser.add_argument("--model", default=None, help=MODEL_HELP)
    add_xacro_option(parser)
    if geometry:
        add_geometry_options(parser, "analytic engine: ")


def add_xacro_option(parser: argparse.ArgumentParser) -> None:
    """``--xacro-arg`` and ``--task``: what completes a model file."""
    parser.add_argument(
        "--task",
        default=None,
        metavar="FILE",
        help="task file (YAML: platform, motion, points, selection, actuated, locked, "
        "fixed_base, home_q, closure_tolerance) for a model that lacks them, instead of "
        "<stem>.pm.yaml beside it",
    )
    parser.add_argument(
        "--xacro-arg",
        action="append",
        default=[],
        metavar="NAME:=VALUE",
        help="set an <xacro:arg> of a .xacro model (repeatable)",
    )


def task_of(args: argparse.Namespace) -> Any:
    """``--task FILE`` (None where not given or not an option of the command)."""
    return getattr(args, "task", None)


def xacro_args_of(args: argparse.Namespace) -> Any:
    """``--xacro-arg NAME:=VALUE`` options as a dict (an InputError names a malformed one)."""
    out = {}
    for item in getattr(args, "xacro_arg", None) or []:
        name, sep, value = item.partition(":=")
        if not sep or not name.strip():
            raise InputError(f"--xacro-arg {item!r}: write NAME:=VALUE, e.g. ra:=0.25")
        out[name.strip()] = value
    return out


def add_geometry_options(parser: argparse.ArgumentParser, prefix: str = "") -> None:
    """The architecture lengths of the bundled mechanisms (values with units, SI if bare)."""
    for name, what in (
        ("ra", "platform radius (e.g. 200mm)"),
        ("rb", "base radius (e.g. 450mm)"),
        ("l", "rod length (e.g. 687mm)"),
        ("h", "crank length of 2rus-2rrs (e.g. 200mm)"),
    ):
        parser.add_argument(f"--{name}", default=None, help=prefix + what)


def add_unit_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--unit",
        choices=tuple(LENGTH_SCALE),
        default="m",
        help="length unit of the model, the inputs and every output (default m)",
    )


def add_units_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--units",
        default="m,mm",
        help="comma-separated length units to run the study in (default m,mm)",
    )


def add_selection_option(parser: argparse.ArgumentParser, extra: Any = "") -> None:
    parser.add_argument(
        "--selection",
        default=None,
        help="extended selection spec, e.g. 'y@(1,3); z@1; z@2; z@3' (default: the "
        "model's)" + extra,
    )


def add_limits_option(parser: argparse.ArgumentParser, default: Any = "on") -> None:
    parser.add_argument(
        "--limits",
        choices=("on", "off"),
        default=default,
        help="joint limits: on = a pose outside a URDF <limit> (revolute, prismatic) or a "
        f"<pm:cone> gets the status 'limit'; off = ignored (default {default})",
    )


def limits_of(args: argparse.Namespace) -> Any:
    """``--limits`` as a bool (True where it is not an option of the command)."""
    return getattr(args, "limits", "on") == "on"


def add_json_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of text")


def add_progress_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def add_grid_options(
    parser: argparse.ArgumentParser, rx: str, ry: str, y: Optional[str], z: Optional[str]
) -> None:
    """``--rx/--ry/--y/--z`` with these defaults (``None``: the model's home value)."""
    home = "default: the model's home value"
    parser.add_argument(
        "--rx", default=rx, help=f"rx range start:stop:count or a value (default {rx})"
    )
    parser.add_argument(
        "--ry", default=ry, help=f"ry range start:stop:count or a value (default {ry})"
    )
    parser.add_argument(
        "--y", default=y, help=f"y range or value (default {y})" if y else f"y: {home}"
    )
    parser.add_argument(
        "--z", default=z, help=f"z range or value (default {z})" if z else f"z: {home}"
    )


def grid_from_args(args: argparse.Namespace, home: Any = None) -> Any:
    """The SI :class:`Grid` of ``--y/--z/--rx/--ry``; missing ``--y``/``--z`` from ``home`` (6,)."""

    def axis(name, kind, index):
        text = getattr(args, name)
        return parse_range(text, kind, f"--{name}") if text is not None else np.array([home[index]])

    return Grid(
        y=axis("y", "length", 1),
        z=axis("z", "length", 2),
        rx=axis("rx", "angle", 3),
        ry=axis("ry", "angle", 4),
    )


def geometry_of(args: argparse.Namespace) -> Any:
    """``--ra/--rb/--l/--h`` as keywords (``None`` where not given)."""
    return {k: getattr(args, k, None) for k in ("ra", "rb", "l", "h")}
