"""Views stage: Meshcat scenes coloured by ``cond(J_dh)``, self-contained pages, loopback server.

Four modules, one concept each: :mod:`~pm_dhj.viz.colours` (the colour scale by condition
number), :mod:`~pm_dhj.viz.page` (the HTML page written), :mod:`~pm_dhj.viz.drawing` (what is
drawn: poses, links, points) and :mod:`~pm_dhj.viz.server` (the Meshcat server and its child
process). The names below are imported on first use (``__init__.pyi`` lists them), so that the
server's child process loads only :mod:`~pm_dhj.viz.server`.
"""

import lazy_loader

__getattr__, _lazy_dir, _lazy_names = lazy_loader.attach_stub(__name__, __file__)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_lazy_dir()))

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
