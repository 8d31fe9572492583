"""Mechanism: the data that describes a parallel manipulator, below what computes with it.

:class:`Task` is what a tree and its loops lack to be a parallel manipulator (actuators,
platform, points, motion, home); every reader produces one, :func:`pm_dhj.from_pinocchio`
takes one. :class:`Mechanism` is the loaded mechanism as a frozen record (built by the
build stage, read by :mod:`pm_dhj.kinematics`, wrapped by the generic engine);
:mod:`.parts` holds the records it is made of (limbs, joint limits, cones) and
:mod:`.coupling` the joint-coupling constraint model. Imports nothing of pm_dhj but
:mod:`pm_dhj.core`.
"""

from pm_dhj.mechanism.coupling import JointCoupling, is_coupling
from pm_dhj.mechanism.parts import Cone, JointLimit, Limb
from pm_dhj.mechanism.record import Mechanism, length_q_mask
from pm_dhj.mechanism.task import (
    DEFAULT_CLOSURE_TOLERANCE,
    ConeSpec,
    Loop,
    Origin,
    PointSpec,
    Task,
)

__all__ = [
    "DEFAULT_CLOSURE_TOLERANCE",
    "Cone",
    "ConeSpec",
    "JointCoupling",
    "JointLimit",
    "Limb",
    "Loop",
    "Mechanism",
    "Origin",
    "PointSpec",
    "Task",
    "is_coupling",
    "length_q_mask",
]
