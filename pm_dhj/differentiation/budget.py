"""Sensitivity stage, accuracy budget: how far the platform moves for small input errors.

:func:`accuracy` linearises the forward kinematics at each pose in the errors of the
actuators (their resolution) and of the design (geometric tolerances), and bounds the
displacement of the platform's points and pose coordinates.

With ``J`` the first-order map from the error sources ``e_j`` to a displacement
component ``d_i``:

* worst case (interval arithmetic, every error on ``[-e_j, e_j]``):
  ``w_i = sum_j |J_ij| e_j``; for a point's 3-D displacement, the largest norm over the box
  (a vertex of the zonotope ``sum_j [-1, 1] J_:j e_j``);
* RMS (independent errors, uniform on ``[-e_j, e_j]``, variance ``e_j^2 / 3``):
  ``r_i = sqrt(sum_j J_ij^2 e_j^2 / 3)``.

The columns of ``J``:

* an actuator: ``J_a``'s column (the platform twist per actuator rate, seed eq. jdh's
  ``J_a``), through ``V_p`` for the points and ``diag(I, E^-1)`` for the pose coordinates;
* a design parameter ``p`` at FIXED actuators: ``dx/dp|_q = dx/dp|_x - J_a (dq_a/dp)|_x``,
  where ``(dq_a/dp)|_x`` is the inverse-kinematics sensitivity (the actuated rows of the
  loop tangent at a fixed pose, :class:`~pm_dhj.differentiation.loops.LoopDifferential`)
  and ``dx/dp|_x`` the motion of the dependent coordinates and of the points that the
  parameter itself moves (the 2PUS-2PRS's ``ra`` moves its points ``B_i``). No finite
  difference is taken.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Optional, Protocol, TypedDict, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.conventions import POSE_COORDS
from pm_dhj.core.errors import InputError, ModelError
from pm_dhj.core.readonly import freeze_fields
from pm_dhj.core.rotations import euler_rate_inverse
from pm_dhj.core.spatial import skew
from pm_dhj.core.units import length_scale
from pm_dhj.core.validate import check_poses
from pm_dhj.dhj.evaluate import _pose_and_given, evaluate, selection_of
from pm_dhj.differentiation.error_sources import (
    Resolution,
    Source,
    Tolerance,
    resolution_sources,
    tolerance_sources,
)
from pm_dhj.differentiation.loops import Direction, LoopDifferential
from pm_dhj.differentiation.parameters import mechanism_direction
from pm_dhj.engines.protocol import capabilities_of

if TYPE_CHECKING:  # annotations only
    from pm_dhj.engines.protocol import Engine

ZONOTOPE_CHUNK = 512
"""Poses whose zonotope vertices are enumerated at a time (bounds the memory)."""
BUDGET_STATUSES = ("ok", "singular", "invalid-selection")
"""Statuses of the evaluation at which the budget is computed where ``G^T`` is regular; the
budget's status there is ``ok`` (``invalid-selection`` kept with ``selection=``: its rows are
NaN)."""
TANGENT_TOL = 1e-6
"""Relative residual of the loop tangent beyond which a design column is not determined."""


class PoseGrid(Protocol):
    """A grid of SI poses (:class:`~pm_dhj.study.grid.Grid`): ``accuracy(grid=)`` scales it."""

    def poses(self) -> NDArray[np.float64]:
        """The poses (..., 6), SI."""


class Spread(TypedDict):
    """Worst case and RMS of one displacement (model unit or rad)."""

    worst: float
    rms: float


class Dominant(TypedDict):
    """What :meth:`AccuracyBudget.dominant` returns."""

    component: str
    worst: float
    source: str
    term: float
    share: float
    terms: dict[str, float]


class SourceRecord(TypedDict):
    """One error source in :meth:`AccuracyBudget.summary`."""

    name: str
    kind: str
    half_width: float
    unit: str


class _WorstPose(TypedDict):
    index: int
    pose: dict[str, float]
    worst: float
    points: dict[str, Spread]
    pose_coordinates: dict[str, Spread]
    dominant: Dominant


class WorstPose(_WorstPose, total=False):
    """The worst pose of :meth:`AccuracyBudget.summary`; ``rows`` with ``selection=``."""

    rows: dict[str, Spread]


class _BudgetSummary(TypedDict):
    unit: str
    angle_unit: str
    n_poses: int
    n_ok: int
    sources: list[SourceRecord]
    worst_pose: Optional[WorstPose]


class BudgetSummary(_BudgetSummary, total=False):
    """What :meth:`AccuracyBudget.summary` returns (JSON-ready); ``files`` is the CLI's."""

    files: list[str]


