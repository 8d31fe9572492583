"""Model stage, Gepetto's joint changes: spherical, universal and fixed joints of a YAML.

The ``joint_name`` / ``joint_type`` keys of a Gepetto ``robot.yaml`` turn URDF joints into
spherical joints (``SPHERICAL``), universal joints (``UJOINT_XY``: a revolute joint about x,
then one about y, named ``NAME_X`` and ``NAME_Y``, as Gepetto's loader names them) or fixed
ones (``FIXED``: locked at the start configuration).

:func:`apply_joint_changes` rebuilds the Pinocchio model with the new joint types (same
placements, bodies and frames) and returns the joints to lock; the loops are declared on
frames, so they are built on the new model as on the old.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pinocchio as pin

if TYPE_CHECKING:  # annotations only
    from collections.abc import Sequence
    from pathlib import Path

    from pinocchio.pinocchio_pywrap_default import Model


_AXES = {"X": pin.JointModelRX, "Y": pin.JointModelRY, "Z": pin.JointModelRZ}


def apply_joint_changes(
    path: Path, model: Model, changes: Sequence[tuple[str, str]]
) -> tuple[Model, tuple[str, ...], list[str]]:
    """``(model, locked joint names, warnings)`` after Gepetto's ``changes`` ((name, type)
    pairs); a name that is no joint of the URDF is skipped with a warning, as Gepetto's own
    loader skips it."""
    missing = [name for name, _ in changes if not model.existJointName(name)]
    warnings = [
        f"joint_name {name!r} of the YAML is no joint of the URDF: skipped" for name in missing
    ]
    changes = tuple((n, k) for n, k in changes if n not in missing)
    if not changes:
        return model, (), warnings
    kinds = dict(changes)
    locked = tuple(name for name, kind in changes if kind == "FIXED")
    if all(kind == "FIXED" for kind in kinds.values()):
        return model, locked, warnings
    return _rebuilt(model, kinds), locked, warnings


def _rebuilt(model, kinds):
    new = pin.Model()
    new.name = model.name
    carrier = {0: 0}  # old joint id -> new joint id carrying its bodies and frames
    for j in range(1, model.njoints):
        name, parent = model.names[j], carrier[model.parents[j]]
        kind = kinds.get(name, "")
        placement = model.jointPlacements[j]
        if kind == "SPHERICAL":
            jid = new.addJoint(parent, pin.JointModelSpherical(), placement, name)
        elif kind.startswith("UJOINT"):
            first, second = kind[-2], kind[-1]
            mid = new.addJoint(parent, _AXES[first](), placement, f"{name}_{first}")
            jid = new.addJoint(mid, _AXES[second](), pin.SE3.Identity(), f"{name}_{second}")
        else:
            idx, nq = model.joints[j].idx_q, model.joints[j].nq
            jid = new.addJoint(
                parent,
                model.joints[j],
                placement,
                name,
                model.effortLimit[
                    model.joints[j].idx_v : model.joints[j].idx_v + model.joints[j].nv
                ],
                model.velocityLimit[
                    model.joints[j].idx_v : model.joints[j].idx_v + model.joints[j].nv
                ],
                model.lowerPositionLimit[idx : idx + nq],
                model.upperPositionLimit[idx : idx + nq],
            )
        new.appendBodyToJoint(jid, model.inertias[j], pin.SE3.Identity())
        carrier[j] = jid
    for f in list(model.frames)[1:]:
        frame = pin.Frame(
            f.name, carrier[f.parentJoint], f.parentFrame, f.placement, f.type, f.inertia
        )
        new.addFrame(frame, False)
    return new


__all__ = ["apply_joint_changes"]
