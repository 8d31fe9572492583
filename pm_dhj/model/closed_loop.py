"""The old name of the closed-loop builder's public face (:mod:`pm_dhj.build`)."""

from pm_dhj.build.closed_loop import ClosedLoopModel, Task, from_pinocchio, mobility

__all__ = ["ClosedLoopModel", "Task", "from_pinocchio", "mobility"]
