"""Study stage, design study: rank architecture parameters by a unit-independent index.

Every design of a parameter grid (the closed-form model of a bundled mechanism, so the math is
batched over the workspace poses) is evaluated over one workspace in every length unit. The
index to rank by is the GCI of ``J_dh`` (mean LCI over the reachable poses; singular poses
count 0). The GCI of ``G`` is computed alongside to show what a unit-dependent index does to
the ranking: its best design may change with the unit, the one of ``J_dh`` cannot.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import TYPE_CHECKING, Mapping, Optional, Sequence, TypedDict, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.core.conventions import scale_poses
from pm_dhj.core.errors import InputError
from pm_dhj.core.progress import progress_bar
from pm_dhj.core.units import length_scale, parse_units
from pm_dhj.core.validate import MAX_POSES, MAX_SI, check_count, real_array
from pm_dhj.dhj.evaluate import evaluate
from pm_dhj.dhj.indices import global_conditioning_index
from pm_dhj.model.registry import mechanism as find_mechanism
from pm_dhj.study.grid import Grid, as_grid

if TYPE_CHECKING:  # annotations only
    from pm_dhj.engines.analytic.base import AnalyticModel


MAX_DESIGNS = 100_000
"""Most designs one grid study evaluates."""

METRICS = ("gci_Jdh", "gci_G", "median_cond_Jdh", "reach", "singular")


class BestDesign(TypedDict):
    """A best design of :func:`summarize`: its parameters (SI) and its :data:`METRICS`."""

    design: dict[str, float]
    gci_Jdh: float
    gci_G: float
    median_cond_Jdh: float
    reach: float
    singular: float


class UnitDependence(TypedDict):
    """Whether the first two units pick the same best design."""

    best_by_gci_Jdh_same_in_both_units: bool
    best_by_gci_G_same_in_both_units: bool
    gci_Jdh_max_rel_diff: Optional[float]


class _DesignSummary(TypedDict):
    mechanism: str
    parameters: list[str]
    n_designs: int
    n_poses: int
    selection: str
    min_reach: float
    best: dict[str, dict[str, Optional[BestDesign]]]


class DesignSummary(_DesignSummary, total=False):
    """What :func:`summarize` returns (``design_summary.json``): ``unit_dependence`` with two
    units or more, ``files`` once written."""

    unit_dependence: UnitDependence
    files: list[str]


@dataclass
class DesignStudy:
    """Designs (D, P) in SI and, per unit, metric name -> array (D,)."""

    mechanism: str
    parameters: tuple
    designs: np.ndarray
    units: tuple
    metrics: dict
    n_poses: int
    selection: str

    def best(self, unit: str, index: str = "gci_Jdh", min_reach: float = 1.0) -> Optional[int]:
        """Index of the design with the largest ``index`` among those reaching at least
        ``min_reach`` of the workspace (``None`` if none does)."""
        values = np.where(
            self.metrics[unit]["reach"] >= min_reach - 1e-12, self.metrics[unit][index], -np.inf
        )
        return int(np.argmax(values)) if np.isfinite(values).any() else None

    def design(self, k: int) -> dict[str, float]:
        """Design ``k`` as a dict parameter -> value (SI)."""
        return dict(zip(self.parameters, self.designs[k].tolist()))

    @property
    def metric_names(self) -> tuple[str, ...]:
        return METRICS


def design_grid(
    name: str, parameters: Optional[Mapping[str, ArrayLike]]
) -> tuple[type[AnalyticModel], tuple[str, ...], NDArray[np.float64]]:
    """Cartesian product of ``parameters`` (name -> values in SI) for the mechanism ``name``."""
    cls = find_mechanism(name).closed_form
    allowed = find_mechanism(name).parameter_names  # its declared design parameters
    if not parameters:
        raise InputError(
            f"give at least one parameter range to study; {name} has {', '.join(allowed)}"
        )
    axes = {}
    for param, values in parameters.items():
        if param not in allowed:
            raise InputError(f"{param!r} is no design parameter of {name} ({', '.join(allowed)})")
        axes[param] = np.atleast_1d(real_array(values, param))
        if not axes[param].size or not np.all((axes[param] > 0) & (axes[param] <= MAX_SI)):
            raise InputError(
                f"{param}: design values must be positive lengths up to {MAX_SI:g} m, got "
                f"{axes[param].tolist()[:8]}"
            )
    check_count(int(np.prod([len(v) for v in axes.values()])), MAX_DESIGNS, "designs")
    names = tuple(axes)
    designs = np.array(list(itertools.product(*(axes[n] for n in names))))
    return cls, names, designs


def _metrics(ev):
    reach = ev.reachable
    finite = ev.cond_Jdh[(ev.status == "ok")]
    with np.errstate(divide="ignore"):
        lci_g = np.where(reach, 1.0 / ev.cond_G, np.nan)
    return {
        "gci_Jdh": global_conditioning_index(ev.lci_Jdh, reach),
        "gci_G": global_conditioning_index(lci_g, reach),
        "median_cond_Jdh": float(np.median(finite)) if finite.size else float("nan"),
        "reach": float(reach.mean()),
        "singular": float((ev.status == "singular").mean()),
    }


def design_study(
    mechanism: str = "2pus-2prs",
    parameters: Optional[Mapping[str, ArrayLike]] = None,
    grid: Union[Grid, Mapping[str, ArrayLike], None] = None,
    units: Sequence[str] = ("m", "mm"),
    selection: Optional[str] = None,
    progress: bool = True,
    limits: bool = False,
) -> DesignStudy:
    """Evaluate every design of ``parameters`` over ``grid`` in every unit (``limits``: a
    pose outside the closed form's actuator strokes counts as not reached).

    Parameters
    ----------
    mechanism : str
        A bundled mechanism (``pm_dhj.model.MECHANISMS``), evaluated on its closed form.
    parameters : dict
        Parameter name (``ra``, ``rb``, ``l``, ``h``) -> values in SI; the others keep their
        defaults. The study takes their Cartesian product.
    grid : Grid or dict, optional
        The workspace (default: the sweep's Table 1 grid).
    """
    units = parse_units(units)
    cls, names, designs = design_grid(mechanism, parameters)
    grid = as_grid(grid)
    check_count(grid.size, MAX_POSES, "workspace poses")
    poses = grid.poses().reshape(-1, 6)
    metrics = {u: {m: np.full(len(designs), np.nan) for m in METRICS} for u in units}
    used = selection
    for k, values in enumerate(
        progress_bar(designs, desc="designs", disable=not progress, leave=False)
    ):
        model = cls(**dict(zip(names, values)))
        used = selection or model.default_selection
        for unit in units:
            ev = evaluate(
                model.in_unit(unit), scale_poses(poses, length_scale(unit)), used, limits=limits
            )
            for name, value in _metrics(ev).items():
                metrics[unit][name][k] = value
    return DesignStudy(mechanism, names, designs, tuple(units), metrics, len(poses), str(used))


def summarize(study: DesignStudy, min_reach: float = 1.0) -> DesignSummary:  # JSON
    """Best designs by each index in each unit, and whether the unit changes them."""
    out: DesignSummary = {
        "mechanism": study.mechanism,
        "parameters": list(study.parameters),
        "n_designs": len(study.designs),
        "n_poses": study.n_poses,
        "selection": study.selection,
        "min_reach": min_reach,
        "best": {},
    }
    for unit in study.units:
        out["best"][unit] = {}
        for index in ("gci_Jdh", "gci_G"):
            k = study.best(unit, index, min_reach)
            out["best"][unit][index] = None if k is None else _best_design(study, unit, k)
    if len(study.units) > 1:
        a, b = study.units[:2]
        pick = {i: [study.best(u, i, min_reach) for u in (a, b)] for i in ("gci_Jdh", "gci_G")}
        both = np.isfinite(study.metrics[a]["gci_Jdh"]) & np.isfinite(study.metrics[b]["gci_Jdh"])
        rel = np.abs(
            study.metrics[a]["gci_Jdh"][both] - study.metrics[b]["gci_Jdh"][both]
        ) / np.maximum(study.metrics[a]["gci_Jdh"][both], 1e-300)
        out["unit_dependence"] = {
            "best_by_gci_Jdh_same_in_both_units": pick["gci_Jdh"][0] == pick["gci_Jdh"][1],
            "best_by_gci_G_same_in_both_units": pick["gci_G"][0] == pick["gci_G"][1],
            "gci_Jdh_max_rel_diff": float(rel.max()) if rel.size else None,
        }
    return out


def _best_design(study: DesignStudy, unit: str, k: int) -> BestDesign:
    """Design ``k`` and its :data:`METRICS` in ``unit`` (in that order)."""
    metrics = study.metrics[unit]
    return {
        "design": study.design(k),
        "gci_Jdh": float(metrics["gci_Jdh"][k]),
        "gci_G": float(metrics["gci_G"][k]),
        "median_cond_Jdh": float(metrics["median_cond_Jdh"][k]),
        "reach": float(metrics["reach"][k]),
        "singular": float(metrics["singular"][k]),
    }
