"""DHJ stage, evaluation: a pose batch from an engine's ``G^T`` to ``J_a``, ``S``, ``J_dh``.

Engines only provide a :class:`~pm_dhj.kinematics.state.KinematicState`; everything after
``G^T`` is common and lives here. :func:`query` is the one-configuration front door.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.errors import InputError, ModelError, Problem, SelectionError, UnreachablePoseError
from pm_dhj.core.readonly import freeze_fields, readonly
from pm_dhj.core.spatial import point_velocity_matrix
from pm_dhj.core.statuses import Singularity, Status
from pm_dhj.core.validate import check_pose_magnitudes, check_poses, real_array
from pm_dhj.dhj.forward_jacobian import (
    forward_jacobian,
    is_singular,
    singular_values,
    unit_free_singular,
)
from pm_dhj.dhj.indices import (
    condition_number,
    dimensionally_homogeneous_jacobian,
    frobenius_condition_number,
    local_conditioning_index,
    manipulability,
)
from pm_dhj.dhj.selection import (
    ZERO_TOL,
    CompiledSelection,
    characteristic_length,
    compile_selection,
)
from pm_dhj.dhj.transmission import RANK_TOL_DIRECT, Transmission, transmission

if TYPE_CHECKING:  # annotations only
    from pm_dhj.core.conventions import MotionType
    from pm_dhj.engines.protocol import Engine


if TYPE_CHECKING:  # annotations only
    from pm_dhj.engines.serial import ArmState
    from pm_dhj.kinematics.state import KinematicState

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

    state: "KinematicState | ArmState"
    selection: CompiledSelection
    GT: np.ndarray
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
    def singularity(self) -> Any:
        """Per pose ``none``, ``inverse``, ``direct`` or ``constraint`` (None: not known)."""
        return None if self.transmission is None else self.transmission.singularity

    @property
    def lti(self) -> NDArray[Any]:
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
    def singular(self) -> NDArray[Any]:
        return readonly(self.status == STATUS_SINGULAR)

    @property
    def reachable(self) -> NDArray[Any]:
        return readonly(self.status != STATUS_UNREACHABLE)

    def require_reachable(self) -> None:
        """Raise :class:`UnreachablePoseError` for the first unreachable pose (naming its limb)."""
        for i in np.flatnonzero(~self.state.reachable)[:1]:
            problem = self.state.problems[i]
            raise UnreachablePoseError(
                str(problem), limb=getattr(problem, "limb", None), pose=self.state.pose[i]
            )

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


def inverse_form(jdh: NDArray[Any]) -> Optional[NDArray[Any]]:
    """``J_dh^-1`` (n_a x f) of a redundantly actuated pose: ``G_a^T T (S V_p T)^-1``, which
    maps the selected point velocities ``u`` to the actuator rates, equal to the
    pseudo-inverse of ``J_dh = S V_p J_a`` (f x n_a, ``J_a = T (G_a^T T)^+``) since both
    factors have full rank; None where ``J_dh`` is square (direct form) or undefined."""
    if jdh.shape[-1] == jdh.shape[-2] or not np.all(np.isfinite(jdh)):
        return None
    return np.linalg.pinv(jdh)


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
    GT: np.ndarray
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

    def as_record(self, engine: Engine) -> dict[str, Any]:
        """A flat dict of this result (what ``pm-dhj jacobian --json`` prints), with the
        engine's kind, name, unit and motion, and the pose by coordinate name."""
        record = asdict(self)
        record.update(
            engine=engine.kind,
            model=engine.name,
            unit=engine.length_unit,
            motion=engine.motion.name,
            pose=dict(zip(POSE_COORDS, self.pose)),
            G_source=getattr(engine, "jacobian_source", "closed form"),
            q_units=[engine.length_unit if length else "rad" for length in engine.actuated_lengths],
        )
        return record


def require_task(engine: Engine) -> Any:
    """The engine, if it describes a task (platform, motion, points); else a ModelError: a model
    without a platform loads and reports its mobility, but has no ``J_dh``."""
    if getattr(engine, "joint_space", False):
        raise ModelError(
            f"{engine.source}: the task declares motion joints (no pose coordinates): query "
            "it by actuated joint values (query(model, actuated=...))"
        )
    if engine.motion is None or engine.home_pose is None:
        raise ModelError(
            f"{engine.source}: no platform declared; only loading and mobility are "
            "available (declare <pm:parallel_manipulator platform=... motion=...>)"
        )
    return engine


