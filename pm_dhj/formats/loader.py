"""Formats, loading: a closed-loop file -> :class:`ClosedLoopModel`, the URDF engine.

Each reader builds a ``pin.Model``, Pinocchio constraint models (SI, by
:mod:`pm_dhj.formats.loops`) and a :class:`~pm_dhj.mechanism.task.Task`, and hands them to
:func:`~pm_dhj.build.closed_loop.build_engine` (the engine of
:func:`pm_dhj.from_pinocchio`): closed-loop URDF (the ``pm:`` extension) and Gepetto URDF +
YAML (Pinocchio builds the tree, :mod:`pm_dhj.formats.urdf_loops` reads the loops), xacro
(expanded first), MJCF (Pinocchio's MJCF reader, :mod:`pm_dhj.formats.mjcf_read`) and SDF
(:mod:`pm_dhj.formats.sdf`). A task file (``task=``, else ``<stem>.pm.yaml`` beside the model)
completes what the file lacks (:mod:`pm_dhj.formats.task_file`). With ``length_unit="mm"``
every length of the model is rescaled, so that every result is in mm.
"""

from __future__ import annotations

import contextlib
import io
import tempfile
from dataclasses import replace
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Mapping, Optional

import numpy as np
import pinocchio as pin

from pm_dhj.build.closed_loop import ClosedLoopModel, build_engine
from pm_dhj.core.errors import InputError, ModelError
from pm_dhj.core.units import length_scale
from pm_dhj.core.validate import MAX_SI
from pm_dhj.formats.bundled import is_committed
from pm_dhj.formats.files import check_regular_file, read_urdf_tree
from pm_dhj.formats.gepetto import apply_joint_changes
from pm_dhj.formats.loops import declared_constraints
from pm_dhj.formats.mjcf_read import (
    build_mjcf,
    home_configuration,
    joint_couplings,
    placed_loops,
    read_mjcf_spec,
    require_joint_actuators,
)
from pm_dhj.formats.mjcf_tree import is_mjcf
from pm_dhj.formats.native import captured_native_stderr
from pm_dhj.formats.sdf import is_sdf, read_sdf
from pm_dhj.formats.task_file import check_task_path, with_task_sidecar
from pm_dhj.formats.urdf_loops import read_spec
from pm_dhj.formats.urdf_tree import check_standard_part
from pm_dhj.kinematics.limits import urdf_limited_joints
from pm_dhj.mechanism.task import Origin, Task

if TYPE_CHECKING:  # annotations only
    from lxml.etree import _ElementTree
    from pinocchio.pinocchio_pywrap_default import GeometryModel

    from pm_dhj.core.annotations import PathLike


def load(
    path: Path,
    length_unit: str = "m",
    xacro_args: Optional[Mapping[str, object]] = None,
    task: Optional[PathLike] = None,
) -> ClosedLoopModel:
    """Load a closed-loop URDF, xacro (expanded with ``xacro_args``, name -> value), MJCF or
    SDF; ``task`` is a task file for it (default: ``<stem>.pm.yaml`` beside the file).

    Raises :class:`ModelError` naming the file and element for anything unusable.
    """
    path = Path(path)
    length_scale(length_unit)
    if task is not None:
        check_task_path(task)
    check_regular_file(path, "a model")
    if path.name.endswith(".xacro"):
        return _load_xacro(path, length_unit, dict(xacro_args or {}), task)
    if xacro_args:
        raise InputError(f"{path}: xacro args {sorted(xacro_args)} given, but it is no .xacro file")
    if is_mjcf(path):
        return load_mjcf(path, length_unit, task)
    if is_sdf(path):
        return load_sdf(path, length_unit, task)
    return load_urdf(path, length_unit, task)


def _reload(path, xacro_args, task, unit):
    return load(path, unit, xacro_args=xacro_args, task=task)


def _file_origin(path, task, xacro_args=None, **fields):
    """The :class:`Origin` of a model read from ``path`` with the task file ``task``: its
    ``reload`` reads the same file, args and task again."""
    return Origin(
        path=path,
        xacro_args=xacro_args,
        task_file=None if task is None else Path(task),
        reload=partial(_reload, path, xacro_args, task),
        **fields,
    )


def _load_xacro(path, length_unit, args, task=None):
    text = expand_xacro(path, args)
    with tempfile.TemporaryDirectory(prefix="pm_dhj-xacro-") as folder:
        urdf = Path(folder) / path.name[: -len(".xacro")]
        if urdf.suffix != ".urdf":
            urdf = urdf.with_name(urdf.name + ".urdf")
        urdf.write_text(text)
        sidecar = task if task is not None else _xacro_sidecar(path)
        try:
            return load_urdf(urdf, length_unit, sidecar, shown=path, xacro_args=args)
        except ModelError as exc:
            raise ModelError(str(exc).replace(str(urdf), f"{path} (expanded)")) from None


