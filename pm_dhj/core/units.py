"""Units at the edges: parsing quantities, poses and ranges; the length unit of a model.

Inside the library everything is SI (metres, radians). A *length unit* (``"m"`` or ``"mm"``)
only chooses the scale in which a model, its poses and its results are expressed.
"""

from __future__ import annotations

import math
import re
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from pm_dhj.core.conventions import ANGLE_COORDS, LENGTH_COORDS, POSE_COORDS, length_weights
from pm_dhj.core.errors import InputError
from pm_dhj.core.validate import MAX_COUNT, MAX_SI

LENGTH_SCALE = {"m": 1.0, "mm": 1000.0}
"""How many of each unit make one metre."""

_LENGTH_SUFFIX = {"m": 1.0, "mm": 1e-3, "cm": 1e-2}
_ANGLE_SUFFIX = {"rad": 1.0, "deg": math.pi / 180.0}
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_QUANTITY = re.compile(rf"^\s*({_NUMBER})\s*([a-z]*)\s*$")


def length_scale(unit: str) -> float:
    """Scale factor from metres to ``unit`` (``"m"`` -> 1, ``"mm"`` -> 1000).

    >>> length_scale("mm")
    1000.0
    """
    try:
        return LENGTH_SCALE[unit]
    except KeyError:
        raise InputError(
            f"unknown length unit {unit!r}; use one of {sorted(LENGTH_SCALE)}"
        ) from None


def parse_quantity(text: str, kind: str, what: str = "value") -> float:
    """Parse ``"150mm"``, ``"20deg"`` or a bare SI number into SI (m or rad).

    ``kind`` is ``"length"`` or ``"angle"``; ``what`` names the option in error messages.

    >>> parse_quantity("150mm", "length")
    0.15
    >>> round(parse_quantity("90deg", "angle"), 6)
    1.570796
    """
    match = _QUANTITY.match(str(text))
    if not match:
        raise InputError(f"{what}: cannot read {text!r} as a number with an optional unit")
    value, suffix = float(match.group(1)), match.group(2)
    table = _LENGTH_SUFFIX if kind == "length" else _ANGLE_SUFFIX
    if suffix and suffix not in table:
        article = "an" if kind == "angle" else "a"
        raise InputError(
            f"{what}: unit {suffix!r} is not {article} {kind} unit (use {', '.join(table)})"
        )
    if not math.isfinite(value):
        raise InputError(f"{what}: {text!r} is not finite")
    if kind == "angle" and not suffix and abs(value) > 2 * math.pi:
        raise InputError(
            f"{what}: {text} is {value:g} rad, more than a turn; bare angles are "
            f"radians: did you mean {text.strip()}deg? (write {text.strip()}rad to "
            "keep radians)"
        )
    return value * table.get(suffix, 1.0)


def _bare_turns(text):
    """True for a unit-less number beyond 2 pi (a likely degree value given as radians)."""
    match = _QUANTITY.match(str(text))
    return match is not None and not match.group(2) and abs(float(match.group(1))) > 2 * math.pi


def coord_kind(name: str) -> str:
    """``"length"`` for x, y, z and ``"angle"`` for rx, ry, rz."""
    if name in LENGTH_COORDS:
        return "length"
    if name in ANGLE_COORDS:
        return "angle"
    raise InputError(f"unknown pose coordinate {name!r}; use {', '.join(POSE_COORDS)}")


def parse_pose(text: str) -> dict[str, float]:
    """Parse ``"y=0,z=150mm,rx=20deg,ry=-30deg"`` into a dict of SI values.

    >>> parse_pose("z=150mm,rx=0")
    {'z': 0.15, 'rx': 0.0}
    """
    pose = {}
    for item in filter(None, (s.strip() for s in str(text).split(","))):
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep:
            raise InputError(f"pose: item {item!r} is not of the form name=value")
        if name in pose:
            raise InputError(f"pose: coordinate {name!r} given twice")
        pose[name] = parse_quantity(value, coord_kind(name), what=f"pose {name}")
    if not pose:
        raise InputError("pose: empty; give e.g. y=0,z=150mm,rx=20deg,ry=-30deg")
    return pose


def parse_range(text: str, kind: str, what: str = "range") -> NDArray[np.float64]:
    """Parse ``"-50deg:50deg:101"`` (start:stop:count, inclusive) or a single value into SI.

    >>> parse_range("0:1:3", "length").tolist()
    [0.0, 0.5, 1.0]
    """
    parts = str(text).split(":")
    if len(parts) == 1:
        return np.array([parse_quantity(parts[0], kind, what)])
    if len(parts) != 3:
        raise InputError(f"{what}: {text!r} is neither a value nor start:stop:count")
    if kind == "angle" and any(_bare_turns(p) for p in parts[:2]):
        raise InputError(
            f"{what}: {text} goes beyond a turn in bare radians: did you mean "
            f"{parts[0].strip()}deg:{parts[1].strip()}deg:{parts[2].strip()}? "
            "(write rad to keep radians)"
        )
    start, stop = (parse_quantity(p, kind, what) for p in parts[:2])
    try:
        count = int(parts[2])
    except ValueError:
        raise InputError(f"{what}: count {parts[2]!r} is not a whole number") from None
    if count < 1:
        raise InputError(f"{what}: count must be at least 1, got {count}")
    if count > MAX_COUNT:
        raise InputError(f"{what}: count {count:,} is more than the limit of {MAX_COUNT:,}")
    return np.linspace(start, stop, count)