def selection_of(engine: Engine, selection: Any = None) -> str:
    """``selection``, else the engine's default; a SelectionError if neither exists."""
    chosen = selection if selection is not None else require_task(engine).default_selection
    if not chosen:
        raise SelectionError(
            f"{engine.name}: the model declares no default selection; give one, "
            "e.g. 'y@(1,3); z@1; z@2; z@3'"
        )
    return chosen


def evaluate(
    engine: Any,
    poses: Union[ArrayLike, str],
    selection: Any = None,
    allow_singular: bool = False,
    limits: bool = True,
) -> Evaluation:
    """Evaluate ``engine`` at ``poses`` with an extended selection spec (default: the model's).

    Parameters
    ----------
    engine : Engine
    poses : array (N, 6)
        ``x, y, z, rx, ry, rz`` in the engine's length unit and rad.
    selection : str, optional

    Never raises for a bad pose: unreachable or singular poses are marked in ``status``.
    ``limits``: a pose outside the model's joint limits or cones gets the status ``limit``
    (False: they are ignored).

    Raises :class:`~pm_dhj.core.errors.SelectionError` only for a malformed spec or one with the
    wrong number of rows, :class:`~pm_dhj.core.errors.InputError` for poses that are not (N, 6)
    finite numbers.
    """
    selection = selection_of(engine, selection)
    poses = check_pose_magnitudes(check_poses(poses), engine.size, engine.length_unit)
    state = engine.evaluate(poses)
    return evaluate_state(
        state, engine.n_actuated, engine.motion, selection, allow_singular, limits
    )


def query(
    engine: Engine,
    pose: Any = None,
    actuated: Optional[ArrayLike] = None,
    selection: Any = None,
    allow_singular: bool = False,
    limits: bool = True,
    near: Any = None,
) -> PoseJacobians:
    """``J_dh`` (and ``G``, ``J_a``, indices) at one configuration -> :class:`PoseJacobians`.

    Parameters
    ----------
    pose : array (6,) or dict, optional
        ``x, y, z, rx, ry, rz`` (engine's length unit, rad), or a dict of some of them (the
        others 0). Dependent coordinates are solved by the loops; one that is given (a dict key,
        or a non-zero entry of the array) must agree with the solution.
    actuated : array (f,), optional
        Actuated joint values instead of a pose (forward closure, by continuation from the
        home's assembly mode, or from ``near``'s).
    selection : str, optional
        Default: the model's.
    near : array (6,) or dict, optional
        With ``actuated``: a guess of the pose (as ``pose``). The forward closure starts from
        the configuration closed at that pose, so it returns the assembly nearest to the
        guess instead of the one the home's continues to. The result's ``assembly_mode``
        says which mode it is, and whether it is the home's.

    Raises :class:`~pm_dhj.core.errors.UnreachablePoseError` if the pose cannot be reached or a
    given dependent coordinate disagrees with the loops.
    """
    if (pose is None) == (actuated is None):
        raise InputError("query: give exactly one of pose= and actuated=")
    if near is not None and actuated is None:
        raise InputError(
            "near=: a guess of the pose goes with actuated= (it picks the forward closure's "
            "assembly); a pose query solves the pose itself",
            param="near",
        )
    if getattr(engine, "joint_space", False):
        if near is not None:
            raise InputError(
                f"near=: {engine.source} declares motion joints (no pose coordinates)",
                param="near",
            )
        return _joint_space_query(engine, actuated, selection, allow_singular, limits)
    if actuated is not None:
        return _actuated_query(engine, actuated, selection, allow_singular, limits, near)
    pose, given = _pose_and_given(pose)
    ev = evaluate(engine, pose[None], selection, allow_singular, limits)
    ev.require_reachable()
    check_dependent_coordinates(engine, pose, ev.state.pose[0], given)
    require_valid_selection(ev, "pose")
    return _with_mode(engine, ev, ev.at(0))


