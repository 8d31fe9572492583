"""CLI, ``pm-dhj model``: write a bundled mechanism's closed-loop URDF (or MJCF)."""

from __future__ import annotations

import argparse
from typing import Any

from pm_dhj.cli.options import add_geometry_options, geometry_of
from pm_dhj.io.atomic import atomic_write_text, check_output_file
from pm_dhj.model.registry import FORMATS, MECHANISMS, generate, geometry_values


def add_parser(sub: Any) -> None:
    p = sub.add_parser("model", help="generate a bundled mechanism's closed-loop URDF")
    p.add_argument("mechanism", choices=tuple(MECHANISMS), help="bundled mechanism")
    add_geometry_options(p)
    p.add_argument("-o", "--output", required=True, help="file to write")
    p.add_argument(
        "--format",
        choices=FORMATS,
        default="urdf",
        help="urdf: closed-loop URDF (default); mjcf: MuJoCo XML with <equality> loops",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> None:
    check_output_file(args.output, "output", new_folders=True)
    values = geometry_values(args.mechanism, **geometry_of(args))
    text = generate(args.mechanism, args.format, **values)
    atomic_write_text(args.output, text)
    shown = ", ".join(f"{k}={v:g} m" for k, v in values.items()) or "default geometry"
    print(f"wrote {args.output} ({args.mechanism} as {args.format}, {shown})")
