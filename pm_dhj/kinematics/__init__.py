"""Kinematics stage: algorithms on a loaded mechanism, and the records they return.

Every algorithm takes the frozen record :class:`~pm_dhj.mechanism.Mechanism` as an argument
(as Pinocchio's algorithms take a ``Model``): loop closure (one batched damped Gauss-Newton,
:mod:`.newton`, for single and batched closure; Levenberg-Marquardt for the assembly,
:mod:`.assembly`), continuation, the screw layer ``G_a``/``G_c``, loop Jacobians, limits,
working modes. What they derive from a record once is kept beside it (:mod:`.cache`), never
on it. Imports nothing of pm_dhj but :mod:`pm_dhj.core` and :mod:`pm_dhj.mechanism`.

The engines that expose them to the DHJ stage live one floor up (:mod:`pm_dhj.engines`).
"""

from pm_dhj.kinematics.batched import close_at_pose
from pm_dhj.kinematics.closure import close_at_actuators, close_loops
from pm_dhj.kinematics.state import Actuation, ClosedFormIK, KinematicState

__all__ = [
    "Actuation",
    "ClosedFormIK",
    "KinematicState",
    "close_at_actuators",
    "close_at_pose",
    "close_loops",
]
