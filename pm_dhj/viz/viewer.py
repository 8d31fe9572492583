"""Views stage, Meshcat: the manipulator with its loops closed, coloured by ``cond(J_dh)``.

Two outputs share one scene builder:

* a **self-contained HTML page** (:func:`write_html`): the scene is recorded by
  :class:`RecordingWindow` (a stand-in for meshcat's ``ViewerWindow`` that sends nothing) and
  replayed by meshcat's own viewer script embedded in the page — no server is needed to make
  it, and it opens offline from ``file://``;
* a **live viewer** (:class:`LocalMeshcatServer`): pm_dhj's loopback-only meshcat server,
  killed with its parent (SIGTERM, Ctrl-C, or the parent dying).

The geometry is drawn by Pinocchio's ``MeshcatVisualizer`` from the URDF visuals. The
platform carries an unlit indicator disc in the colour of ``cond(J_dh)`` on a log colour map,
explained by a legend overlaid on the page. Nothing here calls meshcat's ``get_image`` (it
blocks forever without a browser).
"""

from __future__ import annotations

import base64
import contextlib
import html
import io
import os
import signal
import subprocess
import sys
import tempfile
import threading
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Optional

import coal
import matplotlib
import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
import umsgpack
import zmq
from meshcat.animation import Animation
from meshcat.servers.zmqserver import VIEWER_ROOT
from numpy.typing import NDArray
from pinocchio.visualize import MeshcatVisualizer

from pm_dhj.core.errors import PmDhjError
from pm_dhj.core.processes import pid_alive
from pm_dhj.io.atomic import atomic_write_text, check_output_file
from pm_dhj.viz.meshcat_server import ZMQ_DIR_PREFIX, remove_zmq_socket

if TYPE_CHECKING:  # annotations only
    from pm_dhj.build.closed_loop import ClosedLoopModel
    from pm_dhj.core.annotations import PathLike


COLORMAP = "viridis"
SINGULAR_RGB = (1.0, 0.0, 1.0)
UNREACHABLE_RGB = (0.6, 0.6, 0.6)
LIMIT_RGB = (0.09, 0.745, 0.812)  # #17becf, as in the sweep maps
INDICATOR = "pm_dhj/platform_indicator"
SERVER_START_TIMEOUT_S = 20.0
ZMQ_TIMEOUT_MS = 5000


class ViewerError(PmDhjError):
    """The Meshcat viewer could not be started or reached."""


@dataclass(frozen=True)
class ColorScale:
    """Log colour scale of ``cond(J_dh)`` between ``low`` and ``high``.

    >>> ColorScale(1.0, 100.0).position(10.0)
    0.5
    """

    low: float = 1.0
    high: float = 1000.0

    def position(self, cond: Any) -> Any:
        """Place of ``cond`` on the bar, in [0, 1] (log scale, clipped)."""
        t = (np.log10(cond) - np.log10(self.low)) / (np.log10(self.high) - np.log10(self.low))
        return float(np.clip(t, 0.0, 1.0))

    def rgb(self, cond: Any, status: Any = "ok") -> Any:
        """RGB in [0, 1] for a condition number (magenta if singular, cyan outside the joint
        limits, grey if unreachable)."""
        if status == "singular" or (status == "ok" and not np.isfinite(cond)):
            return SINGULAR_RGB
        if status == "limit":
            return LIMIT_RGB
        if status != "ok":
            return UNREACHABLE_RGB
        return tuple(float(c) for c in matplotlib.colormaps[COLORMAP](self.position(cond))[:3])

    def css_gradient(self, stops: int = 11) -> Any:
        cmap = matplotlib.colormaps[COLORMAP]
        colors = [matplotlib.colors.to_hex(cmap(t)) for t in np.linspace(0, 1, stops)]
        return f"linear-gradient(to right, {', '.join(colors)})"


def rgb_int(rgb: Any) -> Any:
    """``(r, g, b)`` in [0, 1] -> 0xRRGGBB as meshcat materials take it."""
    r, g, b = (int(round(255 * c)) for c in rgb)
    return (r << 16) + (g << 8) + b


