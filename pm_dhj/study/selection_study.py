"""Study stage, selection study: ``cond(J_dh)`` of every valid square selection (``all``).

The paper claims another choice of component pairs gives "the same result"; erratum 4 says
it does not. This study evaluates every valid square selection (enumerated at a regular
reference pose) over the whole swept workspace, in every unit, and reports the spread.
"""

from __future__ import annotations

from typing import Any, Optional, Protocol

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.conventions import MotionType
from pm_dhj.core.progress import progress_bar
from pm_dhj.dhj.enumerate import selection_candidates, square_selections, term_row
from pm_dhj.dhj.forward_jacobian import forward_jacobian, is_singular, singular_values
from pm_dhj.dhj.indices import condition_number, global_conditioning_index


class SweepData(Protocol):
    """What the selection study reads of a sweep (:class:`pm_dhj.study.sweep.SweepResult`)."""

    units: tuple[str, ...]
    motion: str
    n_actuated: int
    data: dict[str, dict[str, NDArray[Any]]]

    def valid(self, unit: str) -> NDArray[np.bool_]: ...


def reference_index(result: SweepData, unit: str) -> Optional[tuple[int, ...]]:
    """A regular pose near the grid centre: the ok pose with the smallest cond(J_dh) of the
    central z/y slice (a singular pose would enumerate no selection)."""
    ok = result.valid(unit)
    if not ok.any():
        return None
    cond = np.where(ok, result.data[unit]["cond_Jdh"], np.inf)
    return tuple(int(i) for i in np.unravel_index(np.argmin(cond), cond.shape))


def study(result: SweepData, progress: bool = False) -> list[dict[str, object]]:
    """Per selection and unit: min / median / max cond(J_dh) and GCI over the ok poses (a
    progress bar over selections x units with ``progress``)."""
    motion = MotionType.parse(result.motion)
    unit0 = result.units[0]
    ref = reference_index(result, unit0)
    if ref is None:
        return []
    d0 = result.data[unit0]
    ja0 = forward_jacobian(d0["GT"][ref][None], result.n_actuated)[0]
    cands, note = selection_candidates(d0["points"][ref], motion)
    selections = square_selections(d0["points"][ref], motion, ja0, cands)
    texts = [s["selection"] for s in selections]
    with progress_bar(
        total=len(texts) * len(result.units),
        unit="selection",
        desc="selection study",
        disable=not progress,
        leave=False,
    ) as bar:
        # each selection's cond(J_dh) is reduced to its statistics at once: the memory is the
        # candidate rows (a few per pose), never selections x poses
        rows = {
            unit: _candidate_rows(
                result.data[unit], result.valid(unit), motion, texts, result.n_actuated
            )
            for unit in result.units
        }
        out = []
        for text in texts:
            conds = {}
            for unit in result.units:
                conds[unit] = _cond_of(rows[unit], text)
                bar.update(1)
            out.append(_selection_item(text, conds, result.units, note))
    out.sort(key=lambda it: -(it[unit0]["gci"] if np.isfinite(it[unit0]["gci"]) else -1))
    return out


def _selection_item(text, conds_per_unit, units, note):
    item: dict[str, Any] = {"selection": text}
    for unit in units:
        conds = conds_per_unit[unit]
        finite = conds[np.isfinite(conds)]
        item[unit] = {
            "min": _stat(np.min, finite),
            "median": _stat(np.median, finite),
            "max": _stat(np.max, finite),
            "gci": global_conditioning_index(1.0 / conds),
            "invalid_poses": int(np.sum(~np.isfinite(conds))),
        }
    if len(units) > 1:
        a, b = conds_per_unit[units[0]], conds_per_unit[units[1]]
        both = np.isfinite(a) & np.isfinite(b)
        item["max_rel_diff_units"] = (
            float(np.max(np.abs(a[both] - b[both]) / a[both])) if both.any() else None
        )
    item["note"] = note
    return item


def _stat(func, values):
    return float(func(values)) if values.size else float("nan")


def _candidate_rows(data, ok, motion, texts, n_act):
    """The ``S V_p`` rows times ``J_a`` (n_ok, n_a) of every term the selections use."""
    gt, points = data["GT"][ok], data["points"][ok]
    # ok poses are regular by the unit-free test of the evaluation
    ja = forward_jacobian(gt, n_act, singular=np.zeros(len(gt), dtype=bool))
    row_texts = sorted({t.strip() for text in texts for t in text.split(";")})
    return {t: np.einsum("nj,njk->nk", term_row(points, t, motion), ja) for t in row_texts}


def _cond_of(rows, text):
    """cond(J_dh) (n_ok,) of one selection from its rows; inf where singular or undefined."""
    jdh = np.stack([rows[t.strip()] for t in text.split(";")], axis=1)
    finite = np.all(np.isfinite(jdh), axis=(1, 2))
    sv = singular_values(np.where(finite[:, None, None], jdh, 0.0))
    return np.where(finite & ~is_singular(sv), condition_number(sv), np.inf)


def study_bytes_per_pose(
    n_actuated: int, n_points: int, dof: int, n_rows: int, n_units: int
) -> int:
    """Bytes :func:`study` holds per swept pose: the candidate rows of every unit (``n_rows``
    of ``n_actuated`` values each), and one unit's copies of ``G^T``, the points and ``J_a``
    and one selection's temporaries while they are computed."""
    held = n_units * n_rows * n_actuated
    gt = (n_actuated + 6 - dof) * 6
    transient = gt + 3 * n_points + 6 * n_actuated + 2 * 6 + 2 * n_actuated**2 + n_actuated + 6
    return 8 * (held + transient)
