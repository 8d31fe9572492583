"""Views stage: Meshcat scenes coloured by ``cond(J_dh)``, self-contained pages, loopback server."""

from pm_dhj.viz.scenes import (
    parse_cond_range,
    pose_scene,
    sweep_frames,
    sweep_scene,
    visited_points,
)
from pm_dhj.viz.viewer import (
    ColorScale,
    LocalMeshcatServer,
    RecordingWindow,
    ViewerError,
    draw_pose,
    draw_sweep,
    legend_html,
    serve_until_interrupted,
    write_html,
)

__all__ = [
    "ColorScale",
    "LocalMeshcatServer",
    "RecordingWindow",
    "ViewerError",
    "draw_pose",
    "draw_sweep",
    "legend_html",
    "parse_cond_range",
    "pose_scene",
    "serve_until_interrupted",
    "sweep_frames",
    "sweep_scene",
    "visited_points",
    "write_html",
]
