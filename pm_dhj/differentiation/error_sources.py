"""Sensitivity stage, accuracy inputs: actuator resolutions and geometric tolerances.

Parses what :func:`pm_dhj.differentiation.budget.accuracy` takes as ``resolution`` and
``tolerance`` into one list of error sources, each a half-width ``e_j`` (errors on
``[-e_j, e_j]``) in the model's length unit or in rad.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Mapping, Optional, Sequence, Union

import numpy as np

from pm_dhj.core.errors import InputError
from pm_dhj.core.units import length_scale
from pm_dhj.differentiation.loops import ORIGIN_PARAMETER
from pm_dhj.differentiation.parameters import LENGTH_PARAMETERS

Value = Union[float, int, str]
Resolution = Union[None, Value, Sequence[Value], Mapping[str, Value]]
Tolerance = Union[None, str, Mapping[str, Value]]


@dataclass(frozen=True)
class Source:
    """One error source: ``name`` (an actuated joint or a design parameter), ``kind``
    (``"actuator"`` or ``"design"``), ``length`` (True: a length, else an angle) and
    ``half_width`` ``e`` in the model's unit or rad."""

    name: str
    kind: str
    length: bool
    half_width: float


LENGTH_SUFFIX = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6, "\u00b5m": 1e-6, "nm": 1e-9}
"""Length units of a half-width (SI factors): finer than the poses' (``1um``)."""
ANGLE_SUFFIX = {"rad": 1.0, "deg": np.pi / 180.0, "mrad": 1e-3, "urad": 1e-6,
                "arcmin": np.pi / 10800.0, "arcsec": np.pi / 648000.0}
"""Angle units of a half-width (SI factors)."""
_QUANTITY = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(\S*)\s*$")


def _split(text: str, what: str, param: str) -> tuple[float, str]:
    match = _QUANTITY.match(text)
    if not match:
        raise InputError(f"{what}: cannot read {text!r} as a number with an optional unit",
                         param=param)
    return float(match.group(1)), match.group(2)


def _value(text: Value, length: bool, unit: str, what: str, param: str) -> float:
    """A half-width in the model's unit (a length) or rad: a number as is, a string with its
    unit (a bare string is SI: m, rad)."""
    if isinstance(text, str):
        value, suffix = _split(text, what, param)
        table = LENGTH_SUFFIX if length else ANGLE_SUFFIX
        if suffix and suffix not in table:
            raise InputError(
                f"{what}: unit {suffix!r} is not {'a length' if length else 'an angle'} unit "
                f"(use {', '.join(table)})", param=param)
        value *= table.get(suffix, 1.0) * (length_scale(unit) if length else 1.0)
    elif isinstance(text, (int, float, np.floating, np.integer)) and not isinstance(text, bool):
        value = float(text)
    else:
        raise InputError(f"{what}: {text!r} is not a number", param=param)
    if not np.isfinite(value) or value < 0:
        raise InputError(f"{what}: {text!r}: give a finite half-width >= 0", param=param)
    return value


def _is_length(text: Value) -> Optional[bool]:
    """True for a string with a length unit, False with an angle unit, None where bare."""
    if not isinstance(text, str):
        return None
    match = _QUANTITY.match(text)
    suffix = match.group(2) if match else ""
    if not suffix:
        return None
    return suffix in LENGTH_SUFFIX if suffix in LENGTH_SUFFIX or suffix in ANGLE_SUFFIX else None


