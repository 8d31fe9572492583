"""Kinematics stage, joint values: one number per 1-DoF joint, whatever Pinocchio stores.

A URDF ``continuous`` joint (Pinocchio's unbounded revolute, ``JointModelRUB*``) has one
degree of freedom but two configuration components, ``[cos θ, sin θ]``. Everywhere a user
gives or reads a joint value (``<pm:home><pm:joint value=>``, ``home_q``, ``--q`` /
``actuated=``, the printed ``q``) it is the one angle ``θ``; ``[cos, sin]`` stays internal.

Angles are reported wrapped: a revolute joint's value to ``(-π, π]``, or to the turn that lies
within its limits where it has some, so that what one query prints the next accepts.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Optional, Union, overload

import numpy as np
from numpy.typing import NDArray

from pm_dhj.mechanism.record import Mechanism

if TYPE_CHECKING:
    import pinocchio as pin

Angles = Union[float, NDArray[np.float64]]
"""One angle (rad), or an array of them."""

Bound = Union[float, NDArray[np.float64], None]
"""A lower or upper bound: a float, an array that broadcasts against the values, or none."""


def is_unbounded(joint: pin.JointModel) -> bool:
    """True for an unbounded revolute joint (a URDF ``continuous`` joint): nv 1, nq 2."""
    return joint.nv == 1 and joint.nq == 2


def is_revolute(joint: pin.JointModel) -> bool:
    """True for a 1-DoF rotation, bounded or not (its value is an angle)."""
    name = joint.shortname()
    return joint.nv == 1 and (
        is_unbounded(joint) or name.startswith("JointModelR") or "Revolute" in name
    )


@overload
def wrap_angle(value: float) -> float: ...
@overload
def wrap_angle(value: NDArray[np.float64]) -> NDArray[np.float64]: ...
def wrap_angle(value: Angles) -> Angles:
    """``value`` (rad) wrapped to ``(-π, π]``."""
    wrapped = np.pi - np.mod(np.pi - np.asarray(value, dtype=float), 2 * np.pi)
    return wrapped if np.ndim(wrapped) else float(wrapped)


@overload
def wrap_into(value: float, lower: Bound = None, upper: Bound = None) -> float: ...
@overload
def wrap_into(
    value: NDArray[np.float64], lower: Bound = None, upper: Bound = None
) -> NDArray[np.float64]: ...
def wrap_into(value: Angles, lower: Bound = None, upper: Bound = None) -> Angles:
    """The turn of angle(s) ``value`` to report: in ``[lower, upper]`` where one turn of it
    lies there (the one nearest ``(-π, π]``), else wrapped to ``(-π, π]``. NaN stays NaN.
    ``lower`` and ``upper`` are floats, or arrays that broadcast against ``value`` (one bound a
    column; ``-inf`` / ``inf`` where a column has none)."""
    value = np.asarray(value, dtype=float)
    wrapped = np.asarray(wrap_angle(value), dtype=float)
    if lower is None or upper is None:
        return wrapped if wrapped.ndim else float(wrapped)
    out = wrapped.copy()
    with np.errstate(invalid="ignore"):
        settled = (wrapped >= lower - 1e-12) & (wrapped <= upper + 1e-12)
        for k in (1, -1, 2, -2, 3, -3):
            turn = wrapped + 2 * np.pi * k
            fits = ~settled & (turn >= lower - 1e-12) & (turn <= upper + 1e-12)
            out = np.where(fits, turn, out)
            settled |= fits
    return out if out.ndim else float(out)


def joint_value(joint: pin.JointModel, q: NDArray[np.float64]) -> Angles:
    """The one value of 1-DoF ``joint`` in configurations ``q`` (..., nq): the angle of an
    unbounded revolute joint, else its configuration component."""
    q = np.asarray(q, dtype=float)
    if is_unbounded(joint):
        return np.arctan2(q[..., joint.idx_q + 1], q[..., joint.idx_q])
    return q[..., joint.idx_q]


def set_joint_value(joint: pin.JointModel, q: NDArray[np.float64], value: float) -> None:
    """Write the one value of 1-DoF ``joint`` into configuration ``q`` (nq,) in place."""
    if is_unbounded(joint):
        q[joint.idx_q : joint.idx_q + 2] = np.cos(value), np.sin(value)
    else:
        q[joint.idx_q] = value


def joint_values(
    clm: Mechanism, q: NDArray[np.float64], names: Optional[Sequence[str]] = None
) -> NDArray[np.float64]:
    """The values (..., k) of the joints ``names`` (default: the actuated joints) in
    configurations ``q`` (..., nq), angles wrapped (:func:`wrap_into`), lengths as stored."""
    model = clm.model
    names = clm.actuated if names is None else names
    limits = {lim.name: (lim.lower, lim.upper) for lim in clm.joint_limits}
    q = np.asarray(q, dtype=float)
    out = np.empty(q.shape[:-1] + (len(names),))
    for k, name in enumerate(names):
        joint = model.joints[model.getJointId(name)]
        value = joint_value(joint, q)
        if is_revolute(joint):
            value = wrap_into(value, *limits.get(name, (None, None)))
        out[..., k] = value
    return out


def wrapped_configuration(clm: Mechanism, q: NDArray[np.float64]) -> NDArray[np.float64]:
    """A copy of configurations ``q`` (..., nq) with every bounded revolute joint's angle on the
    turn :func:`wrap_into` reports (the same placements: only whole turns change)."""
    out = np.array(q, dtype=float)
    limits = {lim.idx_q: (lim.lower, lim.upper) for lim in clm.joint_limits}
    columns = [
        joint.idx_q for joint in clm.model.joints[1:] if joint.nq == 1 and is_revolute(joint)
    ]
    if not columns:
        return out
    # all columns at once (the assembly calls this at every iteration): a joint without limits
    # gets (-inf, inf), where wrap_into's first turn, the one in (-pi, pi], is the one it keeps
    bounds = [limits.get(c, (None, None)) for c in columns]
    lower = np.array([-np.inf if lo is None else lo for lo, _ in bounds], dtype=float)
    upper = np.array([np.inf if up is None else up for _, up in bounds], dtype=float)
    out[..., columns] = wrap_into(out[..., columns], lower, upper)
    return out


__all__ = [
    "is_revolute",
    "is_unbounded",
    "joint_value",
    "joint_values",
    "set_joint_value",
    "wrap_angle",
    "wrap_into",
    "wrapped_configuration",
]
