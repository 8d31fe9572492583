"""Sensitivity stage, workspace: gradients of GCI, the worst LCI and GTI over a grid.

With respect to design parameters, over a fixed grid of poses.

GCI is the mean of ``1/cond(J_dh)`` over the reachable poses, singular ones counting 0 (as
:func:`pm_dhj.dhj.indices.global_conditioning_index` and the sweeps define it). A design that
gains or loses poses has a non-smooth objective: the gradient returned is that of the current
reachable set, and ``near_boundary`` counts the poses whose status a small step of a parameter
could change (singular within the first-order prediction, or LCI below :data:`MARGIN`).
GTI is the mean LTI over the reachable poses (an undefined LTI counts 0); its gradient is NaN
with a reason where a pose's LTI has no derivative (a tie of its minimum).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Optional, Sequence, Union

import numpy as np

from pm_dhj.core.readonly import freeze_fields
from pm_dhj.differentiation.api import check_wrt, sensitivities

if TYPE_CHECKING:  # annotations only
    from numpy.typing import ArrayLike

    from pm_dhj.model.closed_loop import ClosedLoopModel

MARGIN = 1e-6
"""LCI below which a regular pose counts as near a singular boundary."""


@dataclass(frozen=True)
class WorkspaceGradient:
    """``gci``, ``worst_lci``, ``gti`` and their gradients (k,) with respect to ``wrt``;
    ``reachable``, ``regular`` pose counts, ``near_boundary`` (k,) poses per parameter whose
    status may change under a step of ``step`` (relative: model sizes or rad), and
    ``reasons`` for NaN gradients."""

    def __post_init__(self) -> None:
        freeze_fields(self)

    wrt: tuple
    gci: float
    d_gci: np.ndarray
    worst_lci: float
    d_worst_lci: np.ndarray
    gti: float
    d_gti: np.ndarray
    reachable: int
    regular: int
    near_boundary: np.ndarray
    reasons: dict


def workspace_gradient(
    model: ClosedLoopModel,
    poses: ArrayLike,
    wrt: Union[str, Sequence[str]],
    selection: Optional[str] = None,
    step: float = 1e-3,
) -> WorkspaceGradient:
    """GCI, the worst LCI and GTI over ``poses`` (N, 6) and their gradients w.r.t. ``wrt``.

    Parameters
    ----------
    model : ClosedLoopModel
    poses : array (N, 6)
        A fixed grid, in the model's unit.
    wrt : str or sequence of str
        Design parameters (``JOINT.xyz[k]``, ``JOINT.rpy[k]``), as for :func:`sensitivity`.
    step : float
        The step (model sizes for a length, rad) of the boundary count.

    Returns
    -------
    WorkspaceGradient
    """
    names = check_wrt(wrt)
    records = sensitivities(model, poses, names, indices=("lci_Jdh", "lti"), selection=selection)
    k = len(names)
    reachable = [r for r in records if r.status != "unreachable"]
    regular = [r for r in reachable if r.status == "ok"]
    n = max(len(reachable), 1)
    lci = np.array([r.values["lci_Jdh"] for r in regular]) if regular else np.zeros(0)
    grads = np.array([r.gradient["lci_Jdh"] for r in regular]).reshape(-1, k)
    gci = float(lci.sum() / n) if reachable else float("nan")
    d_gci = grads.sum(axis=0) / n if reachable else np.full(k, np.nan)
    reasons: dict[str, str] = {}
    if regular:
        worst = int(np.argmin(lci))
        ties = np.sum(np.abs(lci - lci[worst]) < 1e-9 * max(lci[worst], 1e-300))
        d_worst = grads[worst].copy()
        if ties > 1:
            d_worst[:] = np.nan
            reasons["worst_lci"] = f"{ties} poses share the worst LCI: the minimum has a kink"
        worst_lci = float(lci[worst])
    else:
        worst_lci, d_worst = float("nan"), np.full(k, np.nan)
    lti = np.array([r.values["lti"] for r in regular]) if regular else np.zeros(0)
    gti = float(np.nansum(lti) / n) if reachable else float("nan")
    # GTI sums the defined LTIs (an undefined one counts 0, and stays undefined nearby)
    defined = [r for r in regular if np.isfinite(r.values["lti"])]
    d_lti = np.array([r.gradient["lti"] for r in defined]).reshape(-1, k)
    d_gti = d_lti.sum(axis=0) / n if reachable else np.full(k, np.nan)
    kinks = [r for r in defined if not np.isfinite(r.gradient["lti"]).all()]
    if kinks:
        d_gti[~np.isfinite(d_lti).all(axis=0)] = np.nan
        reasons["gti"] = (
            f"{len(kinks)} of {len(defined)} poses have no LTI derivative (e.g. "
            f"{kinks[0].reasons.get('lti', '')})"
        )
    size = float(model.size)
    steps = np.array([step * (size if length else 1.0) for length in
                      (records[0].lengths if records else (False,) * k)])
    predicted = lci[:, None] + grads * steps[None, :] if regular else np.zeros((0, k))
    near = np.sum((predicted < MARGIN) | (lci[:, None] < MARGIN), axis=0) + (
        len(reachable) - len(regular))
    return WorkspaceGradient(
        names, gci, d_gci, worst_lci, d_worst, gti, d_gti, len(reachable), len(regular),
        np.asarray(near), reasons,
    )


__all__ = ["MARGIN", "WorkspaceGradient", "workspace_gradient"]