def _xacro_sidecar(path):
    stem = path.name[: -len(".xacro")]
    stem = stem[: -len(".urdf")] if stem.endswith(".urdf") else stem
    sidecar = path.with_name(stem + ".pm.yaml")
    # there (even as a FIFO, which the task reader refuses) or not: as beside a URDF
    return sidecar if sidecar.exists() else None


def expand_xacro(path: Path, args: Mapping[str, object]) -> str:
    """The URDF text of the xacro at ``path`` with ``args`` set; a ModelError with xacro's own
    message and the file where it cannot be expanded.

    A xacro is code: its expressions are evaluated in the safe subset of
    :mod:`pm_dhj.formats.xacro_eval` (no introspection, no builtins such as ``open``), and an
    expression outside it is refused."""
    import xacro  # only for a .xacro file (it imports yaml, xml.dom and more)

    from pm_dhj.formats.xacro_eval import restricted_xacro  # patches xacro: imported with it

    if not path.exists():
        raise ModelError(f"{path}: no such file")
    try:
        with (
            contextlib.redirect_stdout(io.StringIO()),
            contextlib.redirect_stderr(io.StringIO()),
            restricted_xacro(),
        ):
            doc = xacro.process_file(str(path), mappings={str(k): str(v) for k, v in args.items()})
    except Exception as exc:  # xacro raises its own, XML and evaluation errors alike
        detail = " ".join(str(exc).split()) or type(exc).__name__
        raise ModelError(f"{path}: xacro cannot expand it: {detail}") from None
    return doc.toprettyxml(indent="  ")


def load_urdf(
    path: Path,
    length_unit: str = "m",
    task: Optional[PathLike] = None,
    shown: Optional[Path] = None,
    xacro_args: Optional[Mapping[str, object]] = None,
) -> ClosedLoopModel:
    """Load a closed-loop URDF (pm_dhj format or Gepetto URDF + YAML); ``task`` a task file.

    Raises :class:`ModelError` naming the file and element for anything unusable, including a
    mobility (rank of the loop-constraint Jacobian at the solved home configuration) that
    differs from the declared motion. ``shown`` is the path named in the engine (a xacro's).
    """
    path = Path(path)
    tree = read_urdf_tree(path)
    declared, spec = read_spec(path, tree)
    task_spec, loops = with_task_sidecar(path, declared, spec.loops, task)
    # a committed bundled file was validated by the tests; any other file is validated here
    warnings = [] if is_committed(path) else check_standard_part(path, tree)
    model = _build_pinocchio(path)
    visual, visual_warnings = _build_visual(path, model)
    visual_warnings += confine_meshes(path, tree, visual)
    model, locked, change_warnings = apply_joint_changes(path, model, spec.joint_changes)
    if spec.joint_changes and any(kind != "FIXED" for _, kind in spec.joint_changes):
        visual = None  # the rebuilt tree's joint ids no longer match the geometry's
    cms = declared_constraints(path, model, loops)
    if locked:
        task_spec = replace(task_spec, locked=(*task_spec.locked, *locked))
    origin = _file_origin(
        Path(shown) if shown is not None else path,
        task,
        xacro_args,
        visual_model=visual,
        warnings=tuple(warnings + visual_warnings + change_warnings),
        limited=urdf_limited_joints(tree),
    )
    return build_engine(model, cms, task_spec, origin, length_unit)


def load_mjcf(
    path: Path, length_unit: str = "m", task: Optional[PathLike] = None
) -> ClosedLoopModel:
    """Load an MJCF with closed loops (see :mod:`pm_dhj.formats.mjcf_read`): Pinocchio builds the
    tree and the loops, the task comes from ``<actuator>`` and the ``pm:`` custom data (and a
    task file); the home configuration starts from ``qpos0``. Errors as :func:`load_urdf`."""
    path = Path(path)
    read = read_mjcf_spec(path)
    task_spec, _ = with_task_sidecar(path, read.task, (), task)
    named = task_spec.actuated != read.task.actuated or read.names_actuated
    require_joint_actuators(path, task_spec.actuated, read.other_actuators, named)
    model, points, frames, visual = build_mjcf(path, read.tree)
    _check_placements(path, model)
    constraints = placed_loops(path, model, read.tree, {"connect": points, "weld": frames})
    constraints += joint_couplings(path, model, read.couplings)
    warnings = confine_meshes(path, read.tree, visual)
    origin = _file_origin(
        path,
        task,
        visual_model=visual,
        q_start=home_configuration(model),
        warnings=tuple(warnings),
    )
    task_spec = replace(task_spec, inferred=not named)
    return build_engine(model, constraints, task_spec, origin, length_unit)


