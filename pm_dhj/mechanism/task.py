"""Mechanism, the task: what a tree and its loops lack to be a parallel manipulator.

Plain frozen records (SI: m, rad), shared by every reader (:mod:`pm_dhj.formats`) and by
:func:`pm_dhj.from_pinocchio`; nothing here computes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Optional

import numpy as np

CLOSURE_TOLERANCE = 1e-10
"""Closure tolerance, unit-free: on length residuals divided by the model size (1e-10 model
sizes; 6.9e-11 m for the bundled 2PUS-2PRS), on angle residuals in rad. The same in every
length unit, so a pose closes (or not) in m and in mm alike."""
DEFAULT_CLOSURE_TOLERANCE = CLOSURE_TOLERANCE
"""Default ``closure_tolerance``: 1e-10 model sizes (unit-free)."""


@dataclass(frozen=True)
class PointSpec:
    name: str
    frame: str
    xyz: tuple


@dataclass(frozen=True)
class ConeSpec:
    """A cone limit of a spherical or universal joint: the angle between ``along`` (in
    ``link1``'s frame, e.g. the rod) and ``axis`` (in ``link2``'s, e.g. the platform normal)
    stays within ``half_angle`` (rad)."""

    name: str
    link1: str
    along: tuple
    link2: str
    axis: tuple
    half_angle: float


@dataclass(frozen=True)
class Task:
    """What a tree and its loops lack to be a parallel manipulator (SI: m, rad).

    Attributes
    ----------
    actuated : tuple of str
        Actuated joint names (1-DoF joints).
    platform : str, optional
        Link or frame of the platform (end body); None: the model is only inspected.
    points : tuple of PointSpec
        Platform points: name, frame, xyz in that frame.
    motion : str, optional
        Motion type (``TyTzRxRy``), or ``"joints"`` (or None) for a platform queried by
        joint values only.
    selection : str, optional
        Default extended selection.
    home_pose : tuple of 6 floats, optional
        Home pose ``x..rz`` of the platform.
    home_q : mapping
        Joint name -> value (a number, or a list of ``nq`` numbers): the start of the
        assembly, and the value a locked joint is held at.
    locked : tuple of str
        Joints held at their home values (springs, a gripper, a base joint).
    fixed_base : bool
        Remove the root's free joint (the base is fixed at its home placement).
    closure_tolerance : float
        Loop closure tolerance, in model sizes (default 1e-10).
    cones : tuple
        Cone limits (:class:`~pm_dhj.formats.urdf_loops.ConeSpec`).
    inferred : bool
        True where the reader inferred ``actuated`` (an MJCF's ``<actuator>``, every 1-DoF
        joint of an SDF) rather than the user naming it: only then is an actuator that does
        not move the platform at the home left out (a gripper's motor).
    """

    actuated: tuple = ()
    platform: Optional[str] = None
    points: tuple = ()
    motion: Optional[str] = None
    selection: Optional[str] = None
    home_pose: Optional[tuple] = None
    home_q: Mapping = field(default_factory=dict)
    locked: tuple = ()
    fixed_base: bool = False
    closure_tolerance: float = DEFAULT_CLOSURE_TOLERANCE
    cones: tuple = ()
    inferred: bool = False


@dataclass(frozen=True)
class Origin:
    """Where a model came from (set by the readers): the file, its visual model, the
    reader's warnings, the joints whose Pinocchio bounds are limits, the reader's start
    configuration (MJCF ``qpos0``) and how to load it again."""

    path: Optional[Path] = None
    visual_model: Any = None
    warnings: tuple = ()
    limited: tuple = ()
    q_start: Optional[np.ndarray] = None
    xacro_args: Optional[dict] = None
    task_file: Optional[Path] = None
    reload: Optional[Callable] = None
    """A picklable ``unit -> engine`` that reads the file again (worker processes, units)."""


@dataclass(frozen=True)
class Loop:
    name: str
    kind: str
    frames: tuple
    joints: tuple
