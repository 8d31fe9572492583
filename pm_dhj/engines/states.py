"""Engines, results of a joint-space engine: :class:`ArmState` (data only).

A pose engine returns a :class:`~pm_dhj.kinematics.state.KinematicState`; an engine queried by
joint values (a serial arm, a closed-loop model's joint-space view) returns an
:class:`ArmState`, whose ``J`` is the platform twist per actuator rate.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from pm_dhj.core.readonly import freeze_fields


@dataclass(frozen=True)
class ArmState:
    """A serial arm at N configurations (lengths in the arm's unit, world axes).

    Attributes
    ----------
    pose : array (N, 6)
        End-effector frame ``x, y, z, rx, ry, rz`` (SciPy ``"XYZ"`` Euler angles, rad).
    q : array (N, n)
        Joint values (rad; prismatic joints in the length unit).
    points : array (N, m, 3)
        Offsets of the points from the frame origin, world axes.
    forward_jacobian : array (N, 6, n)
        ``J``: twist ``[v; w]`` of the frame origin, world axes, per joint rate.
    configurations : array (N, nq)
        Pinocchio configurations of the (SI) model, to draw the arm.
    limits : list of str, optional
        Per configuration, the joint limit or cone it violates ("" where none; None: not
        checked). A closed-loop model's joint-space view fills it.
    """

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    pose: np.ndarray
    q: np.ndarray
    points: np.ndarray
    forward_jacobian: np.ndarray
    configurations: np.ndarray
    reachable: np.ndarray
    problems: list
    constraint_singular: Optional[np.ndarray] = None
    limits: Optional[list] = None
    leak_tolerance: Optional[float] = None
    """As :attr:`KinematicState.leak_tolerance` (None: the default level)."""


__all__ = ["ArmState"]
