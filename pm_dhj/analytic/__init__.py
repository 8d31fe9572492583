"""Closed-form models of specific mechanisms, kept apart from the generic URDF path so that
the two can be compared in tests."""
from .gough_stewart import GoughStewart6UPS
from .pm_2pus_2prs import Pm2PUS2PRS, Pm2RUS2RRS
from .tzrxry import Pm3PRS, Pm3RPS

__all__ = ["Pm2PUS2PRS", "Pm2RUS2RRS", "Pm3PRS", "Pm3RPS", "GoughStewart6UPS"]