@dataclass(frozen=True)
class AccuracyBudget:
    """First-order displacement of the platform for the given error sources, per pose.

    Lengths are in ``unit`` (the model's), angles in rad. ``N`` poses (``shape`` the grid's
    shape, ``(N,)`` for a list, ``(1,)`` for one pose), ``m`` points, ``n`` sources.

    Attributes
    ----------
    poses : (N, 6)
        The poses with their dependent coordinates solved.
    status, problems : (N,)
        The evaluation's status per pose (``ok`` or why there is no budget: NaN there).
    sources, kinds, lengths, half_widths : (n,)
        Each error source: its name (an actuated joint, a design parameter), ``actuator`` or
        ``design``, True for a length, its half-width ``e_j`` (unit or rad).
    point_names : (m,)
    point_jacobian : (N, m, 3, n)
        ``d B_k / d e_j`` (the actuators and the other parameters held).
    pose_jacobian : (N, 6, n)
        ``d (x, y, z, rx, ry, rz) / d e_j``.
    point_worst, point_rms : (N, m, 3)
        Worst-case and RMS displacement of each point's components.
    point_worst_norm, point_rms_norm : (N, m)
        Worst-case and RMS of each point's 3-D displacement (its norm).
    pose_worst, pose_rms : (N, 6)
        Worst-case and RMS of each pose coordinate.
    rows, row_jacobian, row_worst, row_rms : selection rows (r,), (N, r, n), (N, r), (N, r)
        With ``selection=``: the displacements along the selection's rows ``S d B``
        (``S`` at the nominal pose); None without.
    """

    def __post_init__(self) -> None:
        freeze_fields(self)

    poses: np.ndarray
    shape: tuple
    status: np.ndarray
    problems: tuple
    sources: tuple
    kinds: tuple
    lengths: tuple
    half_widths: np.ndarray
    point_names: tuple
    point_jacobian: np.ndarray
    pose_jacobian: np.ndarray
    point_worst: np.ndarray
    point_rms: np.ndarray
    point_worst_norm: np.ndarray
    point_rms_norm: np.ndarray
    pose_worst: np.ndarray
    pose_rms: np.ndarray
    unit: str
    selection: Optional[str] = None
    rows: Optional[tuple] = None
    row_jacobian: Optional[np.ndarray] = None
    row_worst: Optional[np.ndarray] = None
    row_rms: Optional[np.ndarray] = None

    @property
    def worst(self) -> NDArray[np.float64]:
        """Per pose (N,) the largest worst-case displacement: of the selection's rows with
        ``selection=``, else of the points' 3-D positions (NaN where no budget)."""
        values = self.row_worst if self.row_worst is not None else self.point_worst_norm
        out = np.full(len(self.status), np.nan)
        ok = np.isfinite(values).all(axis=1) & (values.shape[1] > 0)
        out[ok] = values[ok].max(axis=1)
        return out

    def worst_pose(self) -> Optional[int]:
        """The index of the pose with the largest :attr:`worst` (None: no pose has a budget)."""
        w = self.worst
        return int(np.nanargmax(w)) if np.isfinite(w).any() else None

    def dominant(self, i: int) -> Dominant:
        """At pose ``i``: the displacement component with the largest worst case
        (``component``), the source with the largest term ``|J_ij| e_j`` there
        (``source``, ``term``, ``share`` of the worst case) and every source's term."""
        if self.row_jacobian is not None and self.rows is not None:
            jac, names = self.row_jacobian[i], list(self.rows)
        else:
            jac = self.point_jacobian[i].reshape(-1, len(self.sources))
            names = [f"{p}.{c}" for p in self.point_names for c in "xyz"]
        terms = np.abs(jac) * self.half_widths[None, :]
        row = int(np.argmax(terms.sum(axis=1)))
        j = int(np.argmax(terms[row]))
        total = float(terms[row].sum())
        return {
            "component": names[row],
            "worst": total,
            "source": self.sources[j],
            "term": float(terms[row, j]),
            "share": float(terms[row, j] / total) if total > 0 else float("nan"),
            "terms": {s: float(t) for s, t in zip(self.sources, terms[row])},
        }

    def summary(self) -> BudgetSummary:
        """JSON-ready: the worst pose, its displacements and the dominant source there."""
        i = self.worst_pose()
        return {
            "unit": self.unit,
            "angle_unit": "rad",
            "n_poses": int(len(self.status)),
            "n_ok": int(np.sum(self.status == "ok")),
            "sources": [
                {"name": s, "kind": k, "half_width": float(e),
                 "unit": self.unit if ln else "rad"}
                for s, k, ln, e in zip(self.sources, self.kinds, self.lengths, self.half_widths)
            ],
            "worst_pose": None if i is None else self._worst_pose_record(i),
        }

    def _worst_pose_record(self, i: int) -> WorstPose:
        out: WorstPose = {
            "index": i,
            "pose": dict(zip(POSE_COORDS, map(float, self.poses[i]))),
            "worst": float(self.worst[i]),
            "points": {p: {"worst": float(w), "rms": float(r)} for p, w, r in zip(
                self.point_names, self.point_worst_norm[i], self.point_rms_norm[i])},
            "pose_coordinates": {c: {"worst": float(w), "rms": float(r)} for c, w, r in zip(
                POSE_COORDS, self.pose_worst[i], self.pose_rms[i])},
            "dominant": self.dominant(i),
        }
        if self.rows is not None and self.row_worst is not None and self.row_rms is not None:
            out["rows"] = {
                name: {"worst": float(w), "rms": float(r)}
                for name, w, r in zip(self.rows, self.row_worst[i], self.row_rms[i])}
        return out


