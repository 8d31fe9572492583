"""Engines: the one interface every engine implements, its one door and what it declares.

An *engine* turns platform poses (or actuator values) into what the DHJ stage needs: the
solved pose, the actuated joints, the platform points and the screw-based inverse Jacobian
``G^T`` (or, queried by joint values, the forward Jacobian ``J``). They are:

* the closed forms (:mod:`pm_dhj.engines.analytic`), batched NumPy, for testing and speed;
* serial arms (:class:`~pm_dhj.engines.serial.SerialArm`), queried by joint values;
* the generic URDF engine (``ClosedLoopModel``): the loops are closed on Pinocchio's
  constraint models by continuation, many poses at once
  (:mod:`pm_dhj.kinematics.continuation`), and the screw layer
  (:mod:`pm_dhj.kinematics.screws`) builds ``G^T``.

Each has one door, :meth:`Engine.evaluate`, which takes :class:`Poses`, :class:`Actuators` or
a bare array (the engine's own kind, :func:`as_inputs`). What differs between engines is
declared in :class:`Capabilities` (:attr:`Engine.capabilities`): code outside an engine reads
that, and never asks which engine it has (:func:`capabilities_of` is the one place that looks
at an engine's attributes).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional, Protocol, Union, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.conventions import MotionType
from pm_dhj.core.errors import InputError
from pm_dhj.core.readonly import freeze_fields
from pm_dhj.engines.states import ArmState
from pm_dhj.kinematics.state import KinematicState


def _values(values: ArrayLike, name: str) -> NDArray[np.float64]:
    """``values`` as a float array (N, k); an InputError (``param=name``) for non-numbers."""
    try:
        return np.atleast_2d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise InputError(f"{name}: not numbers: {values!r}", param=name) from None


@dataclass(frozen=True, init=False)
class Poses:
    """Platform poses as an engine's input: ``values`` (N, 6) ``x, y, z, rx, ry, rz``
    (the engine's length unit, rad). A bare array given to :meth:`Engine.evaluate` means this
    for every engine that is not :attr:`Capabilities.joint_space`."""

    values: NDArray[np.float64]

    def __init__(self, values: ArrayLike) -> None:
        object.__setattr__(self, "values", _values(values, "poses"))
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)


@dataclass(frozen=True, init=False)
class Actuators:
    """Actuated joint values as an engine's input: ``values`` (N, f) (the engine's length
    unit for prismatic joints, rad for revolute ones). A bare array given to
    :meth:`Engine.evaluate` means this for a :attr:`Capabilities.joint_space` engine."""

    values: NDArray[np.float64]

    def __init__(self, values: ArrayLike) -> None:
        object.__setattr__(self, "values", _values(values, "actuated"))
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)


Inputs = Union[Poses, Actuators]
"""What :meth:`Engine.evaluate` takes: poses or actuator values."""

State = Union[KinematicState, ArmState]
"""What :meth:`Engine.evaluate` returns: a :class:`KinematicState` (``G^T``) of a pose engine,
an :class:`~pm_dhj.engines.states.ArmState` (``J``) of a joint-space one."""


@dataclass(frozen=True)
class Capabilities:
    """What an engine can do, declared (the callers read this, never ``hasattr``).

    Attributes
    ----------
    inputs : frozenset of str
        ``"poses"`` and/or ``"actuators"``: the :data:`Inputs` its ``evaluate`` takes.
        ``"actuators"`` on a pose engine: forward kinematics (the state at the pose the
        actuator values reach, in that closure's own working mode).
    joint_space : bool
        True where ``J`` is the platform twist per actuator rate, queried by actuator values
        only (serial arms, a ``motion: joints`` platform): ``evaluate`` returns an
        :class:`~pm_dhj.engines.states.ArmState`.
    configurations : bool
        True where states carry the full joint configuration (the URDF engine): an actuator
        query may start its forward closure from the configuration of a guessed pose
        (``warm_start``).
    assembly_mode : bool
        True where the engine tells a configuration's assembly mode against the home's
        (:class:`AssemblyModes`).
    differentiable : bool
        True where the loop closure is differentiated (:mod:`pm_dhj.differentiation`).
    jacobian_source : str
        How ``G^T`` (or ``J``) is built: ``"closed form"``, ``"screws"`` or
        ``"loop-constraints"`` (the JSON's ``G_source``).
    """

    inputs: frozenset[str] = field(default_factory=lambda: frozenset({"poses"}))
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
    return Actuators(inputs) if capabilities.joint_space else Poses(inputs)


def capabilities_of(engine: object) -> Capabilities:
    """The :class:`Capabilities` an engine declares (``engine.capabilities``); an object
    that declares none (an engine of a user's own, written to the protocol before it had
    ``capabilities``) gets the defaults: poses in, ``G^T`` in closed form.

    This is the ONE place that looks at an engine with ``getattr``: everything above the
    engines reads the declared capabilities, never which engine it holds.
    """
    declared = getattr(engine, "capabilities", None)
    return declared if isinstance(declared, Capabilities) else Capabilities()


class ModeRecord(Protocol):
    """An assembly mode (:class:`~pm_dhj.kinematics.assembly_mode.AssemblyMode`)."""

    def as_record(self) -> dict[str, object]:
        """JSON-ready ``signs``, ``direct``, ``home`` and ``same_as_home``."""


class AssemblyModes(Protocol):
    """What an engine with :attr:`Capabilities.assembly_mode` offers beside :class:`Engine`."""

    def assembly_mode(
        self, q: NDArray[np.float64], ja: Optional[NDArray[np.float64]] = None
    ) -> ModeRecord:
        """The assembly mode of the closed configuration ``q`` (nq,) against the home's."""


class JointSpaceModel(Protocol):
    """What an engine with :attr:`Capabilities.joint_space` offers beside :class:`Engine`
    (a closed-loop model whose motion is its joints)."""

    actuated: tuple
    """The actuated joints' names."""

    @property
    def platform(self) -> str:
        """The frame whose twist ``J`` is."""

    def joint_arm(self) -> Engine:
        """The joint-space view of the model (:class:`~pm_dhj.engines.loop_arm.LoopArm`)."""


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
        ``"analytic"``, ``"generic"`` or ``"serial"``: reported in outputs, never branched on.
    source : str
        Where it came from (a URDF path or a bundled mechanism name), for reports.
    length_unit : str
        ``"m"`` or ``"mm"``: every length in and out is in it.
    motion : MotionType
        Independent and dependent twist components (None only where no platform motion is
        declared: :func:`pm_dhj.dhj.pipeline.require_task` refuses it).
    n_actuated : int
    point_names : tuple of str
        The platform points of ``V_p``, numbered 1.. in selection specs.
    default_selection : str
        Extended selection spec used when none is given.
    home_pose : array (6,)
        Reference pose (length unit, rad); None only where no platform is declared.
    size : float
        Characteristic length of the mechanism (length unit): makes tolerances unit-free.
    continuation : bool
        True where the poses of a batch are solved numerically in order, each from its
        neighbour's solution (the first from a fixed path out of the home configuration): the
        result of a batch depends on that batch alone, and callers hand it poses that lie next
        to one another (a grid row).
    capabilities : Capabilities
        What differs between engines, declared.
    """

    # read-only members: an engine may hold them as fields, properties or cached properties
    @property
    def name(self) -> str: ...
    @property
    def kind(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def length_unit(self) -> str: ...
    @property
    def motion(self) -> MotionType: ...  # None only without a platform (require_task)
    @property
    def n_actuated(self) -> int: ...
    @property
    def actuator_names(self) -> tuple[str, ...]: ...  # in messages: the joints or q1..qn
    @property
    def point_names(self) -> tuple[str, ...]: ...
    @property
    def default_selection(self) -> str: ...
    @property
    def home_pose(self) -> NDArray[np.float64]: ...  # None only without a platform
    @property
    def size(self) -> float: ...
    @property
    def continuation(self) -> bool: ...
    @property
    def capabilities(self) -> Capabilities: ...

    def evaluate(
        self,
        inputs: Union[Inputs, ArrayLike],
        warm_start: Optional[NDArray[np.float64]] = None,
        progress: Optional[Callable[[int], object]] = None,
        segments: Optional[list[int]] = None,
    ) -> State:
        """The one door: the kinematic state at ``inputs`` (:class:`Poses` (N, 6),
        :class:`Actuators` (N, f), or a bare array of the engine's own kind,
        :func:`as_inputs`); never raises for an unreachable pose.

        ``warm_start``: a configuration to start from (engines with
        :attr:`Capabilities.configurations`; with :class:`Actuators`, the closed
        configuration (nq,) the forward closure starts from). ``progress(n)``: told of every
        ``n`` poses done. ``segments`` (lengths summing to N): runs of poses that continue one
        another, such as a sweep's rows; an engine that solves poses by continuation solves
        each run from its own seed (the others ignore it)."""

    @property
    def actuated_lengths(self) -> tuple[bool, ...]:
        """Per actuator: True where ``q`` is a length (prismatic), False for an angle."""

    def pose_from_actuators(self, q_actuated: ArrayLike) -> NDArray[np.float64]:
        """Forward kinematics: the pose (6,) at actuated joint values ``q_actuated`` (f,) (an
        InputError where the engine has none: ``"actuators"`` not in its inputs)."""

    def recipe(self) -> Callable[[str], "Engine"]:
        """A picklable callable ``unit -> Engine`` that rebuilds this engine (worker processes)."""


__all__ = [
    "Actuators",
    "AssemblyModes",
    "Capabilities",
    "Engine",
    "Inputs",
    "ModeRecord",
    "Poses",
    "State",
    "as_inputs",
    "capabilities_of",
]
