"""Build stage: a Pinocchio model, its loops and a task -> the frozen mechanism and its engine.

:func:`from_pinocchio` is the entry point every reader goes through
(:mod:`pm_dhj.build.closed_loop`); :func:`build_mechanism` makes the
:class:`~pm_dhj.mechanism.Mechanism` record (:mod:`.builder`: the steps; :mod:`.surgery`:
locked joints and the length unit; :mod:`.home`: the home assembly policy;
:mod:`.dead_point`: actuators that do not move the platform; :mod:`.mobility`: the mobility
and control checks; :mod:`.pinocchio_args`: the arguments checked at the door;
:mod:`.inputs`: the rebuild recipe) and :func:`build_engine` wraps it in the generic engine
(:class:`~pm_dhj.engines.generic.ClosedLoopModel`). It may import core, mechanism,
kinematics and engines.
"""

from pm_dhj.build.builder import build_engine, build_mechanism
from pm_dhj.build.closed_loop import ClosedLoopModel, from_pinocchio, mobility

__all__ = ["ClosedLoopModel", "build_engine", "build_mechanism", "from_pinocchio", "mobility"]
