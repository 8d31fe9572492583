"""CLI: ``pm-dhj`` parses options, calls the library and prints; nothing in the library imports it.

Every error a user can cause ends in one line ``pm-dhj: error: ...`` and exit code 2, never a
traceback. Each subcommand is one module with ``add_parser(subparsers)``, dispatched by
argparse's ``set_defaults(func=...)``.
"""

import sys
import warnings

from .. import __version__
from ..errors import PmDhjError, PmDhjWarning
from ..processes import Terminated, sigterm_as_interrupt
from . import compare, info, jacobian, model, optimize, robots, selections, show, sweep
from .options import Parser

SUBCOMMANDS = (jacobian, selections, sweep, show, model, info, compare, optimize, robots)


def build_parser():
    parser = Parser(
        prog="pm-dhj",
        description="Dimensionally homogeneous Jacobians (extended selection "
        "matrix) of parallel manipulators from closed-loop URDFs.",
    )
    parser.add_argument("--version", action="version", version=f"pm-dhj {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in SUBCOMMANDS:
        module.add_parser(sub)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """pm_dhj's own warnings as one line ``pm-dhj: warning: ...``; others as Python shows them."""
    if issubclass(category, PmDhjWarning):
        print(f"pm-dhj: warning: {message}", file=sys.stderr)
    else:
        _PYTHON_SHOWWARNING(message, category, filename, lineno, file, line)


_PYTHON_SHOWWARNING = warnings.showwarning


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(sys.argv[1:] if argv is None else list(argv))
    try:
        with sigterm_as_interrupt(), warnings.catch_warnings():
            warnings.showwarning = _show_warning
            warnings.simplefilter("always", PmDhjWarning)
            return args.func(args) or 0
    except PmDhjError as exc:
        parser.exit(2, f"pm-dhj: error: {exc}\n")
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        parser.exit(2, f"pm-dhj: error: {where}{exc.strerror or exc}\n")
    except Terminated:
        parser.exit(143, "pm-dhj: terminated\n")
    except KeyboardInterrupt:
        parser.exit(130, "pm-dhj: interrupted\n")
