"""Formats, Gepetto URDF + YAML: the loops, actuators and joint changes of a ``robot.yaml``.

Gepetto's layout puts a ``robot.yaml`` (or ``<stem>.yaml``) beside ``robot.urdf``:
``closed_loop`` (pairs of frame names), ``type`` (``6d`` rigid / ``3d`` spherical) and
``name_mot`` (actuated joints) are read by :func:`read_gepetto_yaml`. The ``joint_name`` /
``joint_type`` keys of a Gepetto ``robot.yaml`` turn URDF joints into
spherical joints (``SPHERICAL``), universal joints (``UJOINT_XY``: a revolute joint about x,
then one about y, named ``NAME_X`` and ``NAME_Y``, as Gepetto's loader names them) or fixed
ones (``FIXED``: locked at the start configuration).

:func:`apply_joint_changes` rebuilds the Pinocchio model with the new joint types (same
placements, bodies and frames) and returns the joints to lock; the loops are declared on
frames, so they are built on the new model as on the old.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import pinocchio as pin

from pm_dhj.core.errors import ModelError
from pm_dhj.formats.files import yaml_mapping
from pm_dhj.formats.loops import ClosedLoopSpec, LoopSide, LoopSpec
from pm_dhj.mechanism.task import Task

if TYPE_CHECKING:  # annotations only
    from collections.abc import Sequence

    from pinocchio.pinocchio_pywrap_default import Model


def read_gepetto_yaml(path: Path) -> tuple[Task, ClosedLoopSpec]:
    """A Gepetto ``robot.yaml`` (``closed_loop``, ``type``, ``name_mot``, ``joint_name`` /
    ``joint_type``): its task (the actuated joints) and its loops and joint changes."""
    data = yaml_mapping(path)
    pairs, kinds = data.get("closed_loop") or [], data.get("type") or []
    if not isinstance(pairs, list) or not isinstance(kinds, list):
        raise ModelError(f"{path}: 'closed_loop' and 'type' must be lists")
    if not pairs:
        raise ModelError(f"{path}: no 'closed_loop' entries")
    if len(kinds) != len(pairs):
        raise ModelError(
            f"{path}: {len(pairs)} closed_loop entries but {len(kinds)} 'type' entries"
        )
    loops = []
    for k, (pair, kind) in enumerate(zip(pairs, kinds)):
        if not (isinstance(pair, (list, tuple)) and len(pair) == 2) or str(kind).lower() not in (
            "3d",
            "6d",
        ):
            raise ModelError(
                f"{path}: closed_loop[{k}] = {pair!r} / type {kind!r}: need two frame names "
                "and type 3d or 6d"
            )
        loops.append(
            LoopSpec(
                f"loop_{k + 1}",
                "rigid" if str(kind).lower() == "6d" else "spherical",
                (LoopSide(str(pair[0])), LoopSide(str(pair[1]))),
            )
        )
    actuated = data.get("name_mot") or []
    if not isinstance(actuated, list):
        raise ModelError(f"{path}: 'name_mot' must be a list of joint names")
    spec = ClosedLoopSpec(
        source=str(path), loops=tuple(loops), joint_changes=_joint_changes(path, data)
    )
    return Task(actuated=tuple(str(a) for a in actuated)), spec


GEPETTO_JOINT_TYPES = (
    "SPHERICAL",
    "FIXED",
    "UJOINT_XY",
    "UJOINT_YZ",
    "UJOINT_ZX",
    "UJOINT_ZY",
    "UJOINT_XZ",
    "UJOINT_YX",
)


def _joint_changes(path, data):
    """Gepetto's ``joint_name`` / ``joint_type``: joints of the URDF to make spherical, fixed or
    universal (two revolute joints about the named axes)."""
    names, kinds = data.get("joint_name") or [], data.get("joint_type") or []
    if not isinstance(names, list) or not isinstance(kinds, list) or len(names) != len(kinds):
        raise ModelError(f"{path}: 'joint_name' and 'joint_type' must be lists of one length")
    out = []
    for name, kind in zip(names, kinds):
        if str(kind).upper() not in GEPETTO_JOINT_TYPES:
            raise ModelError(
                f"{path}: joint_type {kind!r} of {name!r} is not one of "
                f"{', '.join(GEPETTO_JOINT_TYPES)}"
            )
        out.append((str(name), str(kind).upper()))
    return tuple(out)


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


__all__ = ["GEPETTO_JOINT_TYPES", "apply_joint_changes", "read_gepetto_yaml"]
