"""Kinematics stage: the joint coupling constraint (moved to :mod:`pm_dhj.mechanism.coupling`:
it is one of the constraint models a :class:`~pm_dhj.mechanism.Mechanism` holds)."""

from pm_dhj.mechanism.coupling import CouplingData, JointCoupling, is_coupling

__all__ = ["CouplingData", "JointCoupling", "is_coupling"]
