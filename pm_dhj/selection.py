"""The extended selection matrix ``S`` (seed eq. vps, sel_mat), built from a text spec.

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
import itertools
import math
import re
from dataclasses import dataclass

import numpy as np

from .errors import SelectionError
from .motion import TWIST_NAMES
from .screws import point_velocity_matrix, point_velocity_rows

DIRECTIONS = "xyz"
ZERO_TOL = 1e-9
RANK_RCOND = 1e-7
"""Smallest singular-value ratio of the reduced block of S V_p (scaled) for a valid selection."""
_NUMBER = r"(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_TERM = re.compile(
    rf"\s*(?P<sign>[+-])?\s*(?:(?P<coef>{_NUMBER})\s*\*)?\s*(?P<dir>[a-z]+)\s*@\s*"
    rf"(?P<pts>\d+|\(\s*\d+(?:\s*,\s*\d+)*\s*\))\s*"
)


@dataclass(frozen=True)
class Term:
    """``coefficient * DIR@(points)``; ``direction`` 0..2, ``points`` 0-based."""

    direction: int
    points: tuple
    coefficient: float = 1.0

    def label(self):
        pts = [str(p + 1) for p in self.points]
        where = pts[0] if len(pts) == 1 else "(" + ",".join(pts) + ")"
        return f"{DIRECTIONS[self.direction]}@{where}"


@dataclass(frozen=True)
class SelectionSpec:
    """A parsed selection spec: a tuple of rows, each a tuple of :class:`Term`."""

    rows: tuple

    @classmethod
    def parse(cls, text, n_points):
        """Parse ``text`` for a model with ``n_points`` platform points.

        >>> str(SelectionSpec.parse("y@(1,3); z@1; z@2; z@3", 4))
        'y@(1,3); z@1; z@2; z@3'
        """
        rows = [r for r in str(text).split(";")]
        if not any(r.strip() for r in rows):
            raise SelectionError("selection: empty spec; give rows such as 'y@(1,3); z@1; z@2; z@3'")
        return cls(tuple(_parse_row(r, i + 1, n_points) for i, r in enumerate(rows)))

    def __str__(self):
        return "; ".join(_row_text(row) for row in self.rows)


def _row_text(row):
    out = ""
    for k, term in enumerate(row):
        sign = "-" if term.coefficient < 0 else "+"
        mag = abs(term.coefficient)
        body = term.label() if mag == 1.0 else f"{mag:g}*{term.label()}"
        out += (body if sign == "+" else "-" + body) if k == 0 else f" {sign} {body}"
    return out.replace(" + ", "+").replace(" - ", "-")


def _parse_row(text, row, n_points):
    if not text.strip():
        raise SelectionError(f"row {row}: empty (two ';' in a row?)", row=row)
    terms, pos = [], 0
    while pos < len(text):
        match = _TERM.match(text, pos)
        if not match or (terms and not match.group("sign")):
            raise SelectionError(
                f"row {row}: cannot read {text[pos:].strip()!r}: expected DIR@P or DIR@(P,Q,...) "
                "joined by + or -", row=row)
        terms.append(_make_term(match, row, n_points))
        pos = match.end()
    return tuple(terms)


def _make_term(match, row, n_points):
    direction = match.group("dir")
    if direction not in DIRECTIONS:
        raise SelectionError(f"row {row}: component {direction!r} is not one of x, y, z", row=row)
    points = tuple(int(p) for p in re.findall(r"\d+", match.group("pts")))
    for p in points:
        if not 1 <= p <= n_points:
            raise SelectionError(f"row {row}: point {p} does not exist (the model has {n_points} "
                                 f"points, numbered 1..{n_points})", row=row)
    if len(set(points)) != len(points):
        raise SelectionError(f"row {row}: a point is repeated in {match.group('pts')}", row=row)
    coef = float(match.group("coef") or 1.0) * (-1.0 if match.group("sign") == "-" else 1.0)
    return Term("xyz".index(direction), tuple(p - 1 for p in points), coef)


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
    problems : list of str
        Per pose, why the selection is invalid there ("" where valid).
    """

    spec: SelectionSpec
    matrix: np.ndarray
    reduced: np.ndarray
    problems: list

    @property
    def valid(self):
        return np.array([not p for p in self.problems], dtype=bool)


