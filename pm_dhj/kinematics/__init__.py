"""Kinematics stage: the engine interface, loop closure, the screw layer and the closed forms.

Every engine turns poses into a :class:`KinematicState` holding ``G^T``; a serial arm
(:class:`SerialArm`) turns joint values into its frame Jacobian ``J``.
"""

from .analytic import AnalyticModel, GoughStewart6UPS, Pm2PUS2PRS, Pm2RUS2RRS, Pm3PRS, Pm3RPS
from .batched import close_at_pose
from .closure import close_at_actuators, close_loops
from .engine import ClosedFormIK, Engine, KinematicState
from .serial import ArmState, SerialArm

__all__ = [
    "AnalyticModel",
    "ArmState",
    "ClosedFormIK",
    "Engine",
    "GoughStewart6UPS",
    "KinematicState",
    "Pm2PUS2PRS",
    "Pm2RUS2RRS",
    "Pm3PRS",
    "Pm3RPS",
    "SerialArm",
    "close_at_actuators",
    "close_at_pose",
    "close_loops",
]
