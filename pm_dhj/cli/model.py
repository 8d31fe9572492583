"""CLI, ``pm-dhj model NAME``: a bundled mechanism's URDF (or MJCF) with its design set.

``--set NAME=VALUE`` sets a design parameter; ``pm-dhj model NAME --help`` lists NAME's.
"""

from __future__ import annotations

import argparse

from pm_dhj.cli.options import add_geometry_options, design_epilog, design_texts
from pm_dhj.core.errors import InputError
from pm_dhj.io.atomic import atomic_write_text, check_output_file
from pm_dhj.model.registry import FORMATS, MECHANISMS, generate, mechanism


def add_parser(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """``model`` with one sub-parser per bundled mechanism (its own parameters in its help)."""
    p = sub.add_parser(
        "model",
        help="generate a bundled mechanism's closed-loop URDF",
        description="Write a bundled mechanism's closed-loop URDF (or MJCF) with your design "
        "parameters: pm-dhj model NAME --help lists NAME's.",
    )
    _add_file_options(p, None, "urdf")
    names = p.add_subparsers(dest="mechanism", metavar="MECHANISM", title="bundled mechanisms")
    names.required = True
    for name, entry in MECHANISMS.items():
        m = names.add_parser(
            name,
            help=entry.closed_form.name.replace(" (analytic)", ""),
            description=f"Write the closed-loop URDF (or MJCF) of the bundled {name}.",
            epilog=design_epilog(entry),
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        _add_file_options(m, argparse.SUPPRESS, argparse.SUPPRESS)  # given before NAME: stand
        add_geometry_options(m, entry=entry)
        m.set_defaults(func=run)
    p.set_defaults(func=run)


def _add_file_options(p: argparse.ArgumentParser, output: object, format: object) -> None:
    """``-o/--output`` (required: checked in :func:`run`) and ``--format``, on ``model`` and
    on each mechanism's parser (either place works)."""
    p.add_argument("-o", "--output", default=output, help="file to write (required)")
    p.add_argument(
        "--format",
        choices=FORMATS,
        default=format,
        help="urdf: closed-loop URDF (default); mjcf: MuJoCo XML with <equality> loops",
    )


def run(args: argparse.Namespace) -> None:
    """Write the file: ``wrote FILE (NAME as FORMAT, l2=0.48 m)``."""
    if args.output is None:
        raise InputError(f"-o/--output: give the file to write, e.g. -o {args.mechanism}.urdf")
    check_output_file(args.output, "output", new_folders=True)
    entry = mechanism(args.mechanism)
    texts = design_texts(args) or {}
    for name in texts:
        if name not in entry.parameter_names:
            flag = f"--{name}" if getattr(args, name, None) is not None else f"--set {name}"
            raise InputError(
                f"{flag} does not apply to {entry.name} (its parameters: "
                f"{', '.join(entry.parameter_names)})"
            )
    values = entry.design_values(texts)
    text = generate(entry.name, args.format, design=values)
    atomic_write_text(args.output, text)
    shown = ", ".join(f"{k}={entry.parameter(k).shown(v)}" for k, v in values.items())
    print(f"wrote {args.output} ({entry.name} as {args.format}, {shown or 'default geometry'})")