def zonotope_radius(generators: NDArray[np.float64]) -> NDArray[np.float64]:
    """``max |sum_j s_j g_j|`` over ``s`` in ``[-1, 1]^n`` for generators (..., 3, n).

    The maximum of a convex function over the zonotope is at a vertex; every vertex of a 3-D
    zonotope has the signs ``s_j = sign(u . g_j)`` of a normal ``u`` of one of its faces,
    ``u = g_a x g_b``, the two generators of that face taking each sign (and, for a flat or
    a segment zonotope, ``u`` along a generator or in its plane). All those candidates are
    points of the zonotope, so their largest norm is the maximum."""
    g = np.asarray(generators, float)
    lead, n = g.shape[:-2], g.shape[-1]
    if n == 0:
        return np.zeros(lead)
    flat = g.reshape(-1, 3, n)
    pairs = [(a, b) for a in range(n) for b in range(a + 1, n)]
    # candidate normals: each generator, each pair's cross product and the in-plane normals
    # of a flat pair; rows: (normal index, free generators, their signs)
    rows: list[tuple[int, tuple[int, ...], tuple[float, ...]]] = [(j, (), ()) for j in range(n)]
    for p, (a, b) in enumerate(pairs):
        base = n + 3 * p
        rows += [(base, (a, b), combo) for combo in itertools.product((1.0, -1.0), repeat=2)]
        rows += [(base + 1 + side, (free,), (sign,)) for side, free in enumerate((a, b))
                 for sign in (1.0, -1.0)]
    which = np.array([r[0] for r in rows])
    free = np.zeros((len(rows), n), dtype=bool)
    value = np.zeros((len(rows), n))
    for t, (_, ids, signs) in enumerate(rows):
        free[t, list(ids)] = True
        value[t, list(ids)] = signs
    best = np.zeros(len(flat))
    for start in range(0, len(flat), ZONOTOPE_CHUNK):
        chunk = flat[start:start + ZONOTOPE_CHUNK]
        cols = np.moveaxis(chunk, -1, 1)  # (P, n, 3)
        normals = [cols]
        if pairs:
            ia, ib = np.array(pairs).T
            cross = np.cross(cols[:, ia], cols[:, ib])
            normals.append(np.stack([cross, np.cross(cross, cols[:, ia]),
                                     np.cross(cross, cols[:, ib])], axis=2).reshape(
                                         len(chunk), -1, 3))
        u = np.concatenate(normals, axis=1)  # (P, n + 3 pairs, 3)
        signs = np.sign(np.einsum("pkc,pcn->pkn", u, chunk))
        signs[signs == 0] = 1.0
        chosen = np.where(free[None], value[None], signs[:, which])  # (P, T, n)
        points = np.einsum("pcn,ptn->ptc", chunk, chosen)
        best[start:start + len(chunk)] = np.linalg.norm(points, axis=-1).max(axis=1)
    return best.reshape(lead)


def _worst_rms(jac: NDArray[np.float64], e: NDArray[np.float64]) -> tuple:
    scaled = jac * e
    return np.abs(scaled).sum(axis=-1), np.sqrt(np.sum(scaled**2, axis=-1) / 3.0)


