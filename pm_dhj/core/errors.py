"""Typed errors and per-pose problems of pm_dhj: every failure names its culprit as data.

Every error a user can provoke derives from :class:`PmDhjError`, so a caller (or the CLI)
catches one class and prints a one-line message that names the offending thing. The fields
(``limb``, ``loop``, ``row``, ...) carry the culprit, so no caller parses a message.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Optional

if TYPE_CHECKING:  # annotations only: importing the errors loads no NumPy
    import numpy as np
    from numpy.typing import NDArray

MAX_MESSAGE = 2000
"""Longest error message shown: a user's value quoted in full could be megabytes."""


class PmDhjError(Exception):
    """Base class of every error pm_dhj raises on bad input or an impossible request.

    Its text is cut to :data:`MAX_MESSAGE` characters (a quoted value of a user's file or
    option can be arbitrarily long).
    """

    def __str__(self):
        text = super().__str__()
        if len(text) <= MAX_MESSAGE:
            return text
        return f"{text[: MAX_MESSAGE - 40]}... ({len(text):,} characters)"


class InputError(PmDhjError, ValueError):
    """A malformed value given by the user (pose string, unit, range, option).

    ``param`` names the API parameter (or parameters, a tuple) at fault, e.g. ``"out"``; the
    message spells it as in a call, ``out='sweep_out': ...``. The command line shows its own
    flag there instead (:mod:`pm_dhj.cli.flags`), so neither reads about the other's names.

    >>> InputError("seed=-1: give a whole number", param="seed").param
    'seed'
    """

    def __init__(self, message: str = "", param: "str | tuple[str, ...] | None" = None) -> None:
        super().__init__(message)
        self.param = param


class Problem(str):
    """Why one pose of a batch failed, in words, with the culprit as fields.

    ``limb`` is the 1-based limb, ``loop`` the loop name, ``row`` the 1-based selection row,
    ``rows`` the selection rows that are jointly dependent (each ``None`` where it does not
    apply). It is a ``str``, so it prints and compares as
    its text.

    >>> p = Problem("limb 2: rod too short", limb=2)
    >>> p, p.limb
    ('limb 2: rod too short', 2)
    """

    limb: "int | None"
    loop: "str | None"
    row: "int | None"
    rows: "tuple[int, ...] | None"

    def __new__(cls, text, limb=None, loop=None, row=None, rows=None):
        out = super().__new__(cls, text)
        out.limb, out.loop, out.row, out.rows = limb, loop, row, rows
        return out


class UnreachablePoseError(PmDhjError):
    """The pose cannot be reached; ``limb`` names the limb (1-based) that cannot close."""

    def __init__(
        self, message: str, limb: Optional[int] = None, pose: Optional[NDArray[np.float64]] = None
    ) -> None:
        super().__init__(message)
        self.limb = limb
        self.pose = pose


class SelectionError(PmDhjError, ValueError):
    """An extended selection matrix that is malformed, leaves dependent motion in, or is singular.

    ``row`` is the 1-based row of the selection spec at fault (``None`` if the rows are
    jointly dependent; then ``rows`` lists them).
    """

    def __init__(
        self, message: str, row: Optional[int] = None, rows: Optional[tuple[int, ...]] = None
    ) -> None:
        super().__init__(message)
        self.row = row
        self.rows = rows


class ModelError(PmDhjError):
    """A model file (URDF, loop declaration, YAML) that cannot be used; names file and element."""


class ClosureError(PmDhjError):
    """Loop closure did not converge: the final residual (model units), the loop and its limb."""

    def __init__(
        self,
        message: str,
        residual: Optional[NDArray[np.float64]] = None,
        loop: Optional[str] = None,
        limb: Optional[int] = None,
    ) -> None:
        super().__init__(message)
        self.residual = residual
        self.loop = loop
        self.limb = limb

    def problem(self) -> Problem:
        """This failure as the :class:`Problem` of one pose of a batch."""
        return Problem(str(self), limb=self.limb, loop=self.loop)


class PmDhjWarning(UserWarning):
    """Base class of pm_dhj's warnings (the CLI prints them as ``pm-dhj: warning: ...``)."""


class OutputWarning(PmDhjWarning):
    """Something in an output folder was kept or moved aside instead of being overwritten."""
