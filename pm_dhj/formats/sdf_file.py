"""Formats, SDFormat syntax: version, entities, names, numbers, poses and axis frames.

What :mod:`pm_dhj.formats.sdf` reads an SDF ``<model>`` with.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Optional

import numpy as np
import pinocchio as pin
from lxml import etree

from pm_dhj.core.errors import ModelError
from pm_dhj.core.validate import MAX_SI

if TYPE_CHECKING:  # annotations only
    from collections.abc import Iterable

    from lxml.etree import _Element, _ElementTree
    from pinocchio.pinocchio_pywrap_default import SE3

    from pm_dhj.core.annotations import PathLike

MODEL_FRAME = "__model__"


def refuse_entities(path: PathLike, tree: _ElementTree) -> None:
    """Raise a one-line :class:`ModelError` naming the entities ``tree`` declares or uses.

    The parser neither fetches an external entity nor expands an internal one (no network, no
    entity bomb); a value written as an entity would then read as missing, so such a file is
    refused rather than read without it.

    Parameters
    ----------
    path : path-like
        The file, for the message.
    tree : lxml.etree._ElementTree
        The file parsed without entity resolution (:func:`read_urdf_tree`).

    Raises
    ------
    ModelError
        Naming an external entity and its URL, else the entities declared or used.
    """
    declared = []
    dtd = tree.docinfo.internalDTD
    if dtd is not None:
        declared = list(dtd.iterentities())
    external = [e for e in declared if e.system_url is not None]
    if external:
        listed = ", ".join(f"{e.name!r} ({e.system_url})" for e in external[:3])
        raise ModelError(
            f"{path}: the file declares the external entity {listed}: refused (external "
            "entities are never fetched)"
        )
    used = sorted({n.name for n in tree.getroot().iter(etree.Entity)})
    names = sorted({e.name for e in declared} | set(used))
    if names:
        raise ModelError(
            f"{path}: the file uses the XML entities {', '.join(map(repr, names[:5]))}: refused "
            "(entities are not expanded; write their values)"
        )


def sdf_version(path: PathLike, root: _Element) -> tuple[int, int]:
    """``(major, minor)`` of ``<sdf version="1.N">``: it decides the frame of joint axes.

    Parameters
    ----------
    path : path-like
        The file, for the message.
    root : lxml.etree._Element
        Its ``<sdf>`` element.

    Raises
    ------
    ModelError
        When the version is missing or not ``1.N``.
    """
    text = (root.get("version") or "").strip()
    match = re.fullmatch(r"(\d+)\.(\d+)(\.\d+)?", text)
    if match is None or int(match.group(1)) != 1:
        raise ModelError(
            f"{path}: <sdf version={text!r}>: give the SDFormat version 1.N the file is written "
            "in (it decides the frame of joint axes)"
        )
    return int(match.group(1)), int(match.group(2))


def refuse_duplicates(path: PathLike, where: str, named: Iterable[tuple[str, _Element]]) -> None:
    """A one-line ModelError for two elements of one name among ``named`` ((kind, element))."""
    seen: dict = {}
    for kind, element in named:
        name = element.get("name")
        if name is None:
            continue
        if name in seen:
            first_kind, first = seen[name]
            raise ModelError(
                f"{path}: {where} has two elements named {name!r}: <{first_kind}> "
                f"(line {first.sourceline}) and <{kind}> (line {element.sourceline}); names "
                "must be unique"
            )
        seen[name] = (kind, element)


def numbers(
    path: PathLike, element: _Element, text: Optional[str], count: tuple[int, ...]
) -> list[float]:
    try:
        values = [float(v) for v in (text or "").split()]
    except ValueError:
        values = None
    if values is None or len(values) not in count or not np.all(np.isfinite(values)):
        raise ModelError(
            f"{path}:{element.sourceline}: <{element.tag}> {text!r} is not "
            f"{' or '.join(map(str, count))} finite numbers"
        )
    return values


def parse_pose(path: PathLike, element: Optional[_Element]) -> tuple[SE3, Optional[str]]:
    """An SE3 of a ``<pose>`` element (None: identity) and the frame it is relative to."""
    if element is None:
        return pin.SE3.Identity(), None
    quat = element.get("rotation_format") == "quat_xyzw"
    values = numbers(path, element, element.text, (7,) if quat else (0, 6))
    if not values:
        return pin.SE3.Identity(), element.get("relative_to") or element.get("frame") or None
    xyz = np.array(values[:3])
    if np.max(np.abs(xyz)) > MAX_SI:
        raise ModelError(f"{path}:{element.sourceline}: <pose> beyond {MAX_SI:g} m: {values}")
    if quat:
        rotation = pin.Quaternion(values[6], *values[3:6]).normalized().matrix()
    else:
        angles = np.array(values[3:])
        if element.get("degrees") == "true":
            angles = np.deg2rad(angles)
        rotation = pin.rpy.rpyToMatrix(*angles)
    frame = element.get("relative_to") or element.get("frame") or None
    return pin.SE3(rotation, xyz), frame


def axis_frame(
    path: PathLike,
    version: tuple[int, int],
    joint: _Element,
    tag: str,
    axis: _Element,
    xyz_element: _Element,
) -> Optional[str]:
    """The frame ``joint``'s ``<tag><xyz>`` is expressed in (None: the joint frame), by the
    file's SDF ``version`` (:mod:`pm_dhj.formats.sdf`); an element of another version's form
    is a ModelError naming the joint."""
    name = joint.get("name")
    shown = ".".join(map(str, version))
    parent_model = axis.find("use_parent_model_frame")
    flag = None
    if parent_model is not None:
        text = (parent_model.text or "").strip().lower()
        if text not in ("1", "true", "0", "false"):
            raise ModelError(
                f"{path}:{parent_model.sourceline}: joint {name!r}: "
                f"<use_parent_model_frame> {parent_model.text!r} is not true or false"
            )
        flag = text in ("1", "true")
    expressed = xyz_element.get("expressed_in")
    if version <= (1, 4):
        if flag is False or expressed:
            raise ModelError(
                f"{path}: joint {name!r}: in SDF {shown} <{tag}><xyz> is in the "
                "model frame; <use_parent_model_frame> and expressed_in are SDF 1.5+ (give "
                "the file's true version)"
            )
        return MODEL_FRAME
    if version < (1, 7):
        if expressed:
            raise ModelError(
                f"{path}: joint {name!r}: expressed_in is SDF 1.7+, the file is SDF "
                f"{shown} (use <use_parent_model_frame>, or give the file's true version)"
            )
        return MODEL_FRAME if flag else None
    if flag:
        raise ModelError(
            f"{path}: joint {name!r}: <use_parent_model_frame> is SDF 1.5-1.6, the "
            f'file is SDF {shown} (write <xyz expressed_in="__model__">)'
        )
    return expressed or None


def scalar(path: PathLike, parent: _Element, tag: str) -> float:
    """The number in ``parent``'s child ``tag`` (0 where absent); a ModelError names it."""
    element = parent.find(tag)
    if element is None:
        return 0.0
    values = numbers(path, element, element.text, (1,))
    if abs(values[0]) > MAX_SI**2:
        raise ModelError(f"{path}:{element.sourceline}: <{tag}> {values[0]:g} is not sane")
    return values[0]


def text_of(path: PathLike, element: _Element, tag: str) -> str:
    """The text of ``element``'s child ``tag``; a ModelError names the joint where it is empty."""
    value = (element.findtext(tag) or "").strip()
    if not value:
        raise ModelError(f"{path}: joint {element.get('name')!r} has no <{tag}>")
    return value


__all__ = [
    "MODEL_FRAME",
    "axis_frame",
    "numbers",
    "parse_pose",
    "refuse_duplicates",
    "refuse_entities",
    "scalar",
    "sdf_version",
    "text_of",
]
