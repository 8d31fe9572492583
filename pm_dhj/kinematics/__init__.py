"""Kinematics stage: algorithms on a loaded mechanism, and the records they return.

Loop closure, continuation, the screw
layer ``G_a``/``G_c``, loop Jacobians, limits, working modes) and the records they return.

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
