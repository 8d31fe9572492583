"""Mechanism, the record: a loaded parallel manipulator as frozen data.

A :class:`Mechanism` holds what the builder (the build stage) made of a Pinocchio model,
its loop constraints and a :class:`~pm_dhj.mechanism.task.Task`: the reduced, rescaled model
and loops, the actuated joints, the platform frame and points, the limbs, the home, the
tolerances and the recipe that builds it again. Like Pinocchio's ``Model`` it is plain data
that every algorithm takes as an argument (:mod:`pm_dhj.kinematics`); it imports nothing
that computes with it. It is frozen: a field cannot be set or deleted, its arrays are
read-only views (:mod:`pm_dhj.core.readonly`), and its derived values are
``cached_property`` (computed from its fields alone, once). What needs an algorithm to be
derived (the screw reference, the loop freedoms at home, the compiled tree) is cached by
the kinematics beside the record (:mod:`pm_dhj.kinematics.cache`), never on it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional, Protocol

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from pm_dhj.core.conventions import MotionType
from pm_dhj.core.readonly import freeze_fields, readonly_cached_property
from pm_dhj.mechanism.coupling import is_coupling
from pm_dhj.mechanism.parts import Cone, JointLimit, Limb
from pm_dhj.mechanism.task import CLOSURE_TOLERANCE, Loop, Origin, Task

RANK_RCOND = 1e-9
"""Relative singular-value threshold of the numerical rank of a unit-free Jacobian."""


class ConstraintData(Protocol):
    """The per-evaluation data of one loop constraint (Pinocchio's ``*ConstraintData``, or
    pm_dhj's revolute and coupling data): its residual after ``calc``."""

    constraint_position_error: NDArray[np.float64]


_LENGTH_Q = {"JointModelFreeFlyer": 3, "JointModelPlanar": 2, "JointModelTranslation": 3}


def _length_q_count(joint: pin.JointModel) -> int:
    """How many leading q components of ``joint`` are lengths."""
    name = joint.shortname()
    if name.startswith("JointModelP") and name != "JointModelPlanar" or "Prismatic" in name:
        return int(joint.nq)
    return _LENGTH_Q.get(name, 0)


def length_mask(model: pin.Model, velocity: bool = False) -> NDArray[np.bool_]:
    """Bool mask over q (or, with ``velocity``, over v): True where the component is a length
    (prismatic, free-flyer position); the lengths lead each joint's q and v alike.

    Parameters
    ----------
    model : pin.Model
    velocity : bool
        Over the tangent space (nv) instead of the configuration (nq).

    Returns
    -------
    ndarray of bool
    """
    mask = np.zeros(model.nv if velocity else model.nq, dtype=bool)
    for joint in model.joints[1:]:
        start = joint.idx_v if velocity else joint.idx_q
        mask[start : start + _length_q_count(joint)] = True
    return mask


def length_q_mask(model: pin.Model) -> NDArray[np.bool_]:
    """Bool mask over q: True where the component is a length (prismatic, free-flyer position)."""
    return length_mask(model)


@dataclass(frozen=True, eq=False)
class Mechanism:
    """A loaded parallel manipulator: Pinocchio model, loop constraints and task, as data.

    Lengths are in ``length_unit``. Built whole by the build stage (intermediate
    records with :func:`dataclasses.replace`); read by :mod:`pm_dhj.kinematics`; wrapped by
    the generic engine (:mod:`pm_dhj.engines.generic`). Equality is
    identity (two loads are two mechanisms), so a record can key a weak cache.

    Attributes
    ----------
    model, constraint_models, visual_model
        The reduced, rescaled Pinocchio model, its loops (Pinocchio 4.1 constraint models,
        :class:`~pm_dhj.mechanism.coupling.JointCoupling` rows) and its visual model (or None).
    name, path, origin, task, length_unit
        Name for messages, the file (or None), where it came from, the task it was built
        with, the unit of every length.
    actuated, actuated_idx_q, actuated_idx_v, left_out
        Actuated joint names and their q/v indices; the actuators left out and held.
    platform, platform_frame, motion
        Platform link and frame id (None: only inspected); the motion type (None:
        ``motion: joints``).
    point_names, point_frames, point_offsets, default_selection
        The platform points of ``V_p`` (offsets (n, 3) in their frames) and the selection.
    home_pose, q_home
        The home pose (6,) and the closed home configuration (nq,).
    limbs, limb_note, loops, mobility
        The limbs of the screw layer (None: screw-free, ``limb_note`` says why), the loops'
        descriptions, ``nv - rank(J_c)`` at home.
    closure_tolerance, assembly_residual, rank_rcond, rounding_band
        The closure tolerance (model sizes) and what loosened it for loops inconsistent by
        construction or written to limited precision.
    joint_limits, cones, xacro_args, warnings
        Joint limits, cone limits, the xacro arguments, the build's warnings.
    recipe
        A picklable ``unit -> engine`` (the reader's reload or a rebuild from the inputs).
    """

    model: pin.Model
    constraint_models: tuple = ()
    name: str = "model"
    path: Optional[Path] = None
    origin: Origin = Origin()
    task: Task = Task()
    length_unit: str = "m"
    visual_model: object = None
    actuated: tuple = ()
    actuated_idx_q: NDArray[np.int_] = field(default_factory=lambda: np.zeros(0, dtype=int))
    actuated_idx_v: NDArray[np.int_] = field(default_factory=lambda: np.zeros(0, dtype=int))
    left_out: tuple = ()
    platform: Optional[str] = None
    platform_frame: Optional[int] = None
    motion: Optional[MotionType] = None
    point_names: tuple = ()
    point_frames: tuple = ()
    point_offsets: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    default_selection: Optional[str] = None
    home_pose: Optional[NDArray[np.float64]] = None
    q_home: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    limbs: Optional[tuple[Limb, ...]] = ()
    limb_note: Optional[str] = None
    loops: tuple[Loop, ...] = ()
    mobility: int = 0
    closure_tolerance: float = CLOSURE_TOLERANCE
    assembly_residual: float = 0.0
    rank_rcond: float = RANK_RCOND
    rounding_band: float = 0.0
    joint_limits: tuple[JointLimit, ...] = ()
    cones: tuple[Cone, ...] = ()
    xacro_args: Optional[dict] = None
    warnings: tuple = ()
    recipe: Optional[Callable[[str], object]] = None

    def __post_init__(self) -> None:
        for key in ("constraint_models", "loops", "joint_limits", "cones", "warnings"):
            object.__setattr__(self, key, tuple(getattr(self, key)))
        if self.limbs is not None:
            object.__setattr__(self, "limbs", tuple(self.limbs))
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    def __repr__(self) -> str:
        return f"Mechanism({self.name!r}, {self.source}, {self.length_unit})"

    @property
    def source(self) -> str:
        """The file (or the name, where there is none) for messages."""
        return str(self.path) if self.path is not None else self.name

    @property
    def n_actuated(self) -> int:
        """Number of actuated joints."""
        return len(self.actuated)

    @property
    def joint_space(self) -> bool:
        """True for a platform queried by joint values only (``motion: joints``)."""
        return self.platform is not None and self.motion is None

    @property
    def leak_tolerance(self) -> Optional[float]:
        """The level (unit-free) below which a dependent motion's leak into ``S V_p`` is the
        rounding of loops accepted as inconsistent by construction (1000 times the accepted
        residual or rounding band); None for a model whose loops agree."""
        level = max(self.assembly_residual, self.rounding_band)
        return None if level <= 0 else max(1e-9, 1e3 * level)

    @property
    def jacobian_source(self) -> str:
        """How ``G^T`` is built: ``"screws"`` (limbs) or ``"loop-constraints"`` (screw-free)."""
        return "screws" if self.limbs is not None else "loop-constraints"

    @readonly_cached_property
    def loop_rows(self) -> list[tuple[int, int]]:
        """``(start, stop)`` of each loop's rows in the stacked loop residual."""
        rows, start = [], 0
        for cm in self.constraint_models:
            rows.append((start, start + cm.residualSize()))
            start += cm.residualSize()
        return rows

    @readonly_cached_property
    def n_constraint_rows(self) -> int:
        """Rows of the stacked loop residual."""
        return sum(cm.residualSize() for cm in self.constraint_models)

    @readonly_cached_property
    def size(self) -> float:
        """Characteristic length of the model (largest joint offset), for unit-free weighting."""
        offsets = [np.linalg.norm(m.translation) for m in self.model.jointPlacements]
        return max(float(np.max(offsets)), 1e-300)

    @readonly_cached_property
    def length_q(self) -> NDArray[np.bool_]:
        """Bool mask over q: True where the component is a length."""
        return length_q_mask(self.model)

    @readonly_cached_property
    def step_weights(self) -> NDArray[np.float64]:
        """1/size on the tangent (velocity) components that are lengths, 1 on angles."""
        return np.where(length_mask(self.model, velocity=True), 1 / self.size, 1.0)

    @readonly_cached_property
    def constraint_weights(self) -> NDArray[np.float64]:
        """1/size on the length rows of the loop residual, 1 on its angle rows."""
        rows = [  # point rows first (spherical 3, revolute 3 + 2 axis rows, rigid 3 + 3)
            np.full(1, 1 / self.size if cm.length_rows(self.model) else 1.0)
            if is_coupling(cm)
            else np.r_[np.full(3, 1 / self.size), np.ones(cm.residualSize() - 3)]
            for cm in self.constraint_models
        ]
        return np.concatenate(rows) if rows else np.zeros(0)

    @property
    def actuated_lengths(self) -> tuple[bool, ...]:
        """Per actuator: True where ``q`` is a length (prismatic)."""
        return tuple(bool(v) for v in self.length_q[self.actuated_idx_q])

    @readonly_cached_property
    def keeps_loop_jacobian(self) -> bool:
        """Whether ``G^T`` needs each pose's loop-constraint Jacobian: internal loops, or the
        screw-free path where the limbs do not decompose."""
        return self.limbs is None or any(lb.internal_rows for lb in self.limbs)

    def new_data(self) -> tuple[pin.Data, list[ConstraintData]]:
        """Fresh scratch space: Pinocchio's ``Data`` and one data per constraint model."""
        return self.model.createData(), [cm.createData() for cm in self.constraint_models]

    def limb_of_loop(self, loop_name: str) -> Optional[int]:
        """The 1-based number of the limb that ``loop_name`` closes, or None."""
        for k, limb in enumerate(self.limbs or ()):
            if limb.loop == loop_name:
                return k + 1
        return None


__all__ = ["RANK_RCOND", "ConstraintData", "Mechanism", "length_mask", "length_q_mask"]
