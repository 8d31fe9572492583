"""Kinematics stage, results: the records an engine returns for a batch of poses.

(:class:`KinematicState`, :class:`Actuation`, :class:`ClosedFormIK`); data only."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from pm_dhj.core.readonly import freeze_fields


@dataclass(frozen=True)
class Actuation:
    """Each actuator's input joint and limb at N poses (world axes, the engine's unit).

    Attributes
    ----------
    prismatic : bool array (n_a,)
    axis : array (N, n_a, 3)
        Unit axis ``u_i`` of the input joint.
    origin : array (N, n_a, 3)
        A point ``A_i`` on that axis.
    tip : array (N, n_a, 3)
        The crank tip ``C_i`` of a revolute input (NaN for a prismatic one).
    anchor : array (N, n_a, 3)
        ``a_i = B_i - p``: the limb's platform joint from the platform centre.
    force : array (N, n_a, 3), optional
        The transmission forces in closed form (see the attribute).
    centre : array (N, 3), optional
        The platform centre ``p`` in the frame of ``origin`` and ``tip`` (None: 0).
    """

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    prismatic: np.ndarray
    axis: np.ndarray
    origin: np.ndarray
    tip: np.ndarray
    anchor: np.ndarray
    force: Optional[np.ndarray] = None
    """The unit transmission forces (N, n_a, 3), where the engine knows them in closed form
    (along each leg or rod); None: derived from ``G^T``."""
    centre: Optional[np.ndarray] = None
    """The platform centre ``p`` (N, 3), in the frame of ``origin`` and ``tip``: ``B_i = p +
    a_i`` (None: ``origin`` and ``tip`` are offsets from ``p``)."""


@dataclass(frozen=True)
class KinematicState:
    """What an engine returns for a batch of N poses (lengths in the engine's unit).

    Attributes
    ----------
    pose : array (N, 6)
        ``x, y, z, rx, ry, rz`` (length unit, rad) with the dependent coordinates solved.
    reachable : bool array (N,)
    q : array (N, f)
        Actuated joint values (length unit for prismatic joints, rad for revolute ones).
    points : array (N, m, 3)
        Offsets ``a_i`` of the platform points from the platform centre, world axes.
    inverse_jacobian_t : array (N, 6, 6)
        ``G^T`` (seed eq. irk_std): actuation rows first, twist ``[v; w]`` at the platform
        centre, world axes; NaN where unreachable.
    problems : list of :class:`~pm_dhj.core.errors.Problem`
        One per pose ("" where reachable); ``limb`` / ``loop`` name the culprit.
    configurations : array (N, nq), optional
        Full joint configuration per pose where the engine has one (URDF engine), to draw the
        pose or to warm-start a later call.
    constraint_singular : bool array (N,), optional
        True where the constraint wrench system changes rank (URDF engine).
    limits : list of str, optional
        Per pose, the joint limit or cone it violates ("" where none; None: no limits known).
    actuation : Actuation, optional
        Each actuator's input joint and limb (the transmission indices' geometry); None
        where the engine has none (serial arms, the screw-free path).
    """

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    pose: np.ndarray
    reachable: np.ndarray
    q: np.ndarray
    points: np.ndarray
    inverse_jacobian_t: np.ndarray
    problems: list
    configurations: Optional[np.ndarray] = None
    constraint_singular: Optional[np.ndarray] = None
    inverse_singular: Optional[np.ndarray] = None
    """(N,) True where a limb's actuated twist lies in the span of its passive ones (URDF
    engine): an inverse (type I) singularity, where that limb gains a constraint, so that
    ``G_c`` is not unique and ``J_a`` loses rank; not a constraint singularity."""
    limits: Optional[list] = None
    actuation: Optional[Actuation] = None
    leak_tolerance: Optional[float] = None
    """Where the engine's loops are rounded: the unit-free level below which a dependent
    motion's leak into ``S V_p`` is the rounding's (None: the default)."""


@dataclass(frozen=True)
class ClosedFormIK:
    """Closed-form inverse kinematics of a batch of N poses, limbs ``i = 1..m``.

    Every array is batched: ``(N, ...)``; lengths in the model's unit, world axes.

    Attributes
    ----------
    pose : array (N, 6)
        Solved pose (dependent coordinates filled in).
    q : array (N, m)
        Actuated joint values.
    base : array (N, m, 3)
        Base joint centres ``A_i``.
    platform : array (N, m, 3)
        Platform joint centres ``B_i = p + a_i``.
    offsets : array (N, m, 3)
        ``a_i = R a'_i``, from the platform centre to ``B_i``.
    rod_start : array (N, m, 3) or None
        ``C_i``, where a rod of fixed length starts (slider or crank end), if the limb has one.
    reachable : bool array (N,)
    problems : list of Problem
    """

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    pose: np.ndarray
    q: np.ndarray
    base: np.ndarray
    platform: np.ndarray
    offsets: np.ndarray
    reachable: np.ndarray
    problems: list
    rod_start: Optional[np.ndarray] = None