def characteristic_length(points):
    """Largest distance of a platform point from the platform centre, per pose (>= tiny)."""
    return np.maximum(np.max(np.linalg.norm(points, axis=-1), axis=-1), 1e-300)


def _column_scale(points):
    """Per-pose scale that makes the columns of ``S V_p`` dimensionless: 1 for v, 1/L for w."""
    length = characteristic_length(points)
    return np.concatenate([np.ones(length.shape + (3,)), np.repeat(1 / length[..., None], 3, -1)], -1)


def virtual_point_weights(points, term, dependent):
    """Weights ``lambda`` (N, n) of the virtual point of ``term`` (sum 1, dependent columns 0).

    Returns the minimum-norm solution and a bool array (N,) telling where it is exact.
    """
    rows = point_velocity_rows(points[:, list(term.points)])[:, :, term.direction, :]
    scale = _column_scale(points)[:, None, :]
    coeffs = (rows * scale)[..., list(dependent)]
    system = np.concatenate([np.ones(coeffs.shape[:1] + (1, coeffs.shape[1])),
                             np.swapaxes(coeffs, 1, 2)], axis=1)
    rhs = np.zeros(system.shape[:2])
    rhs[:, 0] = 1.0
    weights = _minimum_norm_solution(system, rhs)
    exact = np.linalg.norm(np.einsum("nij,nj->ni", system, weights) - rhs, axis=-1) < ZERO_TOL
    return weights, exact


def _minimum_norm_solution(system, rhs):
    """``pinv(A) b`` batched; via the normal equations ``A^T (A A^T)^-1 b`` where ``A A^T`` is
    well conditioned (fast), via the pseudo-inverse elsewhere (e.g. coincident offsets)."""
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


def compile_selection(spec, points, motion, allow_singular=False):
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
    if isinstance(spec, str):
        spec = SelectionSpec.parse(spec, points.shape[-2])
    if len(spec.rows) != motion.dof:
        raise SelectionError(f"selection has {len(spec.rows)} rows but the motion {motion.name} has "
                             f"{motion.dof} independent components; give exactly {motion.dof} rows")
    n, m = points.shape[0], points.shape[1]
    matrix = np.zeros((n, len(spec.rows), 3 * m))
    problems = [""] * n
    for r, row in enumerate(spec.rows):
        for term in row:
            weights, exact = _term_weights(points, term, motion.dependent)
            for k, p in enumerate(term.points):
                matrix[:, r, 3 * p + term.direction] += term.coefficient * weights[:, k]
            for i in np.flatnonzero(~exact):
                problems[i] = problems[i] or _virtual_point_problem(points[i], term, r + 1, motion)
    reduced = matrix @ point_velocity_matrix(points)
    for i in np.flatnonzero(~_reduced_ok(reduced, points, motion)):
        problems[i] = problems[i] or _reduced_problem(reduced[i], points[i], motion)
    result = CompiledSelection(spec, matrix, reduced, problems)
    if not allow_singular and not result.valid.any():
        first = problems[0]
        raise SelectionError(f"selection {str(spec)!r}: {first}", row=_row_of(first))
    return result


def _term_weights(points, term, dependent):
    if len(term.points) == 1:
        return np.ones((points.shape[0], 1)), np.ones(points.shape[0], dtype=bool)
    return virtual_point_weights(points, term, dependent)


def _row_of(problem):
    match = re.match(r"row (\d+):", problem)
    return int(match.group(1)) if match else None


def _virtual_point_problem(points, term, row, motion):
    """Explain why no virtual point of ``term`` cancels the dependent components."""
    rows = point_velocity_rows(points[list(term.points)])[:, term.direction, :]
    scale = _column_scale(points[None])[0]
    labels = ", ".join(str(p + 1) for p in term.points)
    for j in motion.dependent:
        coeffs = rows[:, j]
        if np.ptp(coeffs * scale[j]) < ZERO_TOL and abs(coeffs[0] * scale[j]) >= ZERO_TOL:
            return f"row {row}: " + _equal_coefficient_reason(term, j, coeffs[0], labels)
    names = " and ".join(TWIST_NAMES[j] for j in motion.dependent)
    return (f"row {row}: term {term.label()}: no point on the affine hull of points {labels} "
            f"cancels {names} together")


