"""Engines: the one interface every engine implements, and the results it returns.

An *engine* turns platform poses into what the DHJ stage needs: the solved pose, the actuated
joints, the platform points and the screw-based inverse Jacobian ``G^T``. Two implement it:

* the closed forms (:mod:`pm_dhj.engines.analytic`), batched NumPy, for testing and speed;
* the generic URDF engine (:class:`pm_dhj.formats.loader.ClosedLoopModel`): the loops are
  closed on Pinocchio's constraint models by continuation, many poses at once
  (:mod:`pm_dhj.kinematics.continuation`), and the screw layer
  (:mod:`pm_dhj.kinematics.screws`) builds ``G^T``.

Code outside an engine talks only to :class:`Engine`; it never asks which engine it has.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Protocol, Union, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.readonly import freeze_fields
from pm_dhj.kinematics.state import KinematicState


@dataclass(frozen=True)
class Poses:
    """Platform poses as an engine's input: ``values`` (N, 6) ``x, y, z, rx, ry, rz``
    (the engine's length unit, rad). A bare array given to :meth:`Engine.evaluate` means this
    for every engine whose :attr:`Capabilities.inputs` holds ``"poses"``."""

    values: NDArray[np.float64]

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", np.atleast_2d(np.asarray(self.values, dtype=float)))
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)


@dataclass(frozen=True)
class Actuators:
    """Actuated joint values as an engine's input: ``values`` (N, f) (the engine's length
    unit for prismatic joints, rad for revolute ones)."""

    values: NDArray[np.float64]

    def __post_init__(self) -> None:
        object.__setattr__(self, "values", np.atleast_2d(np.asarray(self.values, dtype=float)))
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)


Inputs = Union[Poses, Actuators]
"""What :meth:`Engine.evaluate` takes: poses or actuator values."""


@dataclass(frozen=True)
class Capabilities:
    """What an engine can do, declared (the callers read this, never ``hasattr``).

    Attributes
    ----------
    inputs : frozenset of str
        ``"poses"`` and/or ``"actuators"``: the :data:`Inputs` its ``evaluate`` takes.
    joint_space : bool
        True where ``J`` is the platform twist per actuator rate, queried by actuator values
        only (serial arms, a ``motion: joints`` platform).
    configurations : bool
        True where states carry the full joint configuration (the URDF engine).
    assembly_mode : bool
        True where the engine tells a configuration's assembly mode against the home's.
    differentiable : bool
        True where the loop closure is differentiated (:mod:`pm_dhj.differentiation`).
    jacobian_source : str
        How ``G^T`` is built: ``"closed form"``, ``"screws"`` or ``"loop-constraints"``.
    """

    inputs: frozenset = frozenset({"poses"})
    joint_space: bool = False
    configurations: bool = False
    assembly_mode: bool = False
    differentiable: bool = False
    jacobian_source: str = "closed form"


def as_inputs(inputs: Union[Inputs, ArrayLike], capabilities: Capabilities) -> Inputs:
    """``inputs`` as :class:`Poses` or :class:`Actuators`: a bare array is the engine's own
    kind (actuators for a joint-space engine, poses otherwise)."""
    if isinstance(inputs, (Poses, Actuators)):
        return inputs
    values = np.asarray(inputs, dtype=float)
    return Actuators(values) if capabilities.joint_space else Poses(values)



@runtime_checkable
class Engine(Protocol):
    """The interface of a kinematic engine (in the spirit of Pinocchio's ``BaseVisualizer``).

    An engine is an immutable description of one mechanism in one length unit; every
    evaluation returns new arrays and changes nothing in it.

    Attributes
    ----------
    name : str
        Human-readable name of the mechanism.
    kind : str
        ``"analytic"`` or ``"generic"``: reported in outputs, never branched on.
    source : str
        Where it came from (a URDF path or a bundled mechanism name), for reports.
    length_unit : str
        ``"m"`` or ``"mm"``: every length in and out is in it.
    motion : MotionType
        Independent and dependent twist components.
    n_actuated : int
    point_names : tuple of str
        The platform points of ``V_p``, numbered 1.. in selection specs.
    default_selection : str
        Extended selection spec used when none is given.
    home_pose : array (6,)
        Reference pose (length unit, rad).
    size : float
        Characteristic length of the mechanism (length unit): makes tolerances unit-free.
    continuation : bool
        True where the poses of a batch are solved numerically in order, each from its
        neighbour's solution (the first from a fixed path out of the home configuration): the
        result of a batch depends on that batch alone, and callers hand it poses that lie next
        to one another (a grid row).
    """

    # read-only members: an engine may hold them as fields, properties or cached properties
    @property
    def name(self) -> str: ...
    @property
    def kind(self) -> str: ...
    @property
    def source(self) -> Any: ...
    @property
    def length_unit(self) -> str: ...
    @property
    def motion(self) -> Any: ...  # MotionType (JointMotion for a joint-space task)
    @property
    def n_actuated(self) -> int: ...
    @property
    def point_names(self) -> tuple: ...
    @property
    def default_selection(self) -> Any: ...  # str
    @property
    def home_pose(self) -> Any: ...  # array (6,)
    @property
    def size(self) -> float: ...
    @property
    def continuation(self) -> bool: ...

    def evaluate(
        self,
        poses: Any,
        warm_start: Any = None,
        progress: Any = None,
        segments: Any = None,
    ) -> KinematicState:
        """Kinematic state at ``poses`` (N, 6); never raises for an unreachable pose.

        ``segments`` (lengths summing to N): runs of poses that continue one another, such as
        a sweep's rows; an engine that solves poses by continuation solves each run from its
        own seed (the others ignore it)."""

    @property
    def actuated_lengths(self) -> tuple:
        """Per actuator: True where ``q`` is a length (prismatic), False for an angle."""

    def pose_from_actuators(self, q_actuated: Any) -> np.ndarray:
        """Forward kinematics: the pose (6,) at actuated joint values ``q_actuated`` (f,)."""

    def recipe(self) -> Callable[[str], "Engine"]:
        """A picklable callable ``unit -> Engine`` that rebuilds this engine (worker processes)."""
