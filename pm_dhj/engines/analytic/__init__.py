"""Engines, closed forms: batched engines of the bundled mechanisms.

They are kept apart from the generic URDF path so that the two can be compared in tests.
"""

from pm_dhj.engines.analytic.base import AnalyticModel
from pm_dhj.engines.analytic.gough_stewart import GoughStewart6UPS
from pm_dhj.engines.analytic.planar import Pm3RRR, Pm4RRR
from pm_dhj.engines.analytic.pm_2pus_2prs import Pm2PUS2PRS, Pm2RUS2RRS
from pm_dhj.engines.analytic.translational import Delta, Pm3UPU
from pm_dhj.engines.analytic.tzrxry import Pm3PRS, Pm3RPS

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
