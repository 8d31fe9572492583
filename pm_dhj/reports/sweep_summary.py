"""Output stage, sweep summary types: the keys of a workspace sweep's ``summary.json``.

What :func:`pm_dhj.reports.sweep_report.summarize` returns: JSON-ready, keys as written.
"""

from __future__ import annotations

from typing import Dict, List, Optional, TypedDict, Union

from pm_dhj.reports.stats import Stats


class Transmission(TypedDict):
    """GTI (mean LTI over the reachable workspace), LTI statistics of the ok poses, and the
    share of each singularity class (``none``, ``inverse``, ``direct``, ``constraint``,
    ``unknown``)."""

    gti: Optional[float]
    lti: Stats
    share_singularity: dict[str, float]


class UnitSweep(TypedDict):
    """One unit of a sweep: counts, shares of the finished poses, statistics of the ok ones,
    the GCI, then the :class:`Transmission` keys."""

    n_poses: int
    n_finished: int
    n_skipped: int
    n_ok: int
    share_singular: float
    share_unreachable: float
    share_limit: float
    share_invalid_selection: float
    cond_G: Stats
    cond_Jdh: Stats
    cond_fro_Jdh: Stats
    lci: Stats
    gci: float
    gti: Optional[float]
    lti: Stats
    share_singularity: dict[str, float]


class AxisSummary(TypedDict):
    """One grid axis (``y_m``, ``rx_deg``: metres or degrees)."""

    min: float
    max: float
    count: int


GridSummary = Dict[str, Union[AxisSummary, List[str], int]]
"""Per axis ``<coord>_m`` or ``<coord>_deg`` an :class:`AxisSummary`, then ``coords`` (list of
str) and ``n_poses`` (int)."""


class Layers(TypedDict):
    """The grid's second axis (the layers) and how much cond(J_dh) changes across it."""

    coordinate: str
    max_rel_diff_cond_Jdh: Optional[float]


class UnitInvariance(TypedDict):
    """m against mm over the poses ok in both."""

    cond_Jdh_max_rel_diff_mm_vs_m: Optional[float]
    cond_G_ratio_mm_over_m: Stats
    status_identical: bool


class SelectionSummary(TypedDict):
    """The selection study's spread (first unit)."""

    n_valid_selections: int
    unit: str
    gci: Stats
    median_cond_Jdh: Stats
    best: Optional[str]
    worst: Optional[str]
    same_result_claim_holds: bool
    each_unit_invariant_max_rel_diff: Optional[float]
    note: str


class _SweepSummary(TypedDict):
    model: str
    engine: str
    motion: str
    selection: str
    units: list[str]
    interrupted: str
    grid: GridSummary
    per_unit: dict[str, UnitSweep]
    z_invariance_max_rel_diff_cond_Jdh: Optional[float]
    layers: Layers


class SweepSummary(_SweepSummary, total=False):
    """``summary.json`` of a sweep: ``unit_invariance`` with m and mm, ``selection_study``
    with ``--selection all``, ``files`` once written."""

    unit_invariance: UnitInvariance
    selection_study: SelectionSummary
    files: list[str]


__all__ = [
    "AxisSummary",
    "GridSummary",
    "Layers",
    "SelectionSummary",
    "SweepSummary",
    "Transmission",
    "UnitInvariance",
    "UnitSweep",
]