def _poses(model: Any, pose: Any, grid: Any) -> tuple[NDArray[np.float64], tuple]:
    if (pose is None) == (grid is None):
        raise InputError("give pose= (one pose) or grid= (poses (..., 6)), not both or neither",
                         param=("pose", "grid"))
    if pose is not None:
        return _pose_and_given(pose)[0][None], (1,)
    if hasattr(grid, "poses") and callable(grid.poses):  # a study Grid (SI)
        array = np.asarray(grid.poses(), float) * np.r_[[length_scale(model.length_unit)] * 3,
                                                         [1.0] * 3]
    else:
        array = np.asarray(grid, float)
    if array.ndim < 1 or array.shape[-1] != 6:
        raise InputError(f"grid: shape {array.shape}; give poses (..., 6)", param="grid")
    return check_poses(array.reshape(-1, 6)), tuple(array.shape[:-1])


def _design_columns(model: Any, ev: Any, i: int, designs: list[Source]) -> tuple:
    """``(d B (m, 3, k), d pose (6, k))`` of the design parameters at fixed actuators."""
    diff = LoopDifferential(model, ev.state.configurations[i])
    ja = np.asarray(ev.Ja[i], float)
    einv = diff.euler_inverse
    rates = np.concatenate([ja[:3], einv @ ja[3:]])
    a = diff.points - diff.centre
    d_points, d_pose = [], []
    for source in designs:
        try:
            own = mechanism_direction(diff, source.name)
            xi, moved, shifts = own if own is not None else (
                *diff.design_direction(source.name), {})
        except InputError as exc:  # the sensitivity API's message names wrt=
            raise InputError(str(exc).replace(f"wrt={source.name!r}",
                                              f"tolerance= ({source.name!r})"),
                             param="tolerance") from None
        dq, residual = diff.tangent("design", -1, xi, moved, shifts)
        if residual > TANGENT_TOL:
            raise ModelError(
                f"{model.source}: tolerance {source.name!r}: the loops do not absorb this "
                f"change at pose {i} ({', '.join(f'{v:.6g}' for v in ev.state.pose[i])}; "
                f"relative residual {residual:.3g}): to first order the mechanism does not "
                "assemble with it (e.g. a planar loop's axis tilted out of its plane)")
        _, motion = diff.motion_of(Direction(dq, xi, moved, shifts))
        dqa = diff.selector @ dq  # (dq_a/dp)|_x: the inverse-kinematics sensitivity
        dc = motion(diff.platform_joint, diff.centre)
        dw = motion.body(diff.platform_joint)[3:]
        at_x = np.concatenate([dc, einv @ dw])
        d_pose.append(at_x - rates @ dqa)
        moved_points = np.array([motion(j, p) + motion.shift(("point", k)) for k, (j, p) in
                                 enumerate(zip(diff.point_joints, diff.points))]).reshape(-1, 3)
        twist = ja @ dqa
        d_points.append(moved_points - (twist[:3][None] - (skew(a) @ twist[3:])))
    return np.stack(d_points, axis=-1), np.stack(d_pose, axis=-1)