class RecordingWindow:
    """Keeps the scene that meshcat commands build, like meshcat-server's scene tree, and
    sends nothing. Later commands on the same path and kind replace earlier ones."""

    web_url = None

    def __init__(self) -> None:
        self.commands: OrderedDict = OrderedDict()

    def send(self, command: Any) -> None:
        data = command.lower()
        path = data.get("path", "")
        if data["type"] == "delete":
            for key in [k for k in self.commands if k[1].startswith(path)]:
                del self.commands[key]
            return
        key = (data["type"], path, data.get("property"))
        self.commands.pop(key, None)
        self.commands[key] = umsgpack.packb(data)

    def scene_script(self) -> Any:
        """JavaScript that replays the recorded scene into ``viewer``."""
        blobs = ",\n".join(f'"{base64.b64encode(b).decode()}"' for b in self.commands.values())
        return (
            "const scene = [\n" + blobs + "];\n"
            "for (const b64 of scene) {\n"
            "  const bytes = Uint8Array.from(atob(b64), c => c.charCodeAt(0));\n"
            "  viewer.handle_command_bytearray(bytes);\n}\n"
        )


def frame_value_script(values: Any, fps: int) -> Any:
    """JavaScript that shows, in the legend, ``cond(J_dh)`` of the animation frame on screen."""
    data = ",".join("null" if not np.isfinite(v) else f"{v:.6g}" for v in values)
    return (
        "<script>\n(function() {\n"
        f"  const values = [{data}];\n  const fps = {fps};\n"
        "  setInterval(() => {\n"
        "    const action = viewer.animator.actions[0];\n"
        '    const el = document.getElementById("pm-frame-value");\n'
        "    if (!action || !el) return;\n"
        "    const k = Math.min(values.length - 1, Math.max(0, Math.round(action.time * fps)));\n"
        '    el.textContent = values[k] === null ? "singular / unreachable"\n'
        "      : values[k].toPrecision(4);\n"
        "  }, 100);\n})();\n</script>"
    )


def legend_html(
    scale: Any,
    title: Any,
    value: Any = None,
    status: Any = "ok",
    note: Any = "",
    frame_values: Any = None,
    fps: int = 10,
) -> Any:
    """An overlay: title, value (if any, or that of the animation frame on screen), the colour
    bar with its end labels, and the key for singular / unreachable poses."""
    shown = ""
    if frame_values is not None:
        shown = f'<div>{html.escape(title)} at this frame = <b id="pm-frame-value">-</b></div>'
    if value is not None:
        text = (
            status
            if status in ("singular", "limit")
            else ("unreachable" if status != "ok" else f"{value:.4g}")
        )
        swatch = "#%02x%02x%02x" % tuple(int(round(255 * c)) for c in scale.rgb(value, status))
        shown = (
            f'<div id="pm-value">{html.escape(title)} = <b>{text}</b> '
            f'<span style="display:inline-block;width:14px;height:14px;background:{swatch};'
            f'vertical-align:middle"></span></div>'
        )
    return f"""
<div id="pm-legend" style="position:absolute;top:10px;left:10px;width:260px;padding:8px 10px;
  background:rgba(255,255,255,0.92);font:13px sans-serif;color:#111;border-radius:4px;z-index:10;
  box-shadow:0 1px 4px rgba(0,0,0,0.35)">
  <div style="font-weight:bold">{html.escape(title)}</div>{shown}
  <div style="height:14px;margin:6px 0 2px 0;background:{scale.css_gradient()}"></div>
  <div style="display:flex;justify-content:space-between"><span>{scale.low:g}</span>
    <span>log scale</span><span>{scale.high:g}</span></div>
  <div style="margin-top:4px"><span style="color:#ff00ff">&#9632;</span> singular
    &nbsp;<span style="color:#17becf">&#9632;</span> outside limits
    &nbsp;<span style="color:#999">&#9632;</span> unreachable</div>
  <div style="margin-top:4px;color:#444">{html.escape(note)}</div>
</div>""" + (frame_value_script(frame_values, fps) if frame_values is not None else "")


def page_html(script: Any, legend: Any, live: Any = False) -> Any:
    """A full page: meshcat's viewer (embedded, or from the live server), the scene, the legend."""
    if live:
        viewer_js = '<script src="/static/main.min.js"></script>'
    else:
        viewer_js = (
            "<script>"
            + (Path(VIEWER_ROOT) / "main.min.js").read_text(encoding="utf-8")
            + "</script>"
        )
    boot = "viewer.connect();" if live else script
    return f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>pm_dhj - Meshcat</title>
