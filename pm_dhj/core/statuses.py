"""Statuses and singularity classes: the words a result gives each pose, as string enums.

Each member *is* its string (``Status.OK == "ok"``), so CSV, JSON and comparisons with plain
strings read exactly as before; the enum names the set and documents each word.
"""

import enum
import sys

if sys.version_info >= (3, 11):
    from enum import StrEnum
else:  # Python 3.10

    class StrEnum(str, enum.Enum):
        """:class:`enum.StrEnum` of Python 3.11: members are their strings."""

        def __str__(self) -> str:
            return str(self.value)


class Status(StrEnum):
    """What happened at a pose (``status`` of every result, CSV column and JSON key)."""

    OK = "ok"
    """The loops close, every index is defined."""
    SINGULAR = "singular"
    """``G^T`` or ``J_dh`` loses rank, or an inverse (type I) singularity."""
    UNREACHABLE = "unreachable"
    """The loops do not close (``problem`` names the limb)."""
    LIMIT = "limit"
    """The loops close but a joint limit or cone is violated."""
    CONSTRAINT_SINGULAR = "constraint-singular"
    """The constraint wrench system changes rank (``G_c`` undefined)."""
    INVALID_SELECTION = "invalid-selection"
    """The extended selection leaves dependent motion in or is singular."""
    SKIPPED = "skipped"
    """Not computed: the sweep was interrupted before this row."""
    ERROR = "error"
    """A worker failed on this row (``problem`` holds its message)."""


class Singularity(StrEnum):
    """The singularity class of a pose (``singularity``; :mod:`pm_dhj.dhj.transmission`)."""

    NONE = "none"
    INVERSE = "inverse"
    """Type I: an input twist reciprocal to its transmission wrench (ITI = 0)."""
    DIRECT = "direct"
    """Type II: ``[$_T; G_c]`` loses rank while ``G_c`` keeps it (OTI = 0)."""
    CONSTRAINT = "constraint"
    """``G_c`` loses rank: the platform gains a freedom its limbs should forbid."""


__all__ = ["Singularity", "Status", "StrEnum"]
