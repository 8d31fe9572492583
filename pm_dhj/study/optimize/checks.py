"""Design optimization, checks of a result: the optimum on the other engine, and in two units."""

from __future__ import annotations

import tempfile
from dataclasses import replace
from typing import Optional, TypedDict

import numpy as np

from pm_dhj.study.families import design_family
from pm_dhj.study.optimize.evaluation import evaluate_design
from pm_dhj.study.optimize.problem import OptimizationResult

ENGINE_AGREEMENT = 1e-8
"""Largest relative difference of an optimum's objective on the two engines."""
SAME_DESIGN = 1e-6
"""Largest relative parameter difference of two optima that are the same design."""


class EngineCheck(TypedDict):
    """One unit's optimum on the other engine (:func:`urdf_check`)."""

    engine: str
    objective: float
    rel_diff: float
    agrees: bool


class UnitIndependence(TypedDict):
    """The optima of the first two units compared (:func:`unit_independence`)."""

    units: list[str]
    max_rel_param_diff: float
    objective_rel_diff: float
    same_design: bool


def urdf_check(
    result: OptimizationResult,
) -> Optional[dict[str, EngineCheck]]:
    """The best design of every unit re-evaluated on the other engine (the closed form's optimum
    through generator -> URDF -> generic engine, or the reverse): its objective on both and
    their relative difference, which must stay within 1e-8 (seed's pipeline, two engines)."""
    problem = result.problem
    if not design_family(problem.mechanism).has_closed_form:
        return None  # a user's xacro: one engine only
    other = "generic" if problem.engine == "analytic" else "analytic"
    twin = replace(problem, engine=other)
    out: dict[str, EngineCheck] = {}
    with tempfile.TemporaryDirectory(prefix="pm_dhj-check-") as folder:
        for unit, best in result.best.items():
            objective = best["objective"]
            if not np.isfinite(objective):
                continue  # an infeasible optimum: nothing to compare
            params = best["params"]
            again = evaluate_design(twin, [params[n] for n in problem.names], unit, folder)[0]
            rel = abs(again - objective) / max(abs(objective), 1e-300)
            out[unit] = {
                "engine": other,
                "objective": again,
                "rel_diff": rel,
                "agrees": bool(rel <= ENGINE_AGREEMENT),
            }
    return out


def unit_independence(
    result: OptimizationResult,
) -> Optional[UnitIndependence]:
    """Whether the best design is the same in the first two units, in numbers."""
    if len(result.units) < 2:
        return None
    a, b = (result.best[u] for u in result.units[:2])
    pa, pb, oa, ob = a["params"], b["params"], a["objective"], b["objective"]
    rel = max(abs(pa[n] - pb[n]) / abs(pa[n]) for n in pa)
    return {
        "units": list(result.units[:2]),
        "max_rel_param_diff": rel,
        "objective_rel_diff": abs(oa - ob) / max(abs(oa), 1e-300),
        "same_design": bool(rel <= SAME_DESIGN),
    }
