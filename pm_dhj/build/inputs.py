"""Build stage, the rebuild recipe: a picklable copy of what a mechanism was built from.

Pinocchio's constraint models do not pickle: their kind, joints, placements and names are kept
instead and the models made again on the copy of the input model. Worker processes and a
change of length unit build the mechanism again from it
(:func:`pm_dhj.build.builder.rebuild`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Optional, Sequence

import pinocchio as pin

from pm_dhj.kinematics.revolute_loop import RevoluteAnchorConstraintModel
from pm_dhj.mechanism.coupling import JointCoupling, is_coupling
from pm_dhj.mechanism.task import Origin, Task


@dataclass(frozen=True)
class BuildInputs:
    """What a mechanism was built from, picklable: the input model (SI), its loops as plain
    values, the task, the origin (without its visual model) and the name."""

    model: pin.Model
    loops: tuple
    task: Task
    origin: Origin
    name: Optional[str]

    @classmethod
    def of(
        cls,
        model: pin.Model,
        cms: Sequence[object],
        task: Task,
        origin: Origin,
        name: Optional[str],
    ) -> BuildInputs:
        """The inputs of a build: ``cms`` as ``(kind, joint1, placement1, joint2, placement2,
        name)`` (couplings as they are: they pickle)."""
        loops = tuple(
            cm
            if is_coupling(cm)
            else (
                type(cm).__name__,
                cm.joint1_id,  # type: ignore[attr-defined]
                cm.joint1_placement.homogeneous,  # type: ignore[attr-defined]
                cm.joint2_id,  # type: ignore[attr-defined]
                cm.joint2_placement.homogeneous,  # type: ignore[attr-defined]
                cm.name,  # type: ignore[attr-defined]
            )
            for cm in cms
        )
        return cls(pin.Model(model), loops, task, replace(origin, visual_model=None), name)

    def constraint_models(self) -> list[object]:
        """The loops made again on :attr:`model`."""
        out: list[object] = []
        for loop in self.loops:
            if isinstance(loop, JointCoupling):
                out.append(loop.on(self.model))
                continue
            kind, j1, p1, j2, p2, loop_name = loop
            ctor = (
                RevoluteAnchorConstraintModel
                if kind == RevoluteAnchorConstraintModel.__name__
                else getattr(pin, kind)
            )
            cm = ctor(self.model, j1, pin.SE3(p1), j2, pin.SE3(p2))
            cm.name = loop_name
            out.append(cm)
        return out


__all__ = ["BuildInputs"]
