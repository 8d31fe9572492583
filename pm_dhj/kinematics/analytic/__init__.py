"""Kinematics stage, closed forms: batched engines of the bundled mechanisms.

They are kept apart from the generic URDF path so that the two can be compared in tests.
"""

from .base import AnalyticModel
from .gough_stewart import GoughStewart6UPS
from .planar import Pm3RRR, Pm4RRR
from .pm_2pus_2prs import Pm2PUS2PRS, Pm2RUS2RRS
from .translational import Delta, Pm3UPU
from .tzrxry import Pm3PRS, Pm3RPS

__all__ = [
    "AnalyticModel",
    "Delta",
    "GoughStewart6UPS",
    "Pm2PUS2PRS",
    "Pm2RUS2RRS",
    "Pm3PRS",
    "Pm3RPS",
    "Pm3RRR",
    "Pm3UPU",
    "Pm4RRR",
]
