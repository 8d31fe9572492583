"""Formats, files: model and task files read safely, and numbers as files write them.

A model file is read only if it is a regular file (a FIFO or a device would block the read),
its XML is parsed without fetching or expanding entities (:func:`read_urdf_tree`), and a YAML
file is bounded in size, depth and aliases (:func:`yaml_mapping`); anything else is a one-line
:class:`~pm_dhj.core.errors.ModelError` naming the file. Generated files carry numbers at
:data:`SIGNIFICANT_DIGITS` (:func:`format_number`).
"""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path
from typing import TYPE_CHECKING, SupportsFloat

import numpy as np
from lxml import etree
from numpy.typing import ArrayLike

from pm_dhj.core.errors import ModelError

if TYPE_CHECKING:  # annotations only
    from lxml.etree import _Element, _ElementTree

    from pm_dhj.core.annotations import PathLike


SIGNIFICANT_DIGITS = 12
"""Numbers in generated files carry 12 significant digits: the last ulps of NumPy's SIMD
trigonometry differ between CPUs, so a file written with ``repr`` would differ from machine to
machine in its 16th digit."""

_NON_NUMERIC_ATTRIBUTES = frozenset({"name", "version", "link", "joint", "type", "parent", "child"})


def format_number(value: SupportsFloat) -> str:
    """``value`` at :data:`SIGNIFICANT_DIGITS` significant digits; below 1e-13 in magnitude
    (round-off of a zero) and ``-0`` are written ``0``.

    >>> format_number(0.44999999999999996), format_number(-1e-17), format_number(2.5e-7)
    ('0.45', '0', '2.5e-07')
    """
    value = float(value)
    if abs(value) < 1e-13:
        return "0"
    return f"{value:.{SIGNIFICANT_DIGITS}g}"


def format_numbers(values: ArrayLike) -> str:
    """Numbers (a scalar or a sequence) as written in files: :func:`format_number` of each,
    separated by spaces."""
    return " ".join(format_number(v) for v in np.atleast_1d(values))


def numbers_at_stated_precision(root: _Element) -> None:
    """Rewrite every numeric attribute of ``root``'s tree (yourdfpy writes ``repr``) with
    :func:`format_number`."""
    for element in root.iter(etree.Element):
        for key, text in element.attrib.items():
            if etree.QName(key).localname in _NON_NUMERIC_ATTRIBUTES:
                continue
            try:
                values = [float(token) for token in text.split()]
            except ValueError:
                continue
            if values:
                element.set(key, format_numbers(values))


_EXTERNAL_ENTITY = re.compile(r"external entity '([^']*)'")


def check_regular_file(path: Path, what: str = "a model") -> None:
    """``path`` (or the file a link at it names) is a regular file; else a :class:`ModelError`
    naming it: a FIFO, a device or a folder would block the read, or never end. A missing
    ``path`` is left to the reader (which says so)."""
    try:
        info = os.stat(path)
    except OSError:
        return
    _refuse_irregular(path, info.st_mode, what)


def _refuse_irregular(path: Path, mode: int, what: str) -> None:
    """A :class:`ModelError` naming ``path`` unless ``mode`` is a regular file's."""
    if not stat.S_ISREG(mode):
        kind = "a folder" if stat.S_ISDIR(mode) else "a FIFO, a socket or a device"
        raise ModelError(f"{path}: is {kind}, not a regular file; {what} is read from a file")


