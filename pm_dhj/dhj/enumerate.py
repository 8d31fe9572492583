"""DHJ stage, enumeration: every valid selection row and square selection at a pose."""

from __future__ import annotations

import itertools
import math
from typing import TYPE_CHECKING, Any, Optional, TypedDict, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.errors import SelectionError
from pm_dhj.core.spatial import point_velocity_rows
from pm_dhj.dhj.arm import evaluate_arm
from pm_dhj.dhj.evaluate import query
from pm_dhj.dhj.grammar import SelectionSpec, Term
from pm_dhj.dhj.selection import RANK_RCOND, ZERO_TOL, column_scale, term_weights

if TYPE_CHECKING:  # annotations only
    from pm_dhj.core.conventions import MotionType
    from pm_dhj.engines.protocol import Engine


class SelectionsFound(TypedDict):
    """What :func:`selections_at` and :func:`arm_selections_at` return."""

    pose: NDArray[np.float64]
    rows: list[str]
    note: str
    selections: list[dict[str, Union[str, float, NDArray[np.float64]]]]
    singular: bool


def candidate_rows(
    points: NDArray[Any], motion: MotionType, largest: Optional[int] = None
) -> list[tuple[str, NDArray[Any]]]:
    """Every valid single-term row at one pose: single components and pair virtual points, and
    triples where those give fewer rows than the motion has freedoms (a translational PM on a
    ring of three points: only the centroid's velocity has no rotation term).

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
    if largest is None:
        found = candidate_rows(points, motion, 2)
        if len(found) < motion.dof:
            found = candidate_rows(points, motion, 3)
        if len(found) < motion.dof:
            found = found + _difference_rows(points, motion, found)
        return found
    m = points.shape[0]
    groups = [g for k in range(1, largest + 1) for g in itertools.combinations(range(m), k)]
    terms = [Term(d, pts) for d in range(3) for pts in groups]
    found = []
    scale = column_scale(points[None])[0]
    for term in terms:
        weights, exact = term_weights(points[None], term, motion.dependent)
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


def _difference_rows(points, motion, found):
    """Rows ``D@P - D@Q`` (one direction, two points) whose dependent components drop out:
    the point velocities' difference ``w x (a_P - a_Q)`` has no ``v``, so a spherical PM
    (dependent translations, where no single point's component is a row) has rows."""
    scale = column_scale(points[None])[0]
    dep = list(motion.dependent)
    out: list[tuple[str, NDArray[Any]]] = []
    rows = point_velocity_rows(points)  # (m, 3, 6)
    for d in range(3):
        for p, q in itertools.combinations(range(points.shape[0]), 2):
            row = rows[p, d] - rows[q, d]
            if np.any(np.abs(row[dep] * scale[dep]) >= ZERO_TOL):
                continue
            if np.abs(row * scale).max() < 1e-9:
                continue  # coincident points: no row
            if any(np.abs((row - other) * scale).max() < 1e-9 for _, other in found + out):
                continue
            terms = (Term(d, (p,)), Term(d, (q,), -1.0))
            out.append((f"{terms[0].label()} - {terms[1].label()}", row))
    return out


def term_row(points: NDArray[Any], text: str, motion: MotionType) -> NDArray[Any]:
    """The ``S V_p`` row (N, 6) of a row spec (a signed sum of terms, e.g. ``y@(1,3)`` or
    ``y@1 - y@3``) at a batch of poses, NaN where a term's virtual point does not exist or a
    dependent component does not drop out of the row."""
    points = np.asarray(points, dtype=float)
    ((*terms,),) = SelectionSpec.parse(text, points.shape[-2]).rows
    rows = np.zeros(points.shape[:1] + (6,))
    exact = np.ones(points.shape[:1], dtype=bool)
    for term in terms:
        weights, ok = term_weights(points, term, motion.dependent)
        rows = rows + term.coefficient * np.einsum(
            "nk,nkj->nj",
            weights,
            point_velocity_rows(points[:, list(term.points)])[:, :, term.direction, :],
        )
        exact &= ok
    dep = list(motion.dependent)
    leak = np.any(np.abs(rows[:, dep] * column_scale(points)[:, dep]) >= ZERO_TOL, axis=-1)
    rows[~exact | leak] = np.nan
    return rows


MAX_COMBINATIONS = 100_000
"""Square selections enumerated at most; beyond it only single-component rows are combined."""


def selection_candidates(
    points: NDArray[Any], motion: MotionType, max_combinations: int = MAX_COMBINATIONS
) -> tuple[list[tuple[str, NDArray[Any]]], str]:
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
        raise SelectionError(
            f"{len(singles)} single-component rows give {math.comb(len(singles), motion.dof):,} "
            f"square selections, more than {max_combinations:,}; give a selection spec instead"
        )
    return singles, (
        f"pair virtual points left out: {len(cands)} rows would give {total:,} square selections "
        f"(more than {max_combinations:,}); the {len(singles)} single components are combined"
    )


def square_selections(
    points: NDArray[Any],
    motion: MotionType,
    forward_jac: Optional[NDArray[Any]] = None,
    candidates: Optional[list[tuple[str, NDArray[Any]]]] = None,
) -> list[dict[str, Union[str, float, NDArray[np.float64]]]]:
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
    scale = column_scale(np.asarray(points, float)[None])[0]
    blocks = (rows * scale)[combos][..., list(motion.independent)]
    sv = np.linalg.svd(blocks, compute_uv=False)
    keep = sv[:, -1] >= RANK_RCOND * sv[:, 0]
    out = [
        {"selection": "; ".join(cands[k][0] for k in combo), "rows": rows[combo]}
        for combo in combos[keep]
    ]
    if forward_jac is not None:
        jdh = rows[combos[keep]] @ forward_jac
        svj = np.linalg.svd(jdh, compute_uv=False)
        for item, s in zip(out, svj):
            item["cond_Jdh"] = float(s[0] / s[-1])
        out.sort(key=lambda item: item["cond_Jdh"])
    return out


def selections_at(engine: Engine, pose: dict[str, float]) -> SelectionsFound:
    """Every valid row and square selection of ``engine`` at one pose (dict or (6,), as for
    :func:`~pm_dhj.dhj.evaluate.query`), best ``cond(J_dh)`` first.

    Returns a dict: ``pose`` (6,) solved, ``rows`` (spec texts), ``note`` (why pair rows were
    left out, or ""), ``selections`` (list of dicts with ``selection``, ``rows`` and, where
    the pose is regular, ``cond_Jdh``) and ``singular``.
    """
    return _selections(query(engine, pose=pose, allow_singular=True), engine.motion)


def arm_selections_at(arm: Engine, q: ArrayLike) -> SelectionsFound:
    """:func:`selections_at` for a serial arm at joint values ``q`` (n,): the rows and square
    selections of its end-effector points (``pose`` is the frame's)."""
    at = evaluate_arm(arm, np.asarray(q, dtype=float)[None], allow_singular=True).at(0)
    return _selections(at, arm.motion)


def _selections(at, motion) -> SelectionsFound:
    rows = [text for text, _ in candidate_rows(at.points, motion)]
    cands, note = selection_candidates(at.points, motion)
    found = square_selections(at.points, motion, None if at.singular else at.Ja, cands)
    return {
        "pose": at.pose,
        "rows": rows,
        "note": note,
        "selections": found,
        "singular": at.singular,
    }