def _with_mode(engine, ev, result):
    """``result`` with the assembly mode of its configuration (engines that have one)."""
    configurations = ev.state.configurations
    if configurations is None or not hasattr(engine, "assembly_mode"):
        return result
    mode = engine.assembly_mode(configurations[0], result.Ja)
    return replace(result, assembly_mode=mode.as_record())


def evaluate_arm(
    arm: Any,
    q: NDArray[Any],
    selection: Any = None,
    allow_singular: bool = False,
    limits: bool = True,
) -> Evaluation:
    """Evaluate a serial arm (:class:`~pm_dhj.engines.serial.SerialArm`) or a closed-loop
    model's joint-space view (:class:`~pm_dhj.engines.loop_arm.LoopArm`) at joint values
    ``q`` (N, n).

    ``selection`` defaults to the arm's (three points, Kim & Ryu). Returns an
    :class:`~pm_dhj.dhj.evaluate.Evaluation` whose ``GT`` is None and whose ``cond_G`` /
    ``singular_values_G`` hold the conventional ``cond(J)`` in the arm's unit. Singular poses are
    marked, never raised. ``limits``: a configuration outside the joint limits or cones the
    arm knows (a closed-loop model's joint-space view) gets the status ``limit`` (False:
    they are ignored).
    """
    state = arm.evaluate(q)
    if not limits and getattr(state, "limits", None) is not None:
        state = replace(state, limits=None)
    ja = state.forward_jacobian
    sv = singular_values(ja)
    conventional = Conventional(None, sv, condition_number(sv))
    singular = np.zeros(len(ja), dtype=bool)  # J always exists; its rank is judged on J_dh
    return project(
        state,
        state.points,
        ja,
        singular,
        arm.motion,
        selection or arm.default_selection,
        allow_singular,
        conventional,
    )


def _actuated_query(engine, actuated, selection, allow_singular, limits, near=None):
    """:func:`query` by actuated joint values: the forward closure's pose, evaluated from the
    forward closure's own configuration, in its own working mode (a pose can be reached in
    several working modes, with other actuator values: the one of ``actuated`` is kept).
    ``near``: the closure starts from the configuration closed at that pose."""
    selection = selection_of(engine, selection)
    if hasattr(engine, "configuration_at_actuators"):
        start = None
        if near is not None:
            guess, _ = _pose_and_given(near)
            guess = check_pose_magnitudes(check_poses(guess[None]), engine.size, engine.length_unit)
            try:
                start = engine.configuration_at_pose(guess[0])
            except UnreachablePoseError as exc:
                raise InputError(f"near=: {exc}", param="near") from None
        configuration = engine.configuration_at_actuators(actuated, start=start)
        pose = engine.pose_at_configuration(configuration)
        state = engine.evaluate(pose[None], warm_start=configuration, keep_mode=False)
    else:
        if near is not None:
            raise InputError(
                f"near=: the {engine.kind} engine of {engine.source} has one forward solution; "
                "near= needs the URDF engine",
                param="near",
            )
        pose = engine.pose_from_actuators(actuated)
        state = engine.evaluate(pose[None])
    ev = evaluate_state(state, engine.n_actuated, engine.motion, selection, allow_singular, limits)
    ev.require_reachable()
    require_valid_selection(ev, "pose")
    return _with_mode(engine, ev, ev.at(0))


def _joint_space_query(engine, actuated, selection, allow_singular, limits=True):
    """:func:`query` of a model queried by joint values (``motion: joints``); a configuration
    outside the joint limits is ``limit`` (as a pose is), unless ``limits`` is False."""
    if actuated is None:
        raise InputError(
            f"query: {engine.source} declares motion joints: query it by actuated joint "
            "values (actuated=...), not by a pose"
        )
    ev = evaluate_arm(
        engine.joint_arm(),
        np.asarray(actuated, dtype=float)[None],
        selection,
        allow_singular,
        limits,
    )
    ev.require_reachable()
    require_valid_selection(ev, "configuration")
    return ev.at(0)


def require_valid_selection(ev: Evaluation, where: str) -> None:
    """A SelectionError (naming the row) where pose 0 of ``ev`` has an invalid selection."""
    if ev.status[0] == STATUS_BAD_SELECTION:
        problem = ev.problems[0]
        raise SelectionError(
            f"selection {str(ev.selection.spec)!r} at this {where}: {problem}",
            row=getattr(problem, "row", None),
            rows=getattr(problem, "rows", None),
        )


