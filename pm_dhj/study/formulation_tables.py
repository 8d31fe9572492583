"""Study stage, formulation tables: every Jacobian formulation at the same poses in m and mm.

Not ``study/compare.py``: the function :func:`pm_dhj.study.compare` shadowed a module of that
name, which the API reference then lost.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable, Optional, Sequence, TypedDict, Union

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.conventions import scale_poses
from pm_dhj.core.units import length_scale
from pm_dhj.dhj.arm import evaluate_arm
from pm_dhj.dhj.evaluate import evaluate, selection_of
from pm_dhj.dhj.indices import global_conditioning_index
from pm_dhj.study.formulations import FORMULATIONS, compare

if TYPE_CHECKING:  # annotations only
    from pm_dhj.core.grammar import SelectionSpec
    from pm_dhj.engines.protocol import Engine
    from pm_dhj.engines.serial import SerialArm


INVARIANCE_RTOL = 1e-6
"""Relative m-vs-mm difference below which a formulation counts as unit-invariant (the optimal
characteristic length is found by a 1-D search, accurate to about 1e-8)."""


def formulations_table(
    recipe: Callable[[str], Engine],
    poses_si: NDArray[np.float64],
    selection: Optional[str] = None,
    units: Sequence[str] = ("m", "mm"),
) -> tuple[
    dict[str, dict[str, NDArray[np.float64]]],
    Optional[Union[str, SelectionSpec]],
    Optional[np.ndarray],
]:
    """Condition numbers of every formulation at ``poses_si`` (N, 6) in each unit.

    ``recipe`` is a ``unit -> Engine`` callable (:func:`pm_dhj.study.sweep.engine_recipe`).
    Returns ``(table, selection, status)``: ``table[unit][name]`` an array (N,), the selection
    used and the per-pose status (of the last unit).
    """
    out, status, used = {}, None, None
    for unit in units:
        engine = recipe(unit)
        used = str(selection_of(engine, selection))  # a SelectionSpec as its text
        ev = evaluate(engine, scale_poses(poses_si, length_scale(unit)), used)
        if len(poses_si) == 1:
            ev.require_reachable()
        out[unit] = compare(ev, engine.motion, _platform_radius(ev, length_scale(unit)))
        status = ev.status
    return out, used, status


def arm_formulations_table(
    arm: SerialArm,
    q_si: NDArray[np.float64],
    selection: Optional[str] = None,
    units: Sequence[str] = ("m", "mm"),
) -> tuple[dict[str, dict[str, NDArray[np.float64]]], str, Optional[np.ndarray]]:
    """:func:`formulations_table` of a serial arm at SI joint values ``q_si`` (N, n): ``J_a`` is
    the arm's ``J`` and "conventional" is ``cond(J)``."""
    out, status = {}, None
    used = selection or arm.default_selection
    for unit in units:
        engine = arm.in_unit(unit)
        q = np.where(engine.prismatic, q_si * length_scale(unit), q_si)
        ev = evaluate_arm(engine, q, used)
        out[unit] = compare(ev, engine.motion, _platform_radius(ev, length_scale(unit)))
        status = ev.status
    return out, used, status


def _platform_radius(ev, fallback):
    """Largest platform-point offset at the first reachable pose (the characteristic length)."""
    reach = ev.reachable
    if not reach.any():
        return fallback
    return float(np.max(np.linalg.norm(ev.state.points[reach][0], axis=-1)))


class FormulationRow(TypedDict):
    """One row of :func:`summarize_formulations` (``pm-dhj compare --json``)."""

    formulation: str
    median_m: float
    median_mm: float
    gci_m: float
    gci_mm: float
    max_rel_diff_mm_vs_m: float
    unit_invariant_measured: Optional[bool]
    unit_invariant_expected: bool
    formula: str
    units: str
    invariant_to: str


ARM_CONVENTIONAL = "J (the arm's 6 x n geometric Jacobian; a serial arm has no G)"


def summarize_formulations(
    table: dict[str, dict[str, NDArray[np.float64]]],
    status: np.ndarray,
    arm: Union[bool, SerialArm] = False,
) -> list[FormulationRow]:  # JSON rows
    """One row per formulation; medians over the regular poses (over all reachable ones where
    none is regular, so that a singular pose shows its ``inf``). ``arm``: the conventional
    matrix is a serial arm's ``J``."""
    ok = status == "ok"
    if not ok.any():
        ok = status != "unreachable"
    rows: list[FormulationRow] = []
    for name, spec in FORMULATIONS.items():
        m, mm = table["m"][name][ok], table["mm"][name][ok]
        both = np.isfinite(m) & np.isfinite(mm)
        rel = float(np.max(np.abs(mm[both] - m[both]) / m[both])) if both.any() else float("nan")
        rows.append(
            {
                "formulation": name,
                "median_m": _median(m),
                "median_mm": _median(mm),
                "gci_m": _gci(m),
                "gci_mm": _gci(mm),
                "max_rel_diff_mm_vs_m": rel,
                "unit_invariant_measured": bool(rel <= INVARIANCE_RTOL)
                if np.isfinite(rel)
                else None,
                "unit_invariant_expected": bool(spec["unit_invariant"]),
                "formula": ARM_CONVENTIONAL
                if arm and name == "conventional"
                else str(spec["formula"]),
                "units": str(spec["units"]),
                "invariant_to": str(spec["invariant_to"]),
            }
        )
    return rows


def _median(values):
    values = values[~np.isnan(values)]
    return float(np.median(values)) if values.size else float("nan")


def _gci(conds):
    with np.errstate(divide="ignore"):
        return global_conditioning_index(1.0 / conds)
