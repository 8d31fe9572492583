"""The old module of :class:`~pm_dhj.engines.generic.LoopArm`, the joint-space view."""

from pm_dhj.engines.generic import LoopArm

__all__ = ["LoopArm"]
