"""DHJ stage, results: the records an evaluation returns (data only).

:class:`Evaluation` (a batch of poses), :class:`PoseJacobians` (one configuration, and its
JSON record), :class:`Conventional` (the unit-dependent matrix an engine starts from) and the
statuses an evaluation gives.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Optional

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.conventions import POSE_COORDS, JointMotion, MotionType
from pm_dhj.core.errors import ModelError, Problem, UnreachablePoseError
from pm_dhj.core.readonly import freeze_fields, readonly
from pm_dhj.core.statuses import Singularity, Status
from pm_dhj.dhj.selection import CompiledSelection
from pm_dhj.dhj.transmission import Transmission
from pm_dhj.engines.protocol import Engine, State, capabilities_of

STATUS_CONSTRAINT_SINGULAR = Status.CONSTRAINT_SINGULAR
STATUS_LIMIT = Status.LIMIT
STATUS_OK, STATUS_UNREACHABLE, STATUS_SINGULAR, STATUS_BAD_SELECTION = (
    Status.OK,
    Status.UNREACHABLE,
    Status.SINGULAR,
    Status.INVALID_SELECTION,
)
STATUSES = (
    STATUS_OK,
    STATUS_SINGULAR,
    STATUS_UNREACHABLE,
    STATUS_LIMIT,
    STATUS_CONSTRAINT_SINGULAR,
    STATUS_BAD_SELECTION,
)
"""Every status an evaluation gives a pose."""


@dataclass(frozen=True)
class Evaluation:
    """Every matrix and index at a batch of N poses, in the engine's length unit.

    Matrices refer the twist to the platform centre in world axes. ``status`` is one of
    ``ok``, ``unreachable``, ``limit`` (the loops close but a joint limit or cone is
    violated), ``constraint-singular``, ``singular`` (``G^T`` or ``J_dh`` singular: type II) or
    ``invalid-selection``; ``problems`` says why in words.
    """

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    state: State
    selection: CompiledSelection
    GT: Optional[np.ndarray]
    Ja: np.ndarray
    Vp: np.ndarray
    S: np.ndarray
    Jdh: np.ndarray
    singular_values_G: np.ndarray
    singular_values_Jdh: np.ndarray
    cond_G: np.ndarray
    cond_Jdh: np.ndarray
    cond_fro_Jdh: np.ndarray
    lci_Jdh: np.ndarray
    manipulability_Jdh: np.ndarray
    status: np.ndarray
    problems: list
    transmission: Optional[Transmission] = None
    """:class:`~pm_dhj.dhj.transmission.Transmission` (``iti``, ``oti``, ``lti``,
    ``singularity``), or None where the engine gives no actuation geometry."""

    @property
    def singularity(self) -> Optional[NDArray[np.object_]]:
        """Per pose ``none``, ``inverse``, ``direct`` or ``constraint`` (None: not known)."""
        return None if self.transmission is None else self.transmission.singularity

    @property
    def lti(self) -> NDArray[np.float64]:
        """Per pose the local transmission index (NaN where undefined)."""
        n = len(self.status)
        return readonly(np.full(n, np.nan)) if self.transmission is None else self.transmission.lti

    # the names of the first releases, kept for existing callers (the fields above carry the
    # same names as :class:`PoseJacobians` and the JSON)
    sv_G = property(lambda self: self.singular_values_G, doc="Alias of ``singular_values_G``.")
    sv_Jdh = property(
        lambda self: self.singular_values_Jdh, doc="Alias of ``singular_values_Jdh``."
    )
    lci = property(lambda self: self.lci_Jdh, doc="Alias of ``lci_Jdh``.")
    manipulability = property(
        lambda self: self.manipulability_Jdh, doc="Alias of ``manipulability_Jdh``."
    )

    @property
    def singular(self) -> NDArray[np.bool_]:
        return readonly(self.status == STATUS_SINGULAR)

    @property
    def reachable(self) -> NDArray[np.bool_]:
        return readonly(self.status != STATUS_UNREACHABLE)

    def require_reachable(self) -> None:
        """Raise :class:`UnreachablePoseError` for the first unreachable pose (naming its limb)."""
        for i in np.flatnonzero(~self.state.reachable)[:1]:
            problem = self.state.problems[i]
            limb = problem.limb if isinstance(problem, Problem) else None
            raise UnreachablePoseError(str(problem), limb=limb, pose=self.state.pose[i])

    def at(self, i: int) -> PoseJacobians:
        """The results of pose ``i`` as a :class:`PoseJacobians` value object."""
        return PoseJacobians(
            pose=self.state.pose[i],
            q=self.state.q[i],
            points=self.state.points[i],
            GT=None if self.GT is None else self.GT[i],
            Ja=self.Ja[i],
            Vp=self.Vp[i],
            S=self.S[i],
            Jdh=self.Jdh[i],
            cond_G=float(self.cond_G[i]),
            cond_Jdh=float(self.cond_Jdh[i]),
            cond_fro_Jdh=float(self.cond_fro_Jdh[i]),
            lci_Jdh=float(self.lci_Jdh[i]),
            manipulability_Jdh=float(self.manipulability_Jdh[i]),
            singular_values_G=self.singular_values_G[i],
            singular_values_Jdh=self.singular_values_Jdh[i],
            singular=bool(self.singular[i]),
            status=Status(str(self.status[i])),
            problem=self.problems[i],
            selection=str(self.selection.spec),
            form=jdh_form(self.Ja[i].shape[-1], self.Jdh[i].shape[-2]),
            Jdh_inverse=inverse_form(self.Jdh[i]),
            **_transmission_at(self.transmission, i),
        )


FORM_DIRECT, FORM_INVERSE = "direct", "inverse"


def _finite_list(values):
    return [None if not np.isfinite(v) else float(v) for v in values]


def _transmission_at(tr, i):
    """The transmission fields of pose ``i`` (JSON-ready: ``None`` where undefined)."""
    if tr is None:
        return {
            "transmission_problem": "no actuation geometry (serial arm, or the limbs do "
            "not decompose): transmission indices are not defined"
        }
    lti = float(tr.lti[i])
    return {
        "iti": _finite_list(tr.iti[i]),
        "oti": _finite_list(tr.oti[i]),
        "lti": lti if np.isfinite(lti) else None,
        "singularity": Singularity(str(tr.singularity[i])),
        "transmission_problem": tr.problems[i],
    }


def jdh_form(n_actuated: int, dof: int) -> str:
    """``"direct"`` (``J_dh`` is f x f, q_dot_a -> u) or ``"inverse"`` (redundant actuation,
    ``n_a > f``: the index is that of ``J_dh^-1 = G_a^T T (S V_p T)^-1``, n_a x f)."""
    return FORM_INVERSE if n_actuated > dof else FORM_DIRECT


def inverse_form(jdh: NDArray[np.float64]) -> Optional[NDArray[np.float64]]:
    """``J_dh^-1`` (n_a x f) of a redundantly actuated pose: ``G_a^T T (S V_p T)^-1``, which
    maps the selected point velocities ``u`` to the actuator rates, equal to the
    pseudo-inverse of ``J_dh = S V_p J_a`` (f x n_a, ``J_a = T (G_a^T T)^+``) since both
    factors have full rank; None where ``J_dh`` is square (direct form) or undefined."""
    if jdh.shape[-1] == jdh.shape[-2] or not np.all(np.isfinite(jdh)):
        return None
    return np.asarray(np.linalg.pinv(jdh), dtype=float)


@dataclass(frozen=True)
class PoseJacobians:
    """Everything at one pose: pose ``(x, y, z, rx, ry, rz)`` with the dependent coordinates
    solved, actuated joints ``q``, platform points (m, 3), ``G^T`` (6, 6), ``J_a`` (6, f),
    ``V_p`` (3m, 6), ``S`` (f, 3m), ``J_dh`` (f, f) (twist ``[v; w]`` at the platform centre,
    world axes; the engine's length unit) and the indices. With redundant actuation
    (``n_a > f``) ``G^T`` is (n_a + 6 - f) x 6, ``J_a`` 6 x n_a, ``J_dh`` f x n_a and ``form``
    ``"inverse"``: the index is the condition number of ``Jdh_inverse`` (n_a x f)."""

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    pose: np.ndarray
    q: np.ndarray
    points: np.ndarray
    GT: Optional[np.ndarray]
    Ja: np.ndarray
    Vp: np.ndarray
    S: np.ndarray
    Jdh: np.ndarray
    cond_G: float
    cond_Jdh: float
    cond_fro_Jdh: float
    lci_Jdh: float
    manipulability_Jdh: float
    singular_values_G: np.ndarray
    singular_values_Jdh: np.ndarray
    singular: bool
    status: Status
    problem: str
    selection: str
    form: str = "direct"
    Jdh_inverse: Optional[np.ndarray] = None
    iti: Optional[list] = None
    """Input transmission index per actuator (None where undefined)."""
    oti: Optional[list] = None
    """Output transmission index per actuator."""
    lti: Optional[float] = None
    """Local transmission index ``min_i min(iti_i, oti_i)``."""
    singularity: Optional[Singularity] = None
    """``none``, ``inverse``, ``direct`` or ``constraint``; None where not known."""
    transmission_problem: str = ""
    assembly_mode: Optional[dict] = None
    """The configuration's assembly mode against the home's (URDF engine;
    :meth:`~pm_dhj.kinematics.assembly_mode.AssemblyMode.as_record`): ``signs`` per limb,
    ``direct``, the ``home``'s and ``same_as_home``; None where the engine has none."""

    def as_record(self, engine: Engine) -> dict[str, object]:
        """A flat dict of this result (what ``pm-dhj jacobian --json`` prints), with the
        engine's kind, name, unit and motion, and the pose by coordinate name."""
        record = asdict(self)
        record.update(
            engine=engine.kind,
            model=engine.name,
            unit=engine.length_unit,
            motion=motion_of(engine).name,
            pose=dict(zip(POSE_COORDS, self.pose)),
            G_source=capabilities_of(engine).jacobian_source,
            q_units=[engine.length_unit if length else "rad" for length in engine.actuated_lengths],
        )
        return record


@dataclass(frozen=True)
class Conventional:
    """The unit-dependent matrix an engine starts from and its condition number: ``G^T`` of a
    PM, or ``J`` itself (``matrix`` None) of a serial arm."""

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    matrix: Optional[np.ndarray]
    singular_values: np.ndarray
    cond: np.ndarray


def motion_of(engine: Engine) -> MotionType:
    """The motion an engine's ``J_dh`` selects from: its own, or, for a joint-space engine
    without one (a ``motion: joints`` platform), one row per actuator
    (:class:`~pm_dhj.core.conventions.JointMotion`)."""
    if engine.motion is not None:
        return engine.motion
    if capabilities_of(engine).joint_space:
        return JointMotion.of(engine.n_actuated)
    raise ModelError(f"{engine.source}: no platform motion declared")


__all__ = [
    "Conventional",
    "Evaluation",
    "FORM_DIRECT",
    "FORM_INVERSE",
    "PoseJacobians",
    "STATUSES",
    "inverse_form",
    "jdh_form",
    "motion_of",
]
