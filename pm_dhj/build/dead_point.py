"""Build stage, actuators that do not move the platform at the home.

An actuator whose column of ``J`` (platform twist per actuator rate) is zero at the home:

* on another leg of the robot (reaching the platform only through the ground): left out and
  held at home, named or not (:func:`detached`);
* inferred by the reader (a gripper's motor in an export's ``<actuator>``): left out with a
  warning, the build starts again with it held (:func:`held`);
* named by the user: kept, and the build starts again from a home moved off the dead point
  (:data:`DEAD_POINT_STEP`, :func:`off_dead_point`), or refused where that does not help.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable, Optional

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.errors import ClosureError
from pm_dhj.kinematics import closure
from pm_dhj.kinematics.loop_jacobian import screw_free_at
from pm_dhj.mechanism.record import Mechanism
from pm_dhj.mechanism.task import Task

ZERO_COLUMN = 1e-9
"""An actuator's column of ``J`` (unit-free) below this times the largest column is zero."""
DEAD_POINT_STEP = 0.05
"""How far (rad, or model sizes for a prismatic actuator) the home is moved off a dead point of
a named actuator: the first of +step, -step, +2 step, -2 step where the loops close and the
actuator's column of ``J`` is no longer zero."""


def _column_norms(mech: Mechanism, q: NDArray[np.float64]) -> Optional[NDArray[np.float64]]:
    """The unit-free norms of the columns of ``J`` at ``q``, None where they are not finite."""
    try:
        ja = screw_free_at(mech, q[None]).Ja[0]
    except (ClosureError, np.linalg.LinAlgError):
        return None
    d = np.r_[np.full(3, 1 / mech.size), np.ones(3)]
    cols = np.where(np.array(mech.actuated_lengths), mech.size, 1.0)
    norms = np.linalg.norm(d[:, None] * ja * cols[None, :], axis=0)
    if not np.all(np.isfinite(norms)) or norms.max(initial=0.0) <= 0:
        return None
    return norms


def zero_columns(mech: Mechanism) -> tuple[str, ...]:
    """Actuated joints whose column of ``J`` is zero at the home: they drive something that
    does not move the platform (a gripper)."""
    if mech.platform_frame is None or mech.n_actuated < 2:
        return ()
    norms = _column_norms(mech, mech.q_home)
    if norms is None:
        return ()
    return tuple(a for a, n in zip(mech.actuated, norms) if n <= ZERO_COLUMN * norms.max())


def held(task: Task, names: tuple[str, ...]) -> Task:
    """``task`` with the actuated joints ``names`` left out and held at home (locked)."""
    return replace(
        task,
        actuated=tuple(a for a in task.actuated if a not in names),
        locked=(*task.locked, *names),
    )


def detached(mech: Mechanism, names: tuple[str, ...]) -> tuple[str, ...]:
    """The joints of ``names`` that reach the platform only through the ground (joint 0): the
    tree's edges to the universe removed, and each loop an edge between its two joints. Such a
    joint drives another, independent chain (a quadruped's other legs); a zero column of a
    connected joint is a dead point instead."""
    model = mech.model
    edges: dict[int, set[int]] = {j: set() for j in range(model.njoints)}
    for j in range(1, model.njoints):
        if model.parents[j] != 0:
            edges[j].add(model.parents[j])
            edges[model.parents[j]].add(j)
    for cm in mech.constraint_models:
        a, b = int(getattr(cm, "joint1_id", 0)), int(getattr(cm, "joint2_id", 0))
        if a and b:
            edges[a].add(b)
            edges[b].add(a)
    assert mech.platform_frame is not None  # zero_columns found some
    start = model.frames[mech.platform_frame].parentJoint
    seen, todo = {start}, [start]
    while todo:
        for k in edges[todo.pop()] - seen:
            seen.add(k)
            todo.append(k)
    if start == 0:
        return ()
    return tuple(n for n in names if model.getJointId(n) not in seen)


def off_dead_point(
    mech: Mechanism,
    zero: tuple[str, ...],
    full_configuration: Callable[[NDArray[np.float64]], NDArray[np.float64]],
) -> Optional[NDArray[np.float64]]:
    """A start configuration of the input model (SI, full: ``full_configuration`` of a
    configuration of ``mech``) off the dead point of the named actuators ``zero``
    (:data:`DEAD_POINT_STEP`), or None where none closes."""
    unit = np.where(np.array(mech.actuated_lengths), mech.size, 1.0)
    mask = np.array([a in zero for a in mech.actuated], dtype=float)
    home = mech.q_home[mech.actuated_idx_q]
    for factor in (1.0, -1.0, 2.0, -2.0):
        target = home + factor * DEAD_POINT_STEP * unit * mask
        try:
            q = closure.close_by_continuation(mech, target, mech.q_home)
        except ClosureError:
            continue
        if _columns_at(mech, q, zero):
            return full_configuration(q)
    return None


def _columns_at(mech: Mechanism, q: NDArray[np.float64], names: tuple[str, ...]) -> bool:
    """True where every actuator of ``names`` moves the platform at ``q``."""
    norms = _column_norms(mech, q)
    if norms is None:
        return False
    floor = 1e3 * ZERO_COLUMN * norms.max()
    return all(n > floor for a, n in zip(mech.actuated, norms) if a in names)


def dead_point_warning(zero: tuple[str, ...], moved_now: bool) -> str:
    """The warning of a home at a dead point of the named actuators ``zero``."""
    names = ", ".join(zero)
    head = (
        f"the home configuration is a dead point of the actuated joints {names} (their "
        "columns of J are zero there: the home is singular for them)"
    )
    if moved_now:
        return (
            f"{head}: the home is moved {DEAD_POINT_STEP:g} rad (or model sizes) off it along "
            "them and assembled there; set home_q to choose the home"
        )
    return f"{head}, and still where the home was moved off it: set home_q off the dead point"


__all__ = [
    "DEAD_POINT_STEP",
    "ZERO_COLUMN",
    "dead_point_warning",
    "detached",
    "held",
    "off_dead_point",
    "zero_columns",
]
