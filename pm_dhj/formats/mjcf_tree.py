"""Formats, MJCF file: the MuJoCo file as Pinocchio is given it.

Pinocchio 4.1's MJCF reader follows no ``<include>``, drops some attributes a ``<default>``
class gives, reads only the first body of ``<worldbody>`` and takes asset folders from the
folder of the file it reads. :func:`prepared_tree` gives it a copy of the file without those
traps: includes inlined (:func:`expanded_tree`), classes resolved (:func:`resolve_defaults`),
one root body (``world``) where there are several, asset folders absolute. The reader is
:mod:`pm_dhj.formats.mjcf_read`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from lxml import etree

from pm_dhj.core.errors import ModelError
from pm_dhj.formats.files import read_urdf_tree

if TYPE_CHECKING:  # annotations only
    from lxml.etree import _Element, _ElementTree


def is_mjcf(path: Path) -> bool:
    """True for an ``.xml`` file whose root element is ``<mujoco>``."""
    path = Path(path)
    if path.suffix != ".xml" or not path.exists():
        return False
    try:
        for _, element in etree.iterparse(str(path), events=("start",)):
            return element.tag == "mujoco"
    except etree.XMLSyntaxError:
        return False
    return False


MAX_INCLUDE_DEPTH = 16


def expanded_tree(path: Path) -> tuple[_ElementTree, bool]:
    """The MJCF at ``path`` as an lxml tree with every ``<include file=...>`` replaced by the
    included file's elements (MuJoCo resolves them against the main file's folder), and
    whether there was any. A missing or circular include is a ModelError naming it."""
    tree = read_urdf_tree(path)
    root = tree.getroot()
    if root.tag != "mujoco":
        raise ModelError(f"{path}: root element is <{root.tag}>, not <mujoco>")
    found = _expand(path, Path(path).parent, root, [Path(path).resolve()])
    return tree, found


def prepared_tree(path: Path) -> _ElementTree:
    """The MJCF at ``path`` as Pinocchio is given it: includes followed
    (:func:`expanded_tree`), every ``<default>`` class resolved onto the elements that use it
    (:func:`resolve_defaults`) and the compiler's asset folders made absolute (the copy is
    written elsewhere)."""
    tree, _ = expanded_tree(path)
    root = tree.getroot()
    resolve_defaults(path, root)
    _one_root(root)
    _absolute_dirs(Path(path).parent, root)
    return tree


JOINT_TAGS = ("joint", "freejoint")
PLACEMENT_KEYS = ("pos", *("quat", "axisangle", "euler", "xyaxes", "zaxis"))


def _one_root(root: _Element) -> None:
    """Pinocchio 4.1 reads only the first body of ``<worldbody>`` and places a root body
    without a joint at the origin whatever its ``pos`` (issue 29: the 2F-85's mount, 7 mm
    off). Where that would change the tree, the world's children are put in one fixed body
    ``world`` at the origin (MuJoCo's name for the world body, which no body of a file can
    take), so that every root is read and placed as MuJoCo places it."""
    for world in root.findall("worldbody"):
        bodies = world.findall("body")
        if not bodies:
            continue
        first = bodies[0]
        placed = any(first.get(key) for key in PLACEMENT_KEYS) and not any(
            first.find(tag) is not None for tag in JOINT_TAGS
        )
        if len(bodies) == 1 and not placed:
            continue
        wrapper = etree.Element("body", name="world")
        for child in list(world):
            wrapper.append(child)
        world.append(wrapper)


def _expand(path, folder, element, stack):
    found = False
    for include in list(element.iter("include")):
        name = include.get("file")
        target = (folder / name).resolve() if name else None
        if target is None or not target.is_file():
            raise ModelError(f"{path}:{include.sourceline}: <include file={name!r}>: no such file")
        if target in stack or len(stack) > MAX_INCLUDE_DEPTH:
            raise ModelError(f"{path}: <include file={name!r}> includes itself")
        sub = read_urdf_tree(target).getroot()
        _expand(target, folder, sub, [*stack, target])
        parent = include.getparent()
        index = parent.index(include)
        parent.remove(include)
        for k, child in enumerate(list(sub)):
            parent.insert(index + k, child)
        found = True
    return found


def _absolute_dirs(folder, root):
    """``<compiler meshdir/texturedir/assetdir>`` made absolute, so the expanded copy (written
    elsewhere) finds the same files. The compiler is put first: Pinocchio 4.1 reads the
    elements in order, and an ``<asset>`` read before it took its files from the copy's
    folder (no mesh was found, so no MJCF with relative meshes had a visual model)."""
    compiler = root.find("compiler")
    if compiler is None:
        compiler = etree.Element("compiler")
    root.insert(0, compiler)
    for key in ("meshdir", "texturedir", "assetdir"):
        value = compiler.get(key)
        compiler.set(key, str((folder / value).resolve()) if value else str(folder.resolve()))


BODY_DEFAULTED = ("joint", "geom", "site", "camera", "light")
"""Elements of a ``<body>`` that take a ``<default>`` class (MuJoCo's ``class``/``childclass``)."""
ASSET_DEFAULTED = ("mesh", "material")
ORIENTATION = ("quat", "axisangle", "euler", "xyaxes", "zaxis")
"""MJCF's alternative orientation attributes: an element that gives one takes none from a class."""
UNREAD_BODY_ELEMENTS = ("frame", "replicate", "attach", "composite", "flexcomp")
"""``<worldbody>`` elements Pinocchio 4.1's MJCF reader does not place bodies by: refused."""


def resolve_defaults(path: Path, root: _Element) -> None:
    """Write every attribute an element inherits from a ``<default>`` class onto the element,
    then remove the classes (``<default>``, ``class``, ``childclass``), as MuJoCo reads them:
    nested defaults inherit their parent's attributes, an element takes its own ``class``,
    else the nearest enclosing body's ``childclass``, else ``main``.

    Pinocchio 4.1's MJCF reader drops some inherited attributes (a joint ``pos`` given by a
    class: issue 29, item 8), so it is given a file without classes. A class that is not
    defined, a duplicate class and a ``<frame>`` (or ``<replicate>``, ``<attach>``,
    ``<composite>``), which it does not read, are a ModelError naming the element."""
    classes: dict[str, dict[str, dict[str, str]]] = {"main": {}}
    for top in root.findall("default"):
        stack = [(top, "main", classes["main"])]
        while stack:
            node, name, inherited = stack.pop()
            own = {tag: dict(attrs) for tag, attrs in inherited.items()}
            for child in node:
                if isinstance(child.tag, str) and child.tag != "default":
                    own[child.tag] = {**own.get(child.tag, {}), **dict(child.attrib)}
            classes[name] = own
            for child in node:
                if child.tag != "default":
                    continue
                sub = child.get("class")
                if not sub or sub in classes:
                    raise ModelError(
                        f"{path}:{child.sourceline}: <default class={sub!r}> is "
                        + ("defined twice" if sub else "nested without a class name")
                    )
                stack.append((child, sub, own))

    def apply(element, inherited):
        name = element.get("class") or inherited
        if name not in classes:
            raise ModelError(
                f"{path}:{element.sourceline}: <{element.tag} "
                f"{element.get('name') or ''!s}> uses class {name!r}, which no <default> defines"
            )
        given = set(element.attrib)
        oriented = bool(given & set(ORIENTATION)) or "fromto" in given
        for key, value in classes[name].get(element.tag, {}).items():
            if key in given or key == "class" or (key in ORIENTATION and oriented):
                continue
            if key == "pos" and "fromto" in given:
                continue
            element.set(key, value)

    for asset in root.findall("asset"):
        for element in asset:
            if element.tag in ASSET_DEFAULTED:
                apply(element, "main")
    bodies: list[tuple[_Element, str]] = [(world, "main") for world in root.findall("worldbody")]
    while bodies:
        body, current = bodies.pop()
        for child in body:
            if child.tag in BODY_DEFAULTED:
                apply(child, current)
            elif child.tag == "body":
                bodies.append((child, child.get("childclass") or current))
            elif child.tag in UNREAD_BODY_ELEMENTS:
                raise ModelError(
                    f"{path}:{child.sourceline}: <{child.tag}> in the body tree: Pinocchio's "
                    "MJCF reader does not place bodies by it; write its bodies without it"
                )
    for element in root.iter():
        if isinstance(element.tag, str):
            element.attrib.pop("class", None)
            element.attrib.pop("childclass", None)
    for top in root.findall("default"):
        root.remove(top)


__all__ = [
    "JOINT_TAGS",
    "PLACEMENT_KEYS",
    "expanded_tree",
    "is_mjcf",
    "prepared_tree",
    "resolve_defaults",
]