<style>body {{margin:0}} #meshcat-pane {{width:100vw;height:100vh;overflow:hidden}}</style></head>
<body><div id="meshcat-pane"></div>
{viewer_js}
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
{boot}
</script>
{legend}
</body></html>
"""


def _visualizer(clm, window):
    if clm.visual_model is None:
        raise ViewerError(f"{clm.path}: the model has no visual geometry to draw")
    viz = MeshcatVisualizer(clm.model, None, clm.visual_model)
    viz.initViewer(viewer=meshcat.Visualizer(window=window))
    viz.loadViewerModel(rootNodeName="pm")
    return viz


def _indicator_object(clm):
    radius = 0.8 * float(np.max(np.linalg.norm(clm.point_offsets, axis=-1)))
    rot = np.array([[1.0, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.0, 0, 0], [0, 0, 0, 1.0]])
    disc = type("Disc", (mg.Cylinder,), {"intrinsic_transform": lambda self: rot})(0.012, radius)
    return disc


def _platform_transform(clm, data, lift=0.008):
    placement = data.oMf[clm.platform_frame]
    out = placement.homogeneous.copy()
    out[:3, 3] += placement.rotation[:, 2] * lift
    return out


def _set_camera(vis, target=(0.0, 0.0, -0.15)):
    """Look at the mechanism from above and aside; hide meshcat's grid and axes."""
    vis["/Cameras/default"].set_transform(
        np.array([[1, 0, 0, target[0]], [0, 1, 0, target[1]], [0, 0, 1, target[2]], [0, 0, 0, 1.0]])
    )
    # meshcat's camera frame is y-up: (x, y, z) here is (x, height, -y) in the world
    vis["/Cameras/default/rotated/<object>"].set_property("position", [0.9, 1.5, 0.9])
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    # a neutral background, so that no colour of the map is mistaken for the sky gradient
    vis["/Background"].set_property("top_color", [1.0, 1.0, 1.0])
    vis["/Background"].set_property("bottom_color", [0.88, 0.88, 0.88])


def platform_plate_nodes(viz: Any, clm: ClosedLoopModel) -> Any:
    """Viewer nodes of the platform's own plate visuals (cylinders on the platform body)."""
    joint = clm.model.frames[clm.platform_frame].parentJoint
    return [
        viz.getViewerNodeName(g, pin.GeometryType.VISUAL)
        for g in clm.visual_model.geometryObjects
        if g.parentJoint == joint and isinstance(g.geometry, coal.Cylinder)
    ]


def draw_pose(
    clm: ClosedLoopModel, window: Any, q: NDArray[Any], cond: Any, status: Any, scale: Any
) -> Any:
    """Draw the closed configuration ``q``; the platform plate (shaded) and the indicator disc
    (unlit: exactly the colour-map colour) in the colour of ``cond``."""
    viz = _visualizer(clm, window)
    viz.display(q)
    data = clm.model.createData()
    pin.framesForwardKinematics(clm.model, data, q)
    rgb = scale.rgb(cond, status)
    node = viz.viewer[INDICATOR]
    node.set_object(_indicator_object(clm), mg.MeshBasicMaterial(color=rgb_int(rgb)))
    node.set_transform(_platform_transform(clm, data))
    for plate in platform_plate_nodes(viz, clm):
        viz.viewer[plate].set_property("color", list(rgb) + [1.0])
    _set_camera(viz.viewer)
    return viz


def arm_visual_model(arm: Any) -> Any:
    """The visual geometry of a serial arm, reduced like its kinematic model (locked joints)."""
    full = pin.buildModelFromUrdf(str(arm.urdf))
    try:
        geom = pin.buildGeomFromUrdf(
            full, str(arm.urdf), pin.GeometryType.VISUAL, package_dirs=list(arm.package_dirs)
        )
    except (RuntimeError, ValueError) as exc:
        raise ViewerError(f"{arm.source}: its meshes cannot be loaded ({exc})") from None
    locked = [j for j in range(1, full.njoints) if full.names[j] not in arm.joint_names]
    if not locked:
        return full, geom
    return pin.buildReducedModel(full, geom, locked, arm.full_reference)