def read_regular_text(path: Path, what: str, max_bytes: int) -> str:
    """The UTF-8 text of the regular file at ``path`` (at most ``max_bytes``), opened without
    blocking and checked on the open descriptor, so that a FIFO (or a device) put there is
    refused with a :class:`ModelError` instead of hanging the read; ``what`` names the file's
    role in the message (e.g. "a task file")."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise ModelError(f"{path}: cannot read the file ({exc.strerror})") from None
    info = os.fstat(fd)  # before fdopen, which refuses a folder with a bare errno
    if not stat.S_ISREG(info.st_mode):
        os.close(fd)
        _refuse_irregular(path, info.st_mode, what)
    with os.fdopen(fd, "rb") as fh:
        if info.st_size > max_bytes:
            raise ModelError(f"{path}: {info.st_size:,} bytes; {what} is at most {max_bytes:,}")
        data = fh.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise ModelError(f"{path}: more than {max_bytes:,} bytes; {what} is at most {max_bytes:,}")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ModelError(f"{path}: not UTF-8 text (byte {exc.start})") from None


def read_urdf_tree(path: Path) -> _ElementTree:
    """Parse the URDF (or MJCF, SDF) at ``path`` with lxml, fetching nothing.

    Entities are never resolved and no DTD is loaded; a file that declares an external
    entity (``<!ENTITY name SYSTEM "...">``) or an external DTD is refused in one line that
    names it, before any other reader (yourdfpy) sees the file. Malformed XML -> a
    :class:`ModelError` naming the file.
    """
    path = Path(path)
    check_regular_file(path, "a URDF")
    parser = etree.XMLParser(
        remove_comments=True, resolve_entities=False, load_dtd=False, no_network=True
    )
    try:
        tree = etree.parse(str(path), parser)
    except OSError as exc:
        raise ModelError(f"{path}: cannot read the file ({exc})") from None
    except etree.XMLSyntaxError as exc:
        found = _EXTERNAL_ENTITY.search(str(exc))
        if found:
            raise ModelError(
                f"{path}: uses the external entity {found.group(1)!r} (line {exc.lineno}); "
                "external entities are refused, nothing is fetched"
            ) from None
        raise ModelError(f"{path}: malformed XML: {exc}") from None
    _refuse_external_entities(path, tree)
    return tree


def _refuse_external_entities(path, tree):
    """A ModelError naming the first external entity or external DTD of ``tree``."""
    docinfo = tree.docinfo
    if docinfo.system_url:
        raise ModelError(
            f"{path}: its DOCTYPE names the external DTD {docinfo.system_url!r}; external "
            "DTDs are refused, nothing is fetched"
        )
    dtd = docinfo.internalDTD
    for entity in dtd.iterentities() if dtd is not None else ():
        if entity.system_url is not None:
            raise ModelError(
                f"{path}: declares the external entity {entity.name!r} (SYSTEM "
                f"{entity.system_url!r}); external entities are refused, nothing is fetched"
            )


MAX_YAML_BYTES = 1 << 20
"""Largest YAML file (a task sidecar, a Gepetto ``robot.yaml``) read: 1 MiB."""
MAX_YAML_VALUES = 100_000
"""Most values a YAML file may hold once its aliases are expanded (a 1 KB alias bomb expands
to billions, and quoting it in a message would never end)."""
MAX_YAML_DEPTH = 64
"""Deepest nesting of lists and mappings a YAML file may have (a task is a few levels deep;
PyYAML builds nested values recursively, so 20,000 levels would exhaust the stack)."""


def _too_deep(text, limit=MAX_YAML_DEPTH):
    """True where the YAML ``text`` nests lists and mappings more than ``limit`` deep, told
    from PyYAML's event stream (its parser keeps an explicit stack: no recursion)."""
    import yaml  # only where a YAML file is read

    depth = 0
    for event in yaml.parse(text, Loader=yaml.SafeLoader):
        if isinstance(event, (yaml.SequenceStartEvent, yaml.MappingStartEvent)):
            depth += 1
            if depth > limit:
                return True
        elif isinstance(event, (yaml.SequenceEndEvent, yaml.MappingEndEvent)):
            depth -= 1
    return False


def _expanded_size(data, budget=MAX_YAML_VALUES):
    """The number of values in ``data`` with aliases counted each time they are used, counted
    only up to ``budget`` + 1 (so a bomb is measured in bounded time)."""
    count, stack = 0, [data]
    while stack and count <= budget:
        item = stack.pop()
        count += 1
        if isinstance(item, dict):
            stack.extend(item.keys())
            stack.extend(item.values())
        elif isinstance(item, (list, tuple)):
            stack.extend(item)
    return count


def yaml_mapping(
    path: PathLike, keys: str = "closed_loop, type, name_mot", what: str = "a Gepetto YAML"
) -> dict[object, object]:
    """A YAML file as a mapping, read by PyYAML (a regular file only — a FIFO there is
    refused, not waited on — of at most :data:`MAX_YAML_BYTES`, nested at most
    :data:`MAX_YAML_DEPTH` deep, and :data:`MAX_YAML_VALUES` values with its aliases
    expanded)."""
    import yaml  # only where a YAML file is read

    text = read_regular_text(Path(path), what, MAX_YAML_BYTES)
    try:
        if _too_deep(text):
            raise ModelError(
                f"{path}: nested more than {MAX_YAML_DEPTH} levels deep; a task YAML is a few "
                "levels of keys, lists and points"
            )
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{path}:{mark.line + 1}" if mark is not None else str(path)
        raise ModelError(f"{where}: malformed YAML: {getattr(exc, 'problem', exc)}") from None
    if _expanded_size(data) > MAX_YAML_VALUES:
        raise ModelError(
            f"{path}: more than {MAX_YAML_VALUES:,} values once its aliases are expanded"
        )
    if not isinstance(data, dict):
        raise ModelError(f"{path}: expected a mapping ({keys}), got {type(data).__name__}")
    return data


__all__ = [
    "MAX_YAML_BYTES",
    "MAX_YAML_DEPTH",
    "MAX_YAML_VALUES",
    "SIGNIFICANT_DIGITS",
    "check_regular_file",
    "format_number",
    "format_numbers",
    "numbers_at_stated_precision",
    "read_regular_text",
    "read_urdf_tree",
    "yaml_mapping",
]
