"""DHJ stage, serial arms: ``J_dh = S V_p J`` of an arm's end-effector points, beside ``cond(J)``.

For an arm ``J_a`` is the geometric Jacobian ``J`` (6 x n) of the end-effector frame (no loops,
no ``G``): ``J_dh = S V_p J`` (seed eq. jdh with ``J_a = J``) is ``6 x n``; its condition number
``sigma_max / sigma_min`` over its six singular values is the index, also for a redundant arm
(n = 7). The conventional ``cond(J)`` mixes m/rad and rad/rad entries and changes with the unit;
:func:`query_arm` reports it in m and in mm beside ``cond(J_dh)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.units import length_scale
from pm_dhj.dhj.evaluate import evaluate_arm, require_valid_selection
from pm_dhj.dhj.forward_jacobian import singular_values
from pm_dhj.dhj.indices import condition_number

CONVENTIONAL_UNITS = ("m", "mm")


def conventional_conds(arm: Any, q_si: NDArray[Any]) -> dict[str, NDArray[Any]]:
    """``cond(J)`` at ``q_si`` (N, n) (SI joint values) in every unit of
    :data:`CONVENTIONAL_UNITS`: unit -> array (N,)."""
    out = {}
    for unit in CONVENTIONAL_UNITS:
        q = np.where(arm.prismatic, q_si * length_scale(unit), q_si)
        jacobian = arm.in_unit(unit).evaluate(q).forward_jacobian
        out[unit] = condition_number(singular_values(jacobian))
    return out


def query_arm(
    arm: Any, q: NDArray[Any], selection: Any = None, allow_singular: bool = False
) -> dict[str, Any]:
    """Everything at one configuration ``q`` (n,) as a JSON-ready dict: the same keys as a PM's
    ``pm-dhj jacobian --json`` (``cond_Jdh``, ``Jdh``, ``unit``, ``q``, ...) with ``J`` for
    ``J_a``, ``cond_J`` (in the arm's unit) and ``cond_J_by_unit`` (m and mm).

    Raises :class:`~pm_dhj.core.errors.SelectionError` where the selection is invalid at this
    configuration.
    """
    ev = evaluate_arm(arm, np.asarray(q, dtype=float)[None], selection, allow_singular)
    require_valid_selection(ev, "configuration")
    result = ev.at(0)
    scale = length_scale(arm.length_unit)
    q_si = np.where(arm.prismatic, result.q / scale, result.q)[None]
    record = result.as_record(arm)
    for key in ("GT", "cond_G", "singular_values_G"):
        record.pop(key)
    record.update(
        engine=arm.kind,
        J=result.Ja,
        cond_J=float(ev.cond_G[0]),
        cond_J_by_unit={u: float(v[0]) for u, v in conventional_conds(arm, q_si).items()},
        singular_values_J=ev.singular_values_G[0],
        frame=arm.frame,
        joints=list(arm.joint_names),
        point_names=list(arm.point_names),
        points_in_frame=arm.points_in_frame * scale,
    )
    return record


__all__ = ["CONVENTIONAL_UNITS", "conventional_conds", "evaluate_arm", "query_arm"]