def load_sdf(
    path: Path, length_unit: str = "m", task: Optional[PathLike] = None
) -> ClosedLoopModel:
    """Load an SDF with closed loops (:mod:`pm_dhj.formats.sdf`); the task comes from a task
    file (SDF has no place for one). Errors as :func:`load_urdf`."""
    path = Path(path)
    sdf = read_sdf(path)
    _check_placements(path, sdf.model)
    task_spec, _ = with_task_sidecar(path, Task(), (), task)
    notes = list(sdf.notes)
    if not task_spec.actuated:
        task_spec = replace(task_spec, actuated=_all_one_dof(sdf.model), inferred=True)
        notes.append(
            "the SDF names no actuators: every 1-DoF joint is taken as actuated (give "
            "'actuated' in a task file)"
        )
    origin = _file_origin(path, task, limited=sdf.limited, warnings=tuple(notes))
    return build_engine(sdf.model, sdf.constraint_models, task_spec, origin, length_unit)


def _all_one_dof(model):
    return tuple(model.names[j] for j in range(1, model.njoints) if model.joints[j].nv == 1)


def _build_pinocchio(path):
    with captured_native_stderr() as messages:
        try:
            model = pin.buildModelFromUrdf(str(path))
        except (RuntimeError, ValueError) as exc:
            model, error = None, exc
    if model is None:
        detail = (
            next((m for m in messages if m.startswith("Error:")), "").replace("Error:", "").strip()
        )
        raise ModelError(
            f"{path}: Pinocchio cannot build the kinematic tree: {detail or error}"
        ) from None
    _check_placements(path, model)
    return model


def _check_placements(path, model):
    """Every joint and frame origin finite and within :data:`MAX_SI` metres (SI, as written)."""
    placements = [
        (f"joint {model.names[j]!r}", model.jointPlacements[j]) for j in range(1, model.njoints)
    ]
    placements += [(f"frame {f.name!r}", f.placement) for f in model.frames]
    for what, placement in placements:
        values = np.concatenate([placement.translation, placement.rotation.ravel()])
        if not np.all(np.isfinite(values)) or np.max(np.abs(placement.translation)) > MAX_SI:
            raise ModelError(
                f"{path}: the origin of {what} is not finite or beyond {MAX_SI:g} m: "
                f"{placement.translation.tolist()}"
            )


def _build_visual(path, model):
    with captured_native_stderr():
        try:
            return pin.buildGeomFromUrdf(model, str(path), pin.GeometryType.VISUAL), []
        except (RuntimeError, ValueError) as exc:
            return None, [f"visual geometry not loaded ({str(exc).splitlines()[0][:120]})"]


def confine_meshes(path: Path, tree: _ElementTree, visual: Optional[GeometryModel]) -> list[str]:
    """Remove from ``visual`` every mesh outside the model's folder that the URDF does not
    name by ``package://`` (a ``file://`` or absolute path, or a relative one that climbs
    out, or a link that leads out): a page of the model embeds its meshes' bytes, so a model
    file must not pull in arbitrary files. The MJCF reader calls it too (its ``<mesh file>``
    and ``meshdir`` alike: no ``package://`` there). Returns the warnings, one per mesh left
    out."""
    if visual is None:
        return []
    folder = Path(path).resolve().parent
    packaged = [
        uri.split("://", 1)[1].split("/", 1)[-1]
        for uri in (m.get("filename", "") for m in tree.getroot().iter("mesh"))
        if uri.startswith("package://")
    ]
    warnings = []
    for obj in list(visual.geometryObjects):
        mesh = Path(obj.meshPath) if obj.meshPath else None
        if mesh is None or not mesh.suffix or _inside(mesh, folder):
            continue
        if any(tail and str(mesh).endswith("/" + tail) for tail in packaged):
            continue
        visual.removeGeometryObject(obj.name)
        warnings.append(f"mesh {mesh} is outside the model's folder: not shown")
    return warnings


def _inside(path, folder):
    try:
        return path.resolve().is_relative_to(folder)
    except OSError:
        return False


__all__ = ["expand_xacro", "load", "load_mjcf", "load_sdf", "load_urdf"]
