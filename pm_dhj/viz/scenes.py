"""Views stage, old path: the scenes of ``show`` and ``sweep --meshcat``, now in drawing.

The scene functions live in :mod:`pm_dhj.viz.drawing`, the colour helpers in
:mod:`pm_dhj.viz.colours`; this module re-exports the names it had.
"""

from pm_dhj.viz.colours import COLOR_BY, coloured_value, parse_cond_range
from pm_dhj.viz.drawing import (
    actuated_scene,
    arm_scene,
    pose_scene,
    sweep_frames,
    sweep_scene,
    visited_points,
)

__all__ = [
    "COLOR_BY",
    "actuated_scene",
    "arm_scene",
    "coloured_value",
    "parse_cond_range",
    "pose_scene",
    "sweep_frames",
    "sweep_scene",
    "visited_points",
]
