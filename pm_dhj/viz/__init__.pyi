# The names of pm_dhj.viz, imported on first use (lazy_loader.attach_stub reads this stub;
# type checkers and IDEs read it as the package's interface). lazy_loader takes relative
# imports only: this stub is the one place in pm_dhj that writes them.
from . import colours as colours
from . import drawing as drawing
from . import page as page
from . import server as server
from .colours import ColorScale, parse_cond_range
from .drawing import (
    draw_pose,
    draw_sweep,
    pose_scene,
    sweep_frames,
    sweep_scene,
    visited_points,
)
from .page import RecordingWindow, legend_html, write_html
from .server import LocalMeshcatServer, ViewerError, serve_until_interrupted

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
