"""CLI: ``pm-dhj`` parses options, calls the library and prints; nothing in the library imports it.

Every error a user can cause ends in one line ``pm-dhj: error: ...`` and exit code 2, never a
traceback. Each subcommand is one module with ``add_parser(subparsers)``, dispatched by
argparse's ``set_defaults(func=...)``.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from typing import Optional, Sequence

from pm_dhj import __version__
from pm_dhj.cli.flags import flag_message
from pm_dhj.cli.parser import Parser
from pm_dhj.core.errors import PmDhjError, PmDhjWarning
from pm_dhj.core.processes import Terminated, sigterm_as_interrupt

COMMANDS = {
    "jacobian": "G, J_a, S, J_dh and indices at one pose",
    "selections": "valid selection rows and square selections at a pose",
    "sweep": "workspace sweep: condition-number maps, mm vs m, selections, report",
    "plot": "maps of a sweep's Parquet dataset, one slice of its grid at a time",
    "show": "Meshcat view of the PM at a pose, platform coloured by cond(J_dh)",
    "model": "generate a bundled mechanism's closed-loop URDF",
    "info": "links, joints, loops, actuation, motion and mobility of a URDF",
    "compare": "conventional vs dimensionally homogeneous formulations, m vs mm",
    "optimize": "design optimization on unit-free indices (modes grid, de, minimize, nsga2)",
    "robots": "list the robots of example-robot-data usable as --model erd:NAME",
    "accuracy": "accuracy budget: platform displacement for actuator resolutions, tolerances",
}
"""Subcommand -> its one-line help; each is the module ``pm_dhj.cli.<name>``, imported only
when it runs (``pm-dhj --version`` and ``pm-dhj --help`` import no library code)."""


def build_parser(only: Optional[str] = None, light: bool = False) -> argparse.ArgumentParser:
    """The ``pm-dhj`` parser: every subcommand's options (default), only those of ``only``
    (the others listed with their help), or none (``light``: names and help only)."""
    parser = Parser(
        prog="pm-dhj",
        description="Dimensionally homogeneous Jacobians (extended selection "
        "matrix) of parallel manipulators from closed-loop URDFs.",
    )
    parser.add_argument("--version", action="version", version=f"pm-dhj {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, text in COMMANDS.items():
        if light or (only is not None and name != only):
            sub.add_parser(name, help=text)
        else:
            importlib.import_module(f".{name}", __name__).add_parser(sub)
    return parser


def _parser_for(argv: Sequence[str]) -> argparse.ArgumentParser:
    """The parser ``argv`` needs: only its subcommand's options are built."""
    command = next((a for a in argv if not a.startswith("-")), None)
    if command in COMMANDS:
        return build_parser(only=command)
    return build_parser(light=True)


def _show_warning(message, category, filename, lineno, file=None, line=None):
    """pm_dhj's own warnings as one line ``pm-dhj: warning: ...``; others as Python shows them."""
    if issubclass(category, PmDhjWarning):
        print(f"pm-dhj: warning: {message}", file=sys.stderr)
    else:
        _PYTHON_SHOWWARNING(message, category, filename, lineno, file, line)


_PYTHON_SHOWWARNING = warnings.showwarning


def _worker_output(exc):
    """What worker processes wrote to stderr before the run failed, if anything."""
    text = getattr(exc, "worker_output", "")
    return f"pm-dhj: worker output:\n{text}\n" if text else ""


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run ``pm-dhj ARGV`` (default: the process arguments); returns the exit status, and a
    library error, an OS error or an interrupt exits with a one-line message."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = _parser_for(argv)
    args = parser.parse_args(argv)
    try:
        with sigterm_as_interrupt(), warnings.catch_warnings():
            warnings.showwarning = _show_warning
            warnings.simplefilter("always", PmDhjWarning)
            return args.func(args) or 0
    except PmDhjError as exc:
        parser.exit(2, f"pm-dhj: error: {flag_message(exc)}\n{_worker_output(exc)}")
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        parser.exit(2, f"pm-dhj: error: {where}{exc.strerror or exc}\n")
    except Terminated:
        parser.exit(143, "pm-dhj: terminated\n")
    except KeyboardInterrupt:
        parser.exit(130, "pm-dhj: interrupted\n")