def _pose_and_given(pose):
    """A pose (dict or array) -> array (6,) and the names of the coordinates it sets."""
    if isinstance(pose, dict):
        unknown = set(pose) - set(POSE_COORDS)
        if unknown:
            raise InputError(
                f"pose: unknown coordinates {sorted(unknown)}; use {', '.join(POSE_COORDS)}"
            )
        array = np.array([_coordinate(pose.get(c, 0.0), c) for c in POSE_COORDS])
        return check_poses(array)[0], tuple(pose)
    array = check_poses(pose)
    if len(array) != 1:
        raise InputError(
            f"pose: {len(array)} poses given; query takes one (use evaluate for a batch)"
        )
    return array[0], tuple(c for c, v in zip(POSE_COORDS, array[0]) if v != 0.0)


def _coordinate(value, name):
    value = real_array(value, f"pose {name}")
    if value.ndim:
        raise InputError(f"pose {name}: {value.tolist()} is not one number")
    return float(value)


def check_dependent_coordinates(
    engine: Engine, pose: NDArray[Any], solved: NDArray[Any], given: tuple[str, ...]
) -> None:
    """A dependent coordinate the user set must equal the value the loops force (relative to the
    model's size for lengths)."""
    for c in engine.motion.dependent_coords:
        k = POSE_COORDS.index(c)
        tol = 1e-8 * (1.0 if k >= 3 else engine.size)
        gap = solved[k] - pose[k]
        if k >= 3:  # angles: rx = pi and rx = -pi are the same orientation
            gap = (gap + np.pi) % (2 * np.pi) - np.pi
        if c in given and abs(gap) > tol:
            raise UnreachablePoseError(
                f"pose: {c} is dependent for motion {engine.motion.name}; the loops force "
                f"{c}={solved[k]:.12g}, not {pose[k]:.12g} (leave it out)",
                pose=pose,
            )


def evaluate_state(
    state: Any,
    n_actuated: int,
    motion: MotionType,
    selection: Any,
    allow_singular: bool = False,
    limits: bool = True,
) -> Evaluation:
    """The common part of :func:`evaluate` from an engine's :class:`KinematicState`."""
    if not limits:
        state = replace(state, limits=None)
    state = _mark_gimbal_lock(_mark_non_finite(state), motion)
    reach = state.reachable
    gt = np.where(
        reach[:, None, None], state.inverse_jacobian_t, np.eye(*state.inverse_jacobian_t.shape[1:])
    )
    points = np.where(reach[:, None, None], state.points, 0.0)  # finite: _mark_non_finite
    sv_g = singular_values(gt)
    # singular is a property of the mechanism: decided on the unit-free G^T, never on G^T itself
    length = np.where(reach, characteristic_length(points, wrench_arm(gt)), 1.0)
    sing_g = unit_free_singular(gt, length, sv_g) | ~reach
    if state.constraint_singular is not None:  # G_c, hence J_a, undefined there
        sing_g |= state.constraint_singular
    inverse = getattr(state, "inverse_singular", None)
    if inverse is not None:  # a limb gains a constraint: G_c not unique, J_a loses rank
        sing_g |= inverse & reach
    tr = None
    if state.actuation is not None:
        tr = transmission(gt, n_actuated, state.actuation, length, reach)
        if inverse is not None and (inverse & reach).any():
            tr = _inverse_class(tr, inverse & reach)
        sing_g |= tr.singularity == Singularity.CONSTRAINT  # G_c, hence J_a, undefined
    ja = forward_jacobian(gt, n_actuated, singular=sing_g)
    sv_g[~reach] = np.nan
    cond_g = np.where(reach, np.where(sing_g, np.inf, condition_number(sv_g)), np.nan)
    conventional = Conventional(state.inverse_jacobian_t, sv_g, cond_g)
    return project(state, points, ja, sing_g, motion, selection, allow_singular, conventional, tr)


def _inverse_class(tr: Transmission, inverse: NDArray[Any]) -> Transmission:
    """The class ``inverse`` where a limb's twists say so (its actuated twist in the span of its
    passive ones), whatever the indices computed from a ``G_c`` that is not unique there."""
    singularity = tr.singularity.copy()
    singularity[inverse & (singularity != Singularity.CONSTRAINT)] = Singularity.INVERSE
    return replace(tr, singularity=singularity)