def _equal_coefficient_reason(term, component, value, labels):
    if component < 3:
        return (f"term {term.label()}: {TWIST_NAMES[component]} enters the "
                f"{DIRECTIONS[term.direction]} velocity of every point with weight 1, no virtual "
                f"point cancels it")
    offset_axis = 3 - (component - 3) - term.direction
    axis = DIRECTIONS[offset_axis]
    return (f"points {labels.replace(', ', ' and ') if labels.count(',') == 1 else labels} have equal "
            f"{axis} offsets (a_{axis} = {abs(value):.6g}), no virtual point cancels "
            f"{TWIST_NAMES[component]}")


def _reduced_ok(reduced, points, motion):
    """Batched test: dependent columns of ``S V_p`` vanish and the reduced block has full rank."""
    scaled = reduced * _column_scale(points)[:, None, :]
    with np.errstate(invalid="ignore"):
        no_leak = np.all(np.abs(scaled[..., list(motion.dependent)]) < ZERO_TOL, axis=(-2, -1))
        finite = np.all(np.isfinite(scaled), axis=(-2, -1))
        block = np.where(finite[:, None, None], scaled, 0.0)[..., list(motion.independent)]
        eig = np.linalg.eigvalsh(np.swapaxes(block, -1, -2) @ block)  # squared singular values
        full_rank = eig[:, 0] >= RANK_RCOND**2 * np.maximum(eig[:, -1], 1e-300)
    return no_leak & finite & full_rank


def _reduced_problem(reduced, points, motion):
    """Dependent columns must vanish; the independent block must be nonsingular."""
    scale = _column_scale(points[None])[0]
    scaled = reduced * scale
    for r, row in enumerate(scaled):
        leaks = [j for j in motion.dependent if abs(row[j]) >= ZERO_TOL]
        if leaks:
            j = leaks[0]
            return (f"row {r + 1}: {TWIST_NAMES[j]} does not drop out (coefficient "
                    f"{reduced[r, j]:.6g} in S V_p); the row mixes the dependent motion into J_dh")
    block = scaled[:, list(motion.independent)]
    u, sv, _ = np.linalg.svd(block)
    if sv[-1] >= RANK_RCOND * max(sv[0], 1e-300):
        return ""
    rows = np.flatnonzero(np.abs(u[:, -1]) > 1e-6) + 1
    return f"rows {_ranges(rows)} are dependent: {_column_reason(reduced, motion)}"


def _column_reason(reduced, motion):
    cols = list(motion.independent)
    scale = max(np.abs(reduced).max(), 1e-300)
    for i, j in itertools.combinations(cols, 2):
        if np.abs(reduced[:, i] - reduced[:, j]).max() < ZERO_TOL * scale:
            return f"columns {TWIST_NAMES[i]} and {TWIST_NAMES[j]} of S V_p coincide"
    for j in cols:
        if np.abs(reduced[:, j]).max() < ZERO_TOL * scale:
            return f"column {TWIST_NAMES[j]} of S V_p is zero (no row sees {TWIST_NAMES[j]})"
    rank = np.linalg.matrix_rank(reduced[:, cols] / scale, tol=RANK_RCOND)
    return f"S V_p has rank {rank} < {motion.dof} on the independent columns"


def _ranges(numbers):
    """``[1, 2, 3, 5]`` -> ``"1-3, 5"``."""
    out = []
    for _, grp in itertools.groupby(enumerate(numbers), lambda t: t[1] - t[0]):
        grp = [v for _, v in grp]
        out.append(str(grp[0]) if len(grp) == 1 else f"{grp[0]}-{grp[-1]}")
    return ", ".join(out)


