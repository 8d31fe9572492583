"""Model stage, task keys: what a foreign file lacks, in a task file (sidecar or ``--task``).

The task file is a sidecar ``<stem>.pm.yaml`` beside the model, or a file given with
``--task FILE`` / ``load(task=...)``.

The same keys work in the sidecar, in an MJCF ``<custom>`` (``pm:KEY``) and in the URDF
``pm:`` extension (README, "Task keys"):

===================== =========================================================================
``platform``          link or frame of the platform
``motion``            motion type (``TyTzRxRy``), or ``joints`` (queried by joint values)
``points``            list of ``{name, link, xyz}`` (m, in that link's frame)
``selection``         default extended selection
``home``              home pose: some of ``x, y, z, rx, ry, rz`` (m, rad)
``actuated``          actuated joints: overrides ``<actuator>`` / ``name_mot`` / ``pm:actuated``
``locked``            joints held at their home values (springs, a gripper, a base joint)
``fixed_base``        ``true``: remove the root's free joint
``home_q``            joint name -> value (rad, m; a list for a multi-DoF joint): the assembly's
                      starting guess, and the value a locked joint is held at
``closure_tolerance`` loop closure tolerance in model sizes (default 1e-10)
``loops``             loop name -> type (``spherical``, ``revolute``, ``rigid``), or ->
                      ``{type: revolute, axis: [x, y, z]}`` (the pin's axis in the loop's
                      frames, default z): sets the type of a loop the file declares
===================== =========================================================================
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, Optional, cast

import numpy as np

from pm_dhj.core.conventions import POSE_COORDS, MotionType
from pm_dhj.core.errors import InputError, ModelError, SelectionError
from pm_dhj.core.grammar import SelectionSpec
from pm_dhj.core.validate import MAX_SI
from pm_dhj.formats.files import yaml_mapping
from pm_dhj.mechanism.task import PointSpec, Task

if TYPE_CHECKING:  # annotations only
    from pm_dhj.core.annotations import PathLike
    from pm_dhj.formats.loops import LoopSpec


TASK_KEYS = (
    "platform",
    "motion",
    "points",
    "selection",
    "home",
    "actuated",
    "locked",
    "fixed_base",
    "home_q",
    "closure_tolerance",
    "loops",
)


def check_task_path(task: PathLike) -> None:
    """``task`` (the ``task=`` of a load) names a regular file; else an InputError naming the
    parameter: a missing file, a folder, or a FIFO or device (which would hang the read)."""
    path = Path(task)
    if not path.exists():
        raise InputError(f"task={str(task)!r}: no such task file", param="task")
    if not path.is_file():
        raise InputError(
            f"task={str(task)!r}: not a regular file (a folder, a FIFO or a device); "
            "give a task YAML file",
            param="task",
        )


def read_task_file(path: Path) -> dict[str, object]:
    """The task keys of the YAML file at ``path`` (validated); a ModelError names the file
    and the key. The file is read only if it is a regular one: a FIFO (or a device) there is
    refused, never waited on."""
    path = Path(path)
    if not path.exists():
        raise ModelError(f"{path}: no such task file")
    data = yaml_mapping(path, ", ".join(TASK_KEYS), "a task YAML")
    odd = [key for key in data if not isinstance(key, str)]
    if odd:
        raise ModelError(
            f"{path}: task keys are names, but {', '.join(repr(k) for k in odd)} "
            f"({', '.join(type(k).__name__ for k in odd)}) is not: YAML 1.1 reads a bare "
            "on/off/yes/no as true/false and digits as a number; quote the key, or use one "
            f"of {', '.join(TASK_KEYS)}"
        )
    unknown = sorted(set(map(str, data)) - set(TASK_KEYS))
    if unknown:
        raise ModelError(
            f"{path}: unknown task keys {unknown}; the keys are {', '.join(TASK_KEYS)}"
        )
    return task_keys(path, cast(dict[str, object], data))


def task_keys(where: PathLike, data: Mapping[str, object]) -> dict[str, object]:
    """``data`` (key -> raw value) checked and converted: names to tuples of str, ``points``
    to PointSpecs, ``home`` to a pose dict, ``home_q`` to name -> tuple of floats."""
    out = {}
    for key, value in data.items():
        if value is None:
            continue
        out[key] = _CONVERT[key](where, key, value)
    return out


def _text(where, key, value):
    if not isinstance(value, (str, int, float)):
        raise ModelError(f"{where}: {key!r} must be a name, got {value!r}")
    return str(value)


def _names(where, key, value):
    if isinstance(value, str):
        value = value.replace(",", " ").split()
    if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
        raise ModelError(f"{where}: {key!r} must be a list of joint names, got {value!r}")
    return tuple(value)


def _flag(where, key, value):
    if isinstance(value, str) and value.strip().lower() in ("true", "false", "1", "0"):
        return value.strip().lower() in ("true", "1")
    if isinstance(value, bool):
        return value
    raise ModelError(f"{where}: {key!r} must be true or false, got {value!r}")


def _number(where, key, value):
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = np.nan
    if not (np.isfinite(number) and 0 < number <= 1e-3):
        raise ModelError(f"{where}: {key!r} = {value!r}: give a number in (0, 1e-3] (model sizes)")
    return number


def _values(where, what, value):
    values = np.atleast_1d(np.asarray(value if value is not None else [], dtype=object))
    try:
        numbers = tuple(float(v) for v in values)
    except (TypeError, ValueError):
        numbers = ()
    if not numbers or not np.all(np.isfinite(numbers)) or np.max(np.abs(numbers)) > MAX_SI:
        raise ModelError(f"{where}: {what} = {value!r} is not finite SI numbers")
    return numbers


def _home_q(where, key, value):
    if not isinstance(value, dict):
        raise ModelError(f"{where}: {key!r} must map joint names to values (rad, m)")
    return {str(k): _values(where, f"home_q[{k!r}]", v) for k, v in value.items()}


def _home(where, key, value):
    if not isinstance(value, dict) or set(value) - set(POSE_COORDS):
        raise ModelError(f"{where}: 'home' must map some of {', '.join(POSE_COORDS)} to numbers")
    return {c: _values(where, f"home[{c!r}]", value.get(c, 0.0))[0] for c in POSE_COORDS}


def _points(where, key, value):
    if not isinstance(value, list) or not value:
        raise ModelError(f"{where}: 'points' must be a list of {{name, link, xyz}}")
    out = []
    for k, point in enumerate(value):
        extra = (
            sorted(map(repr, set(point) - {"name", "link", "xyz"}))
            if isinstance(point, dict)
            else []
        )
        if extra:
            raise ModelError(
                f"{where}: points[{k}] has unknown keys {', '.join(extra)}; a point has name, "
                "link and xyz"
            )
        try:
            xyz = tuple(float(v) for v in point["xyz"])
            if len(xyz) != 3 or not np.all(np.isfinite(xyz)) or np.max(np.abs(xyz)) > MAX_SI:
                raise ValueError
            out.append(PointSpec(str(point["name"]), str(point["link"]), xyz))
        except (KeyError, TypeError, ValueError):
            raise ModelError(
                f"{where}: points[{k}] = {point!r}: need name, link and xyz (three finite "
                "numbers, m)"
            ) from None
    return tuple(out)


LOOP_KINDS = ("spherical", "revolute", "rigid")


def _loops(where, key, value):
    """``loops``: name -> (type, axis or None)."""
    if not isinstance(value, dict) or not value:
        raise ModelError(
            f"{where}: 'loops' must map loop names to a type ({', '.join(LOOP_KINDS)}), "
            "e.g. loops: {loop_7: revolute}"
        )
    out = {}
    for name, item in value.items():
        kind, axis = (item, None) if not isinstance(item, dict) else (item.get("type"), None)
        if isinstance(item, dict):
            unknown = sorted(set(map(str, item)) - {"type", "axis"})
            if unknown:
                raise ModelError(f"{where}: loops[{name!r}]: unknown keys {unknown} (type, axis)")
            if item.get("axis") is not None:
                axis = _values(where, f"loops[{name!r}].axis", item["axis"])
                if len(axis) != 3 or not np.linalg.norm(axis) > 0:
                    raise ModelError(
                        f"{where}: loops[{name!r}].axis = {item['axis']!r} is not a non-zero "
                        "3-vector"
                    )
        if kind not in LOOP_KINDS:
            raise ModelError(
                f"{where}: loops[{name!r}] = {item!r}: the type is one of {', '.join(LOOP_KINDS)}"
            )
        if axis is not None and kind != "revolute":
            raise ModelError(f"{where}: loops[{name!r}]: an axis is for a revolute loop")
        out[str(name)] = (kind, axis)
    return out


_CONVERT = {
    "platform": _text,
    "motion": _text,
    "selection": _text,
    "points": _points,
    "home": _home,
    "actuated": _names,
    "locked": _names,
    "fixed_base": _flag,
    "home_q": _home_q,
    "closure_tolerance": _number,
    "loops": _loops,
}


def apply_task_keys(
    task: Task, keys: Mapping[str, object], where: PathLike, model_path: Path
) -> Task:
    """``task`` completed by the task ``keys`` from ``where`` (:func:`task_keys`), with
    :func:`dataclasses.replace`: a platform is declared once (the file or the task),
    ``actuated`` overrides, ``locked`` adds, ``home_q`` updates the file's home joint values.
    (The ``loops`` key retypes the file's loops: :func:`retyped_loops`.)

    Parameters
    ----------
    task : Task
        What the model file declares.
    keys : mapping
        Checked task keys (:func:`task_keys`).
    where : path or str
        The task file (or element) the keys come from, for messages.
    model_path : Path
        The model file, for messages.
    """
    if "platform" in keys and task.platform is not None:
        raise ModelError(f"{where}: {model_path} already declares its platform; remove one of them")
    if "platform" in keys and "points" not in keys:
        raise ModelError(f"{where}: the task needs 'points'")
    if "platform" not in keys and any(k in keys for k in ("points", "motion", "selection", "home")):
        if task.platform is None:
            raise ModelError(f"{where}: the task needs 'platform'")
    changes: dict[str, Any] = {}
    for key in ("platform", "motion", "selection", "points", "actuated", "fixed_base"):
        if key in keys:
            changes[key] = keys[key]
    if "closure_tolerance" in keys:
        changes["closure_tolerance"] = keys["closure_tolerance"]
    if "home" in keys:
        home = cast(Mapping[str, float], keys["home"])
        changes["home_pose"] = tuple(home.get(c, 0.0) for c in POSE_COORDS)
    if "locked" in keys:
        locked = cast(tuple[str, ...], keys["locked"])
        changes["locked"] = tuple(dict.fromkeys((*task.locked, *locked)))
    if "home_q" in keys:
        merged = dict(task.home_q)
        given = cast(Mapping[str, tuple[float, ...]], keys["home_q"])
        merged.update({k: (v[0] if len(v) == 1 else v) for k, v in given.items()})
        changes["home_q"] = merged
    task = replace(task, **changes)
    if "selection" in keys:
        check_declared_selection(where, task)
    return task


def check_declared_selection(where: PathLike, task: Task) -> None:
    """The declared ``selection`` of ``spec`` read against its points (and, for a motion
    type, its number of rows): a bad one fails when the model loads, as a ModelError naming
    ``where`` (the task file), the key and the row, not at the first query.

    Parameters
    ----------
    where : path or str
        The task file (or element) the selection was declared in.
    task : Task
        The model's task with the task file applied.
    """
    if not task.selection or not task.points:
        return
    try:
        parsed = SelectionSpec.parse(task.selection, len(task.points))
    except SelectionError as exc:
        raise ModelError(f"{where}: selection {task.selection!r}: {exc}") from None
    if task.motion in (None, "", "joints"):
        return
    try:
        motion = MotionType.parse(task.motion)
    except InputError:
        return  # the motion itself is reported when the engine is built
    if len(parsed.rows) != motion.dof:
        raise ModelError(
            f"{where}: selection {task.selection!r} has {len(parsed.rows)} rows but the "
            f"motion {motion.name} has {motion.dof} independent components; give exactly "
            f"{motion.dof} rows"
        )


def retyped_loops(
    loops: tuple[LoopSpec, ...], keys: Mapping[str, object], where: PathLike, model_path: Path
) -> tuple[LoopSpec, ...]:
    """``loops`` (the file's declarations) with the types (and revolute axes) of the task's
    ``loops`` key, where it has one; a name that is no loop of the file is a ModelError."""
    if "loops" not in keys:
        return loops
    types = cast(Mapping[str, tuple[str, Optional[tuple[float, ...]]]], keys["loops"])
    names = [lp.name for lp in loops]
    unknown = [n for n in types if n not in names]
    if unknown:
        raise ModelError(
            f"{where}: loops: {', '.join(map(repr, unknown))} is no loop of {model_path} "
            f"(loops: {', '.join(names) or 'none declared in a form the task can retype'})"
        )
    out = []
    for lp in loops:
        if lp.name in types:
            kind, axis = types[lp.name]
            lp = replace(lp, kind=kind, axis=tuple(axis) if axis is not None else lp.axis)
        out.append(lp)
    return tuple(out)


def task_sidecar_path(path: Path) -> Path:
    """``<stem>.pm.yaml`` beside the model: a task for a file that declares none."""
    return Path(path).with_suffix(".pm.yaml")


def with_task_sidecar(
    path: Path,
    task: Task,
    loops: tuple[LoopSpec, ...] = (),
    task_file: Optional[PathLike] = None,
) -> tuple[Task, tuple[LoopSpec, ...]]:
    """``task`` and ``loops`` (what the model file at ``path`` declares) with the task of
    ``task_file`` (``--task FILE``), else of the sidecar :func:`task_sidecar_path` if there is
    one. It completes a model that declares no platform (a real file nobody here wrote, such
    as a Gepetto robot) and overrides its actuation; it never redeclares a platform."""
    sidecar = Path(task_file) if task_file is not None else task_sidecar_path(path)
    if task_file is None and not sidecar.exists():
        return task, loops
    keys = read_task_file(sidecar)
    task = apply_task_keys(task, keys, sidecar, path)
    return task, retyped_loops(loops, keys, sidecar, path)


__all__ = [
    "TASK_KEYS",
    "apply_task_keys",
    "check_declared_selection",
    "read_task_file",
    "retyped_loops",
    "task_keys",
    "task_sidecar_path",
    "with_task_sidecar",
]
