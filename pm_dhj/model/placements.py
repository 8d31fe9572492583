"""Model stage, placements: the generator's placements recorded in another number type.

:func:`placements` makes a generator function of :mod:`pm_dhj.model.generator` return a
:class:`PlacementRecorder` (what it places) instead of a URDF, computed by the same code on
the numbers ``lift`` gives (dual numbers: exact derivatives of every placement).
"""

from __future__ import annotations

import contextlib
from typing import Any, Callable, Iterator, Optional

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pm_dhj.model.generator import LoopSide, UrdfBuilder
from pm_dhj.model.numbers import _STATE, _sqrt


class PlacementRecorder(UrdfBuilder):
    """A :class:`UrdfBuilder` that writes nothing and records what the generator places, in
    the generator's own number type (dual numbers under :func:`placements`): per joint
    ``(kind, parent, child, xyz, unit axis or None)``, per loop its sides ``(link, xyz, rpy)``,
    and the platform points."""

    def __init__(self) -> None:  # noqa: D107 (nothing of UrdfBuilder's is built)
        self.joints: dict[str, tuple] = {}
        self.loops: dict[str, tuple] = {}
        self.points: list = []
        self.actuator_limits = None
        self.passive_limit = 3.0
        self.base, self.platform = "base", "platform"

    def link(self, name: str, mass: float = 0.1) -> Any:
        return name

    @staticmethod
    def visual(*args: object, **kwargs: object) -> None:
        return None

    def joint(self, name: str, kind: str, parent: str, child: str, xyz: ArrayLike = (0, 0, 0),
              axis: Optional[ArrayLike] = None, limit: Optional[tuple[float, ...]] = None) -> None:
        unit = None
        if axis is not None:
            a = np.asarray(axis, dtype=object)
            unit = a / _sqrt(sum(a * a))
        self.joints[name] = (kind, parent, child, np.asarray(xyz, dtype=object), unit)

    def rod(self, name: str, vector: ArrayLike, radius: float = 0.006) -> Any:
        return name

    def actuated(self, joint: str, home_value: float) -> None:
        return None

    def loop(self, name: str, kind: str, *sides: LoopSide) -> None:
        self.loops[name] = tuple(
            (link, np.asarray(xyz, dtype=object),
             np.asarray(rpy[0] if rpy else (0.0, 0.0, 0.0), dtype=object))
            for link, xyz, *rpy in sides
        )

    def text(self, home_pose: NDArray[Any]) -> Any:
        return self


@contextlib.contextmanager
def placements(lift: Callable[[str, object], object]) -> Iterator[None]:
    """While the block runs, a generator function (``pm_3rrr_urdf(**design)``) returns a
    :class:`PlacementRecorder` instead of a URDF: the closed form's float fields are
    ``lift(field, value)`` (e.g. dual numbers, one field's derivative 1) and its home
    inverse kinematics and every placement are computed in that number type, by the same
    formulas that write the file. Thread-local."""
    _STATE.lift, _STATE.recorder = lift, PlacementRecorder
    try:
        yield
    finally:
        _STATE.lift = _STATE.recorder = None


__all__ = ["PlacementRecorder", "placements"]
