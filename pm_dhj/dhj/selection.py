"""DHJ stage, selection: the extended selection matrix ``S`` (seed eq. vps, sel_mat) at poses.

A spec has rows separated by ``;``; a row is a signed sum of terms; a term is ``DIR@P`` (the
``DIR`` in {x, y, z} component of the velocity of platform point ``P``, 1-based) or
``DIR@(P,Q,...)``: the ``DIR`` component of the velocity of the *virtual point*
``sum_k lambda_k B_k`` with ``sum_k lambda_k = 1`` at which the mechanism's dependent twist
components drop out (the weights are solved from the geometry at each pose; where the
cancellation leaves freedom the minimum-norm weights are used, e.g. the midpoint). A term may
carry a factor, ``0.5*z@1``. Single-component rows give the "usual" 0/1 selection matrices.

``S`` has shape ``(f, 3m)`` and multiplies the stacked point velocities ``v_p = V_p x_dot``.
A selection is valid at a pose when every dependent column of ``S V_p`` vanishes and the
reduced ``f x f`` block on the independent columns is nonsingular.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Optional, Union

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.conventions import TWIST_NAMES
from pm_dhj.core.errors import Problem, SelectionError
from pm_dhj.core.readonly import freeze_fields, readonly
from pm_dhj.core.spatial import point_velocity_matrix, point_velocity_rows
from pm_dhj.dhj.grammar import DIRECTIONS, SelectionSpec

if TYPE_CHECKING:  # annotations only
    from pm_dhj.core.conventions import MotionType
    from pm_dhj.dhj.grammar import Term


ZERO_TOL = 1e-9
RANK_RCOND = 1e-7
"""Smallest singular-value ratio of the reduced block of S V_p (scaled) for a valid selection."""


@dataclass(frozen=True)
class CompiledSelection:
    """``S`` evaluated at a batch of poses.

    Attributes
    ----------
    spec : SelectionSpec
    matrix : array (N, f, 3m)
        ``S``; NaN rows where a virtual point does not exist.
    reduced : array (N, f, 6)
        ``S V_p``.
    problems : list of Problem
        Per pose, why the selection is invalid there ("" where valid); ``row`` names the row.
    """

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    spec: SelectionSpec
    matrix: np.ndarray
    reduced: np.ndarray
    problems: list

    @property
    def valid(self) -> NDArray[Any]:
        return readonly(np.array([not p for p in self.problems], dtype=bool))


def characteristic_length(
    points: NDArray[Any], fallback: Optional[NDArray[Any]] = None
) -> NDArray[Any]:
    """Largest distance of a platform point from the platform centre, per pose.

    Where the points coincide with the centre (below 1e-9 of ``fallback``, e.g. one point at
    the platform origin) the length is ``fallback`` (per pose, in the same unit); without one,
    or where it is 0 too, 1 (the ``w`` columns of ``S V_p`` are then zero and any scale fits).
    """
    length = np.max(np.linalg.norm(points, axis=-1), axis=-1)
    if fallback is not None:
        fallback = np.broadcast_to(np.asarray(fallback, dtype=float), length.shape)
        length = np.where(length > 1e-9 * fallback, length, fallback)
    return np.where(length > 0, length, 1.0)


def column_scale(points: NDArray[Any]) -> NDArray[Any]:
    """Per-pose scale that makes the columns of ``S V_p`` dimensionless: 1 for v, 1/L for w."""
    length = characteristic_length(points)
    return np.concatenate(
        [np.ones(length.shape + (3,)), np.repeat(1 / length[..., None], 3, -1)], -1
    )


def virtual_point_weights(
    points: NDArray[Any], term: Term, dependent: tuple[int, ...]
) -> tuple[NDArray[Any], ...]:
    """Weights ``lambda`` (N, n) of the virtual point of ``term`` (sum 1, dependent columns 0).

    Returns the minimum-norm solution and a bool array (N,) telling where it is exact.
    """
    rows = point_velocity_rows(points[:, list(term.points)])[:, :, term.direction, :]
    scale = column_scale(points)[:, None, :]
    coeffs = (rows * scale)[..., list(dependent)]
    # A dependent column the term's points do not see (below ZERO_TOL of the unit-free scale,
    # e.g. a translational PM's rotations, 1e-17 of round-off) constrains nothing: exactly 0,
    # so that the weights are the exact problem's minimum-norm ones, continuous in the pose,
    # and not a function of the round-off of the point coordinates.
    size = np.max(np.abs(coeffs), axis=1, keepdims=True)
    coeffs = np.where(size > ZERO_TOL, coeffs, 0.0)
    system = np.concatenate(
        [np.ones(coeffs.shape[:1] + (1, coeffs.shape[1])), np.swapaxes(coeffs, 1, 2)], axis=1
    )
    rhs = np.zeros(system.shape[:2])
    rhs[:, 0] = 1.0
    weights = _minimum_norm_solution(system, rhs)
    exact = np.linalg.norm(np.einsum("nij,nj->ni", system, weights) - rhs, axis=-1) < ZERO_TOL
    return weights, exact


def _minimum_norm_solution(system, rhs):
    """``pinv(A) b`` batched; via the normal equations ``A^T (A A^T)^-1 b`` where ``A A^T`` is
    well conditioned (fast), via the pseudo-inverse elsewhere (e.g. coincident offsets)."""
    # rows that vanish at every pose (a dependent column the term's direction never sees)
    # constrain nothing: dropped, so that the normal equations stay regular
    keep = np.any(np.abs(system) > 0.0, axis=(0, 2))
    system, rhs = system[:, keep], rhs[:, keep]
    gram = system @ np.swapaxes(system, -1, -2)
    eig = np.linalg.eigvalsh(gram)
    regular = eig[:, 0] > 1e-10 * np.maximum(eig[:, -1], 1e-300)
    out = np.empty(system.shape[::2])
    if regular.any():
        y = np.linalg.solve(gram[regular], rhs[regular][..., None])
        out[regular] = (np.swapaxes(system[regular], -1, -2) @ y)[..., 0]
    if (~regular).any():
        out[~regular] = np.einsum("nij,nj->ni", np.linalg.pinv(system[~regular]), rhs[~regular])
    return out


def check_selection(
    spec: Union[str, SelectionSpec], n_points: int, motion: MotionType
) -> SelectionSpec:
    """``spec`` (text or :class:`SelectionSpec`) parsed for ``n_points`` platform points, with
    exactly ``motion.dof`` rows; else a :class:`SelectionError` naming the row. Cheap: call it
    before a sweep so that a bad spec fails at once, not pose by pose."""
    if not isinstance(spec, SelectionSpec):
        spec = SelectionSpec.parse(spec, n_points)
    if len(spec.rows) != motion.dof:
        raise SelectionError(
            f"selection has {len(spec.rows)} rows but the motion {motion.name} has "
            f"{motion.dof} independent components; give exactly {motion.dof} rows"
        )
    return spec


def compile_selection(
    spec: Union[str, SelectionSpec],
    points: NDArray[Any],
    motion: MotionType,
    allow_singular: bool = False,
    zero_tol: float = ZERO_TOL,
) -> CompiledSelection:
    """Evaluate ``spec`` at a batch of platform-point offsets (seed eq. sel_mat, vps).

    Parameters
    ----------
    spec : SelectionSpec or str
    points : array, shape (N, m, 3)
        Offsets ``a_i`` of the platform points from the platform centre, world axes.
    motion : MotionType
    allow_singular : bool
        Build ``S`` even where it is invalid (the problems are still reported), so that for
        instance the paper's printed S can be studied.
    zero_tol : float
        The unit-free size below which a dependent column of ``S V_p`` counts as zero
        (:data:`ZERO_TOL`; larger for a model whose loops are rounded: its platform is tilted
        by the rounding, so the dependent motions leak at that level).

    Returns
    -------
    CompiledSelection

    Raises
    ------
    SelectionError
        If the number of rows differs from the mobility, or (``allow_singular`` false) the
        selection is invalid at every pose given; the message names the row.
    """
    points = np.asarray(points, dtype=float)
    spec = check_selection(spec, points.shape[-2], motion)
    n, m = points.shape[0], points.shape[1]
    matrix = np.zeros((n, len(spec.rows), 3 * m))
    problems = [Problem("")] * n
    for r, row in enumerate(spec.rows):
        for term in row:
            weights, exact = term_weights(points, term, motion.dependent)
            for k, p in enumerate(term.points):
                matrix[:, r, 3 * p + term.direction] += term.coefficient * weights[:, k]
            for i in np.flatnonzero(~exact):
                problems[i] = problems[i] or _virtual_point_problem(points[i], term, r + 1, motion)
    reduced = matrix @ point_velocity_matrix(points)
    for i in np.flatnonzero(~_reduced_ok(reduced, points, motion, zero_tol)):
        problems[i] = problems[i] or _reduced_problem(reduced[i], points[i], motion, zero_tol)
    result = CompiledSelection(spec, matrix, reduced, problems)
    if not allow_singular and not result.valid.any():
        first = problems[0]
        raise SelectionError(f"selection {str(spec)!r}: {first}", row=first.row, rows=first.rows)
    return result


def term_weights(
    points: NDArray[Any], term: Term, dependent: tuple[int, ...]
) -> tuple[NDArray[Any], ...]:
    if len(term.points) == 1:
        return np.ones((points.shape[0], 1)), np.ones(points.shape[0], dtype=bool)
    return virtual_point_weights(points, term, dependent)


def _virtual_point_problem(points, term, row, motion):
    """Explain why no virtual point of ``term`` cancels the dependent components."""
    rows = point_velocity_rows(points[list(term.points)])[:, term.direction, :]
    scale = column_scale(points[None])[0]
    labels = ", ".join(str(p + 1) for p in term.points)
    for j in motion.dependent:
        coeffs = rows[:, j]
        if np.ptp(coeffs * scale[j]) < ZERO_TOL and abs(coeffs[0] * scale[j]) >= ZERO_TOL:
            return Problem(
                f"row {row}: " + _equal_coefficient_reason(term, j, coeffs[0], labels), row=row
            )
    names = " and ".join(TWIST_NAMES[j] for j in motion.dependent)
    return Problem(
        f"row {row}: term {term.label()}: no point on the affine hull of points "
        f"{labels} cancels {names} together",
        row=row,
    )


def _equal_coefficient_reason(term, component, value, labels):
    if component < 3:
        return (
            f"term {term.label()}: {TWIST_NAMES[component]} enters the "
            f"{DIRECTIONS[term.direction]} velocity of every point with weight 1, no virtual "
            f"point cancels it"
        )
    offset_axis = 3 - (component - 3) - term.direction
    axis = DIRECTIONS[offset_axis]
    return (
        f"points {labels.replace(', ', ' and ') if labels.count(',') == 1 else labels} have equal "
        f"{axis} offsets (a_{axis} = {abs(value):.6g}), no virtual point cancels "
        f"{TWIST_NAMES[component]}"
    )


def _reduced_ok(reduced, points, motion, zero_tol=ZERO_TOL):
    """Batched test: dependent columns of ``S V_p`` vanish and the reduced block has full rank."""
    scaled = reduced * column_scale(points)[:, None, :]
    with np.errstate(invalid="ignore"):
        no_leak = np.all(np.abs(scaled[..., list(motion.dependent)]) < zero_tol, axis=(-2, -1))
        finite = np.all(np.isfinite(scaled), axis=(-2, -1))
        block = np.where(finite[:, None, None], scaled, 0.0)[..., list(motion.independent)]
        if block.shape[-2] < block.shape[-1]:  # fewer rows than twist components (joints)
            gram = block @ np.swapaxes(block, -1, -2)  # the rows' rank
        else:
            gram = np.swapaxes(block, -1, -2) @ block
        eig = np.linalg.eigvalsh(gram)  # squared singular values
        full_rank = eig[:, 0] >= RANK_RCOND**2 * np.maximum(eig[:, -1], 1e-300)
    return no_leak & finite & full_rank


def _reduced_problem(reduced, points, motion, zero_tol=ZERO_TOL):
    """Dependent columns must vanish; the independent block must be nonsingular."""
    scale = column_scale(points[None])[0]
    scaled = reduced * scale
    for r, row in enumerate(scaled):
        leaks = [j for j in motion.dependent if abs(row[j]) >= zero_tol]
        if leaks:
            j = leaks[0]
            return Problem(
                f"row {r + 1}: {TWIST_NAMES[j]} does not drop out (coefficient "
                f"{reduced[r, j]:.6g} in S V_p); the row mixes the dependent motion "
                "into J_dh",
                row=r + 1,
            )
    block = scaled[:, list(motion.independent)]
    u, sv, _ = np.linalg.svd(block)
    if sv[-1] >= RANK_RCOND * max(sv[0], 1e-300):
        return Problem("")
    rows = np.flatnonzero(np.abs(u[:, -1]) > 1e-6) + 1
    return Problem(
        f"rows {_ranges(rows)} are dependent: {_column_reason(reduced, motion, sv)}",
        rows=tuple(int(r) for r in rows),
    )


def _column_reason(reduced, motion, sv):
    """Why the independent columns of S V_p are dependent; ``sv``: the singular values the
    rank test used (so that the rank named is the one that failed it)."""
    cols = list(motion.independent)
    scale = max(np.abs(reduced).max(), 1e-300)
    for i, j in itertools.combinations(cols, 2):
        if np.abs(reduced[:, i] - reduced[:, j]).max() < ZERO_TOL * scale:
            return f"columns {TWIST_NAMES[i]} and {TWIST_NAMES[j]} of S V_p coincide"
    for j in cols:
        if np.abs(reduced[:, j]).max() < ZERO_TOL * scale:
            return f"column {TWIST_NAMES[j]} of S V_p is zero (no row sees {TWIST_NAMES[j]})"
    rank = int(np.sum(sv >= RANK_RCOND * max(sv[0], 1e-300)))
    return f"S V_p has rank {rank} < {motion.dof} on the independent columns"


def _ranges(numbers):
    """``[1, 2, 3, 5]`` -> ``"1-3, 5"``."""
    out = []
    for _, run in itertools.groupby(enumerate(numbers), lambda t: t[1] - t[0]):
        grp = [v for _, v in run]
        out.append(str(grp[0]) if len(grp) == 1 else f"{grp[0]}-{grp[-1]}")
    return ", ".join(out)
