"""Study stage, joint sweeps: a serial arm over ranges of its joints, ``cond(J_dh)`` vs ``cond(J)``.

The grid is the product of the swept joints' values, every other joint at its base value
(``--q``, else the reference configuration). Each configuration is evaluated in every unit;
``cond(J_dh)`` must not depend on it, the conventional ``cond(J)`` does.

Configurations are evaluated in chunks of :data:`CHUNK`, the unit of what a Ctrl-C (or SIGTERM)
keeps: the finished chunks stay, the others are ``skipped``, as in the pose sweep.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from pm_dhj.core.errors import InputError
from pm_dhj.core.processes import Terminated, deferred_signals
from pm_dhj.core.progress import progress_bar
from pm_dhj.core.readonly import freeze_fields
from pm_dhj.core.statuses import Status
from pm_dhj.core.units import length_scale
from pm_dhj.core.validate import MAX_POSES
from pm_dhj.dhj.api import evaluate_checked
from pm_dhj.dhj.pipeline import selection_of
from pm_dhj.engines.protocol import Actuators
from pm_dhj.engines.serial import SerialArm

Axes = Tuple[Tuple[str, np.ndarray], ...]
"""The swept joints: ``((name, SI values), ...)``."""

CHUNK = 2000
"""Configurations evaluated as one batch: the unit of progress and of what a Ctrl-C keeps."""


@dataclass(frozen=True)
class JointSweepResult:
    """Per unit: ``cond_Jdh``, ``cond_J``, ``lci``, ``status`` and ``problem`` arrays of the
    grid's shape; ``axes`` the swept joints (name, SI values); ``base`` the SI base q.
    ``interrupted`` is ``""``, or the signal that stopped the sweep (``"SIGINT"``,
    ``"SIGTERM"``): configurations not computed then have the status ``skipped``."""

    def __post_init__(self) -> None:
        freeze_fields(self)  # arrays read-only (pm_dhj.core.readonly)

    source: str
    frame: str
    joint_names: tuple
    axes: tuple
    base: np.ndarray
    units: tuple
    selection: str
    data: dict
    interrupted: str = ""

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for _, v in self.axes)

    def configurations(self) -> np.ndarray:
        """Every configuration (SI) of the grid, array ``shape + (n,)``."""
        out = np.broadcast_to(self.base, self.shape + (len(self.base),)).copy()
        for k, (name, values) in enumerate(self.axes):
            view: list = [None] * len(self.axes)
            view[k] = slice(None)
            out[..., self.joint_names.index(name)] = values[tuple(view)]
        return out


JointAxes = Union[Mapping[str, object], Mapping[int, object], Mapping[Union[str, int], object]]
"""Joint name or 1-based index -> its SI values (a mapping keyed by names, numbers or both)."""


def check_axes(arm: SerialArm, axes: JointAxes) -> Axes:
    """``axes`` (joint name or 1-based index -> SI values) as ``((name, array), ...)``."""
    if not axes:
        raise InputError(
            f"{arm.source}: axes=: give at least one joint and its values "
            f"(joints: {', '.join(arm.joint_names)})",
            param="axes",
        )
    out: list = []
    for key, values in dict(axes).items():
        name = _joint_name(arm, key)
        values = np.atleast_1d(np.asarray(values, dtype=float))
        if values.ndim != 1 or not values.size or not np.all(np.isfinite(values)):
            raise InputError(
                f"axes=: {name}: need a non-empty range of finite values", param="axes"
            )
        if name in (n for n, _ in out):
            raise InputError(f"axes=: {name}: given twice", param="axes")
        out.append((name, values))
    total = int(np.prod([len(v) for _, v in out]))
    if total > MAX_POSES:
        raise InputError(
            f"axes=: {total:,} configurations, more than {MAX_POSES:,.0f}", param="axes"
        )
    return tuple(out)


def _joint_name(arm, key):
    if str(key) in arm.joint_names:
        return str(key)
    if str(key).isdigit() and 1 <= int(key) <= arm.n_joints:
        return arm.joint_names[int(key) - 1]
    raise InputError(
        f"axes=: {key}: {arm.source} has no such joint; use a name or 1..{arm.n_joints} "
        f"({', '.join(arm.joint_names)})",
        param="axes",
    )


def joint_sweep(
    arm: SerialArm,
    axes: JointAxes,
    base: Optional[np.ndarray] = None,
    units: Sequence[str] = ("m", "mm"),
    selection: Optional[str] = None,
    progress: bool = True,
) -> JointSweepResult:
    """Evaluate ``arm`` (any unit; SI joint values) over the grid of ``axes``.

    Parameters
    ----------
    arm : SerialArm
    axes : dict
        Joint name (or 1-based index) -> values (SI: rad, m).
    base : array (n,), optional
        SI values of the joints not swept (default: the reference configuration).
    """
    checked = check_axes(arm, axes)
    base = arm.q_reference if base is None else np.asarray(base, dtype=float)
    selection = str(selection_of(arm, selection))
    shape = tuple(len(v) for _, v in checked)
    grid = JointSweepResult(
        arm.source, arm.frame, arm.joint_names, checked, base, (), selection, {}
    )
    q_si = grid.configurations().reshape(-1, len(base))
    data = {unit: _empty(len(q_si)) for unit in units}
    interrupted = ""
    bar = progress_bar(total=len(q_si) * len(units), desc="joint sweep", disable=not progress)
    try:
        for unit in units:
            _evaluate_unit(arm.in_unit(unit), q_si, selection, data[unit], bar)
    except KeyboardInterrupt as exc:
        interrupted = "SIGTERM" if isinstance(exc, Terminated) else "SIGINT"
    finally:
        bar.close()
    return JointSweepResult(
        arm.source,
        arm.frame,
        arm.joint_names,
        checked,
        base,
        tuple(units),
        selection,
        {unit: {k: v.reshape(shape) for k, v in d.items()} for unit, d in data.items()},
        interrupted,
    )


KEYS = ("cond_Jdh", "cond_J", "lci", "status")
"""The result arrays (``cond_J``: the :class:`~pm_dhj.dhj.results.Evaluation`'s ``cond_G``)."""


def _empty(n):
    """Flat arrays of ``n`` configurations not computed (``skipped``, NaN)."""
    out = {k: np.full(n, np.nan) for k in KEYS if k != "status"}
    out["status"] = np.full(n, Status.SKIPPED, dtype=object)
    out["problem"] = np.full(n, "", dtype=object)
    return out


def _evaluate_unit(arm, q_si, selection, data, bar):
    """Fill ``data`` (flat arrays) chunk by chunk; each chunk is stored whole, with SIGINT and
    SIGTERM held while it is (raised once it is in)."""
    q = np.where(arm.prismatic, q_si * length_scale(arm.length_unit), q_si)
    for start in range(0, len(q), CHUNK):
        ev = evaluate_checked(arm, Actuators(q[start : start + CHUNK]), selection)
        part = {
            "cond_Jdh": np.asarray(ev.cond_Jdh),
            "cond_J": np.asarray(ev.cond_G),
            "lci": np.asarray(ev.lci),
            "status": np.asarray(ev.status),
        }
        part["problem"] = np.array(list(ev.problems), dtype=object)
        with deferred_signals():
            for k, values in part.items():
                data[k][start : start + len(values)] = values
            bar.update(len(ev.status))


__all__ = ["JointSweepResult", "check_axes", "joint_sweep"]
