"""Mechanism: the data that describes a parallel manipulator, below what computes with it.

:class:`Task` is what a tree and its loops lack to be a parallel manipulator (actuators,
platform, points, motion, home); every reader produces one, :func:`pm_dhj.from_pinocchio`
takes one.
"""

from pm_dhj.mechanism.task import (
    DEFAULT_CLOSURE_TOLERANCE,
    ConeSpec,
    Loop,
    Origin,
    PointSpec,
    Task,
)

__all__ = ["DEFAULT_CLOSURE_TOLERANCE", "ConeSpec", "Loop", "Origin", "PointSpec", "Task"]
