"""CLI, ``pm-dhj model``: write a bundled mechanism's closed-loop URDF (or MJCF)."""

from pathlib import Path

from ..model.registry import FORMATS, MECHANISMS, generate, geometry_values
from .options import add_geometry_options, geometry_of


def add_parser(sub):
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


def run(args):
    values = geometry_values(args.mechanism, **geometry_of(args))
    text = generate(args.mechanism, args.format, **values)
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    Path(args.output).write_text(text)
    shown = ", ".join(f"{k}={v:g} m" for k, v in values.items()) or "default geometry"
    print(f"wrote {args.output} ({args.mechanism} as {args.format}, {shown})")
