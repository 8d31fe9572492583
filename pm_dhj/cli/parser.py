"""CLI, the parser class: light (no library import), so ``--version`` and ``--help`` are fast."""

from __future__ import annotations

import argparse
import re
from typing import Any, TypeAlias

Subcommands: TypeAlias = "argparse._SubParsersAction[argparse.ArgumentParser]"
"""What ``ArgumentParser.add_subparsers`` returns: each subcommand's ``add_parser(sub)`` adds
its parser to it (argparse names the class privately; this is its public face here)."""


class Parser(argparse.ArgumentParser):
    """argparse, with option values that start with '-' (``--rx -50deg:50deg:101``,
    ``--selection '-x@2; ...'``) read as values.

    argparse takes such a value for an unknown option unless it looks like a negative number;
    widening its negative-number pattern to any single-dash word that is no option of the
    parser makes it a value (registered options such as ``-o`` still match first).
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-[^-]")