def resolution_sources(
    names: Sequence[str], lengths: Sequence[bool], resolution: Resolution, unit: str
) -> list[Source]:
    """The actuators' sources of ``resolution``.

    ``resolution`` is one of

    * a mapping ``{actuated joint: value}`` (or ``"NAME=VALUE,..."``; the others get none);
    * a sequence (or a comma-separated string) of one value per actuator, in order;
    * one value, or values of at most one length and one angle (``"1um"``,
      ``"1um,0.01deg"``): each applies to every actuator of its type (prismatic: a length,
      revolute: an angle).

    A number is in the model's unit (rad for an angle); a string carries its unit (bare: SI).
    """
    if resolution is None:
        return []
    f = len(names)
    if isinstance(resolution, str):
        parts = [p.strip() for p in resolution.split(",") if p.strip()]
        if not parts:
            raise InputError("resolution='': give a value, e.g. 1um or 0.01deg",
                             param="resolution")
        if any("=" in p for p in parts):
            pairs = [p.partition("=") for p in parts]
            if not all(sep and key.strip() and v.strip() for key, sep, v in pairs):
                raise InputError(f"resolution={resolution!r}: write NAME=VALUE for every "
                                 "actuator, or values only", param="resolution")
            resolution = {key.strip(): v.strip() for key, _, v in pairs}
        else:
            resolution = parts
    if isinstance(resolution, Mapping):
        unknown = [k for k in resolution if k not in names]
        if unknown:
            raise InputError(
                f"resolution=: {unknown} are no actuated joints (known: {', '.join(names)})",
                param="resolution",
            )
        return [Source(n, "actuator", ln, _value(resolution[n], ln, unit, f"resolution= ({n})",
                                                 "resolution"))
                for n, ln in zip(names, lengths) if n in resolution]
    values: list[Value] = list(resolution) if isinstance(
        resolution, (list, tuple, np.ndarray)) else [resolution]  # type: ignore[list-item]
    kinds = [_is_length(v) for v in values]
    if len(values) == f and f > 1 and all(k is None or k == ln for k, ln in zip(kinds, lengths)):
        return [Source(n, "actuator", ln, _value(v, ln, unit, f"resolution= ({n})", "resolution"))
                for n, ln, v in zip(names, lengths, values)]
    by_type: dict[bool, Value] = {}
    for v, kind in zip(values, kinds):
        if kind is None:
            if len(set(lengths)) != 1 or len(values) != 1:
                raise InputError(
                    f"resolution=: {v!r} has no unit: give units (1um, 0.01deg) or one value "
                    f"per actuator ({f})", param="resolution")
            kind = bool(lengths[0])
        if kind in by_type:
            raise InputError(
                f"resolution=: two {'length' if kind else 'angle'} values ({by_type[kind]!r}, "
                f"{v!r}); give one per type, or one per actuator ({f} values)",
                param="resolution",
            )
        by_type[kind] = v
    missing = sorted({("prismatic" if ln else "revolute") for ln in lengths if ln not in by_type})
    if missing:
        raise InputError(
            f"resolution=: no value for the {' and '.join(missing)} actuators ("
            f"{'a length, e.g. 1um' if 'prismatic' in missing else 'an angle, e.g. 0.01deg'})",
            param="resolution",
        )
    return [Source(n, "actuator", ln, _value(by_type[ln], ln, unit, f"resolution= ({n})",
                                             "resolution"))
            for n, ln in zip(names, lengths)]


def tolerance_sources(tolerance: Tolerance, actuated: Sequence[str], unit: str) -> list[Source]:
    """The design parameters' sources of ``tolerance``: a mapping ``{parameter: value}`` or a
    string ``"ra=0.05mm,l=0.1mm"``; parameters as :func:`pm_dhj.sensitivity` names them (the
    2PUS-2PRS's ``ra``, ``rb``, ``l``, or ``JOINT.xyz[k]`` / ``JOINT.rpy[k]``: ``rpy`` an
    angle, the rest lengths)."""
    if tolerance is None:
        return []
    if isinstance(tolerance, str):
        pairs = [p.strip().partition("=") for p in tolerance.split(",") if p.strip()]
        if not pairs or not all(sep and key.strip() and value.strip()
                                for key, sep, value in pairs):
            raise InputError(
                f"tolerance={tolerance!r}: write NAME=VALUE[,NAME=VALUE...], e.g. "
                "ra=0.05mm,l=0.1mm", param="tolerance")
        keys = [key.strip() for key, _, _ in pairs]
        if len(set(keys)) != len(keys):
            raise InputError(f"tolerance={tolerance!r}: names a parameter twice",
                             param="tolerance")
        tolerance = {key.strip(): value.strip() for key, _, value in pairs}
    if not isinstance(tolerance, Mapping):
        raise InputError(f"tolerance=: {type(tolerance).__name__} given; use a mapping or "
                         "'NAME=VALUE,...'", param="tolerance")
    out = []
    for name, value in tolerance.items():
        if name in actuated:
            raise InputError(
                f"tolerance=: {name!r} is an actuated joint: give its error as resolution=",
                param=("tolerance", "resolution"))
        match = ORIGIN_PARAMETER.match(str(name))
        if match is None and name not in LENGTH_PARAMETERS:
            raise InputError(
                f"tolerance=: {name!r} is no design parameter (JOINT.xyz[k], JOINT.rpy[k], or a "
                f"bundled mechanism's own: {', '.join(sorted(LENGTH_PARAMETERS))})",
                param="tolerance")
        length = match is None or match["part"] == "xyz"
        out.append(Source(str(name), "design", length,
                          _value(value, length, unit, f"tolerance= ({name})", "tolerance")))
    return out


__all__ = ["Source", "resolution_sources", "tolerance_sources"]