def pose_vector(pose: dict[str, float], unit: str = "m") -> NDArray[np.float64]:
    """A pose dict in SI (from :func:`parse_pose`) -> array (6,) in ``unit``; missing
    coordinates are 0.

    >>> pose_vector({"z": 0.15, "rx": 0.5}, "mm").tolist()
    [0.0, 0.0, 150.0, 0.5, 0.0, 0.0]
    """
    return np.array([pose.get(c, 0.0) for c in POSE_COORDS]) * length_weights(length_scale(unit))


BARE_LENGTH_SIZES = (1e-4, 100.0)
"""A bare length (no unit) is refused below ``1e-4`` model sizes (nonzero) or beyond ``100``:
it was most likely written in another unit (``z=150`` meant 150 mm, not 150 m)."""


def _fmt(value: float) -> str:
    return f"{value:.4g}"


def check_bare_length(what: str, text: str, size: float, unit: str = "m") -> None:
    """Refuse a bare length ``text`` that is most likely in another unit than metres.

    A bare length is in metres (SI). ``size`` is the model's size in ``unit``, the unit of the
    query: where that is not m (mm), a bare length is refused as ambiguous (metres, as bare
    numbers are, or the query's mm, as its results print?). In m, a bare length beyond
    :data:`BARE_LENGTH_SIZES` model sizes, or under them and not zero, is refused with the
    value as it would read in mm. A value with a unit, or a bare one within the scale, passes.

    >>> check_bare_length("z", "0.15", 0.3)
    >>> check_bare_length("z", "150mm", 0.3)
    >>> check_bare_length("z", "150", 0.3)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    pm_dhj.core.errors.InputError: z=150: 150 m is 500 model sizes from this 0.3 m ... 150mm?
    """
    match = _QUANTITY.match(str(text))
    if match is None or match.group(2) or not size > 0:
        return
    value, written = float(match.group(1)), text.strip()
    if not math.isfinite(value) or value == 0 or abs(value) > MAX_SI:
        return  # zero is zero in any unit; a non-finite or huge value is the validators' to name
    if unit != "m":
        raise InputError(
            f"{what}={written}: a bare length in a query in {unit}: write its unit, "
            f"{written}{unit} or {written}m (bare lengths are metres)"
        )
    ratio = abs(value) / size
    low, high = BARE_LENGTH_SIZES
    head = f"{what}={written}: {_fmt(value)} m"
    scene = f"this {_fmt(size)} m mechanism"
    if ratio > high:
        raise InputError(
            f"{head} is {_fmt(ratio)} model sizes from {scene}; did you mean {written}mm?"
        )
    if ratio < low:
        in_mm = _fmt(value * 1000.0)
        raise InputError(
            f"{head} ({in_mm} mm) is {_fmt(ratio)} of the size of {scene}; write it with "
            f"its unit ({in_mm}mm) if you mean it"
        )


def check_bare_pose(text: str, size: float, unit: str = "m", what: str = "pose") -> None:
    """:func:`check_bare_length` of every length coordinate of a pose text
    (``"y=0,z=150"``)."""
    for item in filter(None, (s.strip() for s in str(text).split(","))):
        name, sep, value = item.partition("=")
        if sep and name.strip() in LENGTH_COORDS:
            check_bare_length(f"{what} {name.strip()}", value, size, unit)


def check_bare_range(text: str, size: float, unit: str = "m", what: str = "range") -> None:
    """:func:`check_bare_length` of a range's start and stop (or of its one value); the
    message suggests the whole range in mm (``300mm:600mm:31``)."""
    parts = str(text).split(":")
    bounds = parts[:2] if len(parts) == 3 else parts[:1]
    try:
        for part in bounds:
            check_bare_length(what, part, size, unit)
    except InputError as exc:
        message = str(exc).split(": ", 1)[1]
        if len(parts) == 3 and "did you mean" in message:
            message = message.rsplit("did you mean", 1)[0] + (
                f"did you mean {parts[0].strip()}mm:{parts[1].strip()}mm:{parts[2].strip()}?"
            )
        raise InputError(f"{what} {text}: {message}") from None


def parse_units(units: Sequence[str]) -> tuple[str, ...]:
    """Length units of a study: ``"m,mm"``, ``"mm"`` or a sequence such as ``("m", "mm")`` ->
    a tuple of distinct known units.

    >>> parse_units("m,mm"), parse_units("mm"), parse_units(["mm"])
    (('m', 'mm'), ('mm',), ('mm',))
    """
    items = units.split(",") if isinstance(units, str) else units
    try:
        parsed = tuple(str(u).strip() for u in items)
    except TypeError:
        raise InputError(
            f"units: {units!r} is neither a text such as 'm,mm' nor a sequence"
        ) from None
    bad = [u for u in parsed if u not in LENGTH_SCALE]
    if bad or not parsed or len(set(parsed)) != len(parsed):
        raise InputError(
            f"units: {units!r}; give distinct units of {', '.join(LENGTH_SCALE)}, e.g. m,mm"
        )
    return parsed