def draw_arm(
    arm: Any,
    window: Any,
    q_si: NDArray[Any],
    cond: Any,
    status: Any,
    scale: Any,
    radius: Optional[float] = None,
) -> Any:
    """The arm at ``q_si`` (its SI joint values); its points as spheres (and their triangle) in
    the colour of ``cond(J_dh)``."""
    model, geom = arm_visual_model(arm)
    viz = MeshcatVisualizer(model, None, geom)
    viz.initViewer(viewer=meshcat.Visualizer(window=window))
    viz.loadViewerModel(rootNodeName="pm")
    viz.display(q_si)
    data = arm.model.createData()
    pin.framesForwardKinematics(arm.model, data, q_si)
    placement = data.oMf[arm.frame_id]
    world = placement.translation + arm.points_in_frame @ placement.rotation.T
    color = rgb_int(scale.rgb(cond, status))
    radius = radius or 0.04 * float(np.max(np.linalg.norm(arm.points_in_frame, axis=-1)))
    for name, point in zip(arm.point_names, world):
        node = viz.viewer[f"pm_dhj/points/{name}"]
        node.set_object(mg.Sphere(radius), mg.MeshBasicMaterial(color=color))
        node.set_transform(pin.SE3(np.eye(3), point).homogeneous)
    closed = np.vstack([world, world[:1]]).T.astype(np.float32)
    viz.viewer["pm_dhj/points/outline"].set_object(
        mg.Line(mg.PointsGeometry(closed), mg.LineBasicMaterial(color=color, linewidth=3))
    )
    _set_camera(viz.viewer, target=(0.0, 0.0, 0.3))
    return viz


def draw_sweep(
    clm: ClosedLoopModel,
    window: Any,
    configurations: Any,
    conds: Any,
    statuses: Any,
    cloud_points: Any,
    cloud_conds: Any,
    cloud_status: Any,
    scale: Any,
    fps: int = 10,
) -> Any:
    """An animation through ``configurations`` (platform colour = cond at that pose) and a point
    cloud of all visited poses coloured by log cond(J_dh)."""
    first = int(np.flatnonzero(np.all(np.isfinite(configurations), axis=1))[0])
    viz = draw_pose(clm, window, configurations[first], conds[first], statuses[first], scale)
    real = viz.viewer
    anim = Animation(default_framerate=fps)
    data = clm.model.createData()
    painted = [INDICATOR] + platform_plate_nodes(viz, clm)
    for frame, (q, cond, status) in enumerate(zip(configurations, conds, statuses)):
        if not np.all(np.isfinite(q)):
            continue
        viz.viewer = anim.at_frame(real, frame)
        viz.display(q)
        pin.framesForwardKinematics(clm.model, data, q)
        viz.viewer[INDICATOR].set_transform(_platform_transform(clm, data))
        for node in painted:
            viz.viewer[node]["<object>"].set_property(
                "material.color", "color", list(scale.rgb(cond, status))
            )
    viz.viewer = real
    colors = np.array([scale.rgb(c, s) for c, s in zip(cloud_conds, cloud_status)]).T
    real["pm_dhj/visited_poses"].set_object(
        mg.PointCloud(np.asarray(cloud_points).T, colors, size=0.012)
    )
    real.set_animation(anim, play=True, repetitions=1000)
    return viz


def write_html(path: PathLike, window: Any, legend: Any) -> Any:
    """Write the recorded scene as a self-contained page (opens offline from ``file://``);
    ``path`` must be a new file or a regular one."""
    check_output_file(path, "path")
    return atomic_write_text(path, page_html(window.scene_script(), legend))


class _TimeoutWindow(meshcat.visualizer.ViewerWindow):
    """meshcat's window with bounded zmq waits: a dead server raises instead of hanging."""

    def connect_zmq(self) -> None:
        self.zmq_socket = self.context.socket(zmq.REQ)
        self.zmq_socket.setsockopt(zmq.RCVTIMEO, ZMQ_TIMEOUT_MS)
        self.zmq_socket.setsockopt(zmq.SNDTIMEO, ZMQ_TIMEOUT_MS)
        self.zmq_socket.setsockopt(zmq.LINGER, 0)
        self.zmq_socket.connect(self.zmq_url)

    def send(self, command: str) -> None:
        try:
            super().send(command)
        except zmq.error.Again:
            raise ViewerError(
                f"meshcat server at {self.zmq_url} did not answer within "
                f"{ZMQ_TIMEOUT_MS / 1000:g} s"
            ) from None

    def get_image(self) -> None:
        raise ViewerError(
            "get_image needs a browser attached and can block forever; pm_dhj never uses it"
        )


