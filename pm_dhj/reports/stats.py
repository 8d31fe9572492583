"""Output stage, summary statistics shared by the reports (``summary.json``'s min/median/max)."""

from __future__ import annotations

from typing import Optional, TypedDict

import numpy as np
from numpy.typing import ArrayLike


class Stats(TypedDict):
    """``min``, ``median`` and ``max`` (None where no value is finite)."""

    min: Optional[float]
    median: Optional[float]
    max: Optional[float]


def finite_stats(values: ArrayLike) -> Stats:
    """``{"min", "median", "max"}`` of the finite entries of ``values``; each ``None`` where
    there is none (a map with no regular pose)."""
    array = np.asarray(values, dtype=float)
    finite = array[np.isfinite(array)]
    if not finite.size:
        return {"min": None, "median": None, "max": None}
    return {
        "min": float(finite.min()),
        "median": float(np.median(finite)),
        "max": float(finite.max()),
    }