@dataclass(frozen=True)
class Conventional:
    """The unit-dependent matrix an engine starts from and its condition number: ``G^T`` of a
    PM, or ``J`` itself (``matrix`` None) of a serial arm."""

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    matrix: Any
    singular_values: np.ndarray
    cond: np.ndarray


def project(
    state: Any,
    points: NDArray[Any],
    ja: NDArray[Any],
    sing_g: NDArray[Any],
    motion: MotionType,
    selection: Any,
    allow_singular: bool,
    conventional: Conventional,
    tr: Optional[Transmission] = None,
) -> Evaluation:
    """``J_dh = S V_p J_a`` (seed eq. jdh) and its indices from the forward Jacobian ``J_a``
    (N, 6, f), where ``sing_g`` marks the poses where ``J_a`` does not exist."""
    reach = state.reachable
    leak = getattr(state, "leak_tolerance", None)
    compiled = compile_selection(
        selection, points, motion, allow_singular=True, zero_tol=leak or ZERO_TOL
    )
    vp = point_velocity_matrix(points)
    jdh = dimensionally_homogeneous_jacobian(
        compiled.matrix, vp, np.where(sing_g[:, None, None], 0.0, ja)
    )
    sv_j = singular_values(jdh)
    sing = sing_g | is_singular(sv_j)
    if tr is not None:  # an ITI at round-off: J_a's column is noise, so is any cond of J_dh
        with np.errstate(invalid="ignore"):
            lowest = np.min(np.where(np.isnan(tr.iti), np.inf, tr.iti), axis=-1, initial=np.inf)
        sing = sing | (lowest < RANK_TOL_DIRECT)
    cond_j = np.where(sing, np.inf, condition_number(sv_j))
    status, problems = _status(state, compiled, sing, allow_singular, tr)
    # Where G^T is singular J_a does not exist: J_dh and its singular values are undefined.
    sv_j[sing_g], jdh[sing_g] = np.nan, np.nan
    return Evaluation(
        state=state,
        selection=compiled,
        GT=conventional.matrix,
        Ja=ja,
        Vp=vp,
        S=compiled.matrix,
        Jdh=jdh,
        singular_values_G=conventional.singular_values,
        singular_values_Jdh=sv_j,
        cond_G=conventional.cond,
        cond_Jdh=np.where(reach, cond_j, np.nan),
        cond_fro_Jdh=np.where(
            reach, np.where(sing, np.inf, frobenius_condition_number(sv_j)), np.nan
        ),
        lci_Jdh=np.where(reach, local_conditioning_index(cond_j), np.nan),
        manipulability_Jdh=np.where(reach, np.where(sing, 0.0, manipulability(sv_j)), np.nan),
        status=status,
        problems=problems,
        transmission=tr,
    )


def _mark_non_finite(state):
    """A reachable pose whose ``G^T`` or points are not finite (an engine's overflow) becomes
    unreachable with a reason, instead of reaching LAPACK."""
    finite = np.all(np.isfinite(state.inverse_jacobian_t), axis=(1, 2)) & np.all(
        np.isfinite(state.points), axis=(1, 2)
    )
    bad = state.reachable & ~finite
    if not bad.any():
        return state
    problems = [
        Problem("G^T or the platform points are not finite at this pose") if b else p
        for b, p in zip(bad, state.problems)
    ]
    return replace(state, reachable=state.reachable & finite, problems=problems)


GIMBAL_LOCK_PROBLEM = (
    "gimbal lock: at ry = ±90° the x-y'-z'' angles do not tell rx from rz, so the pose has no "
    "coordinates there (take |ry| < 90°)"
)


