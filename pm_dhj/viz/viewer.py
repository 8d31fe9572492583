"""Views stage, old path: the Meshcat viewer's names, now in colours, page, drawing and server.

``pm_dhj.viz.viewer`` held the colour scale, the page, the drawing and the live server's
handling; each is now a module of its own (:mod:`pm_dhj.viz.colours`, :mod:`pm_dhj.viz.page`,
:mod:`pm_dhj.viz.drawing`, :mod:`pm_dhj.viz.server`). This module re-exports the names it
had, so that code importing them from here keeps working.
"""

import meshcat

from pm_dhj.viz.colours import (
    COLORMAP,
    LIMIT_RGB,
    SINGULAR_RGB,
    UNREACHABLE_RGB,
    ColorScale,
    rgb_int,
)
from pm_dhj.viz.drawing import (
    INDICATOR,
    arm_visual_model,
    draw_arm,
    draw_pose,
    draw_sweep,
    platform_plate_nodes,
)
from pm_dhj.viz.page import RecordingWindow, frame_value_script, legend_html, page_html, write_html
from pm_dhj.viz.server import (
    PAGE_PREFIX,
    SERVER_START_TIMEOUT_S,
    ZMQ_TIMEOUT_MS,
    LocalMeshcatServer,
    ViewerError,
    _TimeoutWindow,
    remove_stale_pages,
    serve_until_interrupted,
)

__all__ = [
    "COLORMAP",
    "INDICATOR",
    "LIMIT_RGB",
    "PAGE_PREFIX",
    "SERVER_START_TIMEOUT_S",
    "SINGULAR_RGB",
    "UNREACHABLE_RGB",
    "ZMQ_TIMEOUT_MS",
    "ColorScale",
    "LocalMeshcatServer",
    "RecordingWindow",
    "ViewerError",
    "_TimeoutWindow",
    "arm_visual_model",
    "draw_arm",
    "draw_pose",
    "draw_sweep",
    "frame_value_script",
    "legend_html",
    "meshcat",
    "page_html",
    "platform_plate_nodes",
    "remove_stale_pages",
    "rgb_int",
    "serve_until_interrupted",
    "write_html",
]
