"""Mechanism, the parts a loaded mechanism is described by: limbs, joint limits, cones.

Plain frozen records (their arrays read-only, :mod:`pm_dhj.core.readonly`), built by the
builder (the build stage) from what the kinematics finds, and held by
:class:`~pm_dhj.mechanism.record.Mechanism`; nothing here computes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.readonly import freeze_fields, readonly


@dataclass(frozen=True)
class Limb:
    """One limb: its joints (ids, in tree order), their velocity indices, the loop closing it
    onto the platform and its internal loops.

    ``path`` (bool per ``idx_v``): the joint lies on the tree path from the base to the
    closure (only those move the closure point; the others are held by internal loops).
    ``internal_rows``: rows of the stacked loop residual of its internal loops.
    """

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    actuated: str
    joint_ids: tuple
    idx_v: tuple
    actuated_column: int
    loop: Optional[str] = None
    loop_index: Optional[int] = None
    platform_side: Optional[int] = None  # 0 or 1: which side of the loop is on the platform
    closure_kind: str = "rigid"
    path: Optional[tuple] = None
    internal_loops: tuple = ()
    internal_rows: tuple = ()

    @property
    def n_closure_twists(self) -> int:
        return 3 if self.closure_kind == "spherical" else 0

    @property
    def path_mask(self) -> NDArray[np.float64]:
        mask = np.ones(len(self.idx_v)) if self.path is None else np.array(self.path, float)
        return readonly(mask)


@dataclass(frozen=True)
class JointLimit:
    """A joint's position limits (model units: length unit or rad) at ``idx_q``; ``length``:
    a prismatic joint's."""

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    name: str
    idx_q: int
    lower: float
    upper: float
    length: bool


@dataclass(frozen=True)
class Cone:
    """A resolved cone: ``along`` in the frame of joint ``joint1``, ``axis`` in that of
    ``joint2`` (Pinocchio joint ids), half-angle in rad."""

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    name: str
    joint1: int
    along: np.ndarray
    joint2: int
    axis: np.ndarray
    half_angle: float


__all__ = ["Cone", "JointLimit", "Limb"]