def wrench_arm(gt: NDArray[Any]) -> NDArray[Any]:
    """Per pose, the largest moment arm ``|m| / |f|`` of the rows of ``G^T`` (N, r, 6) about the
    platform centre: a length of the mechanism where its points give none (one point at the
    platform origin); 0 where no row has a force."""
    force = np.linalg.norm(gt[..., :3], axis=-1)
    moment = np.linalg.norm(gt[..., 3:], axis=-1)
    # rows with a real force only: a couple's round-off force would give an absurd arm
    real = force > 1e-6 * force.max(axis=-1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        arm = np.where(real, moment / np.where(real, force, 1.0), 0.0)
    return arm.max(axis=-1)


GIMBAL_LOCK_POSE_COS = 1e-4
"""A pose closer to ``ry = ±90°`` than this ``|cos ry|`` (0.0057°) is at gimbal lock, on every
engine, in every unit and whichever command asks. The Euler-rate map has ``1/cos ry`` in it, so
Newton's basin on the angles shrinks like ``cos ry``: closed from the home, the 2PUS-2PRS's
poses close everywhere at ``|cos ry| >= 1e-4`` and stall (residual 1e-7 model sizes after 50
iterations) from ``1.7e-5`` on, while a sweep's continuation from a neighbour closes them:
one pose got ``ok`` from the sweep and an error from ``jacobian``. The band is wider than
:data:`~pm_dhj.core.conventions.GIMBAL_LOCK_COS`, where the angles themselves are lost."""


def _mark_gimbal_lock(state, motion=None):
    """A pose at ``|cos ry| <`` :data:`GIMBAL_LOCK_POSE_COS` has no x-y'-z'' coordinates (only
    ``rx ± rz`` is defined): it is unreachable with that reason on every engine and in every
    unit, instead of a closure that stalls there on one engine and a selection that fails on
    the other. Only where ``rx`` or ``rz`` is a coordinate of the ``motion`` (independent):
    a motion with neither (a TyTz five-bar whose effector frame sits at ry = 90°) is described
    by its coordinates there, and the loops fix its orientation whatever its angles."""
    if motion is not None and not {3, 5} & set(motion.independent):
        return state
    locked = np.abs(np.cos(state.pose[:, 4])) < GIMBAL_LOCK_POSE_COS
    if not locked.any():
        return state
    problems = [Problem(GIMBAL_LOCK_PROBLEM) if b else p for b, p in zip(locked, state.problems)]
    return replace(state, reachable=state.reachable & ~locked, problems=problems)


CONSTRAINT_SINGULAR_PROBLEM = (
    "constraint singularity: the constraint wrench system changes rank here (G_c undefined)"
)


def _singular_problem(classes, i):
    kind = None if classes is None else classes[i]
    if kind == Singularity.INVERSE:
        return (
            "singular: inverse (type I) singularity: an actuator's transmission wrench is "
            "reciprocal to its input twist (ITI < 1e-4)"
        )
    return "singular: G^T or J_dh loses rank (parallel singularity)"


def _status(state, compiled, singular, allow_singular, tr=None):
    """Per-pose status; an invalid selection counts as such unless ``allow_singular``. A pose
    of a singularity class (:mod:`~pm_dhj.dhj.transmission`) is ``singular`` (``inverse``,
    ``direct``) or ``constraint-singular``, whatever the unit."""
    bad_sel = ~compiled.valid & ~np.asarray(allow_singular, dtype=bool)
    rank_changed = state.constraint_singular
    rank_changed = np.zeros(len(bad_sel), bool) if rank_changed is None else rank_changed
    classes = None if tr is None else tr.singularity
    if classes is not None:
        rank_changed = rank_changed | (classes == Singularity.CONSTRAINT)
        singular = singular | (classes == Singularity.INVERSE) | (classes == Singularity.DIRECT)
    limit = getattr(state, "limits", None) or [""] * len(bad_sel)
    outside = np.array([bool(t) for t in limit], dtype=bool)
    status = np.select(
        [~state.reachable, outside, rank_changed, bad_sel, singular],
        [
            STATUS_UNREACHABLE,
            STATUS_LIMIT,
            STATUS_CONSTRAINT_SINGULAR,
            STATUS_BAD_SELECTION,
            STATUS_SINGULAR,
        ],
        STATUS_OK,
    )
    problems = [
        state.problems[i]
        if not state.reachable[i]
        else limit[i]
        or (CONSTRAINT_SINGULAR_PROBLEM if rank_changed[i] else "")
        or compiled.problems[i]
        or (_singular_problem(classes, i) if singular[i] else "")
        for i in range(len(status))
    ]
    return status, problems
