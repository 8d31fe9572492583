"""The old name of :mod:`pm_dhj.core.units` (kept for existing imports)."""

from pm_dhj.core.units import (  # noqa: F401
    BARE_LENGTH_SIZES,
    LENGTH_SCALE,
    check_bare_length,
    check_bare_pose,
    check_bare_range,
    coord_kind,
    length_scale,
    parse_pose,
    parse_quantity,
    parse_range,
    parse_units,
    pose_vector,
)

__all__ = [
    "BARE_LENGTH_SIZES",
    "LENGTH_SCALE",
    "check_bare_length",
    "check_bare_pose",
    "check_bare_range",
    "coord_kind",
    "length_scale",
    "parse_pose",
    "parse_quantity",
    "parse_range",
    "parse_units",
    "pose_vector",
]