PAGE_PREFIX = "pm_dhj-page-"
"""Temporary pages of the live server: ``pm_dhj-page-<pid>-*.html`` in the temp folder."""


def remove_stale_pages() -> None:
    """Remove live-server pages and command-socket folders left by processes that are gone
    (their server removes them when it exits; this catches a server that was killed with its
    parent)."""
    for page in Path(tempfile.gettempdir()).glob(f"{PAGE_PREFIX}*.html"):
        pid = page.name[len(PAGE_PREFIX) :].split("-", 1)[0]
        if not (pid.isdigit() and pid_alive(int(pid))):
            page.unlink(missing_ok=True)
    for folder in Path(tempfile.gettempdir()).glob(f"{ZMQ_DIR_PREFIX}*"):
        pid = folder.name[len(ZMQ_DIR_PREFIX) :].split("-", 1)[0]
        if pid.isdigit() and not pid_alive(int(pid)):
            remove_zmq_socket(f"ipc://{folder / 'zmq'}")  # only our socket and its folder


class LocalMeshcatServer:
    """pm_dhj's meshcat server (:mod:`pm_dhj.viz.meshcat_server`) as a child process: loopback
    only, killed on exit.

    Use as a context manager; SIGTERM and SIGINT in the parent end the context cleanly.
    """

    def __init__(self, legend: Any = "", http_port: Any = None) -> None:
        remove_stale_pages()
        self._page = tempfile.NamedTemporaryFile(
            "w",
            prefix=f"{PAGE_PREFIX}{os.getpid()}-",
            suffix=".html",
            delete=False,
            encoding="utf-8",
        )
        self._page.write(page_html("", legend, live=True))
        self._page.close()
        self._http_port = http_port
        self.process: Any = None
        self.zmq_url = self.web_url = None
        self.window: Any = None

    def __enter__(self):
        args = [
            sys.executable,
            "-u",
            "-m",
            "pm_dhj.viz.meshcat_server",
            "--page",
            self._page.name,
            "--parent-pid",
            str(os.getpid()),
        ]
        if self._http_port is not None:
            args += ["--http-port", str(self._http_port)]
        self.process = subprocess.Popen(
            args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
        )
        try:
            self.zmq_url, self.web_url = self._read_urls()
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its own URL banner
                self.window = _TimeoutWindow(self.zmq_url, start_server=False, server_args=[])
        except BaseException:
            self.close()
            raise
        return self

    def _read_urls(self):
        assert self.process is not None and self.process.stdout is not None  # started
        process = self.process
        lines, done = [], threading.Event()

        def reader():
            for line in process.stdout:
                lines.append(line.strip())
                if line.startswith("web_url="):
                    break
            done.set()

        threading.Thread(target=reader, daemon=True).start()
        if not done.wait(SERVER_START_TIMEOUT_S) or not any(
            ln.startswith("web_url=") for ln in lines
        ):
            err = process.stderr.read() if process.poll() is not None else ""
            raise ViewerError(
                f"meshcat server did not start within {SERVER_START_TIMEOUT_S:g} s "
                f"({(err or 'no output').strip().splitlines()[-1:]})"
            )
        urls = dict(ln.split("=", 1) for ln in lines if "=" in ln)
        return urls["zmq_url"], urls["web_url"]

    def close(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=5)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        Path(self._page.name).unlink(missing_ok=True)
        if self.window is not None:
            self.window.zmq_socket.close(linger=0)
        remove_zmq_socket(self.zmq_url)  # the server's, were it killed before it could

    def __exit__(self, *exc):
        self.close()
        return False


def serve_until_interrupted(server: Any, message: Any) -> None:
    """Print ``message`` and block until SIGINT or SIGTERM; the server is closed either way."""
    stop = threading.Event()
    previous = {
        sig: signal.signal(sig, lambda *_: stop.set()) for sig in (signal.SIGINT, signal.SIGTERM)
    }
    try:
        print(message, flush=True)
        while not stop.wait(0.5):
            if server.process.poll() is not None:
                raise ViewerError(f"meshcat server exited with code {server.process.returncode}")
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        server.close()