def accuracy(
    model: Engine,
    pose: Union[ArrayLike, dict[str, float], None] = None,
    grid: Union[ArrayLike, PoseGrid, None] = None,
    resolution: Resolution = None,
    tolerance: Tolerance = None,
    selection: Optional[str] = None,
    limits: bool = True,
) -> AccuracyBudget:
    """The first-order accuracy budget of ``model`` at one pose or over a grid.

    Parameters
    ----------
    model : Engine
        A loaded model (:func:`pm_dhj.load`). A closed form takes ``resolution`` only; a
        closed-loop model (URDF, MJCF, SDF) takes ``tolerance`` too.
    pose : dict or array (6,), optional
        One pose, as :func:`pm_dhj.query` takes it (model unit, rad).
    grid : array (..., 6) or Grid, optional
        Poses in the model's unit (a :class:`~pm_dhj.study.grid.Grid` is SI: it is scaled).
    resolution : str, number, sequence or mapping, optional
        The actuators' half-widths: ``"1um"`` or ``"0.01deg"`` (every actuator of that type),
        ``"1um,0.01deg"``, one value per actuator, or ``{joint: value}``
        (:func:`~pm_dhj.differentiation.error_sources.resolution_sources`). Numbers in the
        model's unit or rad.
    tolerance : str or mapping, optional
        Design half-widths ``"ra=0.05mm,l=0.1mm"`` or ``{"JOINT.xyz[0]": 5e-5}`` (parameters as
        :func:`pm_dhj.sensitivity` names them).
    selection : str, optional
        An extended selection: the budget of its rows too (``S`` held at the nominal pose).
    limits : bool
        A pose beyond a joint limit gets no budget (status ``limit``), as in
        :func:`pm_dhj.evaluate`.

    Returns
    -------
    AccuracyBudget

    Raises
    ------
    InputError
        Neither or both of ``pose`` and ``grid``; no error source; a malformed half-width.
    ModelError
        A tolerance on a closed form; a tolerance whose change the loops do not determine at
        any pose (at some poses only: those get no budget, status ``singular`` and the reason).
    """
    array, shape = _poses(model, pose, grid)
    actuated = model.actuator_names
    unit = model.length_unit
    sources = resolution_sources(actuated, tuple(model.actuated_lengths), resolution, unit) + \
        tolerance_sources(tolerance, actuated, unit)
    if not sources:
        raise InputError("give resolution= (actuators) or tolerance= (design parameters)",
                         param=("resolution", "tolerance"))
    designs = [s for s in sources if s.kind == "design"]
    if designs and not capabilities_of(model).differentiable:
        raise ModelError(
            f"{model.source}: tolerance: design tolerances are differentiated on a loaded "
            "closed-loop model (pm_dhj.load: URDF, xacro, MJCF, SDF), not on a closed form")
    ev = evaluate(model, array, selection_of(model, selection), allow_singular=True,
                  limits=limits)
    n_pose, m, n = len(array), ev.state.points.shape[1], len(sources)
    e = np.array([s.half_width for s in sources])
    pts = np.full((n_pose, m, 3, n), np.nan)
    pj = np.full((n_pose, 6, n), np.nan)
    act = [k for k, s in enumerate(sources) if s.kind == "actuator"]
    act_cols = [actuated.index(sources[k].name) for k in act]
    des = [k for k, s in enumerate(sources) if s.kind == "design"]
    status = np.array(ev.status, dtype=object)
    problems = list(ev.problems)
    failures: list[ModelError] = []
    for i in range(n_pose):
        # the budget needs J_a only: where G^T is regular (finite cond(G)) J_a exists, even
        # where the selection's J_dh is singular or invalid
        if status[i] not in BUDGET_STATUSES or not np.isfinite(ev.cond_G[i]):
            continue
        ja = np.asarray(ev.Ja[i], float)
        if not np.isfinite(ja).all():
            continue
        a = np.asarray(ev.state.points[i], float)
        einv = euler_rate_inverse(ev.state.pose[i, 3], ev.state.pose[i, 4])
        cols = ja[:, act_cols]
        pj[i][:, act] = np.concatenate([cols[:3], einv @ cols[3:]])
        pts[i][..., act] = cols[:3][None] - skew(a) @ cols[3:][None]
        if des:
            try:
                pts[i][..., des], pj[i][:, des] = _design_columns(model, ev, i, designs)
            except ModelError as exc:  # this pose only: its loops do not absorb the change
                failures.append(exc)
                pts[i], pj[i], status[i], problems[i] = np.nan, np.nan, "singular", str(exc)
                continue
        if selection is None or status[i] == "singular":
            status[i], problems[i] = "ok", ""
    if failures and not np.any(status == "ok"):
        raise failures[0]
    worst, rms = _worst_rms(pts, e)
    pose_worst, pose_rms = _worst_rms(pj, e)
    norm_worst = zonotope_radius(pts * e)
    norm_rms = np.sqrt(np.sum(rms**2, axis=-1))
    rows = row_jac = row_worst = row_rms = None
    if selection is not None:
        S = np.asarray(ev.S, float)  # (N, r, 3m)
        row_jac = np.einsum("irk,ikn->irn", S, pts.reshape(n_pose, 3 * m, n))
        row_worst, row_rms = _worst_rms(row_jac, e)
        texts = [t.strip() for t in str(selection).split(";") if t.strip()]
        rows = tuple(texts if len(texts) == S.shape[1] else
                     (f"row {r + 1}" for r in range(S.shape[1])))
    return AccuracyBudget(
        np.asarray(ev.state.pose, float), shape, status.astype(str), tuple(problems),
        tuple(s.name for s in sources), tuple(s.kind for s in sources),
        tuple(s.length for s in sources), e, tuple(model.point_names), pts, pj, worst, rms,
        norm_worst, norm_rms, pose_worst, pose_rms, unit, selection, rows, row_jac, row_worst,
        row_rms,
    )


__all__ = ["AccuracyBudget", "accuracy", "zonotope_radius"]
