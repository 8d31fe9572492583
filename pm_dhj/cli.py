"""Command-line interface ``pm-dhj``.

Every error a user can cause ends in one line ``pm-dhj: error: ...`` and exit code 2, never a
traceback.
"""
import argparse
import json
import sys

import numpy as np

from . import commands
from .errors import PmDhjError


def _add_model_options(parser, engine_default="generic"):
    parser.add_argument("--engine", choices=("generic", "analytic"), default=engine_default,
                        help="generic: URDF + Pinocchio (default); analytic: closed-form 2PUS-2PRS")
    parser.add_argument("--model", default=None,
                        help="closed-loop URDF or bundled mechanism name (2pus-2prs, 2rus-2rrs, 3-prs, 3-rps, "
                             "6-ups); default 2pus-2prs")
    add_geometry_options(parser, "analytic engine: ")
    parser.add_argument("--unit", choices=("m", "mm"), default="m",
                        help="length unit of the model, the inputs and every output")


def add_geometry_options(parser, prefix=""):
    parser.add_argument("--ra", default=None, help=prefix + "platform radius (e.g. 200mm)")
    parser.add_argument("--rb", default=None, help=prefix + "base radius (e.g. 450mm)")
    parser.add_argument("--l", default=None, help=prefix + "rod length (e.g. 687mm)")
    parser.add_argument("--h", default=None, help=prefix + "crank length of 2rus-2rrs (e.g. 200mm)")


def _add_pose_options(parser):
    parser.add_argument("--pose", required=True,
                        help="e.g. y=0,z=150mm,rx=20deg,ry=-30deg; bare numbers are SI (m, rad)")
    parser.add_argument("--selection", default=None,
                        help="extended selection spec, e.g. 'y@(1,3); z@1; z@2; z@3'")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def build_parser():
    parser = argparse.ArgumentParser(prog="pm-dhj", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    jac = sub.add_parser("jacobian", help="G, J_a, S, J_dh and indices at one pose")
    _add_model_options(jac)
    _add_pose_options(jac)
    jac.add_argument("--allow-singular", action="store_true",
                     help="build an invalid selection anyway (e.g. the paper's printed S)")
    sel = sub.add_parser("selections", help="valid selection rows and square selections at a pose")
    _add_model_options(sel)
    _add_pose_options(sel)
    sel.add_argument("--top", type=int, default=None, help="list only the N best selections")
    commands.add_subcommands(sub)
    return parser


VALUE_OPTIONS = {"--pose", "--rx", "--ry", "--y", "--z", "--ra", "--rb", "--l", "--h", "--selection"}
"""Options whose values may start with '-' (``--rx -50deg:50deg:101``)."""


def _join_negative_values(argv):
    """argparse takes ``-50deg:...`` for an option; glue such values to their option."""
    out, i = [], 0
    while i < len(argv):
        if argv[i] in VALUE_OPTIONS and i + 1 < len(argv) and argv[i + 1].startswith("-"):
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(_join_negative_values(sys.argv[1:] if argv is None else list(argv)))
    try:
        return commands.run(args)
    except PmDhjError as exc:
        parser.exit(2, f"pm-dhj: error: {exc}\n")
    except OSError as exc:
        parser.exit(2, f"pm-dhj: error: {exc.filename or ''}: {exc.strerror or exc}\n")
    except KeyboardInterrupt:
        parser.exit(130, "pm-dhj: interrupted\n")


def to_jsonable(value):
    """Arrays -> nested lists; non-finite floats -> ``None`` (JSON has no inf/NaN)."""
    if isinstance(value, dict):
        return {k: to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, (float, np.floating)):
        return float(value) if np.isfinite(value) else None
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    return value


def print_json(obj, stream=None):
    json.dump(to_jsonable(obj), stream or sys.stdout, indent=1)
    (stream or sys.stdout).write("\n")


if __name__ == "__main__":
    sys.exit(main())