def candidate_rows(points, motion):
    """Every valid single-term row at one pose: single components and pair virtual points.

    Parameters
    ----------
    points : array, shape (m, 3)

    Returns
    -------
    list of (str, array (6,)): the row's spec text and its row of ``S V_p``; rows that give the
    same ``S V_p`` row as an earlier one (e.g. ``y@(1,2)`` when it collapses onto point 2) are
    dropped.
    """
    points = np.asarray(points, dtype=float)
    m = points.shape[0]
    terms = [Term(d, pts) for d in range(3)
             for pts in [(p,) for p in range(m)] + list(itertools.combinations(range(m), 2))]
    found = []
    scale = _column_scale(points[None])[0]
    for term in terms:
        weights, exact = _term_weights(points[None], term, motion.dependent)
        if not exact[0]:
            continue
        rows = point_velocity_rows(points[list(term.points)])[:, term.direction, :]
        row = weights[0] @ rows
        if np.any(np.abs(row[list(motion.dependent)] * scale[list(motion.dependent)]) >= ZERO_TOL):
            continue
        if any(np.abs((row - other) * scale).max() < 1e-9 for _, other in found):
            continue
        found.append((term.label(), row))
    return found


def term_row(points, text, motion):
    """The ``S V_p`` row (N, 6) of a single-term row spec at a batch of poses, NaN where the
    term's virtual point does not exist or a dependent component does not drop out."""
    points = np.asarray(points, dtype=float)
    (term,), = SelectionSpec.parse(text, points.shape[-2]).rows
    weights, exact = _term_weights(points, term, motion.dependent)
    rows = np.einsum("nk,nkj->nj", weights,
                     point_velocity_rows(points[:, list(term.points)])[:, :, term.direction, :])
    dep = list(motion.dependent)
    leak = np.any(np.abs(rows[:, dep] * _column_scale(points)[:, dep]) >= ZERO_TOL, axis=-1)
    rows[~exact | leak] = np.nan
    return rows


MAX_COMBINATIONS = 100_000
"""Square selections enumerated at most; beyond it only single-component rows are combined."""


def selection_candidates(points, motion, max_combinations=MAX_COMBINATIONS):
    """The rows :func:`square_selections` combines, and a note if pair rows had to be left out.

    With ``n`` candidate rows there are ``C(n, f)`` square selections: 66 million for a 6-UPS
    with its pair virtual points. Past ``max_combinations`` only single components are used.
    """
    cands = candidate_rows(points, motion)
    total = math.comb(len(cands), motion.dof)
    if total <= max_combinations:
        return cands, ""
    singles = [c for c in cands if "(" not in c[0]]
    if math.comb(len(singles), motion.dof) > max_combinations:
        raise SelectionError(f"{len(singles)} single-component rows give {math.comb(len(singles), motion.dof):,} "
                             f"square selections, more than {max_combinations:,}; give a selection spec instead")
    return singles, (f"pair virtual points left out: {len(cands)} rows would give {total:,} square selections "
                     f"(more than {max_combinations:,}); the {len(singles)} single components are combined")


def square_selections(points, motion, forward_jac=None, candidates=None):
    """Every valid square selection built from :func:`candidate_rows` at one pose.

    Parameters
    ----------
    points : array (m, 3)
    motion : MotionType
    forward_jac : array (6, f), optional
        ``J_a`` at the pose; when given, each selection carries ``cond(J_dh)`` and the list is
        sorted by it.
    candidates : list, optional
        Rows to combine (default: :func:`selection_candidates`).

    Returns
    -------
    list of dict with ``selection`` (spec text), ``rows`` and, with ``forward_jac``, ``cond_Jdh``.
    """
    cands = selection_candidates(points, motion)[0] if candidates is None else candidates
    if len(cands) < motion.dof:
        return []
    rows = np.array([r for _, r in cands])
    combos = np.array(list(itertools.combinations(range(len(cands)), motion.dof)))
    scale = _column_scale(np.asarray(points, float)[None])[0]
    blocks = (rows * scale)[combos][..., list(motion.independent)]
    sv = np.linalg.svd(blocks, compute_uv=False)
    keep = sv[:, -1] >= RANK_RCOND * sv[:, 0]
    out = [{"selection": "; ".join(cands[k][0] for k in combo), "rows": rows[combo]}
           for combo in combos[keep]]
    if forward_jac is not None:
        jdh = rows[combos[keep]] @ forward_jac
        svj = np.linalg.svd(jdh, compute_uv=False)
        for item, s in zip(out, svj):
            item["cond_Jdh"] = float(s[0] / s[-1])
        out.sort(key=lambda item: item["cond_Jdh"])
    return out
