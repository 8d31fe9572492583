"""Views stage, page: the HTML page written, meshcat's viewer with the scene and a legend.

The scene is recorded by :class:`RecordingWindow` (a stand-in for meshcat's ``ViewerWindow``
that sends nothing) and replayed by meshcat's own viewer script embedded in the page: no
server is needed to make it, and it opens offline from ``file://``. The live server
(:mod:`pm_dhj.viz.server`) serves the same page with the viewer script from its own
``/static/`` and the scene sent over its websocket.
"""

from __future__ import annotations

import base64
import html
from collections import OrderedDict
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Optional, Protocol

import numpy as np
import umsgpack
from meshcat.servers.zmqserver import VIEWER_ROOT

from pm_dhj.io.atomic import atomic_write_text, check_output_file

if TYPE_CHECKING:  # annotations only
    from pm_dhj.core.annotations import PathLike
    from pm_dhj.viz.colours import ColorScale


class MeshcatCommand(Protocol):
    """What a meshcat window is sent: ``SetObject``, ``SetProperty``, ``Delete``, ..."""

    def lower(self) -> Mapping[str, object]:
        """The command as the msgpack'ed mapping meshcat's viewer reads."""


class MeshcatWindow(Protocol):
    """Where meshcat commands go: a live server's window or a :class:`RecordingWindow`."""

    def send(self, command: MeshcatCommand) -> None:
        """Send (or record) one command."""


class RecordingWindow:
    """Keeps the scene that meshcat commands build, like meshcat-server's scene tree, and
    sends nothing. Later commands on the same path and kind replace earlier ones."""

    web_url = None

    def __init__(self) -> None:
        self.commands: OrderedDict[tuple[object, str, object], bytes] = OrderedDict()

    def send(self, command: MeshcatCommand) -> None:
        """Record a meshcat command (``SetObject``, ``SetProperty``, ``Delete``, ...)."""
        data = command.lower()
        path = str(data.get("path", ""))
        if data["type"] == "delete":
            for key in [k for k in self.commands if k[1].startswith(path)]:
                del self.commands[key]
            return
        key = (data["type"], path, data.get("property"))
        self.commands.pop(key, None)
        self.commands[key] = umsgpack.packb(data)

    def scene_script(self) -> str:
        """JavaScript that replays the recorded scene into ``viewer``."""
        blobs = ",\n".join(f'"{base64.b64encode(b).decode()}"' for b in self.commands.values())
        return (
            "const scene = [\n" + blobs + "];\n"
            "for (const b64 of scene) {\n"
            "  const bytes = Uint8Array.from(atob(b64), c => c.charCodeAt(0));\n"
            "  viewer.handle_command_bytearray(bytes);\n}\n"
        )


def frame_value_script(values: Sequence[float], fps: int) -> str:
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
    scale: ColorScale,
    title: str,
    value: Optional[float] = None,
    status: str = "ok",
    note: str = "",
    frame_values: Optional[Sequence[float]] = None,
    fps: int = 10,
) -> str:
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


def page_html(script: str, legend: str, live: bool = False) -> str:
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


def write_html(path: PathLike, window: RecordingWindow, legend: str) -> Path:
    """Write the recorded scene as a self-contained page (opens offline from ``file://``);
    ``path`` must be a new file or a regular one."""
    check_output_file(path, "path")
    return atomic_write_text(path, page_html(window.scene_script(), legend))
