"""Engines: one interface (:class:`Engine`) and its implementations.

Each engine has one door, ``evaluate(Poses | Actuators)``, and declares its
:class:`Capabilities`.

* the closed forms of the bundled mechanisms (:mod:`pm_dhj.engines.analytic`);
* serial arms (:class:`SerialArm`) and the joint-space view of a closed-loop model
  (:class:`LoopArm`);
* the generic URDF engine, built by :mod:`pm_dhj.build` on the kinematics stage.
"""

from pm_dhj.engines.analytic import (
    AnalyticModel,
    Delta,
    GoughStewart6UPS,
    Pm2PUS2PRS,
    Pm2RUS2RRS,
    Pm3PRS,
    Pm3RPS,
    Pm3RRR,
    Pm3UPU,
    Pm4RRR,
)
from pm_dhj.engines.generic import ClosedLoopModel, LoopArm
from pm_dhj.engines.protocol import (
    Actuators,
    Capabilities,
    Engine,
    Inputs,
    Poses,
    as_inputs,
    capabilities_of,
)
from pm_dhj.engines.serial import SerialArm
from pm_dhj.engines.states import ArmState

__all__ = [
    "Actuators",
    "AnalyticModel",
    "ClosedLoopModel",
    "ArmState",
    "Capabilities",
    "Inputs",
    "Poses",
    "as_inputs",
    "capabilities_of",
    "Delta",
    "Engine",
    "GoughStewart6UPS",
    "LoopArm",
    "Pm2PUS2PRS",
    "Pm2RUS2RRS",
    "Pm3PRS",
    "Pm3RPS",
    "Pm3RRR",
    "Pm3UPU",
    "Pm4RRR",
    "SerialArm",
]
