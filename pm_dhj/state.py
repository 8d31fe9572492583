"""What an engine (analytic or generic) returns for a batch of poses."""
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class KinematicState:
    """Per-pose result of an engine, batched over N poses.

    Attributes
    ----------
    pose : array (N, 6)
        ``x, y, z, rx, ry, rz`` (model length unit, rad), dependent coordinates solved.
    reachable : bool array (N,)
    q : array (N, f)
        Actuated joint values (model length unit for prismatic joints).
    points : array (N, m, 3)
        Offsets ``a_i`` of the platform points from the platform centre, world axes.
    inverse_jacobian_t : array (N, 6, 6)
        ``G^T`` at the platform centre, actuation rows first; NaN where unreachable.
    problems : list of str
        One message per pose ("" where reachable).
    configurations : array (N, nq), optional
        Full joint configuration per pose (generic engine), e.g. to warm-start the next batch.
    """

    pose: np.ndarray
    reachable: np.ndarray
    q: np.ndarray
    points: np.ndarray
    inverse_jacobian_t: np.ndarray
    problems: list
    configurations: np.ndarray = None
